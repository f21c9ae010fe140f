// Running a library call from Python: on a worker thread with the GIL released, while the calling
// thread waits, watches for Ctrl-C (PyErr_CheckSignals) and feeds a progress callback.
//
// Cancellation and progress come from nlos::Progress, the one object every long loop of the
// library advances (render/integrator.cpp, recon/rsd/rsd_driver.cpp, recon/baselines/bp.cpp, and the steps of
// recon/baselines/lct.cpp, fk.cpp, pf_lct.cpp): the call is the observer (core/progress.h) of every Progress
// its worker thread constructs: each construction and advance is reported to it, and throws
// CallCancelled once the call is cancelled. The library unwinds as from any other exception (its
// buffers are RAII, TBB cancels the remaining tasks), so an interrupted call leaves no state and
// writes no file. Calls without a Progress (reads, writes, the analyses) finish before
// KeyboardInterrupt is raised; they are seconds long at most at usual sizes.
#pragma once
#include <atomic>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <string>

#include <pybind11/pybind11.h>

#include "core/progress.h"
#include "python/src/util.h"

namespace nlos::pyglue {

// Thrown out of Progress::advance() on a cancelled call.
struct CallCancelled : std::exception {
    const char* what() const noexcept override { return "interrupted"; }
};

// What a running call shares with the Progress objects it constructs (as their observer,
// core/progress.h) and its waiting caller.
struct CallState : ProgressObserver {
    std::atomic<bool> cancel{false};
    std::atomic<std::size_t> done{0}, total{0};
    std::atomic<unsigned> stage{0};  // incremented per Progress constructed (a new label)
    std::mutex label_mutex;
    std::string label;

    void started(const std::string& l, std::size_t t) override {
        {
            std::lock_guard<std::mutex> lk(label_mutex);
            label = l;
        }
        done = 0;
        total = t;
        stage.fetch_add(1);
        if (cancel) throw CallCancelled();
    }
    void advanced(std::size_t d) override {
        done = d;
        if (cancel) throw CallCancelled();
    }
};

// The call running on this thread (the worker), or null.
CallState* current_call();
void set_current_call(CallState* s);

// Throws CallCancelled if this thread's call was cancelled: before writing an output file, so that
// a call interrupted during a step without a Progress (a read, an analysis) writes nothing either.
inline void throw_if_cancelled() {
    if (CallState* s = current_call(); s && s->cancel) throw CallCancelled();
}

// Runs job() on one of the module's worker threads, then done() (after the worker is idle again, so
// that a call made right after done() reuses it). A worker is started when none is idle and then
// kept: a call costs a hand-off instead of a thread's start (a stack mapped and first touched, TBB's
// registration of a new thread), 0.2-0.6 ms of a 64 x 64 reconstruction's ~60. In a process forked
// from this one the workers do not exist; its first call starts its own. Neither may throw.
void run_on_worker(std::function<void()> job, std::function<void()> done);

// Runs f() on a worker thread (run_on_worker) and waits for it with the GIL released. Every `poll`
// the GIL is taken back to check for signals (Ctrl-C: the call is cancelled, and after it has
// stopped the KeyboardInterrupt is raised) and to call progress(done, total, label) when it moved.
// Exceptions of f() are rethrown in the caller.
template <class F>
auto run_call(F&& f, const pybind11::object& progress) -> decltype(f()) {
    namespace py = pybind11;
    using R = decltype(f());
    CallState st;
    std::mutex m;
    std::condition_variable cv;
    bool finished = false;
    std::exception_ptr err;
    std::optional<R> result;
    run_on_worker(
        [&] {
            set_current_call(&st);
            try {
                result.emplace(f());
            } catch (...) { err = std::current_exception(); }
            set_current_call(nullptr);
        },
        [&] {
            std::lock_guard<std::mutex> lk(m);
            finished = true;
            cv.notify_all();
        });
    bool interrupted = false;  // a Python error (KeyboardInterrupt, or the callback's) is pending
    std::size_t last_done = static_cast<std::size_t>(-1);
    unsigned last_stage = 0;
    auto report = [&]() -> bool {  // with the GIL; false if the callback raised
        if (progress.is_none()) return true;
        std::size_t d = st.done.load(), t = st.total.load();
        unsigned s = st.stage.load();
        if (s == 0 || (d == last_done && s == last_stage)) return true;
        last_done = d;
        last_stage = s;
        std::string label;
        {
            std::lock_guard<std::mutex> lk(st.label_mutex);
            label = st.label;
        }
        try {
            progress(d, t, label);
        } catch (py::error_already_set& e) {
            e.restore();
            return false;
        }
        return true;
    };
    for (;;) {
        bool done_now;
        {
            py::gil_scoped_release release;
            std::unique_lock<std::mutex> lk(m);
            done_now = cv.wait_for(lk, std::chrono::milliseconds(interrupted ? 1000 : 100), [&] { return finished; });
        }
        if (done_now) break;
        if (interrupted) continue;
        if (PyErr_CheckSignals() != 0 || !report()) {
            interrupted = true;
            st.cancel = true;
        }
    }
    if (interrupted) throw py::error_already_set();
    if (err) std::rethrow_exception(err);
    if (!report()) throw py::error_already_set();
    return std::move(*result);
}

// run_call without a progress callback, holding the HDF5 lock (util.h) on the worker thread: for
// the calls that read or write HDF5 files.
template <class F>
auto locked_call(F&& f) -> decltype(f()) {
    return run_call(
        [&] {
            std::lock_guard<std::mutex> io(hdf5_mutex());
            return f();
        },
        pybind11::none());
}

}  // namespace nlos::pyglue

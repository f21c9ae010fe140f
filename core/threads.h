// Thread limits: the one way a run caps its threads. A ThreadLimit lives for the run's scope and
// covers both libraries that start threads:
//  - TBB: threads > 0 caps every parallel loop at `threads` threads (a tbb::global_control of
//    max_allowed_parallelism: process-wide, the smallest live limit wins); 0: TBB's default.
//  - FFTW: plans made while it lives use `threads` threads (0: TBB's default concurrency; core/fft.h);
//    the previous count is restored when it ends.
// A global_control caps the worker threads but leaves tbb::this_task_arena::max_concurrency() at the
// machine's count, so code that keeps state per thread slot (thread_slots()) runs through run() to
// get `threads` slots instead of one per core.
#pragma once
#include <cstddef>
#include <memory>
#include <utility>

#include <tbb/global_control.h>
#include <tbb/task_arena.h>

namespace nlos {

class ThreadLimit {
public:
    // threads < 0 counts as 0 (callers reject negative counts first: check_thread_count).
    explicit ThreadLimit(int threads);
    ~ThreadLimit();
    ThreadLimit(const ThreadLimit&) = delete;
    ThreadLimit& operator=(const ThreadLimit&) = delete;

    int threads() const { return threads_; }

    // f() inside a task arena of threads() slots (threads() == 0: in the caller's arena).
    template <class F>
    auto run(F&& f) const -> decltype(f()) {
        if (threads_ <= 0) return f();
        tbb::task_arena arena(threads_);
        return arena.execute(std::forward<F>(f));
    }

private:
    int threads_ = 0;
    int previous_fft_threads_ = 0;
    std::unique_ptr<tbb::global_control> tbb_;
};

// The one check of a thread count given by a user (--threads, threads=): InputError("--threads",
// "must be >= 0") for a negative count.
void check_thread_count(int threads);

// Slots for per-thread state of code running here: the current arena's concurrency, the bound of
// tbb::this_task_arena::current_thread_index().
std::size_t thread_slots();

}  // namespace nlos

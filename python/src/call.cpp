// The call running on each worker thread (python/src/call.h); it is also the observer of the
// Progress objects that thread constructs (core/progress.h), which is how progress reports and
// Ctrl-C reach the library's long loops. And the worker threads themselves, kept between calls.
#include "python/src/call.h"

#include <pthread.h>

#include <thread>
#include <vector>

namespace nlos::pyglue {

namespace {
thread_local CallState* t_call = nullptr;

// Idle workers wait for their next job; a busy one is in nobody's list. Never destroyed: its
// threads outlive the module's static destructors (the process ends with them waiting).
class Workers {
public:
    static Workers& get() {
        static Workers* w = [] {
            auto* p = new Workers;
            // A fork (os.fork, a DataLoader's worker processes) copies the lists but no thread: the
            // child forgets the workers (they are leaked there, a few hundred bytes) and starts its
            // own. The list's lock is held across the fork so that the child's copy is consistent.
            pthread_atfork([] { get().mutex_.lock(); }, [] { get().mutex_.unlock(); },
                           [] {
                               Workers& w = get();
                               w.idle_.clear();
                               w.mutex_.unlock();
                           });
            return p;
        }();
        return *w;
    }

    void run(std::function<void()> job, std::function<void()> done) {
        Worker* w = nullptr;
        {
            std::lock_guard<std::mutex> lk(mutex_);
            if (!idle_.empty()) {
                w = idle_.back();
                idle_.pop_back();
            }
        }
        if (!w) {
            w = new Worker;
            std::thread([this, w] { loop(w); }).detach();
        }
        {
            std::lock_guard<std::mutex> lk(w->m);
            w->job = std::move(job);
            w->done = std::move(done);
        }
        w->cv.notify_one();
    }

private:
    struct Worker {
        std::mutex m;
        std::condition_variable cv;
        std::function<void()> job, done;
    };

    void loop(Worker* w) {
        for (;;) {
            std::function<void()> job, done;
            {
                std::unique_lock<std::mutex> lk(w->m);
                w->cv.wait(lk, [&] { return static_cast<bool>(w->job); });
                job = std::move(w->job);
                done = std::move(w->done);
                w->job = nullptr;
                w->done = nullptr;
            }
            job();
            job = nullptr;  // its captures go before the caller is told
            {
                std::lock_guard<std::mutex> lk(mutex_);
                idle_.push_back(w);
            }
            done();
        }
    }

    std::mutex mutex_;
    std::vector<Worker*> idle_;
};
}  // namespace

CallState* current_call() { return t_call; }

void set_current_call(CallState* s) {
    t_call = s;
    set_progress_observer(s);
}

void run_on_worker(std::function<void()> job, std::function<void()> done) {
    Workers::get().run(std::move(job), std::move(done));
}

}  // namespace nlos::pyglue

#include "core/threads.h"

#include "core/error.h"
#include "core/fft.h"

namespace nlos {

ThreadLimit::ThreadLimit(int threads) : threads_(threads > 0 ? threads : 0) {
    previous_fft_threads_ = fft_threads();
    fft_init_threads(threads_);
    if (threads_ > 0)
        tbb_ = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads_);
}

ThreadLimit::~ThreadLimit() { fft_init_threads(previous_fft_threads_); }

void check_thread_count(int threads) {
    if (threads < 0) throw InputError("--threads", "must be >= 0");
}

std::size_t thread_slots() { return static_cast<std::size_t>(tbb::this_task_arena::max_concurrency()); }

}  // namespace nlos

#include "core/progress.h"

#include <cstdio>

#include "core/format.h"

namespace nlos {

namespace {
thread_local ProgressObserver* t_observer = nullptr;
}

void set_progress_observer(ProgressObserver* o) { t_observer = o; }

Progress::Progress(std::string label, std::size_t total, bool quiet)
    : label_(std::move(label)), total_(total), quiet_(quiet), observer_(t_observer) {
    if (observer_) observer_->started(label_, total_);
}

Progress::~Progress() { finish(); }

void Progress::advance(std::size_t n) {
    std::size_t d = done_.fetch_add(n) + n;
    if (observer_) observer_->advanced(d);
    if (quiet_) return;
    double t = timer_.seconds();
    if (t - last_ < 0.5 && d < total_) return;
    std::unique_lock<std::mutex> lock(m_, std::try_to_lock);
    if (!lock.owns_lock()) return;
    last_ = t;
    double frac = total_ ? static_cast<double>(d) / total_ : 1.0;
    double eta = frac > 0 ? t * (1 - frac) / frac : 0;
    std::fprintf(stderr, "\r%s: %5.1f%%  %s elapsed, ~%s left   ", label_.c_str(), 100 * frac,
                 format_seconds(t).c_str(), format_seconds(eta).c_str());
    std::fflush(stderr);
    printed_ = true;
}

void Progress::finish() {
    if (printed_ && !quiet_) {
        std::fprintf(stderr, "\r%*s\r", 70, "");
        std::fflush(stderr);
    }
    printed_ = false;
}

}  // namespace nlos

#include "core/progress.h"

#include <cstdio>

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

std::string format_seconds(double s) {
    char b[32];
    if (s < 1)
        std::snprintf(b, sizeof b, "%.0f ms", s * 1e3);
    else if (s < 120)
        std::snprintf(b, sizeof b, "%.2f s", s);
    else
        std::snprintf(b, sizeof b, "%.1f min", s / 60);
    return b;
}

std::string format_bytes(double x) {
    char b[32];
    if (x >= 1024.0 * 1024 * 1024)
        std::snprintf(b, sizeof b, "%.2f GiB", x / (1024.0 * 1024 * 1024));
    else
        std::snprintf(b, sizeof b, "%.1f MiB", x / (1024.0 * 1024));
    return b;
}

}  // namespace nlos

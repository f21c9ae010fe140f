// The Python module's definition of nlos::Progress (core/progress.h), in place of core/progress.cpp:
// the same stderr output when not quiet, plus what a Python call needs from the library's long
// loops, which all advance a Progress: each advance is reported to the call that constructed the
// Progress (python/src/call.h), and advance() throws CallCancelled once that call is cancelled
// (Ctrl-C), so the library unwinds and stops.
//
// Because this file defines every symbol of core/progress.cpp (the Progress members,
// format_seconds, format_bytes), the linker never takes that object out of libnlos_core.a; if
// core/progress.cpp gains a symbol this file lacks, linking the module fails with duplicate
// symbols rather than silently mixing the two. The lasting fix is an observer hook in core/
// (see docs/python.md, "What the library should provide").
#include <cstdio>
#include <mutex>
#include <unordered_map>

#include "core/progress.h"
#include "python/src/call.h"

namespace nlos::pyglue {

namespace {
thread_local CallState* t_call = nullptr;

std::mutex& registry_mutex() {
    static std::mutex m;
    return m;
}
std::unordered_map<const Progress*, CallState*>& registry() {
    static std::unordered_map<const Progress*, CallState*> r;
    return r;
}
CallState* call_of(const Progress* p) {
    std::lock_guard<std::mutex> lk(registry_mutex());
    auto it = registry().find(p);
    return it == registry().end() ? nullptr : it->second;
}
}  // namespace

CallState* current_call() { return t_call; }
void set_current_call(CallState* s) { t_call = s; }

}  // namespace nlos::pyglue

namespace nlos {

Progress::Progress(std::string label, std::size_t total, bool quiet)
    : label_(std::move(label)), total_(total), quiet_(quiet) {
    if (pyglue::CallState* s = pyglue::current_call()) {
        {
            std::lock_guard<std::mutex> lk(pyglue::registry_mutex());
            pyglue::registry()[this] = s;
        }
        {
            std::lock_guard<std::mutex> lk(s->label_mutex);
            s->label = label_;
        }
        s->done = 0;
        s->total = total_;
        s->stage.fetch_add(1);
        if (s->cancel) {
            std::lock_guard<std::mutex> lk(pyglue::registry_mutex());
            pyglue::registry().erase(this);
            throw pyglue::CallCancelled();
        }
    }
}

Progress::~Progress() {
    finish();
    std::lock_guard<std::mutex> lk(pyglue::registry_mutex());
    pyglue::registry().erase(this);
}

void Progress::advance(std::size_t n) {
    std::size_t d = done_.fetch_add(n) + n;
    if (pyglue::CallState* s = pyglue::call_of(this)) {
        s->done = d;
        if (s->cancel) throw pyglue::CallCancelled();
    }
    // From here on, core/progress.cpp's stderr output.
    if (quiet_) return;
    double t = timer_.seconds();
    if (t - last_ < 0.5 && d < total_) return;
    std::unique_lock<std::mutex> lock(m_, std::try_to_lock);
    if (!lock.owns_lock()) return;
    last_ = t;
    double frac = total_ ? static_cast<double>(d) / total_ : 1.0;
    double eta = frac > 0 ? t * (1 - frac) / frac : 0;
    std::fprintf(stderr, "\r%s: %5.1f%%  %s elapsed, ~%s left   ", label_.c_str(), 100 * frac, format_seconds(t).c_str(),
                 format_seconds(eta).c_str());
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
    if (s < 1) std::snprintf(b, sizeof b, "%.0f ms", s * 1e3);
    else if (s < 120) std::snprintf(b, sizeof b, "%.2f s", s);
    else std::snprintf(b, sizeof b, "%.1f min", s / 60);
    return b;
}

std::string format_bytes(double x) {
    char b[32];
    if (x >= 1024.0 * 1024 * 1024) std::snprintf(b, sizeof b, "%.2f GiB", x / (1024.0 * 1024 * 1024));
    else std::snprintf(b, sizeof b, "%.1f MiB", x / (1024.0 * 1024));
    return b;
}

}  // namespace nlos

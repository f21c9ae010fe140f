// Progress on stderr (at most a few updates a second, suppressible) and run statistics.
#pragma once
#include <atomic>
#include <chrono>
#include <mutex>
#include <string>

namespace nlos {

class Timer {
public:
    Timer() : t0_(std::chrono::steady_clock::now()) {}
    double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }
    void reset() { t0_ = std::chrono::steady_clock::now(); }

private:
    std::chrono::steady_clock::time_point t0_;
};

// Watches the Progress objects constructed on one thread (the Python module's calls: progress
// callbacks and Ctrl-C). started() when one is constructed, advanced() on each advance, from
// whichever thread advances it; either may throw to stop the work (the library unwinds as from any
// exception).
class ProgressObserver {
public:
    virtual ~ProgressObserver() = default;
    virtual void started(const std::string& label, std::size_t total) = 0;
    virtual void advanced(std::size_t done) = 0;
};

// The observer of the Progress objects this thread constructs from now on (null: none).
void set_progress_observer(ProgressObserver* o);

class Progress {
public:
    Progress(std::string label, std::size_t total, bool quiet);
    ~Progress();
    // Thread-safe; prints when enough time has passed since the last print.
    void advance(std::size_t n = 1);
    void finish();  // clears the progress line

private:
    std::string label_;
    std::size_t total_;
    bool quiet_;
    ProgressObserver* observer_;  // this thread's at construction
    std::atomic<std::size_t> done_{0};
    std::mutex m_;
    Timer timer_;
    double last_ = -1;
    bool printed_ = false;
};

}  // namespace nlos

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
    double seconds() const {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    }
    void reset() { t0_ = std::chrono::steady_clock::now(); }

private:
    std::chrono::steady_clock::time_point t0_;
};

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
    std::atomic<std::size_t> done_{0};
    std::mutex m_;
    Timer timer_;
    double last_ = -1;
    bool printed_ = false;
};

// "12.3 s" / "850 ms"; "1.25 GiB" / "512 MiB"
std::string format_seconds(double s);
std::string format_bytes(double b);

}  // namespace nlos

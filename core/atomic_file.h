// Output files are written to a temporary name beside the target and renamed on commit(),
// so a failed run leaves nothing half-written.
#pragma once
#include <string>

namespace nlos {

// A temporary file that must not outlive the run: removed by the destructor unless release()d,
// and by the signal handlers of install_signal_cleanup() if the process is interrupted first.
class TempFile {
public:
    explicit TempFile(std::string path);
    ~TempFile();
    TempFile(const TempFile&) = delete;
    TempFile& operator=(const TempFile&) = delete;
    const std::string& path() const { return path_; }
    void release();  // the file was renamed into place (or never made): nothing to remove

private:
    std::string path_;
    int slot_ = -1;
};

// SIGINT, SIGTERM and SIGHUP remove every live TempFile (so an interrupted render, reconstruction
// or dataset leaves no partial output), then end the process by the same signal (exit status
// 128 + signal number in a shell). Async-signal-safe: the handler only unlinks and writes.
void install_signal_cleanup();

class AtomicOutput {
public:
    // Throws InputError if the target's directory does not exist or is not writable.
    explicit AtomicOutput(const std::string& target);
    ~AtomicOutput();  // removes the temporary file unless committed
    AtomicOutput(const AtomicOutput&) = delete;
    AtomicOutput& operator=(const AtomicOutput&) = delete;
    const std::string& temp_path() const { return temp_; }
    const std::string& target() const { return target_; }
    void commit();

private:
    std::string target_, temp_;
    TempFile guard_;
    bool committed_ = false;
};

// Throws InputError naming `path` if a file could not be created there (missing directory,
// no permission, a directory in the way). Creates nothing.
void check_output_path(const std::string& path);

}  // namespace nlos

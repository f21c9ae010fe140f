// Output files are written to a temporary name beside the target and renamed on commit(),
// so a failed run leaves nothing half-written.
#pragma once
#include <string>

namespace nlos {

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
    bool committed_ = false;
};

// Throws InputError naming `path` if a file could not be created there (missing directory,
// no permission, a directory in the way). Creates nothing.
void check_output_path(const std::string& path);

}  // namespace nlos

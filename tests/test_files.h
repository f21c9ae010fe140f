// Files tests write: a scratch folder removed when it goes out of scope, and whole-file bytes.
#pragma once
#include <unistd.h>

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>
#include <vector>

namespace nlos::test {

// <tmp>/nlos_<tag>_<pid>, created on first use and left in place (for a folder kept to inspect
// after a failure; otherwise use ScratchDir). The pid keeps test processes run in parallel apart.
inline std::string scratch_dir(const std::string& tag) {
    auto p = std::filesystem::temp_directory_path() / ("nlos_" + tag + "_" + std::to_string(::getpid()));
    std::filesystem::create_directories(p);
    return p.string();
}

// The folder scratch_dir(tag), removed with all it holds on destruction, also when a failed
// REQUIRE ends the test case early. A process holds one ScratchDir per tag at a time.
class ScratchDir {
public:
    explicit ScratchDir(const std::string& tag) : path_(scratch_dir(tag)) {}
    ~ScratchDir() {
        std::error_code ec;
        std::filesystem::remove_all(path_, ec);
    }
    ScratchDir(const ScratchDir&) = delete;
    ScratchDir& operator=(const ScratchDir&) = delete;
    const std::string& path() const { return path_; }
    // The path of `name` inside the folder.
    std::string operator/(const std::string& name) const { return path_ + "/" + name; }

private:
    std::string path_;
};

inline std::vector<char> slurp_bytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::vector<char>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

inline void spit_bytes(const std::string& path, const std::vector<char>& b) {
    std::ofstream(path, std::ios::binary | std::ios::trunc).write(b.data(), static_cast<std::streamsize>(b.size()));
}

}  // namespace nlos::test

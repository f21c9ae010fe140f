// Running the nlos executable (NLOS_EXE) from a test: a scratch folder per test process and a
// runner that returns the exit code with what the command printed.
#pragma once
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace nlos::test {

// <tmp>/nlos_<tag>_<pid>, created on first use.
inline std::string scratch_dir(const std::string& tag) {
    auto p = std::filesystem::temp_directory_path() / ("nlos_" + tag + "_" + std::to_string(::getpid()));
    std::filesystem::create_directories(p);
    return p.string();
}

inline std::string slurp(const std::string& path) {
    std::ifstream f(path);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

struct CliRun {
    int code;          // exit code (-1 if the process did not exit normally)
    std::string out;   // stdout
    std::string err;   // stderr
};

// Runs `nlos <args>` with stdout and stderr captured in files under `dir`.
inline CliRun run_cli(const std::string& args, const std::string& dir) {
    std::string o = dir + "/stdout.txt", e = dir + "/stderr.txt";
    std::string cmd = std::string(NLOS_EXE) + " " + args + " > " + o + " 2> " + e;
    int st = std::system(cmd.c_str());
    return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, slurp(o), slurp(e)};
}

}  // namespace nlos::test

// Running the nlos executable (NLOS_EXE) from a test: a runner that returns the exit code with what
// the command printed, and the check of a refused input (scratch folders for its files: test_files.h).
#pragma once
#include <sys/wait.h>
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string>

#include "test_files.h"

namespace nlos::test {

inline std::string slurp(const std::string& path) {
    std::ifstream f(path);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

struct CliRun {
    int code;         // exit code (-1 if the process did not exit normally)
    std::string out;  // stdout
    std::string err;  // stderr
};

// Runs `nlos <args>` with stdout and stderr captured in files under `dir`.
inline CliRun run_cli(const std::string& args, const std::string& dir) {
    std::string o = dir + "/stdout.txt", e = dir + "/stderr.txt";
    std::string cmd = std::string(NLOS_EXE) + " " + args + " > " + o + " 2> " + e;
    int st = std::system(cmd.c_str());
    return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, slurp(o), slurp(e)};
}

// Bad input as the commands report it: exit code 2 and one line on stderr, "error: ...", holding
// every one of `needles`.
inline void check_input_error(const CliRun& r, std::initializer_list<std::string> needles) {
    INFO("stderr: " << r.err);
    CHECK(r.code == 2);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK(r.err.rfind("error: ", 0) == 0);
    for (const std::string& n : needles) CHECK(r.err.find(n) != std::string::npos);
}

}  // namespace nlos::test

// The runner: each mutant loaded in a forked child, so that a crash is a signal and a hang a timeout. Part of the fuzz test
// (tests/test_cli_fuzz.cpp; see its opening comment).
#pragma once
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>

#include "core/error.h"
#include "kinds.h"
#include "oracle.h"

namespace nlos::fuzz {

struct Result {
    int outcome = -1;  // Outcome, or -1
    int signal = 0;    // killed by this signal
    bool timeout = false;
};

inline Result run_child(const Seed& seed, const std::string& path, const Capture* seed_capture, int timeout_s) {
    pid_t pid = fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
        int devnull = ::open("/dev/null", O_WRONLY);
        if (devnull >= 0) {
            ::dup2(devnull, 1);
            ::dup2(devnull, 2);
        }
        ::alarm(static_cast<unsigned>(timeout_s));
        int code = kFailed;
        try {
            code = holds_file(seed, path, seed_capture) ? kLoaded : kMismatch;
        } catch (const InputError&) { code = kInputError; } catch (...) {
            code = kFailed;
        }
        ::_exit(code);
    }
    int st = 0;
    waitpid(pid, &st, 0);
    Result r;
    if (WIFEXITED(st))
        r.outcome = WEXITSTATUS(st);
    else if (WIFSIGNALED(st)) {
        r.signal = WTERMSIG(st);
        r.timeout = r.signal == SIGALRM;
    }
    return r;
}

inline std::string describe(const Result& r) {
    if (r.timeout) return "hang (timeout)";
    if (r.signal) return "crash (signal " + std::to_string(r.signal) + ")";
    switch (r.outcome) {
        case kFailed: return "exit 1 (an exception that is not an InputError)";
        case kMismatch: return "loaded, but holds other data than its file";
        default: return "exit " + std::to_string(r.outcome);
    }
}

}  // namespace nlos::fuzz

// An interrupted process leaves no partial output: TempFile's signal cleanup (core/atomic_file.h)
// in a child process that is interrupted while its temporaries exist, and the nlos commands
// interrupted mid-run (render, recon) leaving neither their outputs nor temporaries.
#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "cli_run.h"
#include "core/atomic_file.h"

using namespace nlos;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> listing(const std::string& dir) {
    std::vector<std::string> out;
    for (auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
}

}  // namespace

TEST_CASE("a signal removes the live temporaries and ends the process by that signal", "[signals]") {
    const test::ScratchDir scratch("signals_unit");
    const std::string& dir = scratch.path();
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
        std::string a = dir + "/a.h5", kept = dir + "/kept.h5";
        pid_t pid = fork();
        REQUIRE(pid >= 0);
        if (pid == 0) {
            install_signal_cleanup();
            AtomicOutput committed(kept);
            std::ofstream(committed.temp_path()) << "done";
            committed.commit();  // committed: must survive
            AtomicOutput out(a);
            std::ofstream(out.temp_path()) << "partial";
            TempFile extra(out.temp_path() + ".png");
            std::ofstream(extra.path()) << "partial";
            ::raise(sig);
            ::_exit(0);  // not reached: the handler ends the process by the signal
        }
        int st = 0;
        REQUIRE(waitpid(pid, &st, 0) == pid);
        INFO("signal " << sig);
        CHECK(WIFSIGNALED(st));
        CHECK(WTERMSIG(st) == sig);
        CHECK(listing(dir) == std::vector<std::string>{"kept.h5"});
        fs::remove(kept);
    }
}

TEST_CASE("interrupted nlos commands leave no output behind", "[signals][cli]") {
    const test::ScratchDir scratch("signals_cli"), info_dir("signals_cli_info");
    const std::string& dir = scratch.path();
    // A render that takes several seconds (64 x 64 points, 16384 paths each).
    std::string cfg = dir + "/slow.json";
    std::ofstream(cfg) << R"({"scene": ")" << NLOS_SOURCE_DIR << R"(/scenes/stock/letter4.gltf",
        "scan": {"type": "confocal", "sensor_grid": [64, 64]},
        "time": {"bins": 512, "bin_width_ps": 32},
        "render": {"samples_per_point": 16384, "seed": 3}})";
    auto interrupt_after = [&](const std::vector<std::string>& args, double seconds, int sig) {
        pid_t pid = fork();
        REQUIRE(pid >= 0);
        if (pid == 0) {
            std::vector<char*> argv;
            std::string exe = NLOS_EXE;
            argv.push_back(exe.data());
            std::vector<std::string> copy = args;
            for (auto& s : copy) argv.push_back(s.data());
            argv.push_back(nullptr);
            std::freopen((info_dir / "stderr.txt").c_str(), "w", stderr);
            ::execv(exe.c_str(), argv.data());
            ::_exit(127);
        }
        std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
        ::kill(pid, sig);
        int st = 0;
        waitpid(pid, &st, 0);
        return st;
    };
    SECTION("render, SIGINT while tracing") {
        int st = interrupt_after({"render", cfg, "-o", dir + "/out.h5", "--quiet"}, 1.0, SIGINT);
        CHECK(WIFSIGNALED(st));
        CHECK(WTERMSIG(st) == SIGINT);
        CHECK(listing(dir) == std::vector<std::string>{"slow.json"});
    }
    SECTION("render, SIGTERM at a range of moments, including while the file is written") {
        // A smaller render (about 1.2 s here, 0.3 s of it writing 32 MiB) killed at moments spread
        // over its run: whatever the moment, the folder holds the complete output or nothing.
        std::string small = dir + "/small.json";
        std::ofstream(small) << R"({"scene": ")" << NLOS_SOURCE_DIR << R"(/scenes/stock/letter4.gltf",
            "scan": {"type": "confocal", "sensor_grid": [64, 64]}, "time": {"bins": 2048, "bin_width_ps": 8},
            "render": {"samples_per_point": 256, "seed": 3}})";
        for (double t : {0.1, 0.3, 0.5, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.4}) {
            int st = interrupt_after({"render", small, "-o", dir + "/out.h5", "--quiet"}, t, SIGTERM);
            auto files = listing(dir);
            INFO("killed after " << t << " s");
            if (WIFSIGNALED(st)) {
                CHECK(WTERMSIG(st) == SIGTERM);
                CHECK(files == std::vector<std::string>{"slow.json", "small.json"});
            } else {
                CHECK(WEXITSTATUS(st) == 0);  // finished first: the whole file is there
                CHECK(files == std::vector<std::string>{"out.h5", "slow.json", "small.json"});
                CHECK(test::run_cli("info " + dir + "/out.h5", info_dir.path()).code == 0);
                fs::remove(dir + "/out.h5");
            }
        }
    }
}

// `nlos dataset` end to end: bad configs fail before rendering; a one-process run, a shard pair,
// a single regenerated item, an interrupted and resumed run and (when built with MPI) 2-rank runs
// give byte-identical captures and scenes.
#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "tests/cli_run.h"
#include "tests/test_captures.h"

namespace fs = std::filesystem;
using nlos::test::run_cli;
using nlos::test::ScratchDir;
using nlos::test::slurp;

namespace {

// Four tiny items of two families with drawn poses, sample counts and photon budgets.
nlohmann::json tiny_config() {
    nlohmann::json j = nlos::test::tiny_dataset_config("tiny", 4);
    j["capture"]["sensor"]["photons_per_point"]["range"] = {0, 1000};
    return j;
}

std::string write_config(const std::string& dir, const std::string& name, const nlohmann::json& j) {
    std::string p = dir + "/" + name;
    std::ofstream(p) << j.dump(2);
    return p;
}

std::string item(const std::string& out, int i, const std::string& ext) {
    return out + "/items/item_00000" + std::to_string(i) + ext;
}

bool same_bytes(const std::string& a, const std::string& b) {
    return fs::exists(a) && fs::exists(b) && slurp(a) == slurp(b);
}

// Every item's capture and scene in `b` are byte-identical to those in `a`.
void require_identical(const std::string& a, const std::string& b, int items = 4) {
    for (int i = 0; i < items; ++i) {
        INFO("item " << i << " of " << b);
        REQUIRE(same_bytes(item(a, i, ".h5"), item(b, i, ".h5")));
        REQUIRE(same_bytes(item(a, i, ".gltf"), item(b, i, ".gltf")));
    }
}

nlohmann::json read_json(const std::string& p) { return nlohmann::json::parse(slurp(p)); }

// A run of `cfg` killed by SIGTERM or SIGINT (once its first item is complete) leaves no
// temporaries and resumes to the bytes of the complete run in A.
void check_killed_runs_resume(const std::string& cfg, const std::string& dir, const std::string& A) {
    for (int sig : {SIGTERM, SIGINT}) {
        const std::string K = dir + "/K" + std::to_string(sig);
        pid_t pid = fork();
        REQUIRE(pid >= 0);
        if (pid == 0) {
            std::string exe = NLOS_EXE, a1 = "dataset", a3 = "-o", a5 = "-q", a6 = "--threads", a7 = "1";
            std::string c = cfg, o = K;
            char* argv[] = {exe.data(), a1.data(), c.data(),  a3.data(), o.data(),
                            a5.data(),  a6.data(), a7.data(), nullptr};
            ::execv(exe.c_str(), argv);
            ::_exit(127);
        }
        // Interrupt once the first item is complete (its sidecar exists), in the middle of the rest.
        auto t0 = std::chrono::steady_clock::now();
        while (!fs::exists(item(K, 0, ".json")) && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        ::kill(pid, sig);
        int st = 0;
        REQUIRE(waitpid(pid, &st, 0) == pid);
        INFO("signal " << sig);
        if (WIFSIGNALED(st)) {
            CHECK(WTERMSIG(st) == sig);
        } else {
            CHECK(WEXITSTATUS(st) == 0);  // it finished before the signal came: nothing to resume
        }
        for (auto& e : fs::recursive_directory_iterator(K))
            CHECK(e.path().filename().string().find(".tmp") == std::string::npos);
        REQUIRE(run_cli("dataset " + cfg + " -o " + K + " -q", dir).code == 0);
        CHECK(read_json(K + "/summary.json")["complete"] == 4);
        require_identical(A, K);
    }
}

#ifdef NLOS_MPIEXEC
// 2 MPI ranks, items over ranks and scan points over ranks, give the bytes of the run in A.
void check_mpi_runs(const std::string& cfg, const std::string& dir, const std::string& A) {
    const std::string mpi =
        std::string("OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 ") + NLOS_MPIEXEC + " -np 2 " + NLOS_EXE;
    const std::string E = dir + "/E", F = dir + "/F";
    auto sh = [&](const std::string& args) {
        std::string cmd = mpi + " " + args + " > " + dir + "/mpi_out.txt 2> " + dir + "/mpi_err.txt";
        int st = std::system(cmd.c_str());
        int code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
        if (code != 0) UNSCOPED_INFO(args << ": exit " << code << ", stderr: " << slurp(dir + "/mpi_err.txt"));
        return code;
    };
    REQUIRE(sh("dataset " + cfg + " -o " + E + " --threads 1 -q") == 0);
    nlohmann::json se = read_json(E + "/summary.json");
    CHECK(se["complete"] == 4);
    CHECK(se["last_run"]["processes"] == "2 MPI ranks");
    CHECK(se["last_run"]["rendered"] == 4);
    require_identical(A, E);
    // Split over scan points, interrupted by --limit (all ranks stop together) and resumed.
    REQUIRE(sh("dataset " + cfg + " -o " + F + " --threads 1 --split-points --limit 2 -q") == 0);
    CHECK(read_json(F + "/summary.json")["last_run"]["left"] == 2);
    REQUIRE(sh("dataset " + cfg + " -o " + F + " --threads 1 --split-points -q") == 0);
    CHECK(read_json(F + "/summary.json")["complete"] == 4);
    CHECK(read_json(F + "/summary.json")["last_run"]["skipped"] == 2);
    require_identical(A, F);
}
#endif

}  // namespace

TEST_CASE("bad dataset configs fail with exit 2 before anything is rendered", "[cli][dataset]") {
    const ScratchDir scratch("dataset_bad");
    const std::string& dir = scratch.path();
    fs::create_directories(dir + "/empty_models");
    struct Case {
        std::string name, patch, field;
    };
    std::vector<Case> cases = {
        {"inverted", R"([{"op": "replace", "path": "/families/1/width", "value": [0.3, 0.1]}])", "families[1]: width"},
        {"nofit", R"([{"op": "replace", "path": "/families/1/depth", "value": [0.1, 1.0]}])", "families[1]: depth"},
        {"models",
         R"([{"op": "replace", "path": "/families/0", "value": {"family": "models", "folder": "empty_models"}}])",
         "families[0]: folder"},
        {"unknown", R"([{"op": "add", "path": "/families/0/colour", "value": 1}])", "families[0]: colour"},
        {"capture_range",
         R"([{"op": "replace", "path": "/capture/sensor/photons_per_point", "value": {"range": [5, 1]}}])",
         "capture.sensor.photons_per_point.range"},
        {"capture_extreme",
         R"([{"op": "replace", "path": "/capture/sensor/photons_per_point", "value": {"range": [-5, 1]}}])",
         "capture: sensor.photons_per_point"},
        // Each end is valid alone; the combination drawn for some item is not (fixed seed).
        {"combination",
         R"([{"op": "replace", "path": "/capture/sensor", "value": {"photons_per_point": {"choice": [0, 100]},
                                                                                  "ambient_per_bin": {"range": [0, 0.01]}}}])",
         "capture (item "},
        {"family", R"([{"op": "replace", "path": "/families/0/family", "value": "clouds"}])", "families[0]: family"},
        {"room",
         R"([{"op": "replace", "path": "/families/0", "value": {"family": "room", "near": [0.5, 1.5], "far": 2.5}}])",
         "families[0]: far"},
    };
    for (const Case& c : cases) {
        INFO(c.name);
        nlohmann::json j = tiny_config().patch(nlohmann::json::parse(c.patch));
        j["output_dir"] = "out_" + c.name;
        std::string cfg = write_config(dir, c.name + ".json", j);
        auto r = run_cli("dataset " + cfg + " -q", dir);
        CHECK(r.code == 2);
        CHECK(r.err.find(c.field) != std::string::npos);
        CHECK(r.err.find(c.name + ".json") != std::string::npos);
        CHECK_FALSE(fs::exists(dir + "/out_" + c.name));  // nothing written, not even the folder
    }
    auto r = run_cli("dataset " + write_config(dir, "shard.json", tiny_config()) + " --shard 2/2", dir);
    CHECK(r.code == 2);
    CHECK(r.err.find("--shard") != std::string::npos);
}

TEST_CASE("dataset runs are deterministic: shards, regeneration, resume, MPI", "[cli][dataset]") {
    const ScratchDir scratch("dataset_runs");
    const std::string& dir = scratch.path();
    std::string cfg = write_config(dir, "tiny.json", tiny_config());
    const std::string A = dir + "/A";

    auto r = run_cli("dataset " + cfg + " -o " + A + " --threads 2 -q", dir);
    REQUIRE(r.code == 0);
    nlohmann::json sum = read_json(A + "/summary.json");
    CHECK(sum["complete"] == 4);
    // Catch reruns this part before each section: the first time renders, later times skip.
    CHECK(sum["last_run"]["rendered"].get<int>() + sum["last_run"]["skipped"].get<int>() == 4);
    std::ifstream man(A + "/manifest.jsonl");
    std::string line;
    int n = 0;
    while (std::getline(man, line)) {
        nlohmann::json row = nlohmann::json::parse(line);
        CHECK(row["item"] == n);
        CHECK(fs::exists(A + "/" + row["files"]["capture"].get<std::string>()));
        CHECK(row["timing"]["render_seconds"].get<double>() >= 0);
        CHECK(row.contains("params"));
        CHECK(row["objects"].size() >= 1);
        ++n;
    }
    CHECK(n == 4);

    SECTION("a shard pair with one thread each gives the same bytes") {
        const std::string B = dir + "/B";
        REQUIRE(run_cli("dataset " + cfg + " -o " + B + " --shard 0/2 --threads 1 -q", dir).code == 0);
        CHECK(read_json(B + "/summary.json")["complete"] == 2);
        REQUIRE(run_cli("dataset " + cfg + " -o " + B + " --shard 1/2 --threads 1 -q", dir).code == 0);
        CHECK(read_json(B + "/summary.json")["complete"] == 4);
        require_identical(A, B);
        // The manifest rebuilt alone lists the same items with the same parameters.
        fs::remove(B + "/manifest.jsonl");
        REQUIRE(run_cli("dataset " + cfg + " -o " + B + " --manifest-only -q", dir).code == 0);
        std::ifstream ma(A + "/manifest.jsonl"), mb(B + "/manifest.jsonl");
        std::string la, lb;
        int rows = 0;
        while (std::getline(ma, la) && std::getline(mb, lb)) {
            auto ja = nlohmann::json::parse(la), jb = nlohmann::json::parse(lb);
            CHECK(ja["item"] == jb["item"]);
            CHECK(ja["params"] == jb["params"]);
            CHECK(ja["objects"] == jb["objects"]);
            CHECK(ja["capture_config"] == jb["capture_config"]);
            ++rows;
        }
        CHECK(rows == 4);
    }
    SECTION("--check draws every item and writes nothing") {
        auto c = run_cli("dataset " + cfg + " -o " + dir + "/G --check", dir);
        CHECK(c.code == 0);
        CHECK(c.out.find("4 items") != std::string::npos);
        CHECK_FALSE(fs::exists(dir + "/G"));
    }
    SECTION("one item regenerated alone gives the same bytes") {
        const std::string C = dir + "/C";
        REQUIRE(run_cli("dataset " + cfg + " -o " + C + " --item 2 -q", dir).code == 0);
        CHECK(same_bytes(item(A, 2, ".h5"), item(C, 2, ".h5")));
        CHECK(same_bytes(item(A, 2, ".gltf"), item(C, 2, ".gltf")));
        CHECK_FALSE(fs::exists(item(C, 1, ".h5")));
        // Rerun without --force: nothing to do.
        REQUIRE(run_cli("dataset " + cfg + " -o " + C + " --item 2 -q", dir).code == 0);
        CHECK(read_json(C + "/summary.json")["last_run"]["skipped"] == 1);
    }
    SECTION("an interrupted run resumes without redoing finished items") {
        const std::string D = dir + "/D";
        REQUIRE(run_cli("dataset " + cfg + " -o " + D + " --limit 2 -q", dir).code == 0);
        nlohmann::json s1 = read_json(D + "/summary.json");
        CHECK(s1["complete"] == 2);
        CHECK(s1["last_run"]["left"] == 2);
        auto t0 = fs::last_write_time(item(D, 0, ".h5")), t1 = fs::last_write_time(item(D, 1, ".json"));
        // What a crash while writing item 2 leaves: a truncated capture, a temporary file, no sidecar.
        {
            std::string full = slurp(item(A, 2, ".h5"));
            std::ofstream(item(D, 2, ".h5"), std::ios::binary) << full.substr(0, full.size() / 2);
            std::ofstream(D + "/items/.item_000002.h5.tmp999") << "partial";
        }
        REQUIRE(run_cli("dataset " + cfg + " -o " + D + " -q", dir).code == 0);
        nlohmann::json s2 = read_json(D + "/summary.json");
        CHECK(s2["last_run"]["rendered"] == 2);
        CHECK(s2["last_run"]["skipped"] == 2);
        CHECK(s2["complete"] == 4);
        CHECK(fs::last_write_time(item(D, 0, ".h5")) == t0);
        CHECK(fs::last_write_time(item(D, 1, ".json")) == t1);
        CHECK_FALSE(fs::exists(D + "/items/.item_000002.h5.tmp999"));
        require_identical(A, D);
        // A complete-looking item whose capture was damaged afterwards is redone.
        fs::resize_file(item(D, 3, ".h5"), 100);
        REQUIRE(run_cli("dataset " + cfg + " -o " + D + " -q", dir).code == 0);
        CHECK(read_json(D + "/summary.json")["last_run"]["rendered"] == 1);
        require_identical(A, D);
    }
    SECTION("a run killed by SIGTERM or SIGINT leaves no temporaries and resumes to the same bytes") {
        check_killed_runs_resume(cfg, dir, A);
    }
#ifdef NLOS_MPIEXEC
    SECTION("2 MPI ranks, items over ranks and scan points over ranks, give the same bytes") {
        check_mpi_runs(cfg, dir, A);
    }
#endif
}

// Fuzz corpus: every input kind the tools read, mutated by a seeded mutator, must either load
// (exit 0) holding what its file holds, or be refused as bad input (InputError, exit 2) — never a
// crash, a hang, another exception (exit 1) or a quiet wrong answer.
//
// Seeds (written here, valid): tal HDF5 captures (time domain confocal, also chunked + gzip in the
// latest file format, and exhaustive, Fourier domain), a Zaragoza HDF5 capture, LCT and f-k MATLAB
// captures (compressed, and one uncompressed), an .npz of named arrays (a paired capture, deflated
// and stored members, ZIP64 fields), a reconstructed volume, a glTF scene and a GLB, a render
// config, a dataset config and a
// ground-truth JSON. Mutations: bit flips, byte spans overwritten, truncation at a random offset,
// spans deleted or inserted, 32/64-bit "interesting" integers written over headers; for HDF5 files
// datasets deleted, retyped, given huge / zero / swapped dimensions, never-written storage, NaN/Inf
// values, unknown keys; for JSON (configs, glTF, the GLB's JSON chunk) keys deleted, values retyped,
// huge / negative / non-finite numbers, arrays reversed, unknown keys; for the uncompressed MATLAB
// file its dimensions and class.
//
// Each mutant is loaded in a forked child (the loaders the commands use; a child of a process that
// never started TBB), so a crash is a signal and a hang a timeout, both failures. A loaded mutant is
// checked against an independent read of its file: raw HDF5 / matio reads of the arrays, the glTF
// JSON's material factors, the config's own values. A sample of mutants also goes through the
// `nlos convert` command: exit 0 or 2, and the output exists exactly when it succeeded, with no
// temporary left. Failing mutants are copied to <scratch>/failures for minimising; minimised ones
// that once failed live in tests/fuzz_regressions/ and are checked on every run (each must exit 2).
//
// Budget: NLOS_FUZZ_MUTANTS (default 2400) within 120 s; NLOS_FUZZ_SEED varies the sequence.
//
// The parts live in tests/fuzz/: kinds.h (the input kinds and seed records), seeds.h (the seed
// writers), mutators.h (the four mutators), oracle.h (the independent reads a loaded mutant is
// checked against), runner.h (the forked child per mutant); this file holds the test cases.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <hdf5.h>
#include <matio.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/metrics.h"
#include "cli_run.h"
#include "core/capture_arrays.h"
#include "core/capture_io.h"
#include "core/error.h"
#include "core/hdf5_file.h"
#include "core/units.h"
#include "core/volume.h"
#include "dataset/spec.h"
#include "fuzz/kinds.h"
#include "fuzz/mutators.h"
#include "fuzz/oracle.h"
#include "fuzz/runner.h"
#include "fuzz/seeds.h"
#include "mat_capture.h"
#include "npz_file.h"
#include "render/config.h"
#include "render/scene.h"
#include "test_captures.h"
#include "test_files.h"

using namespace nlos;
using namespace nlos::fuzz;

TEST_CASE("mutants of every input kind load correctly or are refused as bad input", "[fuzz][errors]") {
    const std::string dir = test::scratch_dir("fuzz");
    const std::string mdir = dir + "/mutants", fail_dir = dir + "/failures";
    fs::create_directories(mdir);
    fs::create_directories(fail_dir);
    auto seeds = make_seeds(dir);
    // Some mutants are compared with their seed's capture (read here: HDF5, matio and our loader
    // only, no TBB in this process before it forks).
    std::vector<Capture> seed_caps(seeds.size());
    for (std::size_t i = 0; i < seeds.size(); ++i)
        if (is_capture(seeds[i].kind))
            seed_caps[i] = seeds[i].kind == Kind::Npz ? read_npz_capture(seeds[i].path) : read_capture(seeds[i].path);
    write_mat(dir + "/fk_without_tofgrid.mat", "meas", 4, 32, true, false);
    g_fk_without_tofgrid = read_capture(dir + "/fk_without_tofgrid.mat");
    for (std::size_t i = 0; i < seeds.size(); ++i) {
        Result r = run_child(seeds[i], seeds[i].path, &seed_caps[i], 20);
        INFO("seed " << seeds[i].name << ": " << describe(r));
        CHECK(r.outcome == kLoaded);  // every seed is valid and holds its file
    }
    std::uint64_t seed = 20261216;
    if (const char* s = std::getenv("NLOS_FUZZ_SEED")) seed = std::strtoull(s, nullptr, 10);
    std::size_t want = 2400;
    if (const char* s = std::getenv("NLOS_FUZZ_MUTANTS")) want = std::strtoull(s, nullptr, 10);
    Rng rng(seed);
    auto t0 = std::chrono::steady_clock::now();
    std::size_t done = 0, loaded = 0, refused = 0;
    std::vector<std::size_t> tried(seeds.size()), kind_loaded(seeds.size());
    std::vector<std::string> failures;
    std::vector<std::pair<std::size_t, std::string>> cli_sample;  // (seed index, mutant path)
    for (std::size_t i = 0; i < want; ++i) {
        if (std::chrono::steady_clock::now() - t0 > std::chrono::seconds(110)) break;
        const std::size_t si = i % seeds.size();
        const Seed& s = seeds[si];
        std::string mpath = mdir + "/m" + std::to_string(i) + "_" + s.name;
        std::string what;
        Bytes b = s.bytes;
        int mode = static_cast<int>(rng.below(3));
        if (is_hdf5(s.kind) && mode > 0) {
            spit(mpath, b);
            what = "hdf5: " + mutate_hdf5(mpath, rng);
            if (mode == 2) {  // and a byte-level mutation on top
                Bytes m = slurp_bytes(mpath);
                what += "; " + mutate_bytes(m, rng);
                spit(mpath, m);
            }
        } else if (is_json(s.kind) && mode > 0) {
            std::string text(b.begin(), b.end());
            what = "json: " + mutate_json(text, rng);
            if (mode == 2) what += " then " + mutate_json(text, rng);
            spit(mpath, text);
        } else if (s.kind == Kind::Glb && mode > 0) {
            nlohmann::json j = gltf_document(b, true);
            std::uint32_t jl = 0;
            std::memcpy(&jl, b.data() + 12, 4);
            std::string bin(b.begin() + 20 + jl + 8, b.end());
            std::string text = j.dump();
            what = "glb json: " + mutate_json(text, rng);
            auto jj = nlohmann::json::parse(text, nullptr, false);
            if (jj.is_discarded() || !jj.is_object()) {
                spit(mpath, text);  // not JSON any more: written as the whole file
            } else {
                jj.erase("buffers");
                spit(mpath, make_glb(jj, bin));
            }
        } else if (s.kind == Kind::LctMatPlain && mode > 0) {
            what = "mat header: " + mutate_mat_header(b, rng);
            spit(mpath, b);
        } else {
            what = "bytes: " + mutate_bytes(b, rng);
            if (rng.coin(0.3)) what += "; " + mutate_bytes(b, rng);
            spit(mpath, b);
        }
        Result r = run_child(s, mpath, &seed_caps[si], 20);
        ++done;
        ++tried[si];
        if (r.outcome == kLoaded)
            ++loaded, ++kind_loaded[si];
        else if (r.outcome == kInputError)
            ++refused;
        else {
            std::string keep = fail_dir + "/" + fs::path(mpath).filename().string();
            fs::copy_file(mpath, keep, fs::copy_options::overwrite_existing);
            failures.push_back(keep + " (" + what + "): " + describe(r));
        }
        if (i % 40 == 0)
            cli_sample.push_back({si, mpath});
        else
            fs::remove(mpath);
    }
    double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    WARN("fuzz: " << done << " mutants in " << secs << " s (seed " << seed << "): " << loaded << " loaded, " << refused
                  << " refused, " << failures.size() << " failed");
    std::string per_kind;
    for (std::size_t i = 0; i < seeds.size(); ++i)
        per_kind += (i ? ", " : "") + seeds[i].name + " " + std::to_string(tried[i]) + " (" +
                    std::to_string(kind_loaded[i]) + " loaded)";
    WARN("per seed: " << per_kind);
    for (auto& f : failures) UNSCOPED_INFO(f);
    CHECK(failures.empty());
    CHECK(done >= std::min<std::size_t>(want, 2000));

    // The command itself on a sample: exit 0 or 2, the output exactly when it succeeded, no temporary.
    const std::string cdir = dir + "/cli";
    fs::create_directories(cdir);
    for (auto& [si, mpath] : cli_sample) {
        const Seed& s = seeds[si];
        std::string cmd, out;
        if (is_capture(s.kind)) {
            out = cdir + "/out.h5";
            cmd = "convert " + mpath + " -o " + out;
        } else if (s.kind == Kind::DatasetJson) {
            cmd = "dataset " + mpath + " --check";
        } else {
            continue;  // the other kinds are covered in process above
        }
        auto r = test::run_cli(cmd, cdir);
        INFO(cmd << " -> exit " << r.code << ": " << r.err);
        CHECK((r.code == 0 || r.code == 2));
        if (!out.empty()) {
            CHECK(fs::exists(out) == (r.code == 0));
            fs::remove(out);
        }
        for (auto& e : fs::directory_iterator(cdir))
            CHECK(e.path().filename().string().find(".tmp") == std::string::npos);
        fs::remove(mpath);
    }
    if (failures.empty()) fs::remove_all(dir);
}

TEST_CASE("minimised mutants that once failed are refused as bad input", "[fuzz][errors]") {
    const std::string reg = std::string(NLOS_SOURCE_DIR) + "/tests/fuzz_regressions";
    const test::ScratchDir scratch("fuzz_regressions");
    const std::string& dir = scratch.path();
    std::size_t n = 0;
    for (auto& e : fs::directory_iterator(reg)) {
        std::string name = e.path().filename().string();
        if (name == "README.md") continue;
        std::string ext = e.path().extension().string();
        std::string cmd;
        if (ext == ".h5" || ext == ".hdf5" || ext == ".mat")
            cmd = "info " + e.path().string();
        else if (ext == ".gltf" || ext == ".glb")
            cmd = "render " + dir + "/cfg_" + name + ".json -o " + dir + "/out.h5 -q";
        else if (ext == ".json" && name.rfind("dataset", 0) == 0)
            cmd = "dataset " + e.path().string() + " --check";
        else if (ext == ".json")
            cmd = "render " + e.path().string() + " -o " + dir + "/out.h5 -q";
        else
            continue;
        if (ext == ".gltf" || ext == ".glb")
            spit(dir + "/cfg_" + name + ".json",
                 nlohmann::json{{"scene", e.path().string()},
                                {"scan", {{"type", "confocal"}, {"sensor_grid", {4, 4}}}},
                                {"time", {{"bins", 16}}},
                                {"render", {{"samples_per_point", 4}}}}
                     .dump());
        auto r = test::run_cli(cmd, dir);
        INFO(name << ": exit " << r.code << ": " << r.err);
        CHECK(r.code == 2);
        CHECK(r.err.find(name) != std::string::npos);  // the message names the file
        CHECK_FALSE(fs::exists(dir + "/out.h5"));
        ++n;
    }
    CHECK(n >= 4);
}

// Replays one mutant in process, for minimising: NLOS_FUZZ_REPLAY=<mutant> NLOS_FUZZ_KIND=<seed file name,
// e.g. tal_time.h5> test_cli_fuzz '[.replay]'. Prints what the loader said.
TEST_CASE("replay one mutant", "[.replay]") {
    const char* path = std::getenv("NLOS_FUZZ_REPLAY");
    const char* kind = std::getenv("NLOS_FUZZ_KIND");
    REQUIRE(path);
    REQUIRE(kind);
    const test::ScratchDir scratch("fuzz_replay");
    const std::string& dir = scratch.path();
    auto seeds = make_seeds(dir);
    for (std::size_t i = 0; i < seeds.size(); ++i) {
        if (seeds[i].name != kind) continue;
        Capture seed_cap;
        if (is_capture(seeds[i].kind))
            seed_cap = seeds[i].kind == Kind::Npz ? read_npz_capture(seeds[i].path) : read_capture(seeds[i].path);
        write_mat(dir + "/fk_without_tofgrid.mat", "meas", 4, 32, true, false);
        g_fk_without_tofgrid = read_capture(dir + "/fk_without_tofgrid.mat");
        try {
            WARN("holds its file: " << holds_file(seeds[i], path, &seed_cap));
        } catch (const InputError& e) { WARN("InputError: " << e.what()); } catch (const std::exception& e) {
            WARN("other exception: " << e.what());
        }
    }
}

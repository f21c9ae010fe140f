// The plugins (core/plugin.h): a run that reads, renders or reconstructs loads neither OpenImageIO
// nor MPI (as the dynamic loader itself reports, LD_DEBUG=files); writing an image opens
// nlos-image.so and writes the same files; without the plugin an image is a clear error (exit 1)
// naming the plugin and NLOS_IMAGE_PLUGIN.
#include <sys/wait.h>
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "cli_run.h"

namespace {

const nlos::test::ScratchDir& dir() {
    static const nlos::test::ScratchDir d("test_cli_plugins");
    return d;
}

// `env nlos args` in the scratch folder, with the loader's record of every file it opened on stderr.
nlos::test::CliRun run_env(const std::string& env, const std::string& args) {
    const std::string o = dir() / "stdout.txt", e = dir() / "stderr.txt";
    const std::string cmd = "cd " + dir().path() + " && " + env + " " + NLOS_EXE + " " + args + " > " + o + " 2> " + e;
    int st = std::system(cmd.c_str());
    return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, nlos::test::slurp(o), nlos::test::slurp(e)};
}

bool opened(const std::string& loader_log, const std::string& name) {
    return loader_log.find("file=") != std::string::npos && loader_log.find(name) != std::string::npos;
}

void make_capture() {
    static bool done = false;
    if (done) return;
    REQUIRE(run_env("", "scene patch --width 0.3 --height 0.3 --center 0,0,0.6 -o patch.gltf").code == 0);
    std::ofstream(dir() / "capture.json") << R"({"scene": "patch.gltf",
  "relay_wall": {"center": [0, 0, 0], "normal": [0, 0, 1], "up": [0, 1, 0], "size": [1, 1], "albedo": 0.8},
  "scan": {"type": "confocal", "sensor_grid": [12, 12]}, "time": {"bins": 96, "bin_width_ps": 48},
  "render": {"samples_per_point": 32, "seed": 1}, "output": "capture.h5"})";
    done = true;
}

}  // namespace

TEST_CASE("reading, rendering and reconstructing load neither OpenImageIO nor MPI", "[cli][plugins]") {
    make_capture();
    for (const std::string& args :
         {std::string("--version"), std::string("render capture.json --quiet"), std::string("info capture.h5"),
          std::string("recon capture.h5 --method lct -o v.h5 --quiet")}) {
        auto r = run_env("LD_DEBUG=files", args);
        INFO(args << ": exit " << r.code);
        REQUIRE(r.code == 0);
        CHECK(r.err.find("file=") != std::string::npos);  // the loader did report
        CHECK_FALSE(opened(r.err, "libOpenImageIO"));
        CHECK_FALSE(opened(r.err, "libmpi"));
        CHECK_FALSE(opened(r.err, "nlos-image.so"));
        CHECK_FALSE(opened(r.err, "nlos-mpi.so"));
    }
}

TEST_CASE("images are written through the image plugin, and its absence is a clear error", "[cli][plugins]") {
    make_capture();
    auto r = run_env("LD_DEBUG=files", "recon capture.h5 --method lct -o v2.h5 --png img --quiet");
    REQUIRE(r.code == 0);
    CHECK(opened(r.err, "nlos-image.so"));
    CHECK(std::filesystem::exists(dir() / "img_front.png"));

    r = run_env("NLOS_IMAGE_PLUGIN=" + (dir() / "none.so"),
                "recon capture.h5 --method lct -o v3.h5 --png none --quiet");
    INFO(r.err);
    CHECK(r.code == 1);
    CHECK(r.err.rfind("error: writing none_front.png needs the plugin nlos-image.so, which was not found", 0) == 0);
    CHECK(r.err.find("NLOS_IMAGE_PLUGIN") != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(dir() / "none_front.png"));

    // The plugin at another path, named by NLOS_IMAGE_PLUGIN, gives the same bytes.
    std::filesystem::copy_file(std::filesystem::path(NLOS_EXE).parent_path() / "nlos-image.so", dir() / "moved.so");
    r = run_env("NLOS_IMAGE_PLUGIN=" + (dir() / "moved.so"),
                "recon capture.h5 --method lct -o v4.h5 --png moved --quiet");
    REQUIRE(r.code == 0);
    for (const char* view : {"_front.png", "_top.png", "_side.png", "_depth.png"})
        CHECK(nlos::test::slurp_bytes(dir() / (std::string("moved") + view)) ==
              nlos::test::slurp_bytes(dir() / (std::string("img") + view)));
}

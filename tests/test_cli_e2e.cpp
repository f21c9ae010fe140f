// The whole pipeline through the nlos executable: scene generator -> renderer -> reconstruction,
// and the generator's bad-input handling (exit code 2, one-line error, no output left).
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli_run.h"
#include "core/capture_io.h"
#include "core/image.h"
#include "core/volume.h"

namespace fs = std::filesystem;

namespace {

std::string dir() {
    static const nlos::test::ScratchDir d("test_cli_e2e");
    return d.path();
}

nlos::test::CliRun run_nlos(const std::string& args) { return nlos::test::run_cli(args, dir()); }

}  // namespace

TEST_CASE("scene -> render -> recon finds a patch at its depth", "[e2e]") {
    const double depth = 0.6, cx = 0.1, cy = -0.05;
    std::string scene = dir() + "/patch.gltf";
    auto r = run_nlos("scene patch --width 0.3 --height 0.3 --center " + std::to_string(cx) + "," + std::to_string(cy) +
                      "," + std::to_string(depth) + " -o " + scene);
    REQUIRE(r.code == 0);
    std::ofstream(dir() + "/capture.json") << R"({
  "scene": "patch.gltf",
  "relay_wall": {"center": [0, 0, 0], "normal": [0, 0, 1], "up": [0, 1, 0], "size": [1, 1], "albedo": 0.8},
  "scan": {"type": "confocal", "sensor_grid": [24, 24]},
  "time": {"bins": 256, "bin_width_ps": 32, "start_ps": 0},
  "render": {"samples_per_point": 256, "max_bounces": 3, "seed": 3},
  "output": "capture.h5"
})";
    r = run_nlos("render " + dir() + "/capture.json --quiet");
    INFO(r.err);
    REQUIRE(r.code == 0);
    nlos::Capture c = nlos::read_capture(dir() + "/capture.h5");
    CHECK(c.is_confocal());
    CHECK(c.shape == std::vector<std::size_t>{256, 24, 24});

    for (const char* method : {"rsd", "lct", "fk", "bp"}) {
        std::string out = dir() + "/vol_" + method + ".h5";
        r = run_nlos("recon " + dir() + "/capture.h5 --method " + method + " -o " + out + " --quiet");
        INFO(method << ": " << r.err);
        REQUIRE(r.code == 0);
        nlos::Volume v = nlos::read_volume(out);
        std::vector<float> mx, dz;
        nlos::front_projection(v, mx, dz);
        std::size_t best = 0;
        for (std::size_t i = 0; i < mx.size(); ++i)
            if (mx[i] > mx[best]) best = i;
        double x = v.x[best / v.ny()], y = v.y[best % v.ny()], z = dz[best];
        double vz = v.z[1] - v.z[0];
        double vxy = v.x[1] - v.x[0];
        // The brightest column lies on the patch (half-width 0.15 m plus one voxel) and its depth
        // is the patch's within two depth voxels (the reconstruction's own sampling).
        CHECK(std::abs(x - cx) <= 0.15 + vxy);
        CHECK(std::abs(y - cy) <= 0.15 + vxy);
        CHECK(std::abs(z - depth) <= 2 * vz + 1e-9);
    }
}

TEST_CASE("the scene generator rejects bad parameters with exit code 2 and no file", "[e2e][errors]") {
    std::string out = dir() + "/bad.gltf";
    for (const std::string& args : std::vector<std::string>{
             "scene patch --width -1 -o " + out, "scene patch --center 1,2 -o " + out, "scene bogus_kind -o " + out,
             "scene patch -o /nonexistent-dir/x.gltf", "scene text --text '#' -o " + out}) {
        auto r = run_nlos(args);
        INFO(args << " -> " << r.err);
        CHECK(r.code == 2);
        CHECK(r.err.rfind("error: ", 0) == 0);
        CHECK(std::count(r.err.begin(), r.err.end(), '\n') <= 1);
        CHECK_FALSE(fs::exists(out));
    }
}

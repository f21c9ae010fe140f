// `nlos recon` through the executable: a good run writes the volume and its views and ends with a
// summary line; bad input (NaN in H, zero bins, inconsistent grids, an unknown method, a method
// that cannot handle the scan type, a volume too large for memory, an unknown FFT planner) exits
// with code 2, prints one "error: ..." line and writes nothing.
#include <sys/wait.h>
#include <unistd.h>
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli_run.h"
#include "core/capture_io.h"
#include "core/hdf5_file.h"
#include "core/volume.h"
#include "core/yaml_json.h"
#include "recon/synthetic.h"
#include "test_captures.h"

using namespace nlos;
namespace fs = std::filesystem;

namespace {

std::string dir() {
    static const nlos::test::ScratchDir d("test_cli_recon");
    return d.path();
}
std::string path(const std::string& name) { return dir() + "/" + name; }

using Run = nlos::test::CliRun;

Run run_nlos(const std::string& args) { return nlos::test::run_cli("recon " + args + " --threads 2", dir()); }

// A capture file written field by field without validation (write_capture refuses bad data).
void write_raw(const std::string& p, const Capture& c) {
    const std::vector<std::pair<std::string, int>> hf = {{"T_Sx_Sy", 1}, {"T_Lx_Ly_Sx_Sy", 2}, {"T_Si", 3}};
    const std::vector<std::pair<std::string, int>> gf = {{"N_3", 1}, {"X_Y_3", 2}};
    H5File f(p, H5File::Mode::Truncate);
    f.write_float("H", c.H.data(), c.shape);
    f.write_enum("H_format", static_cast<int>(c.h_format), hf);
    auto grid = [&](const WallGrid& g, const std::string& prefix) {
        std::vector<std::size_t> dims = g.dims;
        dims.push_back(3);
        std::vector<float> xyz, nrm;
        for (std::size_t i = 0; i < g.size(); ++i)
            for (int k = 0; k < 3; ++k) {
                xyz.push_back(static_cast<float>(g.xyz[i][k]));
                nrm.push_back(static_cast<float>(g.normals[i][k]));
            }
        f.write_float(prefix + "_grid_xyz", xyz.data(), dims);
        f.write_float(prefix + "_grid_normals", nrm.data(), dims);
        f.write_enum(prefix + "_grid_format", static_cast<int>(g.format), gf);
    };
    grid(c.sensor_grid, "sensor");
    grid(c.laser_grid, "laser");
    float z3[3] = {0, 0, 0};
    f.write_float("sensor_xyz", z3, {3});
    f.write_float("laser_xyz", z3, {3});
    f.write_double_scalar("delta_t", c.delta_t);
    f.write_double_scalar("t_start", c.t_start);
    f.write_bool("t_accounts_first_and_last_bounces", false);
    f.write_string("scene_info", to_yaml_flow(c.scene_info));
}

recon::SynthOptions opts(std::size_t bins = 128) { return test::synth_options(bins, 0.01); }

Capture good(std::size_t bins = 128) {
    return recon::synth_confocal({{Vec3(0.02, -0.03, 0.4), 1.0}}, 12, 12, 0.4, opts(bins));
}

// One error line naming `needle`, exit code 2, no output file.
void expect_input_error(const Run& r, const std::string& needle, const std::string& out) {
    nlos::test::check_input_error(r, {needle});
    CHECK_FALSE(fs::exists(out));
}

}  // namespace

TEST_CASE("nlos recon writes a volume, its views and a summary line", "[cli]") {
    write_capture(path("good.h5"), good());
    std::string out = path("vol.h5");
    Run r = run_nlos(path("good.h5") + " --method rsd -o " + out + " --png " + path("v") + " --quiet");
    INFO("stderr: " << r.err);
    REQUIRE(r.code == 0);
    CHECK(r.out.find("peak memory") != std::string::npos);
    Volume v = read_volume(out);
    CHECK(v.info["method"] == "rsd");
    CHECK(v.info.contains("wavelength"));
    CHECK(v.info.contains("run_time_s"));
    for (const char* view : {"_front.png", "_top.png", "_side.png", "_depth.png"}) CHECK(fs::exists(path("v") + view));
    // The transient camera adds an animated GIF.
    r = run_nlos(path("good.h5") + " --method rsd-transient --frames 8 -o " + path("tr.h5") + " --png " + path("tr") +
                 " --quiet");
    REQUIRE(r.code == 0);
    CHECK(read_volume(path("tr.h5")).t.size() == 8);
    CHECK(fs::exists(path("tr_movie.gif")));
}

TEST_CASE("nlos recon refuses bad captures before any work", "[cli]") {
    std::string out = path("bad_out.h5");
    Capture c = good();
    c.H[100] = std::nanf("");
    write_raw(path("nan.h5"), c);
    expect_input_error(run_nlos(path("nan.h5") + " --method rsd -o " + out), "NaN", out);

    c = good();
    c.shape[0] = 0;
    c.H.clear();
    write_raw(path("zero.h5"), c);
    expect_input_error(run_nlos(path("zero.h5") + " --method rsd -o " + out), "H", out);

    c = good();
    c.sensor_grid = WallGrid::regular({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, 0.4, 0.4, 10, 12);
    c.laser_grid = c.sensor_grid;
    write_raw(path("grids.h5"), c);
    expect_input_error(run_nlos(path("grids.h5") + " --method rsd -o " + out), "sensor_grid_xyz", out);
}

TEST_CASE("nlos recon refuses bad arguments and impossible work", "[cli]") {
    write_capture(path("good.h5"), good());
    std::string out = path("bad_out.h5");
    expect_input_error(run_nlos(path("good.h5") + " --method no-such-method -o " + out), "unknown method", out);
    // A method that cannot handle the scan type names the method and the scan type.
    write_capture(path("exh.h5"), recon::synth_exhaustive({{Vec3(0, 0, 0.4), 1.0}}, 2, 2, 8, 8, 0.4, opts()));
    Run r = run_nlos(path("exh.h5") + " --method rsd-transient -o " + out);
    expect_input_error(r, "rsd-transient", out);
    CHECK(r.err.find("exhaustive") != std::string::npos);
    // Too large for memory: an explicit limit, and the machine's own memory (512 frames of a
    // 12 x 12 x 150000 volume is 44 GB).
    expect_input_error(run_nlos(path("good.h5") + " --method rsd --max-memory 0.0001 -o " + out), "--max-memory", out);
    write_capture(path("long.h5"), good(512));
    expect_input_error(run_nlos(path("long.h5") + " --method rsd-transient --voxel-z 1e-5 -o " + out), "memory", out);
    // Wavelength below twice the wall spacing.
    expect_input_error(run_nlos(path("good.h5") + " --method rsd --wavelength 0.01 -o " + out), "--wavelength", out);
    // An unknown FFT planner in the environment.
    ::setenv("NLOS_FFT_PLANNER", "fastest", 1);
    Run rp = run_nlos(path("good.h5") + " --method lct -o " + out);
    ::unsetenv("NLOS_FFT_PLANNER");
    expect_input_error(rp, "NLOS_FFT_PLANNER", out);
}

// Capture file I/O: tal schema round trip, validation errors, atomic writes.
#include <catch2/catch.hpp>

#include <hdf5.h>
#include <matio.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "core/capture_io.h"
#include "core/error.h"
#include "core/hdf5_file.h"
#include "core/units.h"
#include "mat_capture.h"
#include "test_files.h"

using namespace nlos;
namespace fs = std::filesystem;

static Capture small_confocal(std::size_t nt, std::size_t nx, std::size_t ny) {
    Capture c;
    c.h_format = HFormat::T_Sx_Sy;
    c.shape = {nt, nx, ny};
    c.H.resize(nt * nx * ny);
    for (std::size_t i = 0; i < c.H.size(); ++i) c.H[i] = static_cast<float>(i % 97) * 0.25f;
    c.sensor_grid = WallGrid::regular({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, 1.0, 0.8, nx, ny);
    c.laser_grid = c.sensor_grid;
    c.delta_t = ps_to_m(32);
    c.t_start = 0.1;
    c.sensor_xyz = {-1, 0, 0.5};
    c.laser_xyz = {-1, 0.1, 0.5};
    c.scene_info = {{"config", {{"a", 1.0e-5}, {"name", "x.info .inf"}}}};
    return c;
}

// Replaces dataset `name` of the HDF5 file at `path` by a `type` dataset of shape `dims`, made with
// creation properties `dcpl` and holding `data` (nullptr: never written), as a damaged file can.
static void replace_dataset(const std::string& path, const char* name, hid_t type, const std::vector<hsize_t>& dims,
                            hid_t dcpl, const void* data) {
    hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    REQUIRE(f >= 0);
    REQUIRE(H5Ldelete(f, name, H5P_DEFAULT) >= 0);
    hid_t sp = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
    hid_t d = H5Dcreate2(f, name, type, sp, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    REQUIRE(d >= 0);
    if (data) H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
    H5Dclose(d);
    H5Sclose(sp);
    H5Fclose(f);
}

static std::string tmp(const std::string& name) {
    static const test::ScratchDir dir("test_capture_io");
    return dir / name;
}

// c written to tmp(name) and read back.
static Capture round_trip(const Capture& c, const std::string& name) {
    write_capture(tmp(name), c);
    return read_capture(tmp(name));
}

TEST_CASE("tal capture round trip keeps every field", "[io]") {
    Capture c = small_confocal(16, 4, 3);
    Capture r = round_trip(c, "roundtrip.h5");
    CHECK(r.h_format == HFormat::T_Sx_Sy);
    CHECK(r.shape == c.shape);
    CHECK(r.H == c.H);
    CHECK(r.sensor_grid.dims == c.sensor_grid.dims);
    REQUIRE(r.sensor_grid.size() == 12);
    CHECK(r.sensor_grid.xyz[5].x == Approx(c.sensor_grid.xyz[5].x));
    CHECK(r.sensor_grid.xyz[5].y == Approx(c.sensor_grid.xyz[5].y));
    CHECK(r.delta_t == c.delta_t);
    CHECK(r.t_start == c.t_start);
    CHECK(r.is_confocal());
    CHECK(r.laser_xyz.y == Approx(0.1));
    CHECK(r.scene_info["config"]["a"].get<double>() == Approx(1.0e-5));
    CHECK(r.scene_info["config"]["name"] == "x.info .inf");
    CHECK_FALSE(r.t_accounts_first_and_last_bounces);
}

TEST_CASE("written enums and booleans use tal's HDF5 types", "[io]") {
    Capture c = small_confocal(4, 2, 2);
    c.t_accounts_first_and_last_bounces = true;
    std::string p = tmp("types.h5");
    write_capture(p, c);
    H5File f(p, H5File::Mode::Read);
    CHECK(f.read_int("H_format") == 1);
    CHECK(f.read_int("sensor_grid_format") == 2);
    CHECK(f.read_int("t_accounts_first_and_last_bounces") == 1);
    CHECK(f.dims("H_format") == std::vector<std::size_t>{1});
    CHECK(f.is_string("scene_info"));
}

TEST_CASE("Fourier-domain captures round trip as complex64", "[io]") {
    Capture c = small_confocal(3, 2, 2);
    c.h_format = HFormat::F_Sx_Sy;
    c.Hf.resize(c.H.size());
    for (std::size_t i = 0; i < c.Hf.size(); ++i) c.Hf[i] = {float(i), -float(i) * 0.5f};
    c.H.clear();
    c.frequencies = {1.0, 2.0, 3.5};
    Capture r = round_trip(c, "fourier.h5");
    CHECK(r.h_format == HFormat::F_Sx_Sy);
    CHECK(r.Hf == c.Hf);
    CHECK(r.frequencies == c.frequencies);
}

TEST_CASE("invalid captures are rejected before writing", "[io][errors]") {
    std::string p = tmp("bad.h5");
    fs::remove(p);
    SECTION("NaN in H") {
        Capture c = small_confocal(4, 2, 2);
        c.H[3] = std::nanf("");
        CHECK_THROWS_AS(write_capture(p, c), InputError);
    }
    SECTION("zero bins") {
        Capture c = small_confocal(4, 2, 2);
        c.shape[0] = 0;
        c.H.clear();
        CHECK_THROWS_AS(write_capture(p, c), InputError);
    }
    SECTION("grid inconsistent with H") {
        Capture c = small_confocal(4, 2, 2);
        c.sensor_grid = WallGrid::regular({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, 1, 1, 3, 2);
        CHECK_THROWS_AS(write_capture(p, c), InputError);
    }
    SECTION("non-positive bin width") {
        Capture c = small_confocal(4, 2, 2);
        c.delta_t = 0;
        CHECK_THROWS_AS(write_capture(p, c), InputError);
    }
    CHECK_FALSE(fs::exists(p));
}

TEST_CASE("unwritable output paths fail cleanly", "[io][errors]") {
    Capture c = small_confocal(4, 2, 2);
    CHECK_THROWS_AS(write_capture("/nonexistent-dir/x.h5", c), InputError);
}

TEST_CASE("missing and malformed input files name the file", "[io][errors]") {
    try {
        read_capture("/nonexistent/file.h5");
        FAIL("no throw");
    } catch (const InputError& e) { CHECK(std::string(e.what()).find("/nonexistent/file.h5") != std::string::npos); }
    std::string p = tmp("garbage.h5");
    {
        FILE* f = std::fopen(p.c_str(), "w");
        std::fputs("not hdf5", f);
        std::fclose(f);
    }
    CHECK_THROWS_AS(read_capture(p), InputError);
}

// ---- Damaged files: each once passed as something it is not -------------------------------------

namespace {

using test::slurp_bytes;
using test::spit_bytes;

std::string input_error(const std::string& path) {
    try {
        read_capture(path);
    } catch (const InputError& e) { return e.what(); }
    return "";
}

}  // namespace

TEST_CASE("truncated or corrupt MATLAB captures are errors, not empty captures", "[io][errors]") {
    std::string p = tmp("lct.mat");
    test::write_mat_capture(p, "rect_data", 8, 64, true, false);
    Capture c = read_capture(p);
    REQUIRE(c.shape == std::vector<std::size_t>{64, 8, 8});
    double total = 0;
    for (float v : c.H) total += v;
    CHECK(total > 0);
    auto bytes = slurp_bytes(p);
    // A partial download: every cut through the compressed array fails, naming the file.
    for (std::size_t cut : {std::size_t(100), std::size_t(140), bytes.size() / 2, bytes.size() - 40}) {
        std::vector<char> b(bytes.begin(), bytes.begin() + cut);
        spit_bytes(tmp("cut.mat"), b);
        std::string e = input_error(tmp("cut.mat"));
        INFO("cut at " << cut << ": " << e);
        CHECK(e.find("cut.mat") != std::string::npos);
        CHECK((e.find("truncated") != std::string::npos || e.find("damaged") != std::string::npos ||
               e.find("MATLAB") != std::string::npos));
    }
    // One flipped bit inside the compressed stream: zlib's checksum (or its decoder) catches it.
    auto b = bytes;
    b[128 + 8 + 200] ^= 0x10;
    spit_bytes(tmp("flip.mat"), b);
    std::string e = input_error(tmp("flip.mat"));
    CHECK(e.find("flip.mat") != std::string::npos);
    CHECK(e.find("damaged MATLAB file") != std::string::npos);
}

TEST_CASE("an H that claims more points than its grids hold fails before it is read", "[io][errors]") {
    std::string p = tmp("claims.h5");
    write_capture(p, small_confocal(8, 4, 4));
    {
        // Replace H by a chunked, never-written 8 x 4096 x 4096 float dataset (512 MiB claimed,
        // a few KiB on disk), as a damaged or hostile file can.
        hsize_t chunk[3] = {1, 64, 64};
        hid_t pl = H5Pcreate(H5P_DATASET_CREATE);
        H5Pset_chunk(pl, 3, chunk);
        replace_dataset(p, "H", H5T_NATIVE_FLOAT, {8, 4096, 4096}, pl, nullptr);
        H5Pclose(pl);
    }
    auto t0 = std::chrono::steady_clock::now();
    std::string e = input_error(p);
    double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    CHECK(e.find("claims.h5: sensor_grid_xyz") != std::string::npos);
    CHECK(e.find("does not match H's sensor axes") != std::string::npos);
    // Reading the claimed 512 MiB of fill values took seconds before the check moved ahead of it;
    // failing on the layout reads kilobytes.
    CHECK(secs < 0.5);
}

TEST_CASE("an H_format outside tal's enum is named as such", "[io][errors]") {
    std::string p = tmp("format57.h5");
    write_capture(p, small_confocal(8, 4, 4));
    const int v = 57;
    replace_dataset(p, "H_format", H5T_NATIVE_INT, {1}, H5P_DEFAULT, &v);
    std::string e = input_error(p);
    CHECK(e.find("format57.h5: H_format") != std::string::npos);
    CHECK(e.find("value 57 is not a known H format") != std::string::npos);
}

// Captures from arrays (core/capture_arrays.h) and the named-array files they come from
// (core/named_arrays.h): the format each combination of shapes gives, every preprocessing step
// against arrays computed by hand here, bad arguments refused naming them; .npz (stored, deflated,
// ZIP64 fields, every .npy variant numpy writes) and MATLAB level-5 named arrays read back value
// for value; damaged .npz files refused through `nlos convert` with exit 2 and no output left.
#include <catch2/catch.hpp>

#include <matio.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "cli_run.h"
#include "core/capture_arrays.h"
#include "core/capture_io.h"
#include "core/error.h"
#include "core/named_arrays.h"
#include "core/units.h"
#include "npz_file.h"
#include "test_files.h"

using namespace nlos;
namespace fs = std::filesystem;
using test::Bytes8;

namespace {

ArrayArg arr(const std::string& where, std::vector<std::size_t> shape, const std::vector<double>& v) {
    return {where, NumericArray::from_doubles(std::move(shape), v)};
}

// H's values i * 1 + 0.5 (distinct, exact in float32).
std::vector<double> ramp(std::size_t n) {
    std::vector<double> v(n);
    for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<double>(i) + 0.5;
    return v;
}

// n points on the plane z = 0 along x, 0.1 m apart, offset by `y`.
std::vector<double> line_points(std::size_t n, double y = 0) {
    std::vector<double> v;
    for (std::size_t i = 0; i < n; ++i)
        v.insert(v.end(), {0.1 * static_cast<double>(i), y + 0.01 * static_cast<double>(i * i), 0.0});
    return v;
}

// An X x Y grid on z = 0: point (i, j) at (0.1 i, 0.1 j, 0).
std::vector<double> grid_points(std::size_t nx, std::size_t ny, double dz = 0) {
    std::vector<double> v;
    for (std::size_t i = 0; i < nx; ++i)
        for (std::size_t j = 0; j < ny; ++j)
            v.insert(v.end(), {0.1 * static_cast<double>(i), 0.1 * static_cast<double>(j), dz});
    return v;
}

CaptureArrays base(ArrayArg H, ArrayArg sensor) {
    CaptureArrays in;
    in.H = std::move(H);
    in.sensor_points = std::move(sensor);
    in.delta_t = 0.01;
    return in;
}

// The message of the InputError that building throws (empty if it builds).
std::string refusal(const CaptureArrays& in, const ArrayOptions& opt = {}) {
    try {
        capture_from_arrays(in, opt, "test");
    } catch (const InputError& e) { return e.what(); }
    return "";
}

bool starts_with(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

}  // namespace

TEST_CASE("the format follows from the shapes", "[arrays]") {
    SECTION("confocal list: T_Si, laser points = sensor points") {
        CaptureArrays in = base(arr("H", {4, 5}, ramp(20)), arr("sensor_points", {5, 3}, line_points(5)));
        Capture c = capture_from_arrays(in, {}, "t");
        CHECK(c.h_format == HFormat::T_Si);
        CHECK(c.scan_kind() == ScanKind::Confocal);
        CHECK(c.shape == std::vector<std::size_t>{4, 5});
        CHECK(c.laser_grid.xyz == c.sensor_grid.xyz);
        for (std::size_t i = 0; i < 20; ++i) CHECK(c.H[i] == static_cast<float>(ramp(20)[i]));
    }
    SECTION("confocal grid with laser points equal to the sensor points: T_Sx_Sy") {
        CaptureArrays in = base(arr("H", {3, 2, 4}, ramp(24)), arr("sensor_points", {2, 4, 3}, grid_points(2, 4)));
        in.laser_points = arr("laser_points", {2, 4, 3}, grid_points(2, 4));
        Capture c = capture_from_arrays(in, {}, "t");
        CHECK(c.h_format == HFormat::T_Sx_Sy);
        CHECK(c.sensor_grid.format == GridFormat::X_Y_3);
        CHECK(c.sensor_grid.dims == std::vector<std::size_t>{2, 4});
        CHECK(c.scan_kind() == ScanKind::Confocal);
        CHECK(c.sensor_grid.xyz[1 * 4 + 3].x == Approx(0.1));
        CHECK(c.sensor_grid.xyz[1 * 4 + 3].y == Approx(0.3));
    }
    SECTION("one laser point: single laser") {
        CaptureArrays in = base(arr("H", {3, 2, 4}, ramp(24)), arr("sensor_points", {2, 4, 3}, grid_points(2, 4)));
        in.laser_points = arr("laser_points", {1, 3}, {0.2, 0.1, 0});  // MATLAB's 1 x 3
        Capture c = capture_from_arrays(in, {}, "t");
        CHECK(c.h_format == HFormat::T_Sx_Sy);
        CHECK(c.scan_kind() == ScanKind::SingleLaser);
        REQUIRE(c.laser_grid.size() == 1);
        CHECK(c.laser_grid.xyz[0].x == static_cast<float>(0.2));
    }
    SECTION("laser and sensor lists of one length: paired T_Si (not T_Li_Si)") {
        CaptureArrays in = base(arr("H", {4, 5}, ramp(20)), arr("sensor_points", {5, 3}, line_points(5)));
        in.laser_points = arr("laser_points", {5, 3}, line_points(5, 0.3));
        Capture c = capture_from_arrays(in, {}, "t");
        CHECK(c.h_format == HFormat::T_Si);
        CHECK(c.scan_kind() == ScanKind::PairedNonConfocal);
        CHECK(c.laser_grid.size() == 5);
        CHECK(c.laser_grid.xyz[2].y == Approx(0.34));
        CHECK(c.sensor_grid.xyz[2].y == Approx(0.04));
    }
    SECTION("one sensor point with a laser list: paired, the sensor point repeated") {
        CaptureArrays in = base(arr("H", {4, 5}, ramp(20)), arr("sensor_points", {3}, {0.6, 0.5, 0}));
        in.laser_points = arr("laser_points", {5, 3}, line_points(5));
        Capture c = capture_from_arrays(in, {}, "t");
        CHECK(c.h_format == HFormat::T_Si);
        CHECK(c.scan_kind() == ScanKind::PairedNonConfocal);
        REQUIRE(c.sensor_grid.size() == 5);
        // the point repeated, at the float32 precision the tal file stores it in
        for (auto& p : c.sensor_grid.xyz) CHECK(p == Vec3(static_cast<float>(0.6), static_cast<float>(0.5), 0));
    }
    SECTION("H with laser then sensor axes: exhaustive T_Li_Si and T_Lx_Ly_Sx_Sy") {
        CaptureArrays in = base(arr("H", {2, 3, 5}, ramp(30)), arr("sensor_points", {5, 3}, line_points(5)));
        in.laser_points = arr("laser_points", {3, 3}, line_points(3, 0.5));
        Capture c = capture_from_arrays(in, {}, "t");
        CHECK(c.h_format == HFormat::T_Li_Si);
        CHECK(c.laser_grid.size() == 3);
        CHECK(c.sensor_grid.size() == 5);
        for (std::size_t i = 0; i < 30; ++i) CHECK(c.H[i] == static_cast<float>(ramp(30)[i]));

        CaptureArrays g = base(arr("H", {2, 2, 2, 3, 3}, ramp(72)), arr("sensor_points", {3, 3, 3}, grid_points(3, 3)));
        g.laser_points = arr("laser_points", {2, 2, 3}, grid_points(2, 2, 0.0));
        Capture e = capture_from_arrays(g, {}, "t");
        CHECK(e.h_format == HFormat::T_Lx_Ly_Sx_Sy);
        CHECK(e.shape == std::vector<std::size_t>{2, 2, 2, 3, 3});
        CHECK(e.scan_kind() == ScanKind::Exhaustive);
    }
    SECTION("a list of X * Y histograms with grid points is the grid in C order") {
        CaptureArrays in = base(arr("H", {3, 8}, ramp(24)), arr("sensor_points", {2, 4, 3}, grid_points(2, 4)));
        Capture c = capture_from_arrays(in, {}, "t");
        CHECK(c.h_format == HFormat::T_Sx_Sy);
        CHECK(c.shape == std::vector<std::size_t>{3, 2, 4});
        for (std::size_t i = 0; i < 24; ++i) CHECK(c.H[i] == static_cast<float>(ramp(24)[i]));
    }
    SECTION("time on another axis") {
        // H given (points, time): element (p, t) = 10 p + t
        std::vector<double> v;
        for (int p = 0; p < 5; ++p)
            for (int t = 0; t < 4; ++t) v.push_back(10 * p + t);
        for (int axis : {1, -1}) {
            CaptureArrays in = base(arr("H", {5, 4}, v), arr("sensor_points", {5, 3}, line_points(5)));
            ArrayOptions o;
            o.time_axis = axis;
            Capture c = capture_from_arrays(in, o, "t");
            REQUIRE(c.shape == std::vector<std::size_t>{4, 5});
            for (int t = 0; t < 4; ++t)
                for (int p = 0; p < 5; ++p) CHECK(c.H[t * 5 + p] == 10 * p + t);
        }
    }
    SECTION("integer H of any width, device positions, the time axis and tal's flag") {
        CaptureArrays in = base(arr("H", {2, 3}, {}), arr("sensor_points", {3, 3}, line_points(3)));
        in.H.array.dtype = DType::Int64;
        std::vector<std::int64_t> h = {1, -2, 3, 1ll << 40, 5, 6};
        in.H.array.bytes = test::raw_bytes(h);
        in.sensor_position = arr("sensor_position", {3}, {1, 2, 3});
        in.laser_position = arr("laser_position", {3, 1}, {4, 5, 6});
        in.t_start = 0.25;
        in.t_accounts_first_and_last_bounces = true;
        Capture c = capture_from_arrays(in, {}, "t");
        CHECK(c.H[1] == -2.0f);
        CHECK(c.H[3] == static_cast<float>(1ll << 40));
        CHECK(c.sensor_xyz == Vec3(1, 2, 3));
        CHECK(c.laser_xyz == Vec3(4, 5, 6));
        CHECK(c.t_start == 0.25);
        CHECK(c.delta_t == 0.01);
        CHECK(c.t_accounts_first_and_last_bounces);
    }
}

TEST_CASE("the capture in memory is the capture its tal file holds", "[arrays]") {
    // Points on a tilted plane (so the fitted normals are not +z), none exact in float32.
    std::vector<double> s, l;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 4; ++j) {
            const double x = 0.1 * i + 1.0 / 3, y = 0.1 * j - 1.0 / 7;
            s.insert(s.end(), {x, y, 0.0});
            l.insert(l.end(), {x + 0.05, y, 0.2 * x});
        }
    CaptureArrays in = base(arr("H", {5, 3, 4}, ramp(60)), arr("sensor_points", {3, 4, 3}, s));
    in.laser_points = arr("laser_points", {3, 4, 3}, l);
    in.sensor_position = arr("sensor_position", {3}, {0.1, 0.2, 1.0 / 3});
    Capture c = capture_from_arrays(in, {}, "t");
    const std::string path = test::scratch_dir("test_capture_arrays_file") + "/c.h5";
    write_capture(path, c);
    Capture r = read_capture(path);
    CHECK(r.H == c.H);
    CHECK(r.sensor_grid.xyz == c.sensor_grid.xyz);
    CHECK(r.laser_grid.xyz == c.laser_grid.xyz);
    CHECK(r.sensor_grid.normals == c.sensor_grid.normals);
    CHECK(r.laser_grid.normals == c.laser_grid.normals);
    CHECK(r.sensor_xyz == c.sensor_xyz);
    CHECK(std::abs(c.sensor_grid.normals[0].x) > 0.01);  // tilted
    fs::remove_all(fs::path(path).parent_path());
}

TEST_CASE("missing normals: the least-squares plane through all points, toward +z", "[arrays]") {
    // Points on the tilted plane z = 0.1 x + 0.2 y + 0.3: the fit is exact to rounding.
    std::vector<double> pts;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
            double x = 0.2 * i - 0.3, y = 0.2 * j - 0.3;
            pts.insert(pts.end(), {x, y, 0.1 * x + 0.2 * y + 0.3});
        }
    CaptureArrays in = base(arr("H", {2, 16}, ramp(32)), arr("sensor_points", {16, 3}, pts));
    Capture c = capture_from_arrays(in, {}, "t");
    const Vec3 want = normalize(Vec3(-0.1, -0.2, 1));
    // The fit is exact to double rounding; the stored normal is rounded to float32: half an ulp of
    // a component below 1 is at most 2^-25.
    const double f32 = std::ldexp(1.0, -25);
    for (const Vec3& n : c.sensor_grid.normals) {
        CHECK(n.x == Approx(want.x).epsilon(0).margin(f32));
        CHECK(n.y == Approx(want.y).epsilon(0).margin(f32));
        CHECK(n.z == Approx(want.z).epsilon(0).margin(f32));
    }
    CHECK(c.laser_grid.normals == c.sensor_grid.normals);

    // Points whose plane contains the z axis (x = 0.5): turned toward +x.
    std::vector<double> wall;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) wall.insert(wall.end(), {0.5, 0.1 * i, 0.1 * j});
    Capture w = capture_from_arrays(base(arr("H", {2, 9}, ramp(18)), arr("sensor_points", {9, 3}, wall)), {}, "t");
    CHECK(w.sensor_grid.normals[0].x == Approx(1).epsilon(0).margin(f32));

    // All points on a line determine no plane: (0, 0, 1).
    std::vector<double> line = {0, 0, 0, 0.1, 0.1, 0, 0.2, 0.2, 0};
    Capture l = capture_from_arrays(base(arr("H", {2, 3}, ramp(6)), arr("sensor_points", {3, 3}, line)), {}, "t");
    CHECK(l.sensor_grid.normals[0] == Vec3(0, 0, 1));

    // The laser points take part: a line of sensor points and a parallel line of laser points span
    // the plane z = 0.
    CaptureArrays p = base(arr("H", {2, 3}, ramp(6)), arr("sensor_points", {3, 3}, line));
    p.laser_points = arr("laser_points", {3, 3}, {0.3, 0, 0, 0.4, 0.1, 0, 0.5, 0.2, 0});
    Capture pc = capture_from_arrays(p, {}, "t");
    CHECK(pc.laser_grid.normals[1].z == Approx(1).epsilon(0).margin(f32));

    // Given normals are normalised, one normal serves every point, a zero normal is refused.
    CaptureArrays g = base(arr("H", {2, 3}, ramp(6)), arr("sensor_points", {3, 3}, line));
    g.sensor_normals = arr("sensor_normals", {3}, {0, 0, 2});
    Capture gc = capture_from_arrays(g, {}, "t");
    for (const Vec3& n : gc.sensor_grid.normals) CHECK(n == Vec3(0, 0, 1));
    g.sensor_normals = arr("sensor_normals", {3, 3}, {0, 0, 1, 0, 0, 0, 0, 0, 1});
    CHECK(starts_with(refusal(g), "sensor_normals: holds a zero-length normal"));
}

TEST_CASE("preprocessing: rows, grid, serpentine", "[arrays]") {
    // 7 histograms of 2 bins; value of (row r, bin t) = 10 r + t. Keep 6 rows, 2 x 3 grid, serpentine.
    std::vector<double> v;
    for (int r = 0; r < 7; ++r)
        for (int t = 0; t < 2; ++t) v.push_back(10 * r + t);
    CaptureArrays in = base(arr("H", {7, 2}, v), arr("sensor_points", {7, 3}, line_points(7)));
    ArrayOptions o;
    o.time_axis = 1;
    o.first_rows = 6;
    o.grid_nx = 2;
    o.grid_ny = 3;
    o.serpentine = true;
    Capture c = capture_from_arrays(in, o, "t");
    REQUIRE(c.shape == std::vector<std::size_t>{2, 2, 3});
    // grid (ix, iy) <- row: (0,0) 0, (0,1) 1, (0,2) 2, (1,0) 5, (1,1) 4, (1,2) 3
    const int rows[6] = {0, 1, 2, 5, 4, 3};
    for (int t = 0; t < 2; ++t)
        for (int q = 0; q < 6; ++q) CHECK(c.H[t * 6 + q] == 10 * rows[q] + t);
    // The list of points followed the rows (acquisition order), the all-7 list cut to 6.
    for (int q = 0; q < 6; ++q) CHECK(c.sensor_grid.xyz[q].x == Approx(0.1 * rows[q]));
    CHECK(c.sensor_grid.format == GridFormat::X_Y_3);
    CHECK(c.scene_info["from_arrays"]["serpentine"] == true);

    // Points given as a (2, 3, 3) grid are in grid order: taken as they are.
    in.sensor_points = arr("sensor_points", {2, 3, 3}, grid_points(2, 3));
    Capture g = capture_from_arrays(in, o, "t");
    for (int q = 0; q < 6; ++q) CHECK(g.sensor_grid.xyz[q].y == Approx(0.1 * (q % 3)));
    // Without serpentine: row-major.
    o.serpentine = false;
    Capture rm = capture_from_arrays(in, o, "t");
    for (int q = 0; q < 6; ++q) CHECK(rm.H[q] == 10 * q);
}

TEST_CASE("preprocessing: shifts, downsampling, bin windows, bin-centred times", "[arrays]") {
    // Two histograms of 6 bins: 1..6 and 10..60.
    std::vector<double> v = {1, 2, 3, 4, 5, 6, 10, 20, 30, 40, 50, 60};
    auto make = [&] { return base(arr("H", {2, 6}, v), arr("sensor_points", {2, 3}, line_points(2))); };
    ArrayOptions o;
    o.time_axis = 1;
    auto hist = [](const Capture& c, std::size_t p) {
        std::vector<float> h;
        for (std::size_t t = 0; t < c.nt(); ++t) h.push_back(c.H[t * c.spatial_size() + p]);
        return h;
    };
    SECTION("roll left by round(shift), zero-filled; negative rolls right; half away from zero") {
        o.shift_bins = {arr("shift", {2}, {2, -1.5})};  // 2 left; -1.5 -> -2: 2 right
        Capture c = capture_from_arrays(make(), o, "t");
        CHECK(hist(c, 0) == std::vector<float>{3, 4, 5, 6, 0, 0});
        CHECK(hist(c, 1) == std::vector<float>{0, 0, 10, 20, 30, 40});
        // The mean of two arrays: (1 + 2) / 2 = 1.5 -> 2; (0 + 1) / 2 = 0.5 -> 1.
        o.shift_bins = {arr("a", {1, 2}, {1, 0}), arr("b", {2, 1}, {2, 1})};
        Capture m = capture_from_arrays(make(), o, "t");
        CHECK(hist(m, 0) == std::vector<float>{3, 4, 5, 6, 0, 0});
        CHECK(hist(m, 1) == std::vector<float>{20, 30, 40, 50, 60, 0});
        // One value shifts all; beyond the window: all zeros.
        o.shift_bins = {arr("s", {1, 1}, {7})};
        Capture z = capture_from_arrays(make(), o, "t");
        CHECK(hist(z, 1) == std::vector<float>(6, 0.0f));
    }
    SECTION("downsample, then max_bins, then skip_bins") {
        o.shift_bins = {arr("shift", {2}, {1, 0})};
        o.downsample_t = 2;
        o.max_bins = 2;
        o.skip_bins = 1;
        Capture c = capture_from_arrays(make(), o, "t");
        // shifted (2 3 4 5 6 0) -> sums (5 9 6) -> first 2 (5 9) -> bin 0 zeroed (0 9)
        CHECK(hist(c, 0) == std::vector<float>{0, 9});
        CHECK(hist(c, 1) == std::vector<float>{0, 70});
        CHECK(c.delta_t == Approx(0.02).epsilon(1e-15));
        CHECK(c.t_start == 0.0);
        // 6 bins / 4: 1 bin, the last two dropped (as the .mat reader's downsampling)
        o.downsample_t = 4;
        o.max_bins = 0;
        o.skip_bins = 0;
        o.shift_bins.clear();
        Capture d = capture_from_arrays(make(), o, "t");
        CHECK(hist(d, 0) == std::vector<float>{10});
    }
    SECTION("bin-centred: t_start moves back half a bin (of the raw width, also when downsampled)") {
        CaptureArrays in = make();
        in.t_start = 0.5;
        o.bin_centred = true;
        Capture c = capture_from_arrays(in, o, "t");
        CHECK(c.t_start == 0.5 - 0.005);
        o.downsample_t = 3;
        Capture d = capture_from_arrays(in, o, "t");
        CHECK(d.t_start == 0.5 - 0.005);  // the start of raw bin 0 is the start of the summed bin 0
        CHECK(d.delta_t == Approx(0.03).epsilon(1e-15));
    }
    SECTION("shifts given in grid order or in the scan's (serpentine) order agree") {
        // 4 histograms, 2 x 2 serpentine; row r holds a spike at bin r + 1.
        std::vector<double> h(4 * 6, 0.0);
        for (int r = 0; r < 4; ++r) h[r * 6 + r + 1] = 1;
        ArrayOptions g;
        g.time_axis = 1;
        g.grid_nx = g.grid_ny = 2;
        g.serpentine = true;
        CaptureArrays in = base(arr("H", {4, 6}, h), arr("sensor_points", {2, 2, 3}, grid_points(2, 2)));
        // grid (ix, iy) <- row 0, 1, 3, 2: its spikes at 1, 2, 4, 3; shifting by those puts every spike at 0
        g.shift_bins = {arr("grid order", {2, 2}, {1, 2, 4, 3})};
        Capture a = capture_from_arrays(in, g, "t");
        g.shift_bins = {arr("scan order", {4}, {1, 2, 3, 4})};
        Capture b = capture_from_arrays(in, g, "t");
        CHECK(a.H == b.H);
        for (int q = 0; q < 4; ++q) CHECK(a.H[q] == 1.0f);
    }
}

TEST_CASE("preprocessing: index points and grid orientation", "[arrays]") {
    SECTION("columns (depth, horizontal, vertical) as indices") {
        // x = C[:,1] * 0.01, y = C[:,2] * 0.01, z = C[:,0] * (c * 16 ps)
        CaptureArrays in = base(arr("H", {2, 2}, ramp(4)), arr("sensor_points", {2, 3}, {0, 64, 55, 1, 64, 55}));
        in.laser_points = arr("laser_points", {2, 3}, {0, 10, 84, 0, 126, 0});
        ArrayOptions o;
        o.point_scale = {ps_to_m(16), 0.01, 0.01};
        o.point_columns = parse_point_columns("z,x,y", "cols");
        Capture c = capture_from_arrays(in, o, "t");
        CHECK(c.sensor_grid.xyz[1].x == Approx(0.64));
        CHECK(c.sensor_grid.xyz[1].y == Approx(0.55));
        CHECK(c.sensor_grid.xyz[1].z == Approx(ps_to_m(16)));
        CHECK(c.laser_grid.xyz[0].x == Approx(0.10));
        CHECK(c.laser_grid.xyz[0].y == Approx(0.84));
        CHECK(c.scene_info["from_arrays"]["point_columns"] == "z,x,y");
    }
    SECTION("a grid whose first axis runs along -y and second along +x is turned to +x, +y") {
        // point (a, b) at (0.1 b, -0.1 a, 0); histogram of (a, b): one spike at bin 4 a + b
        const std::size_t A = 3, B = 4;
        std::vector<double> pts, h(12 * 12, 0.0);
        for (std::size_t a = 0; a < A; ++a)
            for (std::size_t b = 0; b < B; ++b) pts.insert(pts.end(), {0.1 * b, -0.1 * a, 0.0});
        for (std::size_t t = 0; t < 12; ++t) h[t * 12 + t] = 1;  // H (t, a, b): spike at t = a * B + b
        CaptureArrays in = base(arr("H", {12, A, B}, h), arr("sensor_points", {A, B, 3}, pts));
        ArrayOptions o;
        o.orient_grid = true;
        Capture c = capture_from_arrays(in, o, "t");
        REQUIRE(c.sensor_grid.dims == std::vector<std::size_t>{B, A});
        const std::size_t ny = A;
        for (std::size_t i = 0; i < B; ++i)
            for (std::size_t j = 0; j < A; ++j) {
                const Vec3 p = c.sensor_grid.xyz[i * ny + j];
                CHECK(p.x == Approx(0.1 * i));                   // first axis along +x
                CHECK(p.y == Approx(-0.1 * (A - 1) + 0.1 * j));  // second along +y
                // the histogram travelled with its point: the spike of original (a, b)
                const std::size_t a = A - 1 - j, b = i;
                for (std::size_t t = 0; t < 12; ++t) CHECK(c.H[t * 12 + i * ny + j] == (t == a * B + b ? 1.0f : 0.0f));
            }
        CHECK(c.scene_info["from_arrays"]["orient_grid"]["transposed"] == true);
        // An already oriented grid is left as it is.
        CaptureArrays ok = base(arr("H", {2, 2, 3}, ramp(12)), arr("sensor_points", {2, 3, 3}, grid_points(2, 3)));
        Capture same = capture_from_arrays(ok, o, "t");
        for (std::size_t i = 0; i < 12; ++i) CHECK(same.H[i] == static_cast<float>(ramp(12)[i]));
    }
}

TEST_CASE("bad arguments are refused, naming them", "[arrays][errors]") {
    auto good = [] {
        CaptureArrays in = base(arr("H", {4, 5}, ramp(20)), arr("sensor_points", {5, 3}, line_points(5)));
        return in;
    };
    CHECK(refusal(good()).empty());
    {
        CaptureArrays in = good();
        in.H = arr("H", {20}, ramp(20));
        CHECK(starts_with(refusal(in), "H: needs a time axis"));
        in.H = arr("H", {0, 5}, {});
        CHECK(starts_with(refusal(in), "H: is empty"));
        std::vector<double> v = ramp(20);
        v[7] = std::nan("");
        in.H = arr("H", {4, 5}, v);
        CHECK(refusal(in) == "H: contains NaN or Inf");
        v[7] = INFINITY;
        in.H = arr("H", {4, 5}, v);
        CHECK(refusal(in) == "H: contains NaN or Inf");
    }
    for (double dt : {0.0, -0.01, std::nan("")}) {
        CaptureArrays in = good();
        in.delta_t = dt;
        CHECK(starts_with(refusal(in), "delta_t: must be a positive"));
    }
    {
        CaptureArrays in = good();
        in.t_start = INFINITY;
        CHECK(starts_with(refusal(in), "t_start:"));
        in = good();
        in.sensor_points = arr("sensor_points", {5, 2}, std::vector<double>(10, 0.0));
        CHECK(starts_with(refusal(in), "sensor_points: must hold 3-vectors"));
        in.sensor_points = arr("sensor_points", {3, 5}, std::vector<double>(15, 0.0));
        CHECK(refusal(in).find("needs transposing") != std::string::npos);
        in.sensor_points = arr("sensor_points", {0, 3}, {});
        CHECK(starts_with(refusal(in), "sensor_points: is empty"));
        in.sensor_points = arr("sensor_points", {4, 3}, line_points(4));
        CHECK(starts_with(refusal(in), "sensor_points: its shape 4 x 3 does not match H's point axes (5)"));
        std::vector<double> p = line_points(5);
        p[4] = std::nan("");
        in.sensor_points = arr("sensor_points", {5, 3}, p);
        CHECK(starts_with(refusal(in), "sensor_points: contains NaN or Inf"));
    }
    {
        CaptureArrays in = good();
        in.laser_points = arr("laser_points", {4, 3}, line_points(4));
        CHECK(starts_with(refusal(in),
                          "H: its point axes (5) match neither sensor_points (5 x 3) and laser_points (4 x 3)"));
        in.laser_points.reset();
        in.sensor_normals = arr("sensor_normals", {4, 3}, line_points(4));
        CHECK(
            starts_with(refusal(in), "sensor_normals: its shape 4 x 3 is neither one normal nor one per sensor point"));
        in.sensor_normals.reset();
        in.sensor_position = arr("sensor_position", {2}, {1, 2});
        CHECK(starts_with(refusal(in), "sensor_position: must be one position"));
        in.sensor_position.reset();
        in.scene_info = nlohmann::json::array();
        CHECK(starts_with(refusal(in), "scene_info: must be a dictionary"));
    }
    struct Case {
        const char* name;
        std::function<void(ArrayOptions&)> set;
        const char* message;
    };
    const std::vector<Case> cases = {
        {"time_axis", [](ArrayOptions& o) { o.time_axis = 2; }, "time_axis: must be an axis of H, from -2 to 1; got 2"},
        {"serpentine", [](ArrayOptions& o) { o.serpentine = true; }, "serpentine: needs grid"},
        {"grid", [](ArrayOptions& o) { o.grid_nx = 2, o.grid_ny = 2; },
         "grid: 2 x 2 points asked, H holds 5 histograms"},
        {"first_rows", [](ArrayOptions& o) { o.first_rows = 6; }, "first_rows: 6 rows asked, H holds 5"},
        {"downsample_t", [](ArrayOptions& o) { o.downsample_t = 5; }, "downsample_t: leaves no bins"},
        {"downsample_t", [](ArrayOptions& o) { o.downsample_t = 0; }, "downsample_t: must be at least 1"},
        {"skip_bins", [](ArrayOptions& o) { o.skip_bins = 4; }, "skip_bins: 4 bins zeroed of 4"},
        {"skip_bins", [](ArrayOptions& o) { o.max_bins = 2, o.skip_bins = 2; }, "skip_bins: 2 bins zeroed of 2"},
        {"shift_bins",
         [](ArrayOptions& o) {
             o.shift_bins = {arr("shifts", {3}, {1, 2, 3})};
         },
         "shifts: its shape 3 holds neither one shift nor one per histogram (5)"},
        {"shift_bins",
         [](ArrayOptions& o) {
             o.shift_bins = {arr("shifts", {5}, {1, 2, INFINITY, 3, 4})};
         },
         "shifts: contains NaN or Inf"},
        {"point_scale",
         [](ArrayOptions& o) {
             o.point_scale = {1, 2};
         },
         "point_scale: needs one number or three"},
        {"point_scale", [](ArrayOptions& o) { o.point_scale = {0}; }, "point_scale: must be finite and non-zero"},
        {"point_columns",
         [](ArrayOptions& o) {
             o.point_columns = {0, 0, 1};
         },
         "point_columns: must name each"},
        {"orient_grid", [](ArrayOptions& o) { o.orient_grid = true; }, "orient_grid: needs a grid of points"},
    };
    for (const Case& k : cases) {
        INFO(k.name);
        ArrayOptions o;
        o.time_axis = 0;
        k.set(o);
        CHECK(starts_with(refusal(good(), o), k.message));
        // The CLI's spelling of the same option.
        o.cli_names = true;
        const std::string m = refusal(good(), o);
        if (std::string(k.message).rfind("shifts", 0) != 0) CHECK(starts_with(m, o.name(k.name) + ":"));
    }
    CHECK_THROWS_AS(parse_point_columns("x,y", "--point-columns"), InputError);
    CHECK_THROWS_WITH(parse_point_columns("x,y,w", "--point-columns"), Catch::StartsWith("--point-columns: 'x,y,w'"));
    CHECK(parse_point_columns("z,x,y", "c") == std::vector<int>{2, 0, 1});
}

// ---- Files of named arrays ----------------------------------------------------------------------

namespace {

const test::ScratchDir& scratch() {
    static const test::ScratchDir dir("test_capture_arrays");
    return dir;
}

// Every kind of .npy numpy writes, with the values each must read back as (C order).
struct NpyCase {
    std::string name;
    Bytes8 image;
    DType dtype;
    std::vector<std::size_t> shape;
    std::vector<double> values;
};

std::vector<NpyCase> npy_cases() {
    std::vector<NpyCase> c;
    c.push_back({"f4",
                 test::npy_image("<f4", false, {2, 3}, test::raw_bytes(std::vector<float>{1.5f, -2, 3, 4, 5, 6.25f})),
                 DType::Float32,
                 {2, 3},
                 {1.5, -2, 3, 4, 5, 6.25}});
    c.push_back({"f8", test::npy_f8({4}, {0.1, 0.2, 1e300, -0.0}), DType::Float64, {4}, {0.1, 0.2, 1e300, -0.0}});
    c.push_back({"i8",
                 test::npy_image("<i8", false, {3}, test::raw_bytes(std::vector<std::int64_t>{-1, 1ll << 40, 7})),
                 DType::Int64,
                 {3},
                 {-1, static_cast<double>(1ll << 40), 7}});
    c.push_back({"u2_scalar",
                 test::npy_image("<u2", false, {}, test::raw_bytes(std::vector<std::uint16_t>{65535})),
                 DType::UInt16,
                 {},
                 {65535}});
    c.push_back({"u1", test::npy_image("|u1", false, {2, 2}, {0, 255, 7, 8}), DType::UInt8, {2, 2}, {0, 255, 7, 8}});
    c.push_back({"b1", test::npy_image("|b1", false, {3}, {1, 0, 1}), DType::Bool, {3}, {1, 0, 1}});
    // big-endian float64: 1.0 and -2.0
    c.push_back({"f8_big",
                 test::npy_image(">f8", false, {2}, {0x3f, 0xf0, 0, 0, 0, 0, 0, 0, 0xc0, 0, 0, 0, 0, 0, 0, 0}),
                 DType::Float64,
                 {2},
                 {1.0, -2.0}});
    // Fortran order: the (2, 3) array [[1, 2, 3], [4, 5, 6]] stored column by column
    c.push_back({"i2_fortran",
                 test::npy_image("<i2", true, {2, 3}, test::raw_bytes(std::vector<std::int16_t>{1, 4, 2, 5, 3, 6})),
                 DType::Int16,
                 {2, 3},
                 {1, 2, 3, 4, 5, 6}});
    c.push_back({"i4_v2",
                 test::npy_image("<i4", false, {2, 1}, test::raw_bytes(std::vector<std::int32_t>{-5, 9}), 2),
                 DType::Int32,
                 {2, 1},
                 {-5, 9}});
    c.push_back({"empty", test::npy_image("<f4", false, {0, 3}, {}), DType::Float32, {0, 3}, {}});
    return c;
}

void check_arrays(const NamedArrays& f, const std::vector<NpyCase>& cases) {
    REQUIRE(f.arrays.size() == cases.size());
    for (const NpyCase& k : cases) {
        INFO(k.name);
        const NumericArray* a = f.find(k.name);
        REQUIRE(a);
        CHECK(a->dtype == k.dtype);
        CHECK(a->shape == k.shape);
        REQUIRE(a->size() == k.values.size());
        for (std::size_t i = 0; i < k.values.size(); ++i) CHECK(a->at(i) == k.values[i]);
    }
}

std::string write_file(const std::string& name, const Bytes8& b) {
    const std::string p = scratch() / name;
    test::spit_bytes(p, std::vector<char>(b.begin(), b.end()));
    return p;
}

// The npz of a small paired capture under the names nlos.Capture.from_arrays takes.
std::vector<test::ZipMember> capture_members(bool deflate) {
    std::vector<double> h(6 * 4);
    for (std::size_t i = 0; i < h.size(); ++i) h[i] = static_cast<double>(i % 7);
    return {{"H.npy", test::npy_f8({6, 4}, h), deflate, deflate},
            {"sensor_points.npy", test::npy_f8({4, 3}, line_points(4)), deflate, false},
            {"laser_points.npy", test::npy_f8({4, 3}, line_points(4, 0.3)), false, deflate},
            {"delta_t.npy", test::npy_f8({}, {0.0096}), deflate, false}};
}

}  // namespace

TEST_CASE(".npz members, stored, deflated and with ZIP64 fields, read back value for value", "[arrays][npz]") {
    const std::vector<NpyCase> cases = npy_cases();
    for (int variant = 0; variant < 3; ++variant) {
        INFO("variant " << variant);
        std::vector<test::ZipMember> m;
        for (const NpyCase& k : cases) m.push_back({k.name + ".npy", k.image, variant >= 1, variant == 2});
        m.push_back({"notes.txt", {'h', 'i'}, false, false});  // not an array: listed, not read
        const std::string p = write_file("arrays" + std::to_string(variant) + ".npz", test::zip_archive(m));
        NamedArrays f = read_named_arrays(p);
        check_arrays(f, cases);
        CHECK(f.listing().find("notes.txt (not a .npy member)") != std::string::npos);
        CHECK(f.listing().find("f4 (float32 2 x 3)") != std::string::npos);
        // Only the arrays asked for are decoded; the others are still listed.
        std::vector<std::string> only = {"i8"};
        NamedArrays one = read_npz(p, &only);
        REQUIRE(one.arrays.size() == 1);
        CHECK(one.arrays[0].name == "i8");
        CHECK(one.listing().find("u1 (uint8 2 x 2)") != std::string::npos);
    }
}

TEST_CASE("MATLAB level-5 named arrays read back value for value, in C order", "[arrays][mat]") {
    for (bool compress : {false, true}) {
        INFO("compressed " << compress);
        const std::string p = scratch() / (compress ? "named_z.mat" : "named.mat");
        fs::remove(p);
        mat_t* m = Mat_CreateVer(p.c_str(), nullptr, MAT_FT_MAT5);
        REQUIRE(m);
        auto put = [&](const char* name, matio_classes cls, matio_types type, std::vector<std::size_t> dims, void* data,
                       int opt = 0) {
            matvar_t* v = Mat_VarCreate(name, cls, type, static_cast<int>(dims.size()), dims.data(), data, opt);
            REQUIRE(v);
            REQUIRE(Mat_VarWrite(m, v, compress ? MAT_COMPRESSION_ZLIB : MAT_COMPRESSION_NONE) == 0);
            Mat_VarFree(v);
        };
        // column-major: the 2 x 3 matrix [[1, 2, 3], [4, 5, 6]]
        std::vector<double> d = {1, 4, 2, 5, 3, 6};
        put("d", MAT_C_DOUBLE, MAT_T_DOUBLE, {2, 3}, d.data());
        std::vector<std::int32_t> i32 = {7, -8, 9, 10};
        put("counts", MAT_C_INT32, MAT_T_INT32, {4, 1}, i32.data());
        // a 2 x 2 x 2 cube, element (i, j, k) = 100 i + 10 j + k, column-major
        std::vector<std::uint16_t> cube(8);
        for (int i = 0; i < 2; ++i)
            for (int j = 0; j < 2; ++j)
                for (int k = 0; k < 2; ++k)
                    cube[i + 2 * (j + 2 * k)] = static_cast<std::uint16_t>(100 * i + 10 * j + k);
        put("cube", MAT_C_UINT16, MAT_T_UINT16, {2, 2, 2}, cube.data());
        std::vector<std::uint8_t> logical = {1, 0, 1};
        put("mask", MAT_C_UINT8, MAT_T_UINT8, {1, 3}, logical.data(), MAT_F_LOGICAL);
        char text[] = "hello";
        put("label", MAT_C_CHAR, MAT_T_UINT8, {1, 5}, text);
        std::vector<std::int64_t> big = {1ll << 50};
        put("peak", MAT_C_INT64, MAT_T_INT64, {1, 1}, big.data());
        Mat_Close(m);

        NamedArrays f = read_named_arrays(p);
        REQUIRE(f.arrays.size() == 5);  // the char array is listed, not read
        CHECK(f.listing().find("label (char 1 x 5)") != std::string::npos);
        const NumericArray* a = f.find("d");
        REQUIRE(a);
        CHECK(a->dtype == DType::Float64);
        CHECK(a->shape == std::vector<std::size_t>{2, 3});
        CHECK(a->to_double() == std::vector<double>{1, 2, 3, 4, 5, 6});
        a = f.find("counts");
        REQUIRE(a);
        CHECK(a->dtype == DType::Int32);
        CHECK(a->shape == std::vector<std::size_t>{4, 1});
        CHECK(a->to_double() == std::vector<double>{7, -8, 9, 10});
        a = f.find("cube");
        REQUIRE(a);
        CHECK(a->dtype == DType::UInt16);
        for (int i = 0; i < 2; ++i)
            for (int j = 0; j < 2; ++j)
                for (int k = 0; k < 2; ++k) CHECK(a->at((i * 2 + j) * 2 + k) == 100 * i + 10 * j + k);
        a = f.find("mask");
        REQUIRE(a);
        CHECK(a->dtype == DType::Bool);
        CHECK(a->to_double() == std::vector<double>{1, 0, 1});
        a = f.find("peak");
        REQUIRE(a);
        CHECK(a->dtype == DType::Int64);
        CHECK(a->at(0) == static_cast<double>(1ll << 50));
    }
}

TEST_CASE("nlos convert of named arrays: the capture the library builds, and messages naming the files",
          "[arrays][cli]") {
    const std::string& dir = scratch().path();
    for (bool deflate : {false, true}) {
        const std::string p =
            write_file(deflate ? "cap_z.npz" : "cap.npz", test::zip_archive(capture_members(deflate)));
        const std::string out = dir + "/cap.h5";
        fs::remove(out);
        auto r = test::run_cli("convert " + p + " -o " + out, dir);
        INFO(r.err);
        REQUIRE(r.code == 0);
        Capture c = read_capture(out);
        CHECK(c.h_format == HFormat::T_Si);
        CHECK(c.scan_kind() == ScanKind::PairedNonConfocal);
        CHECK(c.shape == std::vector<std::size_t>{6, 4});
        for (std::size_t i = 0; i < c.H.size(); ++i) CHECK(c.H[i] == static_cast<float>(i % 7));
        CHECK(c.delta_t == 0.0096);
        CHECK(c.scene_info["converted_from"] == p);
        // The same through the library.
        NamedArrays f = read_named_arrays(p);
        CaptureArrays in;
        in.H = {"H", *f.find("H")};
        in.sensor_points = {"sensor_points", *f.find("sensor_points")};
        in.laser_points = ArrayArg{"laser_points", *f.find("laser_points")};
        in.delta_t = 0.0096;
        Capture lib = capture_from_arrays(in, {}, "t");
        CHECK(lib.H == c.H);
        CHECK(lib.laser_grid.xyz.size() == c.laser_grid.xyz.size());
    }
    // Arrays in other files (FILE:VAR, and FILE alone for its only array), flags for the rest.
    {
        const std::string h = write_file("h.npz", test::zip_archive({{"counts.npy", test::npy_f8({4, 6}, ramp(24))}}));
        const std::string s =
            write_file("s.npz", test::zip_archive({{"pts.npy", test::npy_f8({4, 3}, line_points(4))}}));
        const std::string out = dir + "/files.h5";
        auto r = test::run_cli("convert " + h + " --H counts --time-axis -1 --sensor-points " + s + " --laser-points " +
                                   s + ":pts --bin-width-ps 32 --bin-centred -o " + out,
                               dir);
        INFO(r.err);
        REQUIRE(r.code == 0);
        Capture c = read_capture(out);
        CHECK(c.scan_kind() == ScanKind::Confocal);
        CHECK(c.shape == std::vector<std::size_t>{6, 4});
        CHECK(c.H[1] == 6.5f);  // (t 0, point 1) = row 1, bin 0 of the (4, 6) array
        CHECK(c.delta_t == ps_to_m(32));
        CHECK(c.t_start == -ps_to_m(32) / 2);
    }
    // A MATLAB file of neither LCT's nor f-k's variables: the error lists its variables and the flags.
    {
        const std::string p = scratch() / "other.mat";
        mat_t* m = Mat_CreateVer(p.c_str(), nullptr, MAT_FT_MAT5);
        REQUIRE(m);
        std::vector<std::int32_t> v(12, 1);
        std::size_t dims[2] = {3, 4};
        matvar_t* x = Mat_VarCreate("counts", MAT_C_INT32, MAT_T_INT32, 2, dims, v.data(), 0);
        Mat_VarWrite(m, x, MAT_COMPRESSION_NONE);
        Mat_VarFree(x);
        Mat_Close(m);
        auto r = test::run_cli("convert " + p + " -o " + dir + "/o.h5", dir);
        test::check_input_error(r, {p, "counts (int32 3 x 4)", "--H VAR", "--sensor-points", "--bin-width-ps"});
        r = test::run_cli("info " + p, dir);
        test::check_input_error(r, {"counts (int32 3 x 4)", "--H VAR"});
        r = test::run_cli("convert " + p + " --H counts --sensor-points nothere --delta-t 0.01 -o " + dir + "/o.h5",
                          dir);
        test::check_input_error(r, {p, "no numeric array `nothere` (--sensor-points)", "counts (int32 3 x 4)"});
        r = test::run_cli("convert " + p + " --H counts --sensor-points counts --delta-t 0.01 -o " + dir + "/o.h5",
                          dir);
        test::check_input_error(r, {"--sensor-points (" + p + ": counts): must hold 3-vectors"});
        CHECK_FALSE(fs::exists(dir + "/o.h5"));
    }
    // Flags of named arrays on a capture file are refused.
    {
        const std::string p = write_file("cap2.npz", test::zip_archive(capture_members(false)));
        REQUIRE(test::run_cli("convert " + p + " -o " + dir + "/c2.h5", dir).code == 0);
        auto r = test::run_cli("convert " + dir + "/c2.h5 --serpentine -o " + dir + "/c3.h5", dir);
        test::check_input_error(r, {"--serpentine: applies to .npz and .mat files of named arrays"});
        r = test::run_cli("convert " + p + " --grid 2y2 -o " + dir + "/c3.h5", dir);
        test::check_input_error(r, {"--grid: '2y2' is not NXxNY"});
        r = test::run_cli("convert " + p + " --delta-t 0.01 --bin-width-ps 32 -o " + dir + "/c3.h5", dir);
        test::check_input_error(r, {"--delta-t: give the bin width once"});
        r = test::run_cli("recon " + p + " --method bp -o " + dir + "/v.h5", dir);
        test::check_input_error(r, {p, "an .npz of named arrays", "nlos convert"});
        CHECK_FALSE(fs::exists(dir + "/c3.h5"));
    }
}

TEST_CASE("damaged .npz files are refused with exit 2, naming the file, leaving no output", "[arrays][npz][errors]") {
    const std::string& dir = scratch().path();
    const Bytes8 good = test::zip_archive(capture_members(true));
    const Bytes8 stored = test::zip_archive(capture_members(false));
    // Offsets in the archives: the end record is the last 22 bytes; its field at +16 is the
    // directory's offset; the directory's first entry holds the first member's sizes at +20, +24
    // and its local header offset at +42.
    auto le32 = [](const Bytes8& b, std::size_t at) {
        return std::uint32_t(b[at]) | (std::uint32_t(b[at + 1]) << 8) | (std::uint32_t(b[at + 2]) << 16) |
               (std::uint32_t(b[at + 3]) << 24);
    };
    auto put32 = [](Bytes8& b, std::size_t at, std::uint32_t v) {
        for (int k = 0; k < 4; ++k) b[at + k] = static_cast<unsigned char>(v >> (8 * k));
    };
    const std::size_t cd_stored = le32(stored, stored.size() - 6);
    // The first member of the stored archive: its .npy header starts after the local header and name.
    const std::size_t npy_at = 30 + std::string("H.npy").size();
    struct Damage {
        std::string what;
        Bytes8 bytes;
        std::string message;
    };
    std::vector<Damage> d;
    for (std::size_t cut : {std::size_t(10), good.size() / 2, good.size() - 1, good.size() - 23})
        d.push_back({"truncated to " + std::to_string(cut), Bytes8(good.begin(), good.begin() + cut), "zip"});
    {
        Bytes8 b = stored;
        put32(b, cd_stored + 24, le32(b, cd_stored + 24) + 8);  // usize != csize of a stored member
        d.push_back({"stored member's size", b, "H.npy"});
        b = stored;
        put32(b, cd_stored + 20, 0x7ffffff0u);  // a member running past the directory
        put32(b, cd_stored + 24, 0x7ffffff0u);
        d.push_back({"huge stored size", b, "H.npy"});
        b = stored;
        put32(b, cd_stored + 42, 0x10000000u);  // local header beyond the file
        d.push_back({"local header offset", b, "H.npy"});
        b = stored;
        put32(b, b.size() - 6, 0x7fffffffu);  // the directory's offset beyond the file
        d.push_back({"directory offset", b, "central directory"});
        b = stored;
        put32(b, cd_stored + 16, le32(b, cd_stored + 16) ^ 1u);  // CRC
        d.push_back({"CRC", b, "CRC-32"});
        b = stored;
        b[npy_at + 1] = 'X';  // the .npy signature (the CRC is checked first: fix it up)
        d.push_back({"npy signature", b, ""});
    }
    {
        // Deflated member: its declared size larger than it inflates to, and smaller; its data flipped;
        // and a ZIP64 size of 2^40 that must not be allocated.
        const std::size_t cd_good = le32(good, good.size() - 6);
        Bytes8 b = good;  // H.npy is deflated with ZIP64 fields: its sizes are in the extra field
        const std::size_t extra = cd_good + 46 + 5 + 4;  // usize (u64), then csize
        b[extra] = static_cast<unsigned char>(b[extra] + 8);
        d.push_back({"deflated size larger", b, "H.npy"});
        b = good;
        b[extra] = static_cast<unsigned char>(b[extra] - 8);
        d.push_back({"deflated size smaller", b, "H.npy"});
        b = good;
        b[extra + 5] = 1;  // usize += 2^40
        d.push_back({"deflated size 2^40", b, "H.npy"});
        b = good;
        const std::size_t data_at = 30 + 5 + 20;  // past the local header, name and ZIP64 extra
        for (std::size_t k = 0; k < 8; ++k) b[data_at + 20 + k] ^= 0x55;
        d.push_back({"deflated data", b, "H.npy"});
    }
    // Valid zips of damaged .npy images.
    auto npz_with_h = [&](const Bytes8& h) {
        std::vector<test::ZipMember> m = capture_members(false);
        m[0].data = h;
        return test::zip_archive(m);
    };
    std::vector<double> h24(24, 1.0);
    d.push_back({"npy shape larger than data", npz_with_h(test::npy_image("<f8", false, {6, 5}, test::raw_bytes(h24))),
                 "needs 240 bytes of data, it holds 192"});
    d.push_back({"npy complex", npz_with_h(test::npy_image("<c8", false, {6, 2}, test::raw_bytes(h24))), "complex"});
    d.push_back({"npy object", npz_with_h(test::npy_image("|O", false, {6, 4}, {})), "unsupported dtype"});
    {
        Bytes8 h = test::npy_image("<f8", false, {6, 4}, test::raw_bytes(h24));
        const std::string junk = "{'descr': '<f8', 'fortran_order': Maybe";
        std::copy(junk.begin(), junk.end(), h.begin() + 10);
        d.push_back({"npy header junk", npz_with_h(h), "damaged .npy header"});
        Bytes8 v = test::npy_image("<f8", false, {6, 4}, test::raw_bytes(h24));
        v[8] = 0xff;  // header length past the data
        v[9] = 0xff;
        d.push_back({"npy header length", npz_with_h(v), "damaged .npy header"});
        Bytes8 big = test::npy_image("<f8", false, {1ull << 40, 1ull << 40}, {});
        d.push_back({"npy absurd shape", npz_with_h(big), "absurdly large"});
    }
    for (Damage& k : d) {
        INFO(k.what);
        if (k.what == "npy signature") {
            // keep the CRC right, so that the .npy check itself answers
            std::vector<test::ZipMember> m = capture_members(false);
            m[0].data[1] = 'X';
            k.bytes = test::zip_archive(m);
            k.message = "not a .npy array";
        }
        const std::string p = write_file("bad.npz", k.bytes);
        const std::string out = dir + "/bad_out.h5";
        auto r = test::run_cli("convert " + p + " -o " + out, dir);
        test::check_input_error(r, {p, k.message});
        CHECK_FALSE(fs::exists(out));
        for (auto& e : fs::directory_iterator(dir))
            CHECK(e.path().filename().string().find(".tmp") == std::string::npos);
        // In process too: an InputError, never another exception.
        CHECK_THROWS_AS(read_named_arrays(p), InputError);
    }
}

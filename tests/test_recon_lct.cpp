// LCT's building blocks: the t -> t^2 resampling operator and the confocal cube's realignment.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "core/error.h"
#include "recon/baselines/confocal_cube.h"
#include "recon/baselines/square_resampler.h"
#include "recon/synthetic.h"
#include "test_captures.h"

using namespace nlos;
using namespace nlos::recon;

TEST_CASE("t^2 resampling conserves the signal's integral", "[recon][lct]") {
    for (std::size_t n : {16, 64, 512, 500}) {
        SquareResampler rs(n);
        std::mt19937 rng(7);
        std::uniform_real_distribution<double> u(0, 1);
        std::vector<double> x(n), y(n), z(n);
        double sx = 0;
        for (auto& v : x) sx += v = u(rng);
        rs.forward(x.data(), y.data());
        double sy = 0;
        for (double v : y) sy += v;
        // Weights are stored in float (relative rounding 6e-8 each), summed in double.
        CHECK(sy == Approx(sx).epsilon(1e-6));
        rs.inverse(y.data(), z.data());
        double sz = 0;
        for (double v : z) sz += v;
        CHECK(sz == Approx(sx).epsilon(1e-6));
    }
}

TEST_CASE("t^2 resampling maps a delta to the bins covering [m^2, (m+1)^2)", "[recon][lct]") {
    const std::size_t n = 64;
    SquareResampler rs(n);
    for (std::size_t m : {0, 1, 7, 31, 32, 63}) {
        std::vector<double> x(n, 0.0), y(n);
        x[m] = 1.0;
        rs.forward(x.data(), y.data());
        // u bin k covers [k n, (k+1) n) in units of dt^2; t bin m squares to [m^2, (m+1)^2).
        double lo = double(m) * m, hi = (m + 1.0) * (m + 1.0);
        double sum = 0;
        for (std::size_t k = 0; k < n; ++k) {
            bool overlaps = k * double(n) < hi && (k + 1) * double(n) > lo;
            INFO("m " << m << " k " << k);
            if (overlaps)
                CHECK(y[k] > 0);
            else
                CHECK(y[k] == 0);
            sum += y[k];
        }
        CHECK(sum == Approx(1.0).epsilon(1e-6));
        // The share of each u bin is the length of t whose square falls in it.
        std::size_t k0 = static_cast<std::size_t>(lo / n);
        double t_end = std::min(std::sqrt((k0 + 1.0) * n), m + 1.0);
        CHECK(y[k0] == Approx(t_end - m).epsilon(1e-6));
    }
    // A late bin (m = 40): its u range [1600, 1681) lies within u bins 25 and 26 (edges 1600, 1664).
    std::vector<double> x(n, 0.0), y(n);
    x[40] = 1.0;
    rs.forward(x.data(), y.data());
    CHECK(y[25] == Approx(std::sqrt(26.0 * 64) - 40).epsilon(1e-6));
    CHECK(y[26] == Approx(41 - std::sqrt(26.0 * 64)).epsilon(1e-6));
    // Inverse: u bin 25 ([1600, 1664)) goes back to t bin 40 ([1600, 1681)) entirely.
    std::vector<double> ub(n, 0.0), tb(n);
    ub[25] = 1.0;
    rs.inverse(ub.data(), tb.data());
    CHECK(tb[40] == Approx(1.0).epsilon(1e-6));
}

TEST_CASE("the confocal cube realigns time zero to the wall", "[recon][lct]") {
    const SynthOptions o = test::synth_options(64, 0.01);
    Capture c = synth_confocal({{Vec3(0, 0, 0.2), 1.0}}, 4, 4, 0.4, o);
    ConfocalCube a = confocal_cube(c, "test");
    REQUIRE(a.nt == 64);
    REQUIRE(a.nx == 4);
    CHECK(a.dx == Approx(0.1));
    CHECK(a.x0 == Approx(-0.15));
    // Shift the window by 10.25 bins: the cube must hold the same data 10.25 bins later.
    Capture s = c;
    s.t_start = -0.1025;  // bin 0 starts 10.25 bins before the wall: the cube drops those
    ConfocalCube b = confocal_cube(s, "test");
    for (std::size_t k = 0; k + 11 < b.nt; ++k) {
        double expect = 0.75 * c.H[(k + 10) * 16 + 5] + 0.25 * c.H[(k + 11) * 16 + 5];
        INFO("bin " << k);
        CHECK(b.column(1, 1)[k] == Approx(expect).margin(1e-9));
    }
    // Non-confocal data is refused with the method's name and the scan type.
    Capture single = synth_single_laser({{Vec3(0, 0, 0.2), 1.0}}, Vec3(0, 0, 0), 4, 4, 0.4, o);
    CHECK_THROWS_AS(confocal_cube(single, "lct"), InputError);
    CHECK(scan_type_name(single) == "single-laser");
    CHECK(scan_type_name(c) == "confocal");
}

// The invisible walls (Fig. 5.6): walls beyond theta = pi/2 give identical confocal data.
#include <catch2/catch.hpp>

#include <cstdio>

#include "analysis/walls.h"
#include "core/error.h"

using namespace nlos::analysis;

namespace {
std::vector<double> sensors() {
    std::vector<double> x;
    for (int i = 0; i <= 20; ++i) x.push_back(0.05 * i);  // 0 .. 1 m
    return x;
}
}  // namespace

TEST_CASE("Eq. 5.5 root counts: identical for every wall beyond pi/2, different below", "[walls]") {
    auto x0 = sensors();
    WallData ref = wall_signal_count(100, x0, 400, 0.01);
    for (double th : {95.0, 120.0, 150.0, 179.0}) {
        WallData d = wall_signal_count(th, x0, 400, 0.01);
        CHECK(d.g == ref.g);  // exact: the count is 1 for R >= x0, 0 before, whatever theta
    }
    // Below pi/2 the wall leans over the aperture: sensors at x0 > 0 see two wall points for
    // x0 cos(theta) < R < x0, so the data differ.
    for (double th : {30.0, 60.0, 85.0}) {
        WallData d = wall_signal_count(th, x0, 400, 0.01);
        CHECK(d.g != ref.g);
        double mx = *std::max_element(d.g.begin(), d.g.end());
        CHECK(mx == 2);
    }
}

TEST_CASE("simulated walls: the support is theta-independent beyond pi/2 and matches the counts", "[walls]") {
    auto x0 = sensors();
    // The wall (4 m) outlasts the window (R up to 2 m) so its far end never shows.
    std::size_t bins = 400;
    double dt = 0.01, ds = 0.0005;
    auto ref = wall_support(wall_signal_simulated(100, x0, bins, dt, 4.0, ds, true));
    for (double th : {120.0, 150.0, 179.0}) {
        auto s = wall_support(wall_signal_simulated(th, x0, bins, dt, 4.0, ds, true));
        CHECK(s == ref);
    }
    auto s60 = wall_support(wall_signal_simulated(60, x0, bins, dt, 4.0, ds, true));
    CHECK(s60 != ref);
    // The support of the simulated data equals where the counts are non-zero, up to the one bin
    // straddling the onset R = x0 cos(theta) (partially covered bins).
    for (double th : {60.0, 150.0}) {
        WallData c = wall_signal_count(th, x0, bins, dt);
        auto s = wall_support(wall_signal_simulated(th, x0, bins, dt, 4.0, ds, false));
        std::size_t diff = 0;
        for (std::size_t i = 0; i < s.size(); ++i) diff += (s[i] != 0) != (c.g[i] != 0);
        CHECK(diff <= x0.size());
    }
}

TEST_CASE("bad wall input", "[walls]") {
    CHECK_THROWS_AS(wall_signal_count(100, {}, 10, 0.01), nlos::InputError);
    CHECK_THROWS_AS(wall_signal_count(100, {0.1}, 10, 0), nlos::InputError);
    CHECK_THROWS_AS(wall_signal_simulated(100, {-0.1}, 10, 0.01, 1, 0.001, false), nlos::InputError);
}

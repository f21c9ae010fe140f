// The background model (recon/background.h) on synthetic counts: a point target's expected
// response, a known floor, Poisson noise with a fixed seed. Its estimate is held to the Poisson
// statistics of what it averages; noiseless data keep no floor and reconstruct bit for bit as
// with --background none.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "core/error.h"
#include "recon/background.h"
#include "recon/method.h"
#include "recon/synthetic.h"
#include "test_captures.h"

using namespace nlos;
using namespace nlos::recon;

namespace {

const Vec3 kTarget(0.04, -0.03, 0.5);

Capture noiseless() { return synth_confocal({{kTarget, 1.0}}, 24, 24, 0.6, test::synth_options(400, 0.006, 0.02)); }

// Poisson counts with mean `photons` signal per scan point plus `floor` per bin.
Capture counts(double photons, double floor, unsigned seed = 5) {
    Capture c = noiseless();
    const std::size_t P = c.spatial_size(), T = c.nt();
    std::vector<double> total(P, 0.0);
    for (std::size_t t = 0; t < T; ++t)
        for (std::size_t p = 0; p < P; ++p) total[p] += c.H[t * P + p];
    double mean_total = 0;
    for (double v : total) mean_total += v / P;
    std::mt19937_64 rng(seed);
    for (std::size_t i = 0; i < c.H.size(); ++i) {
        std::poisson_distribution<int> d(c.H[i] * photons / mean_total + floor);
        c.H[i] = static_cast<float>(d(rng));
    }
    return c;
}

}  // namespace

TEST_CASE("the background floor is estimated within its Poisson error", "[background]") {
    const double b = 0.2;
    Capture c = counts(300, b);
    Background bg = estimate_background(c, "auto");
    REQUIRE(bg.mode == "auto");
    REQUIRE(bg.floor.size() == c.spatial_size());
    REQUIRE(bg.quiet_bins > 100);
    // The global mean averages quiet_bins x P Poisson(b) counts; each point's floor quiet_bins.
    const double se_mean = std::sqrt(b / (double(bg.quiet_bins) * c.spatial_size()));
    const double se_point = std::sqrt(b / double(bg.quiet_bins));
    INFO("mean " << bg.mean << " (floor " << b << ", se " << se_mean << "), quiet bins " << bg.quiet_bins);
    CHECK(std::abs(bg.mean - b) < 4 * se_mean);
    // The points' deviations in units of their standard error: RMS 1 (a chi-square with P degrees
    // of freedom, whose RMS has a relative spread of 1 / sqrt(2P) = 3% here).
    double ss = 0;
    for (float f : bg.floor) ss += (f - b) * (f - b) / (se_point * se_point);
    const double rms = std::sqrt(ss / bg.floor.size());
    INFO("per-point RMS deviation " << rms << " standard errors");
    CHECK(rms > 0.85);
    CHECK(rms < 1.15);
    // The signal ends where the last arrival does: the farthest wall point's round trip, within a
    // segment (1/16 of the window) and the pulse.
    double far = 0;
    for (const Vec3& x : c.sensor_grid.xyz) far = std::max(far, 2 * length(kTarget - x));
    const double seg = c.nt() * c.delta_t / 16;
    INFO("signal end " << bg.signal_end << " m, last arrival " << far << " m, segment " << seg << " m");
    CHECK(bg.signal_end > 2 * kTarget.z);
    CHECK(bg.signal_end < far + 2 * seg);
}

TEST_CASE("bins zeroed before the signal do not bias the floor", "[background]") {
    const double b = 0.2;
    Capture c = counts(300, b);
    const std::size_t P = c.spatial_size();
    for (std::size_t t = 0; t < 40; ++t)
        for (std::size_t p = 0; p < P; ++p) c.H[t * P + p] = 0;  // as --skip-bins does
    Background bg = estimate_background(c, "auto");
    const double se_mean = std::sqrt(b / (double(bg.quiet_bins) * P));
    INFO("mean " << bg.mean << " (floor " << b << ")");
    CHECK(std::abs(bg.mean - b) < 4 * se_mean);
}

TEST_CASE("noiseless data keep no floor and reconstruct unchanged", "[background]") {
    Capture c = noiseless();
    Background bg = estimate_background(c, "auto");
    CHECK(bg.mean == 0);
    CHECK(bg.floor.empty());
    CHECK(std::isinf(bg.signal_end));
    for (const char* m : {"lct", "bp", "rsd"}) {
        Params p;
        p.method = m;
        p.quiet = true;
        p.volume.z_min = 0.4;
        p.volume.z_max = 0.6;
        Volume a = find_method(m).run(c, p);
        p.background = "none";
        Volume n = find_method(m).run(c, p);
        REQUIRE(a.data.size() == n.data.size());
        std::size_t differ = 0;
        for (std::size_t i = 0; i < a.data.size(); ++i) differ += a.data[i] != n.data[i];
        INFO(m);
        CHECK(differ == 0);
    }
}

TEST_CASE("a given floor and bad --background values", "[background]") {
    Capture c = counts(300, 0.2);
    Background bg = estimate_background(c, "0.25");
    CHECK(bg.mode == "value");
    CHECK(bg.mean == 0.25);
    REQUIRE(bg.floor.size() == c.spatial_size());
    CHECK(bg.floor[7] == 0.25f);
    CHECK(estimate_background(c, "none").floor.empty());
    for (const char* bad : {"x", "-1", "nan", "inf", ""}) CHECK_THROWS_AS(estimate_background(c, bad), InputError);
    Params p;
    p.method = "lct";
    p.quiet = true;
    p.background = "loud";
    CHECK_THROWS_AS(find_method("lct").run(c, p), InputError);
}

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

namespace {

// Poisson counts of `photons` signal per point on a floor b_p(t) = floor_of(p) * (1 + drift(t)) plus
// a slow tail tail_of(p) * exp(-t / tau) (the light of multibounce and of the scene around the
// target, still arriving at the end of the window), bins before `zeroed` set to 0 as a preparer does.
struct RealLike {
    double photons = 300, floor = 2.0, tail = 0.0, tau_bins = 150, drift = 0.0;
    double floor_spread = 0.0;        // floors from floor * (1 - spread/2) to floor * (1 + spread/2) across x
    std::size_t zeroed = 0, hot = 0;  // hot: points with 20x the floor
    bool counts = true;
};

Capture real_like(const RealLike& o, std::vector<double>& truth, unsigned seed = 9) {
    Capture c = noiseless();
    const std::size_t P = c.spatial_size(), T = c.nt();
    double mean_total = 0;
    for (std::size_t i = 0; i < c.H.size(); ++i) mean_total += c.H[i] / P;
    truth.assign(P, 0.0);
    for (std::size_t p = 0; p < P; ++p) {
        const double u = c.sensor_grid.xyz[p].x / 0.6 + 0.5;  // 0 .. 1 across the wall
        truth[p] = o.floor * (1 + o.floor_spread * (u - 0.5)) * (p < o.hot ? 20.0 : 1.0);
    }
    std::mt19937_64 rng(seed);
    for (std::size_t t = 0; t < T; ++t)
        for (std::size_t p = 0; p < P; ++p) {
            const double wander = o.drift * std::sin(6.283 * t / 97.0);
            const double mu = c.H[t * P + p] * o.photons / mean_total + truth[p] * (1 + wander) +
                              o.tail * truth[p] / o.floor * std::exp(-double(t) / o.tau_bins);
            std::poisson_distribution<int> d(mu);
            c.H[t * P + p] = t < o.zeroed ? 0.0f : static_cast<float>(o.counts ? d(rng) : mu * 0.37);
        }
    if (!o.counts)
        for (double& v : truth) v *= 0.37;
    return c;
}

double mean_of(const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x / v.size();
    return s;
}

}  // namespace

TEST_CASE("the floor survives what real captures hold", "[background]") {
    struct Case {
        const char* name;
        RealLike o;
        double tol;  // relative error allowed on the mean floor, and per point beyond its Poisson error
    };
    RealLike drift;  // a floor that wanders by +-2.5 %, as measured on a real low-photon capture
    drift.drift = 0.025;
    drift.zeroed = 60;
    RealLike spread;  // floors differing by 2x across the wall
    spread.floor_spread = 0.667;
    RealLike hot;  // a few points at 20x the floor
    hot.hot = 5;
    RealLike tail;  // a tail of light still 1/3 of the floor at the end of the window
    tail.tail = 2.0;
    tail.tau_bins = 220;
    RealLike floats;  // calibrated (non-integer) data
    floats.counts = false;
    RealLike low;  // a floor of 0.5 counts a bin, 20 signal photons a point
    low.floor = 0.5;
    low.photons = 20;
    // Tolerances: the plateau's mean is exact to its Poisson error (below 0.5 % here) plus the drift
    // it averages (the quiet segments sample the wander unevenly: at most its 2.5 %); the tail fit
    // to the fit's own tolerance (5 % of the floor).
    for (const Case& k :
         {Case{"drifting floor, leading bins zeroed", drift, 0.03}, Case{"floors 2x apart", spread, 0.01},
          Case{"hot points", hot, 0.01}, Case{"decaying tail at the window's end", tail, 0.06},
          Case{"non-counts", floats, 0.01}, Case{"0.5 counts, 20 photons", low, 0.02}}) {
        std::vector<double> truth;
        Capture c = real_like(k.o, truth);
        Background bg = estimate_background(c, "auto");
        INFO(k.name << ": estimate '" << bg.estimate << "', mean " << bg.mean << " against " << mean_of(truth) << " ("
                    << bg.reason << ")");
        REQUIRE(bg.floor.size() == c.spatial_size());
        CHECK(std::abs(bg.mean - mean_of(truth)) < k.tol * mean_of(truth));
        // Per point: within 4 Poisson standard errors of its mean over the bins averaged, plus the
        // allowed relative error or the drift the quiet segments may hold (a point's own signal
        // within the tolerance of a quiet segment).
        std::size_t bad = 0;
        for (std::size_t p = 0; p < truth.size(); ++p) {
            const double se = k.o.counts ? std::sqrt(truth[p] / double(bg.quiet_bins)) : 0.0;
            bad += std::abs(bg.floor[p] - truth[p]) > 4 * se + std::max(k.tol, kFloorDrift) * truth[p];
        }
        std::size_t worst = 0;
        for (std::size_t p = 0; p < truth.size(); ++p)
            if (std::abs(bg.floor[p] - truth[p]) > std::abs(bg.floor[worst] - truth[worst])) worst = p;
        INFO("worst point " << worst << ": " << bg.floor[worst] << " against " << truth[worst] << ", quiet bins "
                            << bg.quiet_bins);
        CHECK(bad <= truth.size() / 1000);
        // The falloff cap is set: where the target's return ends (the last arrival, within a segment
        // and the pulse), also when a tail of light goes on past it.
        double far = 0;
        for (const Vec3& x : c.sensor_grid.xyz) far = std::max(far, 2 * length(kTarget - x));
        const double seg = (c.nt() - k.o.zeroed) * c.delta_t / 16;
        INFO("signal end " << bg.signal_end << " m, last arrival " << far << " m, segment " << seg << " m");
        CHECK(bg.signal_end > 2 * kTarget.z);
        CHECK(bg.signal_end < far + 2 * seg);
    }
}

TEST_CASE("a signal filling the window is not taken for a floor, and info says why", "[background]") {
    // No floor, and light at every time of the window (S U's case): no plateau, no floor + decay.
    Capture c = noiseless();
    const std::size_t P = c.spatial_size(), T = c.nt();
    std::mt19937_64 rng(2);
    for (std::size_t t = 0; t < T; ++t)
        for (std::size_t p = 0; p < P; ++p) {
            const double mu = 5 * (1.2 + std::sin(6.283 * t / 180.0)) + c.H[t * P + p] * 1e3;
            std::poisson_distribution<int> d(mu);
            c.H[t * P + p] = static_cast<float>(d(rng));
        }
    Background bg = estimate_background(c, "auto");
    CHECK(bg.floor.empty());
    CHECK(bg.reason.find("no plateau") != std::string::npos);
    CHECK(bg.info()["no_floor_because"].get<std::string>() == bg.reason);
}

TEST_CASE("the falloff gain follows the data's signal-to-noise ratio", "[background]") {
    // 40 signal photons a point on a floor of 2 counts a bin: per bin and point the target's return
    // (a few counts) is near the counting noise (sqrt 2). The gain S / (S + N) must pass the return
    // and fall in the bins that hold only the floor and a smooth tail.
    RealLike o;
    o.photons = 40;
    o.tail = 0.6;
    o.zeroed = 60;
    std::vector<double> truth;
    Capture c = real_like(o, truth);
    Background bg = estimate_background(c, "auto");
    REQUIRE(bg.gain.v.size() == c.nt());
    // The return's bins: the round trips from the wall's points to the target (plus the pulse).
    double near = 1e9, far = 0;
    for (const Vec3& x : c.sensor_grid.xyz) {
        near = std::min(near, 2 * length(kTarget - x));
        far = std::max(far, 2 * length(kTarget - x));
    }
    double in_max = 0, out_max = 0, in_mean = 0;
    std::size_t n_in = 0;
    for (std::size_t k = o.zeroed + 10; k < c.nt(); ++k) {
        const double path = bg.gain.path0 + k * bg.gain.dt;
        if (path > near + 0.03 && path < 0.5 * (near + far)) {
            in_max = std::max(in_max, double(bg.gain.v[k]));
            in_mean += bg.gain.v[k];
            ++n_in;
        } else if (path > far + 0.15) {
            out_max = std::max(out_max, double(bg.gain.v[k]));
        }
    }
    in_mean /= n_in;
    INFO("gain in the return: mean " << in_mean << ", max " << in_max << "; after it: max " << out_max);
    CHECK(in_max > 0.5);
    // Past the return S is the floor's and the tail's spatial variance (their 2x spread across the
    // wall: 0.667^2 / 12 of their square) and the estimate's noise: far below N.
    CHECK(out_max < 0.1);
    CHECK(in_mean > 5 * out_max);
    // Non-count and noiseless data have no gain: the compensation is the plain t^4.
    RealLike floats = o;
    floats.counts = false;
    CHECK(estimate_background(real_like(floats, truth), "auto").gain.empty());
    CHECK(estimate_background(noiseless(), "auto").gain.empty());
    CHECK(estimate_background(c, "none").gain.empty());
}

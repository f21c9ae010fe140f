// Russian roulette is unbiased: on the stock shelf scene (several objects, so light of orders 4 and
// 5 exists), the per-bounce totals with roulette above order 3 agree with the exact estimator's
// within the combined standard error of independent renders.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <vector>

#include "render/config.h"
#include "render/render.h"

using namespace nlos;
using namespace nlos::render;

namespace {

// Per-order totals sum_{points, bins} H of one render, orders 3..5.
std::vector<double> order_totals(int exact_bounces, std::uint64_t seed) {
    RenderConfig cfg = load_render_config(std::string(NLOS_SOURCE_DIR) + "/scenes/stock/shelf.json");
    cfg.sensor_nx = cfg.sensor_ny = 4;
    cfg.bins = 0;  // derived from the scene for 5 bounces
    cfg.start_given = false;
    cfg.samples_per_point = 1024;
    cfg.max_bounces = 5;
    cfg.exact_bounces = exact_bounces;
    cfg.estimator = Estimator::MonteCarlo;  // roulette acts on the paths of every order
    cfg.per_bounce = true;
    cfg.seed = seed;
    RenderRun run;
    run.threads = 0;
    RenderOutput out = render_capture(cfg, run);
    std::vector<double> t;
    for (const Capture& c : out.per_bounce) {
        double s = 0;
        for (float v : c.H) s += v;
        t.push_back(s);
    }
    return t;
}

struct Stat {
    double mean = 0, se = 0;
};
Stat stat(const std::vector<double>& x) {
    Stat s;
    for (double v : x) s.mean += v;
    s.mean /= x.size();
    double var = 0;
    for (double v : x) var += (v - s.mean) * (v - s.mean);
    s.se = std::sqrt(var / (x.size() - 1) / x.size());
    return s;
}

}  // namespace

TEST_CASE("Russian roulette leaves the per-bounce totals unbiased", "[render]") {
    const int K = 8;  // independent seeds per estimator
    std::vector<std::vector<double>> exact(3), rr(3);
    for (int s = 0; s < K; ++s) {
        auto a = order_totals(5, 100 + s), b = order_totals(3, 200 + s);
        REQUIRE(a.size() == 3);
        REQUIRE(b.size() == 3);
        for (int o = 0; o < 3; ++o) {
            exact[o].push_back(a[o]);
            rr[o].push_back(b[o]);
        }
    }
    for (int o = 1; o < 3; ++o) {  // orders 4 and 5, where roulette acts
        Stat e = stat(exact[o]), r = stat(rr[o]);
        double se = std::sqrt(e.se * e.se + r.se * r.se);
        std::printf("order %d: exact %.6g +- %.2g, roulette %.6g +- %.2g\n", o + 3, e.mean, e.se, r.mean, r.se);
        // The signal must be resolved for the comparison to mean anything.
        REQUIRE(e.mean > 10 * e.se);
        // 4 combined standard errors (t with 14 dof: two-sided p ~ 1e-3 for unbiased estimators).
        CHECK(std::abs(e.mean - r.mean) < 4 * se);
    }
    // Order 3 has no roulette in either run: equal in expectation.
    Stat e3 = stat(exact[0]), r3 = stat(rr[0]);
    CHECK(std::abs(e3.mean - r3.mean) < 4 * std::sqrt(e3.se * e3.se + r3.se * r3.se));
}

// What the dataset's scale-out relies on in the renderer: a laser point's result depends neither on
// the thread count nor on which other points are rendered with it, so ranges of points rendered
// apart (as MPI ranks do) and concatenated equal the full render, bit for bit.
#include <catch2/catch.hpp>

#include "render/render.h"
#include "render/scene.h"

using namespace nlos;
using namespace nlos::render;

namespace {

// Two tilted quads (one glossy) in front of a 1 m wall.
Scene test_scene() {
    WallSpec w;
    w.size_u = w.size_v = 1;
    std::vector<Triangle> t;
    std::vector<Material> m(2);
    m[0].albedo = 0.7;
    m[0].two_sided = true;
    m[1].albedo = 0.5;
    m[1].metallic = 0.6;
    m[1].alpha = 0.2;
    m[1].two_sided = true;
    Vec3 a(-0.3, -0.2, 0.6), b(0.1, -0.2, 0.8), c(0.1, 0.2, 0.8), d(-0.3, 0.2, 0.6);
    t.push_back(make_triangle(a, b, c, 0, false));
    t.push_back(make_triangle(a, c, d, 0, false));
    Vec3 e(0.1, -0.1, 0.9), f(0.4, -0.1, 0.7), g(0.4, 0.2, 0.7);
    t.push_back(make_triangle(e, f, g, 1, false));
    return Scene::from_triangles(t, m, {}, w);
}

RenderConfig config(ScanType type) {
    RenderConfig c;
    c.scan_type = type;
    c.sensor_nx = c.sensor_ny = type == ScanType::Confocal ? 6 : 4;
    c.laser_nx = c.laser_ny = 3;
    c.bins = 48;
    c.bin_width = 0.05;
    c.start_given = true;
    c.samples_per_point = 300;  // not a multiple of the block size: a partial last block
    c.max_bounces = 4;
    c.per_bounce = true;
    c.seed = 9;
    c.photons_per_point = 500;
    c.gt_resolution = 8;
    return c;
}

}  // namespace

TEST_CASE("a capture does not depend on the thread count", "[dataset][render]") {
    Scene s = test_scene();
    for (ScanType type : {ScanType::Confocal, ScanType::Exhaustive}) {
        RenderRun one, two;
        one.threads = 1;
        two.threads = 2;
        RenderOutput a = render_scene(s, config(type), one), b = render_scene(s, config(type), two);
        REQUIRE(a.capture.H.size() == b.capture.H.size());
        CHECK(a.capture.H == b.capture.H);  // exact: same samples, same summation order
        REQUIRE(a.per_bounce.size() == 2);
        CHECK(a.per_bounce[1].H == b.per_bounce[1].H);
        double total = 0;
        for (float v : a.capture.H) total += v;
        CHECK(total > 0);  // the scene is seen
    }
}

TEST_CASE("laser-point ranges rendered apart and concatenated equal the full render", "[dataset][render]") {
    Scene s = test_scene();
    for (ScanType type : {ScanType::Confocal, ScanType::Exhaustive}) {
        RenderRun run;
        run.threads = 2;
        RenderPlan plan = plan_render(s, config(type), run);
        const std::size_t L = plan.scan.laser_grid.size();
        IntegratorResult full = integrate_range(s, plan, 0, L);
        // Three uneven ranges, one of them empty (more ranks than points).
        std::size_t cut1 = L / 3, cut2 = L - 1;
        IntegratorResult r0 = integrate_range(s, plan, 0, cut1), r1 = integrate_range(s, plan, cut1, cut1),
                         r2 = integrate_range(s, plan, cut1, cut2), r3 = integrate_range(s, plan, cut2, L);
        CHECK(r1.H.empty());
        std::vector<double> joined = r0.H;
        joined.insert(joined.end(), r2.H.begin(), r2.H.end());
        joined.insert(joined.end(), r3.H.begin(), r3.H.end());
        REQUIRE(joined.size() == full.H.size());
        CHECK(joined == full.H);
        CHECK(r0.paths + r2.paths + r3.paths == full.paths);
        // And the finished captures equal render_scene's.
        IntegratorResult glued = r0;
        glued.lasers = L;
        glued.H = joined;
        RenderOutput a = finish_render(s, plan, glued), b = render_scene(s, config(type), run);
        CHECK(a.capture.H == b.capture.H);
        CHECK_THROWS(finish_render(s, plan, r2));  // a partial result cannot be finished
    }
}

// Relay walls that are not planes: a stepped wall (15 cm step) and a convex cylinder section,
// written by the scene generator (scenes/generators.h). The scan points are the frame's grid
// projected onto the wall mesh with the mesh's normals; the renderer's confocal and single-laser
// transients of a small patch are compared with the measurement equation (docs/design.md)
// integrated here by a 600^2 midpoint rule at the points and normals the test computes from the
// wall's own description. The comparison is shown to fail when the quadrature takes the frame's
// normal (cylinder) or the frame's plane (step) instead, or the patch's albedo 1 % off. Also: a flat wall mesh renders exactly
// as the config's plane, bit-identical output for 1 and 2 threads, grid and laser points off the
// mesh refused, ground truth seen through the wall.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/units.h"
#include "render/config.h"
#include "render/render.h"
#include "render/scene.h"
#include "scenes/generators.h"
#include "scenes/gltf_writer.h"
#include "test_files.h"

using namespace nlos;
using namespace nlos::render;

namespace {

// A Lambertian rectangle of the test: centre, unit axes, the normal of the face the wall sees,
// sides along ex and ey, albedo.
struct Patch {
    Vec3 c, ex, ey, n;
    double a, b, albedo;
};

// A patch facing the wall, turned by yaw / pitch (scenes' convention: R = Ry(yaw) Rx(pitch)), and
// the relay wall `w`, written to `path`.
Patch write_scene(const std::string& path, const scenes::RelayWallParams& w, const Vec3& c, double side, double yaw,
                  double pitch) {
    scenes::PatchParams p;
    p.width = p.height = side;
    p.center = c;
    p.rotation.yaw_deg = yaw;
    p.rotation.pitch_deg = pitch;
    p.albedo = 0.7;
    scenes::SceneModel s = scenes::patch_scene(p);
    scenes::add_relay_wall(s, w, "patch");
    scenes::write_gltf(s, path);
    // The same rotation written out here: Ry(yaw) Rx(pitch) applied to the local axes.
    double cy = std::cos(yaw * kPi / 180), sy = std::sin(yaw * kPi / 180);
    double cp = std::cos(pitch * kPi / 180), sp = std::sin(pitch * kPi / 180);
    auto R = [&](const Vec3& v) {
        Vec3 a(v.x, cp * v.y - sp * v.z, sp * v.y + cp * v.z);  // Rx
        return Vec3(cy * a.x + sy * a.z, a.y, -sy * a.x + cy * a.z);
    };
    return {c, R(Vec3(1, 0, 0)), R(Vec3(0, 1, 0)), R(Vec3(0, 0, -1)), side, side, 0.7};
}

// The wall as the test knows it: position and normal at frame coordinates (u, v), and whether a
// segment between two points passes through it.
struct WallModel {
    scenes::RelayWallParams p;
    // Step: z = 0 below step_x, z = step above (the front level on the edge). Cylinder: the
    // facet through the angles theta_k; the normal interpolates the cylinder's normals at the
    // facet's ends linearly in u.
    void at(double u, double v, Vec3& x, Vec3& n) const {
        if (p.shape == scenes::WallShape::Step) {
            x = Vec3(u, v, u < p.step_x ? 0.0 : p.step);
            n = Vec3(0, 0, 1);
            return;
        }
        const double r = std::abs(p.radius), s = p.radius > 0 ? 1.0 : -1.0;
        const double tm = std::asin(0.5 * p.width / r);
        auto pt = [&](int k, Vec3& q, Vec3& m) {
            double th = -tm + 2 * tm * k / p.segments;
            q = Vec3(r * std::sin(th), v, s * r * (std::cos(th) - 1));
            m = Vec3(s * std::sin(th), 0, std::cos(th));
        };
        for (int k = 0; k < p.segments; ++k) {
            Vec3 a, na, b, nb;
            pt(k, a, na);
            pt(k + 1, b, nb);
            if (u < a.x || u > b.x) continue;
            double t = (u - a.x) / (b.x - a.x);
            x = a + (b - a) * t;
            x.y = v;
            n = normalize(na * (1 - t) + nb * t);
            return;
        }
        FAIL("u outside the wall");
    }
    // A segment from wall point x to y crosses the step's riser (the other levels lie behind
    // every segment that leaves the wall forwards; a convex wall hides nothing).
    bool blocks(const Vec3& x, const Vec3& y) const {
        if (p.shape != scenes::WallShape::Step) return false;
        double dx = y.x - x.x;
        if (dx == 0) return false;
        double t = (p.step_x - x.x) / dx;
        if (!(t > 1e-9 && t < 1 - 1e-9)) return false;
        Vec3 q = x + (y - x) * t;
        double z0 = std::min(0.0, p.step), z1 = std::max(0.0, p.step);
        return q.z > z0 && q.z < z1 && std::abs(q.y) < 0.5 * p.height;
    }
};

// A scan point as the quadrature sees it.
struct Spot {
    Vec3 x, n;
};

// Optional device legs: the laser's and sensor's cos/d^2 at the spots and their lengths in t.
struct Devices {
    bool on = false;
    Vec3 laser, sensor;
};

// The measurement equation over the rectangle by an M x M midpoint rule, binned like the
// capture, with the spots' own normals.
std::vector<double> quadrature(const Patch& P, const WallModel& W, const Spot& l, const Spot& s, const Devices& dev,
                               double rho_w, double t0, double dt, std::size_t nb, int M) {
    std::vector<double> h(nb, 0.0);
    double extra = 0, fall = 1;
    if (dev.on) {
        Vec3 dl = dev.laser - l.x, ds = dev.sensor - s.x;
        extra = length(dl) + length(ds);
        fall = std::max(0.0, dot(l.n, dl) / length(dl)) / length_sq(dl) * std::max(0.0, dot(s.n, ds) / length(ds)) /
               length_sq(ds);
    }
    double dA = (P.a / M) * (P.b / M);
    for (int i = 0; i < M; ++i)
        for (int j = 0; j < M; ++j) {
            Vec3 y = P.c + P.ex * (((i + 0.5) / M - 0.5) * P.a) + P.ey * (((j + 0.5) / M - 0.5) * P.b);
            Vec3 dl = y - l.x, ds = y - s.x;
            double rl = length(dl), rs = length(ds);
            double cl = dot(l.n, dl) / rl, cyl = dot(P.n, -dl) / rl;
            double cs = dot(s.n, ds) / rs, cys = dot(P.n, -ds) / rs;
            if (cl <= 0 || cyl <= 0 || cs <= 0 || cys <= 0) continue;
            if (W.blocks(l.x, y) || W.blocks(s.x, y)) continue;
            double g = rho_w / kPi * cl * cyl / (rl * rl) * P.albedo / kPi * cys * cs / (rs * rs) * rho_w / kPi * dA;
            double b = std::floor((rl + rs + extra - t0) / dt);
            if (b >= 0 && b < static_cast<double>(nb)) h[static_cast<std::size_t>(b)] += g * fall;
        }
    return h;
}

struct Stats {
    std::vector<double> mean, se;
};

// Per value, the mean over the K runs and its seed-to-seed standard error.
Stats seed_stats(const std::vector<std::vector<double>>& runs) {
    const double K = static_cast<double>(runs.size());
    const std::size_t n = runs[0].size();
    Stats s{std::vector<double>(n, 0.0), std::vector<double>(n, 0.0)};
    for (auto& r : runs)
        for (std::size_t i = 0; i < n; ++i) s.mean[i] += r[i] / K;
    for (auto& r : runs)
        for (std::size_t i = 0; i < n; ++i) s.se[i] += (r[i] - s.mean[i]) * (r[i] - s.mean[i]) / (K - 1);
    for (auto& v : s.se) v = std::sqrt(v / K);
    return s;
}

std::string g(double x) {
    char b[32];
    std::snprintf(b, sizeof b, "%.6g", x);
    return b;
}

struct Verdict {
    int tested = 0, failed = 0;
    std::string first;  // the first failure, for the message
};

// Rendered H (nb bins x cols, mean and SE over seeds) against the quadrature, per bin and per
// column total, as tests/test_render_patch.cpp compares: 5 combined standard errors (renderer's
// seed-to-seed SE over 16 seeds; quadrature error |Q_M - Q_M/2|) and 1e-6 of the peak; bins
// expected to get fewer than 30 area samples over all seeds are left to the column totals.
Verdict compare(const Stats& bins, const Stats& totals, const std::vector<std::vector<double>>& q,
                const std::vector<std::vector<double>>& q_half, std::size_t nb, std::size_t cols, double area_samples) {
    Verdict v;
    double peak = 0;
    for (auto& c : q)
        for (double x : c) peak = std::max(peak, x);
    if (!(peak > 0)) {
        v.failed = 1;
        v.first = "the quadrature is zero";
        return v;
    }
    for (std::size_t col = 0; col < cols; ++col) {
        double qs = 0;
        for (double x : q[col]) qs += x;
        for (std::size_t b = 0; b < nb; ++b) {
            double r = bins.mean[b * cols + col], se = bins.se[b * cols + col];
            double qq = q[col][b], qe = std::abs(q[col][b] - q_half[col][b]);
            if (qs > 0 && qq / qs * area_samples < 30) continue;
            double tol = 5.0 * std::sqrt(se * se + qe * qe) + 1e-6 * peak;
            ++v.tested;
            if (std::abs(r - qq) > tol && v.failed++ == 0)
                v.first = "column " + std::to_string(col) + " bin " + std::to_string(b) + ": render " + g(r) + " +- " +
                          g(se) + ", quadrature " + g(qq);
        }
        ++v.tested;
        if (std::abs(totals.mean[col] - qs) > 5.0 * totals.se[col] + 1e-5 * qs && v.failed++ == 0)
            v.first = "column " + std::to_string(col) + " total: render " + g(totals.mean[col]) + " +- " +
                      g(totals.se[col]) + ", quadrature " + g(qs);
    }
    return v;
}

RenderConfig scan_config(const std::string& scene, ScanType type, std::size_t nx, std::size_t ny, double su,
                         double sv) {
    RenderConfig c;
    c.estimator = Estimator::MonteCarlo;  // these cases test the paths (the deterministic third bounce: below)
    c.scene_path = scene;
    c.json = nlohmann::json::object();
    c.gt_resolution = 8;
    c.scan_type = type;
    c.sensor_nx = nx;
    c.sensor_ny = ny;
    c.scan_size_u = su;
    c.scan_size_v = sv;
    return c;
}

// The frame's grid point (ix, iy) of an nx x ny grid over su x sv (cell centres).
void grid_uv(std::size_t i, std::size_t ny, std::size_t nx, double su, double sv, double& u, double& v) {
    std::size_t ix = i / ny, iy = i % ny;
    u = ((ix + 0.5) / nx - 0.5) * su;
    v = ((iy + 0.5) / ny - 0.5) * sv;
}

// K = 16 seeds of a render: H's bins and column totals (mean and SE), and the first capture.
struct Rendered {
    Capture c0;
    std::size_t nb = 0, cols = 0;
    Stats bins, totals;
    double area_samples = 0;
};

Rendered render_seeds(const Scene& scene, RenderConfig cfg, int K = 16) {
    Rendered r;
    std::vector<std::vector<double>> runs, tots;
    for (int k = 0; k < K; ++k) {
        cfg.seed = 1000 + k;
        Capture c = render_scene(scene, cfg, {}).capture;
        if (k == 0) {
            r.c0 = c;
            r.nb = c.nt();
            r.cols = c.spatial_size();
        }
        runs.emplace_back(c.H.begin(), c.H.end());
        std::vector<double> t(r.cols, 0.0);
        for (std::size_t b = 0; b < r.nb; ++b)
            for (std::size_t col = 0; col < r.cols; ++col) t[col] += c.H[b * r.cols + col];
        tots.push_back(t);
    }
    r.bins = seed_stats(runs);
    r.totals = seed_stats(tots);
    r.area_samples = 0.5 * static_cast<double>(cfg.samples_per_point) * K;
    return r;
}

// A spot at frame coordinates (u, v): where the test puts the scan point and its normal.
using SpotFn = std::function<Spot(double, double)>;

// The render against the quadrature with the spots from `spot`: confocal (laser = sensor at each
// grid point) or one laser at (lu, lv) with every grid point a sensor.
Verdict check(const Rendered& R, const Patch& P, const WallModel& W, const SpotFn& spot, const Devices& dev,
              const RenderConfig& cfg, double lu = 0, double lv = 0) {
    std::vector<std::vector<double>> q(R.cols), qh(R.cols);
    const Capture& c = R.c0;
    for (std::size_t col = 0; col < R.cols; ++col) {
        double u, v;
        grid_uv(col, cfg.sensor_ny, cfg.sensor_nx, cfg.scan_size_u, cfg.scan_size_v, u, v);
        Spot s = spot(u, v), l = cfg.scan_type == ScanType::Confocal ? s : spot(lu, lv);
        q[col] = quadrature(P, W, l, s, dev, 0.8, c.t_start, c.delta_t, R.nb, 600);
        qh[col] = quadrature(P, W, l, s, dev, 0.8, c.t_start, c.delta_t, R.nb, 300);
    }
    return compare(R.bins, R.totals, q, qh, R.nb, R.cols, R.area_samples);
}

// The capture's grids hold the points and normals the test computes (float32 mesh vertices:
// 1e-6).
void check_grid(const Capture& c, const RenderConfig& cfg, const SpotFn& spot) {
    REQUIRE(c.sensor_grid.format == GridFormat::X_Y_3);
    REQUIRE(c.sensor_grid.size() == cfg.sensor_nx * cfg.sensor_ny);
    for (std::size_t i = 0; i < c.sensor_grid.size(); ++i) {
        double u, v;
        grid_uv(i, cfg.sensor_ny, cfg.sensor_nx, cfg.scan_size_u, cfg.scan_size_v, u, v);
        Spot s = spot(u, v);
        INFO("grid point " << i << " at u = " << u << ", v = " << v);
        CHECK(length(c.sensor_grid.xyz[i] - s.x) < 1e-6);
        CHECK(length(c.sensor_grid.normals[i] - s.n) < 1e-6);
    }
}

scenes::RelayWallParams step_wall() {
    scenes::RelayWallParams w;
    w.shape = scenes::WallShape::Step;
    w.width = 1.0;
    w.height = 0.6;
    w.step = 0.15;
    w.step_x = 0;
    return w;
}

scenes::RelayWallParams cylinder_wall() {
    scenes::RelayWallParams w;
    w.shape = scenes::WallShape::Cylinder;
    w.width = w.height = 1.0;
    w.radius = 0.8;  // convex: the section's normals turn up to 39 degrees from the frame's
    w.segments = 32;
    return w;
}

}  // namespace

TEST_CASE("a stepped wall: transients of a patch match quadrature at the true scan points", "[render][wall]") {
    const test::ScratchDir dir("test_render_wall");
    const std::string path = dir / "step.gltf";
    WallModel W{step_wall()};
    // A 0.2 m patch at 0.8 m, half in front of each level. Its light arrives after 1.24 m of path;
    // the riser's (laser spot -> riser -> sensor spot, every spot within 0.53 m of every riser
    // point) before 1.05 m, outside the default window, which starts at the patch's earliest path.
    Patch P = write_scene(path, W.p, Vec3(0.02, -0.03, 0.8), 0.2, 10, -8);
    WallSpec wall;
    Scene scene = Scene::load_gltf(path, wall, false);
    REQUIRE(scene.wall_is_mesh());
    REQUIRE_FALSE(scene.wall_is_planar());
    CHECK(wall.center.z == 0.0);
    CHECK(wall.size_u == 1.0);
    SpotFn truth = [&](double u, double v) {
        Spot s;
        W.at(u, v, s.x, s.n);
        return s;
    };
    SpotFn on_plane = [](double u, double v) { return Spot{Vec3(u, v, 0), Vec3(0, 0, 1)}; };

    SECTION("confocal") {
        RenderConfig cfg = scan_config(path, ScanType::Confocal, 4, 2, 0.6, 0.6);
        cfg.samples_per_point = 4096;
        Rendered R = render_seeds(scene, cfg);
        check_grid(R.c0, cfg, truth);
        CHECK(R.c0.t_start > 1.05);
        Verdict ok = check(R, P, W, truth, {}, cfg);
        INFO(ok.first);
        CHECK(ok.tested > 8 * 3);
        CHECK(ok.failed == 0);
        // The test has the power to see scan points left on the frame's plane.
        Verdict wrong = check(R, P, W, on_plane, {}, cfg);
        CHECK(wrong.failed > 0);
        P.albedo *= 1.01;  // and a 1 % error in H
        CHECK(check(R, P, W, truth, {}, cfg).failed > 0);
    }
    SECTION("single laser") {
        RenderConfig cfg = scan_config(path, ScanType::Single, 4, 2, 0.6, 0.6);
        cfg.laser_points = {Vec3(-0.15, 0.1, 0.0)};
        cfg.samples_per_point = 4096;
        Rendered R = render_seeds(scene, cfg);
        check_grid(R.c0, cfg, truth);
        CHECK(length(R.c0.laser_grid.xyz[0] - Vec3(-0.15, 0.1, 0)) < 1e-12);
        Verdict ok = check(R, P, W, truth, {}, cfg, -0.15, 0.1);
        INFO(ok.first);
        CHECK(ok.tested > 8 * 3);
        CHECK(ok.failed == 0);
        Verdict wrong = check(R, P, W, on_plane, {}, cfg, -0.15, 0.1);
        CHECK(wrong.failed > 0);
        P.albedo *= 1.01;  // and a 1 % error in H
        CHECK(check(R, P, W, truth, {}, cfg, -0.15, 0.1).failed > 0);
    }
}

TEST_CASE("a stepped wall: the riser's own light matches quadrature", "[render][wall]") {
    // Laser spot -> riser -> sensor spot: third-bounce light a planar wall cannot have, found only
    // by cosine directions from the spot (area sampling draws hidden points). The patch is out of
    // the window.
    const test::ScratchDir dir("test_render_wall");
    const std::string path = dir / "riser.gltf";
    WallModel W{step_wall()};
    write_scene(path, W.p, Vec3(0, 0, 2.5), 0.2, 0, 0);
    WallSpec wall;
    Scene scene = Scene::load_gltf(path, wall, false);
    // The riser as the test knows it: x = 0, 0 < z < 0.15, |y| < 0.3, facing -x, the wall's albedo.
    Patch riser{Vec3(0, 0, 0.075), Vec3(0, 0, 1), Vec3(0, 1, 0), Vec3(-1, 0, 0), 0.15, 0.6, 0.8};
    SpotFn truth = [&](double u, double v) {
        Spot s;
        W.at(u, v, s.x, s.n);
        return s;
    };
    RenderConfig cfg = scan_config(path, ScanType::Confocal, 4, 2, 0.6, 0.6);
    cfg.samples_per_point = 8192;
    cfg.start_given = true;
    cfg.t_start = 0;
    cfg.bins = 125;  // 1.2 m: the riser's light, not the patch's (after 4.4 m)
    Rendered R = render_seeds(scene, cfg);
    // Only the lower level's points see the riser.
    for (std::size_t col = 0; col < R.cols; ++col) CHECK((R.totals.mean[col] > 0) == (col < 4));
    // Its samples come from the direction technique: (1 - area_fraction) of them.
    R.area_samples = 0.5 * cfg.samples_per_point * 16;
    Verdict ok = check(R, riser, W, truth, {}, cfg);
    INFO(ok.first);
    CHECK(ok.tested > 4 * 3);
    CHECK(ok.failed == 0);
    riser.albedo *= 1.01;
    CHECK(check(R, riser, W, truth, {}, cfg).failed > 0);
}

TEST_CASE("a cylinder-section wall: transients of a patch match quadrature with the mesh's normals", "[render][wall]") {
    const test::ScratchDir dir("test_render_wall");
    const std::string path = dir / "cylinder.gltf";
    WallModel W{cylinder_wall()};
    Patch P = write_scene(path, W.p, Vec3(0.03, 0.02, 0.75), 0.2, -12, 6);
    WallSpec wall;
    Scene scene = Scene::load_gltf(path, wall, false);
    REQUIRE(scene.wall_is_mesh());
    REQUIRE_FALSE(scene.wall_is_planar());
    REQUIRE_FALSE(scene.wall_vertex_normals().empty());
    SpotFn truth = [&](double u, double v) {
        Spot s;
        W.at(u, v, s.x, s.n);
        return s;
    };
    // The mistake the test must catch: the true points with the frame's normal.
    SpotFn frame_normal = [&](double u, double v) {
        Spot s = truth(u, v);
        s.n = Vec3(0, 0, 1);
        return s;
    };

    SECTION("confocal") {
        RenderConfig cfg = scan_config(path, ScanType::Confocal, 4, 2, 0.8, 0.6);
        cfg.samples_per_point = 4096;
        Rendered R = render_seeds(scene, cfg);
        check_grid(R.c0, cfg, truth);
        Verdict ok = check(R, P, W, truth, {}, cfg);
        INFO(ok.first);
        CHECK(ok.tested > 8 * 3);
        CHECK(ok.failed == 0);
        Verdict wrong = check(R, P, W, frame_normal, {}, cfg);
        CHECK(wrong.failed > 0);
        P.albedo *= 1.01;  // and a 1 % error in H
        CHECK(check(R, P, W, truth, {}, cfg).failed > 0);
    }
    SECTION("single laser, wall legs in t and the devices' cos/d^2") {
        RenderConfig cfg = scan_config(path, ScanType::Single, 4, 2, 0.8, 0.6);
        // On the smooth cylinder, 0.2 mm in front of the facet: moved onto the mesh.
        const double lu = 0.2, lv = 0.1, r = 0.8;
        cfg.laser_points = {Vec3(lu, lv, std::sqrt(r * r - lu * lu) - r)};
        cfg.samples_per_point = 4096;
        cfg.include_wall_legs = true;
        cfg.device_falloff = true;
        cfg.devices_given = true;
        cfg.laser_position = Vec3(-0.7, 0.0, 0.9);
        cfg.sensor_position = Vec3(0.6, 0.2, 1.0);
        Devices dev{true, cfg.laser_position, cfg.sensor_position};
        Rendered R = render_seeds(scene, cfg);
        check_grid(R.c0, cfg, truth);
        Spot l = truth(lu, lv);
        CHECK(length(R.c0.laser_grid.xyz[0] - l.x) < 1e-6);
        CHECK(length(R.c0.laser_grid.normals[0] - l.n) < 1e-6);
        CHECK(R.c0.t_accounts_first_and_last_bounces);
        Verdict ok = check(R, P, W, truth, dev, cfg, lu, lv);
        INFO(ok.first);
        CHECK(ok.tested > 8 * 3);
        CHECK(ok.failed == 0);
        Verdict wrong = check(R, P, W, frame_normal, dev, cfg, lu, lv);
        CHECK(wrong.failed > 0);
        P.albedo *= 1.01;  // and a 1 % error in H
        CHECK(check(R, P, W, truth, dev, cfg, lu, lv).failed > 0);
    }
}

TEST_CASE("non-planar walls: bit-identical for 1 and 2 threads", "[render][wall][determinism]") {
    const test::ScratchDir dir("test_render_wall");
    scenes::RelayWallParams concave = cylinder_wall();
    concave.radius = -0.8;  // the inside of a column: wall -> wall light everywhere
    for (auto w : {step_wall(), cylinder_wall(), concave}) {
        const std::string path = dir / "d.gltf";
        write_scene(path, w, Vec3(0, 0.1, 0.7), 0.3, 15, 0);
        WallSpec wall;
        Scene scene = Scene::load_gltf(path, wall, false);
        for (ScanType st : {ScanType::Confocal, ScanType::Single}) {
            RenderConfig cfg = scan_config(path, st, 3, 3, 0.9, 0.9);
            cfg.samples_per_point = 1000;  // not a multiple of the block size
            cfg.max_bounces = 4;           // wall -> wall paths (the step's riser)
            Capture a = render_scene(scene, cfg, {1, true}).capture;
            Capture b = render_scene(scene, cfg, {2, true}).capture;
            REQUIRE(a.H.size() == b.H.size());
            CHECK(std::memcmp(a.H.data(), b.H.data(), a.H.size() * sizeof(float)) == 0);
            double tot = 0;
            for (float x : a.H) tot += x;
            CHECK(tot > 0);
        }
    }
}

TEST_CASE("a flat wall mesh renders exactly as the config's plane", "[render][wall]") {
    const test::ScratchDir dir("test_render_wall");
    scenes::RelayWallParams none, plane;
    plane.shape = scenes::WallShape::Plane;
    plane.width = plane.height = 1.0;
    write_scene(dir / "none.gltf", none, Vec3(0.05, 0, 0.7), 0.25, 20, 5);
    write_scene(dir / "plane.gltf", plane, Vec3(0.05, 0, 0.7), 0.25, 20, 5);
    RenderConfig a = scan_config(dir / "none.gltf", ScanType::Confocal, 4, 3, 0.8, 0.6);
    a.wall_given = true;
    a.wall.size_u = a.wall.size_v = 1.0;
    a.samples_per_point = 2000;
    a.max_bounces = 4;
    RenderConfig b = a;
    b.scene_path = dir / "plane.gltf";
    b.wall_given = false;  // the frame from the node's extras
    for (ScanType st : {ScanType::Confocal, ScanType::Single}) {
        a.scan_type = b.scan_type = st;
        Capture ca = render_capture(a, {}).capture, cb = render_capture(b, {}).capture;
        REQUIRE(ca.H.size() == cb.H.size());
        CHECK(std::memcmp(ca.H.data(), cb.H.data(), ca.H.size() * sizeof(float)) == 0);
        CHECK(ca.t_start == cb.t_start);
        for (std::size_t i = 0; i < ca.sensor_grid.size(); ++i) {
            CHECK(ca.sensor_grid.xyz[i] == cb.sensor_grid.xyz[i]);
            CHECK(ca.sensor_grid.normals[i] == cb.sensor_grid.normals[i]);
        }
        CHECK_FALSE(cb.scene_info["relay_wall"].contains("surface"));
    }
}

TEST_CASE("scan points off the wall mesh are refused", "[render][wall][errors]") {
    const test::ScratchDir dir("test_render_wall");
    const std::string path = dir / "step.gltf";
    write_scene(path, step_wall(), Vec3(0, 0, 0.8), 0.2, 0, 0);
    WallSpec wall;
    Scene scene = Scene::load_gltf(path, wall, false);
    auto error = [&](const RenderConfig& c) {
        try {
            render_scene(scene, c, {});
        } catch (const InputError& e) { return std::string(e.what()); }
        return std::string();
    };
    auto has = [](const std::string& s, const std::string& sub) { return s.find(sub) != std::string::npos; };
    RenderConfig cfg = scan_config(path, ScanType::Confocal, 4, 4, 1.4, 1.4);  // wider than the 1 m wall
    cfg.file = "cap.json";
    cfg.samples_per_point = 16;
    std::string e = error(cfg);
    INFO(e);
    CHECK(has(e, "cap.json: scan.sensor_grid"));
    CHECK(has(e, "grid point [0, 0] at (-0.525, -0.525"));
    CHECK(has(e, "no relay-wall surface"));
    CHECK(has(e, path));

    cfg.scan_type = ScanType::Exhaustive;
    cfg.scan_size_u = cfg.scan_size_v = 0.8;
    cfg.laser_nx = cfg.laser_ny = 2;
    CHECK(error(cfg).empty());

    // Single-laser points: on the mesh (or within 1 mm of it along the normal), else refused.
    cfg.scan_type = ScanType::Single;
    cfg.laser_points = {Vec3(0.2, 0.0, 0.0)};  // on the frame's plane, 15 cm behind the raised level
    e = error(cfg);
    CHECK(has(e, "cap.json: scan.laser_points"));
    CHECK(has(e, "lies 0.15 m from the relay-wall mesh"));
    cfg.laser_points = {Vec3(0.2, 0.0, 0.1505)};
    CHECK(error(cfg).empty());
    cfg.laser_points = {Vec3(0.7, 0.0, 0.15)};  // beside the wall
    CHECK(has(error(cfg), "has no relay-wall surface"));
    // The default laser point, the wall's centre, sits on the step's edge: the front level.
    cfg.laser_points.clear();
    Capture c = render_scene(scene, cfg, {}).capture;
    CHECK(length(c.laser_grid.xyz[0] - Vec3(0, 0, 0.15)) < 1e-7);
}

TEST_CASE("ground truth sees the hidden scene through a wall standing out of the frame's plane", "[render][wall]") {
    const test::ScratchDir dir("test_render_wall");
    const std::string path = dir / "gt.gltf";
    // A 0.4 m patch facing the wall at z = 0.75 across the step's edge (the wall: 1 x 0.6 m).
    write_scene(path, step_wall(), Vec3(0, 0, 0.75), 0.4, 0, 0);
    WallSpec wall;
    Scene scene = Scene::load_gltf(path, wall, false);
    nlohmann::json gt = ground_truth(scene, 20);
    REQUIRE(gt["depth"].size() == 20);
    int hits = 0;
    for (int i = 0; i < 20; ++i)
        for (int j = 0; j < 20; ++j) {
            double x = ((i + 0.5) / 20 - 0.5) * 1.0, y = ((j + 0.5) / 20 - 0.5) * 0.6;
            double d = gt["depth"][i][j];
            bool inside = std::abs(x) < 0.2 && std::abs(y) < 0.2;
            CHECK((d >= 0) == inside);
            if (inside) {
                ++hits;
                CHECK(d == Approx(0.75));  // from the frame's plane, behind the raised level too
            }
        }
    CHECK(hits == 8 * 14);
    CHECK(gt.contains("depth_from"));
}

namespace {

std::string b64(const std::vector<unsigned char>& d) {
    static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string o;
    for (std::size_t i = 0; i < d.size(); i += 3) {
        unsigned v = d[i] << 16 | (i + 1 < d.size() ? d[i + 1] << 8 : 0) | (i + 2 < d.size() ? d[i + 2] : 0);
        o += t[(v >> 18) & 63];
        o += t[(v >> 12) & 63];
        o += i + 1 < d.size() ? t[(v >> 6) & 63] : '=';
        o += i + 2 < d.size() ? t[v & 63] : '=';
    }
    return o;
}

// A ridge: columns x = -0.5, 0, 0.5 at z = 0, 0.1, 0, rows y = +-0.5, with vertex normals
// (-0.4, 0, 1), (0, 0, 1), (0.4, 0, 1) (unnormalised) and no material. Node 0 is the relay wall,
// scaled by `sx` along x, with `extras`; node 1 the same mesh as a hidden object at z = 0.8.
void write_ridge(const std::string& path, double sx, const std::string& extras) {
    float pos[18] = {-0.5f, -0.5f, 0, -0.5f, 0.5f, 0, 0, -0.5f, 0.1f, 0, 0.5f, 0.1f, 0.5f, -0.5f, 0, 0.5f, 0.5f, 0};
    float nrm[18] = {-0.4f, 0, 1, -0.4f, 0, 1, 0, 0, 1, 0, 0, 1, 0.4f, 0, 1, 0.4f, 0, 1};
    std::uint16_t idx[12] = {0, 2, 3, 0, 3, 1, 2, 4, 5, 2, 5, 3};  // counter-clockwise seen from +z
    std::vector<unsigned char> buf(sizeof pos + sizeof nrm + sizeof idx);
    std::memcpy(buf.data(), pos, sizeof pos);
    std::memcpy(buf.data() + sizeof pos, nrm, sizeof nrm);
    std::memcpy(buf.data() + sizeof pos + sizeof nrm, idx, sizeof idx);
    char json[4096];
    std::snprintf(json, sizeof json, R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0, 1]}],
 "nodes": [{"name": "relay_wall", "mesh": 0, "scale": [%.17g, 1, 1]%s},
           {"name": "object", "mesh": 0, "translation": [0, 0, 0.8]}],
 "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2}]}],
 "buffers": [{"byteLength": %zu, "uri": "data:application/octet-stream;base64,%s"}],
 "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 72}, {"buffer": 0, "byteOffset": 72, "byteLength": 72},
                 {"buffer": 0, "byteOffset": 144, "byteLength": 24}],
 "accessors": [{"bufferView": 0, "componentType": 5126, "count": 6, "type": "VEC3", "min": [-0.5, -0.5, 0], "max": [0.5, 0.5, 0.1]},
               {"bufferView": 1, "componentType": 5126, "count": 6, "type": "VEC3"},
               {"bufferView": 2, "componentType": 5123, "count": 12, "type": "SCALAR"}]})",
                  sx, extras.empty() ? "" : (", \"extras\": " + extras).c_str(), buf.size(), b64(buf).c_str());
    std::ofstream(path) << json;
}

}  // namespace

TEST_CASE("wall meshes from glTF: vertex normals through node transforms, the frame in extras", "[render][wall]") {
    const test::ScratchDir dir("test_render_wall");
    const std::string path = dir / "ridge.gltf";
    const std::string frame =
        R"({"relay_wall_frame": {"center": [0, 0, 0], "normal": [0, 0, 1], "up": [0, 1, 0], "size": [2, 1]}})";
    // Scaled by 2 along x (normals by the inverse transpose: (n.x / 2, n.y, n.z)), and mirrored
    // too (a negative determinant swaps the triangles' vertex order): the same wall.
    for (double sx : {2.0, -2.0}) {
        INFO("scale x " << sx);
        write_ridge(path, sx, frame);
        WallSpec wall;
        Scene scene = Scene::load_gltf(path, wall, false);
        REQUIRE(scene.wall_is_mesh());
        REQUIRE_FALSE(scene.wall_is_planar());
        CHECK(wall.size_u == 2.0);
        CHECK(wall.size_v == 1.0);
        RenderConfig cfg = scan_config(path, ScanType::Confocal, 4, 1, 2.0, 1.0);
        ScanGeometry g = make_scan(cfg, scene);
        // Grid u = -0.75, -0.25, 0.25, 0.75 (world x): on the strips x in [-1, 0] and [0, 1],
        // a quarter or three quarters of the way up the ridge.
        const Vec3 side = normalize(Vec3(-0.2, 0, 1)), top(0, 0, 1);
        for (std::size_t i = 0; i < 4; ++i) {
            double u = -0.75 + 0.5 * i, t = 1 - std::abs(u);  // t: 0 at the strip's outer edge, 1 on the ridge
            Vec3 outer = u < 0 ? side : Vec3(-side.x, 0, side.z);
            Vec3 n = normalize(outer * (1 - t) + top * t);
            CHECK(length(g.sensor_grid.xyz[i] - Vec3(u, 0, 0.1 * t)) < 1e-7);
            CHECK(length(g.sensor_grid.normals[i] - n) < 1e-6);
        }
    }
    // Without extras the frame is derived from the triangles (area-weighted): normal +z here too.
    write_ridge(path, 2.0, "");
    WallSpec derived;
    Scene ds = Scene::load_gltf(path, derived, false);
    CHECK(derived.normal.z == Approx(1.0));
    CHECK(derived.size_u == Approx(2.0));
    // A malformed frame names the node and the key.
    auto error = [&](const std::string& extras) {
        write_ridge(path, 2.0, extras);
        WallSpec w;
        try {
            Scene::load_gltf(path, w, false);
        } catch (const InputError& e) { return std::string(e.what()); }
        return std::string();
    };
    auto has = [](const std::string& s, const std::string& sub) { return s.find(sub) != std::string::npos; };
    CHECK(error(frame).empty());
    CHECK(has(
        error(R"({"relay_wall_frame": {"centre": [0, 0, 0], "normal": [0, 0, 1], "up": [0, 1, 0], "size": [2, 1]}})"),
        "ridge.gltf: nodes[0].extras.relay_wall_frame.centre: unknown key"));
    CHECK(has(error(R"({"relay_wall_frame": {"normal": [0, 0, 1], "up": [0, 1, 0], "size": [2, 1]}})"),
              "nodes[0].extras.relay_wall_frame.center: is missing"));
    CHECK(has(
        error(R"({"relay_wall_frame": {"center": [0, 0, 0], "normal": [0, 0, 0], "up": [0, 1, 0], "size": [2, 1]}})"),
        "relay_wall_frame.normal: must be a non-zero vector"));
    CHECK(has(
        error(R"({"relay_wall_frame": {"center": [0, 0, 0], "normal": [0, 0, 1], "up": [0, 0, 2], "size": [2, 1]}})"),
        "relay_wall_frame.up: must not be parallel"));
    CHECK(
        has(error(R"({"relay_wall_frame": {"center": [0, 0, 0], "normal": [0, 0, 1], "up": [0, 1, 0], "size": [2]}})"),
            "relay_wall_frame.size: must be an array of 2 finite numbers"));
    CHECK(has(error(R"({"relay_wall_frame": 3})"), "relay_wall_frame: must be an object"));
}

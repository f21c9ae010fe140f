// The renderer against an independent quadrature of the measurement equation (docs/design.md), for a
// single Lambertian patch (written here as a tiny glTF with a TRS node and indexed geometry), in
// confocal, single and exhaustive scans; plus area vs direction sampling, direct-arrival bins,
// thread-count invariance and where multibounce light may arrive.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "core/units.h"
#include "ggx_reference.h"
#include "render/config.h"
#include "render/render.h"
#include "render/scene.h"
#include "test_files.h"

using namespace nlos;
using namespace nlos::render;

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

// The patch in the test's own terms: centre c, unit axes e1, e2 (front normal e1 x e2), side a.
struct Patch {
    Vec3 c, e1, e2;
    double a, albedo;
    Vec3 n() const { return normalize(cross(e1, e2)); }
};

// Rotation quaternion (x, y, z, w) of angle `deg` about unit axis k.
std::vector<double> quat(const Vec3& k, double deg) {
    double h = deg * kPi / 360.0;
    return {k.x * std::sin(h), k.y * std::sin(h), k.z * std::sin(h), std::cos(h)};
}
Vec3 rotate(const std::vector<double>& q, const Vec3& v) {
    Vec3 u(q[0], q[1], q[2]);
    double w = q[3];
    return u * (2 * dot(u, v)) + v * (w * w - dot(u, u)) + cross(u, v) * (2 * w);
}

// A unit quad in the local xy plane facing local -z (toward a wall at z = 0 when unrotated),
// indexed (unsigned short), placed by a TRS node: scale a, rotation q, translation c.
Patch write_patch_gltf(const std::string& path, const Vec3& c, double a, const std::vector<double>& q, double albedo,
                       bool two_sided = false, double metallic = 0, double roughness = 1) {
    float pos[12] = {-0.5f, -0.5f, 0, -0.5f, 0.5f, 0, 0.5f, 0.5f, 0, 0.5f, -0.5f, 0};
    std::uint16_t idx[6] = {0, 1, 2, 0, 2, 3};  // winding: normal (0,0,-1)
    std::vector<unsigned char> buf(sizeof pos + sizeof idx);
    std::memcpy(buf.data(), pos, sizeof pos);
    std::memcpy(buf.data() + sizeof pos, idx, sizeof idx);
    char json[4096];
    std::snprintf(json, sizeof json, R"({
 "asset": {"version": "2.0"},
 "scene": 0, "scenes": [{"nodes": [0]}],
 "nodes": [{"name": "patch", "mesh": 0, "translation": [%.17g, %.17g, %.17g], "rotation": [%.17g, %.17g, %.17g, %.17g], "scale": [%.17g, %.17g, 1]}],
 "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]}],
 "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [%.17g, %.17g, %.17g, 1], "metallicFactor": %.17g, "roughnessFactor": %.17g}, "doubleSided": %s}],
 "buffers": [{"byteLength": %zu, "uri": "data:application/octet-stream;base64,%s"}],
 "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 12}],
 "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-0.5, -0.5, 0], "max": [0.5, 0.5, 0]},
               {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"}]
})",
                  c.x, c.y, c.z, q[0], q[1], q[2], q[3], a, a, albedo, albedo, albedo, metallic, roughness,
                  two_sided ? "true" : "false", buf.size(), b64(buf).c_str());
    std::ofstream(path) << json;
    Patch p;
    p.c = c;
    p.a = a;
    p.albedo = albedo;
    // Local x, y -> world; the quad's front normal is local -z = e1 x e2 with e1 = y, e2 = x.
    p.e1 = rotate(q, Vec3(0, 1, 0));
    p.e2 = rotate(q, Vec3(1, 0, 0));
    return p;
}

// The measurement equation (docs/design.md) integrated over the patch by an M x M midpoint rule, binned
// like the capture (bin b holds t in [t0 + b dt, t0 + (b+1) dt)). Wall albedo rho_w, wall normal +z.
// f(n, w_l, w_s): the patch's BRDF for light from the laser spot towards the sensor spot; the
// default is Lambertian, albedo / pi.
using Brdf = std::function<double(const Vec3&, const Vec3&, const Vec3&)>;
std::vector<double> quadrature(const Patch& p, const Vec3& xl, const Vec3& xs, double rho_w, double t0, double dt,
                               std::size_t nb, int M, Brdf brdf = nullptr) {
    std::vector<double> h(nb, 0.0);
    Vec3 nw(0, 0, 1), np = p.n();
    double dA = (p.a / M) * (p.a / M);
    for (int i = 0; i < M; ++i)
        for (int j = 0; j < M; ++j) {
            Vec3 y = p.c + p.e1 * (((i + 0.5) / M - 0.5) * p.a) + p.e2 * (((j + 0.5) / M - 0.5) * p.a);
            Vec3 dl = y - xl, ds = y - xs;
            double rl = length(dl), rs = length(ds);
            double cl = dot(nw, dl) / rl, cyl = -dot(np, dl) / rl;
            double cs = dot(nw, ds) / rs, cys = -dot(np, ds) / rs;
            if (cl <= 0 || cyl <= 0 || cs <= 0 || cys <= 0) continue;
            double f = brdf ? brdf(np, -dl / rl, -ds / rs) : p.albedo / kPi;
            double g = rho_w / kPi * cl * cyl / (rl * rl) * f * cys * cs / (rs * rs) * rho_w / kPi * dA;
            double b = std::floor((rl + rs - t0) / dt);
            if (b >= 0 && b < static_cast<double>(nb)) h[static_cast<std::size_t>(b)] += g;
        }
    return h;
}

// The Monte Carlo estimator for every order: these tests are about its sampling (the
// deterministic third bounce is tested in tests/test_render_third_bounce.cpp).
RenderConfig base_config(const std::string& scene) {
    RenderConfig c;
    c.estimator = Estimator::MonteCarlo;
    c.scene_path = scene;
    c.json = nlohmann::json::object();
    c.gt_resolution = 8;
    return c;
}

// base_config with a scan of nx x ny sensor points over a size x size square of the wall.
RenderConfig scan_config(const std::string& scene, ScanType type, std::size_t nx, std::size_t ny, double size) {
    RenderConfig c = base_config(scene);
    c.scan_type = type;
    c.sensor_nx = nx;
    c.sensor_ny = ny;
    c.scan_size_u = c.scan_size_v = size;
    return c;
}

struct Stats {
    std::vector<double> mean, se;
};

// Per value i, the mean over K >= 2 seeds of runs[k][i] and its standard error
// sqrt(sum_k (runs[k][i] - mean)^2 / (K - 1) / K) (runs of equal length).
template <class Runs>
Stats seed_stats(const Runs& runs) {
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

// Compares rendered H (nb bins x columns) with the quadrature per bin. Tolerance: 5 combined
// standard errors (the seed-to-seed SE of the renderer over K = 16 seeds, where |t_15| > 5 has
// p < 2e-4, plus the quadrature's own error estimated as |Q_M - Q_{M/2}|) and 1e-6 of the peak
// as float slack. Bins expected to receive fewer than 30 area samples over all seeds are left
// to the per-column totals: there a seed-to-seed SE (often of all-zero runs) means nothing.
void compare(const Stats& s, const std::vector<std::vector<double>>& q, const std::vector<std::vector<double>>& q_half,
             std::size_t nb, std::size_t cols, double area_samples) {
    double peak = 0;
    for (auto& c : q)
        for (double v : c) peak = std::max(peak, v);
    REQUIRE(peak > 0);
    int tested = 0;
    for (std::size_t col = 0; col < cols; ++col) {
        double qs = 0;
        for (double v : q[col]) qs += v;
        for (std::size_t b = 0; b < nb; ++b) {
            double r = s.mean[b * cols + col], se = s.se[b * cols + col];
            double qq = q[col][b], qe = std::abs(q[col][b] - q_half[col][b]);
            if (qs > 0 && qq / qs * area_samples < 30) continue;
            double tol = 5.0 * std::sqrt(se * se + qe * qe) + 1e-6 * peak;
            ++tested;
            if (std::abs(r - qq) > tol) {
                INFO("column " << col << " bin " << b << ": render " << r << " +- " << se << ", quadrature " << qq
                               << " (+- " << qe << ")");
                CHECK(std::abs(r - qq) <= tol);
            }
        }
    }
    CHECK(tested > static_cast<int>(cols) * 3);
}

// Per-column totals: seed-to-seed SE of the sum over bins.
void compare_totals(const std::vector<std::vector<float>>& runs, const std::vector<std::vector<double>>& q,
                    std::size_t nb, std::size_t cols) {
    std::vector<std::vector<double>> tot(runs.size(), std::vector<double>(cols, 0.0));
    for (std::size_t k = 0; k < runs.size(); ++k)
        for (std::size_t col = 0; col < cols; ++col)
            for (std::size_t b = 0; b < nb; ++b) tot[k][col] += runs[k][b * cols + col];
    Stats st = seed_stats(tot);
    for (std::size_t col = 0; col < cols; ++col) {
        double m = st.mean[col], se = st.se[col], qs = 0;
        for (double x : q[col]) qs += x;
        INFO("column " << col << ": render total " << m << " +- " << se << ", quadrature " << qs);
        // 5 SE (see compare), plus the midpoint rule's relative error (O(h^2), < 1e-5 here) and float slack.
        CHECK(std::abs(m - qs) <= 5.0 * se + 1e-5 * qs);
    }
}

}  // namespace

TEST_CASE("third-bounce H of a rotated Lambertian patch matches quadrature", "[render][patch]") {
    const test::ScratchDir dir("test_render_patch");
    std::string path = dir / "patch.gltf";
    // 0.2 m x 0.2 m at 0.9 m, rotated 25 degrees about a tilted axis: still facing the wall.
    auto q = quat(normalize(Vec3(1, 2, 0)), 25.0);
    Patch P = write_patch_gltf(path, Vec3(0.1, -0.05, 0.9), 0.2, q, 0.7);
    REQUIRE(P.n().z < -0.8);
    WallSpec wall;
    Scene scene = Scene::load_gltf(path, wall, false);
    REQUIRE(scene.hidden_triangle_count() == 2);
    REQUIRE(scene.hidden_area() == Approx(0.04).epsilon(1e-9));

    const int K = 16;
    const int M = 600;
    auto run = [&](RenderConfig cfg, std::size_t cols) {
        cfg.samples_per_point = 4096;
        // Capture geometry for the quadrature.
        Capture c0 = render_scene(scene,
                                  [&] {
                                      auto c = cfg;
                                      c.samples_per_point = 1;
                                      return c;
                                  }(),
                                  {})
                         .capture;
        std::size_t nb = c0.nt();
        REQUIRE(c0.spatial_size() == cols);
        std::vector<std::vector<float>> runs;
        for (int k = 0; k < K; ++k) {
            cfg.seed = 1000 + k;
            runs.push_back(render_scene(scene, cfg, {}).capture.H);
        }
        Stats s = seed_stats(runs);
        std::vector<std::vector<double>> qq(cols), qh(cols);
        std::size_t nl = c0.laser_grid.size(), ns = c0.sensor_grid.size();
        for (std::size_t col = 0; col < cols; ++col) {
            Vec3 xl, xs;
            if (cfg.scan_type == ScanType::Confocal)
                xl = xs = c0.sensor_grid.xyz[col];
            else {
                xl = c0.laser_grid.xyz[col / ns];
                xs = c0.sensor_grid.xyz[col % ns];
            }
            (void)nl;
            qq[col] = quadrature(P, xl, xs, 0.8, c0.t_start, c0.delta_t, nb, M);
            qh[col] = quadrature(P, xl, xs, 0.8, c0.t_start, c0.delta_t, nb, M / 2);
        }
        compare(s, qq, qh, nb, cols, 0.5 * cfg.samples_per_point * K);
        compare_totals(runs, qq, nb, cols);
    };

    SECTION("confocal") { run(scan_config(path, ScanType::Confocal, 3, 2, 1.0), 6); }
    SECTION("single") {
        RenderConfig cfg = scan_config(path, ScanType::Single, 3, 2, 1.2);
        cfg.laser_points = {Vec3(0.3, -0.2, 0)};
        run(cfg, 6);
    }
    SECTION("exhaustive") {
        RenderConfig cfg = scan_config(path, ScanType::Exhaustive, 2, 2, 1.0);
        cfg.laser_nx = 2;
        cfg.laser_ny = 1;
        run(cfg, 8);
    }
}

TEST_CASE("area sampling alone and direction sampling alone agree", "[render][mis]") {
    const test::ScratchDir dir("test_render_patch");
    std::string path = dir / "big.gltf";
    // A large close patch, where direction sampling is efficient enough to compare.
    auto q = quat(normalize(Vec3(0, 1, 1)), 20.0);
    write_patch_gltf(path, Vec3(-0.1, 0.1, 0.5), 0.5, q, 0.9);
    WallSpec wall;
    Scene scene = Scene::load_gltf(path, wall, false);
    RenderConfig cfg = scan_config(path, ScanType::Confocal, 2, 2, 1.0);
    cfg.samples_per_point = 4096;
    const int K = 16;
    auto totals = [&](FirstVertex fv, std::vector<double>& mean, std::vector<double>& se) {
        cfg.first_vertex = fv;
        std::vector<std::vector<double>> t(K, std::vector<double>(4, 0.0));
        for (int k = 0; k < K; ++k) {
            cfg.seed = 77 + k;
            Capture c = render_scene(scene, cfg, {}).capture;
            for (std::size_t b = 0; b < c.nt(); ++b)
                for (int p = 0; p < 4; ++p) t[k][p] += c.H[b * 4 + p];
        }
        Stats s = seed_stats(t);
        mean = s.mean;
        se = s.se;
    };
    std::vector<double> ma, sa, md, sd, mm, sm;
    totals(FirstVertex::Area, ma, sa);
    totals(FirstVertex::Direction, md, sd);
    totals(FirstVertex::Mis, mm, sm);
    for (int p = 0; p < 4; ++p) {
        INFO("point " << p << ": area " << ma[p] << " +- " << sa[p] << ", direction " << md[p] << " +- " << sd[p]
                      << ", mis " << mm[p] << " +- " << sm[p]);
        REQUIRE(ma[p] > 0);
        REQUIRE(sd[p] > 0);
        // 5 combined standard errors (16 seeds each; see compare()).
        CHECK(std::abs(ma[p] - md[p]) <= 5 * std::sqrt(sa[p] * sa[p] + sd[p] * sd[p]));
        CHECK(std::abs(mm[p] - md[p]) <= 5 * std::sqrt(sm[p] * sm[p] + sd[p] * sd[p]));
    }
}

TEST_CASE("the direct arrival lands in the bin of its path length", "[render][time]") {
    const test::ScratchDir dir("test_render_patch");
    std::string path = dir / "tiny.gltf";
    // A 1 cm patch 0.75 m in front of the single scan point: all paths are 1.5 m (+ < 0.1 mm).
    write_patch_gltf(path, Vec3(0, 0, 0.75), 0.01, {0, 0, 0, 1}, 0.5);
    WallSpec wall;
    Scene scene = Scene::load_gltf(path, wall, false);
    RenderConfig cfg = scan_config(path, ScanType::Confocal, 1, 1, 1e-3);
    cfg.samples_per_point = 256;
    cfg.start_given = true;
    cfg.t_start = 0;
    cfg.bins = 600;
    auto argmax = [](const Capture& c) {
        std::size_t best = 0;
        for (std::size_t b = 0; b < c.nt(); ++b)
            if (c.H[b] > c.H[best]) best = b;
        double tot = 0;
        for (float v : c.H) tot += v;
        REQUIRE(c.H[best] == Approx(tot).epsilon(1e-6));  // one bin holds everything
        return best;
    };
    Capture c = render_scene(scene, cfg, {}).capture;
    CHECK(argmax(c) == static_cast<std::size_t>(std::floor(1.5 / c.delta_t)));
    CHECK_FALSE(c.t_accounts_first_and_last_bounces);

    cfg.include_wall_legs = true;
    cfg.devices_given = true;
    cfg.laser_position = Vec3(-1, 0, 1);
    cfg.sensor_position = Vec3(1, 0, 1);
    Capture d = render_scene(scene, cfg, {}).capture;
    CHECK(d.t_accounts_first_and_last_bounces);
    CHECK(argmax(d) == static_cast<std::size_t>(std::floor((1.5 + 2 * std::sqrt(2.0)) / d.delta_t)));
    // The default window starts at the first bin the scene can reach.
    RenderConfig e = scan_config(path, ScanType::Confocal, 1, 1, 1e-3);
    e.samples_per_point = 64;
    Capture w = render_scene(scene, e, {}).capture;
    CHECK(w.t_start <= 1.5);
    CHECK(w.t_start > 1.5 - w.delta_t);
    CHECK(w.t_start + w.nt() * w.delta_t >= 1.5);
}

TEST_CASE("output is bit-identical for any thread count", "[render][determinism]") {
    const test::ScratchDir dir("test_render_patch");
    std::string path = dir / "p.gltf";
    write_patch_gltf(path, Vec3(0, 0.1, 0.7), 0.3, quat(Vec3(0, 1, 0), 15), 0.6, true);
    WallSpec wall;
    Scene scene = Scene::load_gltf(path, wall, false);
    for (ScanType st : {ScanType::Confocal, ScanType::Single}) {
        RenderConfig cfg = base_config(path);
        cfg.scan_type = st;
        cfg.sensor_nx = 3;
        cfg.sensor_ny = 3;
        cfg.samples_per_point = 1000;  // not a multiple of the block size
        cfg.max_bounces = 5;
        Capture a = render_scene(scene, cfg, {1, true}).capture;
        Capture b = render_scene(scene, cfg, {2, true}).capture;
        Capture c = render_scene(scene, cfg, {0, true}).capture;
        REQUIRE(a.H.size() == b.H.size());
        CHECK(std::memcmp(a.H.data(), b.H.data(), a.H.size() * sizeof(float)) == 0);
        CHECK(std::memcmp(a.H.data(), c.H.data(), a.H.size() * sizeof(float)) == 0);
        cfg.seed = 2;
        Capture d = render_scene(scene, cfg, {2, true}).capture;
        CHECK(std::memcmp(a.H.data(), d.H.data(), a.H.size() * sizeof(float)) != 0);
    }
}

TEST_CASE("multibounce light arrives only after the shortest third-bounce path", "[render][multibounce]") {
    const test::ScratchDir dir("test_render_patch");
    std::string path = dir / "m.gltf";
    write_patch_gltf(path, Vec3(0, 0, 0.6), 0.4, quat(Vec3(1, 0, 0), 10), 0.9);
    WallSpec wall;
    Scene scene = Scene::load_gltf(path, wall, false);
    RenderConfig cfg = scan_config(path, ScanType::Confocal, 2, 2, 0.8);
    cfg.samples_per_point = 20000;
    cfg.max_bounces = 5;
    cfg.per_bounce = true;
    RenderOutput out = render_scene(scene, cfg, {});
    REQUIRE(out.per_bounce.size() == 3);
    REQUIRE(out.bounce_orders == std::vector<int>{3, 4, 5});
    const Capture& b3 = out.per_bounce[0];
    std::size_t S = b3.spatial_size();
    for (std::size_t p = 0; p < S; ++p) {
        std::size_t first3 = b3.nt();
        for (std::size_t b = 0; b < b3.nt(); ++b)
            if (b3.H[b * S + p] > 0) {
                first3 = b;
                break;
            }
        REQUIRE(first3 < b3.nt());
        // Planar patch and planar wall: a fourth bounce (patch-patch or patch-wall-sensor) is
        // impossible, so order 4 is exactly zero; order 5 (patch, wall, patch) is not.
        double e4 = 0, e5 = 0, early5 = 0;
        for (std::size_t b = 0; b < b3.nt(); ++b) {
            e4 += out.per_bounce[1].H[b * S + p];
            e5 += out.per_bounce[2].H[b * S + p];
            if (b < first3) early5 += out.per_bounce[2].H[b * S + p];
        }
        CHECK(e4 == 0.0);
        CHECK(e5 > 0.0);
        CHECK(early5 == 0.0);
        // The total is the sum of the orders (float rounding only).
        for (std::size_t b = 0; b < b3.nt(); ++b) {
            double sum = double(out.per_bounce[0].H[b * S + p]) + out.per_bounce[1].H[b * S + p] +
                         out.per_bounce[2].H[b * S + p];
            CHECK(out.capture.H[b * S + p] == Approx(sum).epsilon(1e-5).margin(1e-12));
        }
    }
}

TEST_CASE("a rigidly moved wall and scene give the same H", "[render][wall]") {
    // Any relay-wall placement: rotating and translating wall, patch and scan together must not
    // change H. Same seed, same samples: path lengths agree to rounding, so totals agree to 1e-5
    // and bins to 1e-4 of the peak (a sample whose length sits within rounding of a bin edge may
    // change bins).
    const test::ScratchDir dir("test_render_patch");
    auto q = quat(normalize(Vec3(1, 1, 0)), 20.0);
    write_patch_gltf(dir / "a.gltf", Vec3(0.05, 0.1, 0.8), 0.25, q, 0.6);
    auto R = quat(normalize(Vec3(0.3, -1, 0.5)), 70.0);
    Vec3 shift(1.0, -2.0, 0.5);
    // Compose: world' = R(world) + shift; the patch's rotation becomes R*q.
    auto qmul = [](const std::vector<double>& a, const std::vector<double>& b) {
        Vec3 va(a[0], a[1], a[2]), vb(b[0], b[1], b[2]);
        Vec3 v = vb * a[3] + va * b[3] + cross(va, vb);
        return std::vector<double>{v.x, v.y, v.z, a[3] * b[3] - dot(va, vb)};
    };
    write_patch_gltf(dir / "b.gltf", rotate(R, Vec3(0.05, 0.1, 0.8)) + shift, 0.25, qmul(R, q), 0.6);
    RenderConfig a = base_config(dir / "a.gltf");
    a.sensor_nx = 3;
    a.sensor_ny = 3;
    a.samples_per_point = 512;
    a.wall_given = true;
    // Area sampling: its samples move with the triangles (cosine directions are drawn in a
    // normal-dependent basis, so direction samples would differ between the two placements).
    a.first_vertex = FirstVertex::Area;
    // A fixed window: the default one comes from axis-aligned boxes, which rotate with the scene.
    a.start_given = true;
    a.t_start = 1.2;
    a.bins = 200;
    RenderConfig b = a;
    b.scene_path = dir / "b.gltf";
    b.wall.center = shift;
    b.wall.normal = rotate(R, Vec3(0, 0, 1));
    b.wall.up = rotate(R, Vec3(0, 1, 0));
    Capture ca = render_capture(a, {}).capture, cb = render_capture(b, {}).capture;
    REQUIRE(ca.H.size() == cb.H.size());
    CHECK(ca.t_start == Approx(cb.t_start).margin(1e-9));
    double peak = 0;
    for (float v : ca.H) peak = std::max(peak, double(v));
    REQUIRE(peak > 0);
    for (std::size_t p = 0; p < 9; ++p) {
        double ta = 0, tb = 0;
        for (std::size_t t = 0; t < ca.nt(); ++t) {
            ta += ca.H[t * 9 + p];
            tb += cb.H[t * 9 + p];
            CHECK(std::abs(ca.H[t * 9 + p] - cb.H[t * 9 + p]) <= 1e-4 * peak);
        }
        CHECK(ta == Approx(tb).epsilon(1e-5));
        CHECK(length(cb.sensor_grid.xyz[p] - (rotate(R, ca.sensor_grid.xyz[p]) + shift)) < 1e-9);
    }
}

TEST_CASE("ground truth maps see the patch from the wall", "[render][ground_truth]") {
    const test::ScratchDir dir("test_render_patch");
    // Unrotated 0.5 m patch at z = 0.75 (facing the wall), albedo 0.3.
    write_patch_gltf(dir / "g.gltf", Vec3(0.25, 0, 0.75), 0.5, {0, 0, 0, 1}, 0.3);
    WallSpec wall;
    Scene scene = Scene::load_gltf(dir / "g.gltf", wall, false);
    nlohmann::json gt = ground_truth(scene, 64);
    REQUIRE(gt["depth"].size() == 64);
    REQUIRE(gt["depth"][0].size() == 64);
    REQUIRE(gt["normals"][0][0].size() == 3);
    int hits = 0;
    for (int i = 0; i < 64; ++i)
        for (int j = 0; j < 64; ++j) {
            double d = gt["depth"][i][j];
            // Pixel centres at x = (i + 0.5) / 64 * 2 - 1: inside the patch iff x in (0, 0.5), |y| < 0.25.
            double x = (i + 0.5) / 64 * 2 - 1, y = (j + 0.5) / 64 * 2 - 1;
            bool inside = x > 0 && x < 0.5 && std::abs(y) < 0.25;
            CHECK((d >= 0) == inside);
            if (inside) {
                ++hits;
                CHECK(d == Approx(0.75));
                CHECK(gt["normals"][i][j][2].get<double>() == Approx(-1.0));
                CHECK(gt["albedo"][i][j].get<double>() == Approx(0.3));
            } else {
                CHECK(gt["albedo"][i][j].get<double>() == -1.0);
            }
        }
    CHECK(hits == 16 * 16);
}

TEST_CASE("third-bounce H of a glossy (GGX) patch matches quadrature", "[render][glossy]") {
    const test::ScratchDir dir("test_render_patch");
    std::string path = dir / "gloss.gltf";
    // A rough metal patch (metallic 1, roughness 0.4), tilted so the scan sees its lobe's flank.
    auto q = quat(Vec3(0, 1, 0), 12.0);
    Patch P = write_patch_gltf(path, Vec3(0.0, 0.05, 0.7), 0.3, q, 0.9, false, 1.0, 0.4);
    WallSpec wall;
    Scene scene = Scene::load_gltf(path, wall, false);
    // GGX written out independently of the renderer (tests/ggx_reference.h).
    const double a = 0.4 * 0.4, F0 = 0.9;
    Brdf ggx = [&](const Vec3& n, const Vec3& l, const Vec3& v) { return test::ggx_reference(a, F0, n, l, v); };
    RenderConfig cfg = scan_config(path, ScanType::Single, 3, 3, 0.9);
    cfg.laser_points = {Vec3(-0.2, 0.1, 0)};
    cfg.samples_per_point = 1 << 15;
    const int K = 16;
    std::vector<std::vector<double>> tot(K, std::vector<double>(9, 0.0));
    std::size_t nb = 0;
    Capture c0;
    for (int k = 0; k < K; ++k) {
        cfg.seed = 500 + k;
        Capture c = render_scene(scene, cfg, {}).capture;
        if (k == 0) {
            c0 = c;
            nb = c.nt();
        }
        for (std::size_t s = 0; s < 9; ++s)
            for (std::size_t b = 0; b < nb; ++b) tot[k][s] += c.H[b * 9 + s];
    }
    const Stats st = seed_stats(tot);
    const std::vector<double>& mean = st.mean;
    for (std::size_t s = 0; s < 9; ++s) {
        double se = st.se[s];
        auto qq = quadrature(P, c0.laser_grid.xyz[0], c0.sensor_grid.xyz[s], 0.8, c0.t_start, c0.delta_t, nb, 600, ggx);
        auto qh = quadrature(P, c0.laser_grid.xyz[0], c0.sensor_grid.xyz[s], 0.8, c0.t_start, c0.delta_t, nb, 300, ggx);
        double qs = 0, qhs = 0;
        for (std::size_t b = 0; b < nb; ++b) {
            qs += qq[b];
            qhs += qh[b];
        }
        INFO("sensor " << s << ": render " << mean[s] << " +- " << se << ", quadrature " << qs << " (" << qhs << ")");
        REQUIRE(qs > 0);
        // 5 seed-to-seed standard errors plus the quadrature's error estimate (see compare()).
        CHECK(std::abs(mean[s] - qs) <= 5 * se + 2 * std::abs(qs - qhs) + 1e-6 * qs);
    }
}

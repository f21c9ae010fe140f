// The deterministic third bounce (render/third_bounce.h) against the measurement equation
// (docs/design.md) integrated here independently, for a rotated Lambertian patch in confocal,
// single (with wall legs and the devices' cos/d^2) and exhaustive scans, a GGX patch, the
// Fourier-domain output, and a patch half hidden by an occluder between it and the wall. Also:
// "auto" is the deterministic third bounce plus the very paths of "monte-carlo" for the orders
// above; bit-identical output for 1 and 2 threads; scene_info's records; the config's checks.
//
// The test's quadrature is a midpoint rule on an M x M grid of the patch whose cells are split
// in four, again and again up to `levels` times, while the cell may straddle a bin edge (its path
// length may vary by at most 2 x its half-diagonal: |grad t| <= 2) or a shadow edge (visibility
// differs between its centre and corners). A cell still straddling at the last level goes
// wholly to the bin of its centre, and its value is added to the error bound of every bin it may
// reach: a bound on the binning and shadow error, not an estimate. The smooth midpoint-rule error
// is bounded by |Q_M - Q_{M/2}| of the column total (second order: Q_M's error is a third of it),
// shared over the bins in proportion. The renderer aims at `tol` per piece for the integrand and
// per bin for the path-length split, so each bin may be off by 2 tol of its value, plus tol x the
// pair's mean integrand x the bin's area (the error floor where the integrand is small), plus
// tol / 2 of each neighbour's value (what a path length linear to within tol dt / 2 may move
// across an edge: it matters in a bin that holds a sliver); the checks allow that plus the
// quadrature's bound, plus 1e-6 of the peak (float32 output).
#include <catch2/catch.hpp>

#include <cmath>
#include <complex>
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/units.h"
#include "ggx_reference.h"
#include "render/config.h"
#include "render/render.h"
#include "render/scene.h"

using namespace nlos;
using namespace nlos::render;

namespace {

// A rectangle: centre, unit axes ex, ey (sides a along ex, b along ey), the normal of the face
// that reflects, albedo.
struct Rect {
    Vec3 c, ex, ey;
    double a = 0, b = 0;
    double albedo = 0.7;
    Vec3 n() const { return normalize(cross(ex, ey)); }
    Vec3 corner(double s, double t) const { return c + ex * (s * a / 2) + ey * (t * b / 2); }
};

// Rotation of v by `deg` about unit axis k (Rodrigues).
Vec3 rotate(const Vec3& v, const Vec3& k, double deg) {
    double th = deg * kPi / 180, cs = std::cos(th), sn = std::sin(th);
    return v * cs + cross(k, v) * sn + k * (dot(k, v) * (1 - cs));
}

// A patch facing the wall (normal towards -z), rotated about `axis`.
Rect facing_patch(const Vec3& c, double side, const Vec3& axis, double deg, double albedo) {
    Rect r;
    r.c = c;
    r.ex = rotate(Vec3(0, 1, 0), axis, deg);
    r.ey = rotate(Vec3(1, 0, 0), axis, deg);  // ex x ey = -z before the rotation
    r.a = r.b = side;
    r.albedo = albedo;
    return r;
}

// The scene: the rectangles as two triangles each (the first is the target; the others, the
// occluders, are one-sided black-backed boards of albedo `albedo`), material k for rectangle k,
// the wall quad 2 m x 2 m at z = 0.
Scene make_scene(const std::vector<Rect>& rects, double metallic = 0, double roughness = 1) {
    std::vector<Triangle> tris;
    std::vector<Material> mats;
    std::vector<Box> boxes;
    for (std::size_t k = 0; k < rects.size(); ++k) {
        const Rect& r = rects[k];
        Material m;
        m.name = "rect" + std::to_string(k);
        m.albedo = r.albedo;
        if (k == 0) {
            m.metallic = metallic;
            m.alpha = roughness * roughness;
        }
        mats.push_back(m);
        Vec3 p00 = r.corner(-1, -1), p10 = r.corner(1, -1), p11 = r.corner(1, 1), p01 = r.corner(-1, 1);
        tris.push_back(make_triangle(p00, p10, p11, static_cast<int>(k), false));
        tris.push_back(make_triangle(p00, p11, p01, static_cast<int>(k), false));
        Box b;
        for (const Vec3& p : {p00, p10, p11, p01}) b.expand(p);
        boxes.push_back(b);
    }
    for (std::size_t i = 0; i < tris.size(); ++i) REQUIRE(dot(tris[i].n, rects[i / 2].n()) > 0.999);
    WallSpec w;
    return Scene::from_triangles(std::move(tris), std::move(mats), std::move(boxes), w);
}

struct Spot {
    Vec3 x, n{0, 0, 1};
};
struct Devices {
    bool legs = false, falloff = false;
    Vec3 laser, sensor;
};
using Brdf = std::function<double(const Vec3& n, const Vec3& l, const Vec3& v)>;

// Does the segment p -> q pass through rectangle R?
bool crosses(const Rect& R, const Vec3& p, const Vec3& q) {
    Vec3 n = R.n();
    double dp = dot(n, p - R.c), dq = dot(n, q - R.c);
    if (dp * dq >= 0) return false;
    Vec3 x = p + (q - p) * (dp / (dp - dq)) - R.c;
    return std::abs(dot(x, R.ex)) < R.a / 2 && std::abs(dot(x, R.ey)) < R.b / 2;
}

struct Reference {
    std::vector<double> h, bound;
    std::vector<double> area;  // the patch's area in each bin
    double total = 0, total_area = 0;
    std::vector<std::complex<double>> F;  // at `freqs`, unbinned
};

class Quadrature {
public:
    Rect P;
    std::vector<Rect> occ;
    Spot l, s;
    Devices dev;
    double rho_w = 0.8, t0 = 0, dt = 1;
    std::size_t nb = 0;
    Brdf brdf;
    std::vector<double> freqs;

    // Integrand and path length at patch coordinates (u, v); vis: visibility.
    double g(double u, double v, double& t, bool& vis) const {
        Vec3 y = P.c + P.ex * u + P.ey * v, np = P.n();
        Vec3 dl = y - l.x, ds = y - s.x;
        double rl = length(dl), rs = length(ds);
        double extra = 0, fall = 1;
        if (dev.legs || dev.falloff) {
            Vec3 a = dev.laser - l.x, b = dev.sensor - s.x;
            if (dev.legs) extra = length(a) + length(b);
            if (dev.falloff)
                fall = std::max(0.0, dot(l.n, a) / length(a)) / length_sq(a) * std::max(0.0, dot(s.n, b) / length(b)) /
                       length_sq(b);
        }
        t = rl + rs + extra;
        vis = true;
        for (const Rect& o : occ) vis = vis && !crosses(o, l.x, y) && !crosses(o, y, s.x);
        double cl = dot(l.n, dl) / rl, cyl = -dot(np, dl) / rl, cs = dot(s.n, ds) / rs, cys = -dot(np, ds) / rs;
        if (cl <= 0 || cyl <= 0 || cs <= 0 || cys <= 0) return 0;
        double f = brdf ? brdf(np, -dl / rl, -ds / rs) : P.albedo / kPi;
        return rho_w / kPi * cl * cyl / (rl * rl) * f * cys * cs / (rs * rs) * rho_w / kPi * fall;
    }

    Reference run(int M, int levels) const {
        Reference R;
        R.h.assign(nb, 0.0);
        R.bound.assign(nb, 0.0);
        R.area.assign(nb, 0.0);
        R.F.assign(freqs.size(), 0.0);
        double hu = P.a / M / 2, hv = P.b / M / 2;
        for (int i = 0; i < M; ++i)
            for (int j = 0; j < M; ++j)
                cell(-P.a / 2 + (2 * i + 1) * hu, -P.b / 2 + (2 * j + 1) * hv, hu, hv, levels, R);
        // The smooth error: |Q_M - Q_{M/2}| of the total, shared in proportion.
        double coarse = 0;
        for (int i = 0; i < M / 2; ++i)
            for (int j = 0; j < M / 2; ++j) {
                double t;
                bool vis;
                double u = -P.a / 2 + (2 * i + 1) * 2 * hu, v = -P.b / 2 + (2 * j + 1) * 2 * hv;
                double x = g(u, v, t, vis);
                if (vis) coarse += x * 16 * hu * hv;
            }
        double plain = 0;
        for (int i = 0; i < M; ++i)
            for (int j = 0; j < M; ++j) {
                double t;
                bool vis;
                double x = g(-P.a / 2 + (2 * i + 1) * hu, -P.b / 2 + (2 * j + 1) * hv, t, vis);
                if (vis) plain += x * 4 * hu * hv;
            }
        double smooth = std::abs(plain - coarse);
        for (std::size_t k = 0; k < nb; ++k)
            if (R.total > 0) R.bound[k] += smooth * R.h[k] / R.total;
        return R;
    }

private:
    // The share of the square [0, 1]^2 where a x + b y <= c.
    static double square_fraction(double a, double b, double c) {
        if (a < 0) {
            c -= a;
            a = -a;
        }
        if (b < 0) {
            c -= b;
            b = -b;
        }
        auto cl = [](double x) { return std::min(1.0, std::max(0.0, x)); };
        if (a < 1e-9 * b) return cl(c / b);
        if (b < 1e-9 * a) return cl(c / a);
        if (a + b == 0) return c >= 0 ? 1.0 : 0.0;
        auto R2 = [](double z) { return z > 0 ? z * z : 0.0; };
        return cl((R2(c) - R2(c - a) - R2(c - b) + R2(c - a - b)) / (2 * a * b));
    }

    void cell(double u, double v, double hu, double hv, int level, Reference& R) const {
        double t;
        bool vis;
        double x = g(u, v, t, vis);
        // t over the cell: within `span` of t at the centre (gradient in the patch's plane times
        // the half-diagonal, plus the second-order bound below).
        Vec3 y = P.c + P.ex * u + P.ey * v;
        Vec3 gr = normalize(y - l.x) + normalize(y - s.x);
        double gu = dot(gr, P.ex), gv = dot(gr, P.ey);
        double d = std::sqrt(hu * hu + hv * hv);
        // |t - linear| <= H d^2 / 2, H = the largest Hessian norm of |y - x_l| + |y - x_s| on the cell.
        double e = 0.5 * (1 / (length(y - l.x) - d) + 1 / (length(y - s.x) - d)) * d * d;
        double span = std::abs(gu) * hu + std::abs(gv) * hv + e;
        double klo = std::floor((t - span - t0) / dt), khi = std::floor((t + span - t0) / dt);
        bool bins_edge = freqs.empty() && klo != khi;
        bool shadow = false;
        if (!occ.empty()) {
            for (int a = -1; a <= 1 && !shadow; a += 2)
                for (int b = -1; b <= 1 && !shadow; b += 2) {
                    double tc;
                    bool vc;
                    g(u + a * hu, v + b * hv, tc, vc);
                    shadow = vc != vis;
                }
        }
        if ((bins_edge || shadow) && level > 0) {
            for (int a = -1; a <= 1; a += 2)
                for (int b = -1; b <= 1; b += 2) cell(u + a * hu / 2, v + b * hv / 2, hu / 2, hv / 2, level - 1, R);
            return;
        }
        double mg = x * 4 * hu * hv;  // what the cell holds if it were lit
        double m = vis ? mg : 0.0;
        R.total += m;
        R.total_area += 4 * hu * hv;
        {
            double k = std::floor((t - t0) / dt);
            if (k >= 0 && k < static_cast<double>(nb)) R.area[static_cast<std::size_t>(k)] += 4 * hu * hv;
        }
        for (std::size_t q = 0; q < freqs.size(); ++q)
            R.F[q] += m * std::complex<double>(std::cos(2 * kPi * freqs[q] * t), -std::sin(2 * kPi * freqs[q] * t));
        if (shadow)  // the cell goes wholly to its centre's visibility: all of it may be wrong
            for (double kk = std::max(0.0, klo); kk <= std::min(khi, static_cast<double>(nb) - 1); kk += 1)
                R.bound[static_cast<std::size_t>(kk)] += mg;
        if (!bins_edge) {
            double k = std::floor((t - t0) / dt);
            if (k >= 0 && k < static_cast<double>(nb)) R.h[static_cast<std::size_t>(k)] += m;
            return;
        }
        // Straddling a bin edge: the cell's value split by the linear path length t + gu u' + gv v'
        // over the square (u', v' in [-hu, hu] x [-hv, hv]); the share below a level L, F(L), is
        // exact for it, and the true t is within e of it, so the share lies in [F(L - e), F(L + e)].
        // The integrand's own variation over the cell may move up to its relative change of the
        // cell's value across each edge: both go into the bound.
        double gvar = 0;
        for (int a = -1; a <= 1; a += 2)
            for (int b = -1; b <= 1; b += 2) {
                double tc;
                bool vc;
                gvar = std::max(gvar, std::abs(g(u + a * hu, v + b * hv, tc, vc) - x));
            }
        auto below = [&](double L) {  // share of the cell with linear t < L
            return square_fraction(2 * gu * hu, 2 * gv * hv, L - (t - gu * hu - gv * hv));
        };
        for (double kk = klo; kk <= khi; kk += 1) {
            if (kk < 0 || kk >= static_cast<double>(nb)) continue;
            double lo = t0 + kk * dt, hi = lo + dt;
            std::size_t k = static_cast<std::size_t>(kk);
            R.h[k] += m * (below(hi) - below(lo));
            R.bound[k] += m * (below(hi + e) - below(hi - e) + below(lo + e) - below(lo - e)) +
                          (vis ? gvar * 4 * hu * hv : 0.0) * 2;
        }
    }
};

// The quadrature's grid and refinement levels (its bound is then below a tenth of the renderer's
// allowance on every bin of these cases).
const int kM = 100;
const int kLevels = 4;

RenderConfig scan_config(ScanType type, std::size_t nx, std::size_t ny, double size) {
    RenderConfig c;
    c.json = nlohmann::json::object();
    c.gt_resolution = 8;
    c.scan_type = type;
    c.sensor_nx = nx;
    c.sensor_ny = ny;
    c.scan_size_u = c.scan_size_v = size;
    c.estimator = Estimator::Deterministic;
    return c;
}

struct Verdict {
    int tested = 0, failed = 0;
    double worst = 0;   // largest |D - Q| / allowed
    std::string first;  // the first failure
};

// Each bin and each column total of the capture against the reference of its column.
Verdict compare(const Capture& c, const std::vector<Reference>& ref, double tol) {
    Verdict v;
    const std::size_t nb = c.nt(), cols = c.spatial_size();
    double peak = 0;
    for (auto& r : ref)
        for (double x : r.h) peak = std::max(peak, x);
    REQUIRE(peak > 0);
    auto check = [&](double d, double q, double lim, const std::string& what) {
        ++v.tested;
        v.worst = std::max(v.worst, std::abs(d - q) / lim);
        if (std::abs(d - q) > lim) {
            if (v.failed == 0) {
                char b[160];
                std::snprintf(b, sizeof b, ": render %.7g, quadrature %.7g, allowed %.3g", d, q, lim);
                v.first = what + b;
            }
            ++v.failed;
        }
    };
    for (std::size_t col = 0; col < cols; ++col) {
        double ds = 0, qs = 0, bs = 0;
        for (std::size_t b = 0; b < nb; ++b) {
            double d = c.H[b * cols + col], q = ref[col].h[b];
            // The renderer's floor: tol x the mean integrand x the area (render/third_bounce.h).
            double floor = tol * ref[col].total / ref[col].total_area * ref[col].area[b];
            // The path-length split moves at most tol / 2 of a bin's value into each neighbour.
            double moved = 0.5 * tol * ((b > 0 ? ref[col].h[b - 1] : 0.0) + (b + 1 < nb ? ref[col].h[b + 1] : 0.0));
            check(d, q, 2 * tol * std::abs(q) + floor + moved + ref[col].bound[b] + 1e-6 * peak,
                  "column " + std::to_string(col) + " bin " + std::to_string(b));
            ds += d;
            qs += q;
            bs += ref[col].bound[b];
        }
        check(ds, qs, 2 * tol * qs + bs + 1e-6 * peak, "column " + std::to_string(col) + " total");
    }
    return v;
}

// The references of every column of capture c (laser-major, as the capture's columns).
std::vector<Reference> references(Quadrature Q, const Capture& c, bool confocal, int M, int levels) {
    std::vector<Reference> out;
    const std::size_t ns = c.sensor_grid.size(), cols = c.spatial_size();
    Q.t0 = c.t_start;
    Q.dt = c.delta_t;
    Q.nb = c.nt();
    for (std::size_t col = 0; col < cols; ++col) {
        if (confocal) {
            Q.l = {c.sensor_grid.xyz[col], c.sensor_grid.normals[col]};
            Q.s = Q.l;
        } else {
            Q.l = {c.laser_grid.xyz[col / ns], c.laser_grid.normals[col / ns]};
            Q.s = {c.sensor_grid.xyz[col % ns], c.sensor_grid.normals[col % ns]};
        }
        out.push_back(Q.run(M, levels));
    }
    return out;
}

}  // namespace

TEST_CASE("the deterministic third bounce of a rotated patch matches quadrature", "[render][third_bounce]") {
    const Rect P = facing_patch(Vec3(0.1, -0.05, 0.9), 0.2, normalize(Vec3(1, 2, 0)), 25.0, 0.7);
    REQUIRE(P.n().z < -0.8);
    Scene scene = make_scene({P});
    const double tol = 1e-3;  // the default
    auto run = [&](RenderConfig cfg, const Devices& dev) {
        cfg.tolerance = tol;
        RenderOutput out = render_scene(scene, cfg, {});
        const Capture& c = out.capture;
        Quadrature Q;
        Q.P = P;
        Q.dev = dev;
        bool confocal = cfg.scan_type == ScanType::Confocal;
        Verdict v = compare(c, references(Q, c, confocal, kM, kLevels), tol);
        INFO("tested " << v.tested << ", failed " << v.failed << " (" << v.first << "), worst |D - Q| / allowed "
                       << v.worst);
        CHECK(v.tested > static_cast<int>(c.spatial_size()) * 10);
        CHECK(v.failed == 0);
        // The patch's albedo 1 % off fails.
        Q.P.albedo *= 1.01;
        Verdict off = compare(c, references(Q, c, confocal, kM, kLevels), tol);
        CHECK(off.failed > 0);
        CHECK(out.paths == 0);
        const auto& r = c.scene_info["render"];
        CHECK(r["estimator"] == "deterministic");
        CHECK(r["tolerance"].get<double>() == tol);
        CHECK(r["estimators"]["deterministic"]["pieces"].get<std::uint64_t>() > 0);
        CHECK(r["estimators"]["deterministic"]["rays"].get<std::uint64_t>() > 0);
        CHECK(r["estimators"]["deterministic"]["bounce_orders"] == nlohmann::json({3, 3}));
        CHECK_FALSE(r["estimators"].contains("monte_carlo"));
    };
    SECTION("confocal") { run(scan_config(ScanType::Confocal, 3, 2, 1.0), {}); }
    SECTION("confocal, 8 ps bins") {
        RenderConfig cfg = scan_config(ScanType::Confocal, 2, 2, 1.0);
        cfg.bin_width = ps_to_m(8.0);
        run(cfg, {});
    }
    SECTION("single, wall legs in t and the devices' cos/d^2") {
        RenderConfig cfg = scan_config(ScanType::Single, 3, 2, 1.2);
        cfg.laser_points = {Vec3(0.3, -0.2, 0)};
        cfg.include_wall_legs = true;
        cfg.device_falloff = true;
        cfg.devices_given = true;
        cfg.laser_position = Vec3(-1.2, 0.3, 1.5);
        cfg.sensor_position = Vec3(1.1, -0.2, 1.3);
        run(cfg, {true, true, cfg.laser_position, cfg.sensor_position});
    }
    SECTION("exhaustive") {
        RenderConfig cfg = scan_config(ScanType::Exhaustive, 2, 2, 1.0);
        cfg.laser_nx = 2;
        cfg.laser_ny = 1;
        run(cfg, {});
    }
}

TEST_CASE("the deterministic third bounce of a glossy (GGX) patch matches quadrature", "[render][third_bounce]") {
    // Rough metal (metallic 1, roughness 0.4), tilted so the scan sees its lobe's flank; the GGX
    // written out independently of the renderer (tests/ggx_reference.h).
    const Rect P = facing_patch(Vec3(0.0, 0.05, 0.7), 0.3, Vec3(0, 1, 0), 12.0, 0.9);
    Scene scene = make_scene({P}, 1.0, 0.4);
    const double a = 0.4 * 0.4, F0 = 0.9;
    Brdf ggx = [&](const Vec3& n, const Vec3& l, const Vec3& v) { return test::ggx_reference(a, F0, n, l, v); };
    RenderConfig cfg = scan_config(ScanType::Single, 3, 3, 0.9);
    cfg.laser_points = {Vec3(-0.2, 0.1, 0)};
    const double tol = 1e-3;
    cfg.tolerance = tol;
    Capture c = render_scene(scene, cfg, {}).capture;
    Quadrature Q;
    Q.P = P;
    Q.brdf = ggx;
    Verdict v = compare(c, references(Q, c, false, kM, kLevels), tol);
    INFO("tested " << v.tested << ", failed " << v.failed << " (" << v.first << "), worst " << v.worst);
    CHECK(v.failed == 0);
    // The Lambertian of the same albedo instead: must fail.
    Q.brdf = nullptr;
    Q.P.albedo = 0.9;
    CHECK(compare(c, references(Q, c, false, kM, kLevels), tol).failed > 0);
}

TEST_CASE("the deterministic third bounce in the Fourier domain matches the quadrature's transform",
          "[render][third_bounce][fourier]") {
    const Rect P = facing_patch(Vec3(0.1, -0.05, 0.9), 0.2, normalize(Vec3(1, 2, 0)), 25.0, 0.7);
    Scene scene = make_scene({P});
    RenderConfig cfg = scan_config(ScanType::Confocal, 2, 2, 1.0);
    cfg.fourier_frequencies = {0.0, 3.0, 17.5, 41.0};  // cycles per metre of path
    const double tol = 1e-3;
    cfg.tolerance = tol;
    Capture c = render_scene(scene, cfg, {}).capture;
    REQUIRE(c.Hf.size() == 4 * 4);
    Quadrature Q;
    Q.P = P;
    Q.freqs = cfg.fourier_frequencies;
    Q.nb = 1;
    Q.dt = 1e3;
    for (std::size_t col = 0; col < 4; ++col) {
        Q.l = Q.s = {c.sensor_grid.xyz[col], c.sensor_grid.normals[col]};
        Reference R = Q.run(kM, 0), Rh = Q.run(kM / 2, 0);
        for (std::size_t k = 0; k < 4; ++k) {
            std::complex<double> d(c.Hf[k * 4 + col].real(), c.Hf[k * 4 + col].imag());
            // The quadrature's error: |Q_M - Q_{M/2}| (second order, unbinned); the renderer's:
            // tol of the magnitude at zero frequency (the phase error of its linear path length is
            // below tol radians), twice over as for the bins; float32 slack.
            double lim = 2 * tol * std::abs(R.F[0]) + std::abs(R.F[k] - Rh.F[k]) + 1e-6 * std::abs(R.F[0]);
            INFO("column " << col << " frequency " << cfg.fourier_frequencies[k] << ": render " << d << ", quadrature "
                           << R.F[k] << ", allowed " << lim);
            CHECK(std::abs(d - R.F[k]) <= lim);
            if (k <= 1) CHECK(std::abs(d - R.F[k] * 1.01) > lim);  // 1 % off fails
        }
    }
}

TEST_CASE("an occluder between the wall and a patch: visibility changes across the triangles",
          "[render][third_bounce][occlusion]") {
    // A 0.3 m patch at 0.9 m and a 0.12 m board at 0.5 m in front of it, off-centre, turned so that
    // its shadow edges cross the patch's triangles obliquely. The quadrature tests visibility
    // exactly (segment against rectangle); without it the comparison fails.
    const Rect P = facing_patch(Vec3(0.0, 0.0, 0.9), 0.3, Vec3(0, 1, 0), 10.0, 0.7);
    const Rect O = facing_patch(Vec3(0.05, 0.04, 0.5), 0.12, normalize(Vec3(0.3, 0.2, 1)), 30.0, 0.5);
    Scene scene = make_scene({P, O});
    const double tol = 1e-3;
    for (ScanType st : {ScanType::Confocal, ScanType::Single}) {
        RenderConfig cfg = scan_config(st, 3, 3, 0.8);
        if (st == ScanType::Single) cfg.laser_points = {Vec3(-0.25, 0.1, 0)};
        cfg.tolerance = tol;
        cfg.start_given = true;  // the patch's window only (the board's own light is earlier)
        cfg.t_start = 1.6;
        cfg.bins = 110;
        Capture c = render_scene(scene, cfg, {}).capture;
        // The board's own third bounce arrives before 1.6 m of path (it is at most 0.55 m from
        // every scan point): the window holds the patch's light alone.
        Quadrature Q;
        Q.P = P;
        Q.occ = {O};
        bool confocal = st == ScanType::Confocal;
        auto refs = references(Q, c, confocal, kM, kLevels + 2);
        Verdict v = compare(c, refs, tol);
        INFO("scan " << (confocal ? "confocal" : "single") << ": tested " << v.tested << ", failed " << v.failed << " ("
                     << v.first << "), worst " << v.worst);
        CHECK(v.failed == 0);
        // Some scan pair must see the board's shadow on the patch, or the case tests nothing.
        double shadowed = 0, lit = 0;
        for (auto& r : refs) shadowed += r.total;
        Q.occ.clear();
        auto open = references(Q, c, confocal, kM, kLevels);
        for (auto& r : open) lit += r.total;
        INFO("light with the board " << shadowed << ", without " << lit);
        CHECK(shadowed < 0.97 * lit);
        CHECK(compare(c, open, tol).failed > 0);
    }
}

TEST_CASE("auto: the deterministic third bounce plus the very paths of monte-carlo above it",
          "[render][third_bounce][auto]") {
    // A patch facing the wall and a floor below it facing up: light goes floor -> patch and back.
    const Rect P = facing_patch(Vec3(0.0, 0.1, 0.6), 0.4, Vec3(1, 0, 0), 10.0, 0.9);
    Rect F;
    F.c = Vec3(0, -0.3, 0.7);
    F.ex = Vec3(0, 0, 1);
    F.ey = Vec3(1, 0, 0);  // normal +y
    F.a = 0.5;
    F.b = 0.8;
    F.albedo = 0.6;
    Scene scene = make_scene({P, F});
    RenderConfig cfg = scan_config(ScanType::Confocal, 2, 2, 0.8);
    cfg.max_bounces = 5;
    cfg.per_bounce = true;
    cfg.samples_per_point = 2000;
    cfg.start_given = true;  // one window for the three renders (the default one grows with the order)
    cfg.t_start = 0.8;
    cfg.bins = 400;
    cfg.estimator = Estimator::Auto;
    RenderOutput a = render_scene(scene, cfg, {});
    cfg.estimator = Estimator::MonteCarlo;
    RenderOutput m = render_scene(scene, cfg, {});
    cfg.estimator = Estimator::Deterministic;
    cfg.max_bounces = 3;
    cfg.per_bounce = false;
    RenderOutput d = render_scene(scene, cfg, {});
    REQUIRE(a.per_bounce.size() == 3);
    REQUIRE(m.per_bounce.size() == 3);
    // Order 3 is the deterministic render's; orders 4 and 5 are the Monte Carlo render's, bit for bit
    // (the same paths, only their third-bounce connections are left out).
    CHECK(a.per_bounce[0].H == d.capture.H);
    CHECK(a.per_bounce[1].H == m.per_bounce[1].H);
    CHECK(a.per_bounce[2].H == m.per_bounce[2].H);
    double e4 = 0;
    for (float x : a.per_bounce[1].H) e4 += x;
    CHECK(e4 > 0);  // fourth-bounce light exists (floor -> patch)
    CHECK(a.per_bounce[0].H != m.per_bounce[0].H);
    const auto& r = a.capture.scene_info["render"];
    CHECK(r["estimator"] == "auto");
    CHECK(r["estimators"]["monte_carlo"]["bounce_orders"] == nlohmann::json({4, 5}));
    CHECK(r["estimators"]["deterministic"]["bounce_orders"] == nlohmann::json({3, 3}));
    CHECK(r["estimators"]["monte_carlo"]["paths"].get<std::uint64_t>() == 4 * 2000);
    CHECK(m.capture.scene_info["render"]["estimators"]["monte_carlo"]["bounce_orders"] == nlohmann::json({3, 5}));
}

TEST_CASE("the deterministic third bounce is bit-identical for any thread count",
          "[render][third_bounce][determinism]") {
    const Rect P = facing_patch(Vec3(0.0, 0.1, 0.7), 0.3, Vec3(0, 1, 0), 15.0, 0.6);
    const Rect O = facing_patch(Vec3(0.05, 0.0, 0.4), 0.1, Vec3(1, 0, 0), 20.0, 0.5);
    Scene scene = make_scene({P, O});
    for (ScanType st : {ScanType::Confocal, ScanType::Single}) {
        RenderConfig cfg = scan_config(st, 3, 3, 1.0);
        cfg.estimator = Estimator::Auto;
        cfg.max_bounces = 4;
        cfg.samples_per_point = 500;
        Capture one = render_scene(scene, cfg, {1, true}).capture;
        Capture two = render_scene(scene, cfg, {2, true}).capture;
        Capture all = render_scene(scene, cfg, {0, true}).capture;
        REQUIRE(one.H.size() == two.H.size());
        CHECK(std::memcmp(one.H.data(), two.H.data(), one.H.size() * sizeof(float)) == 0);
        CHECK(std::memcmp(one.H.data(), all.H.data(), one.H.size() * sizeof(float)) == 0);
    }
}

TEST_CASE("render.estimator and render.tolerance are checked", "[render][third_bounce][config]") {
    auto cfg = [](nlohmann::json render) {
        nlohmann::json j = {{"scene", "x.gltf"}, {"render", render}};
        return parse_render_config(j, "cap.json", "/base");
    };
    CHECK(cfg(nlohmann::json::object()).estimator == Estimator::Auto);
    CHECK(cfg(nlohmann::json::object()).tolerance == 1e-2);
    CHECK(cfg({{"estimator", "monte-carlo"}}).estimator == Estimator::MonteCarlo);
    CHECK(cfg({{"estimator", "deterministic"}, {"tolerance", 0.01}}).tolerance == 0.01);
    auto fails = [&](nlohmann::json render, const std::string& key) {
        try {
            cfg(render);
        } catch (const InputError& e) {
            CHECK(std::string(e.what()).find("cap.json") != std::string::npos);
            CHECK(std::string(e.what()).find(key) != std::string::npos);
            return true;
        }
        return false;
    };
    CHECK(fails({{"estimator", "exact"}}, "render.estimator"));
    CHECK(fails({{"estimator", 3}}, "render.estimator"));
    CHECK(fails({{"estimator", "deterministic"}, {"max_bounces", 4}}, "render.estimator"));
    CHECK(fails({{"tolerance", 0}}, "render.tolerance"));
    CHECK(fails({{"tolerance", 0.9}}, "render.tolerance"));
    CHECK(fails({{"tolerance", "small"}}, "render.tolerance"));
}

namespace {

// The bias-corrected error of H against two independent Monte Carlo renders a, b of the same
// scene (mean m): E2 = |H - m|^2 - |a - b|^2 / 4 estimates |H - truth|^2 (|a - b|^2 / 4 is the
// noise variance of m summed over the entries). Where H is the truth, E2 has mean 0 and standard
// deviation 2 sqrt(sum v_i^2), v_i the variance of m_i, estimated from (a_i - b_i)^2 / 4 by its
// fourth moment (sum ((a_i - b_i)^2 / 4)^2 / 3).
struct BiasCorrected {
    double e2 = 0, sd = 0, norm2 = 0, noise2 = 0;
};
BiasCorrected bias_corrected(const std::vector<float>& H, const std::vector<float>& a, const std::vector<float>& b,
                             double scale = 1.0) {
    BiasCorrected r;
    double v4 = 0;
    for (std::size_t i = 0; i < H.size(); ++i) {
        double m = 0.5 * (double(a[i]) + b[i]), d = double(a[i]) - b[i], h = scale * H[i];
        double v = d * d / 4;
        r.e2 += (h - m) * (h - m) - v;
        r.noise2 += v;
        r.norm2 += m * m;
        v4 += v * v / 3;
    }
    r.sd = 2 * std::sqrt(v4);
    return r;
}

// Renders `scene` by Monte Carlo (32768 paths a point) with seeds `seed` and seed + 1 and checks
// the deterministic capture `d` against them: its bias-corrected error within 5 standard
// deviations of zero, and the comparison able to see H 5 % high.
void check_against_monte_carlo(const Scene& scene, RenderConfig cfg, const Capture& d, std::uint64_t seed,
                               const std::string& what) {
    cfg.estimator = Estimator::MonteCarlo;
    cfg.samples_per_point = 32768;
    cfg.seed = seed;
    Capture a = render_scene(scene, cfg, {}).capture;
    cfg.seed = seed + 1;
    Capture b = render_scene(scene, cfg, {}).capture;
    BiasCorrected e = bias_corrected(d.H, a.H, b.H);
    BiasCorrected off = bias_corrected(d.H, a.H, b.H, 1.05);
    INFO(what << ": bias-corrected |H - truth|^2 " << e.e2 << " +- " << e.sd << " (relative error "
              << std::sqrt(std::max(0.0, e.e2) / e.norm2) << ", Monte Carlo noise of the mean "
              << std::sqrt(e.noise2 / e.norm2) << "); H 5 % high: " << off.e2);
    CHECK(e.e2 <= 5 * e.sd);     // within 5 standard deviations of zero
    CHECK(off.e2 > 5 * off.sd);  // the resolution is finer than 5 %
}

}  // namespace

TEST_CASE("the deterministic third bounce sits within Monte Carlo's resolution on the stock scenes",
          "[render][third_bounce][stock]") {
    // Each stock scene's own config, on a 4 x 4 scan and 64 ps bins (so that Monte Carlo resolves
    // a few per cent with 2 x 32768 paths a point: 0.2-3 % noise of the mean, a 5 % error fails on
    // every scene); third bounce only.
    for (const char* name : {"patch", "letter4", "three_patches", "bars", "room", "shelf"}) {
        RenderConfig cfg = load_render_config(std::string(NLOS_SOURCE_DIR) + "/scenes/stock/" + name + ".json");
        cfg.sensor_nx = cfg.sensor_ny = 4;
        cfg.bin_width = ps_to_m(64.0);
        cfg.bins = 0;
        cfg.start_given = false;
        cfg.max_bounces = 3;
        cfg.gt_resolution = 8;
        Scene scene = Scene::load_gltf(cfg.scene_path, cfg.wall, cfg.wall_given);
        cfg.estimator = Estimator::Deterministic;
        RenderOutput d = render_scene(scene, cfg, {});
        INFO("pieces " << d.capture.scene_info["render"]["estimators"]["deterministic"]["pieces"] << ", " << d.seconds
                       << " s");
        check_against_monte_carlo(scene, cfg, d.capture, 11, name);
    }
}

TEST_CASE("the deterministic third bounce sits within Monte Carlo's resolution on a self-shadowing mesh",
          "[render][third_bounce][occlusion]") {
    // A closed bumpy sphere of 1104 triangles, 0.25 m across at 0.9 m: its bumps shadow each other
    // from the scan points (checked below), so visibility changes inside and across triangles.
    const int rings = 24, segs = 24;
    const double radius = 0.25;
    const Vec3 centre(0.0, 0.05, 0.9);
    std::vector<Vec3> pos;
    for (int i = 0; i <= rings; ++i)
        for (int j = 0; j < segs; ++j) {
            double th = kPi * i / rings, ph = 2 * kPi * j / segs;
            double r = radius * (1 + 0.3 * std::sin(5 * th) * std::cos(4 * ph));
            pos.push_back(centre +
                          Vec3(r * std::sin(th) * std::cos(ph), r * std::cos(th), r * std::sin(th) * std::sin(ph)));
        }
    std::vector<Triangle> tris;
    for (int i = 0; i < rings; ++i)
        for (int j = 0; j < segs; ++j) {
            int a = i * segs + j, b = i * segs + (j + 1) % segs, c = a + segs, d = b + segs;
            if (i > 0) tris.push_back(make_triangle(pos[a], pos[b], pos[c], 0, false));
            if (i < rings - 1) tris.push_back(make_triangle(pos[b], pos[d], pos[c], 0, false));
        }
    REQUIRE(tris.size() == 1104);
    // Outward winding: the normal points away from the centre on (nearly) every triangle.
    int outward = 0;
    for (const Triangle& t : tris) outward += dot(t.n, t.p0 + (t.e1 + t.e2) * (1.0 / 3) - centre) > 0;
    REQUIRE(outward > 1080);
    Material m;
    m.name = "blob";
    m.albedo = 0.7;
    Box box;
    for (const Vec3& p : pos) box.expand(p);
    Scene scene = Scene::from_triangles(tris, {m}, {box}, WallSpec{});

    for (ScanType st : {ScanType::Confocal, ScanType::Single}) {
        RenderConfig cfg = scan_config(st, 4, 4, 1.0);
        if (st == ScanType::Single) cfg.laser_points = {Vec3(0.3, -0.2, 0)};
        cfg.bin_width = ps_to_m(64.0);
        cfg.max_bounces = 3;
        RenderOutput d = render_scene(scene, cfg, {});
        // Some triangles facing a scan point are hidden from it by the mesh itself.
        std::size_t facing = 0, hidden = 0;
        for (const Vec3& x : d.capture.sensor_grid.xyz) {
            for (const Triangle& t : tris) {
                Vec3 y = t.p0 + (t.e1 + t.e2) * (1.0 / 3), w = y - x;
                double r = length(w);
                if (dot(t.n, -w) <= 0) continue;
                ++facing;
                hidden += scene.occluded(x + Vec3(0, 0, 1e-5), w / r, 0.0, r * (1 - 1e-4));
            }
        }
        INFO("facing triangle centroids hidden by the mesh: " << hidden << " of " << facing);
        CHECK(hidden > facing / 20);
        check_against_monte_carlo(scene, cfg, d.capture, 21, st == ScanType::Confocal ? "confocal" : "single");
    }
}

#include "render/third_bounce.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <complex>
#include <cstring>
#include <unordered_map>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "core/progress.h"
#include "core/units.h"
#include "render/bsdf.h"

namespace nlos::render {

namespace {

constexpr double kSpawn = 1e-5;         // as the Monte Carlo estimator's shadow rays (integrator.cpp)
constexpr double kShadowShrink = 1e-4;  // idem
constexpr int kMaxCoarseDepth = 18;     // 4-way splits of a triangle (pieces 2^-18 of its size)
constexpr int kMaxFineDepth = 16;       // further path-length-only splits of a piece
constexpr double kMaxAngle = 0.05;      // a piece's diameter over its distance to the nearer spot
constexpr std::uint8_t kUnknown = 0, kLit = 1, kBlocked = 2;  // a shared point's visibility

// An evaluated point: position, path length, the integrand without visibility (g0) and with it (g),
// and its distance to the nearer spot.
struct Pt {
    Vec3 y;
    double t = 0, g0 = 0, g = 0, r = 0;
};

// The mesh's vertices and edges, so that the triangles that share one share its rays. Vertices
// are matched by position rounded to float (glTF stores floats, so p0 + e1 finds its vertex
// again); each takes the position of its first triangle, each edge the midpoint of its two
// vertices, so neighbouring triangles integrate over exactly the same points.
struct Topology {
    std::vector<Vec3> vertex, edge_mid;
    std::vector<std::array<std::uint32_t, 3>> tri_vertex;  // vertices p0, p0 + e1, p0 + e2
    std::vector<std::array<std::uint32_t, 3>> tri_edge;    // edges (0 1), (1 2), (2 0)

    explicit Topology(const std::vector<Triangle>& tris) {
        struct KeyHash {
            std::size_t operator()(const std::array<float, 3>& k) const {
                std::uint32_t u[3];
                std::memcpy(u, k.data(), sizeof u);
                std::uint64_t h = u[0] * 0x9E3779B97F4A7C15ull;
                h = (h ^ u[1]) * 0xC2B2AE3D27D4EB4Full;
                h = (h ^ u[2]) * 0x165667B19E3779F9ull;
                return static_cast<std::size_t>(h ^ (h >> 29));
            }
        };
        struct PairHash {
            std::size_t operator()(std::uint64_t k) const {
                return static_cast<std::size_t>(k * 0x9E3779B97F4A7C15ull >> 17);
            }
        };
        std::unordered_map<std::array<float, 3>, std::uint32_t, KeyHash> vid;
        std::unordered_map<std::uint64_t, std::uint32_t, PairHash> eid;
        vid.reserve(tris.size());
        eid.reserve(2 * tris.size());
        tri_vertex.resize(tris.size());
        tri_edge.resize(tris.size());
        for (std::size_t i = 0; i < tris.size(); ++i) {
            const Triangle& t = tris[i];
            const Vec3 p[3] = {t.p0, t.p0 + t.e1, t.p0 + t.e2};
            for (int k = 0; k < 3; ++k) {
                std::array<float, 3> key = {static_cast<float>(p[k].x), static_cast<float>(p[k].y),
                                            static_cast<float>(p[k].z)};
                auto it = vid.emplace(key, static_cast<std::uint32_t>(vertex.size()));
                if (it.second) vertex.push_back(p[k]);
                tri_vertex[i][k] = it.first->second;
            }
            for (int k = 0; k < 3; ++k) {
                std::uint32_t u = tri_vertex[i][k], w = tri_vertex[i][(k + 1) % 3];
                std::uint64_t key = (static_cast<std::uint64_t>(std::min(u, w)) << 32) | std::max(u, w);
                auto it = eid.emplace(key, static_cast<std::uint32_t>(edge_mid.size()));
                if (it.second) edge_mid.push_back((vertex[std::min(u, w)] + vertex[std::max(u, w)]) * 0.5);
                tri_edge[i][k] = it.first->second;
            }
        }
    }
};

// One thread's visibility of the shared points, for the pair it is integrating.
struct Shared {
    std::vector<std::uint8_t> vertex, edge;
};

// What every pair shares.
struct Common {
    Common(const Scene& s, const IntegratorOptions& o) : scene(s), opt(o) {}
    const Scene& scene;
    const IntegratorOptions& opt;
    double tol = 1e-3;
    double rho2 = 0;  // (rho_w / pi)^2
    bool fourier = false;
    std::size_t bins = 0;
    double t0 = 0, dt = 1, t_end = 0;
    std::vector<double> omega;
    double omega_max = 0;
    double h_vis = 0;     // diameter to which pieces of mixed visibility are split
    double tol_t = 0;     // allowed departure of a piece's path length from linear (metres)
    double max_span = 0;  // Fourier: largest path-length span of a sub-piece (metres)
};

// One (laser point, sensor point) pair and the triangle being integrated.
struct Pair {
    Pair(const Common& c, const Vec3& p, const Vec3& pn, const Vec3& s, const Vec3& sn)
        : C(c), xp(p), np(pn), xc(s), nc(sn) {}
    const Common& C;
    Vec3 xp, np, xc, nc;
    double leg = 0, fall = 1;
    bool same = false;  // confocal: the two spots coincide, one ray serves both legs
    const Material* mat = nullptr;
    Vec3 ns;                            // the triangle's normal on the spots' side
    double floor_density = 0;           // the pair's mean integrand per unit area (error floor)
    double* h = nullptr;                // this pair's bins (time domain)
    std::complex<double>* f = nullptr;  // or its frequencies
    std::uint64_t pieces = 0, rays = 0;

    double path(const Vec3& y) const { return length(xp - y) + length(xc - y) + leg; }

    // The legs from y to the spots: unit directions and lengths (the rays follow them).
    struct Legs {
        Vec3 wi, wo;
        double rp = 0, rc = 0;
    };

    // The integrand at y on the current triangle without visibility (p.g0; 0 where a cosine is
    // not positive), and its legs.
    Pt unshadowed(const Vec3& y, Legs& L) const {
        Pt p;
        p.y = y;
        Vec3 dp = xp - y, dc = xc - y;
        const double rp = length(dp), rc = length(dc);
        p.t = rp + rc + leg;
        p.r = std::min(rp, rc);
        if (!(rp > 0 && rc > 0)) return p;
        const Vec3 wi = dp / rp, wo = dc / rc;
        L = {wi, wo, rp, rc};
        double cp = -dot(np, wi), cc = -dot(nc, wo), cyp = dot(ns, wi), cyc = dot(ns, wo);
        if (cp <= 0 || cc <= 0 || cyp <= 0 || cyc <= 0) return p;
        double g0 = C.rho2 * cp * cyp / (rp * rp) * bsdf_eval(*mat, ns, wi, wo) * cyc * cc / (rc * rc) * fall;
        if (g0 > 0) p.g0 = g0;
        return p;
    }

    // The integrand at y on the current triangle. `vis` caches the point's visibility from both
    // spots (kUnknown, kLit, kBlocked): it does not depend on the triangle, so the triangles that
    // share a vertex or an edge share its rays. Both rays leave from the spots, as the Monte Carlo
    // estimator's first ray does.
    Pt eval(const Vec3& y, std::uint8_t* vis = nullptr) {
        Legs L;
        Pt p = unshadowed(y, L);
        if (!(p.g0 > 0)) return p;
        bool blocked;
        if (vis && *vis != kUnknown) {
            blocked = *vis == kBlocked;
        } else {
            ++rays;
            blocked = C.scene.occluded(xp + np * kSpawn, -L.wi, 0.0, L.rp * (1 - kShadowShrink));
            if (!blocked && !same) {
                ++rays;
                blocked = C.scene.occluded(xc + nc * kSpawn, -L.wo, 0.0, L.rc * (1 - kShadowShrink));
            }
            if (vis) *vis = blocked ? kBlocked : kLit;
        }
        p.g = blocked ? 0.0 : p.g0;
        return p;
    }
};

// The integrand over an accepted piece: the quadratic in barycentric coordinates (la, lb, lc)
// through the values at the vertices A, B, C and the edge midpoints AB, BC, CA (a linear field
// has the midpoint values the means of their ends).
struct Field {
    Vec3 A, B, Cv;
    double area = 0;
    double ga, gb, gc, gab, gbc, gca;
    double at(double lb, double lc) const {
        double la = 1 - lb - lc;
        return ga * la * (2 * la - 1) + gb * lb * (2 * lb - 1) + gc * lc * (2 * lc - 1) + 4 * gab * la * lb +
               4 * gbc * lb * lc + 4 * gca * lc * la;
    }
    Vec3 world(double lb, double lc) const { return A + (B - A) * lb + (Cv - A) * lc; }
};

// A point of a sub-piece: barycentric (lb, lc) in its Field and the path length there.
struct Bp {
    double lb, lc, t;
};

inline double area2(const Bp& a, const Bp& b, const Bp& c) {  // twice the signed area in (lb, lc)
    return (b.lb - a.lb) * (c.lc - a.lc) - (c.lb - a.lb) * (b.lc - a.lc);
}

// The mean of exp(-i w t) over a triangle on which t is linear with vertex values t0..t2.
std::complex<double> mean_phase(double w, double ta, double tb, double tc) {
    double v[3] = {ta, tb, tc};
    std::sort(v, v + 3);
    double m = (v[0] + v[1] + v[2]) / 3;
    double d0 = w * (v[0] - m), d1 = w * (v[1] - m), d2 = w * (v[2] - m);
    std::complex<double> em(std::cos(w * m), -std::sin(w * m));
    if (w * (v[2] - v[0]) < 0.02) {
        // Moments of a linear function over a triangle: E[x^2] = sum d^2 / 12, E[x^3] = d0 d1 d2 / 10
        // (x = -i (w t - w m)); the next term is below 1e-8.
        std::complex<double> x2 = -(d0 * d0 + d1 * d1 + d2 * d2) / 12.0;
        std::complex<double> x3 = std::complex<double>(0, d0 * d1 * d2 / 10.0);  // (-i)^3 = i
        return em * (1.0 + x2 / 2.0 + x3 / 6.0);
    }
    // 2 x the second divided difference of exp(-i w t), from first differences that are stable:
    // D(a, b) = exp(-i w (a + b) / 2) sinc(w (b - a) / 2).
    auto D = [&](double a, double b) {
        double h = 0.5 * w * (b - a);
        double s = std::abs(h) < 1e-8 ? 1.0 : std::sin(h) / h;
        double mid = 0.5 * w * (a + b);
        return std::complex<double>(std::cos(mid), -std::sin(mid)) * s;
    };
    // Divided differences in the variable t: d[a,b] = (f(b) - f(a)) / (b - a) = -i w D(a, b).
    std::complex<double> mi(0, -w);
    std::complex<double> dab = mi * D(v[0], v[1]), dbc = mi * D(v[1], v[2]);
    std::complex<double> dd2 = (dbc - dab) / (v[2] - v[0]);
    // Hermite-Genocchi: the mean of F'' over the triangle is 2 F[a, b, c]; F = f / (-i w)^2.
    return 2.0 * dd2 / (mi * mi);
}

// The part of the triangle (a, b, c) (vertices sorted by t, t linear on it) where t <= s: its
// share of the triangle's area and its centroid times that share (in (lb, lc)). For s between
// the first two vertices' t it is a triangle at the first vertex, above the second the triangle
// at the last vertex is taken away.
struct Below {
    double area, mb, mc;
};
inline Below below(const Bp& v0, const Bp& v1, const Bp& v2, double s) {
    if (s <= v0.t) return {0, 0, 0};
    if (s >= v2.t) return {1, (v0.lb + v1.lb + v2.lb) / 3, (v0.lc + v1.lc + v2.lc) / 3};
    auto corner = [](const Bp& o, const Bp& p, const Bp& q, double al, double be) {
        double ar = al * be;
        double lb = o.lb + (al * (p.lb - o.lb) + be * (q.lb - o.lb)) / 3;
        double lc = o.lc + (al * (p.lc - o.lc) + be * (q.lc - o.lc)) / 3;
        return Below{ar, ar * lb, ar * lc};
    };
    if (s <= v1.t) return corner(v0, v1, v2, (s - v0.t) / (v1.t - v0.t), (s - v0.t) / (v2.t - v0.t));
    Below c = corner(v2, v1, v0, (v2.t - s) / (v2.t - v1.t), (v2.t - s) / (v2.t - v0.t));
    return {1 - c.area, (v0.lb + v1.lb + v2.lb) / 3 - c.mb, (v0.lc + v1.lc + v2.lc) / 3 - c.mc};
}

// The sub-piece (a, b, c) of F, on which t is taken linear through its vertex values, cut along
// the bin edges: each part adds its area times the field at its centroid to its bin (exact for a
// linear field). The parts' areas and centroids are differences of below(), not clipped polygons.
void clip_bins(Pair& P, const Field& F, const Bp& a, const Bp& b, const Bp& c) {
    const Common& C = P.C;
    const Bp* v[3] = {&a, &b, &c};
    if (v[0]->t > v[1]->t) std::swap(v[0], v[1]);
    if (v[1]->t > v[2]->t) std::swap(v[1], v[2]);
    if (v[0]->t > v[1]->t) std::swap(v[0], v[1]);
    const double share = std::abs(area2(a, b, c)) * F.area;
    if (!(share > 0)) return;
    double klo = std::max(0.0, std::floor((v[0]->t - C.t0) / C.dt));
    double khi = std::min(static_cast<double>(C.bins) - 1, std::floor((v[2]->t - C.t0) / C.dt));
    if (klo > khi) return;
    Below lo = below(*v[0], *v[1], *v[2], C.t0 + klo * C.dt);
    for (double k = klo; k <= khi; k += 1) {
        Below hi = below(*v[0], *v[1], *v[2], C.t0 + (k + 1) * C.dt);
        double part = hi.area - lo.area;
        if (part > 0) {
            double cb = (hi.mb - lo.mb) / part, cc = (hi.mc - lo.mc) / part;
            P.h[static_cast<std::size_t>(k)] += part * share * F.at(cb, cc);
        }
        lo = hi;
    }
}

inline Bp midpoint(const Pair& P, const Field& F, const Bp& a, const Bp& b) {
    Bp m{0.5 * (a.lb + b.lb), 0.5 * (a.lc + b.lc), 0};
    m.t = P.path(F.world(m.lb, m.lc));
    return m;
}

// Distributes the field over the sub-piece (a, b, c) (barycentric in F) into bins or frequencies,
// splitting by path length alone.
void fine(Pair& P, const Field& F, const Bp& a, const Bp& b, const Bp& c, int depth) {
    const Common& C = P.C;
    Bp ab = midpoint(P, F, a, b), bc = midpoint(P, F, b, c), ca = midpoint(P, F, c, a);
    // t is convex: its largest value is at a vertex, and the interpolation error of the edge
    // midpoints bounds how far below the six samples it may dip (1.5x covers the interior).
    double delta = std::max({0.0, 0.5 * (a.t + b.t) - ab.t, 0.5 * (b.t + c.t) - bc.t, 0.5 * (c.t + a.t) - ca.t});
    double tmax = std::max({a.t, b.t, c.t, ab.t, bc.t, ca.t});
    double tmin = std::min({a.t, b.t, c.t, ab.t, bc.t, ca.t}) - 1.5 * delta;
    double rel = std::abs(area2(a, b, c));  // share of F's area
    if (!C.fourier) {
        if (tmax < C.t0 || tmin >= C.t_end) return;
        double klo = std::floor((tmin - C.t0) / C.dt), khi = std::floor((tmax - C.t0) / C.dt);
        if (klo == khi) {
            // Wholly in one bin: the quadratic's exact integral (the edge-midpoint rule).
            P.h[static_cast<std::size_t>(klo)] +=
                rel * F.area * (F.at(ab.lb, ab.lc) + F.at(bc.lb, bc.lc) + F.at(ca.lb, ca.lc)) / 3;
            return;
        }
        if (delta <= C.tol_t || depth >= kMaxFineDepth) {
            clip_bins(P, F, a, ab, ca);
            clip_bins(P, F, ab, b, bc);
            clip_bins(P, F, ca, bc, c);
            clip_bins(P, F, ab, bc, ca);
            return;
        }
    } else if ((delta * C.omega_max <= C.tol && tmax - tmin <= C.max_span) || depth >= kMaxFineDepth) {
        const Bp* kids[4][3] = {{&a, &ab, &ca}, {&ab, &b, &bc}, {&ca, &bc, &c}, {&ab, &bc, &ca}};
        for (auto& k : kids) {
            double lb = (k[0]->lb + k[1]->lb + k[2]->lb) / 3, lc = (k[0]->lc + k[1]->lc + k[2]->lc) / 3;
            double v = 0.25 * rel * F.area * F.at(lb, lc);
            if (v == 0) continue;
            for (std::size_t q = 0; q < C.omega.size(); ++q)
                P.f[q] += v * mean_phase(C.omega[q], k[0]->t, k[1]->t, k[2]->t);
        }
        return;
    }
    fine(P, F, a, ab, ca, depth + 1);
    fine(P, F, ab, b, bc, depth + 1);
    fine(P, F, ca, bc, c, depth + 1);
    fine(P, F, ab, bc, ca, depth + 1);
}

// An accepted piece: its values go out through the quadratic (every point lit) or, where some
// point is dark or shadowed, through the linear fields of its four halves (never negative).
void accept(Pair& P, const Pt& a, const Pt& b, const Pt& c, const Pt& ab, const Pt& bc, const Pt& ca, double area) {
    const Bp A{0, 0, a.t}, B{1, 0, b.t}, Cc{0, 1, c.t};
    if (a.g > 0 && b.g > 0 && c.g > 0 && ab.g > 0 && bc.g > 0 && ca.g > 0) {
        Field F{a.y, b.y, c.y, area, a.g, b.g, c.g, ab.g, bc.g, ca.g};
        fine(P, F, A, B, Cc, 0);
        return;
    }
    const Pt* kids[4][3] = {{&a, &ab, &ca}, {&ab, &b, &bc}, {&ca, &bc, &c}, {&ab, &bc, &ca}};
    for (auto& k : kids) {
        const Pt &x = *k[0], &y = *k[1], &z = *k[2];
        if (x.g == 0 && y.g == 0 && z.g == 0) continue;
        Field F{x.y, y.y, z.y, 0.25 * area, x.g, y.g, z.g, 0.5 * (x.g + y.g), 0.5 * (y.g + z.g), 0.5 * (z.g + x.g)};
        fine(P, F, Bp{0, 0, x.t}, Bp{1, 0, y.t}, Bp{0, 1, z.t}, 0);
    }
}

// The distance from p to the triangle (a, b, c) (Ericson, Real-Time Collision Detection, 5.1.5).
double distance_to_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
    Vec3 ab = b - a, ac = c - a, ap = p - a;
    double d1 = dot(ab, ap), d2 = dot(ac, ap);
    if (d1 <= 0 && d2 <= 0) return length(ap);
    Vec3 bp = p - b;
    double d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return length(bp);
    double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return length(p - (a + ab * (d1 / (d1 - d3))));
    Vec3 cp = p - c;
    double d5 = dot(ab, cp), d6 = dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return length(cp);
    double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return length(p - (a + ac * (d2 / (d2 - d6))));
    double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
        return length(p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)))));
    double den = 1 / (va + vb + vc);
    return length(p - (a + ab * (vb * den) + ac * (vc * den)));
}

// Time domain: true when no point of the triangle (a, b, c) has a path length in the window. The
// path length is convex, so its largest value is at a vertex; its smallest is at least the sum of
// the spots' distances to the triangle.
bool outside_window(const Pair& P, const Vec3& a, const Vec3& b, const Vec3& c) {
    const Common& C = P.C;
    if (C.fourier) return false;
    if (std::max({P.path(a), P.path(b), P.path(c)}) < C.t0) return true;
    return distance_to_triangle(P.xp, a, b, c) + distance_to_triangle(P.xc, a, b, c) + P.leg >= C.t_end;
}

// Splits the piece (a, b, c), whose edge midpoints are ab, bc and ca, until its integral is
// within the tolerance (header), then accepts it. A split evaluates nine new points, not twelve:
// the three inner edges' midpoints serve the centre piece and a corner piece each.
void coarse(Pair& P, const Pt& a, const Pt& b, const Pt& c, const Pt& ab, const Pt& bc, const Pt& ca, int depth) {
    const Common& C = P.C;
    Vec3 e1 = b.y - a.y, e2 = c.y - a.y, e3 = c.y - b.y;
    double area = 0.5 * length(cross(e1, e2));
    if (!(area > 0)) return;
    if (depth > 0 && outside_window(P, a.y, b.y, c.y)) return;  // (the whole triangle was tested)
    double q3 = area * (a.g + b.g + c.g) / 3, q6 = area * (ab.g + bc.g + ca.g) / 3;
    bool lit = false, dark = false, any = false;
    const Pt* six[6] = {&a, &b, &c, &ab, &bc, &ca};
    for (const Pt* p : six) {
        if (p->g0 > 0) (p->g > 0 ? lit : dark) = true;
        any = any || p->g > 0;
    }
    if (depth < kMaxCoarseDepth) {
        double diam = std::sqrt(std::max({length_sq(e1), length_sq(e2), length_sq(e3)}));
        double rmin = std::min({a.r, b.r, c.r});
        bool split = (lit || dark || depth < 2) && diam > kMaxAngle * rmin;
        // Across a shadow edge the two rules cannot agree: there the piece's size decides.
        if (lit && dark)
            split = split || diam > C.h_vis;
        else
            split = split || std::abs(q6 - q3) > C.tol * (std::abs(q6) + P.floor_density * area);
        if (split) {
            auto mid = [&](const Pt& u, const Pt& v) { return P.eval((u.y + v.y) * 0.5); };
            Pt a_ab = mid(a, ab), ab_b = mid(ab, b), b_bc = mid(b, bc), bc_c = mid(bc, c), c_ca = mid(c, ca),
               ca_a = mid(ca, a);
            Pt ab_ca = mid(ab, ca), ab_bc = mid(ab, bc), bc_ca = mid(bc, ca);
            coarse(P, a, ab, ca, a_ab, ab_ca, ca_a, depth + 1);
            coarse(P, ab, b, bc, ab_b, b_bc, ab_bc, depth + 1);
            coarse(P, ca, bc, c, bc_ca, bc_c, c_ca, depth + 1);
            coarse(P, ab, bc, ca, ab_bc, bc_ca, ab_ca, depth + 1);
            return;
        }
    }
    ++P.pieces;
    if (any) accept(P, a, b, c, ab, bc, ca, area);
}

// The triangle's side facing both spots (false: it adds nothing to this pair).
bool facing(Pair& P, const Scene& scene, const Triangle& tri) {
    const Material& m = scene.materials()[tri.material];
    double sp = dot(tri.n, P.xp - tri.p0), sc = dot(tri.n, P.xc - tri.p0);
    if (sp > 0 && sc > 0)
        P.ns = tri.n;
    else if (m.two_sided && sp < 0 && sc < 0)
        P.ns = -tri.n;
    else
        return false;
    P.mat = &m;
    const Vec3 v[3] = {tri.p0, tri.p0 + tri.e1, tri.p0 + tri.e2};
    double fp = -1e300, fc = -1e300;
    for (const Vec3& x : v) {
        fp = std::max(fp, dot(P.np, x - P.xp));
        fc = std::max(fc, dot(P.nc, x - P.xc));
    }
    return fp > 0 && fc > 0;  // some of it in front of both spots' wall planes
}

void integrate_pair(Pair& P, const Topology& topo, Shared& sh) {
    const Scene& scene = P.C.scene;
    const auto& tris = scene.triangles();
    // The pair's mean integrand per unit area, unshadowed, from each triangle's centroid: the floor
    // of the error allowed where the integrand is small.
    double qsum = 0, asum = 0;
    for (const Triangle& tri : tris) {
        if (!facing(P, scene, tri)) continue;
        Pair::Legs L;
        Pt c = P.unshadowed(tri.p0 + (tri.e1 + tri.e2) * (1.0 / 3), L);
        qsum += c.g0 * tri.area;
        asum += tri.area;
    }
    if (!(asum > 0)) return;
    P.floor_density = qsum / asum;
    sh.vertex.assign(topo.vertex.size(), kUnknown);
    sh.edge.assign(topo.edge_mid.size(), kUnknown);
    for (std::size_t i = 0; i < tris.size(); ++i) {
        if (!facing(P, scene, tris[i])) continue;
        const auto& v = topo.tri_vertex[i];
        const auto& e = topo.tri_edge[i];
        if (outside_window(P, topo.vertex[v[0]], topo.vertex[v[1]], topo.vertex[v[2]])) continue;
        Pt a = P.eval(topo.vertex[v[0]], &sh.vertex[v[0]]), b = P.eval(topo.vertex[v[1]], &sh.vertex[v[1]]),
           c = P.eval(topo.vertex[v[2]], &sh.vertex[v[2]]);
        Pt ab = P.eval(topo.edge_mid[e[0]], &sh.edge[e[0]]), bc = P.eval(topo.edge_mid[e[1]], &sh.edge[e[1]]),
           ca = P.eval(topo.edge_mid[e[2]], &sh.edge[e[2]]);
        coarse(P, a, b, c, ab, bc, ca, 0);
    }
}

// The device leg of a wall point (integrator.cpp's device_leg).
void device_leg(const IntegratorOptions& opt, const Vec3& device, const Vec3& p, const Vec3& n, double& leg,
                double& fall) {
    leg = 0;
    fall = 1;
    Vec3 d = device - p;
    double dl = length(d);
    if (opt.include_wall_legs) leg = dl;
    if (opt.device_falloff) fall = std::max(0.0, dot(n, d / dl)) / (dl * dl);
}

}  // namespace

ThirdBounceStats integrate_third_bounce(const Scene& scene, const ScanGeometry& scan, const IntegratorOptions& opt,
                                        double tolerance, IntegratorResult& res) {
    Timer timer;
    Common C(scene, opt);
    C.tol = tolerance;
    double rho = scene.wall().albedo * kInvPi;
    C.rho2 = rho * rho;
    C.fourier = !opt.frequencies.empty();
    C.bins = C.fourier ? 0 : opt.bins;
    C.t0 = opt.t_start;
    C.dt = opt.delta_t;
    C.t_end = C.t0 + static_cast<double>(C.bins) * C.dt;
    for (double f : opt.frequencies) {
        C.omega.push_back(2 * kPi * f);
        C.omega_max = std::max(C.omega_max, std::abs(2 * kPi * f));
    }
    C.h_vis = 8 * std::sqrt(tolerance) * opt.delta_t;
    C.tol_t = 0.5 * tolerance * opt.delta_t;
    C.max_span = C.omega_max > 0 ? 2.0 / C.omega_max : 1e300;

    const std::size_t spl = scan.sensors_per_laser();
    const bool confocal = scan.type == ScanType::Confocal;
    const std::size_t tasks = res.lasers * spl;
    std::atomic<std::uint64_t> pieces{0}, rays{0};
    const Topology topo(scene.triangles());
    tbb::enumerable_thread_specific<Shared> shared;
    // One step a scan pair, so that a single laser point's render reports (and can be cancelled).
    Progress progress("render (third bounce)", tasks, opt.quiet);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, tasks, 1), [&](const tbb::blocked_range<std::size_t>& rg) {
        for (std::size_t task = rg.begin(); task != rg.end(); ++task) {
            std::size_t ll = task / spl, jj = task % spl;
            std::size_t l = res.laser_begin + ll, js = confocal ? l : jj;
            Pair P(C, scan.laser_grid.xyz[l], scan.laser_grid.normals[l], scan.sensor_grid.xyz[js],
                   scan.sensor_grid.normals[js]);
            double ll_leg, ll_fall, s_leg, s_fall;
            device_leg(opt, opt.laser_position, P.xp, P.np, ll_leg, ll_fall);
            device_leg(opt, opt.sensor_position, P.xc, P.nc, s_leg, s_fall);
            P.leg = ll_leg + s_leg;
            P.fall = ll_fall * s_fall;
            P.same = P.xp.x == P.xc.x && P.xp.y == P.xc.y && P.xp.z == P.xc.z && P.np.x == P.nc.x && P.np.y == P.nc.y &&
                     P.np.z == P.nc.z;
            if (C.fourier)
                P.f = res.F.data() + res.index(0, ll, jj, 0);
            else
                P.h = res.H.data() + res.index(0, ll, jj, 0);
            integrate_pair(P, topo, shared.local());
            pieces += P.pieces;
            rays += P.rays;
            progress.advance();
        }
    });
    progress.finish();
    ThirdBounceStats st;
    st.pieces = pieces.load();
    st.rays = rays.load();
    st.seconds = timer.seconds();
    return st;
}

}  // namespace nlos::render

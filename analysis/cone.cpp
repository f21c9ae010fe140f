#include "analysis/cone.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/units.h"

namespace nlos::analysis {

namespace {

using P2 = std::array<double, 2>;

double cross2(const P2& o, const P2& a, const P2& b) {
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}

// Andrew's monotone chain; counter-clockwise, no collinear points.
std::vector<P2> convex_hull(std::vector<P2> pts) {
    std::sort(pts.begin(), pts.end());
    pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
    if (pts.size() < 3) return pts;
    std::vector<P2> h(2 * pts.size());
    std::size_t k = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
        while (k >= 2 && cross2(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
        h[k++] = pts[i];
    }
    for (std::size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
        while (k >= t && cross2(h[k - 2], h[k - 1], pts[i - 1]) <= 0) --k;
        h[k++] = pts[i - 1];
    }
    h.resize(k - 1);
    return h;
}

// Distance from the origin to the hull boundary along the unit ray (c, s). The origin is inside.
double radial(const std::vector<P2>& hull, double c, double s) {
    if (hull.empty()) return 0;
    if (hull.size() == 1) return 0;
    double best = 0;
    for (std::size_t i = 0; i < hull.size(); ++i) {
        const P2& a = hull[i];
        const P2& b = hull[(i + 1) % hull.size()];
        double ex = b[0] - a[0], ey = b[1] - a[1];
        double den = c * ey - s * ex;  // solve t*(c,s) = a + u*(b-a)
        if (std::abs(den) < 1e-300) continue;
        double t = (a[0] * ey - a[1] * ex) / den;
        double u = (a[0] * s - a[1] * c) / den;
        if (t > 0 && u >= -1e-12 && u <= 1 + 1e-12) best = std::max(best, t);
    }
    return best;
}

bool inside_hull(const std::vector<P2>& hull, const P2& q) {
    if (hull.size() < 3) return false;
    for (std::size_t i = 0; i < hull.size(); ++i)
        if (cross2(hull[i], hull[(i + 1) % hull.size()], q) < -1e-12) return false;
    return true;
}

}  // namespace

Vec3 pair_direction(const Vec3& p, const Vec3& laser, const Vec3& sensor, double* magnitude) {
    Vec3 b = normalize(laser - p) + normalize(sensor - p);
    double m = length(b);
    if (magnitude) *magnitude = m;
    return m > 0 ? -b / m : Vec3(0, 0, 1);
}

ConeAnalysis analytic_cone(const Vec3& p, const Layout& layout, std::size_t n_azimuth) {
    validate_layout(layout, "layout");
    validate_point(p, "point");
    if (n_azimuth == 0) throw InputError("azimuths", "need at least one azimuth");
    ConeAnalysis c;
    c.p = p;
    c.pairs = layout.pairs();
    std::vector<Vec3> dirs;
    dirs.reserve(c.pairs);
    c.m_min = 1e300;
    c.m_max = 0;
    Vec3 mean;
    layout.for_each_pair([&](const Vec3& l, const Vec3& s) {
        double m;
        Vec3 d = pair_direction(p, l, s, &m);
        dirs.push_back(d);
        mean += d;
        c.m_min = std::min(c.m_min, m);
        c.m_max = std::max(c.m_max, m);
    });
    c.axis = normalize(mean);
    double min_cos = 1;
    for (auto& d : dirs) min_cos = std::min(min_cos, dot(d, c.axis));
    if (min_cos <= 1e-6) c.axis = Vec3(0, 0, 1);  // every direction has z > 0: the normal always works
    c.tilt_deg = std::acos(std::clamp(c.axis.z, -1.0, 1.0)) * 180 / kPi;
    Vec3 ref(1, 0, 0);
    if (std::abs(dot(ref, c.axis)) > 0.9) ref = Vec3(0, 1, 0);
    c.e1 = normalize(ref - c.axis * dot(ref, c.axis));
    c.e2 = cross(c.axis, c.e1);
    std::vector<P2> proj;
    proj.reserve(dirs.size() + 1);
    for (auto& d : dirs) {
        double h = dot(d, c.axis);
        proj.push_back({dot(d, c.e1) / h, dot(d, c.e2) / h});
    }
    c.hull = convex_hull(proj);
    for (std::size_t i = 0; i < n_azimuth; ++i) {
        double az = 360.0 * i / n_azimuth;
        c.azimuth_deg.push_back(az);
        c.half_angle_deg.push_back(c.half_angle_at(az));
    }
    return c;
}

double ConeAnalysis::half_angle_at(double az_deg) const {
    double a = az_deg * kPi / 180;
    return std::atan(radial(hull, std::cos(a), std::sin(a))) * 180 / kPi;
}

double ConeAnalysis::direction_margin_deg(const Vec3& d0) const {
    Vec3 d = normalize(d0);
    if (dot(d, axis) < 0) d = -d;
    double h = dot(d, axis);
    double x = dot(d, e1), y = dot(d, e2);
    double theta = std::atan2(std::sqrt(x * x + y * y), h) * 180 / kPi;
    double az = std::atan2(y, x) * 180 / kPi;
    return half_angle_at(az) - theta;
}

bool ConeAnalysis::contains_direction(const Vec3& d0) const {
    Vec3 d = normalize(d0);
    if (dot(d, axis) < 0) d = -d;
    double h = dot(d, axis);
    if (h <= 1e-12) return false;
    return inside_hull(hull, {dot(d, e1) / h, dot(d, e2) / h});
}

bool ConeAnalysis::samples_frequency(const Vec3& f, double nu_lo, double nu_hi) const {
    double r = length(f);
    if (r == 0) return true;
    if (r < nu_lo * m_min || r > nu_hi * m_max) return false;
    return contains_direction(f);
}

}  // namespace nlos::analysis

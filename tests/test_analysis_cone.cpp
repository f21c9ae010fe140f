// The local Fourier cone: analytic half-angles against the aperture geometry, and the numerical
// MTF (FFT of the local normal-operator kernel) against the analytic cone.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>

#include "analysis/cone.h"
#include "analysis/mtf.h"
#include "core/error.h"
#include "core/units.h"

using namespace nlos;
using namespace nlos::analysis;

namespace {

constexpr double kDeg = 180.0 / kPi;

// Points spanning [-w/2, w/2] edge to edge (n >= 2), so the aperture's hull is exactly w x w.
std::vector<Vec3> edge_grid(double w, int n) {
    std::vector<Vec3> v;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) v.emplace_back(-0.5 * w + w * i / (n - 1), -0.5 * w + w * j / (n - 1), 0);
    return v;
}

}  // namespace

TEST_CASE("analytic confocal cone on axis: atan(w/z) along edges and diagonals", "[cone]") {
    Layout l;
    l.sensors = edge_grid(1.0, 11);
    l.lasers = l.sensors;
    l.paired = true;
    ConeAnalysis c = analytic_cone({0, 0, 1}, l, 8);
    // Exact geometry: the hull of the projected directions is the aperture itself (tan = x/z),
    // so the boundary is atan(0.5) = 26.565 deg along an edge and atan(0.5*sqrt 2) = 35.264 deg
    // along a diagonal, up to round-off.
    CHECK(c.tilt_deg == Approx(0).margin(1e-9));
    CHECK(c.half_angle_at(0) == Approx(std::atan(0.5) * kDeg).margin(1e-9));
    CHECK(c.half_angle_at(90) == Approx(26.565).margin(1e-3));
    CHECK(c.half_angle_at(45) == Approx(std::atan(0.5 * std::sqrt(2.0)) * kDeg).margin(1e-9));
    CHECK(c.half_angle_at(45) == Approx(35.264).margin(1e-3));
    CHECK(c.m_min == Approx(2.0));
    CHECK(c.m_max == Approx(2.0));
    // Closer to the wall the cone widens: z = 0.5 gives atan(1) = 45 deg along the edge.
    ConeAnalysis c2 = analytic_cone({0, 0, 0.5}, l, 8);
    CHECK(c2.half_angle_at(0) == Approx(45.0).margin(1e-9));
}

TEST_CASE("analytic cone with one laser at the wall's centre is the half-angle cone", "[cone]") {
    Layout l;
    l.sensors = edge_grid(1.0, 11);
    l.lasers = {Vec3(0, 0, 0)};
    ConeAnalysis c = analytic_cone({0, 0, 1}, l, 8);
    // u_l + u_s bisects the unit vectors to the laser (straight down) and the sensor: exactly half
    // the sensor's angle from the normal.
    CHECK(c.half_angle_at(0) == Approx(0.5 * std::atan(0.5) * kDeg).margin(1e-9));
    CHECK(c.half_angle_at(45) == Approx(0.5 * std::atan(0.5 * std::sqrt(2.0)) * kDeg).margin(1e-9));
    CHECK(c.m_min < 2.0);
}

TEST_CASE("offset points tilt the cone; the normal criterion follows the cone", "[cone]") {
    Layout l = confocal_layout(1.0, 1.0, 16, 16);
    ConeAnalysis c = analytic_cone({0.8, 0, 1}, l, 36);
    CHECK(c.tilt_deg > 10);  // the mean direction points back toward the aperture
    CHECK(c.axis.x > 0);     // outward normals of the tangent planes lean away from the aperture
    // A patch facing the wall at the centre is visible, one tilted 60 deg is not.
    ConeAnalysis c0 = analytic_cone({0, 0, 1}, l, 36);
    CHECK(c0.contains_direction({0, 0, 1}));
    CHECK(c0.contains_direction({0, 0, -1}));
    CHECK_FALSE(c0.contains_direction({std::sin(1.0), 0, std::cos(1.0)}));
    CHECK(c0.direction_margin_deg({0, 0, 1}) > 20);
    CHECK(c0.direction_margin_deg({std::sin(1.0), 0, std::cos(1.0)}) < 0);
}

TEST_CASE("bad layouts and points are input errors", "[cone]") {
    Layout empty;
    CHECK_THROWS_AS(analytic_cone({0, 0, 1}, empty, 8), InputError);
    Layout l = confocal_layout(1, 1, 4, 4);
    CHECK_THROWS_AS(analytic_cone({0, 0, 0}, l, 8), InputError);
    CHECK_THROWS_AS(analytic_cone({0, 0, -1}, l, 8), InputError);
    MtfOptions o;
    o.window = 2.5;  // reaches the wall from z = 1
    CHECK_THROWS_AS(numerical_mtf({0, 0, 1}, l, o), InputError);
    o.window = 0.25;
    o.model = MtfModel::Spherical;
    CHECK_THROWS_AS(numerical_mtf({0, 0, 1}, laser_points_layout({Vec3()}, 1, 1, 4, 4), o), InputError);
    o.model = MtfModel::Planar;
    o.nu_c = 1000;  // beyond the voxel Nyquist frequency
    CHECK_THROWS_AS(numerical_mtf({0, 0, 1}, l, o), InputError);
}

TEST_CASE("numerical MTF support matches the analytic cone within the FFT bin", "[cone][mtf]") {
    Layout conf = confocal_layout(1.0, 1.0, 24, 24);
    Layout ncon = laser_points_layout({Vec3(0, 0, 0)}, 1.0, 1.0, 24, 24);
    struct Case {
        const char* name;
        Layout* l;
        MtfModel model;
        bool falloff;
        Vec3 p;
    };
    std::vector<Case> cases = {
        {"planar", &conf, MtfModel::Planar, false, {0, 0, 1}},
        {"spherical", &conf, MtfModel::Spherical, false, {0, 0, 1}},
        {"spherical+1/r2", &conf, MtfModel::Spherical, true, {0, 0, 1}},
        {"spherical offset", &conf, MtfModel::Spherical, false, {0.3, 0, 0.8}},
        {"elliptical", &ncon, MtfModel::Elliptical, false, {0, 0, 1}},
    };
    for (auto& cs : cases) {
        MtfOptions o;
        o.model = cs.model;
        o.falloff = cs.falloff;
        o.window = 0.25;
        o.n = 48;
        o.nu_c = 35;
        ConeAnalysis cone = analytic_cone(cs.p, *cs.l, 8);
        Mtf3 m = numerical_mtf(cs.p, *cs.l, o);
        double f_lo = o.nu_c * cone.m_min * 0.9, f_hi = o.nu_c * cone.m_max * 1.1;
        std::vector<double> az = {0, 45, 90, 180, 270};
        auto meas = measured_half_angles(m, cone, az, f_lo, f_hi, 0.5);
        // Bound: one FFT bin (1/window) seen from the band's inner radius (the Hann taper's
        // spectrum is at half its peak one bin off a line, and the boundary is read at half the
        // azimuth's maximum), plus the 0.25 deg scan step; the exact models add the shells'
        // curvature over the tapered window, about (window/4)/z radians of spread in normal.
        double bound = mtf_angular_resolution_deg(m, f_lo) + 0.25;
        if (cs.model != MtfModel::Planar) bound += (o.window / 4) / cs.p.z * kDeg;
        for (std::size_t i = 0; i < az.size(); ++i) {
            double an = cone.half_angle_at(az[i]);
            std::printf("%-18s az %5.1f  analytic %6.2f  numerical %6.2f  bound %.2f\n", cs.name, az[i], an, meas[i],
                        bound);
            CHECK(std::abs(meas[i] - an) <= bound);
            // The bound discriminates: the single-laser cone is not mistaken for the confocal one.
            if (cs.model == MtfModel::Elliptical)
                CHECK(std::abs(meas[i] - analytic_cone(cs.p, conf, 8).half_angle_at(az[i])) > bound);
        }
    }
}

// The analytic local Fourier cone (the thesis, Sec. 5.4, Fig. 5.5): near a point p the measurement
// ellipsoid of a (laser l, sensor s) pair is a plane with normal b = u_l + u_s (unit vectors from p
// to l and s), so the temporal (path) frequency nu samples the spatial frequency f = nu * b
// (cycles per metre; confocal: f = 2 nu u). The union over the layout and the signal band is the
// sampled cone; everything outside it is the missing cone.
#pragma once
#include <array>
#include <cstddef>
#include <vector>

#include "analysis/layout.h"
#include "core/vec.h"

namespace nlos::analysis {

struct ConeAnalysis {
    Vec3 p;
    Vec3 axis;                    // unit: the normalised mean sampled direction, pointing into the scene (+z side)
    Vec3 e1, e2;                  // azimuth frame about the axis: e1 along the wall's x as far as possible
    double tilt_deg = 0;          // angle between the axis and the wall normal
    double m_min = 0, m_max = 0;  // range of |u_l + u_s| (2 for confocal)
    std::size_t pairs = 0;
    // Convex hull of the sampled directions in the gnomonic projection about the axis
    // (tan of the angle from the axis, resolved along e1, e2), counter-clockwise.
    std::vector<std::array<double, 2>> hull;
    std::vector<double> azimuth_deg, half_angle_deg;  // boundary angle from the axis per azimuth

    // Angle (deg) from the axis to the cone's boundary along azimuth `azimuth_deg` (about e1, e2).
    double half_angle_at(double azimuth_deg) const;
    // True when direction d or -d lies inside the sampled cone.
    bool contains_direction(const Vec3& d) const;
    // Signed angular margin (deg) of direction +-d inside the cone: positive inside, negative
    // outside (distance to the boundary along d's azimuth).
    double direction_margin_deg(const Vec3& d) const;
    // True when the spatial frequency f (cycles/m) is sampled by path frequencies in [nu_lo, nu_hi].
    bool samples_frequency(const Vec3& f, double nu_lo, double nu_hi) const;
};

// Throws InputError for an empty layout or p on or behind the wall. n_azimuth boundary samples.
ConeAnalysis analytic_cone(const Vec3& p, const Layout& layout, std::size_t n_azimuth = 72);

// Unit normal direction (pointing away from the wall) sampled by one pair at p, and |u_l + u_s|.
Vec3 pair_direction(const Vec3& p, const Vec3& laser, const Vec3& sensor, double* magnitude = nullptr);

}  // namespace nlos::analysis

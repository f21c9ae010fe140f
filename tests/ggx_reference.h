// The GGX microfacet BRDF written out independently of render/bsdf.cpp, for the quadratures of
// tests/test_render_patch.cpp and tests/test_render_third_bounce.cpp (Walter et al. 2007):
// D = a^2 / (pi ((n.h)^2 (a^2 - 1) + 1)^2), Smith G1 = 2 (n.v) / ((n.v) + sqrt(a^2 + (1 - a^2)(n.v)^2)),
// F = F0 + (1 - F0)(1 - l.h)^5; a = roughness^2.
#pragma once
#include <cmath>

#include "core/units.h"
#include "core/vec.h"

namespace nlos::test {

inline double ggx_reference(double a, double F0, const Vec3& n, const Vec3& l, const Vec3& v) {
    double nl = dot(n, l), nv = dot(n, v);
    if (nl <= 0 || nv <= 0) return 0.0;
    Vec3 h = normalize(l + v);
    double nh = dot(n, h), lh = dot(l, h);
    double D = a * a / (kPi * std::pow(nh * nh * (a * a - 1) + 1, 2));
    auto G1 = [&](double c) { return 2 * c / (c + std::sqrt(a * a + (1 - a * a) * c * c)); };
    double F = F0 + (1 - F0) * std::pow(1 - lh, 5);
    return F * D * G1(nl) * G1(nv) / (4 * nl * nv);
}

}  // namespace nlos::test

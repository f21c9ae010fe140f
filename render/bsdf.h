// The reflectance of render/scene.h's Material: a Lambertian lobe of weight (1 - metallic) and a
// GGX microfacet lobe (Smith shadowing, Schlick Fresnel with F0 = albedo) of weight metallic.
// All directions point away from the surface; n is the normal on the side of wi.
#pragma once
#include <algorithm>
#include <cmath>

#include "core/units.h"
#include "render/sampling.h"
#include "render/scene.h"

namespace nlos::render {

inline double ggx_d(double cos_h, double a2) {
    double c2 = cos_h * cos_h;
    double d = c2 * (a2 - 1) + 1;
    return a2 / (kPi * d * d);
}
inline double ggx_g1(double cos_v, double a2) {
    double c2 = cos_v * cos_v;
    double tan2 = std::max(0.0, 1 - c2) / c2;
    return 2.0 / (1.0 + std::sqrt(1 + a2 * tan2));
}

// f(wi, wo) (per steradian), zero below the surface.
inline double bsdf_eval(const Material& m, const Vec3& n, const Vec3& wi, const Vec3& wo) {
    double ci = dot(n, wi), co = dot(n, wo);
    if (ci <= 0 || co <= 0) return 0;
    double f = (1 - m.metallic) * m.albedo * kInvPi;
    if (m.metallic > 0) {
        Vec3 h = normalize(wi + wo);
        double a2 = m.alpha * m.alpha;
        double ih = std::max(0.0, dot(wi, h));
        double F = m.albedo + (1 - m.albedo) * std::pow(1 - ih, 5);
        f += m.metallic * F * ggx_d(dot(n, h), a2) * ggx_g1(ci, a2) * ggx_g1(co, a2) / (4 * ci * co);
    }
    return f;
}

// pdf (per steradian) of bsdf_sample's direction wo.
inline double bsdf_pdf(const Material& m, const Vec3& n, const Vec3& wi, const Vec3& wo) {
    double co = dot(n, wo);
    if (co <= 0 || dot(n, wi) <= 0) return 0;
    double p = (1 - m.metallic) * co * kInvPi;
    if (m.metallic > 0) {
        Vec3 h = normalize(wi + wo);
        double a2 = m.alpha * m.alpha;
        double ch = dot(n, h), ih = dot(wi, h);
        if (ch > 0 && ih > 0) p += m.metallic * ggx_d(ch, a2) * ch / (4 * ih);
    }
    return p;
}

// Samples wo (Lambertian cosine lobe, or the GGX normal distribution D(h) cos(h) reflected);
// returns f * cos / pdf, 0 if the sample is below the surface.
inline double bsdf_sample(const Material& m, const Vec3& n, const Vec3& wi, double u0, double u1, double u2, Vec3& wo) {
    if (u2 < m.metallic) {
        double a2 = m.alpha * m.alpha;
        double cos2 = (1 - u0) / (1 + (a2 - 1) * u0);
        double ct = std::sqrt(std::max(0.0, cos2)), st = std::sqrt(std::max(0.0, 1 - cos2));
        double phi = 2 * kPi * u1;
        Vec3 t, b;
        basis(n, t, b);
        Vec3 h = t * (st * std::cos(phi)) + b * (st * std::sin(phi)) + n * ct;
        wo = h * (2 * dot(wi, h)) - wi;
    } else {
        wo = cosine_direction(n, u0, u1);
    }
    double co = dot(n, wo);
    if (co <= 0) return 0;
    double pdf = bsdf_pdf(m, n, wi, wo);
    if (!(pdf > 0)) return 0;
    return bsdf_eval(m, n, wi, wo) * co / pdf;
}

}  // namespace nlos::render

// Feature visibility: spectral energy inside the analytic cone, the normal criterion, and the
// rotating-patch experiment on reconstructions of synthetic point-cloud captures.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>

#include "analysis/cone.h"
#include "analysis/visibility.h"
#include "core/error.h"
#include "core/units.h"
#include "core/volume.h"
#include "recon/method.h"

using namespace nlos;
using namespace nlos::analysis;

TEST_CASE("a patch facing the wall is visible, one rotated past the cone is not", "[visibility]") {
    Layout l = confocal_layout(1.0, 1.0, 16, 16);
    Feature f;
    f.p = {0, 0, 1};
    f.n = {0, 0, -1};
    f.size = 0.1;
    SpectralOptions o;
    std::vector<double> psi;
    for (double a = 0; a <= 60.01; a += 5) psi.push_back(a);
    AngleCurve c = predicted_patch_curve(f, l, o, psi);
    for (std::size_t i = 0; i < psi.size(); ++i)
        std::printf("psi %4.0f  fraction %.4f  rel %.4f\n", psi[i], c.value[i], c.relative[i]);
    std::printf("psi_half %.2f\n", c.psi_half_deg);
    ConeAnalysis cone = analytic_cone(f.p, l, 8);
    std::printf("cone half-angle along x %.2f\n", cone.half_angle_at(0));
    // Facing the wall most of the in-band energy lies along the normal, inside the cone; at 60 deg
    // the normal line is 34 deg outside the cone and only the patch's edge diffraction remains.
    CHECK(c.value[0] > 0.8);
    CHECK(c.value.back() < 0.1 * c.value[0]);
    // The energy halves when the normal line crosses the boundary (half the line's angular width
    // is then outside): psi_1/2 lies within the line's angular half-width 1/(size * f) of the cone's
    // half-angle, f the band's lowest spatial frequency.
    double f_lo = o.nu_lo * 2;
    double width_deg = std::atan(1 / (f.size * f_lo)) * 180 / 3.14159265358979;
    CHECK(std::abs(c.psi_half_deg - cone.half_angle_at(0)) < width_deg);

    SpectralVisibility v0 = spectral_visibility(f, l, o);
    CHECK(v0.normal_visible);
    Feature f60 = f;
    f60.n = rotate_normal(f.n, 60);
    SpectralVisibility v60 = spectral_visibility(f60, l, o);
    CHECK_FALSE(v60.normal_visible);
    CHECK(v60.normal_margin_deg < 0);
}

TEST_CASE("edges and gaps keep energy inside the cone where a smooth patch loses it", "[visibility]") {
    Layout l = confocal_layout(1.0, 1.0, 16, 16);
    SpectralOptions o;
    Feature patch;
    patch.p = {0, 0, 1};
    patch.n = rotate_normal({0, 0, -1}, 60);
    patch.size = 0.1;
    Feature edge = patch, gap = patch, corner = patch, curved = patch;
    edge.kind = FeatureKind::Edge;
    gap.kind = FeatureKind::Gap;
    corner.kind = FeatureKind::Corner;
    curved.kind = FeatureKind::Curved;
    curved.radius = 0.1;
    double fp = spectral_visibility(patch, l, o).fraction;
    double fe = spectral_visibility(edge, l, o).fraction;
    double fg = spectral_visibility(gap, l, o).fraction;
    double fc = spectral_visibility(corner, l, o).fraction;
    double fcu = spectral_visibility(curved, l, o).fraction;
    std::printf("rotated 60: patch %.4f edge %.4f gap %.4f corner %.4f curved %.4f\n", fp, fe, fg, fc, fcu);
    // Edges, gaps, corners and curvature spread energy over directions (Fig. 5.4): each keeps more
    // in-cone energy than the smooth rotated patch.
    CHECK(fe > fp);
    CHECK(fg > fp);
    CHECK(fc > fp);
    CHECK(fcu > fp);
}

TEST_CASE("bad visibility input", "[visibility]") {
    Layout l = confocal_layout(1.0, 1.0, 4, 4);
    Feature f;
    SpectralOptions o;
    f.p = {0, 0, 0.1};
    CHECK_THROWS_AS(spectral_visibility(f, l, o), InputError);  // window reaches the wall
    f.p = {0, 0, 1};
    CHECK_THROWS_AS(spectral_visibility(f, Layout{}, o), InputError);
    CHECK_THROWS_AS(feature_from_string("blob"), InputError);
}

TEST_CASE("rotating patch reconstructed: recovered energy halves near the cone's prediction", "[visibility][recon]") {
    // One filtered method keeps the test fast; fbp when registered, else the first of the list.
    std::vector<std::string> candidates = {"fbp", "bp", "lct", "rsd"};
    std::vector<std::string> available;
    for (auto& c : candidates)
        for (auto& m : nlos::recon::methods())
            if (m.name == c && available.empty()) available.push_back(c);
    if (available.empty()) WARN("no reconstruction method registered: only the prediction is checked");
    Feature f;
    f.p = {0, 0, 0.8};
    f.n = {0, 0, -1};
    f.size = 0.2;
    std::vector<double> psi = {0, 10, 20, 30, 40, 50};
    Layout l = confocal_layout(1.0, 1.0, 48, 48);
    SpectralOptions so;
    so.window = 0.4;
    so.nu_lo = 5;
    so.nu_hi = 12.5;
    AngleCurve pred = predicted_patch_curve(f, l, so, psi);
    std::printf("predicted:");
    for (std::size_t i = 0; i < psi.size(); ++i) std::printf(" %g:%.3f", psi[i], pred.relative[i]);
    std::printf("  psi_half %.1f\n", pred.psi_half_deg);
    ConeAnalysis cone = analytic_cone(f.p, l, 8);
    // Over the patch's extent (x = +-0.1 m at z = 0.8 m) the cone's half-angle along x varies from
    // atan(0.39/0.8) = 26 deg to atan(0.59/0.8) = 36 deg: +-5 deg is the model's own spread.
    const double tol = 5.0;
    CHECK(std::abs(pred.psi_half_deg - cone.half_angle_at(0)) < tol);
    for (auto& name : available) {
        ReconVisibilityOptions o;
        o.method = name;
        o.wall_n = 48;
        o.aperture = 1.0;
        o.voxel = 0.01;
        o.box = 0.15;
        o.delta_t = 0.005;
        o.pulse_fwhm = 0.02;
        o.f_lo = 10;
        o.f_hi = 25;
        AngleCurve c = recon_patch_curve(f, o, psi);
        std::printf("%s:", name.c_str());
        for (std::size_t i = 0; i < psi.size(); ++i)
            std::printf(" %g:%.3f(%.3f)", psi[i], c.relative[i], c.total[i] / c.total[0]);
        std::printf("  psi_half %.1f\n", c.psi_half_deg);
        CHECK(c.psi_half_deg > 0);
        CHECK(std::abs(c.psi_half_deg - pred.psi_half_deg) < tol);
        CHECK(c.relative.back() < 0.2);  // 50 deg: the normal is 18 deg outside the cone
    }
}

TEST_CASE("three patches (Fig. 5.1, 5.8): parallel patches, only the one whose normal meets the aperture is seen",
          "[visibility]") {
    // scenes/generators.h three_patches defaults: 0.3 m patches yawed 30 deg at (+-0.35, 0, 0.7),
    // front normal (-sin 30, 0, -cos 30), 1 m aperture.
    Layout l = confocal_layout(1.0, 1.0, 32, 32);
    SpectralOptions o;
    Feature a, c;
    a.p = {0.35, 0, 0.7};
    c.p = {-0.35, 0, 0.7};
    a.n = c.n = Vec3(-0.5, 0, -std::sqrt(0.75));
    a.size = c.size = 0.2;  // the local window holds 0.2 m of each patch
    SpectralVisibility va = spectral_visibility(a, l, o), vc = spectral_visibility(c, l, o);
    std::printf("three patches: a %.3f (margin %.1f deg), c %.3f (margin %.1f deg)\n", va.fraction,
                va.normal_margin_deg, vc.fraction, vc.normal_margin_deg);
    CHECK(va.normal_visible);
    CHECK_FALSE(vc.normal_visible);
    CHECK(va.fraction > 0.8);
    CHECK(vc.fraction < 0.1);
}

TEST_CASE("box energies are on one scale: Parseval for a field wholly inside the band", "[visibility]") {
    // cos(2 pi k0 ix / n) along x, constant along y and z, under the Hann taper: hann(i, n) = 1/2 -
    // 1/2 cos(2 pi (i + 1/2) / n) has DFT bins 0 and +-1 only, so the tapered field's spectrum lies
    // on kx = +-k0 + {-1, 0, 1}, ky, kz in {-1, 0, 1}: radii 7 to sqrt(83) bins for k0 = 8, wholly
    // inside [5, 11] bins and wholly outside [12, 15]. Parseval: the band's energy equals the tapered
    // box's sum of squares (total), to the float FFT's rounding (~ eps log2 N ~ 1e-6 relative).
    const std::size_t n = 32, k0 = 8;
    const double d = 0.01, df = 1 / (n * d);
    Volume v;
    v.x = linspace(-0.155, 0.155, n);
    v.y = v.x;
    v.z = linspace(0.645, 0.955, n);
    v.allocate();
    for (std::size_t ix = 0; ix < n; ++ix)
        for (std::size_t iy = 0; iy < n; ++iy)
            for (std::size_t iz = 0; iz < n; ++iz) v.at(ix, iy, iz) = float(std::cos(2 * kPi * k0 * ix / double(n)));
    const Vec3 centre(0, 0, 0.8);
    double total = 0, plain = 0;
    double e = box_band_energy(v, centre, 1.0, 5 * df, 11 * df, total, &plain);
    std::printf("in band: energy %.9g, total %.9g, untapered %.9g\n", e, total, plain);
    CHECK(e == Approx(total).epsilon(1e-5));
    CHECK(plain == Approx(0.5 * n * n * n).epsilon(1e-6));  // sum of cos^2 over whole periods: N / 2
    // The tapered sum of squares: (sum hann^2)^3 / 2 ... = (3n/8)^2 (3n/16) for the cos axis.
    CHECK(total == Approx(std::pow(3.0 * n / 8, 2) * (3.0 * n / 16)).epsilon(1e-5));
    double e_out = box_band_energy(v, centre, 1.0, 12 * df, 15 * df, total);
    CHECK(e_out < 1e-9 * total);
    // Energies scale as the square of the field; E(psi) / E(0) ratios do not depend on the scale.
    for (auto& x : v.data) x *= 2;
    double total2 = 0;
    CHECK(box_band_energy(v, centre, 1.0, 5 * df, 11 * df, total2) == Approx(4 * e).epsilon(1e-5));
    CHECK(total2 == Approx(4 * total).epsilon(1e-6));
}

TEST_CASE("a plate's spectrum slice lies along its normal, and the cone mask is the cone's", "[analysis][visibility]") {
    // A thin square plate's spectrum is a line through the origin along its normal (its transform
    // across the plate is flat over the voxel's band, along it a sinc of width 1 / size). Rotated
    // about y by psi, the principal axis of |F|^2 in the k_y = 0 plane (the eigenvector of
    // sum |F|^2 k k^T over the band's shell) turns with the normal. Tolerance: one angular sample
    // of the slice at the shell's inner radius, atan(df / f_lo).
    Layout l = confocal_layout(1.0, 1.0, 32, 32);
    SpectralOptions o;
    for (double psi : {0.0, 20.0, 40.0}) {
        Feature f;
        f.kind = FeatureKind::Patch;
        f.p = {0, 0, 1};
        f.n = rotate_normal(Vec3(0, 0, -1), psi);
        f.size = 0.1;
        SpectrumSlice s;
        SpectralVisibility v = spectral_visibility(f, l, o, &s);
        REQUIRE(s.n == o.n);
        REQUIRE(s.power.size() == s.n * s.n);
        double sxx = 0, szz = 0, sxz = 0;
        std::size_t inside = 0, agree = 0;
        for (std::size_t iz = 0; iz < s.n; ++iz)
            for (std::size_t ix = 0; ix < s.n; ++ix) {
                const double kx = (double(ix) - double(s.n / 2)) * s.df, kz = (double(iz) - double(s.n / 2)) * s.df;
                const double r = std::hypot(kx, kz);
                if (r < v.band_f_lo || r > v.band_f_hi) continue;
                const double p = s.power[iz * s.n + ix];
                sxx += p * kx * kx;
                szz += p * kz * kz;
                sxz += p * kx * kz;
                // The mask is the cone's direction test (analysis/cone.h) at this sample.
                ++inside;
                ConeAnalysis c = analytic_cone(f.p, l, 8);
                agree += (s.cone[iz * s.n + ix] == 1) == c.contains_direction(Vec3(kx, 0, kz));
            }
        CHECK(agree == inside);
        // Principal axis angle from the z axis, folded to [0, 90].
        const double axis = 0.5 * std::atan2(2 * sxz, szz - sxx) * 180 / 3.14159265358979323846;
        const double tol = std::atan(s.df / v.band_f_lo) * 180 / 3.14159265358979323846;
        CAPTURE(psi, axis, tol);
        CHECK(std::abs(std::abs(axis) - psi) < tol);
    }
}

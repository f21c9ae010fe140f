// Wigner distributions: the marginal, Eq. (4.8) and (4.9) against the WDF of directly propagated
// fields, and RSD vs Fresnel in and out of the paraxial regime.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>

#include "analysis/wdf.h"
#include "core/error.h"

using namespace nlos::analysis;

namespace {
Field1 gaussian(const Grid1& g, double x0, double sigma, double mu0 = 0) {
    Field1 f(g.n);
    for (std::size_t i = 0; i < g.n; ++i) {
        double u = (g.x(i) - x0) / sigma;
        f[i] = std::polar(std::exp(-0.5 * u * u), 2 * 3.14159265358979 * mu0 * g.x(i));
    }
    return f;
}
}  // namespace

TEST_CASE("the WDF's frequency marginal is |f(x)|^2", "[wdf]") {
    Grid1 g = centred_grid(128, 0.0025);
    Field1 f = gaussian(g, 0.02, 0.03, 30);
    Wdf w = wigner(f, g);
    double worst = 0;
    for (std::size_t i = 0; i < g.n; ++i) {
        double s = 0;
        for (std::size_t m = 0; m < w.nmu; ++m) s += w.w[i * w.nmu + m] * w.dmu;
        worst = std::max(worst, std::abs(s - std::norm(f[i])));
    }
    CHECK(worst < 1e-5);  // float FFT round-off on values <= 1
}

TEST_CASE("Eq. 4.9 (shear) and Eq. 4.8 (x-convolution) reproduce the WDF of propagated fields", "[wdf]") {
    double lambda = 0.01;
    Grid1 g = centred_grid(256, 0.0025);  // 0.64 m, a quarter wavelength
    Field1 f = gaussian(g, 0.0, 0.02);
    double z = 0.3;
    Wdf wf = wigner(propagate_fresnel(f, g, z, lambda), g);
    Wdf ws = fresnel_shear(wigner(f, g), z, lambda);
    double dfre = wdf_difference(wf, ws);
    Wdf wr = wigner(propagate_rsd(f, g, z, lambda), g);
    Wdf wc = rsd_wdf_convolution(wigner(f, g), z, lambda);
    double drsd = wdf_difference(wr, wc);
    std::printf("shear vs direct Fresnel %.4f, x-convolution vs direct RSD %.4f\n", dfre, drsd);
    CHECK(dfre < 0.05);
    CHECK(drsd < 0.1);
}

TEST_CASE("RSD and Fresnel WDFs agree paraxially and differ away from it", "[wdf]") {
    double lambda = 0.01;
    Grid1 g = centred_grid(256, 0.0025);
    // Paraxial: a wide beam (sigma 5 cm, divergence lambda / (2 pi sigma) = 0.03 rad) at 1 m:
    // Fresnel's phase error k x^4 / (8 z^3) over x ~ 0.1 m is 0.008 rad.
    Field1 wide = gaussian(g, 0, 0.05);
    double dpar = wdf_difference(wigner(propagate_rsd(wide, g, 1.0, lambda), g),
                                 wigner(propagate_fresnel(wide, g, 1.0, lambda), g));
    // Non-paraxial: a 5 mm source (divergence 0.3 rad) at 0.15 m: over x ~ 0.1 m the error is
    // k x^4 / (8 z^3) ~ 2.3 rad.
    Field1 narrow = gaussian(g, 0, 0.005);
    double dnon = wdf_difference(wigner(propagate_rsd(narrow, g, 0.15, lambda), g),
                                 wigner(propagate_fresnel(narrow, g, 0.15, lambda), g));
    std::printf("RSD vs Fresnel: paraxial %.4f, non-paraxial %.4f\n", dpar, dnon);
    // Paraxially the two agree to the WDF's round-off scale; out of it the normalised WDFs differ
    // by a large fraction of their norm (the phase error is radians, not a perturbation).
    CHECK(dpar < 0.01);
    CHECK(dnon > 0.2);
}

TEST_CASE("confocal and point illumination of an object (Fig. 4.4)", "[wdf]") {
    double lambda = 0.01;
    Grid1 g = centred_grid(256, 0.0025);
    Field1 obj(g.n);
    for (std::size_t i = 0; i < g.n; ++i) obj[i] = (std::abs(g.x(i)) < 0.05 && std::abs(g.x(i)) > 0.02) ? 1.0 : 0.0;
    for (double z : {0.2, 0.5}) {
        IlluminationWdfs c = illumination_wdfs(obj, g, z, lambda, true, 0.25, 0);
        IlluminationWdfs p = illumination_wdfs(obj, g, z, lambda, false, 0.25, 0);
        std::printf("z %.1f  RSD-Fresnel difference: confocal %.4f  point %.4f\n", z, c.difference, p.difference);
        // The thesis (Sec. 4.2, Fig. 4.4): Fresnel is the better approximation for confocal data.
        CHECK(c.difference < p.difference);
    }
    CHECK_THROWS_AS(illumination_wdfs(obj, g, 0, lambda, true, 0.25, 0), nlos::InputError);
    CHECK_THROWS_AS(wigner(obj, centred_grid(64, 0.0025)), nlos::InputError);
}

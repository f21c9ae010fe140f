// Resolution: the RSD PSF (Eq. 4.16) and the confocal backprojection PSF against the closed forms,
// the PSF's spectral support, and the Fresnel focusing error (Eq. 4.20).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>

#include "analysis/psf.h"
#include "core/error.h"

using namespace nlos::analysis;

TEST_CASE("RSD PSF width follows lambda / (2 sin theta)", "[psf]") {
    Aperture a{1.0, 1.0, 0.01};  // 2 m x 2 m, 1 cm sampling
    double lambda = 0.04;
    for (double z : {0.5, 1.0, 2.0}) {
        double t[3] = {0, 0, z};
        PsfProfile p = rsd_psf_profile(a, lambda, Illumination::OneWay, t, 0.15, 151);
        double cf = phasor_resolution(lambda, 1.0, z);
        std::printf("z %.1f  first zero %.4f  fwhm %.4f  closed form %.4f  ratio %.3f\n", z, p.first_zero, p.fwhm, cf,
                    p.first_zero / cf);
        CHECK(std::abs(p.first_zero / cf - 1) < 0.15);
    }
    double t[3] = {0, 0, 1.0};
    PsfProfile pc = rsd_psf_profile(a, 0.08, Illumination::Confocal, t, 0.15, 151);
    double cfc = phasor_resolution(0.08, 1.0, 1.0, Illumination::Confocal);
    std::printf("confocal: first zero %.4f closed form %.4f\n", pc.first_zero, cfc);
    CHECK(std::abs(pc.first_zero / cfc - 1) < 0.15);
}

TEST_CASE("RSD PSF spectral support and lateral offsets", "[psf]") {
    Aperture a{1.0, 1.0, 0.02};  // the coarsest sampling lambda = 4 cm allows (2 samples per wavelength)
    double lambda = 0.04;
    for (double xt : {0.0, 0.6}) {
        double t[3] = {xt, 0, 1.0};
        PsfImage img = rsd_psf_image(a, lambda, Illumination::OneWay, t, 32, 0.01, 0.1);
        double lo, hi;
        rsd_spectrum_bounds(lambda, 1.0, xt, 1.0, Illumination::OneWay, lo, hi);
        double df = 1 / (32 * 0.01);
        std::printf("xt %.1f  support [%.2f, %.2f]  expected [%.2f, %.2f]  bin %.2f\n", xt, img.f_lo, img.f_hi, lo, hi,
                    df);
        // The field's local frequency is the direction cosine to each wall sample over lambda; its
        // spectrum ends at the aperture's edges, read to within 2 FFT bins (the 10% threshold on a
        // sinc-like edge).
        CHECK(std::abs(img.f_hi - hi) <= 2 * df);
        CHECK(std::abs(img.f_lo - lo) <= 2 * df);
    }
}

TEST_CASE("confocal backprojection PSF against the LCT closed forms", "[psf]") {
    Aperture a{0.5, 0.5, 0.01};
    double gamma = 0.02;  // 67 ps FWHM
    for (double z : {0.5, 1.0}) {
        double t[3] = {0, 0, z};
        ConfocalPsf p = confocal_bp_psf(a, gamma, t, 0.2, 401);
        double dx = confocal_lateral_resolution(gamma, 0.5, z), dz = confocal_axial_resolution(gamma);
        std::printf("z %.1f  lateral hwhm %.4f (closed %.4f)  axial fwhm %.4f (closed %.4f)\n", z, p.lateral_hwhm, dx,
                    2 * p.axial_hwhm, dz);
        // The closed forms ask for a path difference of gamma across the aperture: laterally
        // 2 dx sin(theta) at the edge, which is where the averaged pulse falls to half (HWHM);
        // axially 2 dz, the FWHM of the axial profile when cos(theta) ~ 1 (z = 1: theta <= 27 deg).
        CHECK(std::abs(p.lateral_hwhm / dx - 1) < 0.15);
        if (z >= 1.0) CHECK(std::abs(2 * p.axial_hwhm / dz - 1) < 0.15);
    }
}

TEST_CASE("Fresnel focusing error grows off axis and near the wall", "[psf]") {
    std::vector<double> depth = {0.5, 1.0, 2.0, 4.0}, offset = {0.0, 0.5, 1.0};
    FresnelErrorMap m = fresnel_error_map(1.0, 0.01, 0.04, Illumination::OneWay, depth, offset, 0.05, 11);
    for (std::size_t i = 0; i < depth.size(); ++i) {
        std::printf("z %.1f:", depth[i]);
        for (std::size_t j = 0; j < offset.size(); ++j) std::printf(" %.3f", m.error[i * offset.size() + j]);
        std::printf("\n");
    }
    // Fresnel's quadratic phase departs from the sphere by ~k x^4 / (8 z^3): the error falls with
    // depth on axis, and off axis it is larger than on axis beyond the near field.
    for (std::size_t i = 1; i < depth.size(); ++i) CHECK(m.error[i * 3] < m.error[(i - 1) * 3]);
    CHECK(m.error[3 * 3] < 0.1);
    CHECK(m.error[0] > 0.5);
    for (std::size_t i = 1; i < depth.size(); ++i) CHECK(m.error[i * 3 + 2] > m.error[i * 3]);
}

TEST_CASE("bad PSF input", "[psf]") {
    Aperture a{1.0, 1.0, 0.03};
    double t[3] = {0, 0, 1};
    CHECK_THROWS_AS(rsd_psf_profile(a, 0.04, Illumination::OneWay, t, 0.1, 51), nlos::InputError);  // aliased
    double t0[3] = {0, 0, 0};
    a.spacing = 0.01;
    CHECK_THROWS_AS(rsd_psf_profile(a, 0.04, Illumination::OneWay, t0, 0.1, 51), nlos::InputError);
}

// Resolution and diffraction (the thesis, Sec. 4.2): the RSD point-spread function of a finite
// aperture T(x, y) (Eq. 4.16, Fig. 4.3), its spatial-frequency support, the Fresnel focusing error
// (Eq. 4.20, Fig. 4.5), the time-domain confocal backprojection PSF, and the closed forms.
// Apertures are w_x x w_y half-widths centred on the wall, sampled every `spacing` metres.
#pragma once
#include <array>
#include <complex>
#include <cstddef>
#include <vector>

namespace nlos::analysis {

struct Aperture {
    double half_x = 1, half_y = 1;  // T = 1 for |x| <= half_x, |y| <= half_y
    double spacing = 0.01;          // wall sampling (metres)
};

// Wave number doubling for confocal data: the round trip is a one-way trip at half speed
// (the thesis, footnote to Eq. 4.18), so the phasor field's phase runs as 2k r.
enum class Illumination { OneWay, Confocal };

// Complex field U(x) = sum_w T(w) h(w - t) h*(w - x), h(r) = exp(j k r) / r, k = 2 pi / lambda
// (2k for confocal), at the points `at` (x, y, z), for a point target t. |U|^2 is Eq. (4.16).
std::vector<std::complex<double>> rsd_focus(const Aperture& a, double lambda, Illumination il, const double t[3],
                                            const std::vector<std::array<double, 3>>& at);

struct PsfProfile {
    std::vector<double> offset, intensity;  // along x through the target, intensity normalised to its peak
    double fwhm = 0;                        // full width at half maximum (metres)
    double first_zero = 0;                  // mean distance from the peak to the first minimum on either side
};
// |U|^2 along x at the target's depth, n points over [-half_range, half_range] around x_t.
PsfProfile rsd_psf_profile(const Aperture& a, double lambda, Illumination il, const double t[3], double half_range,
                           std::size_t n);

// |U|^2 on an n x n lateral grid of step `step` centred on the target (index ix * n + iy), and the
// extent of its field's 2D spectrum along fx (cycles/m, where |F| >= threshold * max on fy = 0).
struct PsfImage {
    std::size_t n = 0;
    double step = 0;
    std::vector<float> intensity;
    std::vector<float> spectrum;  // |F| of the complex field, fft-shifted, same n x n
    double f_lo = 0, f_hi = 0;    // spectral support along fx
};
PsfImage rsd_psf_image(const Aperture& a, double lambda, Illumination il, const double t[3], std::size_t n, double step,
                       double threshold = 0.1);

// Closed forms. Phasor field: lambda / (2 sin theta), sin theta = w / sqrt(w^2 + z^2) (confocal:
// half of it). Confocal time-resolved (LCT): dx = gamma sqrt(w^2 + z^2) / (2 w), dz = gamma / 2,
// gamma the temporal FWHM in metres of path.
double phasor_resolution(double lambda, double w, double z, Illumination il = Illumination::OneWay);
double confocal_lateral_resolution(double gamma, double w, double z);
double confocal_axial_resolution(double gamma);
// The field's expected spectral extent along +x for a target at x_t: sin(angle to the aperture's
// edge at +w) / lambda (x2 for confocal); f_lo likewise toward -w (negative).
void rsd_spectrum_bounds(double lambda, double w, double xt, double z, Illumination il, double& f_lo, double& f_hi);

// Unfiltered time-domain confocal backprojection of a point at t with a Gaussian pulse of FWHM
// gamma (path metres): B(x) = sum_w exp(-(2|x-w| - 2|t-w|)^2 / (2 sigma^2)). Lateral and axial
// half widths at half maximum through t.
struct ConfocalPsf {
    double lateral_hwhm = 0, axial_hwhm = 0;
    std::vector<double> lateral_offset, lateral, axial_offset, axial;
};
ConfocalPsf confocal_bp_psf(const Aperture& a, double gamma, const double t[3], double half_range, std::size_t n);

// Fresnel focusing error (Eq. 4.20) on a 1D aperture (the x axis of the wall, y = 0): for each
// target depth z_t and lateral offset x_t, ||U_RSD - U_Fre|| / ||U_RSD|| over +-window around x_t,
// U_Fre using h_Fre(x, z) = exp(j k (z + x^2 / 2z)) / z in place of h*.
struct FresnelErrorMap {
    std::vector<double> depth, offset;
    std::vector<float> error;  // error[iz * offset.size() + ix]
};
FresnelErrorMap fresnel_error_map(double half_aperture, double spacing, double lambda, Illumination il,
                                  const std::vector<double>& depth, const std::vector<double>& offset, double window,
                                  std::size_t n_window);

}  // namespace nlos::analysis

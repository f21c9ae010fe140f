// Wigner distributions of 1D phasor-field wavefronts (the thesis, Sec. 4.1-4.2): the WDF (Eq. 4.2),
// propagation by RSD (an x-convolution with the kernel's WDF, Eq. 4.8) and by Fresnel (a shear,
// Eq. 4.9), and the RSD-Fresnel difference for confocal and non-confocal illumination (Fig. 4.2,
// 4.4). Fields are sampled on a uniform x grid; frequencies mu are in cycles per metre.
#pragma once
#include <complex>
#include <cstddef>
#include <vector>

namespace nlos::analysis {

using Field1 = std::vector<std::complex<double>>;

struct Grid1 {
    double x0 = 0, dx = 0;  // x_i = x0 + i dx
    std::size_t n = 0;
    double x(std::size_t i) const { return x0 + dx * double(i); }
};
// n samples centred on 0 with spacing dx. InputError for n < 8 or dx <= 0.
Grid1 centred_grid(std::size_t n, double dx);

struct Wdf {
    Grid1 grid;
    std::size_t nmu = 0;
    double dmu = 0;         // mu_m = (m - nmu/2) dmu, cycles/m; dmu = 1 / (2 nmu dx)
    std::vector<double> w;  // w[i * nmu + m] (real)
    double mu(std::size_t m) const { return (double(m) - 0.5 * double(nmu)) * dmu; }
    double max_abs() const;
};

// Discrete WDF (Eq. 4.2): W(x_i, mu) = sum_k f[i+k] f*[i-k] exp(-j 2 pi mu 2 k dx) 2 dx, lags within
// the grid. Its mu range is +-1/(4 dx): sample fields at a quarter of their shortest wavelength.
Wdf wigner(const Field1& f, const Grid1& g);

// Direct propagation by z (metres) at wavelength lambda: f_o = f_i *_x h with the RSD kernel
// exp(jk sqrt(x^2+z^2)) / sqrt(x^2+z^2) (Eq. 4.6) or the Fresnel kernel exp(jkz) exp(jk x^2/2z) / z
// (Eq. 4.7, its 1/(j lambda) dropped: WDFs are compared normalised). conj: use h* (back-propagation).
Field1 propagate_rsd(const Field1& f, const Grid1& g, double z, double lambda, bool conj = false);
Field1 propagate_fresnel(const Field1& f, const Grid1& g, double z, double lambda, bool conj = false);

// Eq. (4.9): W_o(x, mu) = W_i(x - z lambda mu, mu) (the thesis's z mu / k with mu in radians per
// metre), linear interpolation along x, zero outside. conj shears the other way.
Wdf fresnel_shear(const Wdf& wi, double z, double lambda, bool conj = false);
// Eq. (4.8): W_o(x, mu) = sum_x' W_h(x - x', mu) W_i(x', mu) dx', W_h the WDF of the RSD kernel
// sampled on the same grid.
Wdf rsd_wdf_convolution(const Wdf& wi, double z, double lambda, bool conj = false);

// ||a/max|a| - b/max|b||| / ||a/max|a|||: the normalised difference of two WDFs on one grid.
double wdf_difference(const Wdf& a, const Wdf& b);
// |a/max|a| - b/max|b|| per cell.
Wdf wdf_abs_difference(const Wdf& a, const Wdf& b);

// Fig. 4.4: an object f at depth z lit by the confocal wavefront u_con = T *_x h (T = 1 on
// |x| <= half_aperture) or the point source u = h(x - x_i) (Eq. 4.18); p_i = u f propagates back
// to the wall (Eq. 4.19) by RSD and by Fresnel. Returns the WDFs of both received fields.
struct IlluminationWdfs {
    Wdf rsd, fresnel;
    double difference = 0;  // wdf_difference(rsd, fresnel)
};
IlluminationWdfs illumination_wdfs(const Field1& object, const Grid1& g, double z, double lambda, bool confocal,
                                   double half_aperture, double x_i);

}  // namespace nlos::analysis

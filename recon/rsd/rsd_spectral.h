// The spectral RSD engine's shared pieces: the padded plane, the band-limited angular-spectrum
// transfer function that replaces the sampled kernel of Sec. 3.3, and the pruned inverse transform.
//
// Transfer function. The kernel G = exp(i k r) / r of Eq. 2.14 / 3.2 (sign: rsd_kernel.h) has the
// 2D Fourier transform (Weyl's identity)
//     G^(kappa; k, z) = 2 pi i exp(i z kz) / kz,    kz = sqrt(k^2 - |kappa|^2)   (|kappa| < k),
// and the Fresnel kernel exp(i k (z + rho^2 / 2z)) / z of Eq. 4.7 has 2 pi i exp(i z (k - |kappa|^2 /
// 2k)) / k. The direct sum of Eq. 3.5 uses the kernel only at the lateral offsets d between an output
// sample and a wall point, d in [lo, hi] per axis; the plane wave kappa of G^ is the part of G seen
// at the stationary offset d = z grad_kappa(z kz) = z kappa / kz (Fresnel: z kappa / k), so the
// band-limited transfer function keeps a term only at depths where that offset lies inside the
// window (half a sample beyond the extreme offsets, the cells of the direct sum's end samples):
//     T(kappa; k, z) = G^(kappa; k, z)  if lo <= z kappa / kz <= hi on both axes, else 0.
// This is the band limit of Matsushima & Shimobaba (2009) written per depth. Without it the
// circular convolution on the padded grid would wrap grazing components around, and the 1/kz
// singularity at |kappa| = k would be sampled; with it kz >= k z / sqrt(z^2 + |hi|^2). Evanescent
// components (|kappa| >= k) are left out: they decay within a wavelength of the wall. The samples
// kappa_q = 2 pi q / (M delta) of T take the place of delta^2 DFT(sampled kernel) in Eq. 3.6, so
//     u2 = crop(IFFT(FFT(u1) T)) / M^2,
// and no transform of the kernel is needed per (frequency, depth). Against the direct sum the
// difference is the sampled kernel's own discretisation (its DFT is not the continuous transform
// near the circle and the window's edge), which shrinks as the grid grows; it is measured in
// tests/test_recon_spectral.cpp and benchmarks/README.md.
#pragma once
#include <complex>
#include <cstddef>
#include <functional>
#include <memory>
#include <vector>

#include "core/fft.h"
#include "recon/rsd/rsd_kernel.h"

namespace nlos::recon {

// The kernel's lateral offset window, metres, per axis.
struct OffsetWindow {
    double lo_x = 0, hi_x = 0, lo_y = 0, hi_y = 0;
};

// One term of the transfer function at one pixel and wavenumber: T(z) = i amp exp(i z kz) for z in
// [z_lo, z_hi], 0 elsewhere (z_hi < z_lo: never; amp = 0: evanescent).
struct TfTerm {
    double kz = 0, amp = 0, z_lo = 1, z_hi = 0;
    bool active() const { return amp > 0 && z_hi >= z_lo; }
};
TfTerm tf_term(KernelKind kind, double kx, double ky, double k, const OffsetWindow& w);
// T itself (tests and references).
std::complex<double> tf_value(KernelKind kind, double kx, double ky, double k, double z, const OffsetWindow& w);

// Planes [j_lo, j_hi] of the uniform depths z_j = z0 + j dz (j < nz) where a term is active;
// j_hi < j_lo when none: j_lo = ceil((z_lo - z0) / dz), j_hi = floor((z_hi - z0) / dz), clamped.
struct PlaneRange {
    long lo = 0, hi = -1;
};
PlaneRange active_planes(const TfTerm& t, double z0, double dz, std::size_t nz);

// The same decisions for many terms at once (the engines' vector loops): for terms i < n of
// wavenumber k[i] at pixel (kx, ky[i]), kz[i] (0 when evanescent) and the plane interval
// [lo, lo + len] of the depths z0 + j dz, j < nz (inactive: lo = kInactivePlane, len = 0). Compiled
// in one translation unit with tf_term and active_planes, without fused multiply-adds, so a scalar
// reference decides each term exactly as the vector code does.
constexpr int kInactivePlane = 1 << 30;
void term_planes(KernelKind kind, const double* k, double kx, const double* ky, std::size_t n, const OffsetWindow& w,
                 double z0, double dz, std::size_t nz, double* kz, int* lo, int* len);

// A padded plane: the wall lattice (nx_in x ny_in samples at dx, dy) in the corner [0, nx_in) x
// [0, ny_in) of an mx x my grid (fast FFT sizes), its wavenumbers, and the kernel's offset window.
// Input sample (a, b) lies at (a dx, b dy) in the plane's coordinates.
class SpectralPlane {
public:
    SpectralPlane(std::size_t nx_in, std::size_t ny_in, double dx, double dy, std::size_t mx, std::size_t my,
                  const OffsetWindow& w, KernelKind kind);
    // Equal sampling (PlaneGeometry, rsd_kernel.h): mx >= nx_in + nx_out - 1, and the window of the
    // offsets between the output window and the wall.
    static SpectralPlane equal(const PlaneGeometry& g, KernelKind kind);
    KernelKind kind() const { return kind_; }
    std::size_t nx_in() const { return nx_in_; }
    std::size_t ny_in() const { return ny_in_; }
    double dx() const { return dx_; }
    double dy() const { return dy_; }
    std::size_t mx() const { return mx_; }
    std::size_t my() const { return my_; }
    std::size_t plane() const { return mx_ * my_; }
    const OffsetWindow& window() const { return win_; }
    // Signed wavenumber (radians per metre) of FFT index q.
    double kx(std::size_t q) const { return kx_[q]; }
    double ky(std::size_t q) const { return ky_[q]; }
    const double* ky_data() const { return ky_.data(); }
    // Signed index of FFT index q (fft_signed_index: an even size's Nyquist bin is negative).
    long sx(std::size_t q) const { return fft_signed_index(q, mx_); }
    long sy(std::size_t q) const { return fft_signed_index(q, my_); }

    // Padded spectra of `count` wavefronts (in + f * stride, nx_in * ny_in each, C order), 8 at a
    // time, TBB over batches: sink(f0, nb, planes) receives planes[b * plane() + q] = the DFT of
    // wavefront f0 + b (b < nb) on the padded grid, from any thread.
    void spectra(const cfloat* in, std::size_t count, std::size_t stride,
                 const std::function<void(std::size_t, std::size_t, const cfloat*)>& sink) const;

private:
    std::size_t nx_in_, ny_in_;
    double dx_, dy_;
    std::size_t mx_, my_;
    OffsetWindow win_;
    KernelKind kind_;
    std::vector<double> kx_, ky_;
    FftPlan fwd_;
};

// The inverse transform of a spectral plane X (FFT order, unnormalised) onto depth plane j's
// output samples, divided by mx * my: out[i * ny + j] is the propagated field at output sample
// (i, j). Rows |qx| > row_half of X must be zero (callers that know it save their transforms;
// row_half >= mx / 2: all rows); the kept rows may be overwritten, the others are not touched.
class PlaneOutput {
public:
    virtual ~PlaneOutput() = default;
    virtual std::size_t nx() const = 0;
    virtual std::size_t ny() const = 0;
    struct Work {
        virtual ~Work() = default;
    };
    virtual std::unique_ptr<Work> make_work() const = 0;
    virtual void apply(std::size_t plane, cfloat* X, std::size_t row_half, cfloat* out, Work& w) const = 0;
    // Bytes of one Work (memory estimates).
    virtual double work_bytes() const = 0;
};

// Equal sampling: the output window of PlaneGeometry g, output (i, j) at padded position
// ((i + ox) mod mx, (j + oy) mod my). Pruned: the y transforms run on the kept rows only and the x
// transforms on the window's columns only.
std::unique_ptr<PlaneOutput> make_equal_output(const SpectralPlane& p, const PlaneGeometry& g);

// Fractional sampling (Eq. 3.7-3.10, the perspective camera): plane j's outputs at
// x_i = cx + (i - nx / 2) d_j, y_j = cy + (j - ny / 2) d_j in the plane's coordinates, d_j =
// spacing[j], evaluated from the spectrum as a scaled inverse DFT in chirp form (Eq. 3.11-3.14:
// one convolution of length >= mx + nx - 1 per row and per output column).
std::unique_ptr<PlaneOutput> make_scaled_output(const SpectralPlane& p, std::size_t nx, std::size_t ny, double cx,
                                                double cy, std::vector<double> spacing);

// Direct double-precision evaluation of the band-limited propagation for one frequency at depth
// z0 + j dz, at arbitrary output positions (tests): (1 / (mx my)) sum_q DFT(u1)(q) T(q; k, z)
// exp(i kappa_q . x) at x = (xs[a], ys[b]) in the plane's coordinates, each term decided as the
// engines decide it (active_planes from z0, dz).
std::vector<std::complex<double>> spectral_propagate_reference(const SpectralPlane& p, const cfloat* u1, double k,
                                                               double z0, double dz, std::size_t j,
                                                               const std::vector<double>& xs,
                                                               const std::vector<double>& ys);

}  // namespace nlos::recon

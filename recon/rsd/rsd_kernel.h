// The RSD kernel, and the thesis's discrete propagation of one monochromatic wavefront between
// parallel planes (Eq. 2.14, discrete form Eq. 3.5 computed as Eq. 3.6) with the zero padding and
// kernel steps of Sec. 3.3: the input is zero-padded to a grid of M >= N_in + N_out - 1 samples per
// axis so the circular convolution equals the linear one on the output window, the kernel is
// sampled on that padded grid at the offsets the window needs, both are transformed, multiplied,
// inverse transformed and the window is cropped. The reconstruction engine does not sample the
// kernel (rsd_spectral.h); these are its references: the sampled-kernel propagation and the direct
// sums of Eq. 3.4, used by the tests.
//
// Kernel sign: with H_F(Omega) = sum H(t) exp(-i Omega t) (phasor.h) the kernel that propagates the
// wavefront back into the scene is G = exp(+i k r) / r. The thesis writes Eq. 2.14 with exp(-i k r),
// which pairs with the opposite temporal sign; either consistent pairing focuses.
#pragma once
#include <complex>
#include <cstddef>
#include <vector>

#include "core/fft.h"

namespace nlos::recon {

enum class KernelKind {
    Rsd,      // G = exp(i k r) / r, r = sqrt(x^2 + y^2 + z^2)      (Eq. 3.2, conjugated)
    Fresnel,  // G = exp(i k (z + (x^2 + y^2) / (2 z))) / z         (Eq. 4.7, paraxial)
};

// The kernel at lateral offset (x, y) and depth z for wavenumber k (radians per metre).
std::complex<double> kernel_value(KernelKind kind, double x, double y, double z, double k);

// Equal sampling (delta_in = delta_out): output sample (i, j) lies at input lattice point
// (i + ox, j + oy).
struct PlaneGeometry {
    std::size_t nx_in = 0, ny_in = 0;
    std::size_t nx_out = 0, ny_out = 0;
    long ox = 0, oy = 0;
    double dx = 0, dy = 0;  // lattice spacing, metres
};

class RsdPropagator {
public:
    // `batch`: number of planes the batched plans transform at once.
    RsdPropagator(const PlaneGeometry& g, KernelKind kind, std::size_t batch);
    const PlaneGeometry& geometry() const { return g_; }
    KernelKind kind() const { return kind_; }
    std::size_t mx() const { return mx_; }
    std::size_t my() const { return my_; }
    std::size_t plane() const { return mx_ * my_; }
    std::size_t batch() const { return batch_; }

    // Spectra of `count` input planes (each nx_in*ny_in, C order, `in + f * stride`):
    // out[f * plane() + q], the padded grid's DFT.
    void input_spectra(const cfloat* in, std::size_t count, std::size_t stride, cfloat* out) const;
    // In-place transforms of batch() consecutive planes of an FftBuffer of batch() * plane().
    void forward_batch(FftBuffer& b) const { fwd_.execute(b.data(), b.data()); }
    void inverse_batch(FftBuffer& b) const { inv_.execute(b.data(), b.data()); }
    // In-place transforms of one plane in an FftBuffer of plane() elements.
    void forward_one(FftBuffer& b) const { fwd1_.execute(b.data(), b.data()); }
    void inverse_one(FftBuffer& b) const { inv1_.execute(b.data(), b.data()); }
    // out[i * ny_out + j] = scale * padded[window(i, j)] (the output window of the circular result).
    void crop(const cfloat* padded, cfloat* out, std::complex<float> scale) const;
    std::size_t crop_index(std::size_t i, std::size_t j) const { return cx_[i] * my_ + cy_[j]; }
    // The kernel sampled on the padded grid (direct evaluation, for tests and odd frequencies).
    void sample_kernel(double k, double z, cfloat* out) const;
    // One frequency, one depth: u2 (nx_out*ny_out) = delta^2 sum u1 G (Eq. 3.5) via Eq. 3.6.
    void propagate(const cfloat* u1, double k, double z, cfloat* u2) const;

    // Lateral offsets covered by the kernel, per axis: [lo, hi] in samples.
    long lo_x() const { return static_cast<long>(g_.ox) - static_cast<long>(g_.nx_in) + 1; }
    long hi_x() const { return g_.ox + static_cast<long>(g_.nx_out) - 1; }
    long lo_y() const { return static_cast<long>(g_.oy) - static_cast<long>(g_.ny_in) + 1; }
    long hi_y() const { return g_.oy + static_cast<long>(g_.ny_out) - 1; }

private:
    PlaneGeometry g_;
    KernelKind kind_;
    std::size_t mx_, my_, batch_;
    std::vector<std::size_t> cx_, cy_;
    FftPlan fwd_, inv_, fwd1_, inv1_;
};

// Direct double-precision sum of Eq. 3.4 with delta_in = delta_out (the reference for tests).
std::vector<std::complex<double>> rsd_direct(const PlaneGeometry& g, KernelKind kind, const cfloat* u1, double k,
                                             double z);

// Perspective geometry: input lattice nx_in x ny_in at (dx_in, dy_in), centred at the wall point
// of index (nx_in/2, ny_in/2); output nx_out x ny_out at spacing voxel*scale, centred at the output
// sample (nx_out/2, ny_out/2), whose offset from the input centre is (cx, cy) metres.
struct PerspectiveGeometry {
    std::size_t nx_in = 0, ny_in = 0, nx_out = 0, ny_out = 0;
    double dx_in = 0, dy_in = 0, voxel = 0;
    double cx = 0, cy = 0;
};
// Direct sum of Eq. 3.4 with delta_in != delta_out (the reference for tests).
std::vector<std::complex<double>> perspective_direct(const PerspectiveGeometry& g, KernelKind kind,
                                                     const std::vector<cfloat>& u1, double k, double z, double scale);

}  // namespace nlos::recon

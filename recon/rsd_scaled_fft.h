// The scaled Fourier transform of Eq. 3.9 in the chirp (Bluestein) form of Eq. 3.11-3.15:
//   U^a[f] = sum_n u[n] exp(-i 2 pi a f n / M),   n, f = -M/2 .. M/2 - 1 (centred, integer M/2),
// computed as w[f] * ((u w) (*) conj(w))[f] with w[n] = exp(-i pi a n^2 / M), the linear convolution
// done by FFTs (Eq. 3.13). a = 1 is the ordinary (centred) DFT.
// Arrays are stored centred: position p holds index p - M/2. The 2D transform applies the 1D one
// along y and then along x (Eq. 3.15), with its own rate per axis.
//
// The input may be known to vanish outside a support block of positions [x0, x0 + sx) x [y0, y0 + sy)
// (a wall lattice zero-padded onto the grid): then only the support's rows are transformed along y,
// and the convolutions have length L >= M + s - 1 instead of 2M - 1. The chirps depend only on the
// rates, so a Work keeps them for the last rates it saw (one set per depth plane).
#pragma once
#include <complex>
#include <cstddef>
#include <vector>

#include "core/fft.h"

namespace nlos::recon {

class ScaledDft2 {
public:
    // Full support.
    ScaledDft2(std::size_t mx, std::size_t my) : ScaledDft2(mx, my, 0, mx, 0, my) {}
    ScaledDft2(std::size_t mx, std::size_t my, std::size_t x0, std::size_t sx, std::size_t y0, std::size_t sy);
    std::size_t mx() const { return mx_; }
    std::size_t my() const { return my_; }

    // Per-thread scratch (allocated once, reused for every call).
    struct Work {
        FftBuffer rows_y, rows_x, chirp_y, chirp_x;
        std::vector<cfloat> wy, wx, tmp;
        double ax = -1, ay = -1;  // rates the chirps hold
    };
    Work make_work() const;
    // out (mx*my, centred) = 2D scaled DFT of in (mx*my, centred, zero outside the support) with
    // rates ax, ay. in == out allowed.
    void apply(double ax, double ay, const cfloat* in, cfloat* out, Work& w) const;
    // The same for an input given as its support block only: block[i * stride + j] is position
    // (x0 + i, y0 + j), i < sx, j < sy.
    void apply_block(double ax, double ay, const cfloat* block, std::size_t stride, cfloat* out, Work& w) const;

private:
    std::size_t mx_, my_, x0_, sx_, y0_, sy_, lx_, ly_;
    FftPlan fy_, iy_, fx_, ix_, cy_, cx_;
    void prepare(double ax, double ay, Work& w) const;
};

// Direct double-precision sums of Eq. 3.9 (references for tests): 1D and 2D, centred storage.
std::vector<std::complex<double>> scaled_dft_direct(const std::vector<cfloat>& u, double a);
std::vector<std::complex<double>> scaled_dft2_direct(const std::vector<cfloat>& u, std::size_t mx, std::size_t my,
                                                     double ax, double ay);

}  // namespace nlos::recon

// The scaled Fourier transform of Eq. 3.9 in the chirp (Bluestein) form of Eq. 3.11-3.15:
//   U^a[f] = sum_n u[n] exp(-i 2 pi a f n / M),   n, f = -M/2 .. M/2 - 1 (centred, integer M/2),
// computed as w[f] * ((u w) (*) conj(w))[f] with w[n] = exp(-i pi a n^2 / M), the linear convolution
// done by FFTs of length L >= 2M - 1 (Eq. 3.13). a = 1 is the ordinary (centred) DFT.
// Arrays are stored centred: position p holds index p - M/2. The 2D transform applies the 1D one
// along y and then along x (Eq. 3.15), with its own rate per axis.
#pragma once
#include <complex>
#include <cstddef>
#include <vector>

#include "core/fft.h"

namespace nlos::recon {

class ScaledDft2 {
public:
    ScaledDft2(std::size_t mx, std::size_t my);
    std::size_t mx() const { return mx_; }
    std::size_t my() const { return my_; }

    // Per-thread scratch (allocated once, reused for every call).
    struct Work {
        FftBuffer rows_y, rows_x, chirp_y, chirp_x;
        std::vector<cfloat> wy, wx, tmp;
    };
    Work make_work() const;
    // out (mx*my, centred) = 2D scaled DFT of in (mx*my, centred) with rates ax, ay. in == out allowed.
    void apply(double ax, double ay, const cfloat* in, cfloat* out, Work& w) const;

private:
    std::size_t mx_, my_, lx_, ly_;
    FftPlan fy_, iy_, fx_, ix_, cy_, cx_;
    // rows (count x M, centred) -> scaled DFT along the rows, via the L-point plans.
    void rows(double a, std::size_t count, std::size_t m, std::size_t l, const FftPlan& f, const FftPlan& i,
              const FftPlan& c, FftBuffer& rows, FftBuffer& chirp, std::vector<cfloat>& wv, const cfloat* in,
              cfloat* out) const;
};

// Direct double-precision sums of Eq. 3.9 (references for tests): 1D and 2D, centred storage.
std::vector<std::complex<double>> scaled_dft_direct(const std::vector<cfloat>& u, double a);
std::vector<std::complex<double>> scaled_dft2_direct(const std::vector<cfloat>& u, std::size_t mx, std::size_t my,
                                                     double ax, double ay);

}  // namespace nlos::recon

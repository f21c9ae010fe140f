#include "recon/rsd_scaled_fft.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/units.h"
#include "recon/rsd_simd.h"

namespace nlos::recon {

namespace {

// The input weights w[p] = exp(-i pi a n^2 / M) (n = p - M/2) and the FFT of the chirp b[i] =
// conj(w)(i + d_min), d_min = -M/2 - (n0 + s - 1), for a support starting at centred index n0 with s
// samples: the convolution's entry k = p + s - 1 is output position p (no wrap for L >= M + s - 1).
void make_chirp(double a, std::size_t m, std::size_t x0, std::size_t s, std::size_t l, const FftPlan& plan,
                std::vector<cfloat>& wv, FftBuffer& chirp) {
    const long h = static_cast<long>(m / 2);
    // The phase is reduced in double before the float cast.
    for (std::size_t p = 0; p < m; ++p) {
        double n = static_cast<double>(static_cast<long>(p) - h);
        wv[p] = static_cast<cfloat>(std::polar(1.0, -kPi * a * n * n / m));
    }
    const long n0 = static_cast<long>(x0) - h, dmin = -h - (n0 + static_cast<long>(s) - 1);
    for (std::size_t i = 0; i < l; ++i) {
        if (i < m + s - 1) {
            double d = static_cast<double>(static_cast<long>(i) + dmin);
            chirp[i] = static_cast<cfloat>(std::polar(1.0, kPi * a * d * d / m));
        } else {
            chirp[i] = 0;
        }
    }
    plan.execute(chirp.data(), chirp.data());
}

}  // namespace

ScaledDft2::ScaledDft2(std::size_t mx, std::size_t my, std::size_t x0, std::size_t sx, std::size_t y0,
                       std::size_t sy)
    : mx_(mx), my_(my), x0_(x0), sx_(sx), y0_(y0), sy_(sy), lx_(next_fast_size(mx + sx - 1)),
      ly_(next_fast_size(my + sy - 1)) {
    if (sx == 0 || sy == 0 || x0 + sx > mx || y0 + sy > my) throw Error("ScaledDft2: support outside the grid");
    FftBuffer by(sx_ * ly_), bx(my_ * lx_), cy(ly_), cx(lx_);
    fy_ = FftPlan({static_cast<int>(ly_)}, static_cast<int>(sx_), by.data(), by.data(), FFTW_FORWARD, kFftPolicy | kFftArraysFree, 1);
    iy_ = FftPlan({static_cast<int>(ly_)}, static_cast<int>(sx_), by.data(), by.data(), FFTW_BACKWARD, kFftPolicy | kFftArraysFree, 1);
    fx_ = FftPlan({static_cast<int>(lx_)}, static_cast<int>(my_), bx.data(), bx.data(), FFTW_FORWARD, kFftPolicy | kFftArraysFree, 1);
    ix_ = FftPlan({static_cast<int>(lx_)}, static_cast<int>(my_), bx.data(), bx.data(), FFTW_BACKWARD, kFftPolicy | kFftArraysFree, 1);
    cy_ = FftPlan({static_cast<int>(ly_)}, 1, cy.data(), cy.data(), FFTW_FORWARD, kFftPolicy | kFftArraysFree, 1);
    cx_ = FftPlan({static_cast<int>(lx_)}, 1, cx.data(), cx.data(), FFTW_FORWARD, kFftPolicy | kFftArraysFree, 1);
}

ScaledDft2::Work ScaledDft2::make_work() const {
    Work w;
    w.rows_y = FftBuffer(sx_ * ly_);
    w.rows_x = FftBuffer(my_ * lx_);
    w.chirp_y = FftBuffer(ly_);
    w.chirp_x = FftBuffer(lx_);
    w.wy.resize(my_);
    w.wx.resize(mx_);
    w.tmp.resize(sx_ * my_);
    return w;
}

void ScaledDft2::prepare(double ax, double ay, Work& w) const {
    if (w.ax == ax && w.ay == ay) return;
    make_chirp(ay, my_, y0_, sy_, ly_, cy_, w.wy, w.chirp_y);
    make_chirp(ax, mx_, x0_, sx_, lx_, cx_, w.wx, w.chirp_x);
    w.ax = ax;
    w.ay = ay;
}

void ScaledDft2::apply(double ax, double ay, const cfloat* in, cfloat* out, Work& w) const {
    apply_block(ax, ay, in + x0_ * my_ + y0_, my_, out, w);
}

void ScaledDft2::apply_block(double ax, double ay, const cfloat* block, std::size_t stride, cfloat* out,
                             Work& w) const {
    prepare(ax, ay, w);
    // Along y: the sx support rows, each (u w) on its sy samples, zero-extended to ly.
    for (std::size_t r = 0; r < sx_; ++r) {
        float* row = reinterpret_cast<float*>(w.rows_y.data() + r * ly_);
        const float* src = reinterpret_cast<const float*>(block + r * stride);
        const float* wv = reinterpret_cast<const float*>(w.wy.data() + y0_);
        for (std::size_t j = 0; j < sy_; ++j) {
            float ur = src[2 * j], ui = src[2 * j + 1], vr = wv[2 * j], vi = wv[2 * j + 1];
            row[2 * j] = ur * vr - ui * vi;
            row[2 * j + 1] = ur * vi + ui * vr;
        }
        std::fill(row + 2 * sy_, row + 2 * ly_, 0.0f);
    }
    fy_.execute(w.rows_y.data(), w.rows_y.data());
    for (std::size_t r = 0; r < sx_; ++r) cmul_inplace(w.rows_y.data() + r * ly_, w.chirp_y.data(), ly_);
    iy_.execute(w.rows_y.data(), w.rows_y.data());
    // tmp (sx x my) = the y-transformed support rows, with the output weights and 1/ly; then along x,
    // column c gathers its sx support samples times the x input weights.
    const float inv_y = 1.0f / static_cast<float>(ly_);
    for (std::size_t r = 0; r < sx_; ++r) {
        const cfloat* row = w.rows_y.data() + r * ly_ + (sy_ - 1);
        cfloat* dst = w.tmp.data() + r * my_;
        for (std::size_t p = 0; p < my_; ++p) dst[p] = row[p];
        cmul_inplace(dst, w.wy.data(), my_);
        const cfloat sx = w.wx[x0_ + r] * inv_y;
        for (std::size_t p = 0; p < my_; ++p) {
            cfloat v = dst[p];
            dst[p] = cfloat(v.real() * sx.real() - v.imag() * sx.imag(), v.real() * sx.imag() + v.imag() * sx.real());
        }
    }
    for (std::size_t c = 0; c < my_; ++c) {
        cfloat* col = w.rows_x.data() + c * lx_;
        for (std::size_t r = 0; r < sx_; ++r) col[r] = w.tmp[r * my_ + c];
        std::fill(col + sx_, col + lx_, cfloat(0));
    }
    fx_.execute(w.rows_x.data(), w.rows_x.data());
    for (std::size_t c = 0; c < my_; ++c) cmul_inplace(w.rows_x.data() + c * lx_, w.chirp_x.data(), lx_);
    ix_.execute(w.rows_x.data(), w.rows_x.data());
    const float inv_x = 1.0f / static_cast<float>(lx_);
    for (std::size_t p = 0; p < mx_; ++p) {
        const cfloat s = w.wx[p] * inv_x;
        cfloat* dst = out + p * my_;
        for (std::size_t c = 0; c < my_; ++c) {
            cfloat v = w.rows_x[c * lx_ + p + sx_ - 1];
            dst[c] = cfloat(v.real() * s.real() - v.imag() * s.imag(), v.real() * s.imag() + v.imag() * s.real());
        }
    }
}

std::vector<std::complex<double>> scaled_dft_direct(const std::vector<cfloat>& u, double a) {
    std::size_t m = u.size();
    long h = static_cast<long>(m / 2);
    std::vector<std::complex<double>> out(m);
    for (std::size_t pf = 0; pf < m; ++pf) {
        double f = static_cast<double>(static_cast<long>(pf) - h);
        std::complex<double> s = 0;
        for (std::size_t pn = 0; pn < m; ++pn) {
            double n = static_cast<double>(static_cast<long>(pn) - h);
            s += std::complex<double>(u[pn]) * std::polar(1.0, -2 * kPi * a * f * n / m);
        }
        out[pf] = s;
    }
    return out;
}

std::vector<std::complex<double>> scaled_dft2_direct(const std::vector<cfloat>& u, std::size_t mx, std::size_t my,
                                                     double ax, double ay) {
    long hx = static_cast<long>(mx / 2), hy = static_cast<long>(my / 2);
    std::vector<std::complex<double>> out(mx * my);
    for (std::size_t fu = 0; fu < mx; ++fu)
        for (std::size_t fv = 0; fv < my; ++fv) {
            double fx = static_cast<double>(static_cast<long>(fu) - hx), fy = static_cast<double>(static_cast<long>(fv) - hy);
            std::complex<double> s = 0;
            for (std::size_t px = 0; px < mx; ++px)
                for (std::size_t py = 0; py < my; ++py) {
                    double x = static_cast<double>(static_cast<long>(px) - hx);
                    double y = static_cast<double>(static_cast<long>(py) - hy);
                    s += std::complex<double>(u[px * my + py]) *
                         std::polar(1.0, -2 * kPi * (ax * fx * x / mx + ay * fy * y / my));
                }
            out[fu * my + fv] = s;
        }
    return out;
}

}  // namespace nlos::recon

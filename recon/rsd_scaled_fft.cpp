#include "recon/rsd_scaled_fft.h"

#include <cmath>

#include "core/units.h"

namespace nlos::recon {

ScaledDft2::ScaledDft2(std::size_t mx, std::size_t my)
    : mx_(mx), my_(my), lx_(next_fast_size(2 * mx - 1)), ly_(next_fast_size(2 * my - 1)) {
    FftBuffer by(mx_ * ly_), bx(my_ * lx_), cy(ly_), cx(lx_);
    fy_ = FftPlan({static_cast<int>(ly_)}, static_cast<int>(mx_), by.data(), by.data(), FFTW_FORWARD, FFTW_ESTIMATE, 1);
    iy_ = FftPlan({static_cast<int>(ly_)}, static_cast<int>(mx_), by.data(), by.data(), FFTW_BACKWARD, FFTW_ESTIMATE, 1);
    fx_ = FftPlan({static_cast<int>(lx_)}, static_cast<int>(my_), bx.data(), bx.data(), FFTW_FORWARD, FFTW_ESTIMATE, 1);
    ix_ = FftPlan({static_cast<int>(lx_)}, static_cast<int>(my_), bx.data(), bx.data(), FFTW_BACKWARD, FFTW_ESTIMATE, 1);
    cy_ = FftPlan({static_cast<int>(ly_)}, 1, cy.data(), cy.data(), FFTW_FORWARD, FFTW_ESTIMATE, 1);
    cx_ = FftPlan({static_cast<int>(lx_)}, 1, cx.data(), cx.data(), FFTW_FORWARD, FFTW_ESTIMATE, 1);
}

ScaledDft2::Work ScaledDft2::make_work() const {
    Work w;
    w.rows_y = FftBuffer(mx_ * ly_);
    w.rows_x = FftBuffer(my_ * lx_);
    w.chirp_y = FftBuffer(ly_);
    w.chirp_x = FftBuffer(lx_);
    w.wy.resize(my_);
    w.wx.resize(mx_);
    w.tmp.resize(mx_ * my_);
    return w;
}

void ScaledDft2::rows(double a, std::size_t count, std::size_t m, std::size_t l, const FftPlan& f, const FftPlan& i,
                      const FftPlan& c, FftBuffer& rows, FftBuffer& chirp, std::vector<cfloat>& wv, const cfloat* in,
                      cfloat* out) const {
    const long h = static_cast<long>(m / 2);
    // w[n] = exp(-i pi a n^2 / M); the phase is reduced in double before the float cast.
    for (std::size_t p = 0; p < m; ++p) {
        double n = static_cast<double>(static_cast<long>(p) - h);
        wv[p] = static_cast<cfloat>(std::polar(1.0, -kPi * a * n * n / m));
    }
    // b[q] = conj(w[q]) for q = -(M-1) .. M-1, stored circularly on L points; FFT once.
    for (std::size_t q = 0; q < l; ++q) chirp[q] = 0;
    for (long q = -static_cast<long>(m) + 1; q < static_cast<long>(m); ++q) {
        double qq = static_cast<double>(q);
        chirp[static_cast<std::size_t>(q < 0 ? q + static_cast<long>(l) : q)] =
            static_cast<cfloat>(std::polar(1.0, kPi * a * qq * qq / m));
    }
    c.execute(chirp.data(), chirp.data());
    for (std::size_t r = 0; r < count; ++r) {
        cfloat* row = rows.data() + r * l;
        const cfloat* src = in + r * m;
        for (std::size_t p = 0; p < m; ++p) row[p] = src[p] * wv[p];
        for (std::size_t p = m; p < l; ++p) row[p] = 0;
    }
    f.execute(rows.data(), rows.data());
    for (std::size_t r = 0; r < count; ++r) {
        cfloat* row = rows.data() + r * l;
        for (std::size_t q = 0; q < l; ++q) row[q] *= chirp[q];
    }
    i.execute(rows.data(), rows.data());
    const float inv = 1.0f / static_cast<float>(l);
    for (std::size_t r = 0; r < count; ++r) {
        const cfloat* row = rows.data() + r * l;
        cfloat* dst = out + r * m;
        for (std::size_t p = 0; p < m; ++p) dst[p] = row[p] * wv[p] * inv;
    }
}

void ScaledDft2::apply(double ax, double ay, const cfloat* in, cfloat* out, Work& w) const {
    // along y: mx rows of length my
    rows(ay, mx_, my_, ly_, fy_, iy_, cy_, w.rows_y, w.chirp_y, w.wy, in, w.tmp.data());
    // transpose to my rows of length mx, transform, transpose back
    std::vector<cfloat>& t = w.tmp;
    cfloat* trans = out;  // out serves as the transposed buffer (in was consumed above)
    for (std::size_t i = 0; i < mx_; ++i)
        for (std::size_t j = 0; j < my_; ++j) trans[j * mx_ + i] = t[i * my_ + j];
    rows(ax, my_, mx_, lx_, fx_, ix_, cx_, w.rows_x, w.chirp_x, w.wx, trans, t.data());
    for (std::size_t j = 0; j < my_; ++j)
        for (std::size_t i = 0; i < mx_; ++i) out[i * my_ + j] = t[j * mx_ + i];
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

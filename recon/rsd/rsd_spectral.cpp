#include "recon/rsd/rsd_spectral.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/units.h"

namespace nlos::recon {

namespace {

std::size_t wrap(long v, std::size_t m) {
    long r = v % static_cast<long>(m);
    return static_cast<std::size_t>(r < 0 ? r + static_cast<long>(m) : r);
}

fftwf_complex* fc(cfloat* p) { return reinterpret_cast<fftwf_complex*>(p); }

// A plan of `howmany` transforms of length n, elements `stride` apart and transforms `dist` apart,
// measured on scratch arrays at offset `at` of a buffer of `size` values, so it runs on any buffer
// of that alignment and offset.
FftPlan plan_lines(int n, int howmany, int stride, int dist, int sign, std::size_t size, std::size_t at,
                   bool unaligned = false) {
    FftBuffer scratch(size);
    fftwf_complex* s = fc(scratch.data()) + at;
    return FftPlan(fft_make_plan(1, true, [&](unsigned f) {
        return fftwf_plan_many_dft(1, &n, howmany, s, nullptr, stride, dist, s, nullptr, stride, dist, sign,
                                   f | (unaligned ? FFTW_UNALIGNED : 0u));
    }));
}

}  // namespace

SpectralPlane::SpectralPlane(std::size_t nx_in, std::size_t ny_in, double dx, double dy, std::size_t mx, std::size_t my,
                             const OffsetWindow& w, KernelKind kind)
    : nx_in_(nx_in), ny_in_(ny_in), dx_(dx), dy_(dy), mx_(mx), my_(my), win_(w), kind_(kind) {
    if (!nx_in || !ny_in || mx < nx_in || my < ny_in) throw Error("SpectralPlane: bad plane");
    kx_.resize(mx_);
    ky_.resize(my_);
    for (std::size_t q = 0; q < mx_; ++q) kx_[q] = 2 * kPi * sx(q) / (mx_ * dx_);
    for (std::size_t q = 0; q < my_; ++q) ky_[q] = 2 * kPi * sy(q) / (my_ * dy_);
    FftBuffer b(8 * plane());
    fwd_ = FftPlan({static_cast<int>(mx_), static_cast<int>(my_)}, 8, b.data(), b.data(), FFTW_FORWARD,
                   kFftPolicy | kFftArraysFree, 1);
}

SpectralPlane SpectralPlane::equal(const PlaneGeometry& g, KernelKind kind) {
    if (!g.nx_in || !g.ny_in || !g.nx_out || !g.ny_out) throw Error("SpectralPlane: empty plane");
    // Kernel offsets [lo, hi] per axis in samples; the window reaches half a sample beyond them (the
    // end samples' cells), and the padded grid holds exactly hi - lo + 1 offsets or more.
    long lo_x = g.ox - static_cast<long>(g.nx_in) + 1, hi_x = g.ox + static_cast<long>(g.nx_out) - 1;
    long lo_y = g.oy - static_cast<long>(g.ny_in) + 1, hi_y = g.oy + static_cast<long>(g.ny_out) - 1;
    OffsetWindow w;
    w.lo_x = (lo_x - 0.5) * g.dx;
    w.hi_x = (hi_x + 0.5) * g.dx;
    w.lo_y = (lo_y - 0.5) * g.dy;
    w.hi_y = (hi_y + 0.5) * g.dy;
    return SpectralPlane(g.nx_in, g.ny_in, g.dx, g.dy, next_fast_size(g.nx_in + g.nx_out - 1),
                         next_fast_size(g.ny_in + g.ny_out - 1), w, kind);
}

void SpectralPlane::spectra(const cfloat* in, std::size_t count, std::size_t stride,
                            const std::function<void(std::size_t, std::size_t, const cfloat*)>& sink) const {
    constexpr std::size_t B = 8;
    tbb::enumerable_thread_specific<FftBuffer> bufs([&] { return FftBuffer(B * plane()); });
    tbb::parallel_for(std::size_t(0), (count + B - 1) / B, [&](std::size_t blk) {
        FftBuffer& b = bufs.local();
        std::fill(b.data(), b.data() + b.size(), cfloat(0));
        const std::size_t f0 = blk * B, nb = std::min(B, count - f0);
        for (std::size_t q = 0; q < nb; ++q) {
            const cfloat* src = in + (f0 + q) * stride;
            cfloat* dst = b.data() + q * plane();
            for (std::size_t i = 0; i < nx_in_; ++i) std::copy(src + i * ny_in_, src + (i + 1) * ny_in_, dst + i * my_);
        }
        fwd_.execute(b.data(), b.data());
        sink(f0, nb, b.data());
    });
}

namespace {

// Equal sampling: y transforms of the kept rows in place, the window's columns gathered into
// contiguous lines (a transpose), their x transforms, crop. X's other rows are left untouched.
class EqualOutput final : public PlaneOutput {
public:
    EqualOutput(const SpectralPlane& p, const PlaneGeometry& g) : p_(&p), nx_(g.nx_out), ny_(g.ny_out) {
        const std::size_t mx = p.mx(), my = p.my();
        cx_.resize(nx_);
        cy_.resize(ny_);
        for (std::size_t i = 0; i < nx_; ++i) cx_[i] = wrap(static_cast<long>(i) + g.ox, mx);
        for (std::size_t j = 0; j < ny_; ++j) cy_[j] = wrap(static_cast<long>(j) + g.oy, my);
        // One row, executed on each kept row: rows share the buffer's 64-byte alignment when a row is
        // a multiple of 8 values long, else the plan must not assume any.
        row_ = plan_lines(static_cast<int>(my), 1, 1, static_cast<int>(my), FFTW_BACKWARD, p.plane(), 0, my % 8 != 0);
        col_ = plan_lines(static_cast<int>(mx), static_cast<int>(ny_), 1, static_cast<int>(mx), FFTW_BACKWARD, mx * ny_,
                          0);
    }
    std::size_t nx() const override { return nx_; }
    std::size_t ny() const override { return ny_; }
    struct EWork : Work {
        FftBuffer cols;  // [j][qx]
    };
    std::unique_ptr<Work> make_work() const override {
        auto w = std::make_unique<EWork>();
        w->cols = FftBuffer(p_->mx() * ny_);
        return w;
    }
    double work_bytes() const override { return 8.0 * p_->mx() * ny_; }
    void apply(std::size_t, cfloat* X, std::size_t row_half, cfloat* out, Work& wk) const override {
        EWork& w = static_cast<EWork&>(wk);
        const std::size_t mx = p_->mx(), my = p_->my();
        const bool all = 2 * row_half + 1 >= mx;
        auto kept = [&](std::size_t qx) { return all || qx <= row_half || qx >= mx - row_half; };
        for (std::size_t qx = 0; qx < mx; ++qx)
            if (kept(qx)) row_.execute(X + qx * my, X + qx * my);
        // Transpose the window's columns in tiles; the other rows are zero.
        constexpr std::size_t T = 16;
        cfloat* C = w.cols.data();
        for (std::size_t q0 = 0; q0 < mx; q0 += T)
            for (std::size_t j0 = 0; j0 < ny_; j0 += T)
                for (std::size_t qx = q0; qx < std::min(mx, q0 + T); ++qx) {
                    const bool k = kept(qx);
                    const cfloat* r = X + qx * my;
                    for (std::size_t j = j0; j < std::min(ny_, j0 + T); ++j) C[j * mx + qx] = k ? r[cy_[j]] : cfloat(0);
                }
        col_.execute(C, C);
        const float scale = static_cast<float>(1.0 / p_->plane());
        for (std::size_t i0 = 0; i0 < nx_; i0 += T)
            for (std::size_t j0 = 0; j0 < ny_; j0 += T)
                for (std::size_t i = i0; i < std::min(nx_, i0 + T); ++i)
                    for (std::size_t j = j0; j < std::min(ny_, j0 + T); ++j)
                        out[i * ny_ + j] = C[j * mx + cx_[i]] * scale;
    }

private:
    const SpectralPlane* p_;
    std::size_t nx_, ny_;
    std::vector<std::size_t> cx_, cy_;
    FftPlan row_, col_;
};

// One axis of the scaled inverse DFT (chirp form): out[i] = sum_q X[q] exp(i kappa_q x_i) for the
// mx samples X of a row in FFT order and x_i = x0 + i d, i < n. With s the signed index, kappa_s
// = 2 pi s / (m delta) and a = d / delta: kappa_s x_i = kappa_s x0 + 2 pi a s i / m and
// s i = (s^2 + i^2 - (i - s)^2) / 2, so out[i] = post[i] sum_s (X_s pre_s) h(i - s) with
// pre_s = exp(i kappa_s x0 + i pi a s^2 / m), h(v) = exp(-i pi a v^2 / m), post[i] = exp(i pi a
// i^2 / m): one linear convolution, by FFTs of length P >= m + n - 1 (Eq. 3.13-3.14).
struct Chirp {
    std::vector<cfloat> pre, post;  // pre indexed by u = s + m/2 (centred), post by i
    FftBuffer H;                    // FFT of h on [-(m/2) + 1, m/2 + n - 1], length P
};

class ScaledOutput final : public PlaneOutput {
public:
    ScaledOutput(const SpectralPlane& p, std::size_t nx, std::size_t ny, double cx, double cy, std::vector<double> d)
        : p_(&p), nx_(nx), ny_(ny), cx_(cx), cy_(cy), d_(std::move(d)) {
        px_ = next_fast_size(p.mx() + nx - 1);
        py_ = next_fast_size(p.my() + ny - 1);
        fx_ = plan_lines(static_cast<int>(px_), 1, 1, static_cast<int>(px_), FFTW_FORWARD, px_, 0);
        ix_ = plan_lines(static_cast<int>(px_), 1, 1, static_cast<int>(px_), FFTW_BACKWARD, px_, 0);
        fy_ = plan_lines(static_cast<int>(py_), 1, 1, static_cast<int>(py_), FFTW_FORWARD, py_, 0);
        iy_ = plan_lines(static_cast<int>(py_), 1, 1, static_cast<int>(py_), FFTW_BACKWARD, py_, 0);
    }
    std::size_t nx() const override { return nx_; }
    std::size_t ny() const override { return ny_; }
    struct SWork : Work {
        long plane = -1;
        Chirp x, y;
        FftBuffer line_x, line_y;
        std::vector<cfloat> Z;  // [qx][j]: rows after the y pass
    };
    std::unique_ptr<Work> make_work() const override {
        auto w = std::make_unique<SWork>();
        w->x.H = FftBuffer(px_);
        w->y.H = FftBuffer(py_);
        w->line_x = FftBuffer(px_);
        w->line_y = FftBuffer(py_);
        w->Z.resize(p_->mx() * ny_);
        return w;
    }
    double work_bytes() const override {
        return 8.0 * (2 * (px_ + py_) + p_->mx() * ny_ + 2 * (p_->mx() + p_->my()) + nx_ + ny_);
    }
    void apply(std::size_t plane, cfloat* X, std::size_t row_half, cfloat* out, Work& wk) const override {
        SWork& w = static_cast<SWork&>(wk);
        const std::size_t mx = p_->mx(), my = p_->my();
        if (w.plane != static_cast<long>(plane)) {
            const double d = d_[plane];
            prepare(w.x, mx, px_, nx_, p_->dx(), cx_ - (nx_ / 2) * d, d, fx_);
            prepare(w.y, my, py_, ny_, p_->dy(), cy_ - (ny_ / 2) * d, d, fy_);
            w.plane = static_cast<long>(plane);
        }
        // y pass on the kept rows (the others stay zero in Z), then the x pass per output column.
        std::fill(w.Z.begin(), w.Z.end(), cfloat(0));
        auto row = [&](std::size_t qx) {
            line(w.y, X + qx * my, 1, my, py_, ny_, w.line_y, fy_, iy_, &w.Z[qx * ny_], 1);
        };
        if (2 * row_half + 1 >= mx) {
            for (std::size_t qx = 0; qx < mx; ++qx) row(qx);
        } else {
            for (std::size_t qx = 0; qx <= row_half; ++qx) row(qx);
            for (std::size_t qx = mx - row_half; qx < mx; ++qx) row(qx);
        }
        const float scale = static_cast<float>(1.0 / p_->plane());
        for (std::size_t j = 0; j < ny_; ++j)
            line(w.x, &w.Z[j], ny_, mx, px_, nx_, w.line_x, fx_, ix_, out + j, ny_, scale);
    }

private:
    // The chirps of one axis for outputs x0 + i d (i < n), m samples of spacing delta, length P.
    static void prepare(Chirp& c, std::size_t m, std::size_t P, std::size_t n, double delta, double x0, double d,
                        const FftPlan& fwd) {
        const double a = d / delta;
        c.pre.resize(m);
        c.post.resize(n);
        const long half = static_cast<long>(m / 2);
        for (std::size_t u = 0; u < m; ++u) {
            const double s = static_cast<double>(static_cast<long>(u) - half);
            const double kappa = 2 * kPi * s / (m * delta);
            c.pre[u] = static_cast<cfloat>(std::polar(1.0, kappa * x0 + kPi * a * s * s / m));
        }
        for (std::size_t i = 0; i < n; ++i)
            c.post[i] = static_cast<cfloat>(std::polar(1.0, kPi * a * double(i) * i / m));
        std::fill(c.H.data(), c.H.data() + P, cfloat(0));
        for (std::size_t v = 0; v + 1 < m + n; ++v) {
            const double t = static_cast<double>(static_cast<long>(v) - half + 1);
            c.H[v] = static_cast<cfloat>(std::polar(1.0, -kPi * a * t * t / m));
        }
        fwd.execute(c.H.data(), c.H.data());
    }
    // One line: in[k * in_stride] (k < m, FFT order) -> out[i * out_stride] = scale * post[i] * conv.
    static void line(const Chirp& c, const cfloat* in, std::size_t in_stride, std::size_t m, std::size_t P,
                     std::size_t n, FftBuffer& buf, const FftPlan& fwd, const FftPlan& inv, cfloat* out,
                     std::size_t out_stride, float scale = 1.0f) {
        const std::size_t half = m / 2;
        for (std::size_t u = 0; u < m; ++u) buf[u] = in[((u + m - half) % m) * in_stride] * c.pre[u];
        std::fill(buf.data() + m, buf.data() + P, cfloat(0));
        fwd.execute(buf.data(), buf.data());
        for (std::size_t k = 0; k < P; ++k) buf[k] *= c.H[k];
        inv.execute(buf.data(), buf.data());
        const float s = scale / static_cast<float>(P);
        for (std::size_t i = 0; i < n; ++i) out[i * out_stride] = buf[i + m - 1] * c.post[i] * s;
    }

    const SpectralPlane* p_;
    std::size_t nx_, ny_;
    double cx_, cy_;
    std::vector<double> d_;
    std::size_t px_, py_;
    FftPlan fx_, ix_, fy_, iy_;
};

}  // namespace

std::unique_ptr<PlaneOutput> make_equal_output(const SpectralPlane& p, const PlaneGeometry& g) {
    return std::make_unique<EqualOutput>(p, g);
}

std::unique_ptr<PlaneOutput> make_scaled_output(const SpectralPlane& p, std::size_t nx, std::size_t ny, double cx,
                                                double cy, std::vector<double> spacing) {
    return std::make_unique<ScaledOutput>(p, nx, ny, cx, cy, std::move(spacing));
}

std::vector<std::complex<double>> spectral_propagate_reference(const SpectralPlane& p, const cfloat* u1, double k,
                                                               double z0, double dz, std::size_t j,
                                                               const std::vector<double>& xs,
                                                               const std::vector<double>& ys) {
    const double z = z0 + static_cast<double>(j) * dz;
    const std::size_t mx = p.mx(), my = p.my(), nx = p.nx_in(), ny = p.ny_in();
    // DFT of the zero-padded wall times T, by separable direct sums in double precision.
    std::vector<std::complex<double>> A(nx * my, 0.0), U(mx * my, 0.0);
    for (std::size_t a = 0; a < nx; ++a)
        for (std::size_t qy = 0; qy < my; ++qy) {
            std::complex<double> s = 0;
            for (std::size_t b = 0; b < ny; ++b)
                s += std::complex<double>(u1[a * ny + b]) * std::polar(1.0, -2 * kPi * double(qy * b % my) / my);
            A[a * my + qy] = s;
        }
    for (std::size_t qx = 0; qx < mx; ++qx)
        for (std::size_t qy = 0; qy < my; ++qy) {
            std::complex<double> s = 0;
            for (std::size_t a = 0; a < nx; ++a)
                s += A[a * my + qy] * std::polar(1.0, -2 * kPi * double(qx * a % mx) / mx);
            TfTerm t = tf_term(p.kind(), p.kx(qx), p.ky(qy), k, p.window());
            PlaneRange r = active_planes(t, z0, dz, j + 1);
            const bool on = r.lo <= static_cast<long>(j) && static_cast<long>(j) <= r.hi;
            U[qx * my + qy] = on ? s * std::complex<double>(0.0, t.amp) * std::polar(1.0, z * t.kz) : 0.0;
        }
    // The inverse transform evaluated at the requested positions.
    std::vector<std::complex<double>> R(mx * ys.size()), out(xs.size() * ys.size());
    for (std::size_t qx = 0; qx < mx; ++qx)
        for (std::size_t b = 0; b < ys.size(); ++b) {
            std::complex<double> s = 0;
            for (std::size_t qy = 0; qy < my; ++qy) s += U[qx * my + qy] * std::polar(1.0, p.ky(qy) * ys[b]);
            R[qx * ys.size() + b] = s;
        }
    for (std::size_t a = 0; a < xs.size(); ++a)
        for (std::size_t b = 0; b < ys.size(); ++b) {
            std::complex<double> s = 0;
            for (std::size_t qx = 0; qx < mx; ++qx) s += R[qx * ys.size() + b] * std::polar(1.0, p.kx(qx) * xs[a]);
            out[a * ys.size() + b] = s / double(mx * my);
        }
    return out;
}

}  // namespace nlos::recon

#include "recon/rsd_engine.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "recon/rsd_simd.h"

namespace nlos::recon {

namespace {

class RsdEngine final : public PlaneEngine {
public:
    RsdEngine(const PlaneGeometry& g, KernelKind kind, std::size_t batch, bool allow_symmetric)
        : prop_(g, kind, batch) {
        sym_ = allow_symmetric && prop_.lo_x() == -prop_.hi_x() && prop_.lo_y() == -prop_.hi_y();
        if (sym_) {
            std::size_t mx = prop_.mx(), my = prop_.my();
            hx_ = mx / 2 + 1;
            hy_ = my / 2 + 1;
            fold_x_.resize(mx);
            for (std::size_t q = 0; q < mx; ++q) fold_x_[q] = std::min(q, mx - q == mx ? 0 : mx - q);
            FftBuffer r(prop_.batch() * hx_ * my), cl(prop_.batch() * hy_ * mx);
            row_plan_ = FftPlan({static_cast<int>(my)}, static_cast<int>(prop_.batch() * hx_), r.data(), r.data(),
                                FFTW_FORWARD, kFftPolicy | kFftArraysFree, 1);
            col_plan_ = FftPlan({static_cast<int>(mx)}, static_cast<int>(prop_.batch() * hy_), cl.data(), cl.data(),
                                FFTW_FORWARD, kFftPolicy | kFftArraysFree, 1);
        }
    }
    std::size_t mx() const override { return prop_.mx(); }
    std::size_t my() const override { return prop_.my(); }
    std::size_t batch() const override { return prop_.batch(); }
    std::string name() const override { return "equal sampling (Eq. 3.5-3.6)"; }

    void load(const Wavefronts& w) override {
        band_ = w.band;
        std::size_t n = band_.size() * plane();
        if (spectra_.size() != n) spectra_ = FftBuffer(n);
        prop_.input_spectra(w.data.data(), band_.size(), w.npoints, spectra_.data());
    }
    std::unique_ptr<EngineWork> make_work(bool sum_only) const override {
        auto w = std::make_unique<EngineWork>();
        if (!(sum_only && sym_)) {  // the even-kernel path with `acc` works in rows / cols only
            w->batch = FftBuffer(batch() * plane());
            w->batch.zero();
        }
        w->acc = FftBuffer(plane());
        w->table = std::make_unique<KernelTable>(prop_);
        if (sym_) {
            w->rows = FftBuffer(batch() * hx_ * my());
            w->cols = FftBuffer(batch() * hy_ * mx());
        }
        return w;
    }
    void begin_plane(double z, double scale, double kfactor, EngineWork& w) const override {
        w.z = z;
        w.scale = scale;
        w.kfactor = kfactor;
        w.fidx = 0;
        // One band limit for every frequency block: the whole band's largest wavenumber.
        double k_max = band_.omega_max;
        for (double om : band_.omega) k_max = std::max(k_max, std::abs(om));
        w.table->init(z, kfactor * k_max);
        if (band_.uniform) {
            w.table->set(kfactor * band_.omega[0]);
            w.table->set_step(kfactor * band_.d_omega);
        }
    }
    void products(std::size_t f0, std::size_t nb, EngineWork& w, cfloat* acc) const override {
        for (std::size_t b = 0; b < nb; ++b) {
            std::size_t f = f0 + b;
            if (band_.uniform) {
                for (; w.fidx < f; ++w.fidx) w.table->advance();
            } else {
                w.table->set(w.kfactor * band_.omega[f]);
            }
            if (sym_) w.table->scatter_rows(w.rows.data() + b * hx_ * my(), hx_);
            else w.table->scatter(w.batch.data() + b * plane());
        }
        if (sym_) {
            symmetric_products(f0, nb, w, acc);
            return;
        }
        prop_.forward_batch(w.batch);
        for (std::size_t b = 0; b < nb; ++b) {
            cfloat* k = w.batch.data() + b * plane();
            const cfloat* u = spectra_.data() + (f0 + b) * plane();
            if (acc) cmul_acc(acc, k, u, plane());
            else cmul_inplace(k, u, plane());
        }
    }
    void inverse_batch(EngineWork& w) const override { prop_.inverse_batch(w.batch); }
    void inverse_one(EngineWork& w) const override { prop_.inverse_one(w.acc); }
    void crop(const cfloat* padded, cfloat* out) const override {
        const auto& g = prop_.geometry();
        prop_.crop(padded, out, static_cast<float>(g.dx * g.dy / plane()));
    }
    double loaded_bytes(std::size_t nf) const override { return 8.0 * nf * plane(); }
    double work_bytes(bool sum_only) const override {
        double table = 2.0 * 32 * plane() / 4, halves = sym_ ? 8.0 * batch() * plane() : 0.0;
        return 8.0 * ((sum_only && sym_ ? 0 : batch()) + 1) * plane() + halves + table;
    }

private:
    // Even kernel: FFT the unique rows along y, fold the unique columns out and FFT them along x,
    // then read K^[qx][qy] = C[fold(qy)][fold(qx)] through the quarter Q[a][b] = C[b][a] (a < hx,
    // b < hy), so the product loop reads it row by row. The two reorderings are blocked transposes.
    void symmetric_products(std::size_t f0, std::size_t nb, EngineWork& w, cfloat* acc) const {
        constexpr std::size_t T = 16;
        const std::size_t mx = this->mx(), my = this->my();
        row_plan_.execute(w.rows.data(), w.rows.data());
        for (std::size_t b = 0; b < nb; ++b) {
            const cfloat* r = w.rows.data() + b * hx_ * my;
            cfloat* cl = w.cols.data() + b * hy_ * mx;
            for (std::size_t j0 = 0; j0 < mx; j0 += T)
                for (std::size_t q0 = 0; q0 < hy_; q0 += T)
                    for (std::size_t jx = j0; jx < std::min(j0 + T, mx); ++jx) {
                        const cfloat* src = r + fold_x_[jx] * my;
                        for (std::size_t qy = q0; qy < std::min(q0 + T, hy_); ++qy) cl[qy * mx + jx] = src[qy];
                    }
        }
        col_plan_.execute(w.cols.data(), w.cols.data());
        if (w.quarter.size() != hx_ * hy_) w.quarter.resize(hx_ * hy_);
        cfloat* Q = w.quarter.data();
        for (std::size_t b = 0; b < nb; ++b) {
            const cfloat* cl = w.cols.data() + b * hy_ * mx;
            for (std::size_t a0 = 0; a0 < hx_; a0 += T)
                for (std::size_t b0 = 0; b0 < hy_; b0 += T)
                    for (std::size_t qb = b0; qb < std::min(b0 + T, hy_); ++qb) {
                        const cfloat* src = cl + qb * mx;
                        for (std::size_t a = a0; a < std::min(a0 + T, hx_); ++a) Q[a * hy_ + qb] = src[a];
                    }
            const cfloat* u = spectra_.data() + (f0 + b) * plane();
            cfloat* out = acc ? acc : w.batch.data() + b * plane();
            for (std::size_t qx = 0; qx < mx; ++qx) {
                const float* k = reinterpret_cast<const float*>(Q + fold_x_[qx] * hy_);
                const float* ur = reinterpret_cast<const float*>(u + qx * my);
                float* o = reinterpret_cast<float*>(out + qx * my);
                // qy < hy reads the quarter row forwards, qy >= hy backwards (fold(qy) = my - qy).
                if (acc) {
                    mac_row(o, ur, k, hy_, 0);
                    mac_row(o + 2 * hy_, ur + 2 * hy_, k, my - hy_, my - hy_);
                } else {
                    mul_row(o, ur, k, hy_, 0);
                    mul_row(o + 2 * hy_, ur + 2 * hy_, k, my - hy_, my - hy_);
                }
            }
        }
    }
    // o[i] (+)= u[i] * k[idx(i)], idx(i) = i (rev == 0) or rev - i, over n complex values.
    static void mac_row(float* o, const float* u, const float* k, std::size_t n, std::size_t rev) {
        for (std::size_t i = 0; i < n; ++i) {
            std::size_t j = rev ? rev - i : i;
            float kr = k[2 * j], ki = k[2 * j + 1], a = u[2 * i], bb = u[2 * i + 1];
            o[2 * i] += a * kr - bb * ki;
            o[2 * i + 1] += a * ki + bb * kr;
        }
    }
    static void mul_row(float* o, const float* u, const float* k, std::size_t n, std::size_t rev) {
        for (std::size_t i = 0; i < n; ++i) {
            std::size_t j = rev ? rev - i : i;
            float kr = k[2 * j], ki = k[2 * j + 1], a = u[2 * i], bb = u[2 * i + 1];
            o[2 * i] = a * kr - bb * ki;
            o[2 * i + 1] = a * ki + bb * kr;
        }
    }

    RsdPropagator prop_;
    SpectralBand band_;
    FftBuffer spectra_;
    bool sym_ = false;
    std::size_t hx_ = 0, hy_ = 0;
    std::vector<std::size_t> fold_x_;
    FftPlan row_plan_, col_plan_;
};

std::size_t centred_to_fft(long m, std::size_t n) {
    long r = m % static_cast<long>(n);
    return static_cast<std::size_t>(r < 0 ? r + static_cast<long>(n) : r);
}
long fft_to_centred(std::size_t q, std::size_t n) {
    return q <= (n - 1) / 2 ? static_cast<long>(q) : static_cast<long>(q) - static_cast<long>(n);
}

class PerspectiveEngine final : public PlaneEngine {
public:
    PerspectiveEngine(const PerspectiveGeometry& g, KernelKind kind, std::size_t batch)
        : g_(g), kind_(kind), batch_(batch ? batch : 1) {
        // |mu - alpha n + d / delta_out| must stay below M/2 for every output/input pair, so the
        // trigonometric interpolation of the sampled kernel never wraps (margin of 8 samples).
        auto need = [&](std::size_t nout, std::size_t nin, double din, double c) {
            double dmin = g.voxel * g.min_scale;
            double ext = nout / 2.0 + (din / dmin) * (nin / 2.0) + std::abs(c) / dmin;
            return next_fast_size(2 * static_cast<std::size_t>(std::ceil(ext)) + 16);
        };
        mx_ = need(g.nx_out, g.nx_in, g.dx_in, g.cx);
        my_ = need(g.ny_out, g.ny_in, g.dy_in, g.cy);
        // The wall lattice sits at positions [M/2 - n_in/2, + n_in) of the centred grid (the input
        // sample of index n_in/2 at the centre), zero elsewhere: the scaled DFT transforms that block.
        sdft_ = std::make_unique<ScaledDft2>(mx_, my_, mx_ / 2 - g.nx_in / 2, g.nx_in, my_ / 2 - g.ny_in / 2, g.ny_in);
        std::vector<int> dims = {static_cast<int>(mx_), static_cast<int>(my_)};
        FftBuffer b(batch_ * plane()), b1(plane());
        fwd_ = FftPlan(dims, static_cast<int>(batch_), b.data(), b.data(), FFTW_FORWARD, kFftPolicy | kFftArraysFree, 1);
        inv_ = FftPlan(dims, static_cast<int>(batch_), b.data(), b.data(), FFTW_BACKWARD, kFftPolicy | kFftArraysFree, 1);
        inv1_ = FftPlan(dims, 1, b1.data(), b1.data(), FFTW_BACKWARD, kFftPolicy | kFftArraysFree, 1);
        shx_.resize(mx_);
        shy_.resize(my_);
        for (std::size_t q = 0; q < mx_; ++q) shx_[q] = (q + mx_ / 2) % mx_;
        for (std::size_t q = 0; q < my_; ++q) shy_[q] = (q + my_ / 2) % my_;
    }
    std::size_t mx() const override { return mx_; }
    std::size_t my() const override { return my_; }
    std::size_t batch() const override { return batch_; }
    std::string name() const override { return "fractional sampling (Eq. 3.7-3.15, chirp scaled DFT)"; }

    void load(const Wavefronts& w) override {
        band_ = w.band;
        wf_ = &w;
    }
    std::unique_ptr<EngineWork> make_work(bool) const override {
        auto w = std::make_unique<EngineWork>();
        w->batch = FftBuffer(batch_ * plane());
        w->batch.zero();
        w->acc = FftBuffer(plane());
        w->sdft = std::make_unique<ScaledDft2::Work>(sdft_->make_work());
        w->scaled.resize(plane());
        w->len.resize(plane());
        w->amp.resize(plane());
        w->val.resize(plane());
        w->step.resize(plane());
        return w;
    }
    void begin_plane(double z, double scale, double kfactor, EngineWork& w) const override {
        w.z = z;
        w.scale = scale;
        w.kfactor = kfactor;
        w.fidx = 0;
        double d = g_.voxel * scale;
        for (std::size_t qx = 0; qx < mx_; ++qx)
            for (std::size_t qy = 0; qy < my_; ++qy) {
                double x = fft_to_centred(qx, mx_) * d + g_.cx, y = fft_to_centred(qy, my_) * d + g_.cy;
                std::size_t i = qx * my_ + qy;
                if (kind_ == KernelKind::Fresnel) {
                    w.len[i] = z + (x * x + y * y) / (2 * z);
                    w.amp[i] = 1.0 / z;
                } else {
                    double r = std::sqrt(x * x + y * y + z * z);
                    w.len[i] = r;
                    w.amp[i] = 1.0 / r;
                }
            }
        if (band_.uniform) {
            for (std::size_t i = 0; i < plane(); ++i) {
                w.val[i] = std::polar(w.amp[i], kfactor * band_.omega[0] * w.len[i]);
                w.step[i] = std::polar(1.0, kfactor * band_.d_omega * w.len[i]);
            }
        }
    }
    void products(std::size_t f0, std::size_t nb, EngineWork& w, cfloat* acc) const override {
        for (std::size_t b = 0; b < nb; ++b) {
            std::size_t f = f0 + b;
            cfloat* k = w.batch.data() + b * plane();
            if (band_.uniform) {
                for (; w.fidx < f; ++w.fidx) cmul_inplace(w.val.data(), w.step.data(), plane());
                for (std::size_t i = 0; i < plane(); ++i) k[i] = static_cast<cfloat>(w.val[i]);
            } else {
                double kk = w.kfactor * band_.omega[f];
                for (std::size_t i = 0; i < plane(); ++i) k[i] = static_cast<cfloat>(std::polar(w.amp[i], kk * w.len[i]));
            }
        }
        fwd_.execute(w.batch.data(), w.batch.data());
        double d = g_.voxel * w.scale;
        for (std::size_t b = 0; b < nb; ++b) {
            sdft_->apply_block(g_.dx_in / d, g_.dy_in / d, wf_->data.data() + (f0 + b) * wf_->npoints, g_.ny_in,
                               w.scaled.data(), *w.sdft);
            cfloat* k = w.batch.data() + b * plane();
            for (std::size_t qx = 0; qx < mx_; ++qx) {
                const cfloat* s = w.scaled.data() + shx_[qx] * my_;
                cfloat* row = k + qx * my_;
                for (std::size_t qy = 0; qy < my_; ++qy) row[qy] *= s[shy_[qy]];
            }
            if (acc) cadd(acc, k, plane());
        }
    }
    void inverse_batch(EngineWork& w) const override { inv_.execute(w.batch.data(), w.batch.data()); }
    void inverse_one(EngineWork& w) const override { inv1_.execute(w.acc.data(), w.acc.data()); }
    void crop(const cfloat* padded, cfloat* out) const override {
        float s = static_cast<float>(g_.dx_in * g_.dy_in / plane());
        for (std::size_t i = 0; i < g_.nx_out; ++i) {
            std::size_t qx = centred_to_fft(static_cast<long>(i) - static_cast<long>(g_.nx_out / 2), mx_);
            for (std::size_t j = 0; j < g_.ny_out; ++j) {
                std::size_t qy = centred_to_fft(static_cast<long>(j) - static_cast<long>(g_.ny_out / 2), my_);
                out[i * g_.ny_out + j] = s * padded[qx * my_ + qy];
            }
        }
    }
    // The wavefronts are read in place (counted by the camera).
    double loaded_bytes(std::size_t) const override { return 0; }
    double work_bytes(bool) const override { return 8.0 * (batch_ + 3) * plane() + 48.0 * plane() + 16.0 * 2 * plane() * 2; }

private:
    PerspectiveGeometry g_;
    KernelKind kind_;
    std::size_t batch_, mx_, my_;
    std::unique_ptr<ScaledDft2> sdft_;
    FftPlan fwd_, inv_, inv1_;
    std::vector<std::size_t> shx_, shy_;
    SpectralBand band_;
    const Wavefronts* wf_ = nullptr;
};

}  // namespace

std::unique_ptr<PlaneEngine> make_rsd_engine(const PlaneGeometry& g, KernelKind kind, std::size_t batch,
                                             bool allow_symmetric) {
    return std::make_unique<RsdEngine>(g, kind, batch, allow_symmetric);
}

std::unique_ptr<PlaneEngine> make_perspective_engine(const PerspectiveGeometry& g, KernelKind kind, std::size_t batch) {
    return std::make_unique<PerspectiveEngine>(g, kind, batch);
}

std::vector<cfloat> perspective_propagate(const PerspectiveGeometry& g, KernelKind kind, const std::vector<cfloat>& u1,
                                          double k, double z, double scale) {
    PerspectiveEngine e(g, kind, 1);
    Wavefronts w;
    w.npoints = g.nx_in * g.ny_in;
    w.data = u1;
    w.band.omega = {k};
    w.band.weight = {1.0f};
    w.band.rows = {0};
    e.load(w);
    auto work = e.make_work(false);
    e.begin_plane(z, scale, 1.0, *work);
    e.products(0, 1, *work, nullptr);
    e.inverse_batch(*work);
    std::vector<cfloat> out(g.nx_out * g.ny_out);
    e.crop(work->batch.data(), out.data());
    return out;
}

std::vector<std::complex<double>> perspective_direct(const PerspectiveGeometry& g, KernelKind kind,
                                                     const std::vector<cfloat>& u1, double k, double z, double scale) {
    double d = g.voxel * scale;
    std::vector<std::complex<double>> out(g.nx_out * g.ny_out);
    for (std::size_t i = 0; i < g.nx_out; ++i)
        for (std::size_t j = 0; j < g.ny_out; ++j) {
            double xo = g.cx + (static_cast<double>(i) - static_cast<double>(g.nx_out / 2)) * d;
            double yo = g.cy + (static_cast<double>(j) - static_cast<double>(g.ny_out / 2)) * d;
            std::complex<double> s = 0;
            for (std::size_t a = 0; a < g.nx_in; ++a)
                for (std::size_t b = 0; b < g.ny_in; ++b) {
                    double xi = (static_cast<double>(a) - static_cast<double>(g.nx_in / 2)) * g.dx_in;
                    double yi = (static_cast<double>(b) - static_cast<double>(g.ny_in / 2)) * g.dy_in;
                    s += std::complex<double>(u1[a * g.ny_in + b]) * kernel_value(kind, xo - xi, yo - yi, z, k);
                }
            out[i * g.ny_out + j] = s * (g.dx_in * g.dy_in);
        }
    return out;
}

}  // namespace nlos::recon

#include "recon/rsd/field_cameras.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "recon/fast_math.h"

namespace nlos::recon {

namespace {

// acc[q] += field[q] exp(i omega t[q]).
NLOS_CLONES void gate_add(cfloat* __restrict acc, const cfloat* __restrict field, const double* __restrict t,
                          double omega, std::size_t n) {
    float* a = reinterpret_cast<float*>(acc);
    const float* u = reinterpret_cast<const float*>(field);
    for (std::size_t q = 0; q < n; ++q) {
        float c, s;
        sincos_f(omega * t[q], c, s);
        const float ur = u[2 * q], ui = u[2 * q + 1];
        a[2 * q] += ur * c - ui * s;
        a[2 * q + 1] += ur * s + ui * c;
    }
}

NLOS_CLONES void norm_add(float* __restrict acc, const cfloat* __restrict field, std::size_t n) {
    const float* u = reinterpret_cast<const float*>(field);
    for (std::size_t q = 0; q < n; ++q) acc[q] += u[2 * q] * u[2 * q] + u[2 * q + 1] * u[2 * q + 1];
}

}  // namespace

ComplexAccumulator::ComplexAccumulator(Volume& v, std::size_t nout, std::size_t nz) : v_(v), nout_(nout), nz_(nz) {
    if (v_.data.empty()) v_.allocate();
    im_.assign(nout * nz, 0.0f);
}

void ComplexAccumulator::add(std::size_t iz, const cfloat* u) {
    for (std::size_t q = 0; q < nout_; ++q) add(iz, q, u[q]);
}

void ComplexAccumulator::finish() {
    const std::size_t n = v_.data.size();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 1 << 16), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t i = r.begin(); i < r.end(); ++i) {
            const double re = v_.data[i], im = im_[i];
            v_.data[i] = static_cast<float>(std::sqrt(re * re + im * im));
        }
    });
    im_ = {};
}

namespace {

class GatedCamera final : public FieldCamera {
public:
    GatedCamera(const CameraGrid& g, Volume& v, bool accumulate) : g_(g), v_(v), accumulate_(accumulate) {}
    void set_run(const SpectralBand& band, double, const Vec3& source) override {
        omega_ = band.omega;
        src_ = source;
    }
    void begin(std::size_t za, std::size_t zb, std::size_t slots) override {
        const std::size_t n = g_.nout(), planes = zb - za;
        sums_.resize(slots);
        for (auto& s : sums_) s.assign(planes * n, cfloat(0));  // reuses the storage of the last run
        t_.resize(planes * n);
        tbb::parallel_for(za, zb, [&](std::size_t iz) {
            for (std::size_t i = 0; i < g_.nx; ++i)
                for (std::size_t j = 0; j < g_.ny; ++j)
                    t_[(iz - za) * n + i * g_.ny + j] = length(Vec3(g_.px(i, iz), g_.py(j, iz), g_.z[iz]) - src_);
        });
        za_ = za;
        if (accumulate_ && !acc_) acc_ = std::make_unique<ComplexAccumulator>(v_, n, g_.nz);
    }
    void add(std::size_t f, std::size_t iz, const cfloat* field, std::size_t slot) override {
        const std::size_t n = g_.nout(), r = iz - za_;
        gate_add(sums_[slot].data() + r * n, field, t_.data() + r * n, omega_[f], n);
    }
    void finish(std::size_t za, std::size_t zb) override {
        const std::size_t n = g_.nout(), nz = g_.nz;
        tbb::parallel_for(za, zb, [&](std::size_t iz) {
            const std::size_t r = iz - za;
            for (std::size_t q = 0; q < n; ++q) {
                cfloat s = 0;
                for (const auto& sl : sums_) s += sl[r * n + q];
                if (accumulate_)
                    acc_->add(iz, q, s);
                else
                    v_.data[q * nz + iz] = std::abs(s);
            }
        });
    }
    void complete() override {
        if (!accumulate_) return;
        sums_.clear();
        t_ = {};
        if (acc_) acc_->finish();
        acc_.reset();
    }
    double run_bytes(std::size_t planes, std::size_t slots, std::size_t) const override {
        return (8.0 * slots + 8.0) * planes * g_.nout();
    }
    double held_bytes() const override { return accumulate_ ? 8.0 * g_.nz * g_.nout() : 0.0; }

private:
    CameraGrid g_;
    Volume& v_;
    bool accumulate_;
    std::vector<double> omega_;
    Vec3 src_;
    std::size_t za_ = 0;
    std::vector<std::vector<cfloat>> sums_;    // per thread, [plane of the run][q]
    std::vector<double> t_;                    // gate times, [plane of the run][q]
    std::unique_ptr<ComplexAccumulator> acc_;  // over laser points and frequency blocks
};

class PhotoCamera final : public FieldCamera {
public:
    PhotoCamera(const CameraGrid& g, Volume& v) : g_(g), v_(v) {}
    void set_run(const SpectralBand&, double quadrature, const Vec3&) override { inv_q_ = 1.0 / quadrature; }
    void begin(std::size_t za, std::size_t zb, std::size_t slots) override {
        sums_.resize(slots);
        for (auto& s : sums_) s.assign((zb - za) * g_.nout(), 0.0f);
        za_ = za;
    }
    void add(std::size_t, std::size_t iz, const cfloat* field, std::size_t slot) override {
        norm_add(sums_[slot].data() + (iz - za_) * g_.nout(), field, g_.nout());
    }
    // sum_f |u_f|^2 dOmega / 2pi (Parseval), u_f already carrying one dOmega / 2pi.
    void finish(std::size_t za, std::size_t zb) override {
        const std::size_t n = g_.nout(), nz = g_.nz;
        tbb::parallel_for(za, zb, [&](std::size_t iz) {
            for (std::size_t q = 0; q < n; ++q) {
                double s = 0;
                for (const auto& sl : sums_) s += sl[(iz - za) * n + q];
                v_.data[q * nz + iz] += static_cast<float>(s * inv_q_);
            }
        });
    }
    double run_bytes(std::size_t planes, std::size_t slots, std::size_t) const override {
        return 4.0 * slots * planes * g_.nout();
    }

private:
    CameraGrid g_;
    Volume& v_;
    double inv_q_ = 1;
    std::size_t za_ = 0;
    std::vector<std::vector<float>> sums_;
};

class TransientCamera final : public FieldCamera {
public:
    TransientCamera(const CameraGrid& g, Volume& v, std::vector<std::size_t> frames, std::size_t n_tr, double tau0,
                    bool confocal)
        : g_(g), v_(v), frames_(std::move(frames)), n_tr_(n_tr), tau0_(tau0), confocal_(confocal) {
        FftBuffer proto(g.ny * n_tr);
        plan_ = FftPlan({static_cast<int>(n_tr)}, static_cast<int>(g.ny), proto.data(), proto.data(), FFTW_BACKWARD,
                        kFftPolicy | kFftArraysFree, 1);
    }
    void set_run(const SpectralBand& band, double, const Vec3&) override {
        if (band.n_fft != n_tr_) throw Error("rsd-transient: unexpected FFT length");
        band_ = band;
    }
    void begin(std::size_t za, std::size_t zb, std::size_t) override {
        fields_ = big_buffer((zb - za) * band_.size() * g_.nout(), false);  // every entry is written by add()
        za_ = za;
    }
    void add(std::size_t f, std::size_t iz, const cfloat* field, std::size_t) override {
        const std::size_t n = g_.nout();
        std::copy(field, field + n, fields_.data() + ((iz - za_) * band_.size() + f) * n);
    }
    // Per voxel: P(t_j) = sum_f u_f e^{i Omega_f (t_j - t_ref)}, t_j = tau0 + j dt, by one inverse FFT of
    // the band placed at its bins (Omega_f = 2 pi m_f / (N dt)).
    void finish(std::size_t za, std::size_t zb) override {
        const std::size_t nx = g_.nx, ny = g_.ny, nz = g_.nz, n = g_.nout(), nf = band_.size(), nvox = n * nz;
        tbb::enumerable_thread_specific<FftBuffer> bufs([&] { return FftBuffer(ny * n_tr_); });
        tbb::parallel_for(std::size_t(0), (zb - za) * nx, [&](std::size_t task) {
            const std::size_t iz = za + task / nx, i = task % nx;
            FftBuffer& tb = bufs.local();
            tb.zero();
            const double tref = confocal_ ? 2 * g_.z[iz] : 0.0;
            for (std::size_t f = 0; f < nf; ++f) {
                cfloat ph = static_cast<cfloat>(std::polar(1.0, band_.omega[f] * (tau0_ - tref)));
                const cfloat* u = fields_.data() + ((iz - za) * nf + f) * n + i * ny;
                for (std::size_t j = 0; j < ny; ++j) tb[j * n_tr_ + band_.rows[f]] = u[j] * ph;
            }
            plan_.execute(tb.data(), tb.data());
            for (std::size_t fr = 0; fr < frames_.size(); ++fr)
                for (std::size_t j = 0; j < ny; ++j)
                    v_.data[fr * nvox + (i * ny + j) * nz + iz] = std::abs(tb[j * n_tr_ + frames_[fr]]);
        });
        fields_ = FftBuffer();
    }
    double run_bytes(std::size_t planes, std::size_t slots, std::size_t nf) const override {
        return 8.0 * planes * nf * g_.nout() + 8.0 * slots * g_.ny * n_tr_;
    }

private:
    CameraGrid g_;
    Volume& v_;
    std::vector<std::size_t> frames_;
    std::size_t n_tr_;
    double tau0_;
    bool confocal_;
    SpectralBand band_;
    FftPlan plan_;
    FftBuffer fields_;
    std::size_t za_ = 0;
};

}  // namespace

std::unique_ptr<FieldCamera> make_gated_camera(const CameraGrid& g, Volume& v, bool accumulate) {
    return std::make_unique<GatedCamera>(g, v, accumulate);
}
std::unique_ptr<FieldCamera> make_photo_camera(const CameraGrid& g, Volume& v) {
    return std::make_unique<PhotoCamera>(g, v);
}
std::unique_ptr<FieldCamera> make_transient_camera(const CameraGrid& g, Volume& v, std::vector<std::size_t> frame_bins,
                                                   std::size_t n_tr, double tau0, bool confocal) {
    return std::make_unique<TransientCamera>(g, v, std::move(frame_bins), n_tr, tau0, confocal);
}

}  // namespace nlos::recon

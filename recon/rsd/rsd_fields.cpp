#include "recon/rsd/rsd_fields.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/threads.h"
#include "core/units.h"
#include "recon/fast_math.h"

namespace nlos::recon {

// Per-thread scratch of run(), kept from one run to the next.
struct FieldPropagator::Work {
    FftBuffer X;
    std::vector<std::size_t> dirty;  // rows of X holding values
    std::vector<cfloat> field;
    std::unique_ptr<PlaneOutput::Work> out;
    std::vector<double> kz, k;
    std::vector<int> lo, len;
    std::vector<float> sr, si;
};

FieldPropagator::~FieldPropagator() = default;

namespace {

// Y = on ? Y * (cr + i ci) : Y; X = on(j) ? Y : 0, then Y *= s; over one row's stored values.
NLOS_CLONES void emit_row(cfloat* __restrict X, cfloat* __restrict Y, const float* __restrict sr,
                          const float* __restrict si, const int* __restrict lo, const int* __restrict len,
                          std::size_t n, int j) {
    float* y = reinterpret_cast<float*>(Y);
    float* x = reinterpret_cast<float*>(X);
    for (std::size_t i = 0; i < n; ++i) {
        const float yr = y[2 * i], yi = y[2 * i + 1];
        const bool on = static_cast<unsigned>(j - lo[i]) <= static_cast<unsigned>(len[i]);
        x[2 * i] = on ? yr : 0.0f;
        x[2 * i + 1] = on ? yi : 0.0f;
        y[2 * i] = yr * sr[i] - yi * si[i];
        y[2 * i + 1] = yr * si[i] + yi * sr[i];
    }
}

// The step exp(i dz kz) per stored value, and on the first run the phase of the first plane:
// Y *= i amp exp(i z0 kz) (amp = 2 pi / kz, or 2 pi / k for the Fresnel kernel; 0 when evanescent).
template <bool fresnel>
NLOS_CLONES void steps(const double* __restrict kz, double k, double z0, double dz, bool first, cfloat* __restrict Y,
                       float* __restrict sr, float* __restrict si, std::size_t n) {
    float* y = reinterpret_cast<float*>(Y);
    for (std::size_t i = 0; i < n; ++i) {
        float c, s;
        sincos_f(dz * kz[i], c, s);
        sr[i] = c;
        si[i] = s;
        if (first) {
            float a, b;
            sincos_f(z0 * kz[i], a, b);
            const bool on = kz[i] != 0;
            const float g = on ? static_cast<float>(2 * kPi / (fresnel ? k : (on ? kz[i] : 1.0))) : 0.0f;
            const float yr = y[2 * i], yi = y[2 * i + 1];
            // (yr + i yi) * i g * (a + i b)
            const float pr = -g * yi, pi = g * yr;
            y[2 * i] = pr * a - pi * b;
            y[2 * i + 1] = pr * b + pi * a;
        }
    }
}

}  // namespace

FieldPropagator::FieldPropagator(const SpectralPlane& p, const PlaneOutput& out, std::vector<double> omega,
                                 double kfactor, double z0, double dz, std::size_t nz)
    : p_(&p), out_(&out), omega_(std::move(omega)), kfactor_(kfactor), z0_(z0), dz_(dz), nz_(nz) {
    const std::size_t mx = p.mx(), my = p.my();
    const bool fresnel = p.kind() == KernelKind::Fresnel;
    freqs_.resize(omega_.size());
    for (std::size_t f = 0; f < omega_.size(); ++f) {
        const double k = kfactor_ * omega_[f], k2 = k * k;
        Freq& F = freqs_[f];
        F.offset = stored_;
        for (std::size_t qx = 0; qx < mx; ++qx) {
            const double kx2 = p.kx(qx) * p.kx(qx);
            if (!fresnel && !(kx2 < k2)) continue;
            Row r;
            r.qx = qx;
            r.offset = stored_;
            // Largest half-width h with every |signed qy| <= h propagating (|kappa| < k).
            std::size_t h = 0;
            if (fresnel) {
                h = my / 2;
            } else {
                while (h < my / 2) {
                    const double ky = 2 * kPi * static_cast<double>(h + 1) / (my * p.dy());
                    if (!(kx2 + ky * ky < k2)) break;
                    ++h;
                }
            }
            r.full = h >= my / 2;
            r.half = r.full ? my / 2 : h;
            stored_ += r.count(my);
            F.row_half = std::max<std::size_t>(F.row_half, static_cast<std::size_t>(std::labs(p.sx(qx))));
            F.rows.push_back(r);
        }
        F.count = stored_ - F.offset;
    }
}

std::size_t FieldPropagator::slots() { return thread_slots(); }

double FieldPropagator::work_bytes() const {
    std::size_t most = 0;
    for (const Freq& F : freqs_) most = std::max(most, F.count);
    return 8.0 * p_->plane() + 24.0 * most + 8.0 * out_->nx() * out_->ny() + out_->work_bytes();
}

void FieldPropagator::load(const Wavefronts& w) {
    const SpectralPlane& p = *p_;
    const std::size_t nf = omega_.size(), my = p.my(), plane = p.plane();
    if (w.band.size() != nf) throw Error("FieldPropagator::load: band size mismatch");
    state_ = big_buffer(std::max<std::size_t>(stored_, 1), false);  // every stored value is written below
    p.spectra(w.data.data(), nf, w.npoints, [&](std::size_t f0, std::size_t nb, const cfloat* planes) {
        for (std::size_t b = 0; b < nb; ++b) {
            const Freq& F = freqs_[f0 + b];
            const cfloat* S = planes + b * plane;
            for (const Row& r : F.rows) {
                const cfloat* row = S + r.qx * my;
                cfloat* dst = state_.data() + r.offset;
                if (r.full) {
                    std::copy(row, row + my, dst);
                } else {
                    std::copy(row, row + r.half + 1, dst);
                    std::copy(row + my - r.half, row + my, dst + r.half + 1);
                }
            }
        }
    });
    next_ = 0;
}

void FieldPropagator::run(std::size_t ja, std::size_t jb, const Sink& sink) {
    if (ja != next_ || jb > nz_ || jb < ja) throw Error("FieldPropagator::run: runs must follow one another");
    const std::size_t my = p_->my(), nout = out_->nx() * out_->ny();
    const bool first = ja == 0;
    std::size_t most = 0;
    for (const Freq& F : freqs_) most = std::max(most, F.count);
    if (!works_)
        works_ = std::make_unique<tbb::enumerable_thread_specific<std::unique_ptr<Work>>>([this, most, my, nout] {
            auto w = std::make_unique<Work>();
            w->X = FftBuffer(p_->plane());
            w->X.zero();
            w->field.resize(nout);
            w->out = out_->make_work();
            w->kz.resize(most);
            w->k.resize(my);
            w->lo.resize(most);
            w->len.resize(most);
            w->sr.resize(most);
            w->si.resize(most);
            return w;
        });
    // Frequencies are dealt to the slots round-robin and each slot runs its own in order, so what a
    // sink accumulates per slot, and in which order, does not depend on the scheduling: the output
    // is the same for every run with the same thread count.
    const std::size_t nslots = std::min(slots(), freqs_.size());
    tbb::parallel_for(std::size_t(0), nslots, std::size_t(1), [&](std::size_t slot) {
        for (std::size_t f = slot; f < freqs_.size(); f += nslots) run_frequency(f, slot, ja, jb, first, sink);
    });
    next_ = jb;
}

void FieldPropagator::run_frequency(std::size_t f, std::size_t slot, std::size_t ja, std::size_t jb, bool first,
                                    const Sink& sink) {
    const SpectralPlane& p = *p_;
    const std::size_t my = p.my();
    const bool fresnel = p.kind() == KernelKind::Fresnel;
    {
        Work& w = *works_->local();
        const Freq& F = freqs_[f];
        const double k = kfactor_ * omega_[f];
        std::fill(w.k.begin(), w.k.end(), k);
        cfloat* Y = state_.data() + F.offset;
        // Decisions and steps of every stored value (global plane indices).
        for (const Row& r : F.rows) {
            const std::size_t o = r.offset - F.offset;
            auto range = [&](std::size_t q0, std::size_t n, std::size_t at) {
                term_planes(p.kind(), w.k.data(), p.kx(r.qx), p.ky_data() + q0, n, p.window(), z0_, dz_, nz_,
                            &w.kz[o + at], &w.lo[o + at], &w.len[o + at]);
            };
            if (r.full) {
                range(0, my, 0);
            } else {
                range(0, r.half + 1, 0);
                if (r.half) range(my - r.half, r.half, r.half + 1);
            }
        }
        if (fresnel)
            steps<true>(w.kz.data(), k, z0_, dz_, first, Y, w.sr.data(), w.si.data(), F.count);
        else
            steps<false>(w.kz.data(), k, z0_, dz_, first, Y, w.sr.data(), w.si.data(), F.count);
        for (std::size_t j = ja; j < jb; ++j) {
            for (std::size_t qx : w.dirty) std::fill(w.X.data() + qx * my, w.X.data() + (qx + 1) * my, cfloat(0));
            w.dirty.clear();
            for (const Row& r : F.rows) {
                const std::size_t o = r.offset - F.offset;
                cfloat* X = w.X.data() + r.qx * my;
                const int jj = static_cast<int>(j);
                if (r.full) {
                    emit_row(X, Y + o, &w.sr[o], &w.si[o], &w.lo[o], &w.len[o], my, jj);
                } else {
                    emit_row(X, Y + o, &w.sr[o], &w.si[o], &w.lo[o], &w.len[o], r.half + 1, jj);
                    const std::size_t b = o + r.half + 1;
                    if (r.half) emit_row(X + my - r.half, Y + b, &w.sr[b], &w.si[b], &w.lo[b], &w.len[b], r.half, jj);
                }
                w.dirty.push_back(r.qx);
            }
            out_->apply(j, w.X.data(), F.row_half, w.field.data(), *w.out);
            sink(f, j, w.field.data(), slot);
        }
    }
}

}  // namespace nlos::recon

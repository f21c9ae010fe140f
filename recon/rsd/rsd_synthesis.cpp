#include "recon/rsd/rsd_synthesis.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/units.h"
#include "recon/fast_math.h"

namespace nlos::recon {

namespace {

constexpr std::size_t L = GatedSynthesis::kLanes;
constexpr std::size_t F = 4;  // frequencies advanced together in the inner loop

// 16 lanes as one GCC vector: one AVX-512 register, two AVX2 or four SSE registers, per clone.
typedef float vf __attribute__((vector_size(64)));
typedef int vi __attribute__((vector_size(64)));
typedef unsigned vu __attribute__((vector_size(64)));
static_assert(sizeof(vf) == L * sizeof(float), "one vector per lane group");

// The terms of F frequencies x L lanes at the start of a run of planes: phasor p (coefficient times
// exp(i z_start kz)), step s = exp(i dz kz), and each term's run-relative plane interval
// [lo, lo + len] (inactive: lo = 2^30, len = 0).
struct Chunk {
    vf pr[F], pi[F], sr[F], si[F];
    vi lo[F], len[F];
};

// The recurrence over planes j in [j0, j1) of a chunk: acc[j] += p where active, p *= s. The
// chunk's state stays in registers and is written back for the next run of planes. Masked = false
// where every active term is on (an inactive term has p = 0 and adds nothing either way).
template <bool Masked>
NLOS_CLONES void run_chunk(Chunk& c, int j0, int j1, float* __restrict acc) {
    vf pr0 = c.pr[0], pr1 = c.pr[1], pr2 = c.pr[2], pr3 = c.pr[3];
    vf pi0 = c.pi[0], pi1 = c.pi[1], pi2 = c.pi[2], pi3 = c.pi[3];
    const vf sr0 = c.sr[0], sr1 = c.sr[1], sr2 = c.sr[2], sr3 = c.sr[3];
    const vf si0 = c.si[0], si1 = c.si[1], si2 = c.si[2], si3 = c.si[3];
    const vi lo0 = c.lo[0], lo1 = c.lo[1], lo2 = c.lo[2], lo3 = c.lo[3];
    const vu n0 = (vu)c.len[0], n1 = (vu)c.len[1], n2 = (vu)c.len[2], n3 = (vu)c.len[3];
    for (int j = j0; j < j1; ++j) {
        vf ar, ai;
        float* a = acc + static_cast<std::size_t>(j) * 2 * L;
        __builtin_memcpy(&ar, a, sizeof ar);
        __builtin_memcpy(&ai, a + L, sizeof ai);
        const vi jv = vi{} + j;
#define NLOS_TERM(pr, pi, sr, si, lo, n)            \
    {                                               \
        if (Masked) {                               \
            const vi on = (vi)((vu)(jv - lo) <= n); \
            ar += (vf)((vi)pr & on);                \
            ai += (vf)((vi)pi & on);                \
        } else {                                    \
            ar += pr;                               \
            ai += pi;                               \
        }                                           \
        const vf r = pr * sr - pi * si;             \
        pi = pr * si + pi * sr;                     \
        pr = r;                                     \
    }
        NLOS_TERM(pr0, pi0, sr0, si0, lo0, n0)
        NLOS_TERM(pr1, pi1, sr1, si1, lo1, n1)
        NLOS_TERM(pr2, pi2, sr2, si2, lo2, n2)
        NLOS_TERM(pr3, pi3, sr3, si3, lo3, n3)
#undef NLOS_TERM
        __builtin_memcpy(a, &ar, sizeof ar);
        __builtin_memcpy(a + L, &ai, sizeof ai);
    }
    c.pr[0] = pr0, c.pr[1] = pr1, c.pr[2] = pr2, c.pr[3] = pr3;
    c.pi[0] = pi0, c.pi[1] = pi1, c.pi[2] = pi2, c.pi[3] = pi3;
}

// The chunk's phasors: p = c * i amp * exp(i za kz), s = exp(i dz kz), with amp = 2 pi / kz (RSD)
// or 2 pi / k (Fresnel) and c the stored coefficient (rows[c]: kLanes real parts, then kLanes
// imaginary). Inactive terms (lo == kInactivePlane) get p = 0.
template <bool fresnel>
NLOS_CLONES void chunk_phasors(Chunk& c, const double* kz, const double* k, double za, double dz,
                               const float* const* rows) {
    float* pr = reinterpret_cast<float*>(c.pr);
    float* pi = reinterpret_cast<float*>(c.pi);
    float* sr = reinterpret_cast<float*>(c.sr);
    float* si = reinterpret_cast<float*>(c.si);
    const int* lo = reinterpret_cast<const int*>(c.lo);
    for (std::size_t f = 0; f < F; ++f) {
        const float* re = rows[f];
        const float* im = re + L;
        for (std::size_t l = 0; l < L; ++l) {
            const std::size_t i = f * L + l;
            float a, b, e, d;
            sincos_f(za * kz[i], a, b);
            sincos_f(dz * kz[i], e, d);
            const bool on = lo[i] != kInactivePlane;
            const double amp = 2 * kPi / (fresnel ? k[f] : (on ? kz[i] : 1.0));
            const float g = on ? static_cast<float>(amp) : 0.0f;
            // c * i g = (-g c_i, g c_r)
            const float xr = -g * im[l], xi = g * re[l];
            pr[i] = xr * a - xi * b;
            pi[i] = xr * b + xi * a;
            sr[i] = e;
            si[i] = d;
        }
    }
}

}  // namespace

GatedSynthesis::GatedSynthesis(const SpectralPlane& p, std::vector<double> omega, double kfactor)
    : p_(&p), omega_(std::move(omega)), kfactor_(kfactor) {
    if (!std::is_sorted(omega_.begin(), omega_.end())) throw Error("GatedSynthesis: the band must be ascending");
    const std::size_t mx = p.mx(), my = p.my(), ngy = (my + L - 1) / L, nf = omega_.size();
    groups_.reserve(mx * ngy);
    std::size_t off = 0;
    for (std::size_t qx = 0; qx < mx; ++qx)
        for (std::size_t gy = 0; gy < ngy; ++gy) {
            Group g;
            g.qx = qx;
            g.qy0 = gy * L;
            g.lanes = std::min(L, my - g.qy0);
            double kmin2 = std::numeric_limits<double>::infinity();
            for (std::size_t l = 0; l < g.lanes; ++l) {
                double kx = p.kx(qx), ky = p.ky(g.qy0 + l);
                kmin2 = std::min(kmin2, kx * kx + ky * ky);
            }
            // First frequency at which some lane propagates (the Fresnel kernel has no evanescent part).
            g.f_lo = 0;
            if (p.kind() == KernelKind::Rsd)
                while (g.f_lo < nf && !(kfactor_ * omega_[g.f_lo] * kfactor_ * omega_[g.f_lo] > kmin2)) ++g.f_lo;
            g.offset = off;
            off += (nf - g.f_lo) * 2 * L;
            groups_.push_back(g);
        }
    stored_floats_ = off;
}

void GatedSynthesis::load(const Wavefronts& w, std::size_t first) {
    const SpectralPlane& p = *p_;
    const std::size_t nf = w.band.size(), plane = p.plane(), my = p.my();
    if (first + nf > omega_.size()) throw Error("GatedSynthesis::load: band size mismatch");
    // Every entry is written once the whole band is loaded.
    if (store_.size() == 0) store_ = big_buffer((stored_floats_ + 1) / 2, false);
    float* const store = reinterpret_cast<float*>(store_.data());
    p.spectra(w.data.data(), nf, w.npoints, [&](std::size_t f0, std::size_t nb, const cfloat* planes) {
        for (std::size_t b = 0; b < nb; ++b) {
            const std::size_t f = first + f0 + b;
            const cfloat* S = planes + b * plane;
            for (std::size_t gi = 0; gi < groups_.size(); ++gi) {
                const Group& g = groups_[gi];
                if (f < g.f_lo) continue;
                float* re = store + g.offset + (f - g.f_lo) * 2 * L;
                float* im = re + L;
                const cfloat* u = S + g.qx * my + g.qy0;
                for (std::size_t l = 0; l < g.lanes; ++l) {
                    re[l] = u[l].real();
                    im[l] = u[l].imag();
                }
                for (std::size_t l = g.lanes; l < L; ++l) re[l] = im[l] = 0.0f;
            }
        }
    });
}

void GatedSynthesis::synthesize(double z0, double dz, std::size_t ja, std::size_t jb, cfloat* out) const {
    const SpectralPlane& p = *p_;
    const std::size_t nf = omega_.size(), plane = p.plane(), my = p.my(), nj = jb - ja;
    const double za = z0 + static_cast<double>(ja) * dz;
    struct Work {
        std::vector<float> acc;
        Chunk chunk;
        alignas(64) double kz[F * L], k[F * L], ky[F * L], kc[F];
    };
    tbb::enumerable_thread_specific<Work> works([&] {
        Work w;
        w.acc.resize(nj * 2 * L);
        return w;
    });
    const bool fresnel = p.kind() == KernelKind::Fresnel;
    const float* const store = reinterpret_cast<const float*>(store_.data());
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, groups_.size(), 16), [&](const tbb::blocked_range<std::size_t>& r) {
            Work& w = works.local();
            for (std::size_t gi = r.begin(); gi != r.end(); ++gi) {
                const Group& g = groups_[gi];
                std::fill(w.acc.begin(), w.acc.end(), 0.0f);
                // Padded lanes and frequencies repeat a real one and are switched off after the decisions.
                for (std::size_t i = 0; i < F * L; ++i) w.ky[i] = p.ky(g.qy0 + std::min(i % L, g.lanes - 1));
                for (std::size_t f0 = g.f_lo; f0 < nf; f0 += F) {
                    const std::size_t fn = std::min(F, nf - f0);
                    const float* rows[F];
                    for (std::size_t c = 0; c < F; ++c) {
                        w.kc[c] = kfactor_ * omega_[f0 + std::min(c, fn - 1)];
                        for (std::size_t l = 0; l < L; ++l) w.k[c * L + l] = w.kc[c];
                        rows[c] = store + g.offset + (f0 + std::min(c, fn - 1) - g.f_lo) * 2 * L;
                    }
                    int* lo = reinterpret_cast<int*>(w.chunk.lo);
                    int* len = reinterpret_cast<int*>(w.chunk.len);
                    term_planes(p.kind(), w.k, p.kx(g.qx), w.ky, F * L, p.window(), za, dz, nj, w.kz, lo, len);
                    if (fn < F || g.lanes < L)
                        for (std::size_t i = 0; i < F * L; ++i)
                            if (i / L >= fn || i % L >= g.lanes) {
                                lo[i] = kInactivePlane;
                                len[i] = 0;
                            }
                    int jmax = -1, lo_max = 0, hi_min = kInactivePlane;
                    for (std::size_t i = 0; i < F * L; ++i) {
                        const bool on = lo[i] != kInactivePlane;
                        jmax = std::max(jmax, on ? lo[i] + len[i] : -1);
                        lo_max = std::max(lo_max, on ? lo[i] : 0);
                        hi_min = std::min(hi_min, on ? lo[i] + len[i] : kInactivePlane);
                    }
                    if (jmax < 0) continue;
                    if (fresnel)
                        chunk_phasors<true>(w.chunk, w.kz, w.kc, za, dz, rows);
                    else
                        chunk_phasors<false>(w.chunk, w.kz, w.kc, za, dz, rows);
                    // Planes where every active term is on run without the mask.
                    const int a = std::min(lo_max, jmax + 1), b = std::max(a, std::min(hi_min + 1, jmax + 1));
                    if (a > 0) run_chunk<true>(w.chunk, 0, a, w.acc.data());
                    if (b > a) run_chunk<false>(w.chunk, a, b, w.acc.data());
                    if (jmax + 1 > b) run_chunk<true>(w.chunk, b, jmax + 1, w.acc.data());
                }
                for (std::size_t j = 0; j < nj; ++j) {
                    const float* ar = &w.acc[j * 2 * L];
                    cfloat* o = out + j * plane + g.qx * my + g.qy0;
                    for (std::size_t l = 0; l < g.lanes; ++l) o[l] = cfloat(ar[l], ar[L + l]);
                }
            }
        });
}

std::vector<std::complex<double>> gated_spectrum_reference(const SpectralPlane& p, const Wavefronts& w, double kfactor,
                                                           double za, double dz, std::size_t j) {
    const double z = za + static_cast<double>(j) * dz;
    const std::size_t mx = p.mx(), my = p.my(), nx = p.nx_in(), ny = p.ny_in();
    std::vector<std::complex<double>> out(mx * my, 0.0);
    for (std::size_t f = 0; f < w.band.size(); ++f) {
        const cfloat* u = &w.data[f * w.npoints];
        const double k = kfactor * w.band.omega[f];
        for (std::size_t qx = 0; qx < mx; ++qx)
            for (std::size_t qy = 0; qy < my; ++qy) {
                TfTerm t = tf_term(p.kind(), p.kx(qx), p.ky(qy), k, p.window());
                PlaneRange r = active_planes(t, za, dz, j + 1);  // the rule synthesize() applies
                if (!(r.lo <= static_cast<long>(j) && static_cast<long>(j) <= r.hi)) continue;
                std::complex<double> T = std::complex<double>(0.0, t.amp) * std::polar(1.0, z * t.kz);
                std::complex<double> s = 0;
                for (std::size_t a = 0; a < nx; ++a)
                    for (std::size_t b = 0; b < ny; ++b)
                        s += std::complex<double>(u[a * ny + b]) *
                             std::polar(1.0, -2 * kPi * (double(qx * a % mx) / mx + double(qy * b % my) / my));
                out[qx * my + qy] += s * T;
            }
    }
    return out;
}

}  // namespace nlos::recon

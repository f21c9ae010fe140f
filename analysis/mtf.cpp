#include "analysis/mtf.h"

#include <algorithm>
#include <cmath>
#include <complex>

#include "analysis/window.h"
#include "core/error.h"
#include "core/fft.h"
#include "core/units.h"

namespace nlos::analysis {

const char* to_string(MtfModel m) {
    switch (m) {
        case MtfModel::Planar: return "planar";
        case MtfModel::Spherical: return "spherical";
        case MtfModel::Elliptical: return "elliptical";
    }
    return "?";
}

MtfModel mtf_model_from_string(const std::string& s) {
    if (s == "planar") return MtfModel::Planar;
    if (s == "spherical") return MtfModel::Spherical;
    if (s == "elliptical") return MtfModel::Elliptical;
    throw InputError("--model", "unknown MTF model '" + s + "' (planar, spherical, elliptical)");
}

Mtf3 numerical_mtf(const Vec3& p, const Layout& layout, const MtfOptions& o) {
    validate_layout(layout, "layout");
    validate_point(p, "point");
    if (o.n < 8 || o.n % 2) throw InputError("--n", "voxels per side must be even and >= 8");
    if (o.n > 256) throw InputError("--n", "at most 256 voxels per side");
    if (!(o.window > 0)) throw InputError("--window", "window must be positive");
    if (p.z <= 0.5 * o.window)
        throw InputError("--window", "window of side " + std::to_string(o.window) +
                                         " m around z = " + std::to_string(p.z) + " m reaches the wall");
    if (o.model == MtfModel::Spherical && !layout.confocal())
        throw InputError("--model", "the spherical model needs a confocal layout (use elliptical)");
    double voxel = o.window / o.n;
    if (!(o.nu_c > 0) || !(o.rel_bandwidth > 0)) throw InputError("--nu", "band must be positive");
    double f_top = o.nu_c * (1 + o.rel_bandwidth) * 2;
    if (f_top > 0.5 / voxel)
        throw InputError("--nu", "band reaches " + std::to_string(f_top) + " cycles/m, beyond the voxel Nyquist " +
                                     std::to_string(0.5 / voxel));
    // Gaussian envelope in path length whose spectrum has FWHM rel_bandwidth * nu_c.
    double sigma_nu = o.rel_bandwidth * o.nu_c / (2 * std::sqrt(2 * std::log(2.0)));
    double sigma_t = 1 / (2 * kPi * sigma_nu);
    std::size_t n = o.n;

    struct PairGeo {
        Vec3 l, s, b;
        double tp, yp;
    };
    std::vector<PairGeo> pg;
    pg.reserve(layout.pairs());
    layout.for_each_pair([&](const Vec3& l, const Vec3& s) {
        double rl = length(p - l), rs = length(p - s);
        Vec3 b = normalize(l - p) + normalize(s - p);
        pg.push_back({l, s, b, rl + rs, o.falloff ? 1 / (rl * rl * rs * rs) : 1.0});
    });

    FftBuffer buf(n * n * n);
    buf.zero();
    fill_windowed_cube(buf, n, voxel, [&](const Vec3& d, double tx, double ty, double tz) {
        Vec3 x = p + d;
        std::complex<double> acc = 0;
        for (auto& q : pg) {
            double tau, w = q.yp;
            if (o.model == MtfModel::Planar) {
                tau = -dot(q.b, d);
                if (o.falloff) {
                    double rl = length(x - q.l), rs = length(x - q.s);
                    w /= rl * rl * rs * rs;
                }
            } else {
                double rl = length(x - q.l), rs = length(x - q.s);
                tau = rl + rs - q.tp;
                if (o.falloff) w /= rl * rl * rs * rs;
            }
            double env = std::exp(-0.5 * tau * tau / (sigma_t * sigma_t));
            double ph = 2 * kPi * o.nu_c * tau;
            acc += w * env * std::complex<double>(std::cos(ph), std::sin(ph));
        }
        double t = tx * ty * tz;
        return cfloat(float(acc.real() * t), float(acc.imag() * t));
    });
    int nn = static_cast<int>(n);
    FftPlan plan({nn, nn, nn}, 1, buf.data(), buf.data(), FFTW_FORWARD, kFftPolicy, o.threads);
    plan.execute();
    Mtf3 m;
    m.n = n;
    m.df = 1.0 / o.window;
    m.voxel = voxel;
    m.mag.assign(n * n * n, 0.0f);
    // The kernel runs as exp(-j 2 pi nu b.d): FFTW's forward sign puts it at f = -nu b = nu |b| (outward).
    auto sh = [n](std::size_t i) { return fft_centred_position(i, n); };
    std::vector<float> half(n * n * n);
    for (std::size_t ix = 0; ix < n; ++ix)
        for (std::size_t iy = 0; iy < n; ++iy)
            for (std::size_t iz = 0; iz < n; ++iz)
                half[(sh(ix) * n + sh(iy)) * n + sh(iz)] = std::abs(buf[(ix * n + iy) * n + iz]);
    // The real pulse is (s + s*)/2: its spectrum is half the analytic one at f plus half at -f.
    auto neg = [&](std::size_t i) { return i == 0 ? 0 : n - i; };
    for (std::size_t ix = 0; ix < n; ++ix)
        for (std::size_t iy = 0; iy < n; ++iy)
            for (std::size_t iz = 0; iz < n; ++iz)
                m.mag[(ix * n + iy) * n + iz] =
                    0.5f * (half[(ix * n + iy) * n + iz] + half[(neg(ix) * n + neg(iy)) * n + neg(iz)]);
    return m;
}

double Mtf3::sample(const Vec3& f) const {
    double c[3];
    long i0[3];
    for (int k = 0; k < 3; ++k) {
        double u = f[k] / df + 0.5 * n;
        if (u < 0 || u > n - 1) return 0;
        i0[k] = std::min(static_cast<long>(std::floor(u)), static_cast<long>(n) - 2);
        c[k] = u - i0[k];
    }
    double v = 0;
    for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b)
            for (int e = 0; e < 2; ++e) {
                double w = (a ? c[0] : 1 - c[0]) * (b ? c[1] : 1 - c[1]) * (e ? c[2] : 1 - c[2]);
                v += w * at(i0[0] + a, i0[1] + b, i0[2] + e);
            }
    return v;
}

std::vector<float> Mtf3::slice_xz() const {
    std::vector<float> out(n * n);
    for (std::size_t r = 0; r < n; ++r)
        for (std::size_t col = 0; col < n; ++col) out[r * n + col] = at(col, n / 2, n - 1 - r);
    return out;
}

std::vector<float> Mtf3::slice_yz() const {
    std::vector<float> out(n * n);
    for (std::size_t r = 0; r < n; ++r)
        for (std::size_t col = 0; col < n; ++col) out[r * n + col] = at(n / 2, col, n - 1 - r);
    return out;
}

std::vector<double> measured_half_angles(const Mtf3& m, const ConeAnalysis& cone,
                                         const std::vector<double>& azimuth_deg, double f_lo, double f_hi,
                                         double threshold, double step_deg) {
    std::vector<double> out;
    std::size_t nr = std::max<std::size_t>(4, static_cast<std::size_t>(std::ceil((f_hi - f_lo) / (0.25 * m.df))));
    for (double az : azimuth_deg) {
        double a = az * kPi / 180;
        Vec3 ed = cone.e1 * std::cos(a) + cone.e2 * std::sin(a);
        std::vector<double> prof;
        for (double th = 0; th < 89.9; th += step_deg) {
            double t = th * kPi / 180;
            // The kernel holds the half cone on one side: take the larger of +-direction.
            Vec3 dir = cone.axis * std::cos(t) + ed * std::sin(t);
            double best = 0;
            for (std::size_t k = 0; k <= nr; ++k) {
                double f = f_lo + (f_hi - f_lo) * k / nr;
                best = std::max({best, m.sample(dir * f), m.sample(dir * -f)});
            }
            prof.push_back(best);
        }
        double mx = *std::max_element(prof.begin(), prof.end());
        double edge = 0;
        for (std::size_t i = 0; i < prof.size(); ++i)
            if (prof[i] >= threshold * mx) edge = i * step_deg;
        out.push_back(edge);
    }
    return out;
}

double mtf_angular_resolution_deg(const Mtf3& m, double f) { return std::atan(m.df / f) * 180 / kPi; }

}  // namespace nlos::analysis

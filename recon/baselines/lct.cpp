#include "recon/baselines/lct.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/error.h"
#include "core/progress.h"
#include "recon/baselines/square_resampler.h"

namespace nlos::recon {

PaddedShape padded_shape(std::size_t nx, std::size_t ny, std::size_t n, double dx, double dy, double dt) {
    PaddedShape s;
    s.nx = nx;
    s.ny = ny;
    s.n = n;
    s.px = 2 * next_fast_size(nx);
    s.py = 2 * next_fast_size(ny);
    s.pn = 2 * next_fast_size(n);
    s.dx = dx;
    s.dy = dy;
    s.dt = dt;
    return s;
}

double lct_memory_bytes(const PaddedShape& s, bool complex_cube) {
    double cube = 4.0 * s.nx * s.ny * s.n;
    if (complex_cube) return 2.0 * 8.0 * s.padded() + cube * 3.0;
    return 2.0 * 8.0 * s.half_padded() + cube * 2.0;
}

FftPlan plan_real_3d(const PaddedShape& s, FftBuffer& b, bool forward, bool arrays_free) {
    float* r = reinterpret_cast<float*>(b.data());
    fftwf_complex* c = reinterpret_cast<fftwf_complex*>(b.data());
    const int px = static_cast<int>(s.px), py = static_cast<int>(s.py), pn = static_cast<int>(s.pn);
    fftwf_plan p = fft_make_plan(
        0, arrays_free,
        [&](unsigned flags) {
            return forward ? fftwf_plan_dft_r2c_3d(px, py, pn, r, c, flags)
                           : fftwf_plan_dft_c2r_3d(px, py, pn, c, r, flags);
        },
        {}, 8.0 * s.half_padded());
    if (!p) throw Error("FFTW could not make a real 3D plan");
    return FftPlan(p);
}

namespace {

// The light cone of a voxel at lateral offset (i dx, j dy): u - v = 4 (i^2 dx^2 + j^2 dy^2), in
// u bins of width n dt^2, split linearly between the two nearest bins. Shifts of n bins or more
// land beyond the recorded window (and would wrap in the adjoint), so they are left out.
// Written as real values at floats base[row * (ix * py + iy) + stride * k], normalised to unit l2.
void build_psf(const PaddedShape& s, float* base, std::size_t row, std::size_t stride, bool unit_l2 = true) {
    const double bin = static_cast<double>(s.n) * s.dt * s.dt;
    const long nx = static_cast<long>(s.nx), ny = static_cast<long>(s.ny);
    double sum_sq = 0;
    std::vector<std::pair<std::size_t, float>> taps;
    taps.reserve(2 * (2 * s.nx) * (2 * s.ny));
    for (long i = -(nx - 1); i <= nx - 1; ++i)
        for (long j = -(ny - 1); j <= ny - 1; ++j) {
            double shift = 4.0 * ((i * s.dx) * (i * s.dx) + (j * s.dy) * (j * s.dy)) / bin;
            std::size_t k0 = static_cast<std::size_t>(std::floor(shift));
            if (k0 >= s.n) continue;
            double f = shift - k0;
            std::size_t ix = static_cast<std::size_t>(i < 0 ? i + static_cast<long>(s.px) : i);
            std::size_t iy = static_cast<std::size_t>(j < 0 ? j + static_cast<long>(s.py) : j);
            std::size_t at = row * (ix * s.py + iy);
            taps.push_back({at + stride * k0, static_cast<float>(1 - f)});
            if (k0 + 1 < s.n) taps.push_back({at + stride * (k0 + 1), static_cast<float>(f)});
            // one column holds both taps: its squared norm is (1-f)^2 + f^2 (or (1-f)^2 at the end)
            sum_sq += (1 - f) * (1 - f) + (k0 + 1 < s.n ? f * f : 0.0);
        }
    const float inv = unit_l2 ? static_cast<float>(1.0 / std::sqrt(sum_sq)) : 1.0f;
    for (auto& t : taps) base[t.first] = t.second * inv;
}

void multiply_filter(FftBuffer& buf, const FftBuffer& psf, std::size_t n, bool wiener, double alpha, double scale) {
    const float a = static_cast<float>(alpha), sc = static_cast<float>(scale);
    const std::size_t chunk = std::size_t(1) << 18;
    tbb::parallel_for(std::size_t(0), (n + chunk - 1) / chunk, [&](std::size_t c) {
        std::size_t e = std::min(n, (c + 1) * chunk);
        for (std::size_t i = c * chunk; i < e; ++i) {
            cfloat f = std::conj(psf[i]);
            if (wiener) f /= (std::norm(psf[i]) + a);
            buf[i] *= f * sc;
        }
    });
}

// Multiplicity of half-spectrum value i in the full spectrum of a real array: 1 on the planes k = 0
// and k = pn / 2 (their own conjugates' planes), 2 elsewhere.
inline double half_weight(const PaddedShape& s, std::size_t i) {
    const std::size_t k = i % s.half();
    return (k == 0 || 2 * k == s.pn) ? 1.0 : 2.0;
}

}  // namespace

WienerChoice choose_wiener_alpha(const PaddedShape& s, const FftBuffer& data, const FftBuffer& psf) {
    WienerChoice w;
    const std::size_t n = s.half_padded();
    // A strided sample of at most ~2^18 spectrum values stands for the whole in every sum below
    // (both sides of the discrepancy equation are sums over the same values; at 2^18 values their
    // relative sampling error is ~0.2 %).
    const std::size_t stride = std::max<std::size_t>(1, n >> 18);
    struct Bin {
        float p2, y2, m;
    };
    std::vector<Bin> bins;
    bins.reserve(n / stride + 1);
    double p2_sum = 0, m_sum = 0;
    for (std::size_t i = 0; i < n; i += stride) {
        const float m = static_cast<float>(half_weight(s, i));
        bins.push_back({std::norm(psf[i]), std::norm(data[i]), m});
        p2_sum += m * bins.back().p2;
        m_sum += m;
    }
    if (bins.empty() || !(p2_sum > 0)) return w;
    w.p2_mean = p2_sum / m_sum;
    // The noise's power per frequency: where the light cone passes (almost) nothing, the data's
    // spectrum is noise (and whatever the model does not explain). White noise has the same
    // expected |N_f|^2 at every frequency, exponentially distributed: its median is ln 2 of its mean.
    std::vector<float> p2s(bins.size());
    for (std::size_t i = 0; i < bins.size(); ++i) p2s[i] = bins[i].p2;
    const std::size_t q = std::max<std::size_t>(1, p2s.size() / 20);  // the 5 % weakest PSF values
    std::nth_element(p2s.begin(), p2s.begin() + (q - 1), p2s.end());
    const float p2_cut = p2s[q - 1];
    std::vector<float> y2s;
    for (const Bin& b : bins)
        if (b.p2 <= p2_cut) y2s.push_back(b.y2);
    std::nth_element(y2s.begin(), y2s.begin() + y2s.size() / 2, y2s.end());
    w.noise_power = y2s[y2s.size() / 2] / std::log(2.0);
    w.p2_cut = p2_cut / w.p2_mean;
    double y2_sum = 0;
    for (const Bin& b : bins) y2_sum += b.m * b.y2;
    const double target = w.noise_power * m_sum;  // the noise's expected energy over the spectrum
    w.noise_fraction = y2_sum > 0 ? target / y2_sum : 1.0;
    // Morozov's discrepancy principle: the alpha whose residual |Y - P X|^2 = sum |Y|^2 (alpha /
    // (|P|^2 + alpha))^2 equals the noise's energy. The residual grows with alpha, from 0 to sum |Y|^2.
    auto residual = [&](double a) {
        double r = 0;
        for (const Bin& b : bins) {
            const double f = a / (b.p2 + a);
            r += b.m * b.y2 * f * f;
        }
        return r;
    };
    double lo = std::log(1e-6 * w.p2_mean), hi = std::log(1e6 * w.p2_mean);
    if (!(w.noise_power > 0) || residual(std::exp(lo)) >= target) {
        w.alpha = std::exp(lo);
        w.clipped = "low";
    } else if (residual(std::exp(hi)) <= target) {
        w.alpha = std::exp(hi);
        w.clipped = "high";
    } else {
        for (int it = 0; it < 32; ++it) {  // the 28-e-fold range to 1e-8 in log alpha
            const double mid = 0.5 * (lo + hi);
            (residual(std::exp(mid)) < target ? lo : hi) = mid;
        }
        w.alpha = std::exp(0.5 * (lo + hi));
    }
    w.alpha /= w.p2_mean;  // in units of the mean |P|^2 (1 for the unit-l2 PSF), as 1 / snr
    return w;
}

void lct_filter(const PaddedShape& s, FftBuffer& buf, bool wiener, double alpha, nlohmann::json& info) {
    Progress steps("lct filter", 3, true);  // cancellation points between the FFT steps (see light_cone)
    Timer stage;
    const std::vector<int> dims = {static_cast<int>(s.px), static_cast<int>(s.py), static_cast<int>(s.pn)};
    // The PSF buffer holds nothing yet: both directions are planned (measured) on it, then the data
    // buffer's plans come from that wisdom without touching its contents.
    FftBuffer psf = big_buffer(s.padded(), false);
    FftPlan fwd(dims, 1, psf.data(), psf.data(), FFTW_FORWARD, kFftPolicy | kFftArraysFree);
    FftPlan(dims, 1, psf.data(), psf.data(), FFTW_BACKWARD, kFftPolicy | kFftArraysFree);
    FftPlan inv(dims, 1, buf.data(), buf.data(), FFTW_BACKWARD);
    zero_buffer(psf);
    build_psf(s, reinterpret_cast<float*>(psf.data()), 2 * s.pn, 2);
    info["psf_seconds"] = stage.seconds();
    steps.advance();
    Timer t;
    fwd.execute(psf.data(), psf.data());
    fwd.execute(buf.data(), buf.data());
    double fft_s = t.seconds();
    steps.advance();
    multiply_filter(buf, psf, s.padded(), wiener, alpha, 1.0 / s.padded());
    psf = FftBuffer();
    steps.advance();
    t.reset();
    inv.execute(buf.data(), buf.data());
    fft_s += t.seconds();
    info["padded_shape"] = {s.px, s.py, s.pn};
    info["fft_seconds"] = fft_s;
}

void lct_filter_real(const PaddedShape& s, FftBuffer& buf, bool wiener, double alpha, nlohmann::json& info,
                     bool unit_psf) {
    Progress steps("lct filter", 3, true);  // cancellation points between the FFT steps (see light_cone)
    Timer stage;
    // As lct_filter: plans measured on the empty PSF buffer, the data buffer's from that wisdom.
    FftBuffer psf = big_buffer(s.half_padded(), false);
    FftPlan psf_fwd = plan_real_3d(s, psf, true, true);
    plan_real_3d(s, psf, false, true);
    FftPlan fwd = plan_real_3d(s, buf, true, false), inv = plan_real_3d(s, buf, false, false);
    zero_buffer(psf);
    build_psf(s, reinterpret_cast<float*>(psf.data()), 2 * s.half(), 1, unit_psf);
    info["psf_seconds"] = stage.seconds();
    steps.advance();
    Timer t;
    psf_fwd.execute();
    fwd.execute();
    double fft_s = t.seconds();
    steps.advance();
    if (wiener && std::isnan(alpha)) {
        const WienerChoice w = choose_wiener_alpha(s, buf, psf);
        const double used = std::clamp(w.alpha, 1.0 / kLctMaxSnr, 1.0 / kLctMinSnr);
        alpha = used * w.p2_mean;
        info["wiener_auto"] = {{"alpha_discrepancy", w.alpha},
                               {"alpha_floor", 1.0 / kLctMaxSnr},
                               {"alpha_ceiling", 1.0 / kLctMinSnr},
                               {"alpha", used},
                               {"rule",
                                "Morozov's discrepancy alpha held within [1 / 3, 1]: residual energy = the "
                                "noise's, noise power per frequency from the 5 % of frequencies the light cone "
                                "passes least; snr at most 3 (the model's own error), at least 1"},
                               {"noise_fraction_of_data_energy", w.noise_fraction},
                               {"psf_cut_relative", w.p2_cut},
                               {"clipped", w.clipped}};
    }
    multiply_filter(buf, psf, s.half_padded(), wiener, alpha, 1.0 / s.padded());
    psf = FftBuffer();
    steps.advance();
    t.reset();
    inv.execute();
    fft_s += t.seconds();
    info["padded_shape"] = {s.px, s.py, s.pn};
    info["fft_seconds"] = fft_s;
    info["fft_kind"] = "real-to-complex, in place";
}

namespace {

// The light-cone pipeline LCT and its backprojection share: each column's bin k weighted by
// pre(k), resampled t -> u = t^2, the 3D convolution with the light cone (lct_filter_real),
// resampled back v -> z, and bin k of the native volume mapped by post(k, value).
// Its steps are reported to the thread's progress observer (core/progress.h), silently on stderr:
// each Progress made and advanced is a point where an observer may stop the call (the Python
// module's Ctrl-C), between steps of a second or so at usual sizes.
template <class Pre, class Post>
NativeVolume light_cone(const ConfocalCube& cube, Pre pre, bool wiener, double alpha, bool unit_psf, Post post,
                        nlohmann::json& info) {
    PaddedShape s = padded_shape(cube.nx, cube.ny, cube.nt, cube.dx, cube.dy, cube.dt);
    Progress steps("light cone", 2, true);
    SquareResampler rs(s.n);
    FftBuffer buf = big_buffer(s.half_padded());
    float* r = reinterpret_cast<float*>(buf.data());
    std::vector<double> w(s.n);
    for (std::size_t k = 0; k < s.n; ++k) w[k] = pre(k, s.dt);
    tbb::parallel_for(std::size_t(0), s.nx, [&](std::size_t ix) {
        std::vector<float> tmp(s.n);
        for (std::size_t iy = 0; iy < s.ny; ++iy) {
            const float* col = cube.column(ix, iy);
            for (std::size_t k = 0; k < s.n; ++k) tmp[k] = static_cast<float>(col[k] * w[k]);
            rs.forward(tmp.data(), r + s.rindex(ix, iy, 0));
        }
    });
    steps.advance();
    lct_filter_real(s, buf, wiener, alpha, info, unit_psf);
    steps.advance();
    NativeVolume nv = native_volume(cube, s, 0.25 * s.dt);
    tbb::parallel_for(std::size_t(0), s.nx, [&](std::size_t ix) {
        for (std::size_t iy = 0; iy < s.ny; ++iy) {
            float* out = nv.data.data() + (ix * s.ny + iy) * s.n;
            rs.inverse(r + s.rindex(ix, iy, 0), out);
            for (std::size_t k = 0; k < s.n; ++k) out[k] = post(k, out[k]);
        }
    });
    return nv;
}

}  // namespace

NativeVolume lct_reconstruct(const ConfocalCube& cube, const LctOptions& o, nlohmann::json& info) {
    // t = (k + 1/2) dt, the bin centre in metres of path; t^4 undoes the diffuse 1/r^4.
    auto pre = [&](std::size_t k, double dt) {
        const double t = cube.falloff_t((k + 0.5) * dt);
        return o.compensate_falloff ? (t * t) * (t * t) * cube.falloff_gain((k + 0.5) * dt) : 1.0;
    };
    auto post = [](std::size_t, float v) { return std::max(v, 0.0f); };
    const bool auto_snr = std::isnan(o.snr);
    NativeVolume nv = light_cone(cube, pre, true, auto_snr ? o.snr : 1.0 / o.snr, true, post, info);
    if (auto_snr) {
        info["snr"] = "auto";
        info["wiener_alpha"] = info["wiener_auto"]["alpha"];
    } else {
        info["snr"] = o.snr;
        info["wiener_alpha"] = 1.0 / o.snr;
    }
    info["compensate_falloff"] = o.compensate_falloff;
    info["radiometric_scale"] = o.compensate_falloff ? "t^4 (diffuse 1/r^4)" : "none";
    info["psf"] = "light cone u - v = 4 d^2, linear split over u bins, unit l2 norm";
    return nv;
}

NativeVolume lct_backproject(const ConfocalCube& cube, bool compensate_falloff, nlohmann::json& info) {
    // In bin units (T = t / dt), the t -> u = T^2 resampling keeps each bin's integral, so a sample
    // at T carries density 1 / (2 T) per u bin; the light cone picks, for voxel depth z (T_v = 2z /
    // dt) and wall offset d, the u bin of T_p = 2 sqrt(z^2 + d^2) / dt; the inverse resampling
    // v -> z multiplies by 2 T_v. The result is sum_p (T_v / T_p) H_p(T_p): a cos(theta)-weighted
    // backprojection. Weighting the data by T before (and by 1 / T_v after) makes it the plain sum of
    // bp, and the falloff weight r^4 = (t / 2)^4 is a function of t alone.
    auto pre = [&](std::size_t k, double dt) {
        const double T = k + 0.5, t = cube.falloff_t(T * dt);
        return compensate_falloff ? T * (t * t) * (t * t) / 16 * cube.falloff_gain(T * dt) : T;
    };
    auto post = [](std::size_t k, float v) { return static_cast<float>(v / (k + 0.5)); };
    NativeVolume nv = light_cone(cube, pre, false, 0.0, false, post, info);
    info["solver"] = "light-cone domain (LCT's t -> t^2 resampling and 3D FFT convolution with the light cone)";
    info["compensate_falloff"] = compensate_falloff;
    info["falloff_weight"] = compensate_falloff ? "|v-x_l|^2 |v-x_s|^2" : "1";
    info["psf"] = "light cone u - v = 4 d^2, linear split over u bins, unit sum per wall offset";
    return nv;
}

NativeVolume native_volume(const ConfocalCube& cube, const PaddedShape& s, double z0) {
    NativeVolume nv;
    nv.nx = s.nx;
    nv.ny = s.ny;
    nv.nz = s.n;
    nv.x0 = cube.x0;
    nv.y0 = cube.y0;
    nv.dx = cube.dx;
    nv.dy = cube.dy;
    nv.dz = 0.5 * s.dt;
    nv.z0 = z0;
    nv.data.assign(s.nx * s.ny * s.n, 0.0f);
    return nv;
}

}  // namespace nlos::recon

#include "recon/rsd/phasor_bp.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/error.h"
#include "core/fft.h"
#include "core/progress.h"
#include "core/threads.h"
#include "core/units.h"
#include "core/wall_frame.h"
#include "recon/background.h"
#include "recon/fast_math.h"
#include "recon/method_memory.h"
#include "recon/rsd/phasor.h"
#include "recon/scan_pairs.h"

namespace nlos::recon {

std::string off_lattice_reason(const Capture& c) {
    const WallGrid& g = c.sensor_grid;
    if (c.scan_kind() == ScanKind::PairedNonConfocal)
        return "paired non-confocal scan (laser and sensor spots differ point by point)";
    if (!is_grid_format(c.h_format) || g.format != GridFormat::X_Y_3)
        return std::string("the sensor points are a list (") + to_string(c.h_format) + "), not an X_Y_3 grid";
    if (g.nx() < 2 || g.ny() < 2) return "the sensor grid has fewer than 2 x 2 points";
    const WallFrame f = wall_frame_of(g);
    const std::size_t nx = g.nx(), ny = g.ny();
    const Vec3 p00 = f.to_local(g.xyz[0]);
    const double dx = (f.to_local(g.xyz[(nx - 1) * ny]).x - p00.x) / (nx - 1.0);
    const double dy = (f.to_local(g.xyz[ny - 1]).y - p00.y) / (ny - 1.0);
    const double tol = 1e-3 * std::min(std::abs(dx), std::abs(dy));
    if (!(tol > 0)) return "the sensor grid's spacing is zero";
    for (std::size_t ix = 0; ix < nx; ++ix)
        for (std::size_t iy = 0; iy < ny; ++iy) {
            const Vec3 l = f.to_local(g.xyz[ix * ny + iy]);
            char b[160];
            if (std::abs(l.z) > tol) {
                std::snprintf(b, sizeof b, "the wall is not planar: point (%zu, %zu) lies %.3g m off its plane", ix, iy,
                              l.z);
                return b;
            }
            if (std::abs(l.x - (p00.x + ix * dx)) > tol || std::abs(l.y - (p00.y + iy * dy)) > tol) {
                std::snprintf(b, sizeof b, "the sensor grid is irregular: point (%zu, %zu) is off the lattice", ix, iy);
                return b;
            }
        }
    return "";
}

namespace {

constexpr std::size_t kBlock = 64;       // depths per block (accumulators in L1)
constexpr std::size_t kTile = 8;         // neighbouring voxel columns sharing each pair's samples
constexpr double kSamplesPerCycle = 32;  // of the band's highest frequency

// One scan pair over a block of depths: distances sqrt(a + 2 z c + z^2) to the laser (al, cl) and
// sensor (as, cs) points, the filtered series s (complex, interleaved) read at the path by linear
// interpolation, weighted dA / r_s, added to (re, im).
NLOS_CLONES void pbp_pair(const float* __restrict s, float last, float inv_dtau, float tau0, float area, float al,
                          float cl, float as, float cs, const float* __restrict z, std::size_t n, float* __restrict re,
                          float* __restrict im) {
    for (std::size_t b = 0; b < n; ++b) {
        const float zb = z[b], z2 = zb * zb;
        const float rl = std::sqrt(al + 2.0f * zb * cl + z2);
        const float rs = std::sqrt(as + 2.0f * zb * cs + z2);
        const float u = (rl + rs - tau0) * inv_dtau;
        const bool ok = (u >= 0.0f) & (u < last);
        const float uc = std::min(std::max(u, 0.0f), last);
        const int i = static_cast<int>(uc);
        const float f = uc - static_cast<float>(i);
        const float w = ok ? area / rs : 0.0f;
        const float r0 = s[2 * i], i0 = s[2 * i + 1], r1 = s[2 * i + 2], i1 = s[2 * i + 3];
        re[b] += w * (r0 + f * (r1 - r0));
        im[b] += w * (i0 + f * (i1 - i0));
    }
}

// The filtered series of every pair of one virtual source: sample j of pair q is
// P_q(tau0[q] + j dtau), j in [0, J), stored at data[(q * (J + 1) + j) * 2] (one zero sample
// appended per pair, so the interpolation's right neighbour is always in the row). A time-domain
// capture holds signal only in its window, so each pair's series starts 3 sigma before its first
// bin (in wall-to-wall path: less its device legs when its times include them) and spans the
// window and the pulse; a Fourier-domain one spans the volume's paths from tau_lo.
struct Series {
    std::vector<float> data;
    std::vector<double> tau0;
    std::size_t J = 0, npoints = 0;
    double dtau = 0;
    std::size_t nf = 0, M = 0;
};

Series filtered_series(const Capture& c, std::size_t laser, const PhasorPulse& pulse, const Params& p,
                       const Background& bg, double tau_lo, double tau_hi) {
    Wavefronts w = make_wavefronts(c, laser, pulse, p.spectrum_threshold, {}, 0,
                                   std::numeric_limits<std::size_t>::max(), &bg.floor, bg.floor_from);
    const SpectralBand& b = w.band;
    if (!b.uniform && b.size() > 1)
        throw InputError("scene_info.fourier.frequencies",
                         "rsd on a capture off the wall lattice needs uniformly spaced frequencies");
    Series s;
    s.npoints = w.npoints;
    s.nf = b.size();
    const double om0 = b.omega.front(), dom = b.size() > 1 ? b.d_omega : 0.0;
    const double omax = b.omega.back();
    // Samples: dtau <= the highest frequency's period / 32; period of the band's series 2 pi / dOmega.
    const double want = 2 * kPi / omax / kSamplesPerCycle;
    const double period = dom > 0 ? 2 * kPi / dom : std::numeric_limits<double>::infinity();
    if (!is_fourier(c.h_format)) tau_hi = std::min(tau_hi, tau_lo + period);
    std::size_t M = 1;
    if (dom > 0) {
        while (period / M > want || M < s.nf) M *= 2;
    } else {
        M = 1;
    }
    s.M = M;
    s.dtau = dom > 0 ? period / M : want;
    s.tau0.assign(s.npoints, tau_lo);
    double span = tau_hi - tau_lo;
    if (!is_fourier(c.h_format)) {
        span = c.delta_t * static_cast<double>(c.nt()) + 6 * pulse.sigma;
        for (std::size_t q = 0; q < s.npoints; ++q)
            s.tau0[q] =
                path_offset(c, c.is_exhaustive() ? laser * s.npoints + q : q) + 0.5 * c.delta_t - 3 * pulse.sigma;
    }
    s.J = static_cast<std::size_t>(std::ceil(span / s.dtau)) + 1;
    // A time-domain capture's window fits in the transform's period. A Fourier-domain capture's
    // frequencies leave its sum over the band periodic in tau with period 2 pi / dOmega (times the
    // carrier e^{i om0 tau}, evaluated exactly at each sample): the series covers every path of the
    // volume, longer than a period if need be, as the lattice engine's direct evaluation does.
    if (dom > 0 && !is_fourier(c.h_format)) s.J = std::min(s.J, M);
    const std::size_t row = 2 * (s.J + 1);
    s.data.assign(s.npoints * row, 0.0f);
    // b_f = a_f e^{i f dOmega tau0}; P(tau0 + j dtau) = e^{i om0 (tau0 + j dtau)} IDFT_M(b)[j].
    std::vector<std::complex<double>> step(s.J);
    for (std::size_t j = 0; j < s.J; ++j) step[j] = std::polar(1.0, om0 * static_cast<double>(j) * s.dtau);
    const std::size_t B = 64;
    FftPlan plan;
    if (dom > 0) {
        FftBuffer proto(M * B);
        plan = FftPlan({static_cast<int>(M)}, static_cast<int>(B), proto.data(), proto.data(), FFTW_BACKWARD,
                       kFftPolicy | kFftArraysFree, 1);
    }
    const std::size_t nblocks = (s.npoints + B - 1) / B;
    tbb::parallel_for(std::size_t(0), nblocks, [&](std::size_t blk) {
        const std::size_t q0 = blk * B, q1 = std::min(s.npoints, q0 + B);
        if (dom > 0) {
            FftBuffer buf(M * B);
            buf.zero();
            for (std::size_t q = q0; q < q1; ++q)
                for (std::size_t f = 0; f < s.nf; ++f)
                    buf[(q - q0) * M + f] =
                        static_cast<cfloat>(std::complex<double>(w.data[f * s.npoints + q]) *
                                            std::polar(1.0, static_cast<double>(f) * dom * s.tau0[q]));
            plan.execute(buf.data(), buf.data());
            for (std::size_t q = q0; q < q1; ++q) {
                float* dst = &s.data[q * row];
                const std::complex<double> start = std::polar(1.0, om0 * s.tau0[q]);
                for (std::size_t j = 0; j < s.J; ++j) {
                    const cfloat v = buf[(q - q0) * M + j % M] * static_cast<cfloat>(start * step[j]);
                    dst[2 * j] = v.real();
                    dst[2 * j + 1] = v.imag();
                }
            }
        } else {  // one frequency: a pure carrier
            for (std::size_t q = q0; q < q1; ++q) {
                float* dst = &s.data[q * row];
                const std::complex<double> a = std::complex<double>(w.data[q]) * std::polar(1.0, om0 * s.tau0[q]);
                for (std::size_t j = 0; j < s.J; ++j) {
                    const cfloat v = static_cast<cfloat>(a * step[j]);
                    dst[2 * j] = v.real();
                    dst[2 * j + 1] = v.imag();
                }
            }
        }
    });
    return s;
}

// The paths the volume can produce, for the series' extent (plus the pulse's +-3 sigma): from 0
// to the longest laser leg plus the longest sensor leg to the volume's corners.
void path_extent(const Capture& c, const Grid3& g, const PhasorPulse& pulse, double& tau_lo, double& tau_hi) {
    const Vec3 corners[8] = {g.frame.to_world({g.x.front(), g.y.front(), g.z.front()}),
                             g.frame.to_world({g.x.back(), g.y.front(), g.z.front()}),
                             g.frame.to_world({g.x.front(), g.y.back(), g.z.front()}),
                             g.frame.to_world({g.x.back(), g.y.back(), g.z.front()}),
                             g.frame.to_world({g.x.front(), g.y.front(), g.z.back()}),
                             g.frame.to_world({g.x.back(), g.y.front(), g.z.back()}),
                             g.frame.to_world({g.x.front(), g.y.back(), g.z.back()}),
                             g.frame.to_world({g.x.back(), g.y.back(), g.z.back()})};
    double lmax = 0, smax = 0;
    for (const Vec3& q : corners) {
        for (const Vec3& x : c.laser_grid.xyz) lmax = std::max(lmax, length(q - x));
        for (const Vec3& x : c.sensor_grid.xyz) smax = std::max(smax, length(q - x));
    }
    tau_lo = -3 * pulse.sigma;
    tau_hi = lmax + smax + 3 * pulse.sigma;
}

// Records in v.info everything the backprojection used (last_series: the last source's series).
void record_backprojection_info(Volume& v, const Capture& c, const Params& p, const PhasorPulse& pulse,
                                const Background& bg, const std::string& reason, double h, const Series& last_series,
                                bool auto_dz) {
    v.info["camera"] = "time-gated (focused)";
    v.info["engine"] = "phasor-field backprojection: the RSD summed directly over the measured points";
    v.info["engine_reason"] = reason.empty() ? "--direct" : reason;
    v.info["model"] =
        "P(x_v) = sum_p h^2 P_p(|x_v - x_l| + |x_v - x_s|) / |x_v - x_s|, P_p the histogram filtered by the "
        "virtual pulse (Eq. 2.11-2.12, 2.16), h the wall spacing";
    v.info["scan"] = to_string(c.scan_kind());
    v.info["value"] = "|P| (magnitude, not squared)";
    v.info["wavelength"] = pulse.wavelength;
    v.info["wavelength_auto"] = std::isnan(p.wavelength);
    v.info["wavelength_undersampled"] = pulse.undersampled;
    if (pulse.noise_factor != 1)
        v.info["wavelength_noise_factor"] = {{"factor", pulse.noise_factor},
                                             {"gain_peak", bg.gain_peak},
                                             {"rule", "x (1 + 0.5 clamp((0.2 - gain_peak) / 0.1, 0, 1))"}};
    if (pulse.limited_by_bin_width)
        v.info["wavelength_limited_by"] = "bin width (4x the wall spacing is too short for it)";
    v.info["wall_spacing"] = h;
    v.info["cycles"] = pulse.cycles;
    v.info["sigma"] = pulse.sigma;
    v.info["spectrum_threshold"] = p.spectrum_threshold;
    v.info["frequencies"] = last_series.nf;
    v.info["series_samples"] = last_series.J;
    v.info["series_step"] = last_series.dtau;
    v.info["interpolation"] = "linear, 32 samples per period of the band's highest frequency";
    v.info["depth_step_auto"] = auto_dz;
    v.info["pairs"] = pair_count(c);
    v.info["time_convention"] = "H_F = sum H exp(-i Omega t); kernel exp(+i k r)/r";
    v.info["background"] = bg.info();
    v.info["threads"] = thread_slots();
}

}  // namespace

Volume phasor_backproject(const Capture& c, const Params& p, const std::string& reason) {
    const Background bg = estimate_background(c, p.background);
    const PhasorPulse pulse = make_pulse(c, p, bg.gain_peak);
    VolumeSpec spec = p.volume;
    const double h = wall_spacing(c);
    const bool auto_dz = std::isnan(spec.voxel_z) && spec.nz == 0;
    if (auto_dz) spec.voxel_z = std::max(h, 0.25 * pulse.wavelength);  // as the lattice engine's depth step
    const Grid3 g = resolve_volume(c, spec);
    const std::size_t nx = g.x.size(), ny = g.y.size(), nz = g.z.size();
    const std::size_t nsrc = source_count(c);
    const std::size_t L = c.laser_grid.size(), S = c.sensor_grid.size();

    double tau_lo = 0, tau_hi = 0;  // the paths the volume can produce
    path_extent(c, g, pulse, tau_lo, tau_hi);
    // Memory: one source's series (8 bytes a sample) and wavefronts at once, and the volume with its
    // two accumulators.
    const double points = static_cast<double>(c.is_exhaustive() ? S : c.spatial_size());
    const double sample = 2 * kPi / (pulse.omega_c() + pulse.half_band(p.spectrum_threshold)) / kSamplesPerCycle;
    const double series_bytes = 8.0 * (tau_hi - tau_lo) / sample * points;
    const double wavefront_bytes = 8.0 * count_band(c, pulse, p.spectrum_threshold) * points;
    check_method_memory(
        series_bytes + wavefront_bytes + 12.0 * nx * ny * nz, p,
        p.method + " (phasor-field backprojection) of " + std::to_string(pair_count(c)) + " scan pairs");
    Volume v = make_volume(g, p);
    v.allocate();
    std::vector<float> acc_re(v.data.size(), 0.0f), acc_im(v.data.size(), 0.0f);
    std::vector<float> zf(nz);
    for (std::size_t k = 0; k < nz; ++k) zf[k] = static_cast<float>(g.z[k]);
    Progress prog(p.method, nsrc * nx * ny, p.quiet);
    const std::size_t tiles_y = (ny + kTile - 1) / kTile;
    Series last_series;
    for (std::size_t src = 0; src < nsrc; ++src) {
        Series s = filtered_series(c, src, pulse, p, bg, tau_lo, tau_hi);
        const std::size_t np = s.npoints, row = 2 * (s.J + 1);
        // Laser and sensor point of each pair of this source.
        std::vector<std::size_t> li(np), si(np);
        for (std::size_t q = 0; q < np; ++q) {
            si[q] = q;
            li[q] = c.is_exhaustive() ? src : (L == S ? q : 0);
        }
        const float inv_dtau = static_cast<float>(1.0 / s.dtau);
        const float lastf = static_cast<float>(s.J - 1);
        const float area = static_cast<float>(h > 0 ? h * h : 1.0);  // a one-point scan has no area element
        tbb::parallel_for(std::size_t(0), nx * tiles_y, [&](std::size_t task) {
            const std::size_t ix = task / tiles_y, iy0 = (task % tiles_y) * kTile, nc = std::min(kTile, ny - iy0);
            std::vector<float> la(kTile * np), lc(kTile * np), sa(kTile * np), sc(kTile * np);
            std::vector<float> re(kTile * kBlock), im(kTile * kBlock);
            for (std::size_t t = 0; t < nc; ++t) {
                const Vec3 base = g.frame.to_world({g.x[ix], g.y[iy0 + t], 0.0});
                for (std::size_t q = 0; q < np; ++q) {
                    const Vec3 dl = base - c.laser_grid.xyz[li[q]], ds = base - c.sensor_grid.xyz[si[q]];
                    la[q * kTile + t] = static_cast<float>(dot(dl, dl));
                    lc[q * kTile + t] = static_cast<float>(dot(dl, g.frame.n));
                    sa[q * kTile + t] = static_cast<float>(dot(ds, ds));
                    sc[q * kTile + t] = static_cast<float>(dot(ds, g.frame.n));
                }
            }
            for (std::size_t z0 = 0; z0 < nz; z0 += kBlock) {
                const std::size_t nb = std::min(kBlock, nz - z0);
                std::fill(re.begin(), re.end(), 0.0f);
                std::fill(im.begin(), im.end(), 0.0f);
                for (std::size_t q = 0; q < np; ++q) {
                    const float* sq = &s.data[q * row];
                    for (std::size_t t = 0; t < nc; ++t)
                        pbp_pair(sq, lastf, inv_dtau, static_cast<float>(s.tau0[q]), area, la[q * kTile + t],
                                 lc[q * kTile + t], sa[q * kTile + t], sc[q * kTile + t], &zf[z0], nb, &re[t * kBlock],
                                 &im[t * kBlock]);
                }
                for (std::size_t t = 0; t < nc; ++t)
                    for (std::size_t b = 0; b < nb; ++b) {
                        const std::size_t i = ((ix * ny) + iy0 + t) * nz + z0 + b;
                        acc_re[i] += re[t * kBlock + b];
                        acc_im[i] += im[t * kBlock + b];
                    }
            }
            prog.advance(nc);
        });
        if (src + 1 == nsrc) last_series = std::move(s);
    }
    prog.finish();
    for (std::size_t i = 0; i < v.data.size(); ++i) v.data[i] = std::hypot(acc_re[i], acc_im[i]);

    record_backprojection_info(v, c, p, pulse, bg, reason, h, last_series, auto_dz);
    return v;
}

}  // namespace nlos::recon

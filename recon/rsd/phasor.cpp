#include "recon/rsd/phasor.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "core/capture_stream.h"
#include "core/error.h"
#include "core/units.h"
#include "recon/scan_pairs.h"
#include "recon/wavelength.h"

namespace nlos::recon {

double PhasorPulse::omega_c() const { return 2 * kPi / wavelength; }

double PhasorPulse::spectrum(double omega) const {
    double d = sigma * (omega - omega_c());
    return std::exp(-0.5 * d * d);
}

double PhasorPulse::half_band(double threshold) const {
    double t = std::clamp(threshold, 1e-300, 1.0);
    return std::sqrt(-2.0 * std::log(t)) / sigma;
}

namespace {
// The RSD cameras' wavelength: within a rounding of twice the spacing, no limit from the bins.
const WavelengthRule kRsdWavelength{"central wavelength", "the wall cannot sample it", 1e-9, 0};
}  // namespace

PhasorPulse make_pulse(const Capture& c, const Params& p, double gain_peak) {
    double h = wall_spacing(c);
    PhasorPulse pulse;
    if (!(p.cycles > 0) || !std::isfinite(p.cycles)) throw InputError("--cycles", "must be a positive number");
    if (!(p.spectrum_threshold > 0 && p.spectrum_threshold < 1))
        throw InputError("--spectrum-threshold", "must lie in (0, 1)");
    // The automatic wavelength: 4x the spacing (longer on noisy data), raised when the bin width
    // must also resolve the pulse (Sec. 2.2): the band's upper edge Omega_c + sqrt(-2 ln thr) / sigma
    // is kept below 95% of the Nyquist frequency pi / dt.
    auto automatic = [&] {
        pulse.noise_factor = 1.0 + 0.5 * std::clamp((0.2 - gain_peak) / 0.1, 0.0, 1.0);
        double lambda = 4.0 * h * pulse.noise_factor;
        if (!is_fourier(c.h_format) && c.delta_t > 0) {
            double lam_t =
                c.delta_t * (2.0 + 6.0 * std::sqrt(-2.0 * std::log(p.spectrum_threshold)) / (kPi * p.cycles)) / 0.95;
            if (lam_t > lambda) {
                lambda = lam_t;
                pulse.limited_by_bin_width = true;
            }
        }
        return lambda;
    };
    pulse.wavelength = resolve_wavelength(p.wavelength, h, p.allow_aliasing, kRsdWavelength, automatic);
    pulse.undersampled = !std::isnan(p.wavelength) && below_sampling_limit(p.wavelength, h, kRsdWavelength);
    pulse.cycles = p.cycles;
    pulse.sigma = p.cycles * pulse.wavelength / 6.0;
    return pulse;
}

SpectralBand select_band(const PhasorPulse& pulse, std::size_t n_fft, double dt, double threshold) {
    SpectralBand b;
    b.n_fft = n_fft;
    b.uniform = true;
    b.d_omega = 2 * kPi / (n_fft * dt);
    double w = pulse.half_band(threshold);
    double lo = pulse.omega_c() - w, hi = pulse.omega_c() + w;
    auto m_lo = static_cast<long>(std::ceil(lo / b.d_omega)), m_hi = static_cast<long>(std::floor(hi / b.d_omega));
    m_lo = std::max(m_lo, 1L);
    if (2 * m_hi >= static_cast<long>(n_fft))
        throw InputError("--wavelength", "the pulse spectrum (lambda_c " + std::to_string(pulse.wavelength) + " m, " +
                                             std::to_string(pulse.cycles) +
                                             " cycles) reaches the Nyquist frequency of the bin width " +
                                             std::to_string(dt) + " m: use a longer wavelength or more cycles");
    for (long m = m_lo; m <= m_hi; ++m) {
        double om = m * b.d_omega;
        b.omega.push_back(om);
        b.weight.push_back(static_cast<float>(pulse.spectrum(om)));
        b.rows.push_back(static_cast<std::size_t>(m));
    }
    if (b.omega.empty())
        throw InputError("--wavelength", "no frequency of the capture falls inside the pulse spectrum");
    return b;
}

std::size_t source_count(const Capture& c) { return c.is_exhaustive() ? c.laser_grid.size() : 1; }

Vec3 source_position(const Capture& c, std::size_t laser) {
    return c.laser_grid.xyz.empty() ? Vec3(0, 0, 0) : c.laser_grid.xyz[std::min(laser, c.laser_grid.size() - 1)];
}

namespace {

struct BinRange {
    std::size_t k0 = 0, k1 = 0, n_fft = 0;
};

BinRange bins_in_window(const Capture& c, const PhasorPulse& pulse, const TimeWindow& w) {
    double off = shortest_device_legs(c);
    BinRange r;
    r.k0 = 0;
    r.k1 = c.nt();
    if (std::isfinite(w.lo)) {
        double k = std::floor((w.lo + off - c.t_start) / c.delta_t);
        r.k0 = static_cast<std::size_t>(std::clamp(k, 0.0, static_cast<double>(c.nt())));
    }
    if (std::isfinite(w.hi)) {
        double k = std::ceil((w.hi + off - c.t_start) / c.delta_t);
        r.k1 = static_cast<std::size_t>(std::clamp(k, 0.0, static_cast<double>(c.nt())));
    }
    if (r.k1 <= r.k0) r.k1 = std::min(c.nt(), r.k0 + 1);
    // Zero padding of +-3 sigma keeps the pulse's circular convolution from wrapping around.
    std::size_t pad = static_cast<std::size_t>(std::ceil(6.0 * pulse.sigma / c.delta_t));
    r.n_fft = next_fast_size(r.k1 - r.k0 + pad);
    return r;
}

SpectralBand select_rows(const Capture& c, const PhasorPulse& pulse, double threshold) {
    // The file's frequencies in ascending order (the engines step through the band in order).
    std::vector<std::size_t> order(c.frequencies.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return c.frequencies[a] < c.frequencies[b]; });
    SpectralBand b;
    for (std::size_t i : order) {
        double om = 2 * kPi * c.frequencies[i];
        double w = pulse.spectrum(om);
        if (om > 0 && w >= threshold) {
            b.omega.push_back(om);
            b.weight.push_back(static_cast<float>(w));
            b.rows.push_back(i);
        }
    }
    if (b.omega.empty())
        throw InputError("scene_info.fourier.frequencies",
                         "no frequency of the Fourier-domain capture lies inside the pulse spectrum (lambda_c " +
                             std::to_string(pulse.wavelength) + " m)");
    b.uniform = b.size() >= 2;
    if (b.size() >= 2) {
        b.d_omega = b.omega[1] - b.omega[0];
        for (std::size_t i = 1; i < b.size(); ++i)
            if (std::abs(b.omega[i] - b.omega[i - 1] - b.d_omega) > 1e-6 * std::abs(b.d_omega)) b.uniform = false;
    }
    return b;
}

}  // namespace

SpectralBand capture_band(const Capture& c, const PhasorPulse& pulse, double threshold, const TimeWindow& window) {
    if (is_fourier(c.h_format)) return select_rows(c, pulse, threshold);
    BinRange r = bins_in_window(c, pulse, window);
    return select_band(pulse, r.n_fft, c.delta_t, threshold);
}

std::size_t count_band(const Capture& c, const PhasorPulse& pulse, double threshold, const TimeWindow& window) {
    return capture_band(c, pulse, threshold, window).size();
}

// Keeps frequencies [f_begin, f_end) of a band (clamped to its size).
static void trim_band(SpectralBand& b, std::size_t f_begin, std::size_t f_end) {
    f_end = std::min(f_end, b.size());
    f_begin = std::min(f_begin, f_end);
    for (double om : b.omega) b.omega_max = std::max(b.omega_max, std::abs(om));
    if (f_begin == 0 && f_end == b.size()) return;
    b.omega = std::vector<double>(b.omega.begin() + f_begin, b.omega.begin() + f_end);
    b.weight = std::vector<float>(b.weight.begin() + f_begin, b.weight.begin() + f_end);
    b.rows = std::vector<std::size_t>(b.rows.begin() + f_begin, b.rows.begin() + f_end);
}

namespace {

// Device legs per point, removed by a phase (zero unless t includes them).
std::vector<double> device_legs(const Capture& c, std::size_t laser) {
    const std::size_t ns = c.sensor_grid.size();
    std::vector<double> legs(ns, 0.0);
    if (c.t_accounts_first_and_last_bounces) {
        for (std::size_t s = 0; s < ns; ++s) {
            Vec3 xl = c.is_exhaustive() ? c.laser_grid.xyz[laser] : c.laser_grid.xyz[c.laser_grid.size() == ns ? s : 0];
            legs[s] = length(xl - c.laser_xyz) + length(c.sensor_grid.xyz[s] - c.sensor_xyz);
        }
    }
    return legs;
}

// make_wavefronts for a capture stored as frequencies: the band's rows read, the device legs'
// phases removed, each weighted by its quadrature.
void fourier_wavefronts(Wavefronts& w, const Capture& c, std::size_t laser, const PhasorPulse& pulse, double threshold,
                        std::size_t f_begin, std::size_t f_end, const std::vector<double>& legs) {
    const std::size_t ns = c.sensor_grid.size();
    w.band = select_rows(c, pulse, threshold);
    std::size_t nf = w.band.size();
    // Mean spacing of the file's frequencies (one frequency: weight 1), over the whole band.
    w.quadrature = nf > 1 ? (w.band.omega.back() - w.band.omega.front()) / (nf - 1) / (2 * kPi) : 1.0;
    trim_band(w.band, f_begin, f_end);
    nf = w.band.size();
    w.data = big_buffer(nf * ns, false);
    std::vector<cfloat> row(ns);
    for (std::size_t f = 0; f < nf; ++f) {
        read_fourier_row(c, laser, w.band.rows[f], row.data());
        double om = w.band.omega[f];
        for (std::size_t s = 0; s < ns; ++s) {
            std::complex<double> ph = std::polar(1.0, om * legs[s]);
            w.data[f * ns + s] =
                static_cast<cfloat>(std::complex<double>(row[s]) * ph * (double(w.band.weight[f]) * w.quadrature));
        }
    }
}

}  // namespace

Wavefronts make_wavefronts(const Capture& c, std::size_t laser, const PhasorPulse& pulse, double threshold,
                           const TimeWindow& window, std::size_t f_begin, std::size_t f_end,
                           const std::vector<float>* floor, std::size_t floor_from) {
    const bool subtract = floor && !floor->empty();
    Wavefronts w;
    const std::size_t ns = c.sensor_grid.size();
    const std::size_t offset = c.is_exhaustive() ? laser * ns : 0;
    w.npoints = ns;
    const std::vector<double> legs = device_legs(c, laser);
    if (is_fourier(c.h_format)) {
        fourier_wavefronts(w, c, laser, pulse, threshold, f_begin, f_end, legs);
        return w;
    }
    BinRange r = bins_in_window(c, pulse, window);
    w.bins_used = r.k1 - r.k0;
    w.band = select_band(pulse, r.n_fft, c.delta_t, threshold);
    trim_band(w.band, f_begin, f_end);
    const std::size_t nf = w.band.size(), N = r.n_fft;
    w.data = big_buffer(nf * ns, false);
    const double t0 = c.t_start + (r.k0 + 0.5) * c.delta_t;  // centre of the first bin used
    // Blocks of B wall points, each point's bins k0..k1 transformed by a contiguous real-to-complex
    // FFT of N samples (zero-padded). H has time on axis 0, so a block is a [bin][point] tile of H:
    // it is transposed into [point][bin] rows in tiles of T x T, transformed, and the band's rows
    // transposed back into w.data[f][point]. (Strided batches of transforms straight on the
    // [bin][point] layout measured 2-10x slower than contiguous ones on this machine.)
    const std::size_t B = std::min<std::size_t>(64, ns), H1 = N / 2 + 1, nk = r.k1 - r.k0, T = 16;
    struct Buf {
        FftBuffer in_c, out;  // in_c holds B rows of N floats; out B rows of H1 complex values
        float* in() { return reinterpret_cast<float*>(in_c.data()); }
    };
    auto make_buf = [&] {
        Buf b;
        b.in_c = FftBuffer((N * B + 1) / 2);
        std::fill(b.in(), b.in() + N * B, 0.0f);
        b.out = FftBuffer(H1 * B);
        return b;
    };
    FftPlan plan;
    {
        Buf proto = make_buf();
        const int n = static_cast<int>(N), hm = static_cast<int>(B), h1 = static_cast<int>(H1);
        plan = FftPlan(fft_make_plan(1, true, [&](unsigned flags) {
            return fftwf_plan_many_dft_r2c(1, &n, hm, proto.in(), nullptr, 1, n,
                                           reinterpret_cast<fftwf_complex*>(proto.out.data()), nullptr, 1, h1, flags);
        }));
    }
    tbb::enumerable_thread_specific<Buf> bufs(make_buf);
    w.quadrature = w.band.d_omega / (2 * kPi);
    std::vector<std::complex<double>> base(nf);
    for (std::size_t f = 0; f < nf; ++f)
        base[f] = std::polar(double(w.band.weight[f]) * w.quadrature, -w.band.omega[f] * t0);
    const bool any_legs = std::any_of(legs.begin(), legs.end(), [](double d) { return d != 0; });
    // The sensor points tile by tile (one tile when H is resident; a streamed H is read a tile at a
    // time, the next read ahead while this one is transformed, core/capture_stream.h), each tile's
    // points in blocks of B.
    TileStream tiles(c, laser, r.k0, r.k1, point_tiles(c, nk, kStreamTileBytes));
    for (std::size_t ti = 0; ti < tiles.size(); ++ti) {
        const PointTile& tile = tiles.tile(ti);
        const TileView view = tiles.get(ti);
        const std::size_t nt_pts = tile.size(), nblocks = (nt_pts + B - 1) / B;
        const bool run = tile.y0 == 0 && tile.y1 == tile.ny;  // the tile's points are one run of indices
        tbb::parallel_for(std::size_t(0), nblocks, [&](std::size_t blk) {
            Buf& buf = bufs.local();
            float* in = buf.in();
            const std::size_t j0 = blk * B, nb = std::min(nt_pts, j0 + B) - j0;
            const std::size_t s0 = tile.point(j0);  // with `run`, points j0.. are s0..
            auto sensor = [&](std::size_t i) { return run ? s0 + i : tile.point(j0 + i); };
            if (nb < B) std::fill(in, in + N * B, 0.0f);  // the last block's unused rows
            for (std::size_t k0 = 0; k0 < nk; k0 += T)
                for (std::size_t i0 = 0; i0 < nb; i0 += T) {
                    const std::size_t k1 = std::min(nk, k0 + T), i1 = std::min(nb, i0 + T);
                    for (std::size_t k = k0; k < k1; ++k) {
                        const float* row = view.data + k * view.stride + j0;
                        const bool sub = subtract && r.k0 + k >= floor_from;
                        if (sub && run) {
                            const float* b = floor->data() + offset + s0;
                            for (std::size_t i = i0; i < i1; ++i) in[i * N + k] = row[i] - b[i];
                        } else if (sub) {
                            for (std::size_t i = i0; i < i1; ++i) in[i * N + k] = row[i] - (*floor)[offset + sensor(i)];
                        } else {
                            for (std::size_t i = i0; i < i1; ++i) in[i * N + k] = row[i];
                        }
                    }
                }
            // Bins nk..N-1 of every row stay zero (the padding), as made.
            plan.execute_r2c(in, buf.out.data());
            const cfloat* out = buf.out.data();
            for (std::size_t f0 = 0; f0 < nf; f0 += T)
                for (std::size_t i0 = 0; i0 < nb; i0 += T) {
                    const std::size_t f1 = std::min(nf, f0 + T), i1 = std::min(nb, i0 + T);
                    for (std::size_t f = f0; f < f1; ++f) {
                        const std::size_t m = w.band.rows[f];
                        const cfloat bf = static_cast<cfloat>(base[f]);
                        cfloat* dst = &w.data[f * ns];
                        if (!any_legs) {
                            for (std::size_t i = i0; i < i1; ++i) dst[sensor(i)] = out[i * H1 + m] * bf;
                            continue;
                        }
                        for (std::size_t i = i0; i < i1; ++i) {
                            const std::size_t si = sensor(i);
                            std::complex<double> v = std::complex<double>(out[i * H1 + m]) * base[f];
                            if (legs[si] != 0) v *= std::polar(1.0, w.band.omega[f] * legs[si]);
                            dst[si] = static_cast<cfloat>(v);
                        }
                    }
                }
        });
    }
    return w;
}

}  // namespace nlos::recon

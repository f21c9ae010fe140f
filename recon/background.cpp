#include "recon/background.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>

#include "core/capture_stream.h"
#include "core/error.h"
#include "recon/scan_pairs.h"

namespace nlos::recon {

nlohmann::json Background::info() const {
    nlohmann::json j = {{"mode", mode}, {"mean_counts_per_bin", mean}};
    if (!floor.empty()) {
        j["subtracted_from_bin"] = floor_from;
        if (signal_to_noise > 0) j["signal_to_noise"] = signal_to_noise;
        auto [lo, hi] = std::minmax_element(floor.begin(), floor.end());
        j["min_counts_per_bin"] = *lo;
        j["max_counts_per_bin"] = *hi;
    }
    if (mode == "auto") {
        j["quiet_bins_per_point"] = quiet_bins;
        if (!estimate.empty()) j["estimate"] = estimate;
        if (!reason.empty()) j["no_floor_because"] = reason;
        if (!tail.is_null()) j["tail_fit"] = tail;
    }
    if (std::isfinite(signal_end)) j["signal_end_path"] = signal_end;
    if (!gain.empty()) {
        auto [lo, hi] = std::minmax_element(gain.v.begin(), gain.v.end());
        j["falloff_gain"] = {{"rule",
                              "S / (S + N) per bin: S the variance across scan points beyond the counts' "
                              "Poisson variance N, 9-bin averages; multiplies the falloff compensation"},
                             {"min", *lo},
                             {"max", *hi},
                             {"peak_over_live_bins", gain_peak}};
    }
    j["model"] = "constant floor per scan point (ambient + dark), subtracted before reconstruction";
    return j;
}

namespace {

struct LazyScan;
Background estimate_floor(const Capture& c, const std::string& spec, LazyScan& scan);

// Every capture pass below reads H a slab of bins at a time (core/capture_stream.h), so a capture
// streamed from its file is never resident; a resident one is one slab.

// One pass over H for what the estimate needs of every bin: live[t], bin t is nonzero at some
// scan point; counts, every value an integer (counts data), judged on every step-th value of H
// (about a million).
struct BinScan {
    std::vector<char> live;
    bool counts = true;
};

BinScan scan_bins(const Capture& c) {
    const std::size_t T = c.nt(), P = c.spatial_size(), n = c.element_count();
    const std::size_t step = std::max<std::size_t>(1, n / 1000000);
    BinScan r;
    r.live.assign(T, 0);
    for_each_time_slab(c, 0, T, [&](std::size_t t0, std::size_t t1, const float* rows) {
        tbb::parallel_for(t0, t1, [&](std::size_t t) {
            const float* row = rows + (t - t0) * P;
            r.live[t] = std::any_of(row, row + P, [](float v) { return v != 0.0f; });
        });
        for (std::size_t i = (t0 * P + step - 1) / step * step; i < t1 * P && r.counts; i += step)
            r.counts = rows[i - t0 * P] == std::floor(rows[i - t0 * P]);
        return true;
    });
    return r;
}

// scan_bins(c), made on first use (a given floor, or none, reads no bin).
struct LazyScan {
    const Capture& c;
    std::optional<BinScan> s;
    const BinScan& get() {
        if (!s) s = scan_bins(c);
        return *s;
    }
};

void falloff_gain(const Capture& c, Background& b, LazyScan& scan) {
    const std::size_t T = c.nt(), P = c.spatial_size();
    if (P < 16 || T < 16) return;
    if (!scan.get().counts) return;
    std::vector<double> S(T, 0.0), N(T, 0.0);
    for_each_time_slab(c, 0, T, [&](std::size_t t0, std::size_t t1, const float* rows) {
        tbb::parallel_for(t0, t1, [&](std::size_t t) {
            const float* row = rows + (t - t0) * P;
            double m = 0, m2 = 0, raw = 0;
            for (std::size_t p = 0; p < P; ++p) {
                const double y = row[p], v = t >= b.floor_from ? y - b.at(p) : y;
                m += v, m2 += v * v, raw += y;
            }
            m /= P;
            S[t] = m2 / P - m * m;  // variance across the points
            N[t] = raw / P;         // Poisson: the variance of a count is its mean
        });
        return true;
    });
    const long w = 4;
    std::vector<float>& g = b.gain.v;
    g.assign(T, 1.0f);
    bool any = false;
    for (long t = 0; t < static_cast<long>(T); ++t) {
        double s = 0, nn = 0;
        for (long u = std::max(0L, t - w); u <= std::min<long>(T - 1, t + w); ++u) s += S[u], nn += N[u];
        s -= nn;  // beyond the counting noise
        if (nn > 0) {
            g[t] = static_cast<float>(std::max(0.0, s) / (std::max(0.0, s) + nn));
            any = true;
        }
    }
    if (!any) {
        g.clear();
        return;
    }
    b.gain_peak = 0;
    for (std::size_t t = b.floor_from; t < T; ++t) b.gain_peak = std::max(b.gain_peak, double(g[t]));
    b.gain.path0 = c.t_start + 0.5 * c.delta_t - shortest_device_legs(c);
    b.gain.dt = c.delta_t;
}

}  // namespace

Background estimate_background(const Capture& c, const std::string& spec) {
    LazyScan scan{c, std::nullopt};
    Background b = estimate_floor(c, spec, scan);
    if (b.mode == "auto") falloff_gain(c, b, scan);
    return b;
}

namespace {

Background estimate_floor(const Capture& c, const std::string& spec, LazyScan& scan) {
    Background b;
    if (spec == "none") return b;
    const std::size_t T = c.nt(), P = c.spatial_size();
    if (is_fourier(c.h_format) || T == 0 || P == 0) return b;
    if (spec != "auto") {
        char* end = nullptr;
        double v = std::strtod(spec.c_str(), &end);
        if (spec.empty() || *end != 0 || !std::isfinite(v) || v < 0)
            throw InputError("--background",
                             "must be auto, none or a number of counts per bin >= 0 (got '" + spec + "')");
        b.mode = "value";
        b.mean = v;
        if (v > 0) b.floor.assign(P, static_cast<float>(v));
        // Leading bins zero at every point (the window before light, bins zeroed) keep their zeros.
        while (b.floor_from < T && !scan.get().live[b.floor_from]) ++b.floor_from;
        return b;
    }
    b.mode = "auto";
    // Bins that are zero at every scan point. A floor makes every bin live (P points each with a
    // count of mean b: all zero with probability exp(-b P)); a leading run of dead bins is the
    // window before light, or bins zeroed by --skip-bins. A run of 8 dead bins after the first live
    // one means the data have no floor (a noiseless render, or a floor already removed).
    const std::vector<char>& live = scan.get().live;
    std::size_t t0 = 0;
    while (t0 < T && !live[t0]) ++t0;
    b.floor_from = t0;
    for (std::size_t t = t0, run = 0; t < T; ++t) {
        run = live[t] ? 0 : run + 1;
        if (run >= 8) {
            b.reason = "8 bins in a row are zero at every scan point: no floor (noiseless, or already removed)";
            return b;
        }
    }
    if (T - t0 < 16) {
        b.reason = "fewer than 16 bins after the leading zero bins";
        return b;
    }
    // Counts (every value an integer) have Poisson errors; other data are held to 1e-3.
    const bool counts = scan.get().counts;
    const std::size_t K = 16, seg = (T - t0) / K;
    std::vector<double> mean(K, 0.0);  // each segment's sum, in bin then point order, then its mean
    for_each_time_slab(c, t0, t0 + K * seg, [&](std::size_t a, std::size_t z, const float* rows) {
        const std::size_t k_lo = (a - t0) / seg, k_hi = (z - 1 - t0) / seg;
        tbb::parallel_for(k_lo, k_hi + 1, [&](std::size_t k) {
            double s = mean[k];
            for (std::size_t t = std::max(a, t0 + k * seg); t < std::min(z, t0 + (k + 1) * seg); ++t) {
                const float* row = rows + (t - a) * P;
                for (std::size_t p = 0; p < P; ++p) s += row[p];
            }
            mean[k] = s;
        });
        return true;
    });
    for (double& m : mean) m /= static_cast<double>(seg) * P;
    const double lowest = *std::min_element(mean.begin(), mean.end());
    if (!(lowest > 0)) {
        b.reason = "a time segment sums to zero over the wall";
        return b;
    }
    const double se = counts ? std::sqrt(lowest / (static_cast<double>(seg) * P)) : 1e-3 * lowest;
    // The level a segment may lie above the lowest and still hold no signal: three standard errors,
    // or the floor's own drift (kFloorDrift of it), whichever is larger. With thousands of points
    // a segment's standard error is a fraction of a percent, below the few percent by which a real
    // floor wanders over a window (ambient light, detector drift: +-2.5 % on a real capture).
    const double tol = std::max(3 * se, kFloorDrift * lowest);
    std::vector<std::size_t> quiet;
    for (std::size_t k = 0; k < K; ++k)
        if (mean[k] <= lowest + tol) quiet.push_back(k);
    double level = 0;
    // Each point's mean over the given segments, accumulated row by row (H has time on axis 0). A
    // segment that holds the point's own late signal (one far corner's last arrival can sit in a
    // segment quiet on the wall's mean) is left out: above the point's median segment by 4 of its
    // standard errors and the drift. Pure floor segments are left out with probability 3e-5.
    auto point_means = [&](const std::vector<std::size_t>& segs) {
        const std::size_t ns = segs.size();
        std::vector<double> out(P, 0.0);
        const std::size_t block = 4096, nblk = (P + block - 1) / block;
        // sums[p * ns + i]: point p over segment segs[i], in bin order.
        std::vector<double> sums(P * ns, 0.0);
        for (std::size_t i = 0; i < ns; ++i)
            for_each_time_slab(c, t0 + segs[i] * seg, t0 + (segs[i] + 1) * seg,
                               [&](std::size_t a, std::size_t z, const float* rows) {
                                   tbb::parallel_for(std::size_t(0), nblk, [&](std::size_t blk) {
                                       const std::size_t p0 = blk * block, p1 = std::min(P, p0 + block);
                                       for (std::size_t t = a; t < z; ++t) {
                                           const float* row = rows + (t - a) * P;
                                           for (std::size_t p = p0; p < p1; ++p) sums[p * ns + i] += row[p];
                                       }
                                   });
                                   return true;
                               });
        tbb::parallel_for(std::size_t(0), nblk, [&](std::size_t blk) {
            const std::size_t p0 = blk * block, p1 = std::min(P, p0 + block), np = p1 - p0;
            std::vector<double> v(ns);
            for (std::size_t q = 0; q < np; ++q) {
                for (std::size_t i = 0; i < ns; ++i) v[i] = sums[(p0 + q) * ns + i] / static_cast<double>(seg);
                std::vector<double> sorted = v;
                std::nth_element(sorted.begin(), sorted.begin() + ns / 2, sorted.end());
                const double med = sorted[ns / 2];
                const double cut =
                    med + std::max(counts ? 4 * std::sqrt(std::max(med, 0.0) / seg) : 0.0, kFloorDrift * med);
                double sum = 0;
                std::size_t used = 0;
                for (double x : v)
                    if (x <= cut) sum += x, ++used;
                out[p0 + q] = used ? sum / static_cast<double>(used) : med;
            }
        });
        return out;
    };
    std::vector<double> own;  // each point's level where the floor is measured
    double scale = 1;         // floor / that level (1: the level is the floor)
    std::size_t last = K;     // the last segment holding signal
    // The light's slow tail (multibounce, the scene around the target) may not have decayed when the
    // window ends, and a few slowly falling segments then look like a plateau. So after the
    // brightest segment the wall-mean is first fitted as floor + A r^j (j segments after it; least
    // squares for the floor and A at each r, r on a grid): the fit holds when it matches to the
    // tolerance above with a positive floor and tail.
    const std::size_t kmax = static_cast<std::size_t>(std::max_element(mean.begin(), mean.end()) - mean.begin());
    // The fit starts one to three segments after the brightest (the target's own return may reach
    // into the next ones), keeping at least 6 segments; the best start is the one that fits best.
    double fit_rms = 1e300, fit_b = 0, fit_a = 0, fit_r = 0;
    std::size_t fit_k0 = K, nt = 0;
    for (std::size_t k0 = kmax + 1; k0 <= kmax + 3 && k0 + 6 <= K; ++k0) {
        const std::size_t n_fit = K - k0;
        for (int ri = 30; ri <= 97; ++ri) {
            const double r = ri / 100.0;
            double sx = 0, sxx = 0, sy = 0, sxy = 0;
            for (std::size_t j = 0; j < n_fit; ++j) {
                const double x = std::pow(r, static_cast<double>(j)), y = mean[k0 + j];
                sx += x, sxx += x * x, sy += y, sxy += x * y;
            }
            const double det = n_fit * sxx - sx * sx;
            if (!(std::abs(det) > 0)) continue;
            const double a = (n_fit * sxy - sx * sy) / det, f = (sy - a * sx) / n_fit;
            if (!(a > 0) || !(f > 0)) continue;
            double ss = 0;
            for (std::size_t j = 0; j < n_fit; ++j) {
                const double e = mean[k0 + j] - f - a * std::pow(r, static_cast<double>(j));
                ss += e * e;
            }
            const double rms = std::sqrt(ss / n_fit);
            if (rms < fit_rms) fit_rms = rms, fit_b = f, fit_a = a, fit_r = r, fit_k0 = k0, nt = n_fit;
        }
    }
    const double fit_tol = std::max(3 * se, kFloorDrift * fit_b);
    const bool fits = fit_b > 5 * se && fit_rms <= fit_tol;
    // The fitted tail still above the tolerance at the window's end: the plateau would be its slope.
    const bool tail_left = fits && fit_a * std::pow(fit_r, static_cast<double>(nt - 1)) > fit_tol;
    if (quiet.size() >= 3 && !tail_left) {
        // A plateau: the floor is each point's own mean over the quiet segments.
        b.estimate = "plateau";
        b.quiet_bins = quiet.size() * seg;
        own = point_means(quiet);
        for (std::size_t k : quiet) level += mean[k] / quiet.size();
        // The last segment holding signal: above the quiet level by more than 5 standard errors and
        // twice the drift (a pure floor segment exceeds 5 standard errors with probability 3e-7).
        for (std::size_t k = 0; k < K; ++k)
            if (mean[k] > level + std::max(5 * se, 2 * kFloorDrift * level)) last = k;
    } else if (fits) {
        b.estimate = "tail fit";
        // The floor's share of the last three segments, applied to each point's own mean there.
        own = point_means({K - 3, K - 2, K - 1});
        const double m_tail = (mean[K - 3] + mean[K - 2] + mean[K - 1]) / 3;
        scale = fit_b / m_tail;
        level = fit_b;
        b.quiet_bins = 3 * seg;
        b.tail = {{"floor", fit_b}, {"amplitude", fit_a}, {"ratio_per_segment", fit_r}, {"rms", fit_rms}};
        // The signal ends with the last segment that stands out of the smooth tail (above the fitted
        // floor + tail by 5 standard errors and twice the drift): the tail itself is light from
        // everywhere, spread in depth, whose compensation would only amplify it and its noise.
        last = fit_k0 - 1;
        for (std::size_t j = 0; j < nt; ++j)
            if (mean[fit_k0 + j] - fit_b - fit_a * std::pow(fit_r, static_cast<double>(j)) >
                std::max(5 * se, 2 * kFloorDrift * fit_b))
                last = fit_k0 + j;
    } else {
        char why[256];
        std::snprintf(why, sizeof why,
                      "no plateau (%zu of 16 segments within %.3g of the lowest, 3 needed) and the tail after "
                      "the brightest segment does not fit floor + decay to that tolerance%s",
                      quiet.size(), tol, kmax + 7 <= K ? "" : " (fewer than 6 segments after it)");
        b.reason = why;
        return b;
    }
    b.floor.resize(P);
    double total = 0;
    for (std::size_t p = 0; p < P; ++p) {
        b.floor[p] = static_cast<float>(own[p] * scale);
        total += b.floor[p];
    }
    b.mean = total / P;
    if (!(b.mean > 0)) {
        b.floor.clear();
        b.reason = "the estimated floor is zero";
        return b;
    }
    double signal = 0;
    for (std::size_t k = 0; k < K; ++k) signal += (mean[k] - b.mean) * static_cast<double>(seg);
    b.signal_to_noise = std::max(0.0, signal) / std::sqrt(b.mean * static_cast<double>(K * seg));
    if (last < K)
        b.signal_end = c.t_start + static_cast<double>(t0 + (last + 1) * seg) * c.delta_t - shortest_device_legs(c);
    return b;
}

}  // namespace

}  // namespace nlos::recon

#include "recon/background.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "core/error.h"

namespace nlos::recon {

nlohmann::json Background::info() const {
    nlohmann::json j = {{"mode", mode}, {"mean_counts_per_bin", mean}};
    if (!floor.empty()) {
        auto [lo, hi] = std::minmax_element(floor.begin(), floor.end());
        j["min_counts_per_bin"] = *lo;
        j["max_counts_per_bin"] = *hi;
    }
    if (mode == "auto") j["quiet_bins_per_point"] = quiet_bins;
    if (std::isfinite(signal_end)) j["signal_end_path"] = signal_end;
    j["model"] = "constant floor per scan point (ambient + dark), subtracted before reconstruction";
    return j;
}

Background estimate_background(const Capture& c, const std::string& spec) {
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
        return b;
    }
    b.mode = "auto";
    // Bins that are zero at every scan point. A floor makes every bin live (P points each with a
    // count of mean b: all zero with probability exp(-b P)); a leading run of dead bins is the
    // window before light, or bins zeroed by --skip-bins. A run of 8 dead bins after the first live
    // one means the data have no floor (a noiseless render, or a floor already removed).
    std::vector<char> live(T, 0);
    tbb::parallel_for(std::size_t(0), T, [&](std::size_t t) {
        const float* row = &c.H[t * P];
        live[t] = std::any_of(row, row + P, [](float v) { return v != 0.0f; });
    });
    std::size_t t0 = 0;
    while (t0 < T && !live[t0]) ++t0;
    for (std::size_t t = t0, run = 0; t < T; ++t) {
        run = live[t] ? 0 : run + 1;
        if (run >= 8) return b;
    }
    if (T - t0 < 16) return b;
    // Counts (every value an integer) have Poisson errors; other data are held to 1e-3.
    bool counts = true;
    const std::size_t n = c.H.size(), step = std::max<std::size_t>(1, n / 1000000);
    for (std::size_t i = 0; i < n && counts; i += step) counts = c.H[i] == std::floor(c.H[i]);
    const std::size_t K = 16, seg = (T - t0) / K;
    std::vector<double> mean(K, 0.0);
    tbb::parallel_for(std::size_t(0), K, [&](std::size_t k) {
        double s = 0;
        for (std::size_t t = t0 + k * seg; t < t0 + (k + 1) * seg; ++t) {
            const float* row = &c.H[t * P];
            for (std::size_t p = 0; p < P; ++p) s += row[p];
        }
        mean[k] = s / (static_cast<double>(seg) * P);
    });
    const double lowest = *std::min_element(mean.begin(), mean.end());
    if (!(lowest > 0)) return b;
    const double se = counts ? std::sqrt(lowest / (static_cast<double>(seg) * P)) : 1e-3 * lowest;
    std::vector<std::size_t> quiet;
    for (std::size_t k = 0; k < K; ++k)
        if (mean[k] <= lowest + 3 * se) quiet.push_back(k);
    // A constant floor shows in several segments; one or two lowest segments are a decaying signal.
    if (quiet.size() < 3) return b;
    b.quiet_bins = quiet.size() * seg;
    // Each point's mean over the quiet bins, accumulated row by row (H has time on axis 0).
    std::vector<double> sum(P, 0.0);
    const std::size_t block = 4096;
    tbb::parallel_for(std::size_t(0), (P + block - 1) / block, [&](std::size_t blk) {
        const std::size_t p0 = blk * block, p1 = std::min(P, p0 + block);
        for (std::size_t k : quiet)
            for (std::size_t t = t0 + k * seg; t < t0 + (k + 1) * seg; ++t) {
                const float* row = &c.H[t * P];
                for (std::size_t p = p0; p < p1; ++p) sum[p] += row[p];
            }
    });
    b.floor.resize(P);
    double total = 0;
    for (std::size_t p = 0; p < P; ++p) {
        b.floor[p] = static_cast<float>(sum[p] / static_cast<double>(b.quiet_bins));
        total += b.floor[p];
    }
    b.mean = total / P;
    if (!(b.mean > 0)) {
        b.floor.clear();
        return b;
    }
    // The last segment holding signal, 5 standard errors above the quiet segments' mean level (not
    // above the lowest, a minimum of 16 that sits about 1.8 standard errors low; a pure floor
    // segment exceeds it with probability 3e-7): the path where it ends, in wall-to-wall metres.
    double level = 0;
    for (std::size_t k : quiet) level += mean[k] / quiet.size();
    std::size_t last = K;
    for (std::size_t k = 0; k < K; ++k)
        if (mean[k] > level + 5 * se) last = k;
    if (last < K) {
        double legs = 0;
        if (c.t_accounts_first_and_last_bounces) {
            double dmin = 1e30, lmin = 1e30;
            for (auto& q : c.sensor_grid.xyz) dmin = std::min(dmin, length(q - c.sensor_xyz));
            for (auto& q : c.laser_grid.xyz) lmin = std::min(lmin, length(q - c.laser_xyz));
            legs = dmin + lmin;
        }
        b.signal_end = c.t_start + static_cast<double>(t0 + (last + 1) * seg) * c.delta_t - legs;
    }
    return b;
}

}  // namespace nlos::recon

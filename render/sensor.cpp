#include "render/sensor.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <tbb/parallel_for.h>

#include "core/error.h"
#include "core/units.h"
#include "render/sampling.h"

namespace nlos::render {

namespace {

// PCG32 as a standard uniform random bit generator.
struct PcgEngine {
    using result_type = std::uint32_t;
    Pcg32 g;
    static constexpr result_type min() { return 0; }
    static constexpr result_type max() { return 0xFFFFFFFFu; }
    result_type operator()() { return g.next(); }
};

}  // namespace

std::vector<double> jitter_kernel(double sigma_bins) {
    if (!(sigma_bins > 0)) return {1.0};
    int half = static_cast<int>(std::ceil(5 * sigma_bins));
    std::vector<double> k(2 * half + 1);
    double s = 0, d = sigma_bins * std::sqrt(2.0);
    for (int i = -half; i <= half; ++i) {
        double w = 0.5 * (std::erf((i + 0.5) / d) - std::erf((i - 0.5) / d));
        k[i + half] = w;
        s += w;
    }
    for (auto& w : k) w /= s;
    return k;
}

std::vector<std::size_t> hot_point_columns(std::uint64_t seed, std::size_t count, std::size_t spatial) {
    if (count > spatial) throw Error("hot_point_columns: more hot points than scan points");
    std::vector<std::size_t> idx(spatial);
    for (std::size_t i = 0; i < spatial; ++i) idx[i] = i;
    Pcg32 g(hash_seed_point(seed ^ 0x407B0127ULL, 0), 0x9);
    for (std::size_t i = 0; i < count; ++i) {
        // j uniform in [i, spatial): 53 random bits, so the bias is below 2^-20 for any grid.
        std::size_t j = i + static_cast<std::size_t>(g.uniform() * static_cast<double>(spatial - i));
        if (j >= spatial) j = spatial - 1;
        std::swap(idx[i], idx[j]);
    }
    idx.resize(count);
    std::sort(idx.begin(), idx.end());
    return idx;
}

SensorResult apply_sensor_model(std::vector<float>& H, std::size_t nt, std::size_t spatial, double delta_t,
                                const SensorModel& m) {
    SensorResult res;
    if (m.jitter_fwhm > 0) {
        double sigma = m.jitter_fwhm / (2 * std::sqrt(2 * std::log(2.0))) / delta_t;
        std::vector<double> k = jitter_kernel(sigma);
        int half = static_cast<int>(k.size() / 2);
        tbb::parallel_for(std::size_t(0), spatial, [&](std::size_t p) {
            std::vector<double> in(nt), out(nt, 0.0);
            for (std::size_t t = 0; t < nt; ++t) in[t] = H[t * spatial + p];
            for (std::size_t t = 0; t < nt; ++t) {
                if (in[t] == 0) continue;
                for (int o = -half; o <= half; ++o) {
                    long long u = static_cast<long long>(t) + o;
                    if (u >= 0 && u < static_cast<long long>(nt)) out[u] += in[t] * k[o + half];
                }
            }
            for (std::size_t t = 0; t < nt; ++t) H[t * spatial + p] = static_cast<float>(out[t]);
        });
    }
    if (m.photons_per_point > 0) {
        double sum = 0;
        for (float v : H) sum += v;
        double scale = m.counts_per_unit_H > 0 ? m.counts_per_unit_H
                       : sum > 0               ? m.photons_per_point * static_cast<double>(spatial) / sum
                                               : 0.0;
        res.counts_per_unit_H = scale;
        double bg = m.dark_counts_per_bin + m.ambient_per_bin;
        // The shaped floor (sensor.h): per-bin drift and tail factors, per-point floors.
        const bool shaped = m.floor_variation > 0 || m.floor_drift > 0 || m.tail_fraction > 0 || m.hot_points > 0;
        if (!m.point_u.empty() && m.point_u.size() != spatial)
            throw Error("apply_sensor_model: point_u must hold one position per column");
        std::vector<double> drift(nt, 1.0), tail(nt, 0.0);
        std::vector<char> hot(spatial, 0);
        if (shaped) {
            for (std::size_t t = 0; t < nt; ++t) {
                drift[t] =
                    1 + m.floor_drift * std::sin(2 * kPi * (static_cast<double>(t) + 0.5) / static_cast<double>(nt));
                double tc = m.t_start + (static_cast<double>(t) + 0.5) * delta_t;
                if (m.tail_fraction > 0 && tc >= m.tail_start)
                    tail[t] = m.tail_fraction * std::exp(-(tc - m.tail_start) / m.tail_decay);
            }
            res.hot_columns = hot_point_columns(m.seed, m.hot_points, spatial);
            for (std::size_t c : res.hot_columns) hot[c] = 1;
        }
        tbb::parallel_for(std::size_t(0), spatial, [&](std::size_t p) {
            PcgEngine e{Pcg32(hash_seed_point(m.seed ^ 0x5E5A0125ULL, p), 0x7)};
            const double u = m.point_u.empty() ? 0.5 : m.point_u[p];
            const double floor_p = bg * (1 + m.floor_variation * (u - 0.5));
            const double base_p = hot[p] ? kHotFactor * floor_p : floor_p;
            for (std::size_t t = 0; t < nt; ++t) {
                double lambda = shaped ? scale * H[t * spatial + p] + base_p * drift[t] + floor_p * tail[t]
                                       : scale * H[t * spatial + p] + bg;
                double c = 0;
                if (lambda > 0) c = static_cast<double>(std::poisson_distribution<long long>(lambda)(e));
                H[t * spatial + p] = static_cast<float>(c);
            }
        });
    }
    // A preparer's cut: after the counts, so the counts of the other bins do not depend on it.
    const std::size_t cut = std::min(m.zero_leading_bins, nt);
    std::fill(H.begin(), H.begin() + static_cast<std::ptrdiff_t>(cut * spatial), 0.0f);
    return res;
}

}  // namespace nlos::render

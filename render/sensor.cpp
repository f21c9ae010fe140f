#include "render/sensor.h"

#include <cmath>
#include <random>

#include <tbb/parallel_for.h>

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
        tbb::parallel_for(std::size_t(0), spatial, [&](std::size_t p) {
            PcgEngine e{Pcg32(hash_seed_point(m.seed ^ 0x5E5A0125ULL, p), 0x7)};
            for (std::size_t t = 0; t < nt; ++t) {
                double lambda = scale * H[t * spatial + p] + bg;
                double c = 0;
                if (lambda > 0) c = static_cast<double>(std::poisson_distribution<long long>(lambda)(e));
                H[t * spatial + p] = static_cast<float>(c);
            }
        });
    }
    return res;
}

}  // namespace nlos::render

#include "recon/baselines/square_resampler.h"

#include <algorithm>
#include <cmath>

namespace nlos::recon {

SquareResampler::SquareResampler(std::size_t n) : n_(n) {
    const double N = static_cast<double>(n);
    fwd_.start.push_back(0);
    for (std::size_t k = 0; k < n; ++k) {
        double a = std::sqrt(k * N), b = std::sqrt((k + 1) * N);
        std::size_t m0 = static_cast<std::size_t>(std::floor(a));
        for (std::size_t m = m0; m < n && m < b; ++m) {
            double w = std::min(b, m + 1.0) - std::max(a, double(m));
            if (w > 0) {
                fwd_.col.push_back(m);
                fwd_.w.push_back(static_cast<float>(w));
            }
        }
        fwd_.start.push_back(fwd_.col.size());
    }
    inv_.start.push_back(0);
    for (std::size_t m = 0; m < n; ++m) {
        double a = double(m) * m, b = (m + 1.0) * (m + 1.0);
        std::size_t k0 = static_cast<std::size_t>(std::floor(a / N));
        for (std::size_t k = k0; k < n && k * N < b; ++k) {
            double w = (std::min(b, (k + 1) * N) - std::max(a, k * N)) / N;
            if (w > 0) {
                inv_.col.push_back(k);
                inv_.w.push_back(static_cast<float>(w));
            }
        }
        inv_.start.push_back(inv_.col.size());
    }
}

}  // namespace nlos::recon

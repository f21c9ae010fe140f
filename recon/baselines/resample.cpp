#include "recon/baselines/resample.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace nlos::recon {

void resample_to_grid(const NativeVolume& nv, const Grid3& g, Volume& v) {
    v.x = g.x;
    v.y = g.y;
    v.z = g.z;
    v.allocate();
    auto same = [](const std::vector<double>& ax, double a0, double d, std::size_t n) {
        if (ax.size() != n) return false;
        for (std::size_t i = 0; i < n; ++i)
            if (std::abs(ax[i] - (a0 + d * i)) > 1e-6 * d) return false;
        return true;
    };
    if (same(g.x, nv.x0, nv.dx, nv.nx) && same(g.y, nv.y0, nv.dy, nv.ny) && same(g.z, nv.z0, nv.dz, nv.nz)) {
        std::copy(nv.data.begin(), nv.data.end(), v.data.begin());
        return;
    }
    // Per-axis interpolation weights, then a trilinear gather.
    struct W {
        long i;
        float a;
    };  // i < 0: outside
    auto weights = [](const std::vector<double>& ax, double a0, double d, std::size_t n) {
        std::vector<W> w(ax.size());
        for (std::size_t k = 0; k < ax.size(); ++k) {
            double f = (ax[k] - a0) / d;
            if (n == 1) {
                w[k] = {std::abs(f) < 0.5 ? 0L : -1L, 0.0f};
                continue;
            }
            if (f < -1e-6 || f > n - 1 + 1e-6) {
                w[k] = {-1, 0};
                continue;
            }
            f = std::clamp(f, 0.0, double(n - 1));
            long i = std::min(static_cast<long>(std::floor(f)), static_cast<long>(n) - 2);
            w[k] = {i, static_cast<float>(f - i)};
        }
        return w;
    };
    auto wx = weights(g.x, nv.x0, nv.dx, nv.nx), wy = weights(g.y, nv.y0, nv.dy, nv.ny),
         wz = weights(g.z, nv.z0, nv.dz, nv.nz);
    const std::size_t NY = nv.ny, NZ = nv.nz;
    auto at = [&](long i, long j, long k) {
        return nv.data[(std::size_t(i) * NY + std::size_t(j)) * NZ + std::size_t(k)];
    };
    tbb::parallel_for(std::size_t(0), g.x.size(), [&](std::size_t a) {
        if (wx[a].i < 0) return;
        long i = wx[a].i;
        float ax = wx[a].a;
        long i1 = nv.nx > 1 ? i + 1 : i;
        for (std::size_t b = 0; b < g.y.size(); ++b) {
            if (wy[b].i < 0) continue;
            long j = wy[b].i, j1 = nv.ny > 1 ? j + 1 : j;
            float ay = wy[b].a;
            for (std::size_t cz = 0; cz < g.z.size(); ++cz) {
                if (wz[cz].i < 0) continue;
                long k = wz[cz].i, k1 = nv.nz > 1 ? k + 1 : k;
                float az = wz[cz].a;
                float c00 = at(i, j, k) * (1 - az) + at(i, j, k1) * az;
                float c01 = at(i, j1, k) * (1 - az) + at(i, j1, k1) * az;
                float c10 = at(i1, j, k) * (1 - az) + at(i1, j, k1) * az;
                float c11 = at(i1, j1, k) * (1 - az) + at(i1, j1, k1) * az;
                float c0 = c00 * (1 - ay) + c01 * ay, c1 = c10 * (1 - ay) + c11 * ay;
                v.at(a, b, cz) = c0 * (1 - ax) + c1 * ax;
            }
        }
    });
}

}  // namespace nlos::recon

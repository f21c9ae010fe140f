#include "recon/bp.h"

#include <tbb/parallel_for.h>

#include <cmath>

#include "core/error.h"
#include "core/progress.h"

namespace nlos::recon {

double bp_memory_bytes(const Capture& c, const Grid3& g) {
    return 4.0 * c.H.size() + 4.0 * g.x.size() * g.y.size() * g.z.size();
}

void backproject(const Capture& c, const Grid3& g, bool compensate_falloff, bool quiet, Volume& v,
                 nlohmann::json& info) {
    if (is_fourier(c.h_format))
        throw InputError("bp", "needs time-domain data; this capture is Fourier-domain (" +
                                   std::string(to_string(c.h_format)) + ")");
    const std::size_t P = pair_count(c), nt = c.nt(), L = c.laser_grid.size(), S = c.sensor_grid.size();
    const bool exhaustive = c.is_exhaustive(), single = !exhaustive && L == 1;
    const bool confocal = !exhaustive && !single && c.is_confocal();
    // [pair][bin] copy for contiguous reads along time.
    std::vector<float> data(P * nt);
    tbb::parallel_for(std::size_t(0), P, [&](std::size_t p) {
        for (std::size_t k = 0; k < nt; ++k) data[p * nt + k] = c.H[k * P + p];
    });
    std::vector<double> offset_bins(P);  // bin coordinate of path 0 plus the half-bin centre shift
    for (std::size_t p = 0; p < P; ++p) offset_bins[p] = path_offset(c, p) / c.delta_t + 0.5;
    v.x = g.x;
    v.y = g.y;
    v.z = g.z;
    v.allocate();
    const std::size_t nx = g.x.size(), ny = g.y.size(), nz = g.z.size();
    const double inv_dt = 1.0 / c.delta_t;
    Progress prog("bp", nx * ny, quiet);
    // Per voxel column, blocks of up to kBlock depths: the distances to every laser and sensor
    // point first, then the pairs in the outer loop so each pair's time series is read forwards
    // (the paths grow with depth) instead of one cache miss per pair and voxel.
    constexpr std::size_t kBlock = 64;
    tbb::parallel_for(std::size_t(0), nx * ny, [&](std::size_t col) {
        std::size_t ix = col / ny, iy = col % ny;
        std::vector<double> dl(L * kBlock), ds(S * kBlock), acc(kBlock);
        for (std::size_t z0 = 0; z0 < nz; z0 += kBlock) {
            const std::size_t B = std::min(kBlock, nz - z0);
            for (std::size_t b = 0; b < B; ++b) {
                Vec3 pos = g.frame.to_world({g.x[ix], g.y[iy], g.z[z0 + b]});
                for (std::size_t s = 0; s < S; ++s) ds[s * kBlock + b] = length(pos - c.sensor_grid.xyz[s]);
                if (!confocal)
                    for (std::size_t l = 0; l < L; ++l) dl[l * kBlock + b] = length(pos - c.laser_grid.xyz[l]);
            }
            std::fill(acc.begin(), acc.end(), 0.0);
            auto add = [&](std::size_t p, const double* rl, const double* rs) {
                const float* h = &data[p * nt];
                const double off = offset_bins[p];
                for (std::size_t b = 0; b < B; ++b) {
                    double u = (rl[b] + rs[b]) * inv_dt - off;
                    double fl = std::floor(u);
                    long k = static_cast<long>(fl);
                    if (k < -1 || k >= static_cast<long>(nt)) continue;
                    double f = u - fl;
                    double val = 0;
                    if (k >= 0) val += (1 - f) * h[k];
                    if (k + 1 < static_cast<long>(nt)) val += f * h[k + 1];
                    if (compensate_falloff) val *= rl[b] * rl[b] * rs[b] * rs[b];
                    acc[b] += val;
                }
            };
            if (exhaustive) {
                for (std::size_t l = 0; l < L; ++l)
                    for (std::size_t s = 0; s < S; ++s) add(l * S + s, &dl[l * kBlock], &ds[s * kBlock]);
            } else if (single) {
                for (std::size_t s = 0; s < S; ++s) add(s, &dl[0], &ds[s * kBlock]);
            } else if (confocal) {
                for (std::size_t p = 0; p < P; ++p) add(p, &ds[p * kBlock], &ds[p * kBlock]);
            } else {
                for (std::size_t p = 0; p < P; ++p) add(p, &dl[p * kBlock], &ds[p * kBlock]);
            }
            for (std::size_t b = 0; b < B; ++b) v.at(ix, iy, z0 + b) = static_cast<float>(acc[b]);
        }
        prog.advance();
    });
    prog.finish();
    info["compensate_falloff"] = compensate_falloff;
    info["falloff_weight"] = compensate_falloff ? "|v-x_l|^2 |v-x_s|^2" : "1";
    info["time_interpolation"] = "linear between bin centres";
    info["pairs"] = P;
}

}  // namespace nlos::recon

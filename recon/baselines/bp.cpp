#include "recon/baselines/bp.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "core/error.h"
#include "core/progress.h"
#include "recon/background.h"
#include "recon/fast_math.h"
#include "recon/scan_pairs.h"

namespace nlos::recon {

double bp_memory_bytes(const Capture& c, const Grid3& g) {
    return 4.0 * c.H.size() + 4.0 * g.x.size() * g.y.size() * g.z.size();
}

namespace {

constexpr std::size_t kBlock = 64;  // depths per block: a voxel column's accumulators stay in registers / L1

// One scan pair over a block of depths z[b] of one voxel column (vectorised over b). The pair's
// distances are sqrt(a + 2 z c + z^2) with a = |column base - x|^2 and c = (base - x) . n, for its
// laser (al, cl) and sensor (as, cs) points (confocal: the same point). The path t reads H linearly
// between bin centres at u = t / dt - off, zero outside [-1, nt].
// The series is stored as consecutive bin pairs (bin k and k + 1 in one 64-bit word), so each read
// is one load.
template <bool confocal, bool compensate>
NLOS_CLONES void bp_pair(const std::uint64_t* __restrict h, float nt, float off, float inv_dt, float al, float cl,
                         float as, float cs, float cap, const float* __restrict z, std::size_t n,
                         float* __restrict acc) {
    for (std::size_t b = 0; b < n; ++b) {
        const float zb = z[b], z2 = zb * zb;
        const float rs = std::sqrt(as + 2.0f * zb * cs + z2);
        const float rl = confocal ? rs : std::sqrt(al + 2.0f * zb * cl + z2);
        const float u = (rl + rs) * inv_dt - off;
        const float fl = std::floor(u);
        const bool ok = (fl >= -1.0f) & (fl <= nt);
        // The index is clamped rather than masked, so the two loads are plain gathers.
        const int i = static_cast<int>(std::min(std::max(fl, -1.0f), nt)) + 1;
        const float f = u - fl;
        const std::uint64_t w = h[i];
        float h0, h1;
        const std::uint32_t w0 = static_cast<std::uint32_t>(w), w1 = static_cast<std::uint32_t>(w >> 32);
        std::memcpy(&h0, &w0, 4);
        std::memcpy(&h1, &w1, 4);
        float v = (1.0f - f) * h0 + f * h1;
        if (compensate) {
            // r_l^2 r_s^2, its growth held where the path passes the falloff cap
            const float q = cap / (rl + rs), q2 = q < 1.0f ? q * q : 1.0f;
            v *= rl * rl * rs * rs * (q2 * q2);
        }
        acc[b] += ok ? v : 0.0f;
    }
}

using PairFn = void (*)(const std::uint64_t*, float, float, float, float, float, float, float, float, const float*,
                        std::size_t, float*);

}  // namespace

void backproject(const Capture& c, const Grid3& g, bool compensate_falloff, bool quiet, Volume& v, nlohmann::json& info,
                 const std::vector<float>* floor, double falloff_cap, const Background* gain, std::size_t floor_from) {
    const float cap = static_cast<float>(falloff_cap);
    if (is_fourier(c.h_format))
        throw InputError("bp", "needs time-domain data; this capture is Fourier-domain (" +
                                   std::string(to_string(c.h_format)) + ")");
    const std::size_t P = pair_count(c), nt = c.nt(), L = c.laser_grid.size(), S = c.sensor_grid.size();
    const bool exhaustive = c.is_exhaustive(), single = !exhaustive && L == 1;
    const bool confocal = !exhaustive && !single && c.is_confocal();
    // [pair][bin pair] copy for contiguous reads along time: word i holds bins i - 1 and i (zero
    // outside [0, nt)), i in [0, nt + 2).
    const std::size_t row = nt + 2;
    std::vector<std::uint64_t> data(P * row, 0);
    tbb::parallel_for(std::size_t(0), P, [&](std::size_t p) {
        const float b = floor && !floor->empty() ? (*floor)[p] : 0.0f;
        const double off = path_offset(c, p) + 0.5 * c.delta_t;
        auto bits = [&](long k) -> std::uint64_t {
            if (k < 0 || k >= static_cast<long>(nt)) return 0;
            float h = c.H[static_cast<std::size_t>(k) * P + p] - (static_cast<std::size_t>(k) >= floor_from ? b : 0.0f);
            if (gain) h *= static_cast<float>(gain->gain.at(off + static_cast<double>(k) * c.delta_t));
            std::uint32_t u;
            std::memcpy(&u, &h, 4);
            return u;
        };
        for (std::size_t i = 0; i < row; ++i)
            data[p * row + i] = bits(static_cast<long>(i) - 1) | (bits(static_cast<long>(i)) << 32);
    });
    std::vector<float> offset_bins(P);  // bin coordinate of path 0 plus the half-bin centre shift
    for (std::size_t p = 0; p < P; ++p) offset_bins[p] = static_cast<float>(path_offset(c, p) / c.delta_t + 0.5);
    std::vector<PairIndex> pairs(P);
    for (std::size_t p = 0; p < P; ++p) pairs[p] = pair_of(c, p);
    v.x = g.x;
    v.y = g.y;
    v.z = g.z;
    v.allocate();
    const std::size_t nx = g.x.size(), ny = g.y.size(), nz = g.z.size();
    const float inv_dt = static_cast<float>(1.0 / c.delta_t), ntf = static_cast<float>(nt);
    std::vector<float> zf(nz);
    for (std::size_t k = 0; k < nz; ++k) zf[k] = static_cast<float>(g.z[k]);
    PairFn fn = confocal ? (compensate_falloff ? bp_pair<true, true> : bp_pair<true, false>)
                         : (compensate_falloff ? bp_pair<false, true> : bp_pair<false, false>);
    Progress prog("bp", nx * ny, quiet);
    // Tiles of kTile neighbouring voxel columns (along y) share each pair's bins (their paths differ
    // by less than a tile's width), so a pair's series is read from memory once per tile and
    // depth block, not once per column. Per column: the squared distances and projections of its
    // base point (the wall-frame point at depth 0) to every laser and sensor point.
    constexpr std::size_t kTile = 8;
    const std::size_t tiles_y = (ny + kTile - 1) / kTile;
    tbb::parallel_for(std::size_t(0), nx * tiles_y, [&](std::size_t task) {
        const std::size_t ix = task / tiles_y, iy0 = (task % tiles_y) * kTile, nc = std::min(kTile, ny - iy0);
        std::vector<float> la(kTile * L), lc(kTile * L), sa(kTile * S), sc(kTile * S), acc(kTile * kBlock);
        for (std::size_t t = 0; t < nc; ++t) {
            const Vec3 base = g.frame.to_world({g.x[ix], g.y[iy0 + t], 0.0});
            for (std::size_t l = 0; l < L; ++l) {
                Vec3 d = base - c.laser_grid.xyz[l];
                la[l * kTile + t] = static_cast<float>(dot(d, d));
                lc[l * kTile + t] = static_cast<float>(dot(d, g.frame.n));
            }
            for (std::size_t s = 0; s < S; ++s) {
                Vec3 d = base - c.sensor_grid.xyz[s];
                sa[s * kTile + t] = static_cast<float>(dot(d, d));
                sc[s * kTile + t] = static_cast<float>(dot(d, g.frame.n));
            }
        }
        for (std::size_t z0 = 0; z0 < nz; z0 += kBlock) {
            const std::size_t B = std::min(kBlock, nz - z0);
            std::fill(acc.begin(), acc.end(), 0.0f);
            for (std::size_t p = 0; p < P; ++p) {
                const PairIndex q = pairs[p];
                const std::uint64_t* h = &data[p * row];
                for (std::size_t t = 0; t < nc; ++t)
                    fn(h, ntf, offset_bins[p], inv_dt, la[q.laser * kTile + t], lc[q.laser * kTile + t],
                       sa[q.sensor * kTile + t], sc[q.sensor * kTile + t], cap, &zf[z0], B, &acc[t * kBlock]);
            }
            for (std::size_t t = 0; t < nc; ++t)
                for (std::size_t b = 0; b < B; ++b) v.at(ix, iy0 + t, z0 + b) = acc[t * kBlock + b];
        }
        prog.advance(nc);
    });
    prog.finish();
    info["compensate_falloff"] = compensate_falloff;
    info["falloff_weight"] = compensate_falloff ? "|v-x_l|^2 |v-x_s|^2" : "1";
    info["time_interpolation"] = "linear between bin centres";
    info["arithmetic"] = "float32, vectorised over depth";
    info["pairs"] = P;
}

}  // namespace nlos::recon

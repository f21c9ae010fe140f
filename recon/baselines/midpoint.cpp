#include "recon/baselines/midpoint.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "recon/scan_pairs.h"

namespace nlos::recon {

namespace {

// The midpoint grid as an empty cube: frame, nx, ny, x0, y0 and dx = dy set, no bins.
ConfocalCube midpoint_grid(const Capture& c) {
    ConfocalCube g;
    g.frame = wall_frame_of(scan_points(c));
    double lo_x = 1e300, hi_x = -1e300, lo_y = 1e300, hi_y = -1e300;
    for (std::size_t p = 0; p < pair_count(c); ++p) {
        PairIndex q = pair_of(c, p);
        Vec3 m = g.frame.to_local(0.5 * (c.laser_grid.xyz[q.laser] + c.sensor_grid.xyz[q.sensor]));
        lo_x = std::min(lo_x, m.x);
        hi_x = std::max(hi_x, m.x);
        lo_y = std::min(lo_y, m.y);
        hi_y = std::max(hi_y, m.y);
    }
    const double h = wall_spacing(c) * (c.laser_grid.size() == 1 ? 0.5 : 1.0);
    g.dx = g.dy = h;
    g.nx = static_cast<std::size_t>(std::llround((hi_x - lo_x) / h)) + 1;
    g.ny = static_cast<std::size_t>(std::llround((hi_y - lo_y) / h)) + 1;
    // centre the grid on the midpoints' box
    g.x0 = 0.5 * (lo_x + hi_x) - 0.5 * h * (g.nx - 1.0);
    g.y0 = 0.5 * (lo_y + hi_y) - 0.5 * h * (g.ny - 1.0);
    return g;
}

void require_non_confocal(const Capture& c, const std::string& method) {
    if (is_fourier(c.h_format))
        throw InputError(method, "needs time-domain data; this capture is Fourier-domain (" +
                                     std::string(to_string(c.h_format)) + ")");
    if (c.is_confocal()) throw InputError(method, "--midpoint applies to non-confocal data; this capture is confocal");
}

}  // namespace

void midpoint_dims(const Capture& c, std::size_t& nx, std::size_t& ny) {
    ConfocalCube g = midpoint_grid(c);
    nx = g.nx;
    ny = g.ny;
}

double midpoint_cube_bytes(const Capture& c, double max_path) {
    ConfocalCube g = midpoint_grid(c);
    return 4.0 * g.nx * g.ny * confocal_cube_bins(c, max_path);
}

ConfocalCube midpoint_cube(const Capture& c, const std::string& method, double max_path, bool moveout,
                           const std::vector<float>* floor, std::size_t floor_from) {
    require_non_confocal(c, method);
    ConfocalCube q = midpoint_grid(c);
    if (q.nx < 2 || q.ny < 2) throw InputError(method, "the laser-sensor midpoints span fewer than 2 x 2 grid points");
    const double h = q.dx;
    q.dt = c.delta_t;
    q.nt = confocal_cube_bins(c, max_path);
    if (q.nt == 0) throw InputError(method, "the capture's time window ends before light returns to the wall");
    // Bilinear splat weights of each pair on the grid.
    const std::size_t P = pair_count(c);
    struct Splat {
        std::size_t node[4];
        float w[4];
        double shift, d2;
    };
    std::vector<Splat> sp(P);
    std::vector<double> weight(q.nx * q.ny, 0.0);
    for (std::size_t p = 0; p < P; ++p) {
        PairIndex pi = pair_of(c, p);
        Vec3 m = q.frame.to_local(0.5 * (c.laser_grid.xyz[pi.laser] + c.sensor_grid.xyz[pi.sensor]));
        double fx = std::clamp((m.x - q.x0) / h, 0.0, q.nx - 1.0), fy = std::clamp((m.y - q.y0) / h, 0.0, q.ny - 1.0);
        std::size_t ix = std::min(static_cast<std::size_t>(fx), q.nx - 2),
                    iy = std::min(static_cast<std::size_t>(fy), q.ny - 2);
        double ax = fx - ix, ay = fy - iy;
        Splat& s = sp[p];
        s.node[0] = ix * q.ny + iy;
        s.w[0] = static_cast<float>((1 - ax) * (1 - ay));
        s.node[1] = ix * q.ny + iy + 1;
        s.w[1] = static_cast<float>((1 - ax) * ay);
        s.node[2] = (ix + 1) * q.ny + iy;
        s.w[2] = static_cast<float>(ax * (1 - ay));
        s.node[3] = (ix + 1) * q.ny + iy + 1;
        s.w[3] = static_cast<float>(ax * ay);
        s.shift = path_offset(c, p) / c.delta_t;
        s.d2 = moveout ? length_sq(c.laser_grid.xyz[pi.laser] - c.sensor_grid.xyz[pi.sensor]) : 0.0;
        for (int k = 0; k < 4; ++k) weight[s.node[k]] += s.w[k];
    }
    q.data.assign(q.nx * q.ny * q.nt, 0.0f);
    const std::size_t S = c.spatial_size(), nt_in = c.nt();
    // Parallel over output bins: every pair adds to the same nodes, so split the time axis instead.
    const std::size_t chunk = 16;
    tbb::parallel_for(std::size_t(0), (q.nt + chunk - 1) / chunk, [&](std::size_t b) {
        std::size_t k0 = b * chunk, k1 = std::min(q.nt, k0 + chunk);
        for (std::size_t p = 0; p < P; ++p) {
            const Splat& s = sp[p];
            const double b = floor && !floor->empty() ? (*floor)[p] : 0.0;
            const long from = static_cast<long>(floor_from);
            double sf = std::floor(s.shift), frac = s.shift - sf;
            long shift = static_cast<long>(sf);
            for (std::size_t k = k0; k < k1; ++k) {
                double v = 0;
                if (s.d2 > 0) {
                    // bin centre t_c -> t = sqrt(t_c^2 + d^2), read at that path (linear between
                    // bin centres), times dt/dt_c = t_c / t so bins keep holding integrals
                    double tc = (k + 0.5) * c.delta_t, t = std::sqrt(tc * tc + s.d2);
                    double u = t / c.delta_t - s.shift - 0.5, fl = std::floor(u), f = u - fl;
                    long j = static_cast<long>(fl);
                    if (j >= 0 && j < static_cast<long>(nt_in)) v += (1 - f) * (c.H[j * S + p] - (j >= from ? b : 0.0));
                    if (j + 1 >= 0 && j + 1 < static_cast<long>(nt_in))
                        v += f * (c.H[(j + 1) * S + p] - (j + 1 >= from ? b : 0.0));
                    v *= tc / t;
                } else {
                    long j = static_cast<long>(k) - shift;
                    if (j >= 0 && j < static_cast<long>(nt_in))
                        v += (1 - frac) * (c.H[j * S + p] - (j >= from ? b : 0.0));
                    if (frac > 1e-9 && j - 1 >= 0 && j - 1 < static_cast<long>(nt_in))
                        v += frac * (c.H[(j - 1) * S + p] - (j - 1 >= from ? b : 0.0));
                }
                if (v == 0) continue;
                for (int e = 0; e < 4; ++e) q.data[s.node[e] * q.nt + k] += static_cast<float>(s.w[e] * v);
            }
        }
    });
    tbb::parallel_for(std::size_t(0), q.nx * q.ny, [&](std::size_t node) {
        if (weight[node] <= 1e-12) return;
        float inv = static_cast<float>(1.0 / weight[node]);
        for (std::size_t k = 0; k < q.nt; ++k) q.data[node * q.nt + k] *= inv;
    });
    return q;
}

}  // namespace nlos::recon

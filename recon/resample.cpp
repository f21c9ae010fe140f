#include "recon/resample.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/progress.h"

namespace nlos::recon {

std::string scan_type_name(const Capture& c) {
    if (is_fourier(c.h_format)) return "Fourier-domain";
    if (c.is_exhaustive()) return "exhaustive";
    if (c.is_confocal()) return "confocal";
    if (c.laser_grid.size() == 1) return "single-laser";
    return "paired non-confocal";
}

std::size_t pair_count(const Capture& c) { return c.spatial_size(); }

PairIndex pair_of(const Capture& c, std::size_t p) {
    if (c.is_exhaustive()) {
        std::size_t s = c.sensor_grid.size();
        return {p / s, p % s};
    }
    if (c.laser_grid.size() == 1) return {0, p};
    return {p, p};
}

double path_offset(const Capture& c, std::size_t p) {
    double off = c.t_start;
    if (c.t_accounts_first_and_last_bounces) {
        PairIndex q = pair_of(c, p);
        off -= length(c.laser_grid.xyz[q.laser] - c.laser_xyz) + length(c.sensor_grid.xyz[q.sensor] - c.sensor_xyz);
    }
    return off;
}

namespace {

struct RegularAxes {
    WallFrame frame;
    double x0, y0, dx, dy;
    bool flip_y;  // grid's second index runs along -v
};

RegularAxes regular_axes(const Capture& c, const std::string& method) {
    const WallGrid& g = c.sensor_grid;
    if (g.format != GridFormat::X_Y_3 || g.nx() < 2 || g.ny() < 2)
        throw InputError(method, "needs the sensor points on a regular X_Y_3 grid of at least 2 x 2 points");
    RegularAxes a;
    a.frame = wall_frame_of(g);
    std::size_t nx = g.nx(), ny = g.ny();
    Vec3 p0 = a.frame.to_local(g.xyz[0]);
    Vec3 ax = (a.frame.to_local(g.xyz[(nx - 1) * ny]) - p0) / (nx - 1.0);
    Vec3 ay = (a.frame.to_local(g.xyz[ny - 1]) - p0) / (ny - 1.0);
    a.dx = ax.x;
    a.flip_y = ay.y < 0;
    a.dy = std::abs(ay.y);
    if (!(a.dx > 0) || !(a.dy > 0)) throw InputError(method, "sensor grid has zero spacing");
    double tol = 1e-3 * std::min(a.dx, a.dy);
    for (std::size_t i = 0; i < nx; ++i)
        for (std::size_t j = 0; j < ny; ++j) {
            Vec3 e = p0 + ax * double(i) + ay * double(j);
            Vec3 l = a.frame.to_local(g.xyz[i * ny + j]);
            if (length(l - e) > tol)
                throw InputError(method, "needs a regular planar sensor grid; point (" + std::to_string(i) + ", " +
                                             std::to_string(j) + ") is off the grid");
        }
    a.x0 = p0.x;
    a.y0 = a.flip_y ? p0.y + ay.y * (ny - 1.0) : p0.y;
    return a;
}

void require_confocal(const Capture& c, const std::string& method) {
    if (is_fourier(c.h_format))
        throw InputError(method, "needs time-domain data; this capture is Fourier-domain (" +
                                     std::string(to_string(c.h_format)) + ")");
    if (!c.is_confocal() || c.h_format != HFormat::T_Sx_Sy)
        throw InputError(method, "needs confocal data on a T_Sx_Sy grid; this capture is " + scan_type_name(c) +
                                     " (" + to_string(c.h_format) + "); pass --midpoint to approximate confocal data "
                                     "at the laser-sensor midpoints");
}

}  // namespace

std::size_t confocal_cube_bins(const Capture& c, double max_path) {
    double end = -1e300;
    for (std::size_t p = 0; p < pair_count(c); ++p) end = std::max(end, path_offset(c, p) + c.nt() * c.delta_t);
    if (max_path > 0) end = std::min(end, max_path);
    if (!(end > 0)) return 0;
    return static_cast<std::size_t>(std::ceil(end / c.delta_t - 1e-9));
}

double confocal_cube_bytes(const Capture& c, double max_path) {
    return 4.0 * confocal_cube_bins(c, max_path) * c.sensor_grid.size();
}

ConfocalCube confocal_cube(const Capture& c, const std::string& method, double max_path,
                          const std::vector<float>* floor) {
    require_confocal(c, method);
    RegularAxes a = regular_axes(c, method);
    ConfocalCube q;
    q.frame = a.frame;
    q.nx = c.sensor_grid.nx();
    q.ny = c.sensor_grid.ny();
    q.x0 = a.x0;
    q.y0 = a.y0;
    q.dx = a.dx;
    q.dy = a.dy;
    q.dt = c.delta_t;
    q.nt = confocal_cube_bins(c, max_path);
    if (q.nt == 0) throw InputError(method, "the capture's time window ends before light returns to the wall");
    q.data.assign(q.nx * q.ny * q.nt, 0.0f);
    const std::size_t S = c.spatial_size(), nt_in = c.nt();
    tbb::parallel_for(std::size_t(0), q.nx, [&](std::size_t ix) {
        for (std::size_t iy = 0; iy < q.ny; ++iy) {
            std::size_t p = ix * q.ny + iy;
            float* out = q.column(ix, a.flip_y ? q.ny - 1 - iy : iy);
            // Output bin k = source bin k - s, s = offset in bins; overlap of piecewise-constant bins.
            double s = path_offset(c, p) / c.delta_t;
            double sf = std::floor(s), frac = s - sf;
            const double b = floor && !floor->empty() ? (*floor)[p] : 0.0;
            long shift = static_cast<long>(sf);
            for (std::size_t k = 0; k < q.nt; ++k) {
                // source coordinate of the output bin start: k - s = (k - shift - 1) + (1 - frac)
                long j = static_cast<long>(k) - shift;  // source bin aligned with output bin when frac == 0
                double v = 0;
                if (frac < 1e-9) {
                    if (j >= 0 && j < static_cast<long>(nt_in)) v = c.H[j * S + p] - b;
                } else {
                    // output [k, k+1) covers source [j - frac, j + 1 - frac): part of bin j-1 and bin j
                    if (j - 1 >= 0 && j - 1 < static_cast<long>(nt_in)) v += frac * (c.H[(j - 1) * S + p] - b);
                    if (j >= 0 && j < static_cast<long>(nt_in)) v += (1 - frac) * (c.H[j * S + p] - b);
                }
                out[k] = static_cast<float>(v);
            }
        }
    });
    return q;
}

double max_confocal_path(const Capture& c, const Grid3& g) {
    double lo_x = 1e300, hi_x = -1e300, lo_y = 1e300, hi_y = -1e300;
    for (auto& p : c.sensor_grid.xyz) {
        Vec3 l = g.frame.to_local(p);
        lo_x = std::min(lo_x, l.x); hi_x = std::max(hi_x, l.x);
        lo_y = std::min(lo_y, l.y); hi_y = std::max(hi_y, l.y);
    }
    double dx = std::max(std::abs(g.x.back() - lo_x), std::abs(hi_x - g.x.front()));
    double dy = std::max(std::abs(g.y.back() - lo_y), std::abs(hi_y - g.y.front()));
    double z = g.z.back();
    return 2.0 * std::sqrt(z * z + dx * dx + dy * dy);
}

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
    struct W { long i; float a; };  // i < 0: outside
    auto weights = [](const std::vector<double>& ax, double a0, double d, std::size_t n) {
        std::vector<W> w(ax.size());
        for (std::size_t k = 0; k < ax.size(); ++k) {
            double f = (ax[k] - a0) / d;
            if (n == 1) { w[k] = {std::abs(f) < 0.5 ? 0L : -1L, 0.0f}; continue; }
            if (f < -1e-6 || f > n - 1 + 1e-6) { w[k] = {-1, 0}; continue; }
            f = std::clamp(f, 0.0, double(n - 1));
            long i = std::min(static_cast<long>(std::floor(f)), static_cast<long>(n) - 2);
            w[k] = {i, static_cast<float>(f - i)};
        }
        return w;
    };
    auto wx = weights(g.x, nv.x0, nv.dx, nv.nx), wy = weights(g.y, nv.y0, nv.dy, nv.ny),
         wz = weights(g.z, nv.z0, nv.dz, nv.nz);
    const std::size_t NY = nv.ny, NZ = nv.nz;
    auto at = [&](long i, long j, long k) { return nv.data[(std::size_t(i) * NY + std::size_t(j)) * NZ + std::size_t(k)]; };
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

void check_method_memory(double bytes, const Params& p, const std::string& what) {
    const std::string where = "--method " + p.method;
    if (p.max_memory_bytes > 0 && bytes > p.max_memory_bytes)
        throw InputError(where, what + " needs " + format_bytes(bytes) + ", more than the limit of " +
                                    format_bytes(p.max_memory_bytes));
    check_fits_in_memory(bytes, where, what);
}

}  // namespace nlos::recon

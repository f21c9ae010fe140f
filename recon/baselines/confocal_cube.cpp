#include "recon/baselines/confocal_cube.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "recon/scan_pairs.h"

namespace nlos::recon {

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
                                             std::to_string(j) +
                                             ") is off the grid (fbp and rsd reconstruct any geometry)");
        }
    a.x0 = p0.x;
    a.y0 = a.flip_y ? p0.y + ay.y * (ny - 1.0) : p0.y;
    return a;
}

void require_confocal(const Capture& c, const std::string& method) {
    if (is_fourier(c.h_format))
        throw InputError(method, "needs time-domain data; this capture is Fourier-domain (" +
                                     std::string(to_string(c.h_format)) + ")");
    if (!c.is_confocal())
        throw InputError(method, "needs confocal data on a T_Sx_Sy grid; this capture is " + scan_type_name(c) + " (" +
                                     to_string(c.h_format) +
                                     "); pass --midpoint to approximate confocal data "
                                     "at the laser-sensor midpoints");
    if (c.h_format != HFormat::T_Sx_Sy)
        throw InputError(method, "needs confocal data on a T_Sx_Sy grid; this capture is confocal on a point list (" +
                                     std::string(to_string(c.h_format)) +
                                     "): fbp and rsd reconstruct it (direct integration, phasor-field "
                                     "backprojection)");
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
                           const std::vector<float>* floor, std::size_t floor_from) {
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
            const long from = static_cast<long>(floor_from);
            long shift = static_cast<long>(sf);
            for (std::size_t k = 0; k < q.nt; ++k) {
                // source coordinate of the output bin start: k - s = (k - shift - 1) + (1 - frac)
                long j = static_cast<long>(k) - shift;  // source bin aligned with output bin when frac == 0
                double v = 0;
                if (frac < 1e-9) {
                    if (j >= 0 && j < static_cast<long>(nt_in)) v = c.H[j * S + p] - (j >= from ? b : 0.0);
                } else {
                    // output [k, k+1) covers source [j - frac, j + 1 - frac): part of bin j-1 and bin j
                    if (j - 1 >= 0 && j - 1 < static_cast<long>(nt_in))
                        v += frac * (c.H[(j - 1) * S + p] - (j - 1 >= from ? b : 0.0));
                    if (j >= 0 && j < static_cast<long>(nt_in))
                        v += (1 - frac) * (c.H[j * S + p] - (j >= from ? b : 0.0));
                }
                out[k] = static_cast<float>(v);
            }
        }
    });
    return q;
}

double max_confocal_path(const Capture& c, const Grid3& g) {
    const WallExtent e = sensor_extent(c, g.frame);
    double dx = std::max(std::abs(g.x.back() - e.lo_x), std::abs(e.hi_x - g.x.front()));
    double dy = std::max(std::abs(g.y.back() - e.lo_y), std::abs(e.hi_y - g.y.front()));
    double z = g.z.back();
    return 2.0 * std::sqrt(z * z + dx * dx + dy * dy);
}

}  // namespace nlos::recon

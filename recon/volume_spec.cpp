#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "recon/method.h"
#include "recon/scan_pairs.h"

namespace nlos::recon {

namespace {

// Mean nearest-neighbour distance of a list's distinct points (O(N^2) over at most 2000 of them);
// 0 when fewer than two points are distinct.
double list_spacing(const std::vector<Vec3>& xyz) {
    double sum = 0;
    std::size_t used = 0;
    const std::size_t n = std::min<std::size_t>(xyz.size(), 2000);
    for (std::size_t i = 0; i < n; ++i) {
        double best = 1e300;
        for (std::size_t j = 0; j < xyz.size(); ++j) {
            const double d = length(xyz[i] - xyz[j]);
            if (d > 1e-9) best = std::min(best, d);  // repeated points are one point
        }
        if (best < 1e300) {
            sum += best;
            ++used;
        }
    }
    return used ? sum / used : 0.0;
}

double grid_spacing(const WallGrid& g) {
    if (g.format == GridFormat::X_Y_3 && g.nx() > 1 && g.ny() > 1) {
        double dx = length(g.xyz[(g.nx() - 1) * g.ny()] - g.xyz[0]) / (g.nx() - 1.0);
        double dy = length(g.xyz[g.ny() - 1] - g.xyz[0]) / (g.ny() - 1.0);
        return 0.5 * (dx + dy);
    }
    return list_spacing(g.xyz);
}

bool all_one_point(const WallGrid& g) {
    for (const Vec3& p : g.xyz)
        if (length(p - g.xyz[0]) > 1e-9) return false;
    return true;
}

}  // namespace

WallGrid scan_points(const Capture& c) {
    const bool one_sensor = all_one_point(c.sensor_grid);
    if (one_sensor && !all_one_point(c.laser_grid)) return c.laser_grid;
    if (c.scan_kind() != ScanKind::PairedNonConfocal) return c.sensor_grid;
    std::vector<Vec3> xyz = c.sensor_grid.xyz, n = c.sensor_grid.normals;
    xyz.insert(xyz.end(), c.laser_grid.xyz.begin(), c.laser_grid.xyz.end());
    n.insert(n.end(), c.laser_grid.normals.begin(), c.laser_grid.normals.end());
    return WallGrid::list(std::move(xyz), std::move(n));
}

double wall_spacing(const Capture& c) {
    const double s = grid_spacing(c.sensor_grid);
    return s > 0 ? s : grid_spacing(c.laser_grid);
}

WallExtent sensor_extent(const Capture& c, const WallFrame& frame) {
    WallExtent e;
    for (auto& p : c.sensor_grid.xyz) {
        Vec3 l = frame.to_local(p);
        e.lo_x = std::min(e.lo_x, l.x);
        e.hi_x = std::max(e.hi_x, l.x);
        e.lo_y = std::min(e.lo_y, l.y);
        e.hi_y = std::max(e.hi_y, l.y);
    }
    return e;
}

Grid3 resolve_volume(const Capture& c, const VolumeSpec& s, std::size_t max_voxels) {
    Grid3 g;
    const WallGrid pts = scan_points(c);
    g.frame = wall_frame_of(pts);
    WallExtent e;
    for (auto& p : pts.xyz) {
        Vec3 l = g.frame.to_local(p);
        e.lo_x = std::min(e.lo_x, l.x);
        e.hi_x = std::max(e.hi_x, l.x);
        e.lo_y = std::min(e.lo_y, l.y);
        e.hi_y = std::max(e.hi_y, l.y);
    }
    double x0 = std::isnan(s.x_min) ? e.lo_x : s.x_min, x1 = std::isnan(s.x_max) ? e.hi_x : s.x_max;
    double y0 = std::isnan(s.y_min) ? e.lo_y : s.y_min, y1 = std::isnan(s.y_max) ? e.hi_y : s.y_max;
    // An axis the scan does not span (one point, or points on a line) and the user left alone has
    // one sample: the scan cannot resolve anything along it.
    const double span_tol = 1e-9;
    std::size_t nx_auto = s.nx, ny_auto = s.ny;
    if (!s.nx && std::isnan(s.x_min) && std::isnan(s.x_max) && !(x1 - x0 > span_tol)) nx_auto = 1;
    if (!s.ny && std::isnan(s.y_min) && std::isnan(s.y_max) && !(y1 - y0 > span_tol)) ny_auto = 1;
    const bool need_voxel = nx_auto == 0 || ny_auto == 0;
    double h = wall_spacing(c);
    double vox = std::isnan(s.voxel) ? h : s.voxel;
    if (need_voxel && !(vox > 0))
        throw InputError("--voxel", std::isnan(s.voxel) ? "the scan has no spacing (all its points coincide): give "
                                                          "--voxel, or --nx and --ny"
                                                        : "voxel size must be positive");
    // Depth from the time window: path t covers depth t/2 (confocal round trip) or roughly
    // t/2 for non-confocal data with the wall legs removed (the hidden point is at most t/2 away
    // from the nearer wall point).
    double t0 = c.t_start, t1 = c.t_start + c.delta_t * c.nt();
    // The shortest device legs removed, so the window is in wall-to-wall path length.
    t0 -= shortest_device_legs(c);
    t1 -= shortest_device_legs(c);
    double vz = std::isnan(s.voxel_z) ? 0.5 * c.delta_t : s.voxel_z;
    if (!(vz > 0)) throw InputError("--voxel-z", "depth voxel size must be positive");
    double z0 = std::isnan(s.z_min) ? std::max(0.5 * t0, vz) : s.z_min;
    double z1 = std::isnan(s.z_max) ? 0.5 * t1 : s.z_max;
    if (!(x1 > x0) && nx_auto != 1) throw InputError("--x", "empty or inverted x range");
    if (!(y1 > y0) && ny_auto != 1) throw InputError("--y", "empty or inverted y range");
    if (!(z1 > z0))
        throw InputError("--z",
                         "empty or inverted depth range [" + std::to_string(z0) + ", " + std::to_string(z1) + "]");
    if (z0 <= 0) throw InputError("--z", "the volume must lie in front of the wall (z > 0)");
    auto count = [](double a, double b, double d) { return static_cast<std::size_t>(std::llround((b - a) / d)) + 1; };
    std::size_t nx = nx_auto ? nx_auto : count(x0, x1, vox);
    std::size_t ny = ny_auto ? ny_auto : count(y0, y1, vox);
    std::size_t nz = s.nz ? s.nz : count(z0, z1, vz);
    double total = static_cast<double>(nx) * ny * nz;
    if (nx == 0 || ny == 0 || nz == 0) throw InputError("--volume", "empty voxel grid");
    if (total > static_cast<double>(max_voxels))
        throw InputError("--volume", "absurd voxel grid " + std::to_string(nx) + " x " + std::to_string(ny) + " x " +
                                         std::to_string(nz) + " (more than " + std::to_string(max_voxels) + " voxels)");
    g.x = linspace(x0, x1, nx);
    g.y = linspace(y0, y1, ny);
    g.z = linspace(z0, z1, nz);
    return g;
}

Volume make_volume(const Grid3& g, const Params& p) {
    Volume v;
    v.x = g.x;
    v.y = g.y;
    v.z = g.z;
    v.info["method"] = p.method;
    v.info["input"] = p.input_path;
    v.info["wall_frame"] = {{"center", {g.frame.center.x, g.frame.center.y, g.frame.center.z}},
                            {"u", {g.frame.u.x, g.frame.u.y, g.frame.u.z}},
                            {"v", {g.frame.v.x, g.frame.v.y, g.frame.v.z}},
                            {"n", {g.frame.n.x, g.frame.n.y, g.frame.n.z}}};
    return v;
}

}  // namespace nlos::recon

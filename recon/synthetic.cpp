#include "recon/synthetic.h"

#include <cmath>

#include "core/units.h"
#include "recon/scan_pairs.h"

namespace nlos::recon {

namespace {

void splat(float* h, std::size_t stride, const SynthOptions& o, double t, double a) {
    double u = (t - o.t_start) / o.delta_t;  // bin coordinate: bin k covers [k, k+1)
    if (o.pulse_fwhm > 0) {
        double sigma = o.pulse_fwhm / (2 * std::sqrt(2 * std::log(2.0))) / o.delta_t;
        long lo = static_cast<long>(std::floor(u - 5 * sigma)), hi = static_cast<long>(std::ceil(u + 5 * sigma));
        for (long k = std::max(0L, lo); k <= hi && k < static_cast<long>(o.bins); ++k) {
            // integral of the Gaussian over bin k
            double e0 = (k - u) / (sigma * std::sqrt(2.0)), e1 = (k + 1 - u) / (sigma * std::sqrt(2.0));
            h[k * stride] += static_cast<float>(a * 0.5 * (std::erf(e1) - std::erf(e0)));
        }
        return;
    }
    double c = u - 0.5;  // bin centres at k + 0.5
    long k0 = static_cast<long>(std::floor(c));
    double f = c - k0;
    if (k0 >= 0 && k0 < static_cast<long>(o.bins)) h[k0 * stride] += static_cast<float>(a * (1 - f));
    if (k0 + 1 >= 0 && k0 + 1 < static_cast<long>(o.bins)) h[(k0 + 1) * stride] += static_cast<float>(a * f);
}

double contribution(const Vec3& y, double w, const Vec3& xl, const Vec3& xs, const Vec3& nl, const Vec3& ns,
                    const SynthOptions& o, double& t) {
    Vec3 dl = y - xl, ds = y - xs;
    double rl = length(dl), rs = length(ds);
    t = rl + rs;
    double a = w;
    if (o.falloff) a /= (rl * rl * rs * rs);
    if (o.cosines) a *= std::max(0.0, dot(dl, nl) / rl) * std::max(0.0, dot(ds, ns) / rs);
    return a;
}

// H (allocated here) of a capture whose format, shape and grids are set: every point's contribution
// to every scan pair, in pair order. Also sets the time axis and scene_info.
void synthesize(Capture& c, const std::vector<PointTarget>& pts, const SynthOptions& o) {
    c.delta_t = o.delta_t;
    c.t_start = o.t_start;
    const std::size_t s = c.spatial_size();
    c.H.assign(o.bins * s, 0.0f);
    for (std::size_t p = 0; p < s; ++p) {
        const PairIndex q = pair_of(c, p);
        const Vec3 &xl = c.laser_grid.xyz[q.laser], &xs = c.sensor_grid.xyz[q.sensor];
        const Vec3 nl = c.laser_grid.normals.empty() ? Vec3(0, 0, 1) : c.laser_grid.normals[q.laser];
        const Vec3 ns = c.sensor_grid.normals.empty() ? Vec3(0, 0, 1) : c.sensor_grid.normals[q.sensor];
        for (auto& pt : pts) {
            double t;
            double a = contribution(pt.position, pt.weight, xl, xs, nl, ns, o, t);
            splat(&c.H[p], s, o, t, a);
        }
    }
    c.scene_info = {{"original_format", "SYNTHETIC"}};
}

}  // namespace

Capture synth_confocal(const std::vector<PointTarget>& pts, std::size_t nx, std::size_t ny, double size,
                       const SynthOptions& o) {
    Capture c;
    c.h_format = HFormat::T_Sx_Sy;
    c.shape = {o.bins, nx, ny};
    c.sensor_grid = WallGrid::regular({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, size, size, nx, ny);
    c.laser_grid = c.sensor_grid;
    synthesize(c, pts, o);
    return c;
}

Capture synth_single_laser(const std::vector<PointTarget>& pts, const Vec3& laser, std::size_t nx, std::size_t ny,
                           double size, const SynthOptions& o) {
    Capture c;
    c.h_format = HFormat::T_Sx_Sy;
    c.shape = {o.bins, nx, ny};
    c.sensor_grid = WallGrid::regular({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, size, size, nx, ny);
    c.laser_grid = WallGrid::list({laser}, {Vec3(0, 0, 1)});
    c.laser_grid.format = GridFormat::N_3;
    synthesize(c, pts, o);
    return c;
}

Capture synth_exhaustive(const std::vector<PointTarget>& pts, std::size_t lx, std::size_t ly, std::size_t nx,
                         std::size_t ny, double size, const SynthOptions& o) {
    Capture c;
    c.h_format = HFormat::T_Lx_Ly_Sx_Sy;
    c.shape = {o.bins, lx, ly, nx, ny};
    c.sensor_grid = WallGrid::regular({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, size, size, nx, ny);
    c.laser_grid = WallGrid::regular({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, size, size, lx, ly);
    synthesize(c, pts, o);
    return c;
}

Capture synth_layout(const std::vector<PointTarget>& pts, const Capture& layout, const SynthOptions& o) {
    Capture c;
    c.h_format = layout.h_format;
    c.sensor_grid = layout.sensor_grid;
    c.laser_grid = layout.laser_grid;
    c.shape = layout.shape;
    if (c.shape.empty()) c.shape = {o.bins, c.sensor_grid.size()};
    c.shape[0] = o.bins;
    synthesize(c, pts, o);
    return c;
}

}  // namespace nlos::recon

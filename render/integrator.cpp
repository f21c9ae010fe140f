#include "render/integrator.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/error.h"
#include "core/progress.h"
#include "core/units.h"
#include "render/bsdf.h"
#include "render/sampling.h"
#include "render/third_bounce.h"

namespace nlos::render {

namespace {

constexpr double kSpawn = 1e-5;         // ray origin offset from a surface, metres
constexpr double kShadowShrink = 1e-4;  // shadow rays stop this fraction short of their target

// Everything a path needs that is fixed for the whole render.
struct Setup {
    const Scene& scene;
    const ScanGeometry& scan;
    const IntegratorOptions& opt;
    std::size_t slots, bins, nfreq, sensors_per_laser;
    bool fourier;
    double rho_w;
    std::vector<double> sensor_leg, sensor_fall;  // per sensor point
    std::vector<double> omega;                    // 2 pi f
    std::uint64_t n_area;                         // samples per point given to area sampling
    double c_area;                                // n_area / N
    bool skip_third;                              // the third bounce is integrated deterministically
};

struct Counters {
    std::uint64_t rays = 0;
};

// One time-domain contribution: entry [slot][sensor][bin] of the laser point's block of H.
struct Deposit {
    std::uint64_t index;
    double w;
};

// Adds one contribution to the accumulator of (slot, sensor).
inline void deposit(const Setup& S, std::vector<Deposit>* list, std::complex<double>* facc, std::size_t slot,
                    std::size_t j, std::size_t bin, double t, double w) {
    if (!S.fourier) {
        list->push_back({(slot * S.sensors_per_laser + j) * S.bins + bin, w});  // capacity is kept across tasks
    } else {
        std::complex<double>* f = facc + (slot * S.sensors_per_laser + j) * S.nfreq;
        for (std::size_t k = 0; k < S.nfreq; ++k) {
            double ph = S.omega[k] * t;
            f[k] += std::complex<double>(w * std::cos(ph), -w * std::sin(ph));
        }
    }
}

// The leg between a device at `device` and the wall point p (normal n): its length when t includes
// the wall legs (else `leg` is left as is) and, with device_falloff, its cos/d^2 (else `fall` is).
inline void device_leg(const IntegratorOptions& opt, const Vec3& device, const Vec3& p, const Vec3& n, double& leg,
                       double& fall) {
    if (!opt.include_wall_legs && !opt.device_falloff) return;
    Vec3 d = device - p;
    double dl = length(d);
    if (opt.include_wall_legs) leg = dl;
    if (opt.device_falloff) fall = std::max(0.0, dot(n, d / dl)) / (dl * dl);
}

// The surface a ray along `w` meets on triangle `prim`: its material and the normal on the side
// the ray arrives from. False at the back of a one-sided surface, which absorbs.
struct Surface {
    const Triangle* tri;
    const Material* mat;
    Vec3 ns;     // the normal facing the arriving ray
    double cos;  // |cos| between the ray and the surface normal
};

inline bool surface_at(const Scene& scene, std::uint32_t prim, const Vec3& w, Surface& s) {
    s.tri = &scene.triangles()[prim];
    s.mat = &scene.materials()[s.tri->material];
    double c = -dot(s.tri->n, w);
    if (c <= 0 && !s.mat->two_sided) return false;
    s.ns = c > 0 ? s.tri->n : -s.tri->n;
    s.cos = std::abs(c);
    return true;
}

// The first hidden vertex y of a path from the laser point xp (wall normal np): the unit
// direction w and distance r from xp to it, and its triangle.
struct FirstVertexSample {
    Vec3 y, w;
    double r = 0;
    std::uint32_t prim = 0;
};

// Samples the first vertex of sample `i`, whose area-sampling index is `ia`: by area (point ia of
// the area sequence, rotated by rot[0..1], then a shadow ray) or by a cosine direction (point
// i - ia of the direction sequence, rotated by rot[2..3], then a ray). False when the sample
// reaches no visible point.
inline bool sample_first_vertex(const Setup& S, const Vec3& xp, const Vec3& np, std::uint64_t i, std::uint64_t ia,
                                bool by_area, const double rot[4], Pcg32& rng, Counters& cnt, FirstVertexSample& v) {
    const Scene& scene = S.scene;
    double u0, u1;
    if (by_area) {
        // The sequence's first coordinate picks the triangle's slot of the alias table (so each
        // triangle gets its share of the samples evenly); where in the slot, and where in the
        // triangle, come from the path's own random numbers. The sequence's points stretched over one
        // slot (x T triangles) fall on a few lines for some T: reused as barycentrics they stopped
        // the error falling as 1/sqrt(N) (noise 7.8 % at 1e6 paths a point on a 13k-triangle mesh
        // where these give 4.1 %; benchmarks/README.md, "Monte Carlo at many paths").
        r2_point(ia, rot[0], rot[1], u0, u1);
        const double T = static_cast<double>(scene.hidden_triangle_count());
        u0 = (std::floor(u0 * T) + rng.uniform()) / T;
        u1 = rng.uniform();
        v.y = scene.sample_hidden(u0, u1, v.prim);
        Vec3 d = v.y - xp;
        v.r = length(d);
        if (!(v.r > 0)) return false;
        v.w = d / v.r;
        if (dot(np, v.w) <= 0) return false;
        ++cnt.rays;
        return !scene.occluded(xp + np * kSpawn, v.w, 0.0, v.r * (1 - kShadowShrink));
    }
    r2_point(i - ia, rot[2], rot[3], u0, u1);
    v.w = cosine_direction(np, u0, u1);
    Hit h;
    ++cnt.rays;
    if (!scene.intersect(xp + np * kSpawn, v.w, 0.0, 1e30, h)) return false;
    v.y = h.p;
    v.prim = h.prim;
    v.r = length(v.y - xp);
    return v.r > 0;
}

// Connects the vertex y (surface s, arriving direction wi, throughput beta, path length so far)
// to every sensor point of laser point `l`, depositing the unoccluded contributions in `slot`.
inline void connect_sensors(const Setup& S, std::size_t l, const Vec3& y, const Surface& s, const Vec3& wi, double beta,
                            double path, std::size_t slot, std::vector<Deposit>* acc, std::complex<double>* facc,
                            Counters& cnt) {
    const IntegratorOptions& opt = S.opt;
    const std::size_t j0 = S.scan.type == ScanType::Confocal ? l : 0;
    const auto& sxyz = S.scan.sensor_grid.xyz;
    const auto& snrm = S.scan.sensor_grid.normals;
    double base = beta * S.rho_w * kInvPi;
    for (std::size_t jj = 0; jj < S.sensors_per_laser; ++jj) {
        std::size_t js = j0 + jj;
        Vec3 v = sxyz[js] - y;
        double r2 = length_sq(v);
        double rs = std::sqrt(r2);
        Vec3 wo = v / rs;
        double co = dot(s.ns, wo);
        if (co <= 0) continue;
        double cc = -dot(snrm[js], wo);
        if (cc <= 0) continue;
        double t = path + rs + S.sensor_leg[js];
        std::size_t bin = 0;
        if (!S.fourier) {
            double b = std::floor((t - opt.t_start) / opt.delta_t);
            if (!(b >= 0 && b < static_cast<double>(S.bins))) continue;
            bin = static_cast<std::size_t>(b);
        }
        double f = bsdf_eval(*s.mat, s.ns, wi, wo);
        double contrib = base * f * co * cc / r2 * S.sensor_fall[js];
        if (!(contrib > 0)) continue;
        ++cnt.rays;
        if (S.scene.occluded(y + s.ns * kSpawn, wo, 0.0, rs * (1 - kShadowShrink))) continue;
        deposit(S, acc, facc, slot, jj, bin, t, contrib);
    }
}

// One path from laser point `l`, sample index `i`; adds to the block accumulators.
void trace_path(const Setup& S, std::size_t l, std::uint64_t i, double rot[4], std::vector<Deposit>* acc,
                std::complex<double>* facc, Counters& cnt) {
    const Scene& scene = S.scene;
    const IntegratorOptions& opt = S.opt;
    const Vec3 xp = S.scan.laser_grid.xyz[l];
    const Vec3 np = S.scan.laser_grid.normals[l];
    const std::uint64_t N = opt.samples_per_point;
    Pcg32 rng(hash_seed_point(opt.seed, l), i);

    // Technique of this sample: a fixed share n_area of the N samples uses area sampling.
    std::uint64_t ia = static_cast<std::uint64_t>((static_cast<unsigned __int128>(i) * S.n_area) / N);
    std::uint64_t ib = static_cast<std::uint64_t>((static_cast<unsigned __int128>(i + 1) * S.n_area) / N);
    bool by_area = ib > ia;

    double laser_leg = 0, laser_fall = 1;
    device_leg(opt, opt.laser_position, xp, np, laser_leg, laser_fall);

    FirstVertexSample v;
    if (!sample_first_vertex(S, xp, np, i, ia, by_area, rot, rng, cnt, v)) return;
    Surface s;
    if (!surface_at(scene, v.prim, v.w, s)) return;
    double cos_p = dot(np, v.w);
    double cos_y = s.cos;
    if (!(cos_p > 0) || !(cos_y > 0)) return;
    // Both techniques' densities of y per unit area, combined by the balance heuristic.
    double inv_r2 = 1.0 / (v.r * v.r);
    double pdf_area = s.tri->wall ? 0.0 : 1.0 / scene.hidden_area();
    double pdf_dir = cos_p * kInvPi * cos_y * inv_r2;
    double p_mix = S.c_area * pdf_area + (1 - S.c_area) * pdf_dir;
    if (!(p_mix > 0)) return;
    double beta = S.rho_w * kInvPi * cos_p * cos_y * inv_r2 / p_mix * laser_fall;
    double path = laser_leg + v.r;
    Vec3 y = v.y, wi = -v.w;

    const int max_k = opt.max_bounces - 2;  // vertices y_1..y_K: the connection from y_k is order k + 2
    for (int k = 1; k <= max_k; ++k) {
        std::size_t slot = opt.per_bounce ? static_cast<std::size_t>(k - 1) : 0;
        if (k > 1 || !S.skip_third) connect_sensors(S, l, y, s, wi, beta, path, slot, acc, facc, cnt);
        if (k == max_k) break;
        // Continue by sampling the BSDF.
        double u0 = rng.uniform(), u1 = rng.uniform(), u2 = rng.uniform();
        Vec3 wo;
        double wgt = bsdf_sample(*s.mat, s.ns, wi, u0, u1, u2, wo);
        if (!(wgt > 0)) return;
        beta *= wgt;
        if (k + 3 > opt.exact_bounces) {
            double q = std::clamp(wgt, 0.05, 0.95);
            if (rng.uniform() >= q) return;
            beta /= q;
        }
        Hit h;
        ++cnt.rays;
        if (!scene.intersect(y + s.ns * kSpawn, wo, 0.0, 1e30, h)) return;
        if (!surface_at(scene, h.prim, wo, s)) return;
        path += length(h.p - y);
        y = h.p;
        wi = -wo;
    }
}

}  // namespace

IntegratorResult integrate(const Scene& scene, const ScanGeometry& scan, const IntegratorOptions& opt) {
    Timer timer;
    if (opt.samples_per_point == 0) throw InputError("render.samples_per_point", "must be positive");
    if (opt.max_bounces < 3) throw InputError("render.max_bounces", "must be at least 3");
    Setup S{scene, scan, opt, 0, 0, 0, 0, false, scene.wall().albedo, {}, {}, {}, 0, 0, false};
    S.skip_third = opt.estimator != Estimator::MonteCarlo;
    S.fourier = !opt.frequencies.empty();
    S.slots = opt.per_bounce ? static_cast<std::size_t>(opt.max_bounces - 2) : 1;
    S.bins = S.fourier ? 0 : opt.bins;
    S.nfreq = opt.frequencies.size();
    S.sensors_per_laser = scan.sensors_per_laser();
    for (double f : opt.frequencies) S.omega.push_back(2 * kPi * f);
    const std::size_t ns_all = scan.sensor_grid.size();
    S.sensor_leg.assign(ns_all, 0.0);
    S.sensor_fall.assign(ns_all, 1.0);
    for (std::size_t j = 0; j < ns_all; ++j)
        device_leg(opt, opt.sensor_position, scan.sensor_grid.xyz[j], scan.sensor_grid.normals[j], S.sensor_leg[j],
                   S.sensor_fall[j]);
    const std::uint64_t N = opt.samples_per_point;
    if (scene.hidden_area() <= 0 || opt.first_vertex == FirstVertex::Direction)
        S.n_area = 0;
    else if (opt.first_vertex == FirstVertex::Area)
        S.n_area = N;
    else
        S.n_area = std::min<std::uint64_t>(N, static_cast<std::uint64_t>(std::llround(opt.area_fraction * N)));
    S.c_area = static_cast<double>(S.n_area) / static_cast<double>(N);

    IntegratorResult res;
    res.slots = S.slots;
    const std::size_t all_lasers = scan.laser_grid.size();
    const std::size_t l_end = opt.laser_end == 0 ? all_lasers : opt.laser_end;
    if (opt.laser_begin > l_end || l_end > all_lasers) throw Error("integrate: laser range out of bounds");
    const std::size_t l_begin = opt.laser_begin;
    res.laser_begin = l_begin;
    res.lasers = l_end - l_begin;
    res.sensors_per_laser = S.sensors_per_laser;
    res.bins = S.fourier ? S.nfreq : S.bins;
    const std::size_t per_point = S.slots * S.sensors_per_laser * res.bins;
    if (S.fourier)
        res.F.assign(res.lasers * per_point, {0.0, 0.0});
    else
        res.H.assign(res.lasers * per_point, 0.0);

    if (opt.estimator != Estimator::MonteCarlo) {
        ThirdBounceStats tb = integrate_third_bounce(scene, scan, opt, opt.tolerance, res);
        res.deterministic = true;
        res.pieces = tb.pieces;
        res.deterministic_rays = tb.rays;
        res.deterministic_seconds = tb.seconds;
        res.rays = tb.rays;
        // The paths are needed only for orders 4 and up.
        if (opt.estimator == Estimator::Deterministic || opt.max_bounces == 3) {
            res.seconds = timer.seconds();
            return res;
        }
    }

    // Samples per block: fixed by the scan alone (never by the thread count). Paths that serve many
    // sensors get smaller blocks so that a single laser point still spreads over many tasks.
    std::size_t block = opt.block_size;
    if (S.sensors_per_laser > 16) block = std::max<std::size_t>(16, block * 16 / S.sensors_per_laser);
    const std::size_t B = (N + block - 1) / block;  // blocks per laser point
    const std::size_t tasks = res.lasers * B;
    // Tasks run in chunks whose accumulators fit a fixed budget; the chunking does not change the
    // summation order, so it does not change the output either. Time-domain tasks record their
    // contributions as (entry, value) lists, replayed into H in task order and, within a task, in
    // sample order (cheap when a path serves many sensors: no dense per-task histograms); Fourier
    // tasks accumulate densely per frequency.
    const double budget = 64.0 * 1024 * 1024;
    double task_bytes = S.fourier ? double(per_point) * sizeof(std::complex<double>)
                                  : double(block) * double(S.sensors_per_laser) * double(S.slots) * sizeof(Deposit);
    std::size_t chunk = static_cast<std::size_t>(std::max(8.0, budget / task_bytes));
    chunk = std::min<std::size_t>({chunk, tasks, 4096});
    std::vector<std::vector<Deposit>> lists(S.fourier ? 0 : chunk);
    std::vector<std::complex<double>> facc(S.fourier ? chunk * per_point : 0);
    std::atomic<std::uint64_t> rays{0};
    Progress progress("render", tasks, opt.quiet);

    for (std::size_t c0 = 0; c0 < tasks; c0 += chunk) {
        std::size_t c1 = std::min(tasks, c0 + chunk);
        tbb::parallel_for(tbb::blocked_range<std::size_t>(c0, c1, 1), [&](const tbb::blocked_range<std::size_t>& rg) {
            for (std::size_t task = rg.begin(); task != rg.end(); ++task) {
                std::size_t l = l_begin + task / B, b = task % B;
                std::vector<Deposit>* a = S.fourier ? nullptr : &lists[task - c0];
                std::complex<double>* fa = S.fourier ? facc.data() + (task - c0) * per_point : nullptr;
                if (a) a->clear();
                if (fa) std::fill(fa, fa + per_point, std::complex<double>(0, 0));
                // QMC rotations for this laser point (area, direction), from the seed.
                Pcg32 rr(hash_seed_point(opt.seed, l), 0xFFFFFFFFFFFFFFFFULL);
                double rot[4] = {rr.uniform(), rr.uniform(), rr.uniform(), rr.uniform()};
                Counters cnt;
                std::uint64_t i0 = static_cast<std::uint64_t>(b) * block;
                std::uint64_t i1 = std::min<std::uint64_t>(N, i0 + block);
                for (std::uint64_t i = i0; i < i1; ++i) trace_path(S, l, i, rot, a, fa, cnt);
                rays += cnt.rays;
                progress.advance();
            }
        });
        // Fixed reduction order: tasks (point-major, block-minor) in index order.
        const double inv_n = 1.0 / static_cast<double>(N);
        for (std::size_t task = c0; task < c1; ++task) {
            std::size_t l = task / B;  // local to the range
            if (!S.fourier) {
                double* out = res.H.data() + l * per_point;
                for (const Deposit& d : lists[task - c0]) out[d.index] += d.w * inv_n;
            } else {
                const std::complex<double>* a = facc.data() + (task - c0) * per_point;
                std::complex<double>* out = res.F.data() + l * per_point;
                for (std::size_t k = 0; k < per_point; ++k) out[k] += a[k] * inv_n;
            }
        }
    }
    progress.finish();
    res.paths = static_cast<std::uint64_t>(res.lasers) * N;
    res.rays += rays.load();
    res.seconds = timer.seconds();
    return res;
}

}  // namespace nlos::render

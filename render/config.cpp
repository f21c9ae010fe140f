#include "render/config.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "core/config.h"
#include "core/error.h"
#include "core/memory.h"
#include "render/wall_surface.h"

namespace nlos::render {

namespace {

Vec3 vec3(ConfigNode& n, const std::string& key, const Vec3& def) {
    auto v = n.get_numbers(key, {def.x, def.y, def.z}, 3);
    return {v[0], v[1], v[2]};
}

std::string resolve(const std::string& p, const std::string& base) {
    if (p.empty()) return p;
    std::filesystem::path fp(p);
    if (fp.is_absolute() || base.empty()) return p;
    return (std::filesystem::path(base) / fp).lexically_normal().string();
}

std::size_t positive_count(ConfigNode& n, const std::string& key, long long def, long long max) {
    long long v = n.get_int(key, def);
    if (v <= 0) throw InputError(n.where(key), "must be a positive integer, got " + std::to_string(v));
    if (v > max)
        throw InputError(n.where(key), "is too large (" + std::to_string(v) + " > " + std::to_string(max) + ")");
    return static_cast<std::size_t>(v);
}

void grid2(ConfigNode& n, const std::string& key, std::size_t& nx, std::size_t& ny, long long def) {
    auto g = n.get_ints(key, {def, def}, 2);
    for (long long x : g)
        if (x <= 0) throw InputError(n.where(key), "grid sizes must be positive, got " + std::to_string(x));
    if (g[0] > 4096 || g[1] > 4096 || g[0] * g[1] > 4096LL * 4096LL)
        throw InputError(n.where(key), "grid is too large (at most 4096 x 4096 points)");
    nx = static_cast<std::size_t>(g[0]);
    ny = static_cast<std::size_t>(g[1]);
}

// One parser per section of the config, each reading and checking its own keys; the top level is
// read by parse_render_config.

void parse_relay_wall(ConfigNode w, WallSpec& wall) {
    wall.center = vec3(w, "center", wall.center);
    wall.normal = vec3(w, "normal", wall.normal);
    wall.up = vec3(w, "up", wall.up);
    auto sz = w.get_numbers("size", {wall.size_u, wall.size_v}, 2);
    wall.size_u = sz[0];
    wall.size_v = sz[1];
    wall.albedo = w.get_number("albedo", wall.albedo);
    if (!(length(wall.normal) > 0)) throw InputError(w.where("normal"), "must be a non-zero vector");
    wall.normal = normalize(wall.normal);
    if (!(length(cross(wall.up, wall.normal)) > 1e-9 * length(wall.up)))
        throw InputError(w.where("up"), "must not be parallel to the normal");
    if (!(sz[0] > 0 && sz[1] > 0)) throw InputError(w.where("size"), "must be positive");
    if (!(wall.albedo >= 0 && wall.albedo <= 1)) throw InputError(w.where("albedo"), "must be in [0, 1]");
}

// scan.laser_points: a non-empty list of at most 4096 finite [x, y, z].
std::vector<Vec3> parse_laser_points(ConfigNode& scan) {
    std::vector<Vec3> points;
    const auto& lp = scan.raw("laser_points");
    if (!lp.is_array() || lp.empty())
        throw InputError(scan.where("laser_points"), "must be a non-empty list of [x, y, z]");
    for (auto& p : lp) {
        if (!p.is_array() || p.size() != 3 || !p[0].is_number() || !p[1].is_number() || !p[2].is_number())
            throw InputError(scan.where("laser_points"), "each point must be [x, y, z]");
        Vec3 v(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
        if (!is_finite(v)) throw InputError(scan.where("laser_points"), "must be finite");
        points.push_back(v);
    }
    if (points.size() > 4096) throw InputError(scan.where("laser_points"), "at most 4096 laser points");
    return points;
}

void parse_scan(ConfigNode scan, RenderConfig& c) {
    std::string type = scan.get_string("type", "confocal");
    if (type == "confocal")
        c.scan_type = ScanType::Confocal;
    else if (type == "single")
        c.scan_type = ScanType::Single;
    else if (type == "exhaustive")
        c.scan_type = ScanType::Exhaustive;
    else
        throw InputError(scan.where("type"), "must be confocal, single or exhaustive, got \"" + type + "\"");
    grid2(scan, "sensor_grid", c.sensor_nx, c.sensor_ny, 32);
    if (c.scan_type == ScanType::Exhaustive)
        grid2(scan, "laser_grid", c.laser_nx, c.laser_ny, 16);
    else if (scan.has("laser_grid"))
        throw InputError(scan.where("laser_grid"), "only an exhaustive scan has a laser grid");
    if (c.scan_type == ScanType::Single) {
        if (scan.has("laser_points")) c.laser_points = parse_laser_points(scan);
    } else if (scan.has("laser_points")) {
        throw InputError(scan.where("laser_points"), "only a single scan takes laser points");
    }
    if (scan.has("size")) {
        auto sz = scan.get_numbers("size", {}, 2);
        if (!(sz[0] > 0 && sz[1] > 0)) throw InputError(scan.where("size"), "must be positive");
        c.scan_size_u = sz[0];
        c.scan_size_v = sz[1];
    }
    if (scan.has("laser_position") || scan.has("sensor_position")) c.devices_given = true;
    c.laser_position = vec3(scan, "laser_position", c.laser_position);
    c.sensor_position = vec3(scan, "sensor_position", c.sensor_position);
}

void parse_time(ConfigNode time, RenderConfig& c) {
    if (time.has("bins")) c.bins = positive_count(time, "bins", 1, 1LL << 24);
    c.bin_width = ps_to_m(time.get_number("bin_width_ps", 32.0));
    if (!(c.bin_width > 0)) throw InputError(time.where("bin_width_ps"), "must be positive");
    if (time.has("start_ps")) {
        c.start_given = true;
        c.t_start = ps_to_m(time.get_number("start_ps", 0));
    }
    c.include_wall_legs = time.get_bool("include_wall_legs", false);
}

void parse_render(ConfigNode r, RenderConfig& c) {
    c.samples_per_point = positive_count(r, "samples_per_point", 1024, 1LL << 40);
    c.max_bounces = static_cast<int>(r.get_int("max_bounces", 3));
    if (c.max_bounces < 3 || c.max_bounces > 64)
        throw InputError(r.where("max_bounces"), "must be between 3 (wall, object, wall) and 64");
    c.exact_bounces = static_cast<int>(r.get_int("exact_bounces", c.max_bounces));
    if (c.exact_bounces < 3 || c.exact_bounces > c.max_bounces)
        throw InputError(r.where("exact_bounces"), "must be between 3 and max_bounces");
    c.per_bounce = r.get_bool("per_bounce", false);
    long long seed = r.get_int("seed", 1);
    if (seed < 0) throw InputError(r.where("seed"), "must be non-negative");
    c.seed = static_cast<std::uint64_t>(seed);
    std::string fv = r.get_string("first_vertex", "mis");
    if (fv == "mis")
        c.first_vertex = FirstVertex::Mis;
    else if (fv == "area")
        c.first_vertex = FirstVertex::Area;
    else if (fv == "direction")
        c.first_vertex = FirstVertex::Direction;
    else
        throw InputError(r.where("first_vertex"), "must be mis, area or direction, got \"" + fv + "\"");
    c.area_fraction = r.get_number("area_fraction", 0.5);
    if (!(c.area_fraction > 0 && c.area_fraction < 1)) throw InputError(r.where("area_fraction"), "must be in (0, 1)");
    c.device_falloff = r.get_bool("device_falloff", false);
    std::string est = r.get_string("estimator", "auto");
    if (est == "auto")
        c.estimator = Estimator::Auto;
    else if (est == "monte-carlo")
        c.estimator = Estimator::MonteCarlo;
    else if (est == "deterministic")
        c.estimator = Estimator::Deterministic;
    else
        throw InputError(r.where("estimator"), "must be auto, monte-carlo or deterministic, got \"" + est + "\"");
    if (c.estimator == Estimator::Deterministic && c.max_bounces > 3)
        throw InputError(r.where("estimator"),
                         "\"deterministic\" integrates the third bounce only: max_bounces must be 3 (\"auto\" adds "
                         "Monte Carlo for the orders above)");
    c.tolerance = r.get_number("tolerance", 1e-2);
    if (!(c.tolerance >= 1e-6 && c.tolerance <= 0.5))
        throw InputError(r.where("tolerance"), "must be in [1e-6, 0.5] (a relative error)");
    c.gt_resolution = positive_count(r, "ground_truth_resolution", 128, 4096);
}

void parse_sensor(ConfigNode s, RenderConfig& c) {
    auto nonneg = [&](const std::string& key) {
        double v = s.get_number(key, 0);
        if (v < 0) throw InputError(s.where(key), "must be non-negative");
        return v;
    };
    c.jitter_fwhm_ps = nonneg("jitter_fwhm_ps");
    c.photons_per_point = nonneg("photons_per_point");
    c.dark_counts_per_bin = nonneg("dark_counts_per_bin");
    c.ambient_per_bin = nonneg("ambient_per_bin");
    c.fourier_frequencies = s.get_numbers("fourier_frequencies", {});
    if (c.fourier_frequencies.size() > 65536) throw InputError(s.where("fourier_frequencies"), "too many frequencies");
    if (!c.fourier_frequencies.empty() &&
        (c.photons_per_point > 0 || c.dark_counts_per_bin > 0 || c.ambient_per_bin > 0 || c.jitter_fwhm_ps > 0))
        throw InputError(s.where("fourier_frequencies"),
                         "the Fourier-domain output takes no photon-count or jitter model");
    if ((c.dark_counts_per_bin > 0 || c.ambient_per_bin > 0) && c.photons_per_point <= 0)
        throw InputError(s.where("photons_per_point"), "dark counts and ambient light need a photon budget");

    // A real capture's floor (render/sensor.h) and the bins its preparer zeroed.
    long long zero = s.get_int("zero_leading_bins", 0);
    if (zero < 0) throw InputError(s.where("zero_leading_bins"), "must be a non-negative integer");
    if (zero > (1LL << 24)) throw InputError(s.where("zero_leading_bins"), "is too large (more than 2^24 bins)");
    c.zero_leading_bins = static_cast<std::size_t>(zero);
    c.floor_variation = nonneg("floor_variation");
    if (!(c.floor_variation < 2))
        throw InputError(s.where("floor_variation"), "must be below 2 (floors 1 -+ v/2 of the mean stay positive)");
    c.floor_drift = nonneg("floor_drift");
    if (!(c.floor_drift < 1)) throw InputError(s.where("floor_drift"), "must be below 1 (a relative wander)");
    if (s.has("slow_tail")) {
        if (!s.raw("slow_tail").is_object())
            throw InputError(s.where("slow_tail"), "must be an object {fraction, start_ps, decay_ps}");
        ConfigNode t = s.child("slow_tail");
        c.tail_fraction = t.require_number("fraction");
        c.tail_start_ps = t.require_number("start_ps");
        c.tail_decay_ps = t.require_number("decay_ps");
        if (!(c.tail_fraction >= 0)) throw InputError(t.where("fraction"), "must be non-negative");
        if (!std::isfinite(c.tail_start_ps)) throw InputError(t.where("start_ps"), "must be finite");
        if (!(c.tail_decay_ps > 0)) throw InputError(t.where("decay_ps"), "must be positive");
    }
    long long hot = s.get_int("hot_points", 0);
    if (hot < 0) throw InputError(s.where("hot_points"), "must be a non-negative integer");
    if (static_cast<double>(hot) > static_cast<double>(h_columns(c)))
        throw InputError(s.where("hot_points"), "more hot points (" + std::to_string(hot) + ") than scan points (" +
                                                    std::to_string(h_columns(c)) + ")");
    c.hot_points = static_cast<std::size_t>(hot);
    const struct {
        const char* key;
        bool set;
    } shaped[] = {{"floor_variation", c.floor_variation > 0},
                  {"floor_drift", c.floor_drift > 0},
                  {"slow_tail", c.tail_fraction > 0},
                  {"hot_points", c.hot_points > 0}};
    for (const auto& k : shaped) {
        if (!k.set) continue;
        if (!c.fourier_frequencies.empty())
            throw InputError(s.where(k.key), "the Fourier-domain output takes no photon-count model");
        if (!(c.dark_counts_per_bin + c.ambient_per_bin > 0))
            throw InputError(s.where(k.key), "shapes the floor: needs dark_counts_per_bin or ambient_per_bin");
    }
    if (c.zero_leading_bins > 0 && !c.fourier_frequencies.empty())
        throw InputError(s.where("zero_leading_bins"), "the Fourier-domain output has no time bins to zero");
}

// The zeroed bins must leave some of the window (checked once the window is known).
void check_zeroed_bins(const RenderConfig& c) {
    if (c.zero_leading_bins > 0 && c.zero_leading_bins >= c.bins)
        throw InputError(c.file + ": sensor.zero_leading_bins",
                         "zeroes the whole window (" + std::to_string(c.zero_leading_bins) + " of " +
                             std::to_string(c.bins) + " bins): must be fewer than time.bins");
}

}  // namespace

const char* estimator_name(Estimator e) {
    return e == Estimator::Auto ? "auto" : e == Estimator::MonteCarlo ? "monte-carlo" : "deterministic";
}

RenderConfig parse_render_config(const nlohmann::json& j, const std::string& file, const std::string& base_dir) {
    RenderConfig c;
    c.file = file;
    c.json = j;
    ConfigNode root = ConfigNode::from_json(j, file);
    if (!j.is_object()) throw InputError(file, "config must be a JSON object");
    c.scene_path = resolve(root.require_string("scene"), base_dir);
    if (root.has("relay_wall")) {
        c.wall_given = true;
        parse_relay_wall(root.child("relay_wall"), c.wall);
    }
    parse_scan(root.child("scan"), c);
    parse_time(root.child("time"), c);
    parse_render(root.child("render"), c);
    parse_sensor(root.child("sensor"), c);
    c.output = resolve(root.get_string("output", ""), base_dir);
    root.check_unused();
    if (c.bins > 0) {
        check_h_size(c);
        check_zeroed_bins(c);
    }
    return c;
}

std::size_t h_columns(const RenderConfig& c) {
    std::size_t sensors = c.sensor_nx * c.sensor_ny;
    std::size_t lasers = c.scan_type == ScanType::Confocal     ? 1
                         : c.scan_type == ScanType::Exhaustive ? c.laser_nx * c.laser_ny
                                                               : std::max<std::size_t>(1, c.laser_points.size());
    return sensors * lasers;
}

void check_h_size(const RenderConfig& c) {
    double sensors = double(c.sensor_nx) * double(c.sensor_ny);
    double lasers = c.scan_type == ScanType::Confocal     ? 1.0
                    : c.scan_type == ScanType::Exhaustive ? double(c.laser_nx) * double(c.laser_ny)
                                                          : double(std::max<std::size_t>(1, c.laser_points.size()));
    double entries = sensors * lasers * double(c.fourier_frequencies.empty() ? c.bins : c.fourier_frequencies.size());
    const char* field = c.fourier_frequencies.empty() ? "time.bins" : "sensor.fourier_frequencies";
    if (entries > double(1ULL << 34))
        throw InputError(c.file + ": " + field, "H would have more than 2^34 entries (bins x scan points)");
    double slots = c.per_bounce ? double(c.max_bounces - 2) + 1 : 1.0;
    // float output per slot plus the double accumulators of the integrator.
    double bytes_per = c.fourier_frequencies.empty() ? 4.0 + 8.0 : 8.0 + 16.0;
    check_fits_in_memory(entries * slots * bytes_per, c.file + ": " + field, "H (bins x scan points)");
}

RenderConfig load_render_config(const std::string& path) {
    ConfigNode n = ConfigNode::load(path);  // InputError for missing / malformed files
    std::string base = std::filesystem::path(path).parent_path().string();
    return parse_render_config(n.json(), path, base);
}

namespace {

std::string point_text(const Vec3& p) {
    char b[128];
    std::snprintf(b, sizeof b, "(%.6g, %.6g, %.6g)", p.x, p.y, p.z);
    return b;
}

// Puts the grid's points on the wall mesh: projected along the normal onto it, with its normals.
void place_grid(const WallSurface& surf, WallGrid& g, const RenderConfig& c, const Scene& scene,
                const std::string& key) {
    for (std::size_t i = 0; i < g.size(); ++i) {
        WallPoint w;
        if (!surf.front(g.xyz[i], w)) {
            std::size_t ix = i / g.ny(), iy = i % g.ny();
            throw InputError(c.file + ": " + key,
                             "grid point [" + std::to_string(ix) + ", " + std::to_string(iy) + "] at " +
                                 point_text(g.xyz[i]) + " has no relay-wall surface of " + scene.source() +
                                 " under it along the wall normal: the wall mesh must cover the scanned area "
                                 "(scan.size, or the wall frame's size)");
        }
        g.xyz[i] = w.p;
        g.normals[i] = w.n;
    }
}

}  // namespace

ScanGeometry make_scan(const RenderConfig& c, const Scene& scene) {
    const WallSpec& wall = scene.wall();
    ScanGeometry g;
    g.type = c.scan_type;
    Vec3 n = normalize(wall.normal), u = wall.u(), v = wall.v();
    g.wall_normal = n;
    double su = c.scan_size_u > 0 ? c.scan_size_u : wall.size_u;
    double sv = c.scan_size_v > 0 ? c.scan_size_v : wall.size_v;
    // A wall mesh off the frame's plane: points projected onto it. The quad and planar meshes:
    // points on the plane, with the frame normal.
    std::unique_ptr<WallSurface> surf;
    if (scene.wall_is_mesh() && !scene.wall_is_planar()) surf = std::make_unique<WallSurface>(scene);
    g.sensor_grid = WallGrid::regular(wall.center, u, v, n, su, sv, c.sensor_nx, c.sensor_ny);
    if (surf) place_grid(*surf, g.sensor_grid, c, scene, "scan.sensor_grid");
    if (c.scan_type == ScanType::Confocal) {
        g.laser_grid = g.sensor_grid;
    } else if (c.scan_type == ScanType::Exhaustive) {
        g.laser_grid = WallGrid::regular(wall.center, u, v, n, su, sv, c.laser_nx, c.laser_ny);
        if (surf) place_grid(*surf, g.laser_grid, c, scene, "scan.laser_grid");
    } else {
        std::vector<Vec3> pts = c.laser_points.empty() ? std::vector<Vec3>{wall.center} : c.laser_points;
        std::vector<Vec3> normals(pts.size(), n);
        for (std::size_t i = 0; i < pts.size(); ++i) {
            Vec3& p = pts[i];
            if (!surf) {
                double off = dot(p - wall.center, n);
                if (std::abs(off) > 1e-6)
                    throw InputError(c.file + ": scan.laser_points", "points must lie on the relay wall");
                p = p - n * off;
                continue;
            }
            std::string what = c.laser_points.empty() ? "the default laser point (the wall's centre) "
                                                      : "point " + std::to_string(i) + " " + point_text(p) + " ";
            WallPoint w;
            bool hit = c.laser_points.empty() ? surf->front(p, w) : surf->nearest(p, w);
            if (!hit)
                throw InputError(
                    c.file + ": scan.laser_points",
                    what + "has no relay-wall surface of " + scene.source() + " under it along the wall normal");
            double off = dot(p - w.p, n);
            if (!c.laser_points.empty() && std::abs(off) > kLaserPointTolerance) {
                char b[64];
                std::snprintf(b, sizeof b, "%.4g m", std::abs(off));
                throw InputError(c.file + ": scan.laser_points",
                                 what + "lies " + b + " from the relay-wall mesh along the wall normal " +
                                     "(at most 1 mm): points must lie on the relay wall");
            }
            p = w.p;
            normals[i] = w.n;
        }
        g.laser_grid = WallGrid::list(pts, normals);
        if (pts.size() > 1) {
            // Several laser points: tal's T_Li_Si, with the sensor grid as a list.
            g.sensor_grid = WallGrid::list(g.sensor_grid.xyz, g.sensor_grid.normals);
        }
    }
    return g;
}

void path_length_bounds(const Scene& s, const ScanGeometry& scan, int max_bounces, double& lo, double& hi) {
    lo = 1e300;
    hi = 0;
    const auto& L = scan.laser_grid.xyz;
    const auto& S = scan.sensor_grid.xyz;
    for (const Box& b : s.object_boxes()) {
        double lmin = 1e300, lmax = 0, smin = 1e300, smax = 0;
        if (scan.type == ScanType::Confocal) {
            for (auto& p : L) {
                double a = b.min_distance(p), z = b.max_distance(p);
                lmin = std::min(lmin, 2 * a);
                lmax = std::max(lmax, 2 * z);
            }
            smin = smax = 0;
        } else {
            for (auto& p : L) {
                lmin = std::min(lmin, b.min_distance(p));
                lmax = std::max(lmax, b.max_distance(p));
            }
            for (auto& p : S) {
                smin = std::min(smin, b.min_distance(p));
                smax = std::max(smax, b.max_distance(p));
            }
        }
        lo = std::min(lo, lmin + smin);
        hi = std::max(hi, lmax + smax);
    }
    if (max_bounces > 3) {
        // Every extra vertex adds one segment inside the bounds of all geometry (wall included).
        Box all = s.all_bounds();
        double diam = length(all.hi - all.lo);
        hi += (max_bounces - 3) * diam;
    }
}

void resolve_time_window(RenderConfig& c, const Scene& s, const ScanGeometry& scan) {
    double lo, hi;
    path_length_bounds(s, scan, c.max_bounces, lo, hi);
    if (c.include_wall_legs) {
        double lmin = 1e300, lmax = 0, smin = 1e300, smax = 0;
        for (auto& p : scan.laser_grid.xyz) {
            double d = length(p - c.laser_position);
            lmin = std::min(lmin, d);
            lmax = std::max(lmax, d);
        }
        for (auto& p : scan.sensor_grid.xyz) {
            double d = length(p - c.sensor_position);
            smin = std::min(smin, d);
            smax = std::max(smax, d);
        }
        lo += lmin + smin;
        hi += lmax + smax;
    }
    if (!c.start_given) c.t_start = std::floor(lo / c.bin_width) * c.bin_width;
    if (c.bins == 0) {
        double n = std::ceil((hi - c.t_start) / c.bin_width);
        if (!(n >= 1)) n = 1;
        if (n > double(1 << 24))
            throw InputError(c.file + ": time.bins",
                             "the scene's path lengths need more than 2^24 bins; give time.bins");
        c.bins = static_cast<std::size_t>(n);
    }
    check_h_size(c);
    check_zeroed_bins(c);
}

}  // namespace nlos::render

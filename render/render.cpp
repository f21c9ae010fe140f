#include "render/render.h"

#include <algorithm>
#include <filesystem>
#include <memory>

#include "core/error.h"
#include "core/threads.h"
#include "core/units.h"
#include "render/integrator.h"
#include "render/sensor.h"

namespace nlos::render {

nlohmann::json ground_truth(const Scene& scene, std::size_t res) {
    const WallSpec& w = scene.wall();
    Vec3 n = normalize(w.normal), u = w.u(), v = w.v();
    nlohmann::json depth = nlohmann::json::array(), normals = nlohmann::json::array(), albedo = nlohmann::json::array();
    std::size_t hits = 0;
    for (std::size_t i = 0; i < res; ++i) {
        nlohmann::json drow = nlohmann::json::array(), nrow = nlohmann::json::array(), arow = nlohmann::json::array();
        for (std::size_t j = 0; j < res; ++j) {
            double a = ((i + 0.5) / res - 0.5) * w.size_u, b = ((j + 0.5) / res - 0.5) * w.size_v;
            Vec3 p = w.center + u * a + v * b;
            Hit h;
            bool hit = scene.intersect(p + n * 1e-5, n, 0.0, 1e30, h);
            // A wall mesh standing out of the frame's plane (a step, a concave curve) is looked
            // through: the map shows the hidden scene.
            for (int k = 0; hit && scene.triangles()[h.prim].wall && k < 64; ++k)
                hit = scene.intersect(h.p + n * 1e-5, n, 0.0, 1e30, h);
            hit = hit && !scene.triangles()[h.prim].wall;
            if (hit) {
                const Triangle& t = scene.triangles()[h.prim];
                Vec3 nn = dot(t.n, n) > 0 ? -t.n : t.n;  // the face seen from the wall
                drow.push_back(dot(h.p - w.center, n));
                nrow.push_back({nn.x, nn.y, nn.z});
                arow.push_back(scene.materials()[t.material].albedo);
                ++hits;
            } else {
                drow.push_back(-1.0);
                nrow.push_back({0.0, 0.0, 0.0});
                arow.push_back(-1.0);
            }
        }
        depth.push_back(std::move(drow));
        normals.push_back(std::move(nrow));
        albedo.push_back(std::move(arow));
    }
    nlohmann::json gt;
    gt["format"] = "depth_normals";
    gt["projection"] = "orthographic along the relay-wall normal";
    gt["resolution"] = {res, res};
    gt["extent"] = {w.size_u, w.size_v};
    gt["axes"] = "X along the wall's u axis, Y along its v axis; pixel centres";
    gt["hit_fraction"] = static_cast<double>(hits) / static_cast<double>(res * res);
    if (scene.wall_is_mesh() && !scene.wall_is_planar())
        gt["depth_from"] = "the plane of the relay wall's frame (scene_info.relay_wall center and normal)";
    gt["depth"] = std::move(depth);
    gt["normals"] = std::move(normals);
    gt["albedo"] = std::move(albedo);
    return gt;
}

std::string bounce_path(const std::string& path, int order) {
    std::filesystem::path p(path);
    std::string name = p.stem().string() + "_bounce" + std::to_string(order) + p.extension().string();
    return (p.parent_path() / name).string();
}

static nlohmann::json vec_json(const Vec3& v) { return {v.x, v.y, v.z}; }

static nlohmann::json box_json(const Box& b) { return {{"min", vec_json(b.lo)}, {"max", vec_json(b.hi)}}; }

RenderOutput render_capture(RenderConfig cfg, const RenderRun& run) {
    Scene scene = Scene::load_gltf(cfg.scene_path, cfg.wall, cfg.wall_given);
    return render_scene(scene, std::move(cfg), run);
}

RenderOutput render_scene(const Scene& scene, RenderConfig cfg, const RenderRun& run) {
    RenderPlan plan = plan_render(scene, std::move(cfg), run);
    IntegratorResult R = integrate_range(scene, plan, 0, plan.scan.laser_grid.size());
    return finish_render(scene, plan, R);
}

RenderPlan plan_render(const Scene& scene, RenderConfig cfg, const RenderRun& run) {
    cfg.wall = scene.wall();
    const WallSpec& w = cfg.wall;
    if (!cfg.devices_given) {
        // Devices beside the wall on its visible side, out of the scanned area's way.
        cfg.laser_position = w.center + normalize(w.normal) * 1.0 - w.u() * (0.5 * w.size_u + 0.5);
        cfg.sensor_position = cfg.laser_position;
    }
    ScanGeometry scan = make_scan(cfg, scene);
    resolve_time_window(cfg, scene, scan);

    RenderPlan plan;
    plan.threads = run.threads;
    IntegratorOptions& opt = plan.opt;
    opt.samples_per_point = cfg.samples_per_point;
    opt.seed = cfg.seed;
    opt.max_bounces = cfg.max_bounces;
    opt.exact_bounces = cfg.exact_bounces;
    opt.first_vertex = cfg.first_vertex;
    opt.estimator = cfg.estimator;
    opt.tolerance = cfg.tolerance;
    opt.area_fraction = cfg.area_fraction;
    opt.bins = cfg.bins;
    opt.t_start = cfg.t_start;
    opt.delta_t = cfg.bin_width;
    opt.frequencies = cfg.fourier_frequencies;
    opt.per_bounce = cfg.per_bounce;
    opt.include_wall_legs = cfg.include_wall_legs;
    opt.device_falloff = cfg.device_falloff;
    opt.laser_position = cfg.laser_position;
    opt.sensor_position = cfg.sensor_position;
    opt.quiet = run.quiet;
    plan.scan = std::move(scan);
    plan.cfg = std::move(cfg);
    return plan;
}

IntegratorResult integrate_range(const Scene& scene, const RenderPlan& plan, std::size_t begin, std::size_t end) {
    const ThreadLimit limit(plan.threads);
    IntegratorOptions opt = plan.opt;
    opt.laser_begin = begin;
    opt.laser_end = end;
    if (begin == end) {  // an empty range (more processes than laser points)
        IntegratorResult r;
        r.slots = opt.per_bounce ? static_cast<std::size_t>(opt.max_bounces - 2) : 1;
        r.laser_begin = begin;
        r.sensors_per_laser = plan.scan.sensors_per_laser();
        r.bins = opt.frequencies.empty() ? opt.bins : opt.frequencies.size();
        return r;
    }
    return integrate(scene, plan.scan, opt);
}

// The parts of finish_render (defined below it).
static Capture capture_layout(const RenderConfig& cfg, const ScanGeometry& scan, const IntegratorResult& R);
static nlohmann::json render_info(const Scene& scene, const RenderConfig& cfg, const ScanGeometry& scan,
                                  const IntegratorResult& R);
static SensorModel sensor_model(const RenderConfig& cfg, const ScanGeometry& scan, std::size_t sensors_per_laser);
static Capture slot_capture(const Capture& base, const nlohmann::json& info, const RenderPlan& plan,
                            const IntegratorResult& R, SensorModel& sm, int slot_lo, int slot_hi, int order);

RenderOutput finish_render(const Scene& scene, const RenderPlan& plan, const IntegratorResult& R) {
    const ThreadLimit limit(plan.threads);
    const RenderConfig& cfg = plan.cfg;
    const ScanGeometry& scan = plan.scan;
    if (R.laser_begin != 0 || R.lasers != scan.laser_grid.size()) throw Error("finish_render: needs every laser point");

    const Capture base = capture_layout(cfg, scan, R);
    const nlohmann::json info = render_info(scene, cfg, scan, R);
    SensorModel sm = sensor_model(cfg, scan, R.sensors_per_laser);
    // One capture per slot (per bounce order), plus the total.
    RenderOutput out;
    int last = static_cast<int>(R.slots) - 1;
    out.capture = slot_capture(base, info, plan, R, sm, 0, last, 0);
    if (cfg.per_bounce)
        for (int sl = 0; sl <= last; ++sl) {
            out.bounce_orders.push_back(sl + 3);
            out.per_bounce.push_back(slot_capture(base, info, plan, R, sm, sl, sl, sl + 3));
        }
    out.paths = R.paths;
    out.rays = R.rays;
    out.seconds = R.seconds;
    return out;
}

// The capture's layout for the scan (tal's H_format and shape), geometry and time axis; H empty.
static Capture capture_layout(const RenderConfig& cfg, const ScanGeometry& scan, const IntegratorResult& R) {
    const bool fourier = !cfg.fourier_frequencies.empty();
    const std::size_t L = scan.laser_grid.size(), nb = R.bins;
    Capture base;
    if (scan.type == ScanType::Confocal || (scan.type == ScanType::Single && L == 1)) {
        base.h_format = fourier ? HFormat::F_Sx_Sy : HFormat::T_Sx_Sy;
        base.shape = {nb, scan.sensor_grid.nx(), scan.sensor_grid.ny()};
    } else if (scan.type == ScanType::Single) {
        base.h_format = fourier ? HFormat::F_Li_Si : HFormat::T_Li_Si;
        base.shape = {nb, L, scan.sensor_grid.size()};
    } else {
        base.h_format = fourier ? HFormat::F_Lx_Ly_Sx_Sy : HFormat::T_Lx_Ly_Sx_Sy;
        base.shape = {nb, scan.laser_grid.nx(), scan.laser_grid.ny(), scan.sensor_grid.nx(), scan.sensor_grid.ny()};
    }
    base.sensor_grid = scan.sensor_grid;
    base.laser_grid = scan.laser_grid;
    base.sensor_xyz = cfg.sensor_position;
    base.laser_xyz = cfg.laser_position;
    base.delta_t = cfg.bin_width;
    base.t_start = cfg.t_start;
    base.t_accounts_first_and_last_bounces = cfg.include_wall_legs;
    if (fourier) base.frequencies = cfg.fourier_frequencies;
    return base;
}

static const char* first_vertex_name(FirstVertex f) {
    return f == FirstVertex::Mis ? "mis" : f == FirstVertex::Area ? "area" : "direction";
}

// The scene_info shared by every capture of a render: the config, the scene, the units, the
// render's statistics and the ground truth.
static nlohmann::json render_info(const Scene& scene, const RenderConfig& cfg, const ScanGeometry& scan,
                                  const IntegratorResult& R) {
    const WallSpec& w = cfg.wall;
    nlohmann::json info;
    info["tool"] = "nlos render";
    info["version"] = NLOS_VERSION;
    info["config"] = cfg.json;
    info["config_file"] = cfg.file;
    info["scene_file"] = scene.source();
    Box hb = scene.hidden_bounds();
    nlohmann::json objs = nlohmann::json::array();
    for (auto& b : scene.object_boxes()) objs.push_back(box_json(b));
    info["scene_bounds"] = {{"hidden", box_json(hb)}, {"objects", objs}, {"all", box_json(scene.all_bounds())}};
    info["relay_wall"] = {{"center", vec_json(w.center)},
                          {"normal", vec_json(w.normal)},
                          {"up", vec_json(w.up)},
                          {"size", {w.size_u, w.size_v}},
                          {"albedo", w.albedo}};
    if (scene.wall_is_mesh() && !scene.wall_is_planar()) {
        // A wall of any shape: the scan points are off the frame's plane.
        double lo = 1e300, hi = -1e300;
        Vec3 n = normalize(w.normal);
        for (const WallGrid* g : {&scan.sensor_grid, &scan.laser_grid})
            for (auto& p : g->xyz) {
                lo = std::min(lo, dot(p - w.center, n));
                hi = std::max(hi, dot(p - w.center, n));
            }
        info["relay_wall"]["surface"] = "mesh";
        info["relay_wall"]["u"] = vec_json(w.u());
        info["relay_wall"]["v"] = vec_json(w.v());
        info["relay_wall"]["triangles"] = scene.triangles().size() - scene.hidden_triangle_count();
        info["relay_wall"]["vertex_normals"] = !scene.wall_vertex_normals().empty();
        info["relay_wall"]["scan_points"] =
            "the frame's regular grid projected along its normal onto the wall mesh; grid normals are the mesh's";
        info["relay_wall"]["scan_depth_range"] = {lo, hi};
    }
    info["H_units"] =
        "unit laser power; each time bin holds the integral of H over the bin; t in metres of optical path";
    info["t_includes_wall_legs"] = cfg.include_wall_legs;
    info["device_legs"] = {{"laser_cos_dsqr", cfg.device_falloff}, {"sensor_cos_dsqr", cfg.device_falloff}};
    info["sensor_point"] = "point";
    info["render"] = {{"samples_per_point", cfg.samples_per_point},
                      {"seed", cfg.seed},
                      {"max_bounces", cfg.max_bounces},
                      {"exact_bounces", cfg.exact_bounces},
                      {"first_vertex", first_vertex_name(cfg.first_vertex)},
                      {"area_fraction", cfg.area_fraction},
                      {"binning", "box"},
                      {"bins", cfg.bins},
                      {"paths", R.paths},
                      {"rays", R.rays},
                      {"seconds", R.seconds},
                      {"estimator", estimator_name(cfg.estimator)},
                      {"tolerance", cfg.tolerance}};
    // Which estimator holds which bounce orders, and what each cost.
    nlohmann::json est = nlohmann::json::object();
    if (R.deterministic)
        est["deterministic"] = {{"bounce_orders", {3, 3}},
                                {"pieces", R.pieces},
                                {"rays", R.deterministic_rays},
                                {"relative_tolerance", cfg.tolerance}};
    if (R.paths > 0 || cfg.estimator == Estimator::MonteCarlo)
        est["monte_carlo"] = {{"bounce_orders", {cfg.estimator == Estimator::MonteCarlo ? 3 : 4, cfg.max_bounces}},
                              {"paths", R.paths},
                              {"rays", R.rays - R.deterministic_rays}};
    info["render"]["estimators"] = est;
    if (!cfg.fourier_frequencies.empty())
        info["fourier"] = {{"convention", "F(f) = sum over bins of H(t) exp(-i 2 pi f t), t absolute path length (m)"},
                           {"frequencies_per_m", cfg.fourier_frequencies}};
    info["ground_truth"] = ground_truth(scene, cfg.gt_resolution);
    return info;
}

static SensorModel sensor_model(const RenderConfig& cfg, const ScanGeometry& scan, std::size_t sensors_per_laser) {
    SensorModel sm;
    sm.jitter_fwhm = ps_to_m(cfg.jitter_fwhm_ps);
    sm.photons_per_point = cfg.photons_per_point;
    sm.dark_counts_per_bin = cfg.dark_counts_per_bin;
    sm.ambient_per_bin = cfg.ambient_per_bin;
    sm.seed = cfg.seed;
    sm.zero_leading_bins = cfg.zero_leading_bins;
    sm.floor_variation = cfg.floor_variation;
    sm.floor_drift = cfg.floor_drift;
    sm.tail_fraction = cfg.tail_fraction;
    sm.tail_start = ps_to_m(cfg.tail_start_ps);
    sm.tail_decay = ps_to_m(cfg.tail_decay_ps);
    sm.hot_points = cfg.hot_points;
    sm.t_start = cfg.t_start;
    if (cfg.floor_variation > 0) {
        // u_p: the sensor point's position along the wall's x axis (the frame's u), 0 at the
        // scan's first column and 1 at its last; the column's sensor in a non-confocal scan.
        const Vec3 ax = cfg.wall.u();
        const auto& S = scan.sensor_grid.xyz;
        double lo = 1e300, hi = -1e300;
        for (const auto& p : S) {
            lo = std::min(lo, dot(p - cfg.wall.center, ax));
            hi = std::max(hi, dot(p - cfg.wall.center, ax));
        }
        const std::size_t L = scan.laser_grid.size(), P = sensors_per_laser;
        sm.point_u.assign(L * P, 0.5);
        for (std::size_t l = 0; l < L; ++l)
            for (std::size_t k = 0; k < P; ++k) {
                std::size_t col = scan.type == ScanType::Confocal ? l : l * P + k;
                const Vec3& p = S[scan.type == ScanType::Confocal ? l : k];
                sm.point_u[col] = hi > lo ? (dot(p - cfg.wall.center, ax) - lo) / (hi - lo) : 0.5;
            }
    }
    return sm;
}

// c.H (c.Hf when `fourier`) as the sum of R's slots [slot_lo, slot_hi], in the capture's column
// order (confocal: one column per laser point; else laser-major, sensor-minor).
static void fill_h(Capture& c, bool fourier, const ScanGeometry& scan, const IntegratorResult& R, int slot_lo,
                   int slot_hi) {
    const std::size_t L = scan.laser_grid.size(), P = R.sensors_per_laser, nb = R.bins;
    const std::size_t spatial = L * P;
    if (fourier)
        c.Hf.assign(nb * spatial, {0.f, 0.f});
    else
        c.H.assign(nb * spatial, 0.f);
    for (std::size_t l = 0; l < L; ++l)
        for (std::size_t s = 0; s < P; ++s) {
            std::size_t col = scan.type == ScanType::Confocal ? l : l * P + s;
            for (std::size_t b = 0; b < nb; ++b) {
                if (fourier) {
                    std::complex<double> v = 0;
                    for (int sl = slot_lo; sl <= slot_hi; ++sl)
                        v += R.F[R.index(static_cast<std::size_t>(sl), l, s, b)];
                    c.Hf[b * spatial + col] =
                        std::complex<float>(static_cast<float>(v.real()), static_cast<float>(v.imag()));
                } else {
                    double v = 0;
                    for (int sl = slot_lo; sl <= slot_hi; ++sl) v += R.at(sl, l, s, b);
                    c.H[b * spatial + col] = static_cast<float>(v);
                }
            }
        }
}

// One capture of the render: slots [slot_lo, slot_hi] of R, `order` the bounce order it holds
// alone (0: the total over all orders). A time-domain capture goes through the sensor model; the
// total, built first, sets the counts_per_unit_H that its per-bounce captures share.
static Capture slot_capture(const Capture& base, const nlohmann::json& info, const RenderPlan& plan,
                            const IntegratorResult& R, SensorModel& sm, int slot_lo, int slot_hi, int order) {
    const RenderConfig& cfg = plan.cfg;
    const bool fourier = !cfg.fourier_frequencies.empty();
    Capture c = base;
    fill_h(c, fourier, plan.scan, R, slot_lo, slot_hi);
    nlohmann::json inf = info;
    if (order > 0)
        inf["bounce_order"] = order;
    else
        inf["bounce_orders"] = {3, cfg.max_bounces};
    if (!fourier) {
        std::size_t spatial = plan.scan.laser_grid.size() * R.sensors_per_laser;
        SensorResult sr = apply_sensor_model(c.H, R.bins, spatial, cfg.bin_width, sm);
        if (order == 0) sm.counts_per_unit_H = sr.counts_per_unit_H;  // shared by the per-bounce captures
        inf["sensor_model"] = {{"jitter_fwhm_ps", cfg.jitter_fwhm_ps},
                               {"photons_per_point", cfg.photons_per_point},
                               {"dark_counts_per_bin", cfg.dark_counts_per_bin},
                               {"ambient_per_bin", cfg.ambient_per_bin},
                               {"counts_per_unit_H", sr.counts_per_unit_H},
                               {"H_holds", cfg.photons_per_point > 0 ? "photon counts" : "expected H"}};
        // The real-capture additions, recorded only when asked for (captures without them are
        // unchanged, scene_info included).
        nlohmann::json& smj = inf["sensor_model"];
        if (cfg.zero_leading_bins > 0) smj["zero_leading_bins"] = cfg.zero_leading_bins;
        if (cfg.floor_variation > 0) smj["floor_variation"] = cfg.floor_variation;
        if (cfg.floor_drift > 0) smj["floor_drift"] = cfg.floor_drift;
        if (cfg.tail_fraction > 0)
            smj["slow_tail"] = {
                {"fraction", cfg.tail_fraction}, {"start_ps", cfg.tail_start_ps}, {"decay_ps", cfg.tail_decay_ps}};
        if (cfg.hot_points > 0) {
            smj["hot_points"] = cfg.hot_points;
            smj["hot_point_columns"] = sr.hot_columns;
            smj["hot_factor"] = kHotFactor;
        }
        if (cfg.floor_variation > 0 || cfg.floor_drift > 0 || cfg.tail_fraction > 0 || cfg.hot_points > 0)
            smj["floor_law"] =
                "lambda(p,k) = s H + F_p h_p (1 + drift sin(2 pi (k + 1/2) / bins)) + fraction F_p exp(-(t_k - "
                "start) / decay) [t_k >= start], F_p = (dark + ambient) (1 + variation (u_p - 1/2)), u_p in [0, 1] "
                "across the wall's x, h_p = hot_factor at the hot points (columns of H) and 1 elsewhere, t_k the "
                "bin centre";
    }
    c.scene_info = std::move(inf);
    return c;
}

}  // namespace nlos::render

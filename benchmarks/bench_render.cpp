// Renderer throughput and noise.
//  1. paths/s and rays/s of `nlos render`'s integrator on a stock scene, beside raw Embree
//     rtcIntersect1 throughput on the same scene (closest-hit rays from the wall's scan points in
//     cosine-distributed directions, TBB-parallel with the same thread count) in the same run.
//  2. Time to reach 1% relative L2 noise on a 64x64 confocal scan of a 0.2 m patch 0.8 m from the
//     wall, 256 bins of 32 ps. Relative L2 noise of an N-sample render is estimated from two
//     independent renders a, b (different seeds) as ||H_a - H_b|| / (sqrt(2) ||(H_a + H_b)/2||)
//     (norms over all bins and scan points): Var(H_a - H_b) = 2 Var(H_N), so this estimates
//     ||H_N - E H|| / ||E H|| without a reference.
// Usage: bench_render [--scene scenes/stock/letter4.gltf] [--threads N] [--csv out.csv]
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>

#include <tbb/parallel_for.h>
#include <CLI/CLI.hpp>

#include "core/progress.h"
#include "core/threads.h"
#include "core/units.h"
#include "render/config.h"
#include "render/integrator.h"
#include "render/render.h"
#include "render/sampling.h"
#include "render/scene.h"

using namespace nlos;
using namespace nlos::render;

namespace {

// targeted = false: cosine-distributed directions from each scan point (on a small object most
// miss, which is cheap); true: towards area-sampled points of the hidden geometry (the rays the
// renderer's area sampling and sensor connections cast: all reach the object).
double raw_embree_rays_per_s(const Scene& scene, const ScanGeometry& scan, std::size_t rays_per_point, bool targeted,
                             std::size_t& hits) {
    std::atomic<std::size_t> nhit{0};
    const std::size_t P = scan.laser_grid.size();
    Timer t;
    tbb::parallel_for(std::size_t(0), P, [&](std::size_t p) {
        Vec3 o = scan.laser_grid.xyz[p] + scan.wall_normal * 1e-5, n = scan.wall_normal;
        Pcg32 rng(p, 1);
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        std::size_t h = 0;
        for (std::size_t i = 0; i < rays_per_point; ++i) {
            Vec3 d;
            if (targeted) {
                std::uint32_t prim;
                d = normalize(scene.sample_hidden(rng.uniform(), rng.uniform(), prim) - o);
            } else {
                d = cosine_direction(n, rng.uniform(), rng.uniform());
            }
            RTCRayHit rh;
            rh.ray.org_x = float(o.x);
            rh.ray.org_y = float(o.y);
            rh.ray.org_z = float(o.z);
            rh.ray.dir_x = float(d.x);
            rh.ray.dir_y = float(d.y);
            rh.ray.dir_z = float(d.z);
            rh.ray.tnear = 0;
            rh.ray.tfar = 1e30f;
            rh.ray.time = 0;
            rh.ray.mask = 0xFFFFFFFFu;
            rh.ray.id = 0;
            rh.ray.flags = 0;
            rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
            rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
            rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
            rtcIntersect1(scene.rtc(), &ctx, &rh);
            h += rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
        }
        nhit += h;
    });
    double s = t.seconds();
    hits = nhit.load();
    return double(P * rays_per_point) / s;
}

double l2_noise(const std::vector<float>& a, const std::vector<float>& b) {
    double d = 0, m = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        double x = a[i] - b[i], y = 0.5 * (double(a[i]) + b[i]);
        d += x * x;
        m += y * y;
    }
    return std::sqrt(d / 2) / std::sqrt(m);
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Renderer throughput (vs raw Embree) and time to 1% noise"};
    std::string scene_path = "scenes/stock/letter4.gltf", csv;
    int threads = 0;
    std::size_t max_spp = 1 << 16;
    app.add_option("--scene", scene_path, "Stock scene for the throughput test");
    app.add_option("--threads", threads, "Threads (0: all)");
    app.add_option("--max-spp", max_spp, "Largest samples per point tried for the noise target");
    app.add_option("--csv", csv, "Also write the numbers as CSV");
    CLI11_PARSE(app, argc, argv);
    const ThreadLimit limit(threads);
    std::FILE* out = csv.empty() ? nullptr : std::fopen(csv.c_str(), "w");
    if (out) std::fprintf(out, "test,first_vertex,spp,seconds,paths_per_s,rays_per_s,rel_l2_noise\n");

    // 1. Throughput on the stock scene.
    {
        RenderConfig cfg;
        cfg.json = nlohmann::json::object();
        cfg.estimator = Estimator::MonteCarlo;  // the paths are what this measures
        cfg.scene_path = scene_path;
        cfg.sensor_nx = cfg.sensor_ny = 32;
        cfg.samples_per_point = 16384;  // about a second of tracing: long enough for a stable rate
        cfg.gt_resolution = 4;
        cfg.bins = 512;
        Scene scene = Scene::load_gltf(scene_path, cfg.wall, false);
        ScanGeometry scan = make_scan(cfg, scene);
        std::size_t hits = 0, thits = 0;
        // Raw rates measured before and after the render, to bracket load changes.
        double raw = raw_embree_rays_per_s(scene, scan, 4096, false, hits);
        double traw = raw_embree_rays_per_s(scene, scan, 4096, true, thits);
        RenderOutput r = render_scene(scene, cfg, {threads, true});
        double raw2 = raw_embree_rays_per_s(scene, scan, 4096, false, hits);
        double traw2 = raw_embree_rays_per_s(scene, scan, 4096, true, thits);
        double rr = r.rays / r.seconds;
        std::printf("throughput on %s (%zu triangles), confocal 32x32, %zu spp, MIS:\n", scene_path.c_str(),
                    scene.hidden_triangle_count(), cfg.samples_per_point);
        std::printf("  renderer: %.3f s, %.3g paths/s, %.3g rays/s\n", r.seconds, r.paths / r.seconds, rr);
        std::printf(
            "  raw Embree rtcIntersect1 (cosine rays from the scan points, %.0f%% hit): %.3g rays/s before, %.3g "
            "after\n",
            100.0 * hits / (scan.laser_grid.size() * 4096.0), raw, raw2);
        std::printf(
            "  raw Embree rtcIntersect1 (rays towards area-sampled points of the object, %.0f%% hit): %.3g rays/s "
            "before, %.3g after\n",
            100.0 * thits / (scan.laser_grid.size() * 4096.0), traw, traw2);
        std::printf("  renderer rays/s / raw: %.2f (cosine rays), %.2f (targeted rays)\n", rr / (0.5 * (raw + raw2)),
                    rr / (0.5 * (traw + traw2)));
        if (out)
            std::fprintf(
                out, "throughput,mis,%zu,%.4f,%.4g,%.4g,\nraw_embree_cosine,,,,,%.4g,\nraw_embree_targeted,,,,,%.4g,\n",
                cfg.samples_per_point, r.seconds, r.paths / r.seconds, rr, 0.5 * (raw + raw2), 0.5 * (traw + traw2));
    }

    // 2. Time to 1% relative L2 noise on the 64x64 patch scan.
    std::vector<Triangle> tris = {
        make_triangle(Vec3(-0.1, -0.1, 0.8), Vec3(-0.1, 0.1, 0.8), Vec3(0.1, 0.1, 0.8), 0, false),
        make_triangle(Vec3(-0.1, -0.1, 0.8), Vec3(0.1, 0.1, 0.8), Vec3(0.1, -0.1, 0.8), 0, false)};
    Material mat;
    mat.albedo = 0.8;
    Scene patch = Scene::from_triangles(tris, {mat}, {}, WallSpec{});
    for (FirstVertex fv : {FirstVertex::Area, FirstVertex::Mis}) {
        if (max_spp == 0) break;
        const char* name = fv == FirstVertex::Area ? "area" : "mis";
        RenderConfig cfg;
        cfg.json = nlohmann::json::object();
        cfg.estimator = Estimator::MonteCarlo;  // the paths are what this measures
        cfg.sensor_nx = cfg.sensor_ny = 64;
        cfg.bins = 256;
        cfg.bin_width = ps_to_m(32);
        cfg.gt_resolution = 4;
        cfg.first_vertex = fv;
        std::printf("noise, 64x64 confocal, 0.2 m patch at 0.8 m, 256 bins of 32 ps, first vertex %s:\n", name);
        for (std::size_t spp = 64; spp <= max_spp; spp *= 2) {
            cfg.samples_per_point = spp;
            cfg.seed = 1;
            RenderOutput a = render_scene(patch, cfg, {threads, true});
            cfg.seed = 2;
            RenderOutput b = render_scene(patch, cfg, {threads, true});
            double noise = l2_noise(a.capture.H, b.capture.H);
            double secs = 0.5 * (a.seconds + b.seconds);
            std::printf("  spp %6zu: %.3f s per render, %.3g paths/s, %.3g rays/s, relative L2 noise %.3f%%\n", spp,
                        secs, a.paths / a.seconds, a.rays / a.seconds, 100 * noise);
            if (out)
                std::fprintf(out, "noise,%s,%zu,%.4f,%.4g,%.4g,%.5f\n", name, spp, secs, a.paths / a.seconds,
                             a.rays / a.seconds, noise);
            std::fflush(stdout);
            if (noise <= 0.01) {
                std::printf("  -> 1%% noise reached at %zu spp in %.2f s\n", spp, secs);
                break;
            }
        }
    }
    if (out) std::fclose(out);
    return 0;
}

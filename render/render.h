// From a capture config to captures: loads the scene, sets up the scan and the time window,
// runs the integrator, applies the sensor model and fills scene_info (full config, tool version,
// scene bounds, ground truth, what t and H hold).
#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/capture.h"
#include "render/config.h"
#include "render/integrator.h"
#include "render/scene.h"

namespace nlos::render {

struct RenderRun {
    int threads = 0;  // 0: all cores
    bool quiet = true;
};

struct RenderOutput {
    Capture capture;                 // all bounce orders asked for
    std::vector<int> bounce_orders;  // with per_bounce: the order of each entry of `per_bounce`
    std::vector<Capture> per_bounce;
    std::uint64_t paths = 0, rays = 0;
    double seconds = 0;
};

// Ground-truth maps of the hidden scene seen orthographically from the wall along its normal,
// over the wall's extent, res x res pixels: tal's layout ('format', 'depth' (X x Y), 'normals'
// (X x Y x 3)) plus 'albedo'; -1 depth / albedo and zero normals where nothing is hit.
nlohmann::json ground_truth(const Scene& scene, std::size_t res);

// Loads the scene named by the config (wall from the config or the glTF) and renders.
RenderOutput render_capture(RenderConfig cfg, const RenderRun& run);
// Renders an already loaded scene (tests build scenes in code).
RenderOutput render_scene(const Scene& scene, RenderConfig cfg, const RenderRun& run);

// render_scene in three steps, so that several processes can each trace a range of one capture's
// laser points (plan_render and integrate_range are pure functions of the scene and config; the
// ranges concatenated in laser order equal the full integration) and one of them finishes.
struct RenderPlan {
    RenderConfig cfg;  // with the wall, devices and time window resolved
    ScanGeometry scan;
    IntegratorOptions opt;
    int threads = 0;
};
RenderPlan plan_render(const Scene& scene, RenderConfig cfg, const RenderRun& run);
// Laser points [begin, end) of the plan's scan.
IntegratorResult integrate_range(const Scene& scene, const RenderPlan& plan, std::size_t begin, std::size_t end);
// Sensor model and captures from the integration of every laser point (laser_begin 0).
RenderOutput finish_render(const Scene& scene, const RenderPlan& plan, const IntegratorResult& R);

// "<stem>_bounce<k><ext>" beside `path`: where per-bounce captures are written.
std::string bounce_path(const std::string& path, int order);

}  // namespace nlos::render

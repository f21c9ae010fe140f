// The capture config (JSON, README "The capture config"), parsed strictly: unknown keys,
// wrong types and impossible values are InputErrors naming the file and the field.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/capture.h"
#include "core/units.h"
#include "render/scene.h"

namespace nlos::render {

enum class ScanType { Confocal, Single, Exhaustive };
// How the first hidden vertex is sampled: both techniques combined (balance heuristic), or one.
enum class FirstVertex { Mis, Area, Direction };
// How H is estimated (render.estimator): the deterministic third bounce (render/third_bounce.h)
// plus Monte Carlo for orders 4 and up (Auto), Monte Carlo for every order, or the deterministic
// third bounce alone.
enum class Estimator { Auto, MonteCarlo, Deterministic };
const char* estimator_name(Estimator e);

struct RenderConfig {
    std::string file;        // the config file (for messages); "" when built in code
    std::string scene_path;  // resolved against the config's directory
    WallSpec wall;
    bool wall_given = false;  // "relay_wall" present in the config

    ScanType scan_type = ScanType::Confocal;
    std::size_t sensor_nx = 32, sensor_ny = 32;
    std::size_t laser_nx = 0, laser_ny = 0;   // exhaustive
    std::vector<Vec3> laser_points;           // single (world positions on the wall; default its centre)
    double scan_size_u = 0, scan_size_v = 0;  // 0: the wall's size
    Vec3 laser_position, sensor_position;     // devices (only used with include_wall_legs / device_falloff)
    bool devices_given = false;

    // Time: bins == 0 / start not given -> derived from the scene's bounds.
    std::size_t bins = 0;
    double bin_width = ps_to_m(32.0);  // metres of optical path
    bool start_given = false;
    double t_start = 0;  // metres
    bool include_wall_legs = false;

    std::size_t samples_per_point = 1024;
    int max_bounces = 3;
    int exact_bounces = 0;  // Russian roulette only for bounce orders above this (0: = max_bounces)
    bool per_bounce = false;
    std::uint64_t seed = 1;
    FirstVertex first_vertex = FirstVertex::Mis;
    double area_fraction = 0.5;             // share of first vertices sampled by area under MIS
    bool device_falloff = false;            // multiply by the laser and sensor legs' cos/d^2
    Estimator estimator = Estimator::Auto;  // render.estimator ("auto")
    double tolerance = 1e-2;                // relative error of each bin the deterministic third bounce aims at

    double jitter_fwhm_ps = 0;
    double photons_per_point = 0;
    double dark_counts_per_bin = 0;
    double ambient_per_bin = 0;
    // A real capture's floor and preparation (render/sensor.h gives the law): each 0 = off.
    std::size_t zero_leading_bins = 0;
    double floor_variation = 0;
    double floor_drift = 0;
    double tail_fraction = 0, tail_start_ps = 0, tail_decay_ps = 0;  // sensor.slow_tail
    std::size_t hot_points = 0;
    std::vector<double> fourier_frequencies;  // cycles per metre of path; non-empty -> F_ output

    std::size_t gt_resolution = 128;  // ground-truth maps, pixels per side
    std::string output;               // resolved; "" if absent
    nlohmann::json json;              // the full config as given
};

// Parses and validates; throws InputError naming `file` and the key.
RenderConfig parse_render_config(const nlohmann::json& j, const std::string& file, const std::string& base_dir);
RenderConfig load_render_config(const std::string& path);

// The scan's wall points. Confocal: laser i pairs with sensor i. Single and exhaustive: every
// laser point pairs with every sensor point. Each point carries its own position and normal.
struct ScanGeometry {
    ScanType type = ScanType::Confocal;
    WallGrid laser_grid, sensor_grid;
    Vec3 wall_normal;  // the frame's
    std::size_t sensors_per_laser() const { return type == ScanType::Confocal ? 1 : sensor_grid.size(); }
};
// Grids: the regular grid of the wall's frame (centre, u, v; scan.size, else the wall's size) at
// cell centres. On the quad, or on a wall mesh in the frame's plane (Scene::wall_is_planar), the
// points lie on that plane with the frame normal, as they always have (also where a planar mesh
// does not reach). On any other wall mesh each is projected along the frame normal onto the
// front-most wall surface (render/wall_surface.h) and takes that surface's normal; a grid point
// with no wall surface under it is an InputError naming the grid key and the point. Single-scan
// laser points must lie on the wall: within 1e-6 m of the plane (planar walls), or within 1 mm of
// the mesh along the frame normal (and are moved onto it); the default is the wall's centre,
// projected onto the mesh.
ScanGeometry make_scan(const RenderConfig& c, const Scene& scene);
// How far (metres, along the frame normal) a laser point may lie from a wall mesh.
constexpr double kLaserPointTolerance = 1e-3;

// Path-length bounds [lo, hi] (metres) of every path up to `max_bounces` between the scan's laser
// and sensor points through the scene's hidden bounding boxes (wall legs excluded).
void path_length_bounds(const Scene& s, const ScanGeometry& scan, int max_bounces, double& lo, double& hi);
// InputError (naming time.bins or sensor.fourier_frequencies) if H would exceed 2^34 entries or
// the memory available.
void check_h_size(const RenderConfig& c);
// Columns of H (confocal: the sensor points; else laser points x sensor points).
std::size_t h_columns(const RenderConfig& c);
// Fills bins / t_start where the config left them out; checks the H size fits in memory.
void resolve_time_window(RenderConfig& c, const Scene& s, const ScanGeometry& scan);

}  // namespace nlos::render

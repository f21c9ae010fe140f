// Parametric hidden scenes for the testbed, in the world frame of docs/design.md: relay wall in the
// plane z = 0, hidden scene at z > 0, y up, metres. Flat objects are modelled facing the wall
// (front normal -z) and then rotated (see Rotation in scenes/mesh.h) and moved to `center`.
// Every generator throws InputError ("scene <kind>: <param>") for a parameter it cannot honour.
#pragma once
#include <string>
#include <vector>

#include "scenes/mesh.h"

namespace nlos::scenes {

// Where a flat kind's object sits: its centre, its rotation from facing the wall, its albedo (the
// placement parameters of `nlos scene patch|text|bars`, whose defaults these are).
struct PlacementParams {
    Vec3 center{0, 0, 0.8};
    Rotation rotation;
    double albedo = 0.8;
};

// The defaults of every generator's parameters are these structs' (scenes/scene_kinds.cpp quotes
// them in `nlos scene --help` and fills the parameters not given from them).

// A flat rectangle `width` (local x) by `height` (local y), two-sided.
struct PatchParams : PlacementParams {
    double width = 0.2, height = 0.2;
    std::string name = "patch";
};
Mesh make_patch(const PatchParams& p, const std::string& kind = "patch");
SceneModel patch_scene(const PatchParams& p);

// A line of stroke-font characters as thin two-sided plates, one node per character
// ("glyph_<i>_<c>"). The text faces the wall and reads right from it: left to right along local
// -x (with rotation 0, world -x, which is left to right for a viewer at the wall looking along +z),
// so it is upright and unmirrored in the front views, drawn as seen from the wall (core/image.h).
// `height` is the cap height
// including the stroke, `spacing` the gap between character boxes.
struct TextParams : PlacementParams {
    std::string text = "4";
    double height = 0.5, stroke_width = 0.06, spacing = 0.1;
};
SceneModel text_scene(const TextParams& p);
// Width of the laid-out text box (metres) for these parameters.
double text_width(const TextParams& p);

// A resolution chart: groups of `bars` vertical bars, bar width = gap width = widths[g], length
// `length`, groups left to right in the given order separated by `group_gap`, one node per group
// ("group_<i>_<width in mm>mm").
struct BarsParams : PlacementParams {
    std::vector<double> widths{0.08, 0.06, 0.04, 0.03, 0.02};
    int bars = 3;
    double length = 0.3, group_gap = 0.06;
};
SceneModel bars_scene(const BarsParams& p);

// The three patches of the thesis's Fig. 1.2 / 5.1. Patches a and c are parallel squares of side
// `size`, both turned by `tilt_deg` of yaw (front normal n = (-sin t, 0, -cos t)); a sits at
// (+offset, 0, depth) so that its normal lines reach the scanned aperture (a square of side
// `aperture` centred on the wall), c at (-offset, 0, depth) so that its normal lines leave the
// aperture on the -x side. b faces the wall squarely at (0, 0, depth_b), between and behind them.
// Throws InputError if, with the given numbers, any normal line from a's corners misses the
// aperture or any from c's corners hits it.
struct ThreePatchesParams {
    double size = 0.3, tilt_deg = 30, offset = 0.35, depth = 0.7, depth_b = 1.0, aperture = 1.0;
    double albedo = 0.8;
};
SceneModel three_patches_scene(const ThreePatchesParams& p);
// Where the line from p along n meets the plane z = 0 (n.z must be non-zero).
Vec3 hit_wall_plane(const Vec3& p, const Vec3& n);

// A room beyond the relay wall: floor, back wall and two side walls spanning depths [near, far],
// an occluding board standing in front of a box, a small bright target at the near depth, a
// sphere and a glossy (metallic) panel. Materials: diffuse of albedo 0.25 to 0.9 and two glossy.
struct RoomParams {
    double width = 2.5, height = 2.2, floor_y = -1.0, near = 0.5, far = 2.5;
    bool occluder = true;  // false: the same room without the dark board in front of the box
};
SceneModel room_scene(const RoomParams& p);

// A shelf: `levels` boards of width x depth stacked from the floor, each holding objects at
// several depths (boxes and plates), the unit's front edge at `front` metres from the wall.
struct ShelfParams {
    double width = 1.2, depth = 0.4, front = 0.8, floor_y = -1.0, level_gap = 0.45;
    int levels = 4;
};
SceneModel shelf_scene(const ShelfParams& p);

// A relay wall of any shape, written as a node named `relay_wall` (render/scene.h) with its frame
// in extras.relay_wall_frame: centre at the origin, normal +z, up +y, size width x height. The
// renderer projects the frame's scan grid along +z onto it. Shapes (x right, y up, the hidden
// scene at z > 0):
//   plane:    the rectangle |x| <= width/2, |y| <= height/2 at z = 0 (one quad);
//   step:     z = 0 for x < step_x and z = step for x > step_x (positive: toward the hidden
//             scene), joined by a riser at x = step_x facing the open side; flat face normals;
//   cylinder: a section of a cylinder with axis along y through (0, 0, -radius), touching z = 0
//             at x = 0: positive radius is convex (a column: z = sqrt(r^2 - x^2) - r), negative
//             concave (z = |r| - sqrt(r^2 - x^2)); `segments` flat facets between the angles
//             theta_k = -theta_m + 2 theta_m k / segments (x = |r| sin theta, theta_m =
//             asin(width / 2|r|)), with the cylinder's own normals as vertex normals (the scan
//             points' normals interpolate them).
// The wall is one-sided (its front faces the hidden scene); its albedo is the capture config's.
enum class WallShape { None, Plane, Step, Cylinder };
struct RelayWallParams {
    WallShape shape = WallShape::None;
    double width = 2, height = 2;
    double step = 0.15, step_x = 0;
    double radius = 2;
    int segments = 64;
};
// The wall mesh; InputError ("scene <kind>: wall_...") for impossible parameters.
Mesh make_relay_wall(const RelayWallParams& p, const std::string& kind);
// z of the wall mesh at x (|x| <= width / 2; on the step's edge, the front level).
double relay_wall_z(const RelayWallParams& p, double x);
// Appends the wall (nothing for None) after checking that every vertex of the scene's objects
// within the wall's extent lies in front of it (InputError naming `kind` otherwise).
void add_relay_wall(SceneModel& s, const RelayWallParams& p, const std::string& kind);

// Mesh helpers shared by the generators.
Mesh make_box(const std::string& name, const Vec3& center, const Vec3& size, const Material& m);
Mesh make_sphere(const std::string& name, const Vec3& center, double radius, int rings, const Material& m);

}  // namespace nlos::scenes

// Parametric hidden scenes for the testbed, in the world frame of docs/design.md: relay wall in the
// plane z = 0, hidden scene at z > 0, y up, metres. Flat objects are modelled facing the wall
// (front normal -z) and then rotated (see Rotation in scenes/mesh.h) and moved to `center`.
// Every generator throws InputError ("scene <kind>: <param>") for a parameter it cannot honour.
#pragma once
#include <string>
#include <vector>

#include "scenes/mesh.h"

namespace nlos::scenes {

// A flat rectangle `width` (local x) by `height` (local y), two-sided.
struct PatchParams {
    double width = 0.2, height = 0.2;
    Vec3 center{0, 0, 0.8};
    Rotation rotation;
    double albedo = 0.8;
    std::string name = "patch";
};
Mesh make_patch(const PatchParams& p, const std::string& kind = "patch");
SceneModel patch_scene(const PatchParams& p);

// A line of stroke-font characters as thin two-sided plates, one node per character
// ("glyph_<i>_<c>"). The text reads left to right along local +x; with rotation 0 that is world
// +x, i.e. upright and unmirrored in the front views (x right, y up). `height` is the cap height
// including the stroke, `spacing` the gap between character boxes.
struct TextParams {
    std::string text = "4";
    double height = 0.5, stroke_width = 0.06, spacing = 0.1;
    Vec3 center{0, 0, 0.8};
    Rotation rotation;
    double albedo = 0.8;
};
SceneModel text_scene(const TextParams& p);
// Width of the laid-out text box (metres) for these parameters.
double text_width(const TextParams& p);

// A resolution chart: groups of `bars` vertical bars, bar width = gap width = widths[g], length
// `length`, groups left to right in the given order separated by `group_gap`, one node per group
// ("group_<i>_<width in mm>mm").
struct BarsParams {
    std::vector<double> widths{0.08, 0.06, 0.04, 0.03, 0.02};
    int bars = 3;
    double length = 0.3, group_gap = 0.06;
    Vec3 center{0, 0, 0.8};
    Rotation rotation;
    double albedo = 0.8;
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

// Mesh helpers shared by the generators.
Mesh make_box(const std::string& name, const Vec3& center, const Vec3& size, const Material& m);
Mesh make_sphere(const std::string& name, const Vec3& center, double radius, int rings, const Material& m);

}  // namespace nlos::scenes

#include "scenes/scene_kinds.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <initializer_list>
#include <iterator>
#include <set>
#include <sstream>
#include <utility>

#include "core/error.h"
#include "scenes/generators.h"
#include "scenes/param_checks.h"
#include "scenes/stroke_font.h"

namespace nlos::scenes {

namespace {

// The parameters' defaults as the parameter strings hold them: the generator structs' defaults
// (scenes/generators.h), written in the shortest form of << (lists comma-separated).
std::string text_of(const std::vector<double>& v) {
    std::string s;
    for (double x : v) s += (s.empty() ? "" : ",") + num(x);
    return s;
}
std::string text_of(const Vec3& v) { return text_of(std::vector<double>{v.x, v.y, v.z}); }

// The placement every flat kind shares (PlacementParams).
std::vector<ParamSpec> placement_params() {
    const PlacementParams d;
    return {
        {"center", text_of(d.center), "centre x,y,z (m); the wall is z = 0, the hidden scene z > 0"},
        {"yaw", num(d.rotation.yaw_deg), "rotation about +y (deg); positive turns the front normal toward -x"},
        {"pitch", num(d.rotation.pitch_deg), "rotation about +x (deg); positive turns the front normal toward +y"},
        {"roll", num(d.rotation.roll_deg), "rotation about +z (deg), in the object's plane"},
        {"albedo", num(d.albedo), "diffuse albedo in [0, 1]"},
    };
}

// The names `--wall` takes, in WallShape's order.
const char* const kWallShapes[] = {"none", "plane", "step", "cylinder"};

// The relay wall a flat kind may emit as a `relay_wall` node (scenes/generators.h RelayWallParams).
std::vector<ParamSpec> wall_param_specs() {
    const RelayWallParams d;
    return {
        {"wall", kWallShapes[static_cast<int>(d.shape)],
         "relay wall node: none (the capture config's plane), plane, step or cylinder"},
        {"wall_size", text_of(std::vector<double>{d.width, d.height}),
         "relay wall width, height (m), centred at the origin, frame normal +z"},
        {"wall_step", num(d.step), "step: depth (m) of the wall at x > wall_step_x; positive toward the hidden scene"},
        {"wall_step_x", num(d.step_x), "step: x of the step's edge (m)"},
        {"wall_radius", num(d.radius),
         "cylinder: section radius (m), axis along y; positive convex (a column), negative concave"},
        {"wall_segments", num(d.segments), "cylinder: flat facets across the section", true},
    };
}

std::vector<ParamSpec> with_placement(std::vector<ParamSpec> own) {
    for (auto& l : {placement_params(), wall_param_specs()}) own.insert(own.end(), l.begin(), l.end());
    return own;
}

}  // namespace

// The parameter strings of one kind, defaults filled in, read as text, numbers, lists, a vector or
// the placement's rotation; a malformed value is an InputError naming the kind and parameter.
class SceneArgs {
public:
    SceneArgs(const SceneKind& kind, const std::map<std::string, std::string>& values) : kind_(kind) {
        for (auto& p : kind.params) v_[p.name] = p.default_value;
        for (auto& [k, val] : values) {
            if (!v_.count(k)) {
                std::string known;
                for (auto& p : kind.params) known += (known.empty() ? "" : ", ") + p.name;
                throw InputError(param_where(kind.name, k), "unknown parameter (known: " + known + ")");
            }
            v_[k] = val;
            given_.insert(k);
        }
    }
    std::string text(const std::string& k) const { return v_.at(k); }
    bool given(const std::string& k) const { return given_.count(k) > 0; }
    double number(const std::string& k) const { return parse(k, v_.at(k)); }
    int integer(const std::string& k) const {
        double d = number(k);
        if (d != std::floor(d) || std::abs(d) > 1e6) throw InputError(param_where(kind_.name, k), "must be an integer");
        return static_cast<int>(d);
    }
    std::vector<double> list(const std::string& k) const {
        std::vector<double> out;
        std::stringstream ss(v_.at(k));
        std::string item;
        while (std::getline(ss, item, ',')) out.push_back(parse(k, item));
        if (out.empty()) throw InputError(param_where(kind_.name, k), "empty list");
        return out;
    }
    Vec3 vec3(const std::string& k) const {
        auto l = list(k);
        if (l.size() != 3) throw InputError(param_where(kind_.name, k), "expected three numbers x,y,z");
        return {l[0], l[1], l[2]};
    }
    Rotation rotation() const { return {number("yaw"), number("pitch"), number("roll")}; }

private:
    double parse(const std::string& k, const std::string& s) const {
        const char* b = s.c_str();
        char* e = nullptr;
        double d = std::strtod(b, &e);
        while (e && *e == ' ') ++e;
        if (s.empty() || e == b || *e != '\0' || !std::isfinite(d))
            throw InputError(param_where(kind_.name, k), "not a finite number: '" + s + "'");
        return d;
    }
    const SceneKind& kind_;
    std::map<std::string, std::string> v_;
    std::set<std::string> given_;
};

namespace {

// Reads the parameters `fields` names, in order, into the members they point to.
template <class P>
P& read_numbers(const SceneArgs& a, P& p, std::initializer_list<std::pair<const char*, double P::*>> fields) {
    for (auto& [name, member] : fields) p.*member = a.number(name);
    return p;
}

// The placement every flat kind shares (placement_params()).
template <class P>
P placed(P p, const SceneArgs& a) {
    p.center = a.vec3("center");
    p.rotation = a.rotation();
    p.albedo = a.number("albedo");
    return p;
}

// The relay wall of wall_param_specs(); a parameter given for another shape than the one asked is refused.
RelayWallParams wall_params(const SceneArgs& a, const std::string& kind) {
    RelayWallParams w;
    const std::string shape = a.text("wall");
    const auto* named = std::find(std::begin(kWallShapes), std::end(kWallShapes), shape);
    if (named == std::end(kWallShapes))
        throw InputError(param_where(kind, "wall"), "must be none, plane, step or cylinder, got '" + shape + "'");
    w.shape = static_cast<WallShape>(named - std::begin(kWallShapes));
    auto only = [&](const char* name, bool used, const char* what) {
        if (a.given(name) && !used) throw InputError(param_where(kind, name), std::string("only ") + what);
    };
    only("wall_size", w.shape != WallShape::None, "a relay wall (--wall plane, step or cylinder) has a size");
    only("wall_step", w.shape == WallShape::Step, "a step wall (--wall step) takes a step depth");
    only("wall_step_x", w.shape == WallShape::Step, "a step wall (--wall step) takes a step position");
    only("wall_radius", w.shape == WallShape::Cylinder, "a cylinder wall (--wall cylinder) takes a radius");
    only("wall_segments", w.shape == WallShape::Cylinder, "a cylinder wall (--wall cylinder) takes segments");
    auto size = a.list("wall_size");
    if (size.size() != 2) throw InputError(param_where(kind, "wall_size"), "expected two numbers width,height");
    w.width = size[0];
    w.height = size[1];
    w.step = a.number("wall_step");
    w.step_x = a.number("wall_step_x");
    w.radius = a.number("wall_radius");
    w.segments = a.integer("wall_segments");
    return w;
}

// A flat kind's scene with the relay wall its parameters ask for.
SceneModel with_wall(SceneModel s, const SceneArgs& a, const std::string& kind) {
    add_relay_wall(s, wall_params(a, kind), kind);
    return s;
}

// The flat kinds: an object placed by center, yaw, pitch, roll and albedo, with an optional relay
// wall. Each parameter's default is its generator struct's (read off a default-constructed one).
std::vector<SceneKind> flat_kinds() {
    const PatchParams patch;
    const TextParams text;
    const BarsParams bars;
    return {
        {"patch", "a flat two-sided rectangle; rotation 0 faces the wall (normal -z)",
         with_placement({{"width", num(patch.width), "width along the local x axis (m)"},
                         {"height", num(patch.height), "height along the local y axis (m)"}}),
         [](const SceneArgs& a) {
             using P = PatchParams;
             P p;
             return with_wall(
                 patch_scene(placed(read_numbers(a, p, {{"width", &P::width}, {"height", &P::height}}), a)), a,
                 "patch");
         }},
        {"text", "letters and digits as thin two-sided plates (stroke font: A-Z, 0-9, i, space)",
         with_placement({{"text", text.text, "the characters, e.g. 4, 44i, NLOS, S"},
                         {"height", num(text.height), "character height including the stroke (m)"},
                         {"stroke_width", num(text.stroke_width), "stroke width (m), at most height/4"},
                         {"spacing", num(text.spacing), "gap between characters (m)"}}),
         [](const SceneArgs& a) {
             using P = TextParams;
             P p;
             p.text = a.text("text");
             read_numbers(a, p, {{"height", &P::height}, {"stroke_width", &P::stroke_width}, {"spacing", &P::spacing}});
             return with_wall(text_scene(placed(p, a)), a, "text");
         }},
        {"bars", "a resolution bar chart: groups of equal bars and gaps, widths decreasing",
         with_placement({{"widths", text_of(bars.widths), "bar (= gap) width of each group (m)"},
                         {"bars", num(bars.bars), "bars per group", true},
                         {"length", num(bars.length), "bar length (m)"},
                         {"group_gap", num(bars.group_gap), "gap between groups (m)"}}),
         [](const SceneArgs& a) {
             using P = BarsParams;
             P p;
             p.widths = a.list("widths");
             p.bars = a.integer("bars");
             read_numbers(a, p, {{"length", &P::length}, {"group_gap", &P::group_gap}});
             return with_wall(bars_scene(placed(p, a)), a, "bars");
         }},
    };
}

// The kinds built in place (three patches, a room, a shelf), defaults as flat_kinds().
std::vector<SceneKind> solid_kinds() {
    const ThreePatchesParams three;
    const RoomParams room;
    const ShelfParams shelf;
    return {
        {"three_patches",
         "the three patches of the thesis's Fig. 1.2: a and c parallel, c's normals miss the aperture",
         {{"size", num(three.size), "side of each square patch (m)"},
          {"tilt_deg", num(three.tilt_deg), "yaw of patches a and c (deg)"},
          {"offset", num(three.offset), "a at x = +offset, c at x = -offset (m)"},
          {"depth", num(three.depth), "z of patches a and c (m)"},
          {"depth_b", num(three.depth_b), "z of patch b, facing the wall at x = 0 (m)"},
          {"aperture", num(three.aperture), "side of the scanned square aperture centred on the wall (m)"},
          {"albedo", num(three.albedo), "diffuse albedo in [0, 1]"}},
         [](const SceneArgs& a) {
             using P = ThreePatchesParams;
             P p;
             return three_patches_scene(read_numbers(a, p,
                                                     {{"size", &P::size},
                                                      {"tilt_deg", &P::tilt_deg},
                                                      {"offset", &P::offset},
                                                      {"depth", &P::depth},
                                                      {"depth_b", &P::depth_b},
                                                      {"aperture", &P::aperture},
                                                      {"albedo", &P::albedo}}));
         }},
        {"room",
         "floor, back and side walls, an occluder, diffuse and glossy objects from near to far",
         {{"width", num(room.width), "room width along x (m)"},
          {"height", num(room.height), "wall height above the floor (m)"},
          {"floor_y", num(room.floor_y), "floor height (m)"},
          {"near", num(room.near), "depth where floor and side walls start; the near target's depth (m)"},
          {"far", num(room.far), "depth of the back wall (m)"},
          {"occluder", num(room.occluder ? 1 : 0),
           "1: the dark board hiding the box's lower part; 0: the same room without it", true}},
         [](const SceneArgs& a) {
             using P = RoomParams;
             P p;
             read_numbers(a, p,
                          {{"width", &P::width},
                           {"height", &P::height},
                           {"floor_y", &P::floor_y},
                           {"near", &P::near},
                           {"far", &P::far}});
             int occ = a.integer("occluder");
             if (occ != 0 && occ != 1) throw InputError(param_where("room", "occluder"), "must be 0 or 1");
             p.occluder = occ == 1;
             return room_scene(p);
         }},
        {"shelf",
         "a shelf unit with boards holding boxes and plates at several depths",
         {{"width", num(shelf.width), "shelf width (m)"},
          {"depth", num(shelf.depth), "board depth (m)"},
          {"front", num(shelf.front), "depth of the front edge (m)"},
          {"floor_y", num(shelf.floor_y), "height of the lowest board (m)"},
          {"level_gap", num(shelf.level_gap), "vertical distance between boards (m)"},
          {"levels", num(shelf.levels), "number of boards", true}},
         [](const SceneArgs& a) {
             using P = ShelfParams;
             P p;
             read_numbers(a, p,
                          {{"width", &P::width},
                           {"depth", &P::depth},
                           {"front", &P::front},
                           {"floor_y", &P::floor_y},
                           {"level_gap", &P::level_gap}});
             p.levels = a.integer("levels");
             return shelf_scene(p);
         }},
    };
}

}  // namespace

const Registry<SceneKind>& scene_kinds() {
    static const Registry<SceneKind> kinds([] {
        std::vector<SceneKind> k = flat_kinds(), solid = solid_kinds();
        k.insert(k.end(), solid.begin(), solid.end());
        return k;
    }());
    return kinds;
}

SceneModel build_scene(const std::string& kind, const std::map<std::string, std::string>& values) {
    const SceneKind& k = scene_kinds().get(kind, "scene", "kind");
    SceneModel s = k.build(SceneArgs(k, values));
    std::string gen = "nlos scene " + kind;
    for (auto& [key, v] : values) gen += " --" + key + " " + v;
    s.generator = gen;
    return s;
}

std::string scene_kinds_help() {
    std::ostringstream o;
    o << "Kinds and parameters (default in brackets):\n";
    for (auto& k : scene_kinds()) {
        o << "  " << k.name << ": " << k.description << "\n";
        for (auto& p : k.params) o << "      --" << p.name << " [" << p.default_value << "]  " << p.help << "\n";
    }
    return o.str();
}

}  // namespace nlos::scenes

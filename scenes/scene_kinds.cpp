#include "scenes/scene_kinds.h"

#include <cmath>
#include <cstdlib>
#include <initializer_list>
#include <sstream>
#include <utility>

#include "core/error.h"
#include "scenes/generators.h"
#include "scenes/param_checks.h"
#include "scenes/stroke_font.h"

namespace nlos::scenes {

namespace {

const std::vector<ParamSpec> kPlacement = {
    {"center", "0,0,0.8", "centre x,y,z (m); the wall is z = 0, the hidden scene z > 0"},
    {"yaw", "0", "rotation about +y (deg); positive turns the front normal toward -x"},
    {"pitch", "0", "rotation about +x (deg); positive turns the front normal toward +y"},
    {"roll", "0", "rotation about +z (deg), in the object's plane"},
    {"albedo", "0.8", "diffuse albedo in [0, 1]"},
};

std::vector<ParamSpec> with_placement(std::vector<ParamSpec> own) {
    own.insert(own.end(), kPlacement.begin(), kPlacement.end());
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
        }
    }
    std::string text(const std::string& k) const { return v_.at(k); }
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
};

namespace {

// Reads the parameters `fields` names, in order, into the members they point to.
template <class P>
P& read_numbers(const SceneArgs& a, P& p, std::initializer_list<std::pair<const char*, double P::*>> fields) {
    for (auto& [name, member] : fields) p.*member = a.number(name);
    return p;
}

// The placement every flat kind shares (kPlacement).
template <class P>
P placed(P p, const SceneArgs& a) {
    p.center = a.vec3("center");
    p.rotation = a.rotation();
    p.albedo = a.number("albedo");
    return p;
}

}  // namespace

const Registry<SceneKind>& scene_kinds() {
    static const Registry<SceneKind> kinds({
        {"patch", "a flat two-sided rectangle; rotation 0 faces the wall (normal -z)",
         with_placement({{"width", "0.2", "width along the local x axis (m)"},
                         {"height", "0.2", "height along the local y axis (m)"}}),
         [](const SceneArgs& a) {
             using P = PatchParams;
             P p;
             return patch_scene(placed(read_numbers(a, p, {{"width", &P::width}, {"height", &P::height}}), a));
         }},
        {"text", "letters and digits as thin two-sided plates (stroke font: A-Z, 0-9, i, space)",
         with_placement({{"text", "4", "the characters, e.g. 4, 44i, NLOS, S"},
                         {"height", "0.5", "character height including the stroke (m)"},
                         {"stroke_width", "0.06", "stroke width (m), at most height/4"},
                         {"spacing", "0.1", "gap between characters (m)"}}),
         [](const SceneArgs& a) {
             using P = TextParams;
             P p;
             p.text = a.text("text");
             read_numbers(a, p, {{"height", &P::height}, {"stroke_width", &P::stroke_width}, {"spacing", &P::spacing}});
             return text_scene(placed(p, a));
         }},
        {"bars", "a resolution bar chart: groups of equal bars and gaps, widths decreasing",
         with_placement({{"widths", "0.08,0.06,0.04,0.03,0.02", "bar (= gap) width of each group (m)"},
                         {"bars", "3", "bars per group", true},
                         {"length", "0.3", "bar length (m)"},
                         {"group_gap", "0.06", "gap between groups (m)"}}),
         [](const SceneArgs& a) {
             using P = BarsParams;
             P p;
             p.widths = a.list("widths");
             p.bars = a.integer("bars");
             read_numbers(a, p, {{"length", &P::length}, {"group_gap", &P::group_gap}});
             return bars_scene(placed(p, a));
         }},
        {"three_patches",
         "the three patches of the thesis's Fig. 1.2: a and c parallel, c's normals miss the aperture",
         {{"size", "0.3", "side of each square patch (m)"},
          {"tilt_deg", "30", "yaw of patches a and c (deg)"},
          {"offset", "0.35", "a at x = +offset, c at x = -offset (m)"},
          {"depth", "0.7", "z of patches a and c (m)"},
          {"depth_b", "1", "z of patch b, facing the wall at x = 0 (m)"},
          {"aperture", "1", "side of the scanned square aperture centred on the wall (m)"},
          {"albedo", "0.8", "diffuse albedo in [0, 1]"}},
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
         {{"width", "2.5", "room width along x (m)"},
          {"height", "2.2", "wall height above the floor (m)"},
          {"floor_y", "-1", "floor height (m)"},
          {"near", "0.5", "depth where floor and side walls start; the near target's depth (m)"},
          {"far", "2.5", "depth of the back wall (m)"},
          {"occluder", "1", "1: the dark board hiding the box's lower part; 0: the same room without it", true}},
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
         {{"width", "1.2", "shelf width (m)"},
          {"depth", "0.4", "board depth (m)"},
          {"front", "0.8", "depth of the front edge (m)"},
          {"floor_y", "-1", "height of the lowest board (m)"},
          {"level_gap", "0.45", "vertical distance between boards (m)"},
          {"levels", "4", "number of boards", true}},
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
    });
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

#include "dataset/families.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "core/error.h"
#include "scenes/generators.h"
#include "scenes/scene_kinds.h"
#include "scenes/stroke_font.h"

namespace fs = std::filesystem;

namespace nlos::dataset {

// Nearest allowed distance of any object point from the relay wall's plane.
constexpr double kWallGap = 0.02;
// Ratio of an object's bounding radius to its nominal size (a cube's half diagonal, the
// largest of the composition's shapes and of a model scaled to largest extent `size`).
constexpr double kRadiusPerSize = 0.8660254037844386;

void load_models(FamilySpec& f);  // families_models.cpp
void add_model(const FamilySpec& f, std::size_t model, double size, const Vec3& center, const scenes::Rotation& r,
               const scenes::Material& m, const std::string& name, scenes::SceneModel& out);

namespace {

std::string num(double v) {
    std::ostringstream o;
    o.precision(3);
    o << v;
    return o.str();
}

// The placement parameters of the placed families (depth: the default depth).
std::vector<FamilyParam> with_placement(std::vector<FamilyParam> own, double depth = 0.8) {
    own.insert(own.end(), {{"x", 0, false},
                           {"y", 0, false},
                           {"depth", depth, false},
                           {"yaw_deg", 0, false},
                           {"pitch_deg", 0, false},
                           {"roll_deg", 0, false},
                           {"albedo", 0.8, false},
                           {"metallic", 0, false},
                           {"roughness", 1, false}});
    return own;
}

// A scene kind's parameters as the family's: the same names, defaults and integer flags.
std::vector<FamilyParam> params_of_kind(const std::string& kind) {
    std::vector<FamilyParam> out;
    for (const scenes::ParamSpec& p : scenes::scene_kinds().get(kind, "dataset", "scene kind").params)
        out.push_back({p.name, std::strtod(p.default_value.c_str(), nullptr), p.integer});
    return out;
}

const std::vector<std::string> kKinds = {"patch", "box", "sphere", "letter"};
const std::string kDefaultCharset = "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";

scenes::Material look(const FamilySpec& f, const Draw& d, const std::string& key, const std::string& name,
                      nlohmann::json& obj) {
    scenes::Material m;
    m.name = name + "_material";
    double a = d.value(f.p("albedo"), key + ".albedo");
    m.base_color = Vec3(a, a, a);
    m.metallic = d.value(f.p("metallic"), key + ".metallic");
    m.roughness = d.value(f.p("roughness"), key + ".roughness");
    m.double_sided = f.double_sided;
    obj["material"] = {{"albedo", a}, {"metallic", m.metallic}, {"roughness", m.roughness}};
    return m;
}

scenes::Rotation rotation(const FamilySpec& f, const Draw& d, const std::string& key, nlohmann::json& obj) {
    scenes::Rotation r;
    r.yaw_deg = d.value(f.p("yaw_deg"), key + ".yaw_deg");
    r.pitch_deg = d.value(f.p("pitch_deg"), key + ".pitch_deg");
    r.roll_deg = d.value(f.p("roll_deg"), key + ".roll_deg");
    obj["rotation_deg"] = {{"yaw", r.yaw_deg}, {"pitch", r.pitch_deg}, {"roll", r.roll_deg}};
    return r;
}

Vec3 position(const FamilySpec& f, const Draw& d, const std::string& key, double depth, nlohmann::json& obj) {
    Vec3 c(d.value(f.p("x"), key + ".x"), d.value(f.p("y"), key + ".y"), depth);
    obj["center"] = {c.x, c.y, c.z};
    return c;
}

void set_material(scenes::SceneModel& s, std::size_t from, const scenes::Material& m) {
    for (std::size_t i = from; i < s.meshes.size(); ++i) s.meshes[i].material = m;
}

// The letters' text: one of `strings`, or `length` characters of `charset`.
std::string draw_text(const FamilySpec& f, const Draw& d, const std::string& key) {
    if (!f.strings.empty()) return f.strings[d.index(f.strings.size(), key + ".text")];
    long long n = d.integer(f.p("length"), key + ".length");
    std::string s;
    for (long long i = 0; i < n; ++i) s += f.charset[d.index(f.charset.size(), key + ".char" + std::to_string(i))];
    return s;
}

void append(scenes::SceneModel& out, scenes::SceneModel&& part, const std::string& prefix) {
    for (auto& m : part.meshes) {
        m.name = prefix + m.name;
        out.meshes.push_back(std::move(m));
    }
}

// Largest half-diagonal of any letters text the spec can draw.
double letters_radius(const FamilySpec& f) {
    scenes::TextParams tp;
    tp.height = f.p("height").max();
    tp.stroke_width = f.p("stroke_width").max();
    tp.spacing = f.p("spacing").max();
    double w = 0;
    if (!f.strings.empty()) {
        for (auto& s : f.strings) {
            tp.text = s;
            w = std::max(w, scenes::text_width(tp));
        }
    } else {
        double widest = 0;
        char wc = f.charset[0];
        for (char c : f.charset) {
            tp.text = std::string(1, c);
            double cw = scenes::text_width(tp);
            if (cw > widest) widest = cw, wc = c;
        }
        tp.text = std::string(static_cast<std::size_t>(f.p("length").max()), wc);
        w = scenes::text_width(tp);
    }
    return 0.5 * std::hypot(w, tp.height);
}

// --- Each family's checks of its config entry (after its parameters are parsed): they read the
// entry's other keys into f and return the bounding radius of its largest object (placed families).

double parse_letters(ConfigNode& n, const std::string&, FamilySpec& f) {
    auto pw = [&](const std::string& k) { return n.where(k); };
    if (n.has("strings")) {
        const auto& s = n.raw("strings");
        if (!s.is_array() || s.empty()) throw InputError(pw("strings"), "must be a non-empty list of strings");
        for (auto& e : s) {
            if (!e.is_string() || e.get<std::string>().empty())
                throw InputError(pw("strings"), "must be non-empty strings");
            f.strings.push_back(e.get<std::string>());
        }
        if (n.has("charset")) throw InputError(pw("charset"), "give either strings or charset and length");
    } else {
        f.charset = n.get_string("charset", kDefaultCharset);
        if (f.charset.empty()) throw InputError(pw("charset"), "must not be empty");
    }
    for (const std::string& s : f.strings.empty() ? std::vector<std::string>{f.charset} : f.strings)
        for (char c : s)
            if (!scenes::find_glyph(c))
                throw InputError(
                    pw(f.strings.empty() ? "charset" : "strings"),
                    std::string("no glyph for '") + c + "' (supported: " + scenes::supported_characters() + ")");
    require_within(f.p("length"), pw("length"), 1, 64);
    require_within(f.p("height"), pw("height"), 1e-3, 10);
    require_within(f.p("stroke_width"), pw("stroke_width"), 1e-4, 10);
    if (f.p("stroke_width").max() > 0.25 * f.p("height").min())
        throw InputError(pw("stroke_width"), "must be at most a quarter of the smallest height");
    require_within(f.p("spacing"), pw("spacing"), 0, 10);
    return letters_radius(f);
}

double parse_patches(ConfigNode& n, const std::string&, FamilySpec& f) {
    require_within(f.p("count"), n.where("count"), 1, 64);
    require_within(f.p("width"), n.where("width"), 1e-3, 10);
    require_within(f.p("height"), n.where("height"), 1e-3, 10);
    return 0.5 * std::hypot(f.p("width").max(), f.p("height").max());
}

double parse_composition(ConfigNode& n, const std::string&, FamilySpec& f) {
    auto pw = [&](const std::string& k) { return n.where(k); };
    require_within(f.p("count"), pw("count"), 1, 32);
    require_within(f.p("size"), pw("size"), 1e-3, 10);
    if (n.has("kinds")) {
        const auto& k = n.raw("kinds");
        if (!k.is_array() || k.empty()) throw InputError(pw("kinds"), "must be a non-empty list");
        for (auto& e : k) {
            if (!e.is_string() || std::find(kKinds.begin(), kKinds.end(), e.get<std::string>()) == kKinds.end())
                throw InputError(pw("kinds"), "each kind must be patch, box, sphere or letter");
            f.kinds.push_back(e.get<std::string>());
        }
    } else {
        f.kinds = kKinds;
    }
    f.charset = n.get_string("charset", kDefaultCharset);
    for (char c : f.charset)
        if (!scenes::find_glyph(c)) throw InputError(pw("charset"), std::string("no glyph for '") + c + "'");
    return kRadiusPerSize * f.p("size").max();
}

double parse_shelf(ConfigNode& n, const std::string&, FamilySpec& f) {
    require_within(f.p("levels"), n.where("levels"), 1, 8);
    if (f.p("front").min() < kWallGap)
        throw InputError(n.where("front"),
                         "the shelf cannot fit in front of the wall: front must be at least " + num(kWallGap) + " m");
    return 0;
}

double parse_room(ConfigNode& n, const std::string&, FamilySpec& f) {
    if (f.p("near").min() < kWallGap)
        throw InputError(n.where("near"),
                         "the room cannot fit in front of the wall: near must be at least " + num(kWallGap) + " m");
    if (f.p("far").min() - f.p("near").max() < 1.2)
        throw InputError(n.where("far"),
                         "must be at least 1.2 m beyond near for every draw (far.min - near.max >= 1.2)");
    return 0;
}

double parse_models(ConfigNode& n, const std::string& base_dir, FamilySpec& f) {
    std::string folder = n.require_string("folder");
    fs::path p(folder);
    if (p.is_relative() && !base_dir.empty()) p = fs::path(base_dir) / p;
    f.folder = p.string();
    if (!fs::is_directory(p)) throw InputError(n.where("folder"), "\"" + f.folder + "\" is not a directory");
    load_models(f);
    if (f.models.empty()) throw InputError(n.where("folder"), "\"" + f.folder + "\" holds no .gltf or .glb model");
    require_within(f.p("size"), n.where("size"), 1e-3, 10);
    return kRadiusPerSize * f.p("size").max();
}

// --- Each family's scene for one item's draws.

void build_letters(const FamilySpec& f, const Draw& d, FamilyScene& out) {
    nlohmann::json obj = {{"kind", "letters"}};
    scenes::TextParams tp;
    tp.text = draw_text(f, d, "letters");
    tp.height = d.value(f.p("height"), "letters.height");
    tp.stroke_width = d.value(f.p("stroke_width"), "letters.stroke_width");
    tp.spacing = d.value(f.p("spacing"), "letters.spacing");
    tp.center = position(f, d, "letters", d.value(f.p("depth"), "letters.depth"), obj);
    tp.rotation = rotation(f, d, "letters", obj);
    scenes::Material m = look(f, d, "letters", "letters", obj);
    out.scene = scenes::text_scene(tp);
    set_material(out.scene, 0, m);
    obj["text"] = tp.text;
    obj["size"] = {{"height", tp.height},
                   {"stroke_width", tp.stroke_width},
                   {"spacing", tp.spacing},
                   {"width", scenes::text_width(tp)}};
    out.objects.push_back(obj);
}

void build_patches(const FamilySpec& f, const Draw& d, FamilyScene& out) {
    long long count = d.integer(f.p("count"), "count");
    for (long long k = 0; k < count; ++k) {
        std::string key = "objects[" + std::to_string(k) + "]";
        nlohmann::json obj = {{"kind", "patch"}, {"name", "patch_" + std::to_string(k)}};
        scenes::PatchParams pp;
        pp.name = obj["name"];
        pp.width = d.value(f.p("width"), key + ".width");
        pp.height = d.value(f.p("height"), key + ".height");
        pp.center = position(f, d, key, d.value(f.p("depth"), key + ".depth"), obj);
        pp.rotation = rotation(f, d, key, obj);
        scenes::Material m = look(f, d, key, pp.name, obj);
        scenes::Mesh mesh = scenes::make_patch(pp);
        mesh.material = m;
        out.scene.meshes.push_back(std::move(mesh));
        obj["size"] = {{"width", pp.width}, {"height", pp.height}};
        out.objects.push_back(obj);
    }
    out.params["count"] = count;
}

// One object of a composition, of `kind`, centred at c.
void add_composed(const FamilySpec& f, const Draw& d, const std::string& key, const std::string& kind,
                  const std::string& name, double size, const Vec3& c, const scenes::Rotation& r, scenes::Material m,
                  nlohmann::json& obj, FamilyScene& out) {
    if (kind == "patch") {
        scenes::PatchParams pp;
        pp.name = name;
        pp.width = pp.height = size;
        pp.center = c;
        pp.rotation = r;
        scenes::Mesh mesh = scenes::make_patch(pp);
        mesh.material = m;
        out.scene.meshes.push_back(std::move(mesh));
    } else if (kind == "box") {
        m.double_sided = false;  // a closed solid
        out.scene.meshes.push_back(scenes::make_box(name, c, Vec3(size, size, size), m));
        obj.erase("rotation_deg");
    } else if (kind == "sphere") {
        m.double_sided = false;
        out.scene.meshes.push_back(scenes::make_sphere(name, c, 0.5 * size, 16, m));
        obj.erase("rotation_deg");
    } else {
        scenes::TextParams tp;
        tp.text = std::string(1, f.charset[d.index(f.charset.size(), key + ".char")]);
        tp.height = size;
        tp.stroke_width = 0.15 * size;
        tp.center = c;
        tp.rotation = r;
        std::size_t from = out.scene.meshes.size();
        append(out.scene, scenes::text_scene(tp), name + "_");
        set_material(out.scene, from, m);
        obj["text"] = tp.text;
    }
}

void build_composition(const FamilySpec& f, const Draw& d, FamilyScene& out) {
    long long count = d.integer(f.p("count"), "count");
    const Param& dp = f.p("depth");
    for (long long k = 0; k < count; ++k) {
        std::string key = "objects[" + std::to_string(k) + "]";
        std::string kind = f.kinds[d.index(f.kinds.size(), key + ".kind")];
        std::string name = "obj" + std::to_string(k) + "_" + kind;
        nlohmann::json obj = {{"kind", kind}, {"name", name}};
        // Object k in the k-th of `count` depth slabs: nearer objects occlude farther ones.
        double u = dp.kind == Param::Kind::Range ? (k + d.uniform(key + ".slab")) / double(count) : 0.0;
        if (d.mode() != Draw::Mode::Random) u = d.mode() == Draw::Mode::High ? 1.0 : 0.0;
        double depth = dp.kind == Param::Kind::Range ? dp.lo + u * (dp.hi - dp.lo) : d.value(dp, key + ".depth");
        double size = d.value(f.p("size"), key + ".size");
        Vec3 c = position(f, d, key, depth, obj);
        scenes::Rotation r = rotation(f, d, key, obj);
        scenes::Material m = look(f, d, key, name, obj);
        obj["size"] = size;
        add_composed(f, d, key, kind, name, size, c, r, m, obj, out);
        out.objects.push_back(obj);
    }
    out.params["count"] = count;
}

// shelf, room: the scene kind of the family's name with each parameter drawn (keyed by its name).
// A value reaches the kind as the shortest text that reads back as the same double.
void build_scene_kind(const FamilySpec& f, const Draw& d, FamilyScene& out) {
    const scenes::SceneKind& kind = scenes::scene_kinds().get(f.name, f.where, "scene kind");
    std::map<std::string, std::string> text;
    for (const scenes::ParamSpec& p : kind.params) {
        const Param& fp = f.p(p.name);
        nlohmann::json v = p.integer ? nlohmann::json(d.integer(fp, p.name)) : nlohmann::json(d.value(fp, p.name));
        text[p.name] = v.dump();
        out.params[p.name] = v;
    }
    out.scene = scenes::build_scene(kind.name, text);
    out.objects.push_back({{"kind", f.name}, {"params", out.params}});
}

void build_models(const FamilySpec& f, const Draw& d, FamilyScene& out) {
    std::size_t mi = d.index(f.models.size(), "model");
    nlohmann::json obj = {{"kind", "model"}, {"model", fs::path(f.models[mi].file).filename().string()}};
    double size = d.value(f.p("size"), "model.size");
    Vec3 c = position(f, d, "model", d.value(f.p("depth"), "model.depth"), obj);
    scenes::Rotation r = rotation(f, d, "model", obj);
    scenes::Material m = look(f, d, "model", "model", obj);
    obj["size"] = size;
    add_model(f, mi, size, c, r, m, "model", out.scene);
    out.objects.push_back(obj);
}

}  // namespace

const Registry<FamilyKind>& family_kinds() {
    static const Registry<FamilyKind> kinds({
        {"letters", "a string of stroke-font letters / digits as thin plates",
         with_placement(
             {{"height", 0.4, false}, {"stroke_width", 0.05, false}, {"spacing", 0.08, false}, {"length", 1, true}}),
         true, parse_letters, build_letters},
        {"patches", "planar rectangles, each with its own size, position and rotation",
         with_placement({{"count", 1, true}, {"width", 0.3, false}, {"height", 0.3, false}}), true, parse_patches,
         build_patches},
        // Spread over depth and laterally overlapping by default.
        {"composition", "objects (patch, box, sphere, letter) in depth order, nearer ones occluding farther ones",
         with_placement({{"count", 3, true}, {"size", 0.25, false}}, 0.9), true, parse_composition, build_composition},
        {"shelf", "the shelf scene kind with its dimensions drawn", params_of_kind("shelf"), false, parse_shelf,
         build_scene_kind},
        {"room", "the room scene kind with its dimensions drawn", params_of_kind("room"), false, parse_room,
         build_scene_kind},
        {"models", "glTF models from a folder, each placed with a drawn pose, scale and material",
         with_placement({{"size", 0.4, false}}), true, parse_models, build_models},
    });
    return kinds;
}

nlohmann::json FamilySpec::to_json() const {
    nlohmann::json j = {{"family", name}, {"weight", weight}};
    for (auto& [k, v] : params) j[k] = v.to_json();
    if (!strings.empty()) j["strings"] = strings;
    if (!charset.empty()) j["charset"] = charset;
    if (!kinds.empty()) j["kinds"] = kinds;
    if (family->placed) j["double_sided"] = double_sided;
    if (!models.empty()) {  // the models family
        nlohmann::json files = nlohmann::json::array();
        for (auto& m : models) files.push_back(fs::path(m.file).filename().string());
        j["models"] = files;
    }
    return j;
}

FamilySpec parse_family(ConfigNode& n, const std::string& base_dir) {
    FamilySpec f;
    f.where = n.where();
    f.name = n.require_string("family");
    f.family = family_kinds().find(f.name);
    if (!f.family)
        throw InputError(n.where("family"),
                         "unknown family \"" + f.name + "\" (known: " + family_kinds().names() + ")");
    f.weight = n.get_number("weight", 1.0);
    if (!(std::isfinite(f.weight) && f.weight > 0)) throw InputError(n.where("weight"), "must be positive");
    for (const FamilyParam& d : f.family->params) f.params[d.key] = parse_param(n, d.key, d.value, d.integer);
    if (f.family->placed) {
        require_within(f.p("albedo"), n.where("albedo"), 0, 1);
        require_within(f.p("metallic"), n.where("metallic"), 0, 1);
        require_within(f.p("roughness"), n.where("roughness"), 0, 1);
        for (const char* k : {"yaw_deg", "pitch_deg", "roll_deg"}) require_within(f.p(k), n.where(k), -360, 360);
        f.double_sided = n.get_bool("double_sided", true);
    }
    const double radius = f.family->parse(n, base_dir, f);  // bounding radius of the largest object
    if (f.family->placed) {
        double nearest = f.p("depth").min() - radius;
        if (nearest < kWallGap)
            throw InputError(n.where("depth"), "objects up to " + num(2 * radius) +
                                                   " m across cannot fit in front of the wall at depth " +
                                                   num(f.p("depth").min()) + " m (the nearest depth must be at least " +
                                                   num(radius + kWallGap) + " m)");
    }
    // The generators' own checks, at both ends of every range.
    for (bool high : {false, true}) {
        try {
            make_family_scene(f, Draw::extreme(high));
        } catch (const InputError& e) {
            throw InputError(
                f.where, std::string("with every parameter at its ") + (high ? "highest" : "lowest") + ": " + e.what());
        }
    }
    return f;
}

FamilyScene make_family_scene(const FamilySpec& f, const Draw& d) {
    FamilyScene out;
    out.scene.name = "dataset " + f.name;
    out.scene.generator = "nlos dataset (" + f.name + ")";
    out.objects = nlohmann::json::array();
    out.params = nlohmann::json::object();
    f.family->build(f, d, out);
    out.scene.name = "dataset " + f.name;
    out.scene.generator = "nlos dataset (" + f.name + ")";
    return out;
}

}  // namespace nlos::dataset

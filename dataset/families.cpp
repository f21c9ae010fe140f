#include "dataset/families.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "core/error.h"
#include "scenes/generators.h"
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

struct Def {
    const char* key;
    double value;
    bool integer;
};

const std::vector<Def> kPlacement = {{"x", 0, false},         {"y", 0, false},         {"depth", 0.8, false},
                                     {"yaw_deg", 0, false},   {"pitch_deg", 0, false}, {"roll_deg", 0, false},
                                     {"albedo", 0.8, false},  {"metallic", 0, false},  {"roughness", 1, false}};

std::vector<Def> defs_of(Family f) {
    switch (f) {
        case Family::Letters: return {{"height", 0.4, false}, {"stroke_width", 0.05, false}, {"spacing", 0.08, false}, {"length", 1, true}};
        case Family::Patches: return {{"count", 1, true}, {"width", 0.3, false}, {"height", 0.3, false}};
        case Family::Composition: return {{"count", 3, true}, {"size", 0.25, false}};
        case Family::Shelf: return {{"width", 1.2, false}, {"depth", 0.4, false}, {"front", 0.8, false}, {"floor_y", -1, false}, {"level_gap", 0.45, false}, {"levels", 4, true}};
        case Family::Room: return {{"width", 2.5, false}, {"height", 2.2, false}, {"floor_y", -1, false}, {"near", 0.5, false}, {"far", 2.5, false}};
        case Family::Models: return {{"size", 0.4, false}};
    }
    return {};
}
bool placed(Family f) { return f != Family::Shelf && f != Family::Room; }

const std::vector<std::string> kNames = {"letters", "patches", "composition", "shelf", "room", "models"};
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

}  // namespace

const std::vector<std::string>& family_names() { return kNames; }

nlohmann::json FamilySpec::to_json() const {
    nlohmann::json j = {{"family", name}, {"weight", weight}};
    for (auto& [k, v] : params) j[k] = v.to_json();
    if (!strings.empty()) j["strings"] = strings;
    if (!charset.empty()) j["charset"] = charset;
    if (!kinds.empty()) j["kinds"] = kinds;
    if (placed(family)) j["double_sided"] = double_sided;
    if (family == Family::Models) {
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
    auto it = std::find(kNames.begin(), kNames.end(), f.name);
    if (it == kNames.end()) {
        std::string all;
        for (auto& k : kNames) all += (all.empty() ? "" : ", ") + k;
        throw InputError(n.where("family"), "unknown family \"" + f.name + "\" (known: " + all + ")");
    }
    f.family = static_cast<Family>(it - kNames.begin());
    f.weight = n.get_number("weight", 1.0);
    if (!(std::isfinite(f.weight) && f.weight > 0)) throw InputError(n.where("weight"), "must be positive");
    std::vector<Def> defs = defs_of(f.family);
    if (placed(f.family)) defs.insert(defs.end(), kPlacement.begin(), kPlacement.end());
    if (f.family == Family::Composition) {  // spread over depth and laterally overlapping by default
        for (auto& d : defs)
            if (std::string(d.key) == "depth") d.value = 0.9;
    }
    for (const Def& d : defs) f.params[d.key] = parse_param(n, d.key, d.value, d.integer);

    auto pw = [&](const std::string& k) { return n.where(k); };
    if (placed(f.family)) {
        require_within(f.p("albedo"), pw("albedo"), 0, 1);
        require_within(f.p("metallic"), pw("metallic"), 0, 1);
        require_within(f.p("roughness"), pw("roughness"), 0, 1);
        for (const char* k : {"yaw_deg", "pitch_deg", "roll_deg"}) require_within(f.p(k), pw(k), -360, 360);
        f.double_sided = n.get_bool("double_sided", true);
    }
    double radius = 0;  // bounding radius of the largest object
    switch (f.family) {
        case Family::Letters: {
            if (n.has("strings")) {
                const auto& s = n.raw("strings");
                if (!s.is_array() || s.empty()) throw InputError(pw("strings"), "must be a non-empty list of strings");
                for (auto& e : s) {
                    if (!e.is_string() || e.get<std::string>().empty()) throw InputError(pw("strings"), "must be non-empty strings");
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
                        throw InputError(pw(f.strings.empty() ? "charset" : "strings"),
                                         std::string("no glyph for '") + c + "' (supported: " + scenes::supported_characters() + ")");
            require_within(f.p("length"), pw("length"), 1, 64);
            require_within(f.p("height"), pw("height"), 1e-3, 10);
            require_within(f.p("stroke_width"), pw("stroke_width"), 1e-4, 10);
            if (f.p("stroke_width").max() > 0.25 * f.p("height").min())
                throw InputError(pw("stroke_width"), "must be at most a quarter of the smallest height");
            require_within(f.p("spacing"), pw("spacing"), 0, 10);
            radius = letters_radius(f);
            break;
        }
        case Family::Patches:
            require_within(f.p("count"), pw("count"), 1, 64);
            require_within(f.p("width"), pw("width"), 1e-3, 10);
            require_within(f.p("height"), pw("height"), 1e-3, 10);
            radius = 0.5 * std::hypot(f.p("width").max(), f.p("height").max());
            break;
        case Family::Composition: {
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
            radius = kRadiusPerSize * f.p("size").max();
            break;
        }
        case Family::Shelf:
            require_within(f.p("levels"), pw("levels"), 1, 8);
            if (f.p("front").min() < kWallGap)
                throw InputError(pw("front"), "the shelf cannot fit in front of the wall: front must be at least " + num(kWallGap) + " m");
            break;
        case Family::Room:
            if (f.p("near").min() < kWallGap)
                throw InputError(pw("near"), "the room cannot fit in front of the wall: near must be at least " + num(kWallGap) + " m");
            if (f.p("far").min() - f.p("near").max() < 1.2)
                throw InputError(pw("far"), "must be at least 1.2 m beyond near for every draw (far.min - near.max >= 1.2)");
            break;
        case Family::Models: {
            std::string folder = n.require_string("folder");
            fs::path p(folder);
            if (p.is_relative() && !base_dir.empty()) p = fs::path(base_dir) / p;
            f.folder = p.string();
            if (!fs::is_directory(p)) throw InputError(pw("folder"), "\"" + f.folder + "\" is not a directory");
            load_models(f);
            if (f.models.empty()) throw InputError(pw("folder"), "\"" + f.folder + "\" holds no .gltf or .glb model");
            require_within(f.p("size"), pw("size"), 1e-3, 10);
            radius = kRadiusPerSize * f.p("size").max();
            break;
        }
    }
    if (placed(f.family)) {
        double nearest = f.p("depth").min() - radius;
        if (nearest < kWallGap)
            throw InputError(pw("depth"), "objects up to " + num(2 * radius) + " m across cannot fit in front of the wall at depth " +
                                              num(f.p("depth").min()) + " m (the nearest depth must be at least " +
                                              num(radius + kWallGap) + " m)");
    }
    // The generators' own checks, at both ends of every range.
    for (bool high : {false, true}) {
        try {
            make_family_scene(f, Draw::extreme(high));
        } catch (const InputError& e) {
            throw InputError(f.where, std::string("with every parameter at its ") + (high ? "highest" : "lowest") + ": " + e.what());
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
    switch (f.family) {
        case Family::Letters: {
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
            obj["size"] = {{"height", tp.height}, {"stroke_width", tp.stroke_width}, {"spacing", tp.spacing},
                           {"width", scenes::text_width(tp)}};
            out.objects.push_back(obj);
            break;
        }
        case Family::Patches: {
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
            break;
        }
        case Family::Composition: {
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
                out.objects.push_back(obj);
            }
            out.params["count"] = count;
            break;
        }
        case Family::Shelf: {
            scenes::ShelfParams sp;
            sp.width = d.value(f.p("width"), "width");
            sp.depth = d.value(f.p("depth"), "depth");
            sp.front = d.value(f.p("front"), "front");
            sp.floor_y = d.value(f.p("floor_y"), "floor_y");
            sp.level_gap = d.value(f.p("level_gap"), "level_gap");
            sp.levels = static_cast<int>(d.integer(f.p("levels"), "levels"));
            out.scene = scenes::shelf_scene(sp);
            out.params = {{"width", sp.width}, {"depth", sp.depth}, {"front", sp.front},
                          {"floor_y", sp.floor_y}, {"level_gap", sp.level_gap}, {"levels", sp.levels}};
            out.objects.push_back({{"kind", "shelf"}, {"params", out.params}});
            break;
        }
        case Family::Room: {
            scenes::RoomParams rp;
            rp.width = d.value(f.p("width"), "width");
            rp.height = d.value(f.p("height"), "height");
            rp.floor_y = d.value(f.p("floor_y"), "floor_y");
            rp.near = d.value(f.p("near"), "near");
            rp.far = d.value(f.p("far"), "far");
            out.scene = scenes::room_scene(rp);
            out.params = {{"width", rp.width}, {"height", rp.height}, {"floor_y", rp.floor_y}, {"near", rp.near}, {"far", rp.far}};
            out.objects.push_back({{"kind", "room"}, {"params", out.params}});
            break;
        }
        case Family::Models: {
            std::size_t mi = d.index(f.models.size(), "model");
            nlohmann::json obj = {{"kind", "model"}, {"model", fs::path(f.models[mi].file).filename().string()}};
            double size = d.value(f.p("size"), "model.size");
            Vec3 c = position(f, d, "model", d.value(f.p("depth"), "model.depth"), obj);
            scenes::Rotation r = rotation(f, d, "model", obj);
            scenes::Material m = look(f, d, "model", "model", obj);
            obj["size"] = size;
            add_model(f, mi, size, c, r, m, "model", out.scene);
            out.objects.push_back(obj);
            break;
        }
    }
    out.scene.name = "dataset " + f.name;
    out.scene.generator = "nlos dataset (" + f.name + ")";
    return out;
}

}  // namespace nlos::dataset

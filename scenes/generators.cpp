#include "scenes/generators.h"

#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "core/units.h"
#include "scenes/param_checks.h"
#include "scenes/stroke_font.h"

namespace nlos::scenes {

namespace {

const Vec3 kFront{0, 0, -1};  // local front normal: toward the wall

void check_rotation(const std::string& kind, const Rotation& r) {
    require_finite(kind, "yaw", r.yaw_deg);
    require_finite(kind, "pitch", r.pitch_deg);
    require_finite(kind, "roll", r.roll_deg);
}

// Places local plate coordinates (x right, y up, z = 0) in the world.
struct Placement {
    Mat3 r;
    Vec3 c;
    Vec3 operator()(double x, double y) const { return c + r * Vec3(x, y, 0); }
    Vec3 normal() const { return r * kFront; }
};

}  // namespace

Mesh make_patch(const PatchParams& p, const std::string& kind) {
    require_positive(kind, "width", p.width);
    require_positive(kind, "height", p.height);
    require_finite(kind, "center", p.center);
    check_rotation(kind, p.rotation);
    require_albedo(kind, "albedo", p.albedo);
    Placement at{p.rotation.matrix(), p.center};
    double hx = 0.5 * p.width, hy = 0.5 * p.height;
    Mesh m;
    m.name = p.name;
    m.material = diffuse(p.name + "_diffuse", p.albedo);
    m.add_quad(at(-hx, -hy), at(hx, -hy), at(hx, hy), at(-hx, hy), at.normal());
    return m;
}

SceneModel patch_scene(const PatchParams& p) {
    SceneModel s;
    s.name = "patch";
    s.meshes.push_back(make_patch(p));
    return s;
}

namespace {

struct GlyphMetrics {
    double scale;  // centreline box scale: glyph units to metres
    double pad;    // half stroke width
};

GlyphMetrics metrics(const TextParams& p) { return {p.height - p.stroke_width, 0.5 * p.stroke_width}; }

void check_text(const TextParams& p) {
    const std::string k = "text";
    if (p.text.empty()) throw InputError("scene text: text", "empty text");
    for (char c : p.text)
        if (!find_glyph(c))
            throw InputError("scene text: text", std::string("no glyph for character '") + c +
                                                     "' (supported: " + supported_characters() + ")");
    require_positive(k, "height", p.height);
    require_positive(k, "stroke_width", p.stroke_width);
    // Wider strokes close the counters of the glyphs (and the gap of the "i").
    if (p.stroke_width > 0.25 * p.height)
        throw InputError("scene text: stroke_width", "must be at most a quarter of the height");
    require_nonnegative(k, "spacing", p.spacing);
    require_finite(k, "center", p.center);
    check_rotation(k, p.rotation);
    require_albedo(k, "albedo", p.albedo);
}

}  // namespace

double text_width(const TextParams& p) {
    GlyphMetrics gm = metrics(p);
    double w = 0;
    for (std::size_t i = 0; i < p.text.size(); ++i) {
        const Glyph* g = find_glyph(p.text[i]);
        if (!g) return 0;
        w += g->width * gm.scale + 2 * gm.pad + (i ? p.spacing : 0);
    }
    return w;
}

SceneModel text_scene(const TextParams& p) {
    check_text(p);
    GlyphMetrics gm = metrics(p);
    FillStep step = fill_step(p.height, p.stroke_width);
    SceneModel s;
    s.name = "text " + p.text;
    Material mat = diffuse("letter_diffuse", p.albedo);
    // The text faces the wall and reads right from it: seen from the wall (looking along +z, y up)
    // the wall frame's +x points left, so the glyphs' own x (left to right) runs along -x.
    const Placement place{p.rotation.matrix(), p.center};
    auto at = [&](double x, double y) { return place(-x, y); };
    double x0 = -0.5 * text_width(p), y0 = -0.5 * p.height;
    for (std::size_t i = 0; i < p.text.size(); ++i) {
        const Glyph* g = find_glyph(p.text[i]);
        if (!g->strokes.empty()) {
            std::vector<std::vector<P2>> strokes = g->strokes;
            for (auto& st : strokes)
                for (auto& q : st) q = {x0 + gm.pad + q.x * gm.scale, y0 + gm.pad + q.y * gm.scale};
            Mesh m;
            m.name = "glyph_" + std::to_string(i) + "_" + std::string(1, p.text[i]);
            m.material = mat;
            for (const Trapezoid& t : fill_strokes(strokes, gm.pad, step.dy, step.tol)) {
                Vec3 a = at(t.xl0, t.y0), b = at(t.xr0, t.y0), c = at(t.xr1, t.y1), d = at(t.xl1, t.y1);
                double eps = 1e-9 * p.height;
                if (t.xr1 - t.xl1 <= eps)
                    m.add_triangle(a, b, c, place.normal());
                else if (t.xr0 - t.xl0 <= eps)
                    m.add_triangle(a, c, d, place.normal());
                else
                    m.add_quad(a, b, c, d, place.normal());
            }
            m.weld();
            s.meshes.push_back(std::move(m));
        }
        x0 += g->width * gm.scale + 2 * gm.pad + p.spacing;
    }
    if (s.meshes.empty()) throw InputError("scene text: text", "no visible characters");
    return s;
}

SceneModel bars_scene(const BarsParams& p) {
    const std::string k = "bars";
    if (p.widths.empty()) throw InputError("scene bars: widths", "no bar widths");
    for (double w : p.widths) require_positive(k, "widths", w);
    if (p.bars < 1) throw InputError("scene bars: bars", "need at least one bar per group");
    require_positive(k, "length", p.length);
    require_nonnegative(k, "group_gap", p.group_gap);
    require_finite(k, "center", p.center);
    check_rotation(k, p.rotation);
    require_albedo(k, "albedo", p.albedo);
    double total = 0;
    for (std::size_t g = 0; g < p.widths.size(); ++g) total += (2 * p.bars - 1) * p.widths[g] + (g ? p.group_gap : 0);
    Placement at{p.rotation.matrix(), p.center};
    SceneModel s;
    s.name = "bars";
    Material mat = diffuse("bar_diffuse", p.albedo);
    double x = -0.5 * total, hy = 0.5 * p.length;
    for (std::size_t g = 0; g < p.widths.size(); ++g) {
        double w = p.widths[g];
        Mesh m;
        char name[64];
        std::snprintf(name, sizeof name, "group_%zu_%gmm", g, w * 1000.0);
        m.name = name;
        m.material = mat;
        for (int b = 0; b < p.bars; ++b) {
            double xl = x + 2 * b * w, xr = xl + w;
            m.add_quad(at(xl, -hy), at(xr, -hy), at(xr, hy), at(xl, hy), at.normal());
        }
        s.meshes.push_back(std::move(m));
        x += (2 * p.bars - 1) * w + p.group_gap;
    }
    return s;
}

Vec3 hit_wall_plane(const Vec3& p, const Vec3& n) { return p + n * (-p.z / n.z); }

SceneModel three_patches_scene(const ThreePatchesParams& p) {
    const std::string k = "three_patches";
    require_positive(k, "size", p.size);
    require_finite(k, "tilt_deg", p.tilt_deg);
    if (std::abs(p.tilt_deg) >= 80)
        throw InputError("scene three_patches: tilt_deg", "must be within (-80, 80) degrees");
    require_finite(k, "offset", p.offset);
    require_positive(k, "depth", p.depth);
    require_positive(k, "depth_b", p.depth_b);
    require_positive(k, "aperture", p.aperture);
    require_albedo(k, "albedo", p.albedo);
    PatchParams a, b, c;
    a.width = a.height = b.width = b.height = c.width = c.height = p.size;
    a.albedo = b.albedo = c.albedo = p.albedo;
    a.rotation.yaw_deg = c.rotation.yaw_deg = p.tilt_deg;
    a.center = {p.offset, 0, p.depth};
    c.center = {-p.offset, 0, p.depth};
    b.center = {0, 0, p.depth_b};
    a.name = "patch_a";
    b.name = "patch_b";
    c.name = "patch_c";
    SceneModel s;
    s.name = "three_patches";
    for (auto* q : {&a, &b, &c}) s.meshes.push_back(make_patch(*q, k));
    double half = 0.5 * p.aperture;
    auto inside = [&](const Vec3& h) { return std::abs(h.x) <= half && std::abs(h.y) <= half; };
    const Mesh& ma = s.meshes[0];
    const Mesh& mc = s.meshes[2];
    for (std::size_t i = 0; i < ma.positions.size(); ++i) {
        if (ma.positions[i].z <= 0 || mc.positions[i].z <= 0)
            throw InputError("scene three_patches: depth", "patches a and c must lie entirely at z > 0");
        if (!inside(hit_wall_plane(ma.positions[i], ma.normals[i])))
            throw InputError("scene three_patches: offset", "a normal line of patch a misses the aperture");
        if (inside(hit_wall_plane(mc.positions[i], mc.normals[i])))
            throw InputError("scene three_patches: offset", "a normal line of patch c hits the aperture");
    }
    return s;
}

}  // namespace nlos::scenes

#include "scenes/generators.h"

#include <algorithm>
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

namespace {

const char* wall_param(WallShape s) {
    return s == WallShape::Step ? "wall_step" : s == WallShape::Cylinder ? "wall_radius" : "wall";
}

void check_wall(const RelayWallParams& p, const std::string& kind) {
    require_positive(kind, {{"wall_size", p.width}, {"wall_size", p.height}});
    if (p.shape == WallShape::Step) {
        if (!(std::isfinite(p.step) && p.step != 0))
            throw InputError(param_where(kind, "wall_step"), "must be a non-zero depth (m), got " + num(p.step));
        if (!(std::abs(p.step_x) < 0.5 * p.width))
            throw InputError(param_where(kind, "wall_step_x"),
                             "must lie inside the wall, |x| < " + num(0.5 * p.width) + ", got " + num(p.step_x));
    } else if (p.shape == WallShape::Cylinder) {
        if (!(std::isfinite(p.radius) && std::abs(p.radius) > 0.5 * p.width))
            throw InputError(param_where(kind, "wall_radius"), "|radius| must exceed half the wall width (" +
                                                                   num(0.5 * p.width) + " m), got " + num(p.radius));
        if (p.segments < 1 || p.segments > 4096)
            throw InputError(param_where(kind, "wall_segments"), "must be between 1 and 4096");
    }
}

// The cylinder's point and normal at angle theta (radius signed: positive convex).
void cylinder_at(const RelayWallParams& p, double theta, double y, Vec3& pos, Vec3& n) {
    double r = std::abs(p.radius), s = p.radius > 0 ? 1.0 : -1.0;
    pos = Vec3(r * std::sin(theta), y, s * r * (std::cos(theta) - 1));
    n = Vec3(s * std::sin(theta), 0, std::cos(theta));
}

double theta_max(const RelayWallParams& p) { return std::asin(0.5 * p.width / std::abs(p.radius)); }

}  // namespace

Mesh make_relay_wall(const RelayWallParams& p, const std::string& kind) {
    check_wall(p, kind);
    Mesh m;
    m.name = "relay_wall";
    m.material = diffuse("relay_wall_diffuse", 0.8, false);
    m.has_wall_frame = true;
    m.wall_frame.size_u = p.width;
    m.wall_frame.size_v = p.height;
    const double hx = 0.5 * p.width, hy = 0.5 * p.height;
    const Vec3 nz(0, 0, 1);
    switch (p.shape) {
        case WallShape::None: break;
        case WallShape::Plane: m.add_quad({-hx, -hy, 0}, {hx, -hy, 0}, {hx, hy, 0}, {-hx, hy, 0}, nz); break;
        case WallShape::Step: {
            const double x = p.step_x, d = p.step;
            m.add_quad({-hx, -hy, 0}, {x, -hy, 0}, {x, hy, 0}, {-hx, hy, 0}, nz);
            m.add_quad({x, -hy, d}, {hx, -hy, d}, {hx, hy, d}, {x, hy, d}, nz);
            // The riser faces the open side: -x when the far part stands out, +x when it is recessed.
            m.add_quad({x, -hy, 0}, {x, -hy, d}, {x, hy, d}, {x, hy, 0}, Vec3(d > 0 ? -1 : 1, 0, 0));
            break;
        }
        case WallShape::Cylinder: {
            const double tm = theta_max(p);
            for (int k = 0; k <= p.segments; ++k) {
                double th = -tm + 2 * tm * k / p.segments;
                for (double y : {-hy, hy}) {
                    Vec3 pos, n;
                    cylinder_at(p, th, y, pos, n);
                    m.positions.push_back(pos);
                    m.normals.push_back(n);
                }
            }
            for (std::uint32_t k = 0; k < static_cast<std::uint32_t>(p.segments); ++k) {
                // (k, bottom), (k + 1, bottom), (k + 1, top), (k, top): counter-clockwise from the front.
                std::uint32_t b0 = 2 * k, t0 = 2 * k + 1, b1 = 2 * k + 2, t1 = 2 * k + 3;
                for (std::uint32_t i : {b0, b1, t1, b0, t1, t0}) m.indices.push_back(i);
            }
            break;
        }
    }
    return m;
}

double relay_wall_z(const RelayWallParams& p, double x) {
    switch (p.shape) {
        case WallShape::None:
        case WallShape::Plane: return 0;
        case WallShape::Step: return x < p.step_x ? 0 : x > p.step_x ? p.step : std::max(0.0, p.step);
        case WallShape::Cylinder: {
            // The facet under x: linear between its end points.
            const double tm = theta_max(p), r = std::abs(p.radius);
            double th = std::asin(std::clamp(x / r, -1.0, 1.0));
            int k = static_cast<int>(std::floor((th + tm) / (2 * tm) * p.segments));
            k = std::clamp(k, 0, p.segments - 1);
            Vec3 a, b, n;
            cylinder_at(p, -tm + 2 * tm * k / p.segments, 0, a, n);
            cylinder_at(p, -tm + 2 * tm * (k + 1) / p.segments, 0, b, n);
            double t = (b.x - a.x) != 0 ? (x - a.x) / (b.x - a.x) : 0;
            return a.z + t * (b.z - a.z);
        }
    }
    return 0;
}

void add_relay_wall(SceneModel& s, const RelayWallParams& p, const std::string& kind) {
    if (p.shape == WallShape::None) return;
    Mesh wall = make_relay_wall(p, kind);
    for (const Mesh& m : s.meshes)
        for (const Vec3& q : m.positions) {
            if (std::abs(q.x) > 0.5 * p.width || std::abs(q.y) > 0.5 * p.height) continue;
            double z = relay_wall_z(p, q.x);
            if (!(q.z > z))
                throw InputError(param_where(kind, wall_param(p.shape)),
                                 "the wall (z = " + num(z) + " at x = " + num(q.x) + ") does not lie behind " + m.name +
                                     " (a vertex at z = " + num(q.z) + ")");
        }
    s.meshes.push_back(std::move(wall));
}

}  // namespace nlos::scenes

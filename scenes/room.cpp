// Room and shelf scenes, and the closed solids (box, sphere) they use.
#include <cmath>

#include "core/error.h"
#include "core/units.h"
#include "scenes/generators.h"
#include "scenes/param_checks.h"

namespace nlos::scenes {

Mesh make_box(const std::string& name, const Vec3& c, const Vec3& size, const Material& m) {
    Mesh box;
    box.name = name;
    box.material = m;
    Vec3 h = size * 0.5;
    for (int axis = 0; axis < 3; ++axis)
        for (int sign : {-1, 1}) {
            Vec3 n;
            n[axis] = sign;
            int u = (axis + 1) % 3, v = (axis + 2) % 3;
            auto corner = [&](double su, double sv) {
                Vec3 p = c;
                p[axis] += sign * h[axis];
                p[u] += su * h[u];
                p[v] += sv * h[v];
                return p;
            };
            box.add_quad(corner(-1, -1), corner(1, -1), corner(1, 1), corner(-1, 1), n);
        }
    return box;
}

Mesh make_sphere(const std::string& name, const Vec3& c, double radius, int rings, const Material& m) {
    Mesh s;
    s.name = name;
    s.material = m;
    int segs = 2 * rings;
    for (int i = 0; i <= rings; ++i)
        for (int j = 0; j <= segs; ++j) {
            double th = kPi * i / rings, ph = 2 * kPi * j / segs;
            Vec3 n(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph));
            s.positions.push_back(c + n * radius);
            s.normals.push_back(n);
        }
    auto id = [&](int i, int j) { return static_cast<std::uint32_t>(i * (segs + 1) + j); };
    auto tri = [&](std::uint32_t a, std::uint32_t b, std::uint32_t d) {
        const Vec3 &pa = s.positions[a], &pb = s.positions[b], &pd = s.positions[d];
        Vec3 g = cross(pb - pa, pd - pa);
        if (length(g) <= 1e-14 * radius * radius) return;  // the collapsed triangles at the poles
        if (dot(g, (pa + pb + pd) * (1.0 / 3) - c) < 0) std::swap(b, d);
        s.indices.insert(s.indices.end(), {a, b, d});
    };
    for (int i = 0; i < rings; ++i)
        for (int j = 0; j < segs; ++j) {
            tri(id(i, j), id(i + 1, j), id(i + 1, j + 1));
            tri(id(i, j), id(i + 1, j + 1), id(i, j + 1));
        }
    return s;
}

namespace {

Material glossy(const std::string& name, double albedo, double metallic, double roughness, bool two_sided) {
    Material m = diffuse(name, albedo, two_sided);
    m.metallic = metallic;
    m.roughness = roughness;
    return m;
}

// An axis-aligned rectangle in the plane `axis` = value, spanning [lo, hi] on the other two axes.
Mesh plane_rect(const std::string& name, int axis, double value, const Vec3& lo, const Vec3& hi, const Vec3& normal,
                const Material& m) {
    int u = (axis + 1) % 3, v = (axis + 2) % 3;
    auto p = [&](double a, double b) {
        Vec3 q;
        q[axis] = value;
        q[u] = a;
        q[v] = b;
        return q;
    };
    Mesh r;
    r.name = name;
    r.material = m;
    r.add_quad(p(lo[u], lo[v]), p(hi[u], lo[v]), p(hi[u], hi[v]), p(lo[u], hi[v]), normal);
    return r;
}

}  // namespace

SceneModel room_scene(const RoomParams& p) {
    const std::string k = "room";
    require_positive(k, {{"width", p.width}, {"height", p.height}});
    require_finite(k, "floor_y", p.floor_y);
    require_positive(k, {{"near", p.near}, {"far", p.far}});
    // The furnishings below need about 1.2 m of depth and 1.5 m of width.
    if (p.far - p.near < 1.2) throw InputError("scene room: far", "must be at least 1.2 m beyond near");
    if (p.width < 1.5) throw InputError("scene room: width", "must be at least 1.5 m");
    if (p.height < 1.2) throw InputError("scene room: height", "must be at least 1.2 m");
    double w = 0.5 * p.width, y0 = p.floor_y, y1 = p.floor_y + p.height, D = p.far - p.near;
    auto z = [&](double f) { return p.near + f * D; };
    SceneModel s;
    s.name = "room";
    s.meshes.push_back(
        plane_rect("floor", 1, y0, {-w, 0, p.near}, {w, 0, p.far}, {0, 1, 0}, diffuse("floor_diffuse", 0.5)));
    s.meshes.push_back(
        plane_rect("back_wall", 2, p.far, {-w, y0, 0}, {w, y1, 0}, {0, 0, -1}, diffuse("back_wall_diffuse", 0.6)));
    s.meshes.push_back(
        plane_rect("left_wall", 0, -w, {0, y0, p.near}, {0, y1, p.far}, {1, 0, 0}, diffuse("left_wall_diffuse", 0.6)));
    s.meshes.push_back(plane_rect("right_wall", 0, w, {0, y0, p.near}, {0, y1, p.far}, {-1, 0, 0},
                                  diffuse("right_wall_diffuse", 0.4)));

    PatchParams target;
    target.name = "near_target";
    target.width = target.height = 0.25;
    target.center = {0.35, 0.35, p.near};
    target.albedo = 0.9;
    s.meshes.push_back(make_patch(target, k));

    // A dark board standing on the floor, hiding the lower part of the box behind it.
    PatchParams occ;
    occ.name = "occluder";
    occ.width = 0.5;
    occ.height = 0.7;
    occ.center = {-0.35, y0 + 0.35, z(0.25)};
    occ.albedo = 0.25;
    if (p.occluder) s.meshes.push_back(make_patch(occ, k));
    s.meshes.push_back(make_box("box", {-0.35, y0 + 0.2, z(0.5)}, {0.4, 0.4, 0.4}, diffuse("box_diffuse", 0.8, false)));
    s.meshes.push_back(
        make_sphere("sphere", {0.45, y0 + 0.25, z(0.4)}, 0.25, 16, glossy("sphere_glossy", 0.7, 0.5, 0.4, false)));
    Mesh panel = make_patch(
        [&] {
            PatchParams q;
            q.name = "glossy_panel";
            q.width = 0.6;
            q.height = 0.6;
            q.center = {0.3, 0.1, z(0.75)};
            q.rotation.yaw_deg = -20;
            return q;
        }(),
        k);
    panel.material = glossy("glossy_panel_metal", 0.9, 1.0, 0.3, true);
    s.meshes.push_back(std::move(panel));
    return s;
}

SceneModel shelf_scene(const ShelfParams& p) {
    const std::string k = "shelf";
    require_positive(k, {{"width", p.width}, {"depth", p.depth}, {"front", p.front}});
    require_finite(k, "floor_y", p.floor_y);
    require_positive(k, "level_gap", p.level_gap);
    if (p.levels < 1 || p.levels > 8) throw InputError("scene shelf: levels", "must be between 1 and 8");
    // Objects of up to 0.25 m stand on each board and are spread over its width and depth.
    if (p.level_gap < 0.3) throw InputError("scene shelf: level_gap", "must be at least 0.3 m");
    if (p.width < 0.8) throw InputError("scene shelf: width", "must be at least 0.8 m");
    if (p.depth < 0.2) throw InputError("scene shelf: depth", "must be at least 0.2 m");
    double w = 0.5 * p.width, z0 = p.front, z1 = p.front + p.depth;
    double top = p.floor_y + p.levels * p.level_gap;
    SceneModel s;
    s.name = "shelf";
    Material wood = diffuse("shelf_diffuse", 0.5);
    s.meshes.push_back(plane_rect("shelf_back", 2, z1, {-w, p.floor_y, 0}, {w, top, 0}, {0, 0, -1}, wood));
    s.meshes.push_back(plane_rect("shelf_left", 0, -w, {0, p.floor_y, z0}, {0, top, z1}, {1, 0, 0}, wood));
    s.meshes.push_back(plane_rect("shelf_right", 0, w, {0, p.floor_y, z0}, {0, top, z1}, {-1, 0, 0}, wood));
    const double albedos[3] = {0.9, 0.6, 0.3};
    for (int i = 0; i < p.levels; ++i) {
        double y = p.floor_y + i * p.level_gap;
        std::string lv = std::to_string(i);
        s.meshes.push_back(plane_rect("board_" + lv, 1, y, {-w, 0, z0}, {w, 0, z1}, {0, 1, 0}, wood));
        // A box near the back, a plate near the front, each at its own depth and height.
        double bs = 0.16 + 0.02 * (i % 3);
        double bx = -w + 0.15 + (p.width - 0.3) * ((i * 0.37) - std::floor(i * 0.37));
        double bz = z0 + p.depth * (0.55 + 0.15 * (i % 2));
        bz = std::min(bz, z1 - 0.5 * bs - 0.01);
        s.meshes.push_back(make_box("box_" + lv, {bx, y + 0.5 * bs, bz}, {bs, bs, bs},
                                    diffuse("box_" + lv + "_diffuse", albedos[i % 3], false)));
        PatchParams plate;
        plate.name = "plate_" + lv;
        plate.width = 0.2;
        plate.height = 0.22;
        plate.center = {bx > 0 ? bx - 0.3 : bx + 0.3, y + 0.12, z0 + p.depth * (0.1 + 0.1 * (i % 3))};
        plate.rotation.yaw_deg = (i % 2 ? 15 : -15);
        plate.albedo = albedos[(i + 1) % 3];
        s.meshes.push_back(make_patch(plate, k));
    }
    return s;
}

}  // namespace nlos::scenes

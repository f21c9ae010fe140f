// The parametric scenes: letter plates fill exactly the stroked shape (no overlaps, analytic
// areas), stay in their boxes, the three-patches geometry has the property Fig. 1.2 needs, the
// room spans its depth range, and bad parameters are InputErrors.
#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <random>
#include <string>

#include "core/error.h"
#include "scenes/generators.h"
#include "scenes/gltf_writer.h"
#include "scenes/scene_kinds.h"
#include "scenes/stroke_font.h"

using namespace nlos;
using namespace nlos::scenes;

namespace {

double fill_area(const std::vector<Trapezoid>& ts) {
    double a = 0;
    for (auto& t : ts) a += t.area();
    return a;
}

// Barycentric point-in-triangle test in the plane with normal n.
bool inside(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& n) {
    double s0 = dot(cross(b - a, p - a), n), s1 = dot(cross(c - b, p - b), n), s2 = dot(cross(a - c, p - c), n);
    return (s0 > 0 && s1 > 0 && s2 > 0) || (s0 < 0 && s1 < 0 && s2 < 0);
}

// Largest number of triangles of the scene covering one of `n` random points of its bounding box
// (for a plate in a plane z = const).
int max_cover(const SceneModel& s, int n, unsigned seed) {
    Bounds b = bounds_of(s);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> ux(b.lo.x, b.hi.x), uy(b.lo.y, b.hi.y);
    int worst = 0;
    for (int i = 0; i < n; ++i) {
        Vec3 p(ux(rng), uy(rng), b.lo.z);
        int cover = 0;
        for (auto& m : s.meshes)
            for (std::size_t t = 0; t < m.indices.size(); t += 3)
                cover += inside(p, m.positions[m.indices[t]], m.positions[m.indices[t + 1]],
                                m.positions[m.indices[t + 2]], {0, 0, 1});
        worst = std::max(worst, cover);
    }
    return worst;
}

}  // namespace

TEST_CASE("stroke filling reproduces analytic capsule areas and counts crossings once", "[scenes][font]") {
    // The text generator's resolution for 0.5 m letters with 6 cm strokes. The filled boundary
    // stays within tol + dy^2 / (8 r) of the true one (scenes/stroke_font.h), so the area error is
    // bounded by the perimeter times that.
    double r = 0.03;
    FillStep st = fill_step(0.5, 2 * r);
    auto bound = [&](double perimeter) { return perimeter * (st.tol + st.dy * st.dy / (8 * r)); };
    auto area_of = [&](const std::vector<std::vector<P2>>& s) { return fill_area(fill_strokes(s, r, st.dy, st.tol)); };
    SECTION("dot") { CHECK(std::abs(area_of({{{0.1, 0.2}}}) - M_PI * r * r) <= bound(2 * M_PI * r)); }
    SECTION("oblique segment") {
        double L = 0.4, a = 0.6;
        double area = area_of({{{0, 0}, {L * std::cos(a), L * std::sin(a)}}});
        CHECK(std::abs(area - (2 * r * L + M_PI * r * r)) <= bound(2 * L + 2 * M_PI * r));
    }
    SECTION("two segments crossing at right angles: the square where they cross counts once") {
        double L = 0.4 * std::sqrt(2.0);
        double area = area_of({{{-0.2, -0.2}, {0.2, 0.2}}, {{-0.2, 0.2}, {0.2, -0.2}}});
        double exact = 2 * (2 * r * L + M_PI * r * r) - 4 * r * r;
        CHECK(std::abs(area - exact) <= bound(4 * L + 4 * M_PI * r));
        CHECK(area < 2 * (2 * r * L + M_PI * r * r) - 3 * r * r);  // not the sum of the two capsules
    }
    SECTION("a right-angle polyline: the joint is filled once") {
        // Capsules c1 around (0,0)-(L,0) and c2 around (L,0)-(L,L) intersect in the joint disk
        // plus the square [L-r, L] x [0, r], which shares a quarter disk with it:
        // |c1 u c2| = 2 (2 r L + pi r^2) - (pi r^2 + r^2 - pi r^2 / 4).
        double L = 0.3;
        double area = area_of({{{0, 0}, {L, 0}, {L, L}}});
        double exact = 2 * (2 * r * L + M_PI * r * r) - (M_PI * r * r + r * r - 0.25 * M_PI * r * r);
        CHECK(std::abs(area - exact) <= bound(4 * L + 2 * M_PI * r));
    }
}

TEST_CASE("letters are plates inside their box with positive, non-overlapping area", "[scenes][font]") {
    TextParams p;
    p.height = 0.5;
    p.stroke_width = 0.06;
    p.center = {0.1, 0.05, 0.9};
    for (const char* text : {"4", "44i", "NLOS", "S", "ABCDEFGHIJKLM", "NOPQRSTUVWXYZ", "0123456789"}) {
        INFO(text);
        p.text = text;
        SceneModel s = text_scene(p);
        Bounds b = bounds_of(s);
        double w = text_width(p);
        // Round caps of radius w/2 around centrelines inset by w/2: the box is reached, never left.
        CHECK(b.lo.y >= p.center.y - 0.5 * p.height - 1e-12);
        CHECK(b.hi.y <= p.center.y + 0.5 * p.height + 1e-12);
        CHECK(b.hi.y - b.lo.y > 0.99 * p.height);
        CHECK(b.lo.x >= p.center.x - 0.5 * w - 1e-12);
        CHECK(b.hi.x <= p.center.x + 0.5 * w + 1e-12);
        CHECK(b.lo.z == Approx(0.9));
        CHECK(b.hi.z == Approx(0.9));
        for (auto& m : s.meshes) {
            CHECK(m.area() > 0.2 * p.stroke_width * p.height);  // every glyph has at least one long stroke
            CHECK(m.area() < (b.hi.x - b.lo.x) * p.height);
            for (auto i : m.indices) REQUIRE(i < m.positions.size());
            for (auto& n : m.normals) CHECK(length(n - Vec3(0, 0, -1)) < 1e-12);
            CHECK(m.material.double_sided);
        }
    }
    // No point of the plane is covered twice (crossing strokes of "4", "X", "8" are filled once).
    for (const char* text : {"4", "X8", "NLOS"}) {
        p.text = text;
        CHECK(max_cover(text_scene(p), 4000, 7) == 1);
    }
}

TEST_CASE("the letter I has the stroke's analytic area", "[scenes][font]") {
    TextParams p;
    p.text = "I";
    p.height = 0.4;
    p.stroke_width = 0.05;
    SceneModel s = text_scene(p);
    double L = p.height - p.stroke_width, r = 0.5 * p.stroke_width;
    FillStep st = fill_step(p.height, p.stroke_width);
    // Boundary error bound of scenes/stroke_font.h times the capsule's perimeter.
    double bound = (2 * L + 2 * M_PI * r) * (st.tol + st.dy * st.dy / (8 * r));
    CHECK(std::abs(s.area() - (2 * r * L + M_PI * r * r)) <= bound);
    CHECK(bound < 0.003 * s.area());
    CHECK(text_width(p) == Approx(p.stroke_width));
}

TEST_CASE("rotated letters lie in the rotated plane and face along the rotated -z", "[scenes][font]") {
    TextParams p;
    p.text = "S";
    p.rotation = {40, 15, -5};
    p.center = {0, 0.1, 1.0};
    SceneModel s = text_scene(p);
    Vec3 n = p.rotation.matrix() * Vec3(0, 0, -1);
    for (auto& m : s.meshes) {
        for (auto& q : m.positions) CHECK(std::abs(dot(q - p.center, n)) < 1e-12);
        for (auto& nn : m.normals) CHECK(length(nn - n) < 1e-12);
    }
    // Area is invariant under rotation.
    TextParams flat = p;
    flat.rotation = {};
    CHECK(s.area() == Approx(text_scene(flat).area()).epsilon(1e-9));
}

TEST_CASE("bar chart groups have bars and gaps of their width", "[scenes][bars]") {
    BarsParams p;
    SceneModel s = bars_scene(p);
    REQUIRE(s.meshes.size() == p.widths.size());
    double total = 0;
    for (std::size_t g = 0; g < p.widths.size(); ++g) {
        const Mesh& m = s.meshes[g];
        double w = p.widths[g];
        CHECK(m.area() == Approx(p.bars * w * p.length));
        Bounds b = bounds_of(m);
        CHECK(b.hi.x - b.lo.x == Approx((2 * p.bars - 1) * w));
        CHECK(b.hi.y - b.lo.y == Approx(p.length));
        if (g) {
            Bounds prev = bounds_of(s.meshes[g - 1]);
            CHECK(b.lo.x - prev.hi.x == Approx(p.group_gap));
            CHECK(w < p.widths[g - 1]);
        }
        total += (2 * p.bars - 1) * w + (g ? p.group_gap : 0);
    }
    Bounds all = bounds_of(s);
    CHECK(all.lo.x == Approx(-0.5 * total));
    CHECK(all.hi.x == Approx(0.5 * total));
}

TEST_CASE("three patches: a and c parallel, a's normal lines reach the aperture, c's miss", "[scenes][three]") {
    ThreePatchesParams p;
    SceneModel s = three_patches_scene(p);
    REQUIRE(s.meshes.size() == 3);
    const Mesh &a = s.meshes[0], &b = s.meshes[1], &c = s.meshes[2];
    CHECK(a.name == "patch_a");
    CHECK(b.name == "patch_b");
    CHECK(c.name == "patch_c");
    CHECK(length(a.normals[0] - c.normals[0]) < 1e-12);
    CHECK(length(b.normals[0] - Vec3(0, 0, -1)) < 1e-12);
    double half = 0.5 * p.aperture;
    auto hit = [](const Vec3& q, const Vec3& n) {
        double t = -q.z / n.z;
        return q + n * t;
    };
    // The centre's normal line and every corner's.
    auto centre = [](const Mesh& m) {
        Vec3 c;
        for (auto& q : m.positions) c += q * 0.25;
        return c;
    };
    Vec3 ha = hit(centre(a), a.normals[0]), hc = hit(centre(c), c.normals[0]);
    CHECK(std::abs(ha.x) < half);
    CHECK(std::abs(ha.y) < half);
    CHECK(std::abs(hc.x) > half);
    for (std::size_t k = 0; k < 4; ++k) {
        Vec3 qa = hit(a.positions[k], a.normals[k]), qc = hit(c.positions[k], c.normals[k]);
        CHECK((std::abs(qa.x) <= half && std::abs(qa.y) <= half));
        CHECK(!(std::abs(qc.x) <= half && std::abs(qc.y) <= half));
        CHECK(a.normals[k].z < 0);  // facing the wall
    }
    // Fig. 1.2 geometry as documented: tilt 30 deg, a at +0.35, c at -0.35, depth 0.7; b at 1.0.
    CHECK(centre(a).x == Approx(0.35));
    CHECK(centre(c).x == Approx(-0.35));
    CHECK(centre(b).z == Approx(1.0));
    // Parameters under which c's normals would reach the aperture are refused.
    ThreePatchesParams q = p;
    q.offset = 0.1;
    CHECK_THROWS_AS(three_patches_scene(q), InputError);
    q = p;
    q.aperture = 2.5;
    CHECK_THROWS_AS(three_patches_scene(q), InputError);
}

TEST_CASE("the room spans 0.5-2.5 m of depth with an occluder and several materials", "[scenes][room]") {
    SceneModel s = room_scene(RoomParams{});
    Bounds b = bounds_of(s);
    CHECK(b.lo.z == Approx(0.5));
    CHECK(b.hi.z == Approx(2.5));
    const Mesh* occ = nullptr;
    const Mesh* box = nullptr;
    std::vector<double> albedos;
    int glossy = 0;
    for (auto& m : s.meshes) {
        for (auto i : m.indices) REQUIRE(i < m.positions.size());
        if (m.name == "occluder") occ = &m;
        if (m.name == "box") box = &m;
        if (m.material.metallic > 0)
            ++glossy;
        else
            albedos.push_back(m.material.base_color.x);
        CHECK(m.area() > 0);
    }
    REQUIRE(occ);
    REQUIRE(box);
    CHECK(glossy >= 1);
    std::sort(albedos.begin(), albedos.end());
    CHECK(std::unique(albedos.begin(), albedos.end()) - albedos.begin() >= 3);
    // The occluder blocks the straight line from the wall point in front of the box to the box's
    // centre: the line crosses the occluder's plane inside its rectangle.
    Bounds bb = bounds_of(*box), ob = bounds_of(*occ);
    Vec3 bc = (bb.lo + bb.hi) * 0.5, w(bc.x, bc.y, 0);
    double t = ob.lo.z / bc.z;
    Vec3 x = w + (bc - w) * t;
    CHECK(ob.lo.z < bb.lo.z);
    CHECK((x.x > ob.lo.x && x.x < ob.hi.x && x.y > ob.lo.y && x.y < ob.hi.y));
    // The closed box faces outward: every face normal points away from the box centre.
    for (std::size_t k = 0; k < box->positions.size(); ++k) CHECK(dot(box->normals[k], box->positions[k] - bc) > 0);
}

TEST_CASE("room occluder=0 is the same room without the occluder", "[scenes][room]") {
    RoomParams without;
    without.occluder = false;
    SceneModel a = room_scene(RoomParams{}), b = room_scene(without);
    REQUIRE(a.meshes.size() == b.meshes.size() + 1);
    // Every other mesh is unchanged, vertex for vertex, in the same order.
    std::size_t j = 0;
    for (auto& m : a.meshes) {
        if (m.name == "occluder") continue;
        REQUIRE(j < b.meshes.size());
        const Mesh& n = b.meshes[j++];
        CHECK(n.name == m.name);
        CHECK(n.positions.size() == m.positions.size());
        CHECK(n.indices == m.indices);
        CHECK(n.material.base_color.x == m.material.base_color.x);
    }
    for (auto& m : b.meshes) CHECK(m.name != "occluder");
    // Through the registry: the parameter is a 0/1 switch, default 1.
    auto count = [](const SceneModel& s) {
        return std::count_if(s.meshes.begin(), s.meshes.end(), [](const Mesh& m) { return m.name == "occluder"; });
    };
    CHECK(count(build_scene("room", {})) == 1);
    CHECK(count(build_scene("room", {{"occluder", "1"}})) == 1);
    CHECK(count(build_scene("room", {{"occluder", "0"}})) == 0);
    CHECK_THROWS_AS(build_scene("room", {{"occluder", "2"}}), InputError);
    CHECK_THROWS_AS(build_scene("room", {{"occluder", "0.5"}}), InputError);
}

TEST_CASE("shelf objects sit at several depths within the unit", "[scenes][shelf]") {
    ShelfParams p;
    SceneModel s = shelf_scene(p);
    Bounds b = bounds_of(s);
    CHECK(b.lo.z == Approx(p.front));
    CHECK(b.hi.z == Approx(p.front + p.depth));
    std::vector<double> depths;
    for (auto& m : s.meshes)
        if (m.name.rfind("box_", 0) == 0 || m.name.rfind("plate_", 0) == 0) {
            Bounds mb = bounds_of(m);
            CHECK(mb.lo.z >= p.front - 1e-12);
            CHECK(mb.hi.z <= p.front + p.depth + 1e-12);
            depths.push_back(std::round(100 * 0.5 * (mb.lo.z + mb.hi.z)));
        }
    std::sort(depths.begin(), depths.end());
    CHECK(std::unique(depths.begin(), depths.end()) - depths.begin() >= 3);
}

TEST_CASE("bad scene parameters are InputErrors", "[scenes][errors]") {
    PatchParams p;
    p.width = -0.2;
    CHECK_THROWS_AS(make_patch(p), InputError);
    p = {};
    p.height = 0;
    CHECK_THROWS_AS(make_patch(p), InputError);
    p = {};
    p.albedo = 1.5;
    CHECK_THROWS_AS(make_patch(p), InputError);
    p = {};
    p.center = {0, NAN, 1};
    CHECK_THROWS_AS(make_patch(p), InputError);
    TextParams t;
    t.text = "4#";
    CHECK_THROWS_AS(text_scene(t), InputError);
    t.text = "a";
    CHECK_THROWS_AS(text_scene(t), InputError);
    t.text = "";
    CHECK_THROWS_AS(text_scene(t), InputError);
    t.text = " ";
    CHECK_THROWS_AS(text_scene(t), InputError);
    t = {};
    t.stroke_width = 0.2;  // > height / 4
    CHECK_THROWS_AS(text_scene(t), InputError);
    t = {};
    t.height = -1;
    CHECK_THROWS_AS(text_scene(t), InputError);
    BarsParams bp;
    bp.widths = {};
    CHECK_THROWS_AS(bars_scene(bp), InputError);
    bp = {};
    bp.widths = {0.05, -0.01};
    CHECK_THROWS_AS(bars_scene(bp), InputError);
    bp = {};
    bp.bars = 0;
    CHECK_THROWS_AS(bars_scene(bp), InputError);
    RoomParams rp;
    rp.far = 1.0;
    CHECK_THROWS_AS(room_scene(rp), InputError);

    CHECK_THROWS_AS(build_scene("teapot", {}), InputError);
    CHECK_THROWS_AS(build_scene("patch", {{"widht", "0.2"}}), InputError);
    CHECK_THROWS_AS(build_scene("patch", {{"width", "abc"}}), InputError);
    CHECK_THROWS_AS(build_scene("patch", {{"width", "0.2m"}}), InputError);
    CHECK_THROWS_AS(build_scene("patch", {{"width", "-1"}}), InputError);
    CHECK_THROWS_AS(build_scene("patch", {{"center", "1,2"}}), InputError);
    CHECK_THROWS_AS(build_scene("patch", {{"yaw", "nan"}}), InputError);
    CHECK_THROWS_AS(build_scene("bars", {{"bars", "2.5"}}), InputError);
    CHECK_THROWS_AS(build_scene("text", {{"text", "nlos"}}), InputError);
    try {
        build_scene("patch", {{"width", "-1"}});
    } catch (const InputError& e) { CHECK(std::string(e.what()).find("width") != std::string::npos); }
}

TEST_CASE("build_scene applies defaults and the given values", "[scenes][kinds]") {
    SceneModel s = build_scene("patch", {{"width", "0.5"}, {"center", "0.1,0.2,1.5"}, {"yaw", "90"}});
    REQUIRE(s.meshes.size() == 1);
    CHECK(s.area() == Approx(0.5 * 0.2));
    Bounds b = bounds_of(s);
    CHECK(b.lo.z == Approx(1.5 - 0.25));
    CHECK(b.hi.z == Approx(1.5 + 0.25));
    CHECK(s.meshes[0].normals[0].x == Approx(-1));
    for (auto& k : scene_kinds()) {
        INFO(k.name);
        SceneModel d = build_scene(k.name, {});
        CHECK(!d.meshes.empty());
        CHECK(d.area() > 0);
    }
}

TEST_CASE("each kind's defaults are its generator struct's", "[scenes][kinds]") {
    // The ParamSpecs quote the structs' defaults: a kind built from no parameters is the scene of a
    // default-constructed struct, byte for byte.
    auto same = [](const std::string& kind, SceneModel direct) {
        INFO(kind);
        SceneModel built = build_scene(kind, {});
        direct.generator = built.generator;
        CHECK(gltf_json(built) == gltf_json(direct));
    };
    same("patch", patch_scene(PatchParams{}));
    same("text", text_scene(TextParams{}));
    same("bars", bars_scene(BarsParams{}));
    same("three_patches", three_patches_scene(ThreePatchesParams{}));
    same("room", room_scene(RoomParams{}));
    same("shelf", shelf_scene(ShelfParams{}));
}

TEST_CASE("relay walls: steps and cylinder sections where the generator says", "[scenes][wall]") {
    RelayWallParams w;
    w.width = 1.0;
    w.height = 0.8;
    SECTION("step") {
        w.shape = WallShape::Step;
        for (double d : {0.15, -0.1}) {
            w.step = d;
            w.step_x = 0.1;
            Mesh m = make_relay_wall(w, "patch");
            CHECK(m.name == "relay_wall");
            REQUIRE(m.has_wall_frame);
            CHECK(m.wall_frame.size_u == 1.0);
            CHECK(m.wall_frame.size_v == 0.8);
            CHECK_FALSE(m.material.double_sided);
            REQUIRE(m.triangle_count() == 6);
            CHECK(m.area() == Approx(1.0 * 0.8 + std::abs(d) * 0.8));
            for (std::size_t i = 0; i < m.positions.size(); ++i) {
                const Vec3 &p = m.positions[i], &n = m.normals[i];
                if (n.z == 1) {
                    // A level: z = 0 left of the edge, z = d right of it.
                    CHECK(((p.z == 0 && p.x <= 0.1) || (p.z == d && p.x >= 0.1)));
                } else {
                    // The riser faces the open side: -x when the right part stands out.
                    CHECK(p.x == 0.1);
                    CHECK(n.x == (d > 0 ? -1.0 : 1.0));
                }
            }
            CHECK(relay_wall_z(w, -0.3) == 0.0);
            CHECK(relay_wall_z(w, 0.3) == d);
        }
    }
    SECTION("cylinder") {
        w.shape = WallShape::Cylinder;
        w.segments = 16;
        for (double r : {0.7, -0.9}) {
            w.radius = r;
            Mesh m = make_relay_wall(w, "patch");
            REQUIRE(m.triangle_count() == 32);
            const Vec3 axis(0, 0, -r);  // the axis: along y through (0, 0, -r)
            double tm = std::asin(0.5 / std::abs(r));
            for (std::size_t i = 0; i < m.positions.size(); ++i) {
                Vec3 q = m.positions[i] - axis;
                q.y = 0;
                CHECK(length(q) == Approx(std::abs(r)));
                CHECK(length(m.normals[i]) == Approx(1.0));
                // The normal faces the hidden side: away from the axis (convex) or toward it.
                CHECK(dot(m.normals[i], normalize(q)) == Approx(r > 0 ? 1.0 : -1.0));
                CHECK(std::abs(m.positions[i].x) <= 0.5 + 1e-12);
            }
            // The facets' chords: area = height * sum of chords = height * 2 |r| n sin(tm / n).
            CHECK(m.area() == Approx(0.8 * 2 * std::abs(r) * 16 * std::sin(tm / 16)));
            CHECK(relay_wall_z(w, 0) == Approx(0).margin(1e-12));
            CHECK(relay_wall_z(w, 0.5) == Approx(r > 0 ? std::sqrt(r * r - 0.25) - r : -r - std::sqrt(r * r - 0.25)));
        }
    }
}

TEST_CASE("relay-wall parameters are checked", "[scenes][wall][errors]") {
    auto error = [](const std::map<std::string, std::string>& v) {
        try {
            build_scene("patch", v);
        } catch (const InputError& e) { return std::string(e.what()); }
        return std::string();
    };
    auto has = [](const std::string& s, const std::string& sub) { return s.find(sub) != std::string::npos; };
    CHECK(error({{"wall", "step"}}).empty());
    CHECK(error({{"wall", "cylinder"}, {"wall_radius", "-1.5"}}).empty());
    CHECK(has(error({{"wall", "stair"}}), "scene patch: wall: must be none, plane, step or cylinder"));
    CHECK(has(error({{"wall", "step"}, {"wall_step", "0"}}), "scene patch: wall_step: must be a non-zero depth"));
    CHECK(has(error({{"wall", "step"}, {"wall_step_x", "1"}}), "scene patch: wall_step_x: must lie inside the wall"));
    CHECK(has(error({{"wall", "cylinder"}, {"wall_radius", "0.9"}}), "scene patch: wall_radius: |radius| must exceed"));
    CHECK(has(error({{"wall", "cylinder"}, {"wall_segments", "0"}}), "scene patch: wall_segments"));
    CHECK(has(error({{"wall", "step"}, {"wall_radius", "2"}}), "scene patch: wall_radius: only a cylinder wall"));
    CHECK(has(error({{"wall", "cylinder"}, {"wall_step", "0.1"}}), "scene patch: wall_step: only a step wall"));
    CHECK(has(error({{"wall_size", "1,1"}}), "scene patch: wall_size: only a relay wall"));
    CHECK(has(error({{"wall", "plane"}, {"wall_size", "1"}}), "scene patch: wall_size: expected two numbers"));
    // The wall must lie behind the object: a concave section reaching past a wide, near patch.
    CHECK(has(error({{"wall", "cylinder"}, {"wall_radius", "-1.01"}, {"width", "1.8"}, {"center", "0,0,0.5"}}),
              "scene patch: wall_radius: the wall"));
    CHECK(has(error({{"wall", "step"}, {"wall_step", "0.9"}}), "does not lie behind patch"));
    SceneModel s = build_scene("text", {{"wall", "step"}, {"wall_step", "-0.2"}});
    REQUIRE(s.meshes.back().name == "relay_wall");
    CHECK(build_scene("bars", {{"wall", "plane"}}).meshes.back().has_wall_frame);
    CHECK(build_scene("patch", {}).meshes.size() == 1);  // no wall node unless asked
}

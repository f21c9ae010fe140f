// The renderer's scene: hidden triangles from a glTF 2.0 file (node transforms applied, flat
// triangles, pbrMetallicRoughness materials) plus the relay wall as a Lambertian surface, all in
// one Embree 3 scene so that wall->hidden->wall->hidden paths exist.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <embree3/rtcore.h>

#include "core/vec.h"

namespace nlos::render {

// The relay wall: a rectangle of size_u x size_v centred at `center`, normal `normal` (pointing
// into the hidden scene), v axis along `up` (orthogonalised), u = v x n.
struct WallSpec {
    Vec3 center{0, 0, 0}, normal{0, 0, 1}, up{0, 1, 0};
    double size_u = 2, size_v = 2;
    double albedo = 0.8;
    Vec3 u() const;  // unit x axis of the wall
    Vec3 v() const;  // unit y axis of the wall
};

// Reflectance: f = (1 - metallic) * albedo / pi + metallic * GGX(alpha) with Schlick Fresnel of
// F0 = albedo. metallic = 0 is exactly the Lambertian surface of the measurement equation.
struct Material {
    std::string name;
    double albedo = 1.0;     // mean of baseColorFactor's rgb
    double metallic = 0.0;   // weight of the glossy lobe
    double alpha = 1.0;      // GGX alpha = roughness^2 (clamped away from 0)
    bool two_sided = false;  // glTF doubleSided: reflects on both faces; else the back face absorbs
};

struct Triangle {
    Vec3 p0, e1, e2;  // vertices p0, p0 + e1, p0 + e2
    Vec3 n;           // unit geometric normal (front face, by winding)
    double area = 0;
    int material = 0;
    bool wall = false;
};

struct Box {
    Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    void expand(const Vec3& p);
    bool empty() const { return lo.x > hi.x; }
    double min_distance(const Vec3& p) const;  // 0 inside
    double max_distance(const Vec3& p) const;  // to the farthest corner
};

struct Hit {
    double t = 0;
    std::uint32_t prim = 0;
    Vec3 p;
};

class Scene {
public:
    // Loads a .gltf or .glb file. A node named `relay_wall` (and its subtree) becomes the wall's
    // geometry, a mesh of any shape; when `wall_given` is false the wall's frame and size come from
    // the node's `extras.relay_wall_frame` ({center, normal, up, size}, world coordinates) or, without
    // it, are derived from its triangles, and `wall` is updated. Without such a node the wall is the
    // quad described by `wall`. Wall triangles face the hidden side: one turned away from the frame
    // normal (cos < -1e-6) is turned round; one edge-on to it (a step's riser) keeps the face its
    // winding gives. Throws InputError naming the file for a missing/malformed file, no triangles,
    // non-finite vertices or normals, or a malformed frame.
    static Scene load_gltf(const std::string& path, WallSpec& wall, bool wall_given);
    // A scene from triangles already in world space (materials indexed by Triangle::material);
    // the wall quad from `wall` is appended.
    static Scene from_triangles(std::vector<Triangle> hidden, std::vector<Material> materials,
                                std::vector<Box> object_boxes, const WallSpec& wall);

    Scene(Scene&& o) noexcept;
    Scene& operator=(Scene&& o) noexcept;
    Scene(const Scene&) = delete;
    Scene& operator=(const Scene&) = delete;
    ~Scene();

    // Nearest hit along o + s*d, s in (tnear, tfar). d must be unit length.
    bool intersect(const Vec3& o, const Vec3& d, double tnear, double tfar, Hit& hit) const;
    // True if anything blocks o + s*d for s in (tnear, tfar).
    bool occluded(const Vec3& o, const Vec3& d, double tnear, double tfar) const;

    // A point uniformly distributed by area over the hidden (non-wall) triangles (pdf 1/hidden_area()).
    // u0 picks the triangle (Walker's alias table over the areas: O(1)) and is reused, rescaled,
    // for the barycentrics.
    Vec3 sample_hidden(double u0, double u1, std::uint32_t& prim) const;
    double hidden_area() const { return hidden_area_; }

    const std::vector<Triangle>& triangles() const { return tris_; }
    const std::vector<Material>& materials() const { return materials_; }
    const Material& material_of(std::uint32_t prim) const { return materials_[tris_[prim].material]; }
    const WallSpec& wall() const { return wall_; }
    // The wall is a glTF node's mesh (wall triangles: triangles()[hidden_triangle_count()...]);
    // false: the quad of wall().
    bool wall_is_mesh() const { return wall_mesh_; }
    // The wall lies in the plane of wall()'s frame: every vertex within 1e-6 m per metre of the
    // frame's size (at least 1 m) of it. Scan points then lie on the frame's plane with its normal,
    // exactly as on the quad (vertex normals are not used); otherwise they are projected onto the
    // mesh (render/wall_surface.h). True for the quad.
    bool wall_is_planar() const { return wall_planar_; }
    // The glTF vertex normals (NORMAL, in world space, unit) of each wall triangle, in the order of
    // its vertices p0, p0 + e1, p0 + e2; zero vectors for a primitive without them. Empty when no
    // wall primitive has normals.
    const std::vector<std::array<Vec3, 3>>& wall_vertex_normals() const { return wall_normals_; }
    // Bounding boxes of the hidden meshes (one per glTF mesh instance) and of all hidden geometry.
    const std::vector<Box>& object_boxes() const { return boxes_; }
    Box hidden_bounds() const;
    Box all_bounds() const;  // hidden geometry and wall
    std::size_t hidden_triangle_count() const { return hidden_count_; }
    const std::string& source() const { return source_; }
    RTCScene rtc() const { return scene_; }

private:
    Scene() = default;
    void build();                 // area CDF, Embree scene
    std::vector<Triangle> tris_;  // hidden triangles first, then the wall's
    std::size_t hidden_count_ = 0;
    std::vector<double> alias_p_;         // alias table: keep-probability of each slot
    std::vector<std::uint32_t> alias_i_;  // and its alias
    double hidden_area_ = 0;
    std::vector<Material> materials_;
    std::vector<Box> boxes_;
    WallSpec wall_;
    bool wall_mesh_ = false, wall_planar_ = true;
    std::vector<std::array<Vec3, 3>> wall_normals_;
    std::string source_;
    RTCScene scene_ = nullptr;
};

// A triangle with its normal (front face by winding) and area.
Triangle make_triangle(const Vec3& a, const Vec3& b, const Vec3& c, int material, bool wall);
// The wall's rectangle as two triangles facing along the wall normal.
void append_wall_quad(std::vector<Triangle>& tris, const WallSpec& w, int material);

// The process-wide Embree device (created once, error callback installed once).
RTCDevice embree_device();

}  // namespace nlos::render

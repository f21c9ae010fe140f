// The scene model the generators build and the glTF writer serialises: named triangle meshes in
// world coordinates (metres, glTF's Y-up frame = the project's world frame), each with one
// pbrMetallicRoughness material.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/vec.h"

namespace nlos::scenes {

struct Material {
    std::string name;
    Vec3 base_color{0.8, 0.8, 0.8};  // linear RGB albedo (glTF baseColorFactor)
    double metallic = 0.0;
    double roughness = 1.0;
    bool double_sided = true;  // thin plates reflect on both faces
};

// The relay wall's frame (render/scene.h): written as the node's extras.relay_wall_frame.
struct WallFrame {
    Vec3 center{0, 0, 0}, normal{0, 0, 1}, up{0, 1, 0};
    double size_u = 2, size_v = 2;
};

// One glTF mesh with one primitive, written as one node called `name`. Normals are per vertex;
// every triangle's winding (counter-clockwise seen from the front) agrees with its normals.
struct Mesh {
    std::string name;
    std::vector<Vec3> positions;
    std::vector<Vec3> normals;
    std::vector<std::uint32_t> indices;  // triangles, three per face
    Material material;
    bool has_wall_frame = false;  // the node carries `wall_frame` (a relay_wall node)
    WallFrame wall_frame;

    std::size_t triangle_count() const { return indices.size() / 3; }
    // Appends a flat quad p0 p1 p2 p3 (in order around its boundary) facing `normal`.
    void add_quad(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3, const Vec3& normal);
    // Appends a flat triangle facing `normal` (winding flipped if needed).
    void add_triangle(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& normal);
    double area() const;
    // Merges vertices with bit-identical position and normal (shared corners of adjacent pieces).
    void weld();
};

struct SceneModel {
    std::string name;       // the glTF scene's name
    std::string generator;  // written as asset.generator
    std::vector<Mesh> meshes;
    double area() const;
};

// Row-major 3x3 rotation.
struct Mat3 {
    std::array<double, 9> m{1, 0, 0, 0, 1, 0, 0, 0, 1};
    Vec3 operator*(const Vec3& v) const {
        return {m[0] * v.x + m[1] * v.y + m[2] * v.z, m[3] * v.x + m[4] * v.y + m[5] * v.z,
                m[6] * v.x + m[7] * v.y + m[8] * v.z};
    }
    Mat3 operator*(const Mat3& o) const;
};

// Orientation of a flat object. The object is modelled in its local frame facing the relay wall
// (front normal -z, local x to the right and y up as seen in the project's front views); the
// rotation is R = Ry(yaw) * Rx(pitch) * Rz(roll), degrees, right-handed about the world axes.
// Positive yaw turns the front normal toward -x, positive pitch turns it toward +y.
struct Rotation {
    double yaw_deg = 0, pitch_deg = 0, roll_deg = 0;
    Mat3 matrix() const;
};

struct Bounds {
    Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    void expand(const Vec3& p);
    void expand(const Bounds& b);
};
Bounds bounds_of(const Mesh& mesh);
Bounds bounds_of(const SceneModel& scene);

// A grey material of the given albedo (baseColor = albedo in all three channels).
Material diffuse(const std::string& name, double albedo, bool double_sided = true);

}  // namespace nlos::scenes

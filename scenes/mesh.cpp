#include "scenes/mesh.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/units.h"

namespace nlos::scenes {

void Mesh::add_triangle(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& normal) {
    Vec3 n = normalize(normal);
    auto base = static_cast<std::uint32_t>(positions.size());
    bool flip = dot(cross(p1 - p0, p2 - p0), n) < 0;
    for (const Vec3* p : {&p0, flip ? &p2 : &p1, flip ? &p1 : &p2}) {
        positions.push_back(*p);
        normals.push_back(n);
    }
    for (std::uint32_t k = 0; k < 3; ++k) indices.push_back(base + k);
}

void Mesh::add_quad(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3, const Vec3& normal) {
    Vec3 n = normalize(normal);
    // Order the boundary so that it winds counter-clockwise seen from the front.
    bool flip = dot(cross(p1 - p0, p2 - p0), n) + dot(cross(p2 - p0, p3 - p0), n) < 0;
    std::array<Vec3, 4> q = flip ? std::array<Vec3, 4>{p0, p3, p2, p1} : std::array<Vec3, 4>{p0, p1, p2, p3};
    auto base = static_cast<std::uint32_t>(positions.size());
    for (auto& p : q) {
        positions.push_back(p);
        normals.push_back(n);
    }
    for (std::uint32_t k : {0u, 1u, 2u, 0u, 2u, 3u}) indices.push_back(base + k);
}

double Mesh::area() const {
    double a = 0;
    for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
        const Vec3& p0 = positions[indices[t]];
        a += 0.5 * length(cross(positions[indices[t + 1]] - p0, positions[indices[t + 2]] - p0));
    }
    return a;
}

void Mesh::weld() {
    std::map<std::array<double, 6>, std::uint32_t> seen;
    std::vector<Vec3> pos, nrm;
    std::vector<std::uint32_t> remap(positions.size());
    for (std::size_t i = 0; i < positions.size(); ++i) {
        const Vec3 &p = positions[i], &n = normals[i];
        auto [it, fresh] =
            seen.emplace(std::array<double, 6>{p.x, p.y, p.z, n.x, n.y, n.z}, static_cast<std::uint32_t>(pos.size()));
        if (fresh) {
            pos.push_back(p);
            nrm.push_back(n);
        }
        remap[i] = it->second;
    }
    for (auto& i : indices) i = remap[i];
    positions = std::move(pos);
    normals = std::move(nrm);
}

double SceneModel::area() const {
    double a = 0;
    for (auto& m : meshes) a += m.area();
    return a;
}

Mat3 Mat3::operator*(const Mat3& o) const {
    Mat3 r;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            double s = 0;
            for (int k = 0; k < 3; ++k) s += m[3 * i + k] * o.m[3 * k + j];
            r.m[3 * i + j] = s;
        }
    return r;
}

Mat3 Rotation::matrix() const {
    auto rad = [](double d) { return d * kPi / 180.0; };
    double cy = std::cos(rad(yaw_deg)), sy = std::sin(rad(yaw_deg));
    double cp = std::cos(rad(pitch_deg)), sp = std::sin(rad(pitch_deg));
    double cr = std::cos(rad(roll_deg)), sr = std::sin(rad(roll_deg));
    Mat3 ry{{cy, 0, sy, 0, 1, 0, -sy, 0, cy}};
    Mat3 rx{{1, 0, 0, 0, cp, -sp, 0, sp, cp}};
    Mat3 rz{{cr, -sr, 0, sr, cr, 0, 0, 0, 1}};
    return ry * (rx * rz);
}

void Bounds::expand(const Vec3& p) {
    for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], p[k]);
        hi[k] = std::max(hi[k], p[k]);
    }
}

void Bounds::expand(const Bounds& b) {
    if (b.lo.x > b.hi.x) return;
    expand(b.lo);
    expand(b.hi);
}

Bounds bounds_of(const Mesh& mesh) {
    Bounds b;
    for (auto& p : mesh.positions) b.expand(p);
    return b;
}

Bounds bounds_of(const SceneModel& scene) {
    Bounds b;
    for (auto& m : scene.meshes) b.expand(bounds_of(m));
    return b;
}

Material diffuse(const std::string& name, double albedo, bool double_sided) {
    Material m;
    m.name = name;
    m.base_color = {albedo, albedo, albedo};
    m.metallic = 0.0;
    m.roughness = 1.0;
    m.double_sided = double_sided;
    return m;
}

}  // namespace nlos::scenes

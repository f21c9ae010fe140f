#include "scenes/gltf_writer.h"

#include <cstring>
#include <fstream>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"

namespace nlos::scenes {

namespace {

constexpr int kFloat = 5126, kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;
constexpr int kTriangles = 4;

void append_bytes(std::vector<unsigned char>& buf, const void* src, std::size_t n) {
    auto p = static_cast<const unsigned char*>(src);
    buf.insert(buf.end(), p, p + n);
}

void pad4(std::vector<unsigned char>& buf) {
    while (buf.size() % 4) buf.push_back(0);
}

void validate(const SceneModel& scene) {
    if (scene.meshes.empty()) throw InputError("scene " + scene.name, "no meshes to write");
    for (auto& m : scene.meshes) {
        std::string where = "scene " + scene.name + ", mesh " + m.name;
        if (m.indices.empty() || m.indices.size() % 3) throw InputError(where, "no triangles");
        if (m.normals.size() != m.positions.size()) throw InputError(where, "normals and positions differ in count");
        for (auto i : m.indices)
            if (i >= m.positions.size()) throw InputError(where, "triangle index out of range");
        for (std::size_t k = 0; k < m.positions.size(); ++k)
            if (!is_finite(m.positions[k]) || !is_finite(m.normals[k])) throw InputError(where, "non-finite vertex");
    }
}

}  // namespace

std::string base64_encode(const unsigned char* data, std::size_t size) {
    static const char* tab = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((size + 2) / 3 * 4);
    std::size_t i = 0;
    for (; i + 2 < size; i += 3) {
        unsigned v = (data[i] << 16) | (data[i + 1] << 8) | data[i + 2];
        out += tab[(v >> 18) & 63];
        out += tab[(v >> 12) & 63];
        out += tab[(v >> 6) & 63];
        out += tab[v & 63];
    }
    if (i + 1 == size) {
        unsigned v = data[i] << 16;
        out += tab[(v >> 18) & 63];
        out += tab[(v >> 12) & 63];
        out += "==";
    } else if (i + 2 == size) {
        unsigned v = (data[i] << 16) | (data[i + 1] << 8);
        out += tab[(v >> 18) & 63];
        out += tab[(v >> 12) & 63];
        out += tab[(v >> 6) & 63];
        out += '=';
    }
    return out;
}

std::string gltf_json(const SceneModel& scene) {
    using nlohmann::json;
    validate(scene);
    std::vector<unsigned char> buf;
    json accessors = json::array(), views = json::array(), meshes = json::array(), nodes = json::array(),
         materials = json::array(), scene_nodes = json::array();

    auto add_view = [&](std::size_t offset, std::size_t length, int target) {
        views.push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", length}, {"target", target}});
        return views.size() - 1;
    };
    auto add_vec3 = [&](const std::vector<Vec3>& v, bool with_bounds) {
        pad4(buf);
        std::size_t offset = buf.size();
        float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
        for (auto& p : v) {
            float f[3] = {static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z)};
            for (int k = 0; k < 3; ++k) {
                lo[k] = std::min(lo[k], f[k]);
                hi[k] = std::max(hi[k], f[k]);
            }
            append_bytes(buf, f, sizeof f);
        }
        json acc = {{"bufferView", add_view(offset, buf.size() - offset, kArrayBuffer)},
                    {"componentType", kFloat},
                    {"count", v.size()},
                    {"type", "VEC3"}};
        // POSITION requires min and max (glTF 2.0, 3.7.2.1); they are the float32 values stored.
        if (with_bounds) {
            acc["min"] = {lo[0], lo[1], lo[2]};
            acc["max"] = {hi[0], hi[1], hi[2]};
        }
        accessors.push_back(acc);
        return accessors.size() - 1;
    };

    for (std::size_t i = 0; i < scene.meshes.size(); ++i) {
        const Mesh& m = scene.meshes[i];
        std::size_t pos = add_vec3(m.positions, true);
        std::size_t nrm = add_vec3(m.normals, false);
        pad4(buf);
        std::size_t offset = buf.size();
        append_bytes(buf, m.indices.data(), m.indices.size() * sizeof(std::uint32_t));
        accessors.push_back({{"bufferView", add_view(offset, buf.size() - offset, kElementArrayBuffer)},
                             {"componentType", kUnsignedInt},
                             {"count", m.indices.size()},
                             {"type", "SCALAR"}});
        std::size_t idx = accessors.size() - 1;

        // Meshes with identical materials share one glTF material.
        const Material& mat = m.material;
        json jm = {{"name", mat.name.empty() ? m.name : mat.name},
                   {"pbrMetallicRoughness",
                    {{"baseColorFactor", {mat.base_color.x, mat.base_color.y, mat.base_color.z, 1.0}},
                     {"metallicFactor", mat.metallic},
                     {"roughnessFactor", mat.roughness}}},
                   {"doubleSided", mat.double_sided}};
        std::size_t mat_index = materials.size();
        for (std::size_t k = 0; k < materials.size(); ++k)
            if (materials[k] == jm) mat_index = k;
        if (mat_index == materials.size()) materials.push_back(jm);
        meshes.push_back({{"name", m.name},
                          {"primitives",
                           {{{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}}},
                             {"indices", idx},
                             {"material", mat_index},
                             {"mode", kTriangles}}}}});
        json node = {{"name", m.name}, {"mesh", i}};
        if (m.has_wall_frame) {
            const WallFrame& f = m.wall_frame;
            auto v3 = [](const Vec3& v) { return json::array({v.x, v.y, v.z}); };
            node["extras"] = {{"relay_wall_frame",
                               {{"center", v3(f.center)},
                                {"normal", v3(f.normal)},
                                {"up", v3(f.up)},
                                {"size", {f.size_u, f.size_v}}}}};
        }
        nodes.push_back(node);
        scene_nodes.push_back(i);
    }
    pad4(buf);

    json doc = {
        {"asset", {{"version", "2.0"}, {"generator", scene.generator.empty() ? "nlos scene" : scene.generator}}},
        {"scene", 0},
        {"scenes", {{{"name", scene.name}, {"nodes", scene_nodes}}}},
        {"nodes", nodes},
        {"meshes", meshes},
        {"materials", materials},
        {"accessors", accessors},
        {"bufferViews", views},
        {"buffers",
         {{{"byteLength", buf.size()},
           {"uri", "data:application/octet-stream;base64," + base64_encode(buf.data(), buf.size())}}}}};
    return doc.dump(1) + "\n";
}

void write_gltf(const SceneModel& scene, const std::string& path) {
    std::string text = gltf_json(scene);
    AtomicOutput out(path);
    {
        std::ofstream f(out.temp_path(), std::ios::binary);
        if (!f) throw InputError(path, "cannot create the file");
        f.write(text.data(), static_cast<std::streamsize>(text.size()));
        f.close();
        if (!f) throw InputError(path, "write failed");
    }
    out.commit();
}

}  // namespace nlos::scenes

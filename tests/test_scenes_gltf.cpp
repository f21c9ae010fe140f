// The glTF writer: files parse with tinygltf (the renderer's parser), every field the renderer
// reads round-trips, and the geometry read back has the area, normals and bounds it was built with.
#include <tiny_gltf.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "scenes/generators.h"
#include "scenes/gltf_writer.h"
#include "test_files.h"

using namespace nlos;
using namespace nlos::scenes;
namespace fs = std::filesystem;

namespace {

struct ReadMesh {
    std::string node_name;
    std::vector<Vec3> pos, nrm;
    std::vector<std::uint32_t> idx;
    const tinygltf::Material* mat = nullptr;
    std::vector<double> acc_min, acc_max;
};

template <class T>
std::vector<T> read_accessor(const tinygltf::Model& m, int i, int ncomp) {
    const auto& a = m.accessors[i];
    const auto& v = m.bufferViews[a.bufferView];
    const auto& b = m.buffers[v.buffer];
    std::size_t stride = v.byteStride ? v.byteStride : sizeof(T) * ncomp;
    REQUIRE(v.byteOffset + a.byteOffset + (a.count - 1) * stride + sizeof(T) * ncomp <= b.data.size());
    std::vector<T> out(a.count * ncomp);
    for (std::size_t k = 0; k < a.count; ++k)
        std::memcpy(&out[k * ncomp], b.data.data() + v.byteOffset + a.byteOffset + k * stride, sizeof(T) * ncomp);
    return out;
}

// Loads `path` with tinygltf and returns one entry per node (all nodes carry a mesh).
std::vector<ReadMesh> load(const std::string& path, tinygltf::Model& model) {
    tinygltf::TinyGLTF loader;
    std::string err, warn;
    bool ok = loader.LoadASCIIFromFile(&model, &err, &warn, path);
    INFO(err << warn);
    REQUIRE(ok);
    REQUIRE(warn.empty());
    REQUIRE(model.asset.version == "2.0");
    std::vector<ReadMesh> out;
    for (const auto& node : model.nodes) {
        REQUIRE(node.mesh >= 0);
        REQUIRE(node.matrix.empty());
        REQUIRE(node.translation.empty());
        const auto& mesh = model.meshes[node.mesh];
        REQUIRE(mesh.primitives.size() == 1);
        const auto& pr = mesh.primitives[0];
        REQUIRE(pr.mode == TINYGLTF_MODE_TRIANGLES);
        ReadMesh r;
        r.node_name = node.name;
        int ip = pr.attributes.at("POSITION"), in = pr.attributes.at("NORMAL");
        REQUIRE(model.accessors[ip].componentType == TINYGLTF_COMPONENT_TYPE_FLOAT);
        REQUIRE(model.accessors[ip].type == TINYGLTF_TYPE_VEC3);
        REQUIRE(model.accessors[pr.indices].componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
        r.acc_min = model.accessors[ip].minValues;
        r.acc_max = model.accessors[ip].maxValues;
        auto p = read_accessor<float>(model, ip, 3), n = read_accessor<float>(model, in, 3);
        for (std::size_t k = 0; k < p.size(); k += 3) {
            r.pos.push_back({p[k], p[k + 1], p[k + 2]});
            r.nrm.push_back({n[k], n[k + 1], n[k + 2]});
        }
        r.idx = read_accessor<std::uint32_t>(model, pr.indices, 1);
        REQUIRE(pr.material >= 0);
        r.mat = &model.materials[pr.material];
        out.push_back(std::move(r));
    }
    return out;
}

double area(const ReadMesh& m) {
    double a = 0;
    for (std::size_t t = 0; t < m.idx.size(); t += 3)
        a += 0.5 * length(cross(m.pos[m.idx[t + 1]] - m.pos[m.idx[t]], m.pos[m.idx[t + 2]] - m.pos[m.idx[t]]));
    return a;
}

// Every index in range; every triangle's winding normal agrees with its vertex normals, which are unit.
void check_consistent(const ReadMesh& m) {
    REQUIRE(m.idx.size() % 3 == 0);
    for (auto i : m.idx) REQUIRE(i < m.pos.size());
    for (std::size_t t = 0; t < m.idx.size(); t += 3) {
        Vec3 g = normalize(cross(m.pos[m.idx[t + 1]] - m.pos[m.idx[t]], m.pos[m.idx[t + 2]] - m.pos[m.idx[t]]));
        for (int k = 0; k < 3; ++k) {
            const Vec3& n = m.nrm[m.idx[t + k]];
            // float32 storage: unit length to ~1e-6.
            REQUIRE(std::abs(length(n) - 1) < 1e-5);
            REQUIRE(dot(g, n) > 0);
        }
    }
}

}  // namespace

TEST_CASE("patch round-trips through glTF with area w*h, rotated -z normal and tight bounds", "[scenes][gltf]") {
    const test::ScratchDir scratch("test_scenes");
    const std::string& dir = scratch.path();
    PatchParams p;
    p.width = 0.3;
    p.height = 0.2;
    p.center = {0.1, -0.2, 0.9};
    p.rotation = {35, -20, 10};
    p.albedo = 0.65;
    std::string path = dir + "/patch.gltf";
    write_gltf(patch_scene(p), path);
    tinygltf::Model model;
    auto meshes = load(path, model);
    REQUIRE(meshes.size() == 1);
    const ReadMesh& m = meshes[0];
    CHECK(m.node_name == "patch");
    check_consistent(m);
    // float32 vertices of magnitude ~1: relative rounding 6e-8 per coordinate.
    CHECK(area(m) == Approx(0.3 * 0.2).epsilon(1e-6));

    // Normal = R (0,0,-1) with R = Ry(yaw) Rx(pitch) Rz(roll), computed here from the definition
    // by rotating the vector step by step (Rz leaves -z unchanged).
    double y = 35 * M_PI / 180, x = -20 * M_PI / 180;
    Vec3 n0(0, 0, -1);
    Vec3 n1(n0.x, n0.y * std::cos(x) - n0.z * std::sin(x), n0.y * std::sin(x) + n0.z * std::cos(x));
    Vec3 n2(n1.x * std::cos(y) + n1.z * std::sin(y), n1.y, -n1.x * std::sin(y) + n1.z * std::cos(y));
    for (auto& n : m.nrm) CHECK(length(n - n2) < 1e-6);
    // The centroid is the requested centre; all vertices lie in the plane through it.
    Vec3 c;
    for (auto& q : m.pos) c += q * 0.25;
    CHECK(length(c - p.center) < 1e-6);
    for (auto& q : m.pos) CHECK(std::abs(dot(q - p.center, n2)) < 1e-6);
    // Accessor min/max (required by glTF for POSITION) enclose the vertices exactly.
    REQUIRE(m.acc_min.size() == 3);
    for (int k = 0; k < 3; ++k) {
        double lo = 1e9, hi = -1e9;
        for (auto& q : m.pos) {
            lo = std::min(lo, q[k]);
            hi = std::max(hi, q[k]);
        }
        CHECK(m.acc_min[k] == lo);
        CHECK(m.acc_max[k] == hi);
    }
    // Material: grey albedo, diffuse, two-sided.
    const auto& pbr = m.mat->pbrMetallicRoughness;
    CHECK(pbr.baseColorFactor[0] == Approx(0.65));
    CHECK(pbr.baseColorFactor[1] == Approx(0.65));
    CHECK(pbr.baseColorFactor[2] == Approx(0.65));
    CHECK(pbr.metallicFactor == 0.0);
    CHECK(pbr.roughnessFactor == 1.0);
    CHECK(m.mat->doubleSided);
}

TEST_CASE("known rotations move the front normal where Rotation documents", "[scenes][gltf]") {
    struct Case {
        Rotation r;
        Vec3 n;
    };
    for (const Case& c : {Case{{0, 0, 0}, {0, 0, -1}}, Case{{90, 0, 0}, {-1, 0, 0}}, Case{{0, 90, 0}, {0, 1, 0}},
                          Case{{0, 0, 90}, {0, 0, -1}}, Case{{-90, 0, 0}, {1, 0, 0}}}) {
        PatchParams p;
        p.rotation = c.r;
        Mesh m = make_patch(p);
        for (auto& n : m.normals) CHECK(length(n - c.n) < 1e-12);
    }
    // Roll turns the patch in its plane: a 0.4 x 0.1 patch rolled 90 deg spans 0.1 in x, 0.4 in y.
    PatchParams p;
    p.width = 0.4;
    p.height = 0.1;
    p.rotation.roll_deg = 90;
    Bounds b = bounds_of(make_patch(p));
    CHECK(b.hi.x - b.lo.x == Approx(0.1));
    CHECK(b.hi.y - b.lo.y == Approx(0.4));
}

TEST_CASE("every stock kind writes a file tinygltf reads back unchanged", "[scenes][gltf]") {
    const test::ScratchDir scratch("test_scenes");
    const std::string& dir = scratch.path();
    std::vector<SceneModel> scenes;
    TextParams t;
    t.text = "NLOS";
    scenes.push_back(text_scene(t));
    scenes.push_back(bars_scene(BarsParams{}));
    scenes.push_back(three_patches_scene(ThreePatchesParams{}));
    scenes.push_back(room_scene(RoomParams{}));
    scenes.push_back(shelf_scene(ShelfParams{}));
    for (const auto& s : scenes) {
        INFO(s.name);
        std::string path = dir + "/scene.gltf";
        write_gltf(s, path);
        tinygltf::Model model;
        auto meshes = load(path, model);
        REQUIRE(meshes.size() == s.meshes.size());
        for (std::size_t i = 0; i < meshes.size(); ++i) {
            const Mesh& src = s.meshes[i];
            CHECK(meshes[i].node_name == src.name);
            check_consistent(meshes[i]);
            REQUIRE(meshes[i].idx == src.indices);
            REQUIRE(meshes[i].pos.size() == src.positions.size());
            // float32 storage of coordinates below 3 m: error < 3 * 2^-24 * 3.
            for (std::size_t k = 0; k < src.positions.size(); ++k)
                REQUIRE(length(meshes[i].pos[k] - src.positions[k]) < 1e-6);
            CHECK(area(meshes[i]) == Approx(src.area()).epsilon(1e-5));
            CHECK(meshes[i].mat->doubleSided == src.material.double_sided);
            CHECK(meshes[i].mat->pbrMetallicRoughness.metallicFactor == Approx(src.material.metallic));
            CHECK(meshes[i].mat->pbrMetallicRoughness.roughnessFactor == Approx(src.material.roughness));
        }
    }
}

TEST_CASE("relay-wall nodes carry their frame and consistent normals", "[scenes][gltf][wall]") {
    const test::ScratchDir scratch("test_scenes");
    const std::string path = scratch.path() + "/wall.gltf";
    for (WallShape shape : {WallShape::Plane, WallShape::Step, WallShape::Cylinder}) {
        RelayWallParams w;
        w.shape = shape;
        w.width = 1.2;
        w.height = 0.9;
        SceneModel s = patch_scene(PatchParams{});
        add_relay_wall(s, w, "patch");
        write_gltf(s, path);
        tinygltf::Model model;
        auto meshes = load(path, model);
        REQUIRE(meshes.size() == 2);
        CHECK(meshes[1].node_name == "relay_wall");
        check_consistent(meshes[1]);
        CHECK(area(meshes[1]) == Approx(s.meshes[1].area()).epsilon(1e-5));
        CHECK_FALSE(meshes[1].mat->doubleSided);
        CHECK_FALSE(model.nodes[0].extras.Has("relay_wall_frame"));
        const tinygltf::Value& f = model.nodes[1].extras.Get("relay_wall_frame");
        REQUIRE(f.IsObject());
        CHECK(f.Keys() == std::vector<std::string>{"center", "normal", "size", "up"});
        CHECK(f.Get("normal").Get(2).GetNumberAsDouble() == 1.0);
        CHECK(f.Get("up").Get(1).GetNumberAsDouble() == 1.0);
        CHECK(f.Get("size").Get(0).GetNumberAsDouble() == 1.2);
        CHECK(f.Get("size").Get(1).GetNumberAsDouble() == 0.9);
    }
}

TEST_CASE("base64 matches RFC 4648's test vectors", "[scenes][gltf]") {
    auto enc = [](const std::string& s) {
        return base64_encode(reinterpret_cast<const unsigned char*>(s.data()), s.size());
    };
    CHECK(enc("") == "");
    CHECK(enc("f") == "Zg==");
    CHECK(enc("fo") == "Zm8=");
    CHECK(enc("foo") == "Zm9v");
    CHECK(enc("foob") == "Zm9vYg==");
    CHECK(enc("fooba") == "Zm9vYmE=");
    CHECK(enc("foobar") == "Zm9vYmFy");
}

TEST_CASE("an unwritable output is an InputError and leaves no file", "[scenes][gltf]") {
    const test::ScratchDir scratch("test_scenes");
    const std::string& dir = scratch.path();
    SceneModel s = patch_scene(PatchParams{});
    CHECK_THROWS_AS(write_gltf(s, dir + "/no_such_dir/x.gltf"), InputError);
    CHECK_THROWS_AS(write_gltf(s, dir), InputError);  // a directory in the way
    CHECK(fs::is_empty(dir));
    SceneModel empty;
    CHECK_THROWS_AS(write_gltf(empty, dir + "/e.gltf"), InputError);
    Mesh bad = make_patch(PatchParams{});
    bad.indices[0] = 99;
    SceneModel sb;
    sb.meshes.push_back(bad);
    CHECK_THROWS_AS(write_gltf(sb, dir + "/b.gltf"), InputError);
    CHECK(fs::is_empty(dir));
}

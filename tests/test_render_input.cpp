// Scene loading (glTF / GLB, node hierarchy, the relay_wall node) and bad input: missing or
// malformed glTF, unknown or mistyped config keys, zero / negative / absurd counts, unwritable
// output paths. Every error is an InputError naming the file and the field.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "core/error.h"
#include "render/config.h"
#include "render/render.h"
#include "render/scene.h"
#include "test_files.h"

using namespace nlos;
using namespace nlos::render;

namespace {

// A glTF whose buffer is an external .bin file: a quad of side 1 in the local xy plane facing -z.
// `nodes` is the JSON of the nodes array (mesh 0 is the quad); `vertex_override` replaces the first
// coordinate (e.g. with NaN).
void write_gltf(const std::string& path, const std::string& nodes, float vertex_override = 0, bool override_v = false,
                int index_count = 6) {
    float pos[12] = {-0.5f, -0.5f, 0, -0.5f, 0.5f, 0, 0.5f, 0.5f, 0, 0.5f, -0.5f, 0};
    if (override_v) pos[0] = vertex_override;
    std::uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
    std::string bin = std::filesystem::path(path).stem().string() + ".bin";
    std::ofstream b(std::filesystem::path(path).parent_path() / bin, std::ios::binary);
    b.write(reinterpret_cast<const char*>(pos), sizeof pos);
    b.write(reinterpret_cast<const char*>(idx), sizeof idx);
    b.close();
    std::ofstream(path)
        << R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": )" << nodes
        << R"(, "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]}],
 "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.4, 0.6, 1], "metallicFactor": 0.25, "roughnessFactor": 0.5}, "doubleSided": true}],
 "buffers": [{"byteLength": 72, "uri": ")"
        << bin << R"("}],
 "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 24}],
 "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"},
               {"bufferView": 1, "componentType": 5125, "count": )"
        << index_count << R"(, "type": "SCALAR"}]})";
}

// Packs a .gltf with an external buffer into a .glb (JSON chunk + BIN chunk).
void write_glb(const std::string& glb, const std::string& nodes) {
    float pos[12] = {-0.5f, -0.5f, 0, -0.5f, 0.5f, 0, 0.5f, 0.5f, 0, 0.5f, -0.5f, 0};
    std::uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
    std::string json = R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": )" + nodes +
                       R"(, "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
 "buffers": [{"byteLength": 72}],
 "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 24}],
 "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"},
               {"bufferView": 1, "componentType": 5125, "count": 6, "type": "SCALAR"}]})";
    while (json.size() % 4) json += ' ';
    std::vector<char> bin(72);
    std::memcpy(bin.data(), pos, 48);
    std::memcpy(bin.data() + 48, idx, 24);
    std::uint32_t total = 12 + 8 + json.size() + 8 + bin.size();
    std::ofstream f(glb, std::ios::binary);
    auto u32 = [&](std::uint32_t v) { f.write(reinterpret_cast<const char*>(&v), 4); };
    u32(0x46546C67);  // "glTF"
    u32(2);
    u32(total);
    u32(static_cast<std::uint32_t>(json.size()));
    u32(0x4E4F534A);  // "JSON"
    f.write(json.data(), json.size());
    u32(static_cast<std::uint32_t>(bin.size()));
    u32(0x004E4942);  // "BIN\0"
    f.write(bin.data(), bin.size());
}

// The InputError message of f(), or "" if it did not throw one.
template <class F>
std::string input_error(F f) {
    try {
        f();
    } catch (const InputError& e) { return e.what(); }
    return "";
}

bool contains(const std::string& s, const std::string& sub) { return s.find(sub) != std::string::npos; }

nlohmann::json good_config() {
    return nlohmann::json::parse(R"({"scene": "q.gltf", "scan": {"type": "confocal", "sensor_grid": [4, 4]},
        "time": {"bins": 64, "bin_width_ps": 32}, "render": {"samples_per_point": 16}, "output": "out.h5"})");
}

}  // namespace

TEST_CASE("glTF scenes load with node transforms, materials and GLB", "[render][scene]") {
    const test::ScratchDir scratch("test_render_input");
    const std::string& d = scratch.path();
    WallSpec wall;
    // Parent matrix (translation 0.5 in y, column-major) with a TRS child (scale 0.2, z = 1).
    write_gltf(d + "/h.gltf",
               R"([{"matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0.5,0,1], "children": [1]},
                   {"mesh": 0, "translation": [0, 0, 1], "scale": [0.2, 0.2, 0.2]}])");
    Scene s = Scene::load_gltf(d + "/h.gltf", wall, false);
    REQUIRE(s.hidden_triangle_count() == 2);
    CHECK(s.hidden_area() == Approx(0.04));
    Box b = s.hidden_bounds();
    CHECK(b.lo.x == Approx(-0.1));
    CHECK(b.hi.y == Approx(0.6));
    CHECK(b.lo.z == Approx(1.0));
    const Material& m = s.material_of(0);
    CHECK(m.albedo == Approx(0.4));
    CHECK(m.metallic == Approx(0.25));
    CHECK(m.alpha == Approx(0.25));  // roughness^2
    CHECK(m.two_sided);
    CHECK(s.triangles()[0].n.z == Approx(-1.0));  // faces the wall
    // The default wall: 2 m x 2 m at z = 0 facing +z, albedo 0.8, as two triangles.
    CHECK(s.triangles().size() == 4);
    CHECK(s.wall().albedo == Approx(0.8));

    write_glb(d + "/g.glb", R"([{"mesh": 0, "translation": [0, 0, 0.7], "scale": [0.3, 0.3, 1]}])");
    Scene g = Scene::load_gltf(d + "/g.glb", wall, false);
    CHECK(g.hidden_area() == Approx(0.09));
    CHECK(g.material_of(0).metallic == Approx(1.0));  // glTF's default material

    // A node named relay_wall becomes the wall; its frame is derived when the config gives none.
    write_gltf(d + "/w.gltf",
               R"([{"children": [1, 2]}, {"mesh": 0, "translation": [0, 0, 0.8], "scale": [0.1, 0.1, 1]},
                   {"name": "relay_wall", "mesh": 0, "translation": [0.5, 0, 0], "scale": [3, 1.5, 1]}])");
    // (scenes lists node 0 only; the hierarchy carries the rest)
    WallSpec w2;
    Scene ws = Scene::load_gltf(d + "/w.gltf", w2, false);
    CHECK(ws.hidden_triangle_count() == 2);
    CHECK(w2.center.x == Approx(0.5));
    CHECK(w2.size_u == Approx(3.0));
    CHECK(w2.size_v == Approx(1.5));
    CHECK(std::abs(w2.normal.z) == Approx(1.0));
}

TEST_CASE("bad scenes are InputErrors naming the file", "[render][scene][errors]") {
    const test::ScratchDir scratch("test_render_input");
    const std::string& d = scratch.path();
    WallSpec wall;
    std::string e = input_error([&] { Scene::load_gltf(d + "/missing.gltf", wall, false); });
    CHECK(contains(e, "missing.gltf"));

    std::ofstream(d + "/bad.gltf") << "{ this is not json";
    e = input_error([&] { Scene::load_gltf(d + "/bad.gltf", wall, false); });
    CHECK(contains(e, "bad.gltf"));
    CHECK(contains(e, "malformed"));

    std::ofstream(d + "/empty.gltf") << R"({"asset": {"version": "2.0"}, "nodes": [{"name": "x"}]})";
    e = input_error([&] { Scene::load_gltf(d + "/empty.gltf", wall, false); });
    CHECK(contains(e, "empty.gltf"));
    CHECK(contains(e, "no hidden triangles"));

    write_gltf(d + "/nan.gltf", R"([{"mesh": 0}])", std::numeric_limits<float>::quiet_NaN(), true);
    e = input_error([&] { Scene::load_gltf(d + "/nan.gltf", wall, false); });
    CHECK(contains(e, "nan.gltf"));
    CHECK(contains(e, "non-finite"));

    write_gltf(d + "/oob.gltf", R"([{"mesh": 0}])", 0, false, 600);  // indices read past the buffer
    e = input_error([&] { Scene::load_gltf(d + "/oob.gltf", wall, false); });
    CHECK(contains(e, "oob.gltf"));

    // Material factors outside glTF 2.0's [0, 1] (an albedo of 5 would create energy) are errors
    // naming the material and the factor, not clamped.
    auto with_material = [&](const std::string& name, const std::string& from, const std::string& to) {
        write_gltf(d + "/" + name, R"([{"mesh": 0}])");
        std::ifstream in(d + "/" + name);
        std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        in.close();
        auto at = text.find(from);
        REQUIRE(at != std::string::npos);
        text.replace(at, from.size(), to);
        std::ofstream(d + "/" + name) << text;
        return input_error([&] { Scene::load_gltf(d + "/" + name, wall, false); });
    };
    e = with_material("albedo5.gltf", "[0.2, 0.4, 0.6, 1]", "[5, 5, 5, 1]");
    CHECK(contains(e, "albedo5.gltf: materials[0].pbrMetallicRoughness.baseColorFactor[0]"));
    CHECK(contains(e, "outside [0, 1]"));
    e = with_material("rough.gltf", "\"roughnessFactor\": 0.5", "\"roughnessFactor\": -3");
    CHECK(contains(e, "rough.gltf: materials[0].pbrMetallicRoughness.roughnessFactor"));
    e = with_material("metal.gltf", "\"metallicFactor\": 0.25", "\"metallicFactor\": 1.5");
    CHECK(contains(e, "metallicFactor"));
    e = with_material("rgb.gltf", "[0.2, 0.4, 0.6, 1]", "[0.2, 0.4, 0.6]");
    CHECK(contains(e, "rgb.gltf"));
    CHECK(contains(e, "must be 4"));                                                // tinygltf's words
    CHECK(with_material("ok.gltf", "[0.2, 0.4, 0.6, 1]", "[1, 1, 1, 1]").empty());  // the bound itself is valid
}

TEST_CASE("config errors name the file and the field", "[render][config][errors]") {
    auto err = [](nlohmann::json j) { return input_error([&] { parse_render_config(j, "cap.json", "/tmp"); }); };
    CHECK(err(good_config()).empty());
    RenderConfig ok = parse_render_config(good_config(), "cap.json", "/base");
    CHECK(ok.scene_path == "/base/q.gltf");
    CHECK(ok.output == "/base/out.h5");
    CHECK(ok.bins == 64);

    // Merge patches of good_config(), each with what its error must name.
    const nlohmann::json bad = nlohmann::json::parse(R"([
        [{"sceen": "x"}, "cap.json: sceen"],
        [{"render": {"sampels_per_point": 4}}, "render.sampels_per_point"],
        [{"time": {"bins": "many"}}, "time.bins"],
        [{"time": {"bins": 0}}, "cap.json: time.bins"],
        [{"time": {"bins": -5}}, "time.bins"],
        [{"scan": {"sensor_grid": [0, 4]}}, "scan.sensor_grid"],
        [{"scan": {"sensor_grid": [-2, 4]}}, "scan.sensor_grid"],
        [{"scan": {"sensor_grid": [5000, 5000]}}, "scan.sensor_grid"],
        [{"scan": {"type": "exhaustive", "laser_grid": [3, 0]}}, "scan.laser_grid"],
        [{"scan": {"type": "sideways"}}, "scan.type"],
        [{"render": {"samples_per_point": 0}}, "render.samples_per_point"],
        [{"render": {"max_bounces": 2}}, "render.max_bounces"],
        [{"time": {"bin_width_ps": -1}}, "time.bin_width_ps"],
        [{"relay_wall": {"normal": [0, 0, 0]}}, "relay_wall.normal"],
        [{"sensor": {"photons": 5}}, "sensor.photons"]
    ])");
    for (const auto& b : bad) {
        nlohmann::json j = good_config();
        j.merge_patch(b[0]);
        INFO(b[0].dump());
        CHECK(contains(err(j), b[1].get<std::string>()));
    }

    // More H entries than 2^34 (4096^2 points x 2048 bins), or than memory holds, is refused.
    nlohmann::json j = good_config();
    j["scan"]["sensor_grid"] = {4096, 4096};
    j["time"]["bins"] = 2048;
    CHECK(contains(err(j), "cap.json: time.bins"));
    j["time"]["bins"] = 512;  // 2^33 entries: under the cap, but 96 GiB of H and accumulators
    CHECK(contains(err(j), "cap.json: time.bins"));
    const test::ScratchDir scratch("test_render_input");
    const std::string& d = scratch.path();
    // A config file that does not exist or is not JSON.
    CHECK(contains(input_error([&] { load_render_config(d + "/nope.json"); }), "nope.json"));
    std::ofstream(d + "/broken.json") << "{\"scene\": ";
    CHECK(contains(input_error([&] { load_render_config(d + "/broken.json"); }), "broken.json"));
}

TEST_CASE("an unwritable output path is an InputError", "[render][errors]") {
    CHECK(contains(input_error([] { check_output_path("/nonexistent_dir_nlos/x.h5"); }), "/nonexistent_dir_nlos/x.h5"));
    const test::ScratchDir scratch("test_render_input");
    const std::string& d = scratch.path();
    CHECK_FALSE(input_error([&] { check_output_path(d); }).empty());  // a directory in the way
}

// Scene families: every drawn object fits in front of the wall, configs that cannot fit fail,
// user models are placed at their drawn pose and scale, compositions are depth-ordered, and an
// item's plan is a pure function of (seed, index).
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>

#include "core/error.h"
#include "dataset/item.h"
#include "dataset/spec.h"
#include "scenes/generators.h"
#include "scenes/gltf_writer.h"
#include "test_files.h"

using namespace nlos;
using namespace nlos::dataset;
namespace fs = std::filesystem;

namespace {

DatasetSpec spec_of(const std::string& families, const std::string& dir = "") {
    auto j = nlohmann::json::parse(R"({"seed": 3, "items": 1000, "output_dir": "out", "families": )" + families +
                                   R"(, "capture": {"scan": {"sensor_grid": [4, 4]}, "time": {"bins": 16}}})");
    return parse_dataset_spec(j, "cfg.json", dir);
}

double min_z(const scenes::SceneModel& s) {
    double z = 1e300;
    for (auto& m : s.meshes)
        for (auto& p : m.positions) z = std::min(z, p.z);
    return z;
}

std::string error_of(const std::string& families, const std::string& dir = "") {
    try {
        spec_of(families, dir);
    } catch (const InputError& e) { return e.what(); }
    return "";
}

}  // namespace

TEST_CASE("every family's objects stay in front of the wall for every draw", "[dataset]") {
    // Ranges chosen so that the largest objects at the nearest depth come within a few cm of the
    // fit limit (0.02 m from the wall plane).
    DatasetSpec s = spec_of(R"([
      {"family": "letters", "charset": "MW04", "length": [1, 2], "height": [0.2, 0.4], "stroke_width": 0.05,
       "depth": [0.62, 1.0], "yaw_deg": [-60, 60], "pitch_deg": [-60, 60], "roll_deg": [0, 360]},
      {"family": "patches", "count": [1, 4], "width": [0.1, 0.5], "height": [0.1, 0.5], "depth": [0.4, 1.0],
       "yaw_deg": [-80, 80], "pitch_deg": [-80, 80]},
      {"family": "composition", "count": [2, 4], "size": [0.1, 0.3], "depth": [0.3, 1.2], "x": [-0.1, 0.1]},
      {"family": "shelf", "front": [0.3, 0.9], "levels": [1, 4]},
      {"family": "room", "near": [0.3, 0.6], "far": [2.0, 3.0]}])");
    std::set<std::string> families;
    for (std::size_t i = 0; i < 60; ++i) {
        ItemPlan p = plan_item(s, i);
        families.insert(s.families[p.family].name);
        INFO("item " << i << " " << s.families[p.family].name);
        CHECK(min_z(p.scene.scene) >= 0.02);
        CHECK(!p.scene.scene.meshes.empty());
    }
    CHECK(families.size() == 5);  // weights 1 each: P(missing one in 60) < 5 (4/5)^60 = 8e-6
}

TEST_CASE("configs whose objects cannot fit fail and name the field", "[dataset]") {
    // A 0.5 x 0.5 patch has a bounding radius of 0.354 m: depth 0.37 leaves 0.016 m < 0.02 m.
    CHECK(error_of(R"([{"family": "patches", "width": 0.5, "height": 0.5, "depth": [0.37, 1]}])")
              .find("cfg.json: families[0]: depth") != std::string::npos);
    CHECK(error_of(R"([{"family": "patches", "width": 0.5, "height": 0.5, "depth": [0.38, 1]}])").empty());
    CHECK(error_of(R"([{"family": "letters", "strings": ["NLOS"], "height": 0.5, "depth": 0.5}])")
              .find("families[0]: depth") != std::string::npos);
    CHECK(error_of(R"([{"family": "letters", "strings": ["a"]}])").find("no glyph") != std::string::npos);
    CHECK(error_of(R"([{"family": "shelf", "front": [0, 1]}])").find("families[0]: front") != std::string::npos);
    CHECK(error_of(R"([{"family": "patches", "albedo": [0.5, 1.5]}])").find("families[0]: albedo") !=
          std::string::npos);
    CHECK(error_of(R"([{"family": "patches", "weight": 0}])").find("families[0]: weight") != std::string::npos);
    CHECK(error_of(R"([])").find("families") != std::string::npos);
    CHECK(error_of(R"([{"family": "models", "folder": "/nonexistent/models"}])").find("not a directory") !=
          std::string::npos);
    // A generator's own limit at one end of a range (the shelf holds at most 8 levels).
    CHECK(error_of(R"([{"family": "shelf", "levels": [2, 9]}])").find("levels") != std::string::npos);
}

TEST_CASE("the models family places user models at the drawn pose and scale", "[dataset]") {
    const test::ScratchDir scratch("dataset_models");
    const std::string& dir = scratch.path();
    fs::create_directories(dir + "/models");
    CHECK(error_of(R"([{"family": "models", "folder": "models"}])", dir).find("no .gltf or .glb") != std::string::npos);
    // A 2 x 1 x 0.5 box far from the origin: normalised to its centre and largest extent.
    scenes::SceneModel box;
    box.name = "box";
    box.meshes.push_back(scenes::make_box("box", Vec3(5, 5, 5), Vec3(2, 1, 0.5), scenes::diffuse("m", 0.5, false)));
    scenes::write_gltf(box, dir + "/models/box.gltf");
    DatasetSpec s = spec_of(R"([{"family": "models", "folder": "models", "size": [0.2, 0.4], "depth": [0.6, 0.8],
                                 "x": [-0.2, 0.2], "albedo": [0.3, 0.6], "metallic": [0, 1], "roughness": [0.2, 0.8]}])",
                            dir);
    for (std::size_t i = 0; i < 10; ++i) {
        ItemPlan p = plan_item(s, i);
        const auto& obj = p.scene.objects.at(0);
        scenes::Bounds b = scenes::bounds_of(p.scene.scene);
        double size = obj["size"];
        Vec3 c(obj["center"][0], obj["center"][1], obj["center"][2]);
        // Unrotated (no rotation ranges): extents are size x size/2 x size/4 about the centre;
        // the model went through float32 glTF positions, so 1e-6 relative.
        CHECK(b.hi.x - b.lo.x == Approx(size).epsilon(1e-6));
        CHECK(b.hi.y - b.lo.y == Approx(size / 2).epsilon(1e-6));
        CHECK(b.hi.z - b.lo.z == Approx(size / 4).epsilon(1e-6));
        CHECK(0.5 * (b.hi.x + b.lo.x) == Approx(c.x).margin(1e-6));
        CHECK(0.5 * (b.hi.z + b.lo.z) == Approx(c.z).margin(1e-6));
        const auto& m = p.scene.scene.meshes.at(0).material;
        CHECK(m.base_color.x == obj["material"]["albedo"].get<double>());
        CHECK(m.metallic == obj["material"]["metallic"].get<double>());
        CHECK(m.roughness == obj["material"]["roughness"].get<double>());
    }
}

TEST_CASE("compositions are depth-ordered and overlap laterally", "[dataset]") {
    DatasetSpec s = spec_of(R"([{"family": "composition", "count": [2, 4], "size": [0.15, 0.3], "depth": [0.5, 1.3],
                                 "x": [-0.05, 0.05], "y": [-0.05, 0.05]}])");
    for (std::size_t i = 0; i < 20; ++i) {
        ItemPlan p = plan_item(s, i);
        const auto& objs = p.scene.objects;
        REQUIRE(objs.size() >= 2);
        for (std::size_t k = 1; k < objs.size(); ++k) {
            CHECK(objs[k]["center"][2].get<double>() > objs[k - 1]["center"][2].get<double>());
            // Lateral offsets of at most 0.1 m against sizes of at least 0.15 m: they overlap.
            CHECK(std::abs(objs[k]["center"][0].get<double>() - objs[k - 1]["center"][0].get<double>()) < 0.15);
        }
    }
}

TEST_CASE("an item's plan is a pure function of the dataset seed and its index", "[dataset]") {
    const char* fam = R"([{"family": "letters", "depth": [0.7, 1.0], "length": [1, 3]},
                          {"family": "patches", "count": [1, 3], "depth": [0.5, 1.0], "yaw_deg": [-30, 30]}])";
    DatasetSpec s1 = spec_of(fam), s2 = spec_of(fam);
    CHECK(s1.digest == s2.digest);
    for (std::size_t i : {0, 1, 17, 999}) {
        ItemPlan a = plan_item(s1, i), b = plan_item(s2, i);
        CHECK(a.seed == b.seed);
        CHECK(a.capture == b.capture);
        CHECK(a.scene.objects == b.scene.objects);
        CHECK(scenes::gltf_json(a.scene.scene) == scenes::gltf_json(b.scene.scene));
    }
    CHECK(plan_item(s1, 0).scene.objects != plan_item(s1, 1).scene.objects);
    CHECK_THROWS_AS(plan_item(s1, 1000), InputError);
    // Another seed is another dataset.
    auto j = s1.json;
    j["seed"] = 4;
    CHECK(parse_dataset_spec(j, "cfg.json", "").digest != s1.digest);
}

TEST_CASE("the stock dataset configs are valid", "[dataset]") {
    for (const char* name : {"dataset_mixed.json", "dataset_bench.json", "dataset_bench_large.json"}) {
        INFO(name);
        DatasetSpec s = load_dataset_spec(std::string(NLOS_SOURCE_DIR) + "/scenes/stock/" + name, "/tmp/unused");
        CHECK(s.output_dir == "/tmp/unused");
        for (std::size_t i = 0; i < std::min<std::size_t>(s.items, 5); ++i)
            CHECK_FALSE(plan_item(s, i).scene.scene.meshes.empty());
    }
}

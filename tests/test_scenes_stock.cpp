// The stock scenes in scenes/stock/: each capture config has exactly the keys of the README's
// capture config and points at a scene beside it; each .gltf is what the generator named in its asset.generator writes today
// (so make_stock.sh and the code agree), and the scenes sit where scenes/README.md says.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "scenes/gltf_writer.h"
#include "scenes/scene_kinds.h"

using namespace nlos;
using namespace nlos::scenes;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const fs::path kStock = fs::path(NLOS_SOURCE_DIR) / "scenes" / "stock";

std::string slurp(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    REQUIRE(f);
    std::ostringstream o;
    o << f.rdbuf();
    return o.str();
}

std::set<std::string> keys(const json& j) {
    std::set<std::string> k;
    for (auto it = j.begin(); it != j.end(); ++it) k.insert(it.key());
    return k;
}

// "nlos scene <kind> --a 1 --b x" -> kind and parameters.
void parse_generator(const std::string& g, std::string& kind, std::map<std::string, std::string>& params) {
    std::istringstream in(g);
    std::string w0, w1, key, val;
    in >> w0 >> w1 >> kind;
    REQUIRE(w0 == "nlos");
    REQUIRE(w1 == "scene");
    while (in >> key) {
        REQUIRE(key.rfind("--", 0) == 0);
        REQUIRE(in >> val);
        params[key.substr(2)] = val;
    }
}

}  // namespace

TEST_CASE("stock capture configs use the capture config schema and name existing scenes", "[scenes][stock]") {
    const std::vector<std::string> expected = {"letter4", "44i", "NLOS", "S", "bars", "three_patches", "room", "patch"};
    for (const auto& name : expected) {
        INFO(name);
        fs::path cfg = kStock / (name + ".json");
        REQUIRE(fs::exists(cfg));
        json j = json::parse(slurp(cfg));
        CHECK(keys(j) == std::set<std::string>{"scene", "relay_wall", "scan", "time", "render", "sensor", "output"});
        CHECK(keys(j["relay_wall"]) == std::set<std::string>{"center", "normal", "up", "size", "albedo"});
        CHECK(keys(j["scan"]) == std::set<std::string>{"type", "sensor_grid"});
        CHECK(keys(j["time"]) == std::set<std::string>{"bins", "bin_width_ps", "start_ps", "include_wall_legs"});
        CHECK(keys(j["render"]) == std::set<std::string>{"samples_per_point", "max_bounces", "per_bounce", "seed"});
        CHECK(keys(j["sensor"]) ==
              std::set<std::string>{"jitter_fwhm_ps", "photons_per_point", "dark_counts_per_bin", "ambient_per_bin"});
        CHECK(j["scan"]["type"] == "confocal");
        fs::path scene = kStock / j["scene"].get<std::string>();
        CHECK(fs::exists(scene));
        CHECK(fs::path(j["output"].get<std::string>()).is_relative());
        // The time window must hold the farthest confocal path: twice the distance from a wall
        // corner to the farthest corner of the scene's bounding box.
        json g = json::parse(slurp(scene));
        Vec3 lo(1e9, 1e9, 1e9), hi(-1e9, -1e9, -1e9);
        for (auto& acc : g["accessors"])
            if (acc.contains("min"))
                for (int k = 0; k < 3; ++k) {
                    lo[k] = std::min(lo[k], acc["min"][k].get<double>());
                    hi[k] = std::max(hi[k], acc["max"][k].get<double>());
                }
        double half_u = 0.5 * j["relay_wall"]["size"][0].get<double>(),
               half_v = 0.5 * j["relay_wall"]["size"][1].get<double>();
        double far = 0;
        for (double wx : {-half_u, half_u})
            for (double wy : {-half_v, half_v})
                for (double x : {lo.x, hi.x})
                    for (double y : {lo.y, hi.y})
                        for (double z : {lo.z, hi.z}) far = std::max(far, length(Vec3(x - wx, y - wy, z)));
        double window = j["time"]["bins"].get<double>() * j["time"]["bin_width_ps"].get<double>() * 1e-12 * 299792458.0;
        CHECK(window >= 2 * far);
        CHECK(lo.z > 0);  // hidden side of the wall
    }
}

TEST_CASE("stock .gltf files are exactly what their recorded generator writes", "[scenes][stock]") {
    int n = 0;
    for (const auto& e : fs::directory_iterator(kStock)) {
        if (e.path().extension() != ".gltf") continue;
        INFO(e.path().filename().string());
        std::string text = slurp(e.path());
        json g = json::parse(text);
        std::string kind;
        std::map<std::string, std::string> params;
        parse_generator(g["asset"]["generator"].get<std::string>(), kind, params);
        CHECK(gltf_json(build_scene(kind, params)) == text);
        ++n;
    }
    CHECK(n >= 8);
}

TEST_CASE("stock scenes sit at the documented depths", "[scenes][stock]") {
    auto bounds = [](const std::string& file) {
        json g = json::parse(slurp(kStock / file));
        std::string kind;
        std::map<std::string, std::string> params;
        parse_generator(g["asset"]["generator"].get<std::string>(), kind, params);
        return bounds_of(build_scene(kind, params));
    };
    Bounds l4 = bounds(("letter4.gltf"));
    CHECK(l4.lo.z >= 0.5);
    CHECK(l4.hi.z <= 1.0);
    Bounds room = bounds("room.gltf");
    CHECK(room.lo.z == Approx(0.5));
    CHECK(room.hi.z == Approx(2.5));
    Bounds patch = bounds("patch.gltf");
    CHECK(patch.hi.x - patch.lo.x == Approx(0.2));
    CHECK(patch.lo.z == Approx(0.8));
}

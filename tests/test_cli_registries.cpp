// The tables behind the extension points (core/registry.h): reconstruction methods, scene kinds,
// dataset families and subcommands. A name that is in none is refused with an InputError listing
// the known names; each method runs under its own name; the shelf and room families are their
// scene kinds with the parameters drawn.
#include <catch2/catch.hpp>

#include <filesystem>
#include <functional>
#include <string>

#include "cli_run.h"
#include "core/error.h"
#include "core/registry.h"
#include "dataset/families.h"
#include "dataset/item.h"
#include "dataset/spec.h"
#include "recon/method.h"
#include "recon/synthetic.h"
#include "scenes/gltf_writer.h"
#include "scenes/scene_kinds.h"

using namespace nlos;

namespace {

struct Entry {
    std::string name, description;
};

std::string input_error(const std::function<void()>& f) {
    try {
        f();
    } catch (const InputError& e) { return e.what(); }
    return "";
}

template <class Table>
std::string names_of(const Table& t) {
    std::string s;
    for (auto& e : t) s += (s.empty() ? "" : ", ") + e.name;
    return s;
}

}  // namespace

TEST_CASE("a registry keeps its order, finds by name and refuses other names", "[registry]") {
    Registry<Entry> r({{"b", "second letter"}, {"a", "first letter"}});
    CHECK(r.size() == 2);
    CHECK(r.entries()[0].name == "b");
    CHECK(r.names() == "b, a");
    REQUIRE(r.find("a") != nullptr);
    CHECK(r.find("a")->description == "first letter");
    CHECK(r.find("c") == nullptr);
    CHECK(&r.get("b", "--x", "letter") == &r.entries()[0]);
    CHECK(input_error([&] { r.get("c", "--x", "letter"); }) == "--x: unknown letter 'c' (known: b, a)");
    CHECK_THROWS_AS(Registry<Entry>({{"a", ""}, {"a", ""}}), Error);
}

TEST_CASE("an unknown method, scene kind or family is refused with the known names", "[registry]") {
    CHECK(input_error([] { recon::find_method("no-such-method"); }) ==
          "--method: unknown method 'no-such-method' (known: " + names_of(recon::methods()) + ")");
    CHECK(names_of(recon::methods()) ==
          "bp, fbp, fk, lct, pf-lct, rsd, rsd-fresnel, rsd-perspective, rsd-photo, rsd-transient");
    CHECK(input_error([] { scenes::build_scene("teapot", {}); }) ==
          "scene: unknown kind 'teapot' (known: patch, text, bars, three_patches, room, shelf)");
    auto j = nlohmann::json::parse(R"({"seed": 1, "items": 1, "output_dir": "out", "families": [{"family": "teapot"}],
                                       "capture": {"scan": {"sensor_grid": [4, 4]}, "time": {"bins": 16}}})");
    CHECK(input_error([&] { dataset::parse_dataset_spec(j, "cfg.json", ""); }) ==
          "cfg.json: families[0]: family: unknown family \"teapot\" (known: letters, patches, composition, shelf, "
          "room, models)");
}

TEST_CASE("every method runs under its own name, whatever Params::method says", "[registry]") {
    recon::SynthOptions o;
    o.bins = 128;
    o.delta_t = 0.01;
    Capture c = recon::synth_confocal({{Vec3(0.05, 0, 0.4)}}, 16, 16, 0.6, o);
    for (const recon::MethodInfo& m : recon::methods()) {
        INFO(m.name);
        recon::Params p;
        p.quiet = true;
        p.method = "somebody else";
        Volume v = m.run(c, p);
        CHECK(v.info["method"] == m.name);
    }
}

TEST_CASE("the shelf and room families are their scene kinds with the parameters drawn", "[registry]") {
    for (const std::string kind : {"shelf", "room"}) {
        INFO(kind);
        const scenes::SceneKind& k = scenes::scene_kinds().get(kind, "", "kind");
        const dataset::FamilyKind& f = dataset::family_kinds().get(kind, "", "family");
        REQUIRE(f.params.size() == k.params.size());
        for (std::size_t i = 0; i < k.params.size(); ++i) {
            CHECK(f.params[i].key == k.params[i].name);
            CHECK(f.params[i].value == std::stod(k.params[i].default_value));
            CHECK(f.params[i].integer == k.params[i].integer);
        }
        // At the defaults the family's scene is the kind's default scene, mesh for mesh.
        auto j =
            nlohmann::json::parse(R"({"seed": 1, "items": 1, "output_dir": "out", "families": [{"family": ")" + kind +
                                  R"("}], "capture": {"scan": {"sensor_grid": [4, 4]}, "time": {"bins": 16}}})");
        dataset::DatasetSpec s = dataset::parse_dataset_spec(j, "cfg.json", "");
        scenes::SceneModel drawn = dataset::plan_item(s, 0).scene.scene;
        scenes::SceneModel made = scenes::build_scene(kind, {});
        made.name = drawn.name;
        made.generator = drawn.generator;
        CHECK(scenes::gltf_json(drawn) == scenes::gltf_json(made));
    }
}

TEST_CASE("nlos lists every command of its table", "[registry][cli]") {
    const std::string dir = test::scratch_dir("registries");
    test::CliRun r = test::run_cli("--help", dir);
    test::CliRun unknown = test::run_cli("teapot", dir);
    std::filesystem::remove_all(dir);
    CHECK(r.code == 0);
    for (const char* name : {"analyze", "convert", "dataset", "info", "recon", "render", "scene"}) {
        INFO(name);
        CHECK(r.out.find(std::string("  ") + name + " ") != std::string::npos);
    }
    CHECK(unknown.code == 2);
}

// nlos scene <kind> [--param value ...] -o scene.gltf: writes a parametric hidden scene as glTF 2.0.
#include <cstdio>
#include <map>
#include <memory>

#include "apps/command.h"
#include "core/atomic_file.h"
#include "scenes/gltf_writer.h"
#include "scenes/scene_kinds.h"

namespace {

struct KindOptions {
    CLI::App* app = nullptr;
    std::string kind, output;
    std::map<std::string, std::string> values;
    std::map<std::string, CLI::Option*> options;
};

std::function<int()> setup(CLI::App& app) {
    app.require_subcommand(1);
    auto kinds = std::make_shared<std::vector<std::unique_ptr<KindOptions>>>();
    for (const auto& k : nlos::scenes::scene_kinds()) {
        auto ko = std::make_unique<KindOptions>();
        ko->kind = k.name;
        ko->app = app.add_subcommand(k.name, k.description);
        ko->app->add_option("-o,--output", ko->output, "Output .gltf file")->required();
        for (const auto& p : k.params) {
            std::string& slot = ko->values[p.name];
            ko->options[p.name] = ko->app->add_option("--" + p.name, slot, p.help)->default_str(p.default_value);
        }
        kinds->push_back(std::move(ko));
    }
    // Set after the kinds are added, which would otherwise inherit it.
    app.footer(nlos::scenes::scene_kinds_help() +
               "World frame: metres, y up; relay wall at z = 0 (normal +z), hidden scene at z > 0.\n"
               "patch, text and bars may add the relay wall as a node of any shape (--wall plane, step or\n"
               "cylinder): the renderer then scans its frame's grid projected onto it (scenes/README.md).\n"
               "Example: nlos scene text --text NLOS --center 0,0,1 -o nlos.gltf\n"
               "Example: nlos scene patch --width 0.04 --height 0.04 --wall step --wall_step 0.15 -o step.gltf");
    return std::function<int()>([kinds]() {
        for (auto& ko : *kinds) {
            if (!ko->app->parsed()) continue;
            nlos::check_output_path(ko->output);
            std::map<std::string, std::string> given;
            for (auto& [name, opt] : ko->options)
                if (opt->count() > 0) given[name] = ko->values[name];
            nlos::scenes::SceneModel s = nlos::scenes::build_scene(ko->kind, given);
            nlos::scenes::write_gltf(s, ko->output);
            std::size_t tris = 0;
            for (auto& m : s.meshes) tris += m.triangle_count();
            nlos::scenes::Bounds b = nlos::scenes::bounds_of(s);
            std::printf(
                "wrote %s: %zu nodes, %zu triangles, area %.6g m^2, bounds x [%.4g, %.4g] y [%.4g, %.4g] z [%.4g, "
                "%.4g] m\n",
                ko->output.c_str(), s.meshes.size(), tris, s.area(), b.lo.x, b.hi.x, b.lo.y, b.hi.y, b.lo.z, b.hi.z);
            return 0;
        }
        return 1;
    });
}

}  // namespace

nlos::app::Command nlos::app::scene_command() {
    return {"scene", "Write a parametric hidden scene (patch, letters, bars, ...) as glTF 2.0", setup};
}

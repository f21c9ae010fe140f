// One render as both front ends make it: `nlos render` (apps/cmd_render.cpp) and nlos.render()
// (python/src/bind_render.cpp): the arguments checked, the config read (from a file, or JSON text),
// --seed applied, the output files checked (prepare()), the capture rendered, written and
// summarised. A RenderJob holds every parameter of the run (its fields are filled from
// render_options(), the one declaration of the parameters); the front ends only parse their
// arguments into it and map its errors to exit codes or Python exceptions.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "render/config.h"
#include "render/options.h"
#include "render/render.h"

namespace nlos::render {

struct RenderJob {
    std::string config;       // the config file ("": the JSON text below)
    std::string output;       // the capture file ("": the config's "output" when config_output)
    long long seed = -1;      // -1: the config's render.seed
    RenderRun run{0, false};  // threads (0: all cores), quiet (progress shown unless set)
    // What the front end adds beside the declared options: the config as JSON text (named
    // `config_name` in errors; relative paths from the working folder) when `config` is empty, a
    // scene replacing the config's "scene", and whether the config's "output" is written when
    // `output` is empty (the CLI's way; nlos.render() writes only what it is given).
    std::string config_text, config_name = "config";
    std::optional<std::string> scene;
    bool config_output = true;
    RenderConfig cfg;  // the config read (by prepare(), or load / parse)

    // Every step before the render, in this order: check_arguments, the config read (load or
    // parse), apply_seed, output_from_config (when config_output), check_outputs.
    void prepare();
    // --threads and --seed (InputError naming the flag for a negative count).
    void check_arguments() const;
    // The config from a JSON file (relative paths from its folder), its "scene" replaced by
    // `scene` when one is given.
    void load(const std::string& path, const std::optional<std::string>& scene = std::nullopt);
    // The config from JSON text named `name` in errors (relative paths from the working folder).
    void parse(const std::string& json_text, const std::string& name,
               const std::optional<std::string>& scene = std::nullopt);
    // --seed over render.seed (also in the config recorded in scene_info).
    void apply_seed();
    // output, or else the config's "output"; InputError when neither names a file.
    void output_from_config();
    // The files written: the capture and, with render.per_bounce, one per bounce order (empty
    // without an output).
    std::vector<std::string> output_files() const;
    void check_outputs() const;  // check_output_path of each
    RenderOutput render() const;
    void write(const RenderOutput& r) const;  // when output is set
    // The one-line summary `nlos render` prints on stderr.
    std::string summary(const RenderOutput& r, double seconds) const;
};

// --- The parameters: one declaration each ------------------------------------------------------

using RenderOption = JobOption<RenderJob>;

// Every parameter of a render, in the order of `nlos render --help`.
const std::vector<RenderOption>& render_options();

}  // namespace nlos::render

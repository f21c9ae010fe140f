#include "render/render_job.h"

#include <cstdio>
#include <filesystem>
#include <string>

#include "core/atomic_file.h"
#include "core/capture_io.h"
#include "core/config.h"
#include "core/error.h"
#include "core/format.h"
#include "core/memory.h"
#include "core/progress.h"
#include "core/threads.h"

namespace nlos::render {

void RenderJob::prepare() {
    check_arguments();
    if (!config.empty())
        load(config, scene);
    else
        parse(config_text, config_name, scene);
    apply_seed();
    if (config_output) output_from_config();
    check_outputs();
}

void RenderJob::check_arguments() const {
    check_thread_count(run.threads);
    if (seed < -1) throw InputError("--seed", "must be >= 0");
}

void RenderJob::load(const std::string& path, const std::optional<std::string>& scene) {
    nlohmann::json j = ConfigNode::load(path).json();  // InputError for missing / malformed files
    if (scene) j["scene"] = *scene;
    cfg = parse_render_config(j, path, std::filesystem::path(path).parent_path().string());
}

void RenderJob::parse(const std::string& json_text, const std::string& name, const std::optional<std::string>& scene) {
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(json_text);
    } catch (const nlohmann::json::parse_error& e) { throw InputError(name, std::string("not JSON: ") + e.what()); }
    if (scene) {
        if (!j.is_object()) throw InputError(name, "config must be a JSON object");
        j["scene"] = *scene;
    }
    cfg = parse_render_config(j, name, "");
}

void RenderJob::apply_seed() {
    if (seed < 0) return;
    cfg.seed = static_cast<std::uint64_t>(seed);
    cfg.json["render"]["seed"] = seed;
}

void RenderJob::output_from_config() {
    if (output.empty()) output = cfg.output;
    if (output.empty()) throw InputError(cfg.file + ": output", "no output file: give \"output\" or -o");
}

std::vector<std::string> RenderJob::output_files() const {
    std::vector<std::string> f;
    if (output.empty()) return f;
    f.push_back(output);
    if (cfg.per_bounce)
        for (int k = 3; k <= cfg.max_bounces; ++k) f.push_back(bounce_path(output, k));
    return f;
}

void RenderJob::check_outputs() const {
    for (const std::string& f : output_files()) check_output_path(f);
}

RenderOutput RenderJob::render() const { return render_capture(cfg, run); }

void RenderJob::write(const RenderOutput& r) const {
    if (output.empty()) return;
    write_capture(output, r.capture);
    for (std::size_t i = 0; i < r.per_bounce.size(); ++i)
        write_capture(bounce_path(output, r.bounce_orders[i]), r.per_bounce[i]);
}

std::string RenderJob::summary(const RenderOutput& r, double seconds) const {
    const double s = r.seconds > 0 ? r.seconds : 1e-9;
    // Without paths (the deterministic third bounce alone) there is no path rate to give.
    char rate[64] = "";
    if (r.paths > 0) std::snprintf(rate, sizeof rate, " %.3g paths/s,", r.paths / s);
    const char* format = "render: %s in %s (tracing %s):%s %.3g rays/s, peak memory %s\n";
    const std::string total = format_seconds(seconds), tracing = format_seconds(r.seconds),
                      peak = format_bytes(peak_memory_bytes());
    std::string line(1, '\0');
    for (int pass = 0; pass < 2; ++pass) {  // the length, then the text
        const int n = std::snprintf(line.data(), line.size(), format, output.c_str(), total.c_str(), tracing.c_str(),
                                    rate, r.rays / s, peak.c_str());
        if (n < 0) return "";
        if (static_cast<std::size_t>(n) < line.size()) break;
        line.assign(static_cast<std::size_t>(n) + 1, '\0');
    }
    line.resize(std::char_traits<char>::length(line.c_str()));
    return line;
}

// --- The declarations -----------------------------------------------------------------------------

namespace {

// One declaration: flags, type, the field (a captureless lambda), help, the CLI's check, then the
// Python docstring's paragraph.
RenderOption opt(std::string flags, OptionType type, JobFieldRef<RenderJob> field, std::string help, OptionCheck check,
                 std::string doc) {
    return {std::move(flags), "", type, field, std::move(help), OptionPlace::Optional, check, std::move(doc), false};
}

// clang-format off
#define NLOS_FIELD(expr) (+[](RenderJob& j) -> auto& { return j.expr; })
// clang-format on

std::vector<RenderOption> declare() {
    using T = OptionType;
    const OptionCheck none = OptionCheck::None, non_negative = OptionCheck::NonNegative;
    std::vector<RenderOption> t;
    // Python's first argument takes a dict too: nlos.render() documents it.
    t.push_back(opt("config", T::Path, NLOS_FIELD(config), "Capture config (JSON)", none, ""));
    t.back().place = OptionPlace::Positional;
    t.push_back(opt("-o,--output", T::Path, NLOS_FIELD(output),
                    "Output capture (.h5); default: the config's \"output\"", none,
                    "also write the capture there (and the per-bounce files with render.per_bounce), as the CLI "
                    "writes its output: atomically, so an error or Ctrl-C leaves no file."));
    t.push_back(opt("--threads", T::Integer, NLOS_FIELD(run.threads),
                    "Worker threads (0: all cores); the output does not depend on it", non_negative,
                    "worker threads (0: all cores); the result does not depend on it."));
    t.back().python_positional = true;
    t.push_back(opt("--seed", T::Seed, NLOS_FIELD(seed), "Random seed (overrides render.seed)", non_negative,
                    "overrides render.seed (``--seed``)."));
    t.back().python_positional = true;
    t.push_back(opt("-q,--quiet", T::Flag, NLOS_FIELD(run.quiet), "No progress output", none,
                    "False prints the CLI's progress line on stderr."));
    return t;
}

#undef NLOS_FIELD

}  // namespace

const std::vector<RenderOption>& render_options() {
    static const std::vector<RenderOption> t = declare();
    return t;
}

}  // namespace nlos::render

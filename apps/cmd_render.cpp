// nlos render capture.json [-o out.h5] [--threads N] [--seed S] [--quiet]
#include <cstdio>
#include <memory>

#include "apps/command.h"
#include "core/atomic_file.h"
#include "core/capture_io.h"
#include "core/error.h"
#include "core/memory.h"
#include "core/progress.h"
#include "render/config.h"
#include "render/render.h"

namespace {

struct RenderArgs {
    std::string config, output;
    int threads = 0;
    long long seed = -1;
    bool quiet = false;
};

std::function<int()> setup(CLI::App& app) {
    auto a = std::make_shared<RenderArgs>();
    app.add_option("config", a->config, "Capture config (JSON)")->required();
    app.add_option("-o,--output", a->output, "Output capture (.h5); default: the config's \"output\"");
    app.add_option("--threads", a->threads, "Worker threads (0: all cores); the output does not depend on it")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--seed", a->seed, "Random seed (overrides render.seed)")->check(CLI::NonNegativeNumber);
    app.add_flag("-q,--quiet", a->quiet, "No progress output");
    return std::function<int()>([a]() {
        nlos::Timer timer;
        nlos::render::RenderConfig cfg = nlos::render::load_render_config(a->config);
        if (a->seed >= 0) {
            cfg.seed = static_cast<std::uint64_t>(a->seed);
            cfg.json["render"]["seed"] = a->seed;
        }
        std::string out = a->output.empty() ? cfg.output : a->output;
        if (out.empty()) throw nlos::InputError(a->config + ": output", "no output file: give \"output\" or -o");
        nlos::check_output_path(out);
        if (cfg.per_bounce)
            for (int k = 3; k <= cfg.max_bounces; ++k) nlos::check_output_path(nlos::render::bounce_path(out, k));
        nlos::render::RenderRun run;
        run.threads = a->threads;
        run.quiet = a->quiet;
        nlos::render::RenderOutput r = nlos::render::render_capture(cfg, run);
        nlos::write_capture(out, r.capture);
        for (std::size_t i = 0; i < r.per_bounce.size(); ++i)
            nlos::write_capture(nlos::render::bounce_path(out, r.bounce_orders[i]), r.per_bounce[i]);
        double s = r.seconds > 0 ? r.seconds : 1e-9;
        std::fprintf(stderr, "render: %s in %s (tracing %s): %.3g paths/s, %.3g rays/s, peak memory %s\n", out.c_str(),
                     nlos::format_seconds(timer.seconds()).c_str(), nlos::format_seconds(r.seconds).c_str(),
                     r.paths / s, r.rays / s, nlos::format_bytes(nlos::peak_memory_bytes()).c_str());
        return 0;
    });
}

}  // namespace

nlos::app::Command nlos::app::render_command() {
    return {"render", "Render a transient capture (tal HDF5) from a glTF scene and a capture config", setup};
}

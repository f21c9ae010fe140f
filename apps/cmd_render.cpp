// nlos render capture.json [-o out.h5] [--threads N] [--seed S] [--quiet]: a render::RenderJob
// (render/render_job.h) from the parsed options.
#include <cstdio>
#include <memory>

#include "apps/command.h"
#include "core/progress.h"
#include "render/render_job.h"

namespace {

struct RenderArgs {
    std::string config;
    nlos::render::RenderJob job;
};

std::function<int()> setup(CLI::App& app) {
    auto a = std::make_shared<RenderArgs>();
    nlos::render::RenderJob& job = a->job;
    app.add_option("config", a->config, "Capture config (JSON)")->required();
    app.add_option("-o,--output", job.output, "Output capture (.h5); default: the config's \"output\"");
    app.add_option("--threads", job.run.threads, "Worker threads (0: all cores); the output does not depend on it")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--seed", job.seed, "Random seed (overrides render.seed)")->check(CLI::NonNegativeNumber);
    app.add_flag("-q,--quiet", job.run.quiet, "No progress output");
    return std::function<int()>([a]() {
        nlos::Timer timer;
        nlos::render::RenderJob& job = a->job;
        job.load(a->config);
        job.apply_seed();
        job.output_from_config();
        job.check_outputs();
        const nlos::render::RenderOutput r = job.render();
        job.write(r);
        std::fputs(job.summary(r, timer.seconds()).c_str(), stderr);
        return 0;
    });
}

}  // namespace

nlos::app::Command nlos::app::render_command() {
    return {"render", "Render a transient capture (tal HDF5) from a glTF scene and a capture config", setup};
}

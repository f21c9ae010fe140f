// nlos render capture.json [-o out.h5] [--threads N] [--seed S] [--quiet]: a render::RenderJob
// (render/render_job.h) from the options its declarations make (render_options()).
#include <cstdio>
#include <memory>

#include "apps/command.h"
#include "apps/job_options.h"
#include "core/progress.h"
#include "render/render_job.h"

namespace {

std::function<int()> setup(CLI::App& app) {
    auto job = std::make_shared<nlos::render::RenderJob>();
    nlos::app::add_job_options(app, nlos::render::render_options(), *job);
    return std::function<int()>([job]() {
        nlos::Timer timer;
        job->prepare();
        const nlos::render::RenderOutput r = job->render();
        job->write(r);
        std::fputs(job->summary(r, timer.seconds()).c_str(), stderr);
        return 0;
    });
}

}  // namespace

nlos::app::Command nlos::app::render_command() {
    return {"render", "Render a transient capture (tal HDF5) from a glTF scene and a capture config", setup};
}

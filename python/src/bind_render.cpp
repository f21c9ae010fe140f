// nlos._render: `nlos render` (apps/cmd_render.cpp) as a function returning the capture: the same
// render::RenderJob (render/render_job.h), from a config file or JSON text.
#include <optional>

#include "python/src/bindings.h"
#include "python/src/call.h"
#include "render/render_job.h"

namespace nlos::pyglue {

namespace {

py::object render(py::object config_json, py::object config_path, const std::string& config_name, py::object scene,
                  int threads, long long seed, py::object output, bool quiet, py::object progress) {
    std::vector<std::string> paths;
    std::string path = config_path.is_none() ? "" : config_path.cast<std::string>();
    render::RenderJob job;
    job.output = output.is_none() ? "" : output.cast<std::string>();
    job.seed = seed;
    job.run.threads = threads;
    job.run.quiet = quiet;
    if (!path.empty()) paths.push_back(path);
    if (!job.output.empty()) paths.push_back(job.output);
    job.check_arguments();
    return guarded(paths, [&]() -> py::object {
        std::optional<std::string> scene_path;
        if (!scene.is_none()) scene_path = scene.cast<std::string>();
        if (!path.empty())
            job.load(path, scene_path);
        else
            job.parse(config_json.cast<std::string>(), config_name, scene_path);
        paths.push_back(job.cfg.scene_path);
        job.apply_seed();
        job.check_outputs();
        render::RenderOutput r = run_call(
            [&] {
                render::RenderOutput r = job.render();
                throw_if_cancelled();
                std::lock_guard<std::mutex> io(hdf5_mutex());
                job.write(r);
                return r;
            },
            progress);
        auto o = std::make_shared<CaptureObj>();
        *o->c = std::move(r.capture);
        o->path = job.output;
        for (std::size_t i = 0; i < r.per_bounce.size(); ++i) {
            auto b = std::make_shared<CaptureObj>();
            *b->c = std::move(r.per_bounce[i]);
            if (!job.output.empty()) b->path = render::bounce_path(job.output, r.bounce_orders[i]);
            o->bounces[py::int_(r.bounce_orders[i])] = py::cast(b);
        }
        o->stats = {{"paths", r.paths}, {"rays", r.rays}, {"seconds", r.seconds}};
        return py::cast(o);
    });
}

}  // namespace

void bind_render(py::module_& m) {
    m.def("_render", &render, py::arg("config_json"), py::arg("config_path"), py::arg("config_name"), py::arg("scene"),
          py::arg("threads"), py::arg("seed"), py::arg("output"), py::arg("quiet"), py::arg("progress"),
          "Internal: nlos.render() after its arguments are normalised (see nlos.render).");
}

}  // namespace nlos::pyglue

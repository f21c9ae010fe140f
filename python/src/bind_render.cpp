// nlos._render: `nlos render` (apps/cmd_render.cpp) as a function returning the capture.
#include <filesystem>

#include "core/atomic_file.h"
#include "core/config.h"
#include "core/threads.h"
#include "python/src/bindings.h"
#include "python/src/call.h"
#include "render/config.h"
#include "render/render.h"

namespace nlos::pyglue {

namespace {

py::object render(py::object config_json, py::object config_path, const std::string& config_name, py::object scene,
                  int threads, long long seed, py::object output, bool quiet, py::object progress) {
    std::vector<std::string> paths;
    std::string path = config_path.is_none() ? "" : config_path.cast<std::string>();
    std::string out = output.is_none() ? "" : output.cast<std::string>();
    if (!path.empty()) paths.push_back(path);
    if (!out.empty()) paths.push_back(out);
    check_thread_count(threads);
    if (seed < -1) throw InputError("--seed", "must be >= 0");
    return guarded(paths, [&]() -> py::object {
        // apps/cmd_render.cpp's steps: the config (load_render_config, or a dict parsed the same way),
        // --seed, the output checks, render_capture, write_capture for the capture and each bounce.
        render::RenderConfig cfg;
        if (!path.empty()) {
            nlohmann::json j = ConfigNode::load(path).json();
            if (!scene.is_none()) j["scene"] = scene.cast<std::string>();
            cfg = render::parse_render_config(j, path, std::filesystem::path(path).parent_path().string());
        } else {
            nlohmann::json j;
            try {
                j = nlohmann::json::parse(config_json.cast<std::string>());
            } catch (const nlohmann::json::parse_error& e) {
                throw InputError(config_name, std::string("not JSON: ") + e.what());
            }
            if (!scene.is_none()) {
                if (!j.is_object()) throw InputError(config_name, "config must be a JSON object");
                j["scene"] = scene.cast<std::string>();
            }
            cfg = render::parse_render_config(j, config_name, "");
        }
        paths.push_back(cfg.scene_path);
        if (seed >= 0) {
            cfg.seed = static_cast<std::uint64_t>(seed);
            cfg.json["render"]["seed"] = seed;
        }
        if (!out.empty()) {
            check_output_path(out);
            if (cfg.per_bounce)
                for (int k = 3; k <= cfg.max_bounces; ++k) check_output_path(render::bounce_path(out, k));
        }
        render::RenderRun run;
        run.threads = threads;
        run.quiet = quiet;
        render::RenderOutput r = run_call(
            [&] {
                render::RenderOutput r = render::render_capture(cfg, run);
                throw_if_cancelled();
                if (!out.empty()) {
                    std::lock_guard<std::mutex> io(hdf5_mutex());
                    write_capture(out, r.capture);
                    for (std::size_t i = 0; i < r.per_bounce.size(); ++i)
                        write_capture(render::bounce_path(out, r.bounce_orders[i]), r.per_bounce[i]);
                }
                return r;
            },
            progress);
        auto o = std::make_shared<CaptureObj>();
        *o->c = std::move(r.capture);
        o->path = out;
        for (std::size_t i = 0; i < r.per_bounce.size(); ++i) {
            auto b = std::make_shared<CaptureObj>();
            *b->c = std::move(r.per_bounce[i]);
            if (!out.empty()) b->path = render::bounce_path(out, r.bounce_orders[i]);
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

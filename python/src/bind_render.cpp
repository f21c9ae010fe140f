// nlos._render: `nlos render` (apps/cmd_render.cpp) as a function returning the capture: the same
// render::RenderJob (render/render_job.h), from a config file or JSON text. Its keywords are the
// declarations of render::render_options() (nlos.render()'s signature and docstring are made from
// _render_options() in python/nlos/__init__.py); this file converts.
#include <optional>

#include "python/src/bindings.h"
#include "python/src/call.h"
#include "render/render_job.h"

namespace nlos::pyglue {

namespace {

using render::OptionPlace;
using render::OptionType;
using render::RenderJob;
using render::RenderOption;

// The job render() starts from: the library's defaults, quiet (a Python call prints no progress
// unless asked), writing only the output it is given.
RenderJob python_defaults() {
    RenderJob job;
    job.run.quiet = true;
    job.config_output = false;
    return job;
}

// One declaration read as a keyword into its field of `job` (the field's value is the default).
void read_keyword(Kwargs& k, py::dict& kwargs, const RenderOption& o, RenderJob& job) {
    const std::string kw = o.keyword();
    std::visit(
        [&](auto get) {
            auto& f = get(job);
            using V = std::decay_t<decltype(f)>;
            if constexpr (std::is_same_v<V, std::string>) {
                if (o.type == OptionType::Path) {
                    if (k.has(kw)) f = fspath(kwargs[py::str(kw)], "render(): " + kw);
                } else {
                    f = k.string(kw, f);
                }
            } else if constexpr (std::is_same_v<V, bool>) {
                f = k.boolean(kw, f);
            } else if constexpr (std::is_same_v<V, int> || std::is_same_v<V, long long>) {
                if (o.type == OptionType::Seed)
                    f = static_cast<V>(k.integer_or_none(kw, f, 0));
                else
                    f = static_cast<V>(k.integer(kw, f));
            } else {
                throw std::logic_error("render(): " + kw + ": no Python conversion for its type");
            }
        },
        o.field);
}

// The keywords as a job (TypeError for an unknown keyword or a wrong type).
RenderJob parse_keywords(py::dict kwargs) {
    Kwargs k(kwargs, "render()");
    RenderJob job = python_defaults();
    for (const RenderOption& o : render::render_options())
        if (o.place != OptionPlace::Positional) read_keyword(k, kwargs, o, job);
    k.finish();
    return job;
}

py::object capture_object(render::RenderOutput& r, const RenderJob& job) {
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
}

py::object render(py::object config_json, py::object config_path, const std::string& config_name, py::object scene,
                  py::dict kwargs, py::object progress) {
    RenderJob job = parse_keywords(kwargs);
    std::vector<std::string> paths;
    if (!config_path.is_none()) job.config = config_path.cast<std::string>();
    if (job.config.empty()) job.config_text = config_json.cast<std::string>();
    job.config_name = config_name;
    if (!scene.is_none()) job.scene = scene.cast<std::string>();
    if (!job.config.empty()) paths.push_back(job.config);
    if (!job.output.empty()) paths.push_back(job.output);
    return guarded(paths, [&]() -> py::object {
        job.prepare();
        paths.push_back(job.cfg.scene_path);
        render::RenderOutput r = run_call(
            [&] {
                render::RenderOutput r = job.render();
                throw_if_cancelled();
                std::lock_guard<std::mutex> io(hdf5_mutex());
                job.write(r);
                return r;
            },
            progress);
        return capture_object(r, job);
    });
}

// A default as Python's signature shows it: None for an unset path or seed.
py::object python_value(const RenderOption& o, RenderJob job) {
    return std::visit(
        [&](auto get) -> py::object {
            const auto& f = get(job);
            using V = std::decay_t<decltype(f)>;
            if constexpr (std::is_same_v<V, std::string>) {
                if (f.empty() && o.type == OptionType::Path) return py::none();
                return py::str(f);
            } else if constexpr (std::is_same_v<V, bool>) {
                return py::bool_(f);
            } else if constexpr (std::is_same_v<V, std::vector<std::size_t>>) {
                return py::cast(f);
            } else {
                if (o.type == OptionType::Seed && f < 0) return py::none();
                return py::int_(f);
            }
        },
        o.field);
}

// The declarations as Python sees them (nlos.render()'s signature and docstring, the tests):
// keyword (None for the config), flag, type, unit, the CLI's and render()'s defaults (as text, and
// render()'s as the signature's value), help, docstring paragraph, whether Python takes it by
// position.
py::list option_table() {
    static const char* const types[] = {"path", "text", "integer", "count", "items", "seed", "flag"};
    const RenderJob cli, py_job = python_defaults();
    py::list out;
    for (const RenderOption& o : render::render_options()) {
        py::dict d;
        d["keyword"] = o.place == OptionPlace::Positional ? py::object(py::none()) : py::object(py::str(o.keyword()));
        d["flag"] = o.flags;
        d["type"] = types[static_cast<int>(o.type)];
        d["unit"] = o.unit;
        d["default"] = render::option_value_text(o, cli);
        d["python_default"] = render::option_value_text(o, py_job);
        d["python_value"] = python_value(o, py_job);
        d["help"] = o.help;
        d["doc"] = o.doc;
        d["python_positional"] = o.python_positional;
        d["non_negative"] = o.check == render::OptionCheck::NonNegative;
        out.append(d);
    }
    return out;
}

// What render() would run with for these keywords: keyword -> the value as text.
py::dict parsed_keywords(py::dict kwargs) {
    const RenderJob job = parse_keywords(kwargs);
    py::dict d;
    for (const RenderOption& o : render::render_options())
        if (o.place != OptionPlace::Positional) d[py::str(o.keyword())] = render::option_value_text(o, job);
    return d;
}

}  // namespace

void bind_render(py::module_& m) {
    m.def("_render", &render, py::arg("config_json"), py::arg("config_path"), py::arg("config_name"), py::arg("scene"),
          py::arg("kwargs"), py::arg("progress"),
          "Internal: nlos.render() after its config and scene are normalised (see nlos.render).");
    m.def("_render_options", option_table,
          "Internal: the declaration of every parameter of nlos.render() / `nlos render` (render/render_job.h).");
    m.def("_render_parse", parsed_keywords, py::arg("kwargs"),
          "Internal: the parameters render() would run with for these keywords (values as text).");
}

}  // namespace nlos::pyglue

// nlos._recon: `nlos recon` (apps/cmd_recon.cpp) as a function from a capture to a volume. Every
// option of `nlos recon --help` is a keyword of the same name (dashes as underscores; -o is
// `output`), the capture and --method are the positional arguments. Both the keywords and the run
// come from the library (recon/recon_job.h: recon_options() and ReconJob); this file converts.
#include <algorithm>
#include <cmath>

#include "core/fft.h"
#include "core/threads.h"
#include "python/src/bindings.h"
#include "python/src/call.h"
#include "recon/method.h"
#include "recon/recon_job.h"

namespace nlos::pyglue {

namespace {

using recon::OptionPlace;
using recon::OptionType;
using recon::ReconJob;
using recon::ReconOption;

// The keywords, in `nlos recon --help` order.
std::vector<std::string> parameter_names() {
    std::vector<std::string> n;
    for (const ReconOption& o : recon::recon_options())
        if (o.place != OptionPlace::Positional) n.push_back(o.keyword());
    return n;
}

// The job recon() starts from: the library's defaults, quiet (a Python call prints no progress
// unless asked).
ReconJob python_defaults() {
    ReconJob job;
    job.p.quiet = true;
    return job;
}

// One declaration read as a keyword into its field of `job` (the field's value is the default).
void read_keyword(Kwargs& k, py::dict& kwargs, const ReconOption& o, ReconJob& job) {
    const std::string kw = o.keyword();
    std::visit(
        [&](auto get) {
            auto& f = get(job);
            using V = std::decay_t<decltype(f)>;
            if constexpr (std::is_same_v<V, std::string>) {
                if (o.type == OptionType::Path) {
                    if (k.has(kw)) f = fspath(kwargs[py::str(kw)], "recon(): " + kw);
                    return;
                }
                // A number is taken too, spelled as the CLI would get it.
                if (o.type == OptionType::TextOrNumber && k.has(kw) && !py::isinstance<py::str>(kwargs[py::str(kw)]))
                    kwargs[py::str(kw)] = py::str(py::repr(kwargs[py::str(kw)]));
                f = k.string(kw, f);
            } else if constexpr (std::is_same_v<V, bool>) {
                f = k.boolean(kw, f);
            } else if constexpr (std::is_same_v<V, int>) {
                f = static_cast<int>(k.integer(kw, f));
            } else if constexpr (std::is_same_v<V, std::size_t>) {
                f = static_cast<std::size_t>(k.integer(kw, static_cast<long long>(f), o.min));
            } else {
                const bool may_be_auto = o.type == OptionType::NumberOrAuto || o.type == OptionType::PositiveOrAuto;
                f = k.number(kw, f, may_be_auto);
            }
        },
        o.field);
}

// The keywords as a job (TypeError for an unknown keyword); `mat_given`: a .mat option was passed.
ReconJob parse_keywords(const std::string& method, py::dict kwargs, bool& mat_given) {
    Kwargs k(kwargs, "recon()");
    ReconJob job = python_defaults();
    job.p.method = method;
    mat_given = false;
    for (const ReconOption& o : recon::recon_options()) {
        if (o.place == OptionPlace::Positional) continue;
        read_keyword(k, kwargs, o, job);
        if (o.mat && k.has(o.keyword())) mat_given = true;
    }
    k.finish();
    return job;
}

py::object recon(py::object capture, const std::string& method, py::dict kwargs, py::object progress,
                 std::vector<std::string>& paths) {
    bool mat_given = false;
    ReconJob job = parse_keywords(method, kwargs, mat_given);
    for (const std::string& f : job.output_files()) paths.push_back(f);

    // The capture: a path is read as the CLI reads it (with the .mat options); a Capture is used in
    // place, and copied only when skip_bins must zero bins of it.
    py::object cap_obj;
    if (py::isinstance<CaptureObj>(capture)) {
        if (mat_given) recon::throw_mat_options_need_a_file(true, "pass a path, or give them to read_capture()");
        cap_obj = capture;
    } else {
        cap_obj = read_capture_impl(fspath(capture, "recon: capture"), job.mat);
    }
    CaptureObj& co = cap_obj.cast<CaptureObj&>();
    job.input = co.path;
    job.mat = co.mat;
    const recon::MethodInfo& m = job.check();
    const Capture* c = co.c.get();
    job.check_capture(*c);
    auto vo = std::make_shared<VolumeObj>();
    *vo->v = run_call(
        [&] {
            const ThreadLimit limit(job.p.threads);
            const FftPolicy& fft = fft_policy();
            Capture skipped;
            if (job.skip_bins > 0) {
                skipped = *c;
                job.skip(skipped);
                c = &skipped;
            }
            Volume vol = job.run(m, *c, fft);
            throw_if_cancelled();
            {
                std::lock_guard<std::mutex> io(hdf5_mutex());
                job.write_volume_file(vol);
            }
            job.write_views(vol);
            return vol;
        },
        progress);
    return py::cast(vo);
}

// The declarations as Python sees them (for the tests and the docs): keyword, flag, type, unit,
// the CLI's and recon()'s defaults (as the help quotes them), help.
py::list option_table() {
    static const char* const types[] = {"path",    "text",  "text_or_number", "flag",           "boolean",
                                        "integer", "count", "number",         "number_or_auto", "positive_or_auto"};
    const ReconJob cli, py_job = python_defaults();
    py::list out;
    for (const ReconOption& o : recon::recon_options()) {
        py::dict d;
        d["keyword"] = o.place == OptionPlace::Positional ? py::object(py::none()) : py::object(py::str(o.keyword()));
        d["flag"] = o.flags;
        d["type"] = types[static_cast<int>(o.type)];
        d["unit"] = o.unit;
        d["default"] = recon::option_value_text(o, cli);
        d["python_default"] = recon::option_value_text(o, py_job);
        d["help"] = o.help;
        d["mat"] = o.mat;
        out.append(d);
    }
    return out;
}

// What recon() would run with for these keywords: keyword -> the value as the help quotes it.
py::dict parsed_keywords(const std::string& method, py::dict kwargs) {
    bool mat_given = false;
    const ReconJob job = parse_keywords(method, kwargs, mat_given);
    py::dict d;
    for (const ReconOption& o : recon::recon_options())
        if (o.place != OptionPlace::Positional) d[py::str(o.keyword())] = recon::option_value_text(o, job);
    return d;
}

}  // namespace

void bind_recon(py::module_& m) {
    m.def(
        "_recon",
        [](py::object capture, const std::string& method, py::dict kwargs, py::object progress) {
            std::vector<std::string> paths;
            if (!py::isinstance<CaptureObj>(capture)) paths.push_back(fspath(capture, "recon: capture"));
            return guarded(paths, [&] { return recon(capture, method, kwargs, progress, paths); });
        },
        py::arg("capture"), py::arg("method"), py::arg("kwargs"), py::arg("progress"),
        "Internal: nlos.recon() (see there).");
    m.def(
        "methods",
        [] {
            py::dict d;
            for (auto& x : recon::methods()) d[py::str(x.name)] = x.description;
            return d;
        },
        "Every reconstruction method (`nlos recon --method`), name -> description.");
    m.def(
        "recon_parameters", [] { return parameter_names(); },
        "The keywords nlos.recon() takes: every option of `nlos recon --help`, dashes as underscores.");
    m.def("_recon_options", option_table,
          "Internal: the declaration of every parameter of nlos.recon() / `nlos recon` (recon/recon_job.h).");
    m.def("_recon_parse", parsed_keywords, py::arg("method"), py::arg("kwargs"),
          "Internal: the parameters recon() would run with for these keywords (values as the help quotes them).");
}

}  // namespace nlos::pyglue

// nlos._analyze: `nlos analyze cone|visibility|walls|psf|wdf|metrics` (apps/cmd_analyze.cpp). The
// keywords are the subcommands' options (dashes as underscores; `lambda_` for --lambda, and
// analytic_only / no_falloff for the negated flags); the report functions of analysis/report.h do
// the work, write <out>.json and the PNGs, and return the JSON.
#include <algorithm>
#include <functional>
#include <iterator>

#include "analysis/report.h"
#include "python/src/bindings.h"
#include "python/src/call.h"

namespace nlos::pyglue {

namespace {

using namespace nlos::analysis;

std::string path_kw(Kwargs& k, py::dict& kw, const std::string& name) {
    if (!k.has(name)) return "";
    return fspath(kw[py::str(name)], name);
}

double lambda_kw(Kwargs& k, double def) {
    double v = k.number("lambda_", def);
    return k.number("lambda", v);
}

// The scan layout keywords of cone and visibility (`--layout`, `--aperture`, ...); a capture named
// by `capture` is added to `paths`.
void layout_kw(Kwargs& k, py::dict& kw, LayoutSpec& l, std::vector<std::string>& paths) {
    l.type = k.string("layout", l.type);
    l.aperture = k.numbers("aperture", l.aperture, 2);
    l.grid = k.integers("grid", l.grid, 2);
    l.lasers = k.numbers("laser", l.lasers);
    l.laser_grid = k.integers("laser_grid", l.laser_grid, 2);
    l.laser_aperture = k.numbers("laser_aperture", l.laser_aperture, 2);
    l.capture = path_kw(k, kw, "capture");
    paths.push_back(l.capture);
}

// One reader per analysis: its options from the keywords (`out`: the output prefix), the files it
// reads added to `paths`, and the report to run (analyze runs it under the HDF5 lock).
using Report = std::function<nlohmann::json()>;

Report cone_kw(Kwargs& k, py::dict& kw, const std::string& out, std::vector<std::string>& paths) {
    auto o = std::make_shared<ConeReportOptions>();
    layout_kw(k, kw, o->layout, paths);
    o->point = k.numbers("point", o->point, 3);
    o->azimuths = static_cast<int>(k.integer("azimuths", o->azimuths));
    o->numerical = !k.boolean("analytic_only", false);
    o->mtf.model = mtf_model_from_string(k.string("model", "planar"));
    o->mtf.window = k.number("window", o->mtf.window);
    o->mtf.n = static_cast<std::size_t>(k.integer("n", static_cast<long long>(o->mtf.n), 0));
    o->mtf.nu_c = k.number("nu", o->mtf.nu_c);
    o->mtf.rel_bandwidth = k.number("bandwidth", o->mtf.rel_bandwidth);
    o->mtf.falloff = k.boolean("falloff", o->mtf.falloff);
    o->mtf.threads = static_cast<int>(k.integer("threads", o->mtf.threads));
    o->out = out;
    return [o] { return run_cone_report(*o); };
}

Report visibility_kw(Kwargs& k, py::dict& kw, const std::string& out, std::vector<std::string>& paths) {
    auto o = std::make_shared<VisibilityReportOptions>();
    layout_kw(k, kw, o->layout, paths);
    o->feature.kind = feature_from_string(k.string("feature", "patch"));
    std::vector<double> pt = k.numbers("point", {0, 0, 1}, 3), nn = k.numbers("normal", {0, 0, -1}, 3);
    o->feature.p = {pt[0], pt[1], pt[2]};
    Vec3 n(nn[0], nn[1], nn[2]);
    if (length(n) == 0) throw InputError("--normal", "normal must be non-zero");
    o->feature.n = normalize(n);
    o->feature.size = k.number("size", o->feature.size);
    o->feature.angle_deg = k.number("corner_angle", o->feature.angle_deg);
    o->feature.gap = k.number("gap", o->feature.gap);
    o->feature.radius = k.number("radius", o->feature.radius);
    o->psi = k.numbers("psi", o->psi);
    std::vector<double> band = k.numbers("band", {20, 45}, 2), rband = k.numbers("recon_band", {10, 25}, 2);
    o->spectral.nu_lo = band[0];
    o->spectral.nu_hi = band[1];
    o->spectral.window = k.number("window", o->spectral.window);
    o->spectral.n = static_cast<std::size_t>(k.integer("n", static_cast<long long>(o->spectral.n), 0));
    o->method = k.string("method", o->method);
    o->recon.voxel = k.number("voxel", o->recon.voxel);
    o->recon.box = k.number("box", o->recon.box);
    o->recon.f_lo = rband[0];
    o->recon.f_hi = rband[1];
    o->recon.pulse_fwhm = k.number("pulse_fwhm", o->recon.pulse_fwhm);
    o->recon.delta_t = k.number("delta_t", o->recon.delta_t);
    o->volumes = k.strings("volumes", o->volumes);
    for (auto& v : o->volumes) paths.push_back(v);
    o->spectra_psi = k.numbers("spectra", o->spectra_psi);
    o->out = out;
    return [o] { return run_visibility_report(*o); };
}

Report walls_kw(Kwargs& k, py::dict&, const std::string& out, std::vector<std::string>&) {
    auto o = std::make_shared<WallsReportOptions>();
    o->theta_deg = k.numbers("theta", o->theta_deg);
    o->x0_max = k.number("x0_max", o->x0_max);
    o->sensors = static_cast<int>(k.integer("sensors", o->sensors));
    o->bins = static_cast<int>(k.integer("bins", o->bins));
    o->delta_t = k.number("delta_t", o->delta_t);
    o->length = k.number("length", o->length);
    o->ds = k.number("ds", o->ds);
    o->falloff = !k.boolean("no_falloff", false);
    o->out = out;
    return [o] { return run_walls_report(*o); };
}

Report psf_kw(Kwargs& k, py::dict&, const std::string& out, std::vector<std::string>&) {
    auto o = std::make_shared<PsfReportOptions>();
    o->lambda = lambda_kw(k, o->lambda);
    o->aperture = k.numbers("aperture", o->aperture, 2);
    o->spacing = k.number("spacing", o->spacing);
    o->depths = k.numbers("depths", o->depths);
    o->offsets = k.numbers("offsets", o->offsets);
    o->illumination = k.string("illumination", o->illumination);
    o->gamma = k.number("gamma", o->gamma);
    o->image_n = static_cast<int>(k.integer("image_n", o->image_n));
    o->image_step = k.number("image_step", o->image_step);
    o->map_depths = static_cast<int>(k.integer("map_depths", o->map_depths));
    o->map_offsets = static_cast<int>(k.integer("map_offsets", o->map_offsets));
    o->out = out;
    return [o] { return run_psf_report(*o); };
}

Report wdf_kw(Kwargs& k, py::dict&, const std::string& out, std::vector<std::string>&) {
    auto o = std::make_shared<WdfReportOptions>();
    o->lambda = lambda_kw(k, o->lambda);
    o->n = static_cast<int>(k.integer("n", o->n));
    o->dx = k.number("dx", o->dx);
    o->z = k.numbers("z", o->z);
    o->sigma = k.number("sigma", o->sigma);
    o->half_aperture = k.number("aperture", o->half_aperture);
    o->x_i = k.number("laser_x", o->x_i);
    o->out = out;
    return [o] { return run_wdf_report(*o); };
}

Report metrics_kw(Kwargs& k, py::dict& kw, const std::string& out, std::vector<std::string>& paths) {
    auto o = std::make_shared<MetricsReportOptions>();
    o->volume = path_kw(k, kw, "volume");
    o->ground_truth = path_kw(k, kw, "ground_truth");
    paths.push_back(o->volume);
    paths.push_back(o->ground_truth);
    o->depth_threshold = k.number("threshold", o->depth_threshold);
    o->bar_widths = k.numbers("bar_widths", o->bar_widths);
    o->bars = static_cast<int>(k.integer("bars", o->bars));
    o->bar_length = k.number("bar_length", o->bar_length);
    o->bar_gap = k.number("bar_gap", o->bar_gap);
    o->bar_center = k.numbers("bar_center", o->bar_center, 2);
    o->out = out;
    return [o] { return run_metrics_report(*o); };
}

struct Analysis {
    const char* name;
    Report (*read)(Kwargs& k, py::dict& kw, const std::string& out, std::vector<std::string>& paths);
};
const Analysis kAnalyses[] = {{"cone", cone_kw}, {"visibility", visibility_kw}, {"walls", walls_kw}, {"psf", psf_kw},
                              {"wdf", wdf_kw},   {"metrics", metrics_kw}};

nlohmann::json analyze(const std::string& what, py::dict kw, std::vector<std::string>& paths) {
    Kwargs k(kw, "analyze." + what + "()");
    std::string out = path_kw(k, kw, "out");
    if (out.empty()) out = what;
    paths.push_back(out + ".json");
    const Analysis* a =
        std::find_if(std::begin(kAnalyses), std::end(kAnalyses), [&](const Analysis& e) { return what == e.name; });
    if (a == std::end(kAnalyses)) {
        std::string known;
        for (const Analysis& e : kAnalyses) known += (known.empty() ? "" : ", ") + std::string(e.name);
        throw py::value_error("analyze: unknown analysis '" + what + "' (known: " + known + ")");
    }
    Report run = a->read(k, kw, out, paths);
    k.finish();
    // The analyses read captures and volumes and write some (visibility): all under the HDF5 lock.
    return locked_call(run);
}

}  // namespace

void bind_analyze(py::module_& m) {
    m.def(
        "_analyze",
        [](const std::string& what, py::dict kwargs) {
            std::vector<std::string> paths;
            nlohmann::json j;
            try {
                j = analyze(what, kwargs, paths);
            } catch (const InputError& e) { raise_input_error(e, paths); }
            return to_python(j);
        },
        py::arg("what"), py::arg("kwargs"), "Internal: nlos.analyze.<what>() (see nlos.analyze).");
}

}  // namespace nlos::pyglue

// nlos._recon: `nlos recon` (apps/cmd_recon.cpp) as a function from a capture to a volume. Every
// option of `nlos recon --help` is a keyword of the same name (dashes as underscores; -o is
// `output`), the capture and --method are the positional arguments.
#include <algorithm>
#include <cmath>

#include "core/atomic_file.h"
#include "core/fft.h"
#include "core/image.h"
#include "core/threads.h"
#include "python/src/bindings.h"
#include "python/src/call.h"
#include "recon/method.h"
#include "recon/rsd_movie.h"

namespace nlos::pyglue {

namespace {

// The keywords, in `nlos recon --help` order.
const std::vector<std::string>& parameter_names() {
    static const std::vector<std::string> n = {"output",
                                               "png",
                                               "exr",
                                               "threads",
                                               "quiet",
                                               "x_min",
                                               "x_max",
                                               "y_min",
                                               "y_max",
                                               "z_min",
                                               "z_max",
                                               "voxel",
                                               "voxel_z",
                                               "nx",
                                               "ny",
                                               "nz",
                                               "wavelength",
                                               "allow_aliasing",
                                               "cycles",
                                               "spectrum_threshold",
                                               "perspective_alpha",
                                               "sections",
                                               "frames",
                                               "frequency_block",
                                               "snr",
                                               "filter",
                                               "log_sigma",
                                               "midpoint",
                                               "direct",
                                               "background",
                                               "compensate_falloff",
                                               "max_memory",
                                               "bin_width_ps",
                                               "half_width",
                                               "downsample_t",
                                               "max_bins",
                                               "skip_bins"};
    return n;
}

py::object recon(py::object capture, const std::string& method, py::dict kwargs, py::object progress) {
    Kwargs k(kwargs, "recon()");
    recon::Params p;
    p.method = method;
    const recon::Params d;
    // Accept --background as a number too (counts per bin), spelled as the CLI would get it.
    if (kwargs.contains("background") && !py::isinstance<py::str>(kwargs["background"]) &&
        !kwargs["background"].is_none())
        kwargs["background"] = py::str(py::repr(kwargs["background"]));
    p.threads = static_cast<int>(k.integer("threads", 0));
    p.quiet = k.boolean("quiet", true);
    auto& v = p.volume;
    v.x_min = k.number("x_min", v.x_min, true);
    v.x_max = k.number("x_max", v.x_max, true);
    v.y_min = k.number("y_min", v.y_min, true);
    v.y_max = k.number("y_max", v.y_max, true);
    v.z_min = k.number("z_min", v.z_min, true);
    v.z_max = k.number("z_max", v.z_max, true);
    v.voxel = k.number("voxel", v.voxel, true);
    v.voxel_z = k.number("voxel_z", v.voxel_z, true);
    v.nx = static_cast<std::size_t>(k.integer("nx", 0, 0));
    v.ny = static_cast<std::size_t>(k.integer("ny", 0, 0));
    v.nz = static_cast<std::size_t>(k.integer("nz", 0, 0));
    p.wavelength = k.number("wavelength", d.wavelength, true);
    p.allow_aliasing = k.boolean("allow_aliasing", d.allow_aliasing);
    p.cycles = k.number("cycles", d.cycles);
    p.spectrum_threshold = k.number("spectrum_threshold", d.spectrum_threshold);
    p.perspective_alpha = k.number("perspective_alpha", d.perspective_alpha);
    p.sections = static_cast<int>(k.integer("sections", d.sections));
    p.frames = static_cast<int>(k.integer("frames", d.frames));
    p.frequency_block = static_cast<int>(k.integer("frequency_block", d.frequency_block));
    p.snr = k.number("snr", d.snr, true);
    p.filter = k.string("filter", d.filter);
    p.log_sigma = k.number("log_sigma", d.log_sigma, true);
    p.midpoint = k.boolean("midpoint", d.midpoint);
    p.direct = k.boolean("direct", d.direct);
    p.background = k.string("background", d.background);
    p.compensate_falloff = k.boolean("compensate_falloff", d.compensate_falloff);
    const double max_memory_gib = k.number("max_memory", 0);
    MatReadOptions mat;
    const bool mat_given = k.has("bin_width_ps") || k.has("half_width") || k.has("downsample_t") || k.has("max_bins");
    mat.bin_width_ps = k.number("bin_width_ps", mat.bin_width_ps);
    mat.half_width = k.number("half_width", mat.half_width);
    mat.downsample_t = static_cast<std::size_t>(k.integer("downsample_t", 1, 1));
    mat.max_bins = static_cast<std::size_t>(k.integer("max_bins", 0, 0));
    const std::size_t skip_bins = static_cast<std::size_t>(k.integer("skip_bins", 0, 0));
    const std::string output = k.has("output") ? fspath(kwargs["output"], "recon(): output") : "";
    const std::string png = k.has("png") ? fspath(kwargs["png"], "recon(): png") : "";
    const std::string exr = k.has("exr") ? fspath(kwargs["exr"], "recon(): exr") : "";
    k.finish();

    // The capture: a path is read as the CLI reads it (with the .mat options); a Capture is used in
    // place, and copied only when skip_bins must zero bins of it.
    py::object cap_obj;
    if (py::isinstance<CaptureObj>(capture)) {
        if (mat_given)
            throw InputError("--bin-width-ps",
                             "the .mat options (bin_width_ps, half_width, downsample_t, max_bins) apply when recon "
                             "reads a file: pass a path, or give them to read_capture()");
        cap_obj = capture;
    } else {
        cap_obj = read_capture_impl(fspath(capture, "recon: capture"), mat);
    }
    CaptureObj& co = cap_obj.cast<CaptureObj&>();
    const std::string input = co.path;
    mat = co.mat;

    // apps/cmd_recon.cpp's checks and steps, in its order.
    const recon::MethodInfo& m = recon::find_method(p.method);
    if (p.threads < 0) throw InputError("--threads", "must be >= 0");
    if (max_memory_gib < 0) throw InputError("--max-memory", "must be >= 0");
    p.max_memory_bytes = max_memory_gib * 1024.0 * 1024.0 * 1024.0;
    if (!output.empty()) check_output_path(output);
    if (!png.empty()) check_output_path(png + "_front.png");
    if (!exr.empty()) check_output_path(exr + "_front.exr");
    const Capture* c = co.c.get();
    Capture skipped;
    if (skip_bins > 0) {
        if (is_fourier(c->h_format)) throw InputError("--skip-bins", "a Fourier-domain capture has no time bins");
        if (skip_bins >= c->nt())
            throw InputError("--skip-bins", "would zero all " + std::to_string(c->nt()) + " bins");
    }
    p.input_path = input;
    auto vo = std::make_shared<VolumeObj>();
    *vo->v = run_call(
        [&] {
            const ThreadLimit limit(p.threads);
            const FftPolicy& fft = fft_policy();
            if (skip_bins > 0) {
                skipped = *c;
                std::fill(skipped.H.begin(), skipped.H.begin() + skip_bins * skipped.spatial_size(), 0.0f);
                c = &skipped;
            }
            const double planning0 = fft_planning_seconds();
            Volume vol = m.run(*c, p);
            vol.info["input"] = input;
            vol.info["fft_planner"] = fft.planner;
            vol.info["fft_wisdom_file"] = fft.wisdom_file;
            // This call's planning time (the CLI's process makes one call, so its figure is the same).
            vol.info["fft_planning_seconds"] = fft_planning_seconds() - planning0;
            vol.info["input_preparation"] = {{"skip_bins", skip_bins},
                                             {"mat_bin_width_ps", mat.bin_width_ps},
                                             {"mat_downsample_t", mat.downsample_t},
                                             {"mat_max_bins", mat.max_bins},
                                             {"mat_half_width", mat.half_width}};
            throw_if_cancelled();
            if (!output.empty()) {
                std::lock_guard<std::mutex> io(hdf5_mutex());
                write_volume(output, vol);
            }
            recon::write_recon_images(vol, png, exr);
            return vol;
        },
        progress);
    return py::cast(vo);
}

}  // namespace

void bind_recon(py::module_& m) {
    m.def(
        "_recon",
        [](py::object capture, const std::string& method, py::dict kwargs, py::object progress) {
            std::vector<std::string> paths;
            if (!py::isinstance<CaptureObj>(capture)) paths.push_back(fspath(capture, "recon: capture"));
            if (kwargs.contains("output") && !kwargs["output"].is_none())
                paths.push_back(fspath(kwargs["output"], "recon(): output"));
            if (kwargs.contains("png") && !kwargs["png"].is_none())
                paths.push_back(fspath(kwargs["png"], "recon(): png") + "_front.png");
            if (kwargs.contains("exr") && !kwargs["exr"].is_none())
                paths.push_back(fspath(kwargs["exr"], "recon(): exr") + "_front.exr");
            return guarded(paths, [&] { return recon(capture, method, kwargs, progress); });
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
}

}  // namespace nlos::pyglue

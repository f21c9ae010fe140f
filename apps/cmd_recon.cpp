// nlos recon capture.h5 --method NAME [params] -o vol.h5 [--png prefix]: any capture the project
// reads to a volume file (and its views), through the method registry (recon/method.h), so every
// registered method is available here.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <sstream>

#include "apps/command.h"
#include "core/atomic_file.h"
#include "core/capture_io.h"
#include "core/error.h"
#include "core/fft.h"
#include "core/image.h"
#include "core/memory.h"
#include "core/progress.h"
#include "core/threads.h"
#include "recon/method.h"
#include "recon/rsd_movie.h"

namespace {

struct ReconArgs {
    std::string input, output, png, exr;
    nlos::recon::Params p;
    nlos::MatReadOptions mat;
    std::size_t skip_bins = 0;
    double max_memory_gib = 0;
};

std::string num(double v) {
    if (std::isnan(v)) return "auto";
    std::ostringstream s;
    s << v;
    return s.str();
}

std::string method_list() {
    std::string s;
    for (auto& m : nlos::recon::methods()) s += "\n  " + m.name + ": " + m.description;
    return s;
}

// The volume to reconstruct (recon::VolumeSpec).
void add_volume_options(CLI::App& app, nlos::recon::VolumeSpec& v) {
    app.add_option("--x-min", v.x_min, "Volume x range start, m [default: auto, the wall's extent]");
    app.add_option("--x-max", v.x_max, "Volume x range end, m [default: auto]");
    app.add_option("--y-min", v.y_min, "Volume y range start, m [default: auto]");
    app.add_option("--y-max", v.y_max, "Volume y range end, m [default: auto]");
    app.add_option("--z-min", v.z_min, "Volume depth start, m [default: auto, from the time window]");
    app.add_option("--z-max", v.z_max, "Volume depth end, m [default: auto, from the time window]");
    app.add_option("--voxel", v.voxel, "Lateral voxel size, m [default: auto, the wall spacing]");
    app.add_option(
        "--voxel-z", v.voxel_z,
        "Depth voxel size, m [default: auto; rsd*: max(wall spacing, wavelength / 4), others: half the bin width]");
    app.add_option("--nx", v.nx, "Voxel count along x (0: from extent and voxel) [default: 0]");
    app.add_option("--ny", v.ny, "Voxel count along y [default: 0]");
    app.add_option("--nz", v.nz, "Voxel count along z [default: 0]");
}

// The phasor-field methods' parameters; `d` holds the defaults quoted in the help.
void add_phasor_options(CLI::App& app, nlos::recon::Params& p, const nlos::recon::Params& d) {
    app.add_option("--wavelength", p.wavelength,
                   "Phasor-field central wavelength, m (>= 2x wall spacing) [default: auto, 4x the wall spacing]");
    app.add_flag("--allow-aliasing", p.allow_aliasing,
                 "Accept a --wavelength below twice the wall spacing (undersampled wavefront; sampling studies)");
    app.add_option("--cycles", p.cycles, "Cycles of the Gaussian-modulated pulse [default: " + num(d.cycles) + "]");
    app.add_option("--spectrum-threshold", p.spectrum_threshold,
                   "Propagate frequencies whose pulse spectrum exceeds this fraction of its peak [default: " +
                       num(d.spectrum_threshold) + "]");
    app.add_option("--perspective-alpha", p.perspective_alpha,
                   "rsd-perspective: near/far spacing ratio (far spacing = voxel / alpha) [default: " +
                       num(d.perspective_alpha) + "]");
    app.add_option("--sections", p.sections,
                   "rsd*: depth sections, each with the time window its voxels can receive light from [default: " +
                       num(d.sections) + "]");
    app.add_option("--frames", p.frames, "rsd-transient: output frames (0: every bin) [default: 0]");
    app.add_option("--frequency-block", p.frequency_block,
                   "rsd, rsd-fresnel, rsd-perspective, rsd-photo: propagate at most this many frequencies at a time, "
                   "holding only their spectra (0: automatic, all at once unless the memory budget needs "
                   "blocks) [default: 0]");
}

// The baselines' parameters and those every method reads (background, falloff, memory).
void add_baseline_options(CLI::App& app, ReconArgs& a, const nlos::recon::Params& d) {
    nlos::recon::Params& p = a.p;
    app.add_option_function<std::string>(
        "--snr",
        [&p](const std::string& v) {
            if (v == "auto") {
                p.snr = std::nan("");
                return;
            }
            char* end = nullptr;
            const double x = std::strtod(v.c_str(), &end);
            if (v.empty() || *end != '\0' || !(x > 0) || !std::isfinite(x))
                throw CLI::ValidationError("--snr", "must be a positive number or auto, got '" + v + "'");
            p.snr = x;
        },
        "LCT Wiener filter signal-to-noise ratio (the regulariser is 1/snr, as in the authors' code), or auto: "
        "from the capture's noise (Morozov's discrepancy principle on the data's spectrum), at most 0.8 "
        "[default: " +
            num(d.snr) + "]");
    app.add_option("--filter", p.filter,
                   "fbp filter: auto (laplacian, or log on data with a floor whose signal is below 2x its counting "
                   "noise) | laplacian | log "
                   "[default: " +
                       d.filter + "]");
    app.add_option("--log-sigma", p.log_sigma, "fbp LoG sigma, m [default: auto, half a voxel]");
    app.add_flag("--midpoint", p.midpoint, "Non-confocal data: midpoint approximation to confocal (LCT, f-k, bp, fbp)");
    app.add_flag("--direct", p.direct,
                 "bp, fbp: direct ellipsoidal integration also for confocal data on a planar grid (default: through "
                 "the light cone); rsd: phasor-field backprojection also on a lattice (default: the spectral "
                 "engine). Captures off a regular planar grid (lists, irregular or non-planar walls, paired "
                 "spots) use these by themselves");
    app.add_option("--background", p.background,
                   "The capture's constant floor (ambient + dark counts) removed first: auto (estimated from "
                   "the capture), none, or counts per bin [default: auto]");
    app.add_option("--compensate-falloff", p.compensate_falloff,
                   "LCT / f-k radiometric r^2 / r^4 correction (true|false) [default: true]");
    app.add_option("--max-memory", a.max_memory_gib,
                   "Refuse volumes needing more than this many GiB (0: the available memory) [default: 0]");
}

// How the capture is read and prepared before any method sees it.
void add_input_options(CLI::App& app, ReconArgs& a) {
    app.add_option("--bin-width-ps", a.mat.bin_width_ps,
                   ".mat captures: bin width in ps (default: 4 for LCT rect_data, 32 for f-k meas)");
    app.add_option("--half-width", a.mat.half_width,
                   ".mat captures: half side of the scanned square, m (default: the file's `width`, f-k: 1)");
    app.add_option("--downsample-t", a.mat.downsample_t, ".mat captures: sum this many bins into one [default: 1]")
        ->check(CLI::PositiveNumber);
    app.add_option("--max-bins", a.mat.max_bins, ".mat captures: keep at most this many bins (0: all) [default: 0]");
    app.add_option("--skip-bins", a.skip_bins,
                   "Zero the first N time bins (after .mat downsampling), e.g. the wall's own light [default: 0]");
}

// The capture as the methods see it: read, then its first --skip-bins bins zeroed.
nlos::Capture read_input(const ReconArgs& a) {
    nlos::Capture c = nlos::read_capture(a.input, a.mat);
    if (a.skip_bins > 0) {
        if (nlos::is_fourier(c.h_format))
            throw nlos::InputError("--skip-bins", "a Fourier-domain capture has no time bins");
        if (a.skip_bins >= c.nt())
            throw nlos::InputError("--skip-bins", "would zero all " + std::to_string(c.nt()) + " bins");
        std::fill(c.H.begin(), c.H.begin() + a.skip_bins * c.spatial_size(), 0.0f);
    }
    return c;
}

// Volume.info beyond the method's own: the FFT planning and the input preparation.
void record_run(const ReconArgs& a, const nlos::FftPolicy& fft, nlos::Volume& v) {
    v.info["input"] = a.input;
    v.info["fft_planner"] = fft.planner;
    v.info["fft_wisdom_file"] = fft.wisdom_file;
    v.info["fft_planning_seconds"] = nlos::fft_planning_seconds();
    if (nlos::fft_planning_seconds() > 2.0 && !a.p.quiet)
        std::fprintf(stderr, "recon: %s of this run measured FFT plans (once per machine and shape; kept in %s)\n",
                     nlos::format_seconds(nlos::fft_planning_seconds()).c_str(),
                     fft.wisdom_file.empty() ? "memory only" : fft.wisdom_file.c_str());
    v.info["input_preparation"] = {{"skip_bins", a.skip_bins},
                                   {"mat_bin_width_ps", a.mat.bin_width_ps},
                                   {"mat_downsample_t", a.mat.downsample_t},
                                   {"mat_max_bins", a.mat.max_bins},
                                   {"mat_half_width", a.mat.half_width}};
}

int run_recon(ReconArgs& a) {
    nlos::Timer timer;
    nlos::recon::Params& p = a.p;
    const nlos::recon::MethodInfo& m = nlos::recon::find_method(p.method);
    if (p.threads < 0) throw nlos::InputError("--threads", "must be >= 0");
    if (a.max_memory_gib < 0) throw nlos::InputError("--max-memory", "must be >= 0");
    p.max_memory_bytes = a.max_memory_gib * 1024.0 * 1024.0 * 1024.0;
    nlos::check_output_path(a.output);
    if (!a.png.empty()) nlos::check_output_path(a.png + "_front.png");
    if (!a.exr.empty()) nlos::check_output_path(a.exr + "_front.exr");
    const nlos::ThreadLimit limit(p.threads);
    const nlos::FftPolicy& fft = nlos::fft_policy();  // a bad NLOS_FFT_PLANNER fails here, before reading

    nlos::Capture c = read_input(a);
    p.input_path = a.input;
    nlos::Volume v = m.run(c, p);
    record_run(a, fft, v);
    nlos::write_volume(a.output, v);
    std::vector<std::string> written = {a.output};
    for (auto& s : nlos::recon::write_recon_images(v, a.png, a.exr)) written.push_back(s);
    std::printf("recon: %s, %zu x %zu x %zu voxels%s, %s (method %s), peak memory %s -> %s\n", p.method.c_str(), v.nx(),
                v.ny(), v.nz(), v.t.empty() ? "" : (" x " + std::to_string(v.t.size()) + " frames").c_str(),
                nlos::format_seconds(timer.seconds()).c_str(),
                v.info.contains("run_time_s") && v.info["run_time_s"].is_number()
                    ? nlos::format_seconds(v.info["run_time_s"].get<double>()).c_str()
                    : "?",
                nlos::format_bytes(nlos::peak_memory_bytes()).c_str(), a.output.c_str());
    return 0;
}

std::function<int()> setup(CLI::App& app) {
    auto a = std::make_shared<ReconArgs>();
    nlos::recon::Params& p = a->p;
    const nlos::recon::Params d;  // defaults, quoted in the help
    app.footer("Methods:" + method_list() +
               "\n\nEnvironment:\n  NLOS_FFT_PLANNER: measure (default) | patient | estimate; measured FFT plans "
               "are kept as FFTW wisdom, so each shape is measured once per machine\n  NLOS_FFTW_WISDOM: the "
               "wisdom file (default ~/.cache/nlos/fftw3f-<host>.wisdom), or none");
    app.add_option("capture", a->input, "Capture file (tal HDF5, Zaragoza HDF5, LCT/f-k .mat)")->required();
    app.add_option("--method", p.method, "Reconstruction method (listed below)")->required();
    app.add_option("-o,--output", a->output, "Output volume (HDF5)")->required();
    app.add_option("--png", a->png, "Write views <prefix>_front/_top/_side/_depth.png (transient: also _movie.gif)");
    app.add_option("--exr", a->exr,
                   "Write float views <prefix>_front/_top/_side/_depth.exr, depth in metres (transient: also "
                   "_frame0000.exr, ...)");
    app.add_option("--threads", p.threads, "Worker threads (0: all cores) [default: 0]");
    app.add_flag("--quiet", p.quiet, "No progress output");
    add_volume_options(app, p.volume);
    add_phasor_options(app, p, d);
    add_baseline_options(app, *a, d);
    add_input_options(app, *a);
    return [a] { return run_recon(*a); };
}

}  // namespace

nlos::app::Command nlos::app::recon_command() {
    return {"recon", "Reconstruct a volume from a capture (phasor-field RSD cameras and the baselines)", setup};
}

#include "recon/recon_job.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/atomic_file.h"
#include "core/capture_stream.h"
#include "core/error.h"
#include "core/format.h"
#include "core/memory.h"
#include "core/progress.h"
#include "core/threads.h"
#include "recon/recon_images.h"

namespace nlos::recon {

const MethodInfo& ReconJob::check() {
    const MethodInfo& m = find_method(p.method);
    check_thread_count(p.threads);
    if (max_memory_gib < 0) throw InputError("--max-memory", "must be >= 0");
    p.max_memory_bytes = max_memory_gib * 1024.0 * 1024.0 * 1024.0;
    for (const std::string& f : output_files()) check_output_path(f);
    p.input_path = input;
    return m;
}

std::vector<std::string> ReconJob::output_files() const {
    std::vector<std::string> f;
    if (!output.empty()) f.push_back(output);
    if (!png.empty()) f.push_back(png + "_front.png");
    if (!exr.empty()) f.push_back(exr + "_front.exr");
    return f;
}

void ReconJob::check_capture(const Capture& c) const {
    if (skip_bins == 0) return;
    if (is_fourier(c.h_format)) throw InputError("--skip-bins", "a Fourier-domain capture has no time bins");
    if (skip_bins >= c.nt()) throw InputError("--skip-bins", "would zero all " + std::to_string(c.nt()) + " bins");
}

void ReconJob::skip(Capture& c) const {
    check_capture(c);
    if (skip_bins > 0) std::fill(c.H.begin(), c.H.begin() + skip_bins * c.spatial_size(), 0.0f);
}

Capture ReconJob::read() const {
    Capture c = read_capture(input, mat);
    skip(c);
    return c;
}

Capture ReconJob::read(const MethodInfo& m) const {
    if (m.streams && !input.empty()) {
        Capture c = read_capture_streamed(input, skip_bins);
        if (!c.shape.empty()) {
            check_capture(c);
            return c;
        }
    }
    return read();
}

Volume ReconJob::run(const MethodInfo& m, const Capture& c, const FftPolicy& fft) const {
    const double planning0 = fft_planning_seconds();
    Volume v = m.run(c, p);
    v.info["input"] = input;
    v.info["fft_planner"] = fft.planner;
    v.info["fft_wisdom_file"] = fft.wisdom_file;
    v.info["fft_planning_seconds"] = fft_planning_seconds() - planning0;  // this run's planning
    v.info["input_streamed"] = !c.resident();
    if (!c.resident()) v.info["input_bytes_read"] = c.stream->bytes_read();
    v.info["input_preparation"] = {{"skip_bins", skip_bins},
                                   {"mat_bin_width_ps", mat.bin_width_ps},
                                   {"mat_downsample_t", mat.downsample_t},
                                   {"mat_max_bins", mat.max_bins},
                                   {"mat_half_width", mat.half_width}};
    return v;
}

void ReconJob::note_fft_planning(const FftPolicy& fft, const Volume& v) const {
    const double s = v.info.value("fft_planning_seconds", 0.0);
    if (s > 2.0 && !p.quiet)
        std::fprintf(stderr, "recon: %s of this run measured FFT plans (once per machine and shape; kept in %s)\n",
                     format_seconds(s).c_str(), fft.wisdom_file.empty() ? "memory only" : fft.wisdom_file.c_str());
}

void ReconJob::write_volume_file(const Volume& v) const {
    if (!output.empty()) write_volume(output, v);
}

std::vector<std::string> ReconJob::write_views(const Volume& v) const { return write_recon_images(v, png, exr); }

std::string ReconJob::summary(const Volume& v, double seconds) const {
    const std::string frames = v.t.empty() ? "" : " x " + std::to_string(v.t.size()) + " frames";
    const std::string method_time = v.info.contains("run_time_s") && v.info["run_time_s"].is_number()
                                        ? format_seconds(v.info["run_time_s"].get<double>())
                                        : "?";
    std::ostringstream s;
    s << "recon: " << p.method << ", " << v.nx() << " x " << v.ny() << " x " << v.nz() << " voxels" << frames << ", "
      << format_seconds(seconds) << " (method " << method_time << "), peak memory " << format_bytes(peak_memory_bytes())
      << " -> " << output << "\n";
    return s.str();
}

// --- The declarations -----------------------------------------------------------------------------

std::string help_number(double v) {
    if (std::isnan(v)) return "auto";
    std::ostringstream s;
    s << v;
    return s.str();
}

std::string ReconOption::flag() const {
    const std::size_t comma = flags.rfind(',');
    return comma == std::string::npos ? flags : flags.substr(comma + 1);
}

std::string ReconOption::name() const {
    std::string f = flag();
    return f.substr(f.find_first_not_of('-'));
}

std::string ReconOption::keyword() const {
    std::string k = name();
    std::replace(k.begin(), k.end(), '-', '_');
    return k;
}

namespace {

// One declaration: flags, unit, type, the field (a captureless lambda), help, then the options.
ReconOption opt(std::string flags, std::string unit, OptionType type, JobFieldRef field, std::string help,
                OptionPlace place = OptionPlace::Optional) {
    ReconOption o{std::move(flags), std::move(unit), type, field, std::move(help), place};
    return o;
}

// clang-format off
#define NLOS_FIELD(expr) (+[](ReconJob& j) -> auto& { return j.expr; })
// clang-format on

// The run's files and the options every method reads.
void add_run_options(std::vector<ReconOption>& t) {
    using T = OptionType;
    t.push_back(opt("capture", "", T::Path, NLOS_FIELD(input), "Capture file (tal HDF5, Zaragoza HDF5, LCT/f-k .mat)",
                    OptionPlace::Positional));
    t.push_back(opt("--method", "", T::Text, NLOS_FIELD(p.method), "Reconstruction method (listed below)",
                    OptionPlace::Positional));
    t.push_back(opt("-o,--output", "", T::Path, NLOS_FIELD(output), "Output volume (HDF5)", OptionPlace::Required));
    t.push_back(opt("--png", "", T::Path, NLOS_FIELD(png),
                    "Write views <prefix>_front/_top/_side/_depth.png (transient: also _movie.gif)"));
    t.push_back(opt("--exr", "", T::Path, NLOS_FIELD(exr),
                    "Write float views <prefix>_front/_top/_side/_depth.exr, depth in metres (transient: also "
                    "_frame0000.exr, ...)"));
    t.push_back(opt("--threads", "", T::Integer, NLOS_FIELD(p.threads), "Worker threads (0: all cores) [default: 0]"));
    t.push_back(opt("--quiet", "", T::Flag, NLOS_FIELD(p.quiet), "No progress output"));
}

// The volume to reconstruct (VolumeSpec).
void add_volume_options(std::vector<ReconOption>& t) {
    using T = OptionType;
    t.push_back(opt("--x-min", "m", T::NumberOrAuto, NLOS_FIELD(p.volume.x_min),
                    "Volume x range start, m [default: auto, the wall's extent]"));
    t.push_back(
        opt("--x-max", "m", T::NumberOrAuto, NLOS_FIELD(p.volume.x_max), "Volume x range end, m [default: auto]"));
    t.push_back(
        opt("--y-min", "m", T::NumberOrAuto, NLOS_FIELD(p.volume.y_min), "Volume y range start, m [default: auto]"));
    t.push_back(
        opt("--y-max", "m", T::NumberOrAuto, NLOS_FIELD(p.volume.y_max), "Volume y range end, m [default: auto]"));
    t.push_back(opt("--z-min", "m", T::NumberOrAuto, NLOS_FIELD(p.volume.z_min),
                    "Volume depth start, m [default: auto, from the time window]"));
    t.push_back(opt("--z-max", "m", T::NumberOrAuto, NLOS_FIELD(p.volume.z_max),
                    "Volume depth end, m [default: auto, from the time window]"));
    t.push_back(opt("--voxel", "m", T::NumberOrAuto, NLOS_FIELD(p.volume.voxel),
                    "Lateral voxel size, m [default: auto, the wall spacing]"));
    t.push_back(opt("--voxel-z", "m", T::NumberOrAuto, NLOS_FIELD(p.volume.voxel_z),
                    "Depth voxel size, m [default: auto; rsd*: max(wall spacing, wavelength / 4), others: half the "
                    "bin width]"));
    t.push_back(opt("--nx", "", T::Count, NLOS_FIELD(p.volume.nx),
                    "Voxel count along x (0: from extent and voxel) [default: 0]"));
    t.push_back(opt("--ny", "", T::Count, NLOS_FIELD(p.volume.ny), "Voxel count along y [default: 0]"));
    t.push_back(opt("--nz", "", T::Count, NLOS_FIELD(p.volume.nz), "Voxel count along z [default: 0]"));
}

// The phasor-field methods' parameters; `d` holds the defaults quoted in the help.
void add_phasor_options(std::vector<ReconOption>& t, const Params& d) {
    using T = OptionType;
    t.push_back(opt("--wavelength", "m", T::NumberOrAuto, NLOS_FIELD(p.wavelength),
                    "Phasor-field central wavelength, m (>= 2x wall spacing) [default: auto, 4x the wall spacing]"));
    t.push_back(opt("--allow-aliasing", "", T::Flag, NLOS_FIELD(p.allow_aliasing),
                    "Accept a --wavelength below twice the wall spacing (undersampled wavefront; sampling studies)"));
    t.push_back(opt("--cycles", "", T::Number, NLOS_FIELD(p.cycles),
                    "Cycles of the Gaussian-modulated pulse [default: " + help_number(d.cycles) + "]"));
    t.push_back(opt("--spectrum-threshold", "", T::Number, NLOS_FIELD(p.spectrum_threshold),
                    "Propagate frequencies whose pulse spectrum exceeds this fraction of its peak [default: " +
                        help_number(d.spectrum_threshold) + "]"));
    t.push_back(opt("--perspective-alpha", "", T::Number, NLOS_FIELD(p.perspective_alpha),
                    "rsd-perspective: near/far spacing ratio (far spacing = voxel / alpha) [default: " +
                        help_number(d.perspective_alpha) + "]"));
    t.push_back(opt("--sections", "", T::Integer, NLOS_FIELD(p.sections),
                    "rsd*: depth sections, each with the time window its voxels can receive light from [default: " +
                        help_number(d.sections) + "]"));
    t.push_back(opt("--frames", "", T::Integer, NLOS_FIELD(p.frames),
                    "rsd-transient: output frames (0: every bin) [default: 0]"));
    t.push_back(opt("--frequency-block", "", T::Integer, NLOS_FIELD(p.frequency_block),
                    "rsd, rsd-fresnel, rsd-perspective, rsd-photo: propagate at most this many frequencies at a time, "
                    "holding only their spectra (0: automatic, all at once unless the memory budget needs "
                    "blocks) [default: 0]"));
}

// The baselines' parameters and those every method reads (background, falloff, memory).
void add_baseline_options(std::vector<ReconOption>& t, const Params& d) {
    using T = OptionType;
    t.push_back(opt("--snr", "", T::PositiveOrAuto, NLOS_FIELD(p.snr),
                    "LCT Wiener filter signal-to-noise ratio (the regulariser is 1/snr, as in the authors' code), or "
                    "auto: from the capture's noise (Morozov's discrepancy principle on the data's spectrum), at most "
                    "0.8 [default: " +
                        help_number(d.snr) + "]"));
    t.push_back(opt("--filter", "", T::Text, NLOS_FIELD(p.filter),
                    "fbp filter: auto (laplacian, or log on data with a floor whose signal is below 2x its counting "
                    "noise) | laplacian | log [default: " +
                        d.filter + "]"));
    t.push_back(opt("--log-sigma", "m", T::NumberOrAuto, NLOS_FIELD(p.log_sigma),
                    "fbp LoG sigma, m [default: auto, half a voxel]"));
    t.push_back(opt("--midpoint", "", T::Flag, NLOS_FIELD(p.midpoint),
                    "Non-confocal data: midpoint approximation to confocal (LCT, f-k, bp, fbp)"));
    t.push_back(opt("--direct", "", T::Flag, NLOS_FIELD(p.direct),
                    "bp, fbp: direct ellipsoidal integration also for confocal data on a planar grid (default: "
                    "through the light cone); rsd: phasor-field backprojection also on a lattice (default: the "
                    "spectral engine). Captures off a regular planar grid (lists, irregular or non-planar walls, "
                    "paired spots) use these by themselves"));
    t.push_back(opt("--background", "", T::TextOrNumber, NLOS_FIELD(p.background),
                    "The capture's constant floor (ambient + dark counts) removed first: auto (estimated from the "
                    "capture), none, or counts per bin [default: auto]"));
    t.push_back(opt("--compensate-falloff", "", T::Boolean, NLOS_FIELD(p.compensate_falloff),
                    "LCT / f-k radiometric r^2 / r^4 correction (true|false) [default: true]"));
    t.push_back(opt("--max-memory", "GiB", T::Number, NLOS_FIELD(max_memory_gib),
                    "Memory budget, GiB (0: the available memory): the rsd cameras plan within it (frequency blocks, "
                    "shorter runs) and refuse only below their floor; the other methods refuse volumes needing "
                    "more [default: 0]"));
}

// How the capture is read and prepared before any method sees it.
void add_input_options(std::vector<ReconOption>& t) {
    using T = OptionType;
    const std::size_t first_mat = t.size();
    t.push_back(opt("--bin-width-ps", "ps", T::Number, NLOS_FIELD(mat.bin_width_ps),
                    ".mat captures: bin width in ps (default: 4 for LCT rect_data, 32 for f-k meas)"));
    t.push_back(opt("--half-width", "m", T::Number, NLOS_FIELD(mat.half_width),
                    ".mat captures: half side of the scanned square, m (default: the file's `width`, f-k: 1)"));
    t.push_back(opt("--downsample-t", "", T::Count, NLOS_FIELD(mat.downsample_t),
                    ".mat captures: sum this many bins into one [default: 1]"));
    t.back().min = 1;
    t.push_back(opt("--max-bins", "", T::Count, NLOS_FIELD(mat.max_bins),
                    ".mat captures: keep at most this many bins (0: all) [default: 0]"));
    for (std::size_t i = first_mat; i < t.size(); ++i) t[i].mat = true;
    t.push_back(opt("--skip-bins", "", T::Count, NLOS_FIELD(skip_bins),
                    "Zero the first N time bins (after .mat downsampling), e.g. the wall's own light [default: 0]"));
}

#undef NLOS_FIELD

}  // namespace

const std::vector<ReconOption>& recon_options() {
    static const std::vector<ReconOption> t = [] {
        std::vector<ReconOption> t;
        const Params d;  // the defaults quoted in the help
        add_run_options(t);
        add_volume_options(t);
        add_phasor_options(t, d);
        add_baseline_options(t, d);
        add_input_options(t);
        return t;
    }();
    return t;
}

std::string option_value_text(const ReconOption& o, const ReconJob& job) {
    ReconJob& j = const_cast<ReconJob&>(job);  // the accessors return references; only read here
    return std::visit(
        [&](auto get) -> std::string {
            const auto& v = get(j);
            using V = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<V, std::string>)
                return v;
            else if constexpr (std::is_same_v<V, bool>)
                return v ? "true" : "false";
            else
                return help_number(static_cast<double>(v));
        },
        o.field);
}

void throw_mat_options_need_a_file(bool keywords, const std::string& hint) {
    std::string names, first;
    for (const ReconOption& o : recon_options()) {
        if (!o.mat) continue;
        if (first.empty()) first = o.flag();
        names += (names.empty() ? "" : ", ") + (keywords ? o.keyword() : o.flag());
    }
    throw InputError(first, "the .mat options (" + names + ") apply when recon reads a file: " + hint);
}

}  // namespace nlos::recon

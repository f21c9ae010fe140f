#include "analysis/analyze_options.h"

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <sstream>
#include <type_traits>

#include "core/error.h"

namespace nlos::analysis {

VisibilityArgs::VisibilityArgs() {
    const Feature f;
    const SpectralOptions s;
    const ReconVisibilityOptions r;
    feature = to_string(f.kind);
    point = {f.p.x, f.p.y, f.p.z};
    normal = {f.n.x, f.n.y, f.n.z};
    band = {s.nu_lo, s.nu_hi};
    recon_band = {r.f_lo, r.f_hi};
}

std::string AnalyzeOption::name() const { return flag.substr(flag.find_first_not_of('-')); }

namespace {

std::string keyword_of(const std::string& flag) {
    std::string k = flag.substr(flag.find_first_not_of('-'));
    std::replace(k.begin(), k.end(), '-', '_');
    return k;
}

}  // namespace

std::string AnalyzeOption::keyword() const { return keyword_of(flag); }

std::vector<std::string> AnalyzeOption::alias_keywords() const {
    static const char* const python_keywords[] = {"lambda", "in", "is", "from", "global", "pass", "class", "def"};
    std::vector<std::string> out;
    for (const std::string& a : aliases) {
        const std::string k = keyword_of(a);
        out.push_back(k);
        if (std::find(std::begin(python_keywords), std::end(python_keywords), k) != std::end(python_keywords))
            out.push_back(k + "_");
    }
    return out;
}

namespace {

// A value as CLI11 quotes a default: streamed (default precision), lists as [a,b,c].
template <class T>
std::string text_of(const T& v) {
    std::ostringstream s;
    s << v;
    return s.str();
}
template <class T>
std::string text_of(const std::vector<T>& v) {
    std::string s = "[";
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + text_of(v[i]);
    return s + "]";
}

}  // namespace

std::string option_value_text(const AnalyzeOption& o, AnalyzeArgs& a) {
    return std::visit(
        [&](const auto& get) -> std::string {
            const auto& f = get(a);
            using V = std::decay_t<decltype(f)>;
            if constexpr (std::is_same_v<V, bool>) {
                return f != (o.type == AnalyzeType::NegatedFlag) ? "true" : "false";
            } else {
                return text_of(f);
            }
        },
        o.field);
}

namespace {

using T = AnalyzeType;

// The accessor `get` (a lambda from AnalyzeArgs& to one field) as an ArgsFieldRef.
template <class F>
ArgsFieldRef field(F get) {
    using V = std::remove_reference_t<decltype(get(std::declval<AnalyzeArgs&>()))>;
    return ArgsField<V>(get);
}

// clang-format off
#define NLOS_ARG(expr) field([](AnalyzeArgs& a) -> auto& { return a.expr; })
// clang-format on

// One declaration: flag, unit, type, field, help; lists take `count` values (0: any).
AnalyzeOption opt(std::string flag, std::string unit, AnalyzeType type, ArgsFieldRef f, std::string help,
                  std::size_t count = 0) {
    AnalyzeOption o{std::move(flag), std::move(unit), type, std::move(f), std::move(help)};
    o.count = count;
    o.show_default = type != T::Flag && type != T::NegatedFlag;
    return o;
}
// The same, --help quoting no default.
AnalyzeOption opt_nodefault(std::string flag, std::string unit, AnalyzeType type, ArgsFieldRef f, std::string help,
                            std::size_t count = 0) {
    AnalyzeOption o = opt(std::move(flag), std::move(unit), type, std::move(f), std::move(help), count);
    o.show_default = false;
    return o;
}

std::string format(const char* fmt, ...) {
    va_list ap, ap2;
    va_start(ap, fmt);
    va_copy(ap2, ap);
    const int n = std::vsnprintf(nullptr, 0, fmt, ap);
    va_end(ap);
    std::string s(static_cast<std::size_t>(n > 0 ? n : 0) + 1, '\0');
    std::vsnprintf(&s[0], s.size(), fmt, ap2);
    va_end(ap2);
    s.resize(s.size() - 1);
    return s;
}

std::string no_summary(const AnalyzeArgs&, const nlohmann::json&) { return ""; }

// --- The scan layout of cone and visibility -------------------------------------------------------

void add_layout(std::vector<AnalyzeOption>& t, const std::function<LayoutSpec&(AnalyzeArgs&)>& L) {
    auto of = [L](auto member) { return field([ L, member ](AnalyzeArgs & a) -> auto& { return L(a).*member; }); };
    t.push_back(opt("--layout", "", T::Text, of(&LayoutSpec::type),
                    "Measurement layout: confocal | laser | exhaustive | capture"));
    t.push_back(opt("--aperture", "m", T::Numbers, of(&LayoutSpec::aperture),
                    "Sensor aperture w,h (metres), centred on the wall", 2));
    t.push_back(opt("--grid", "", T::Integers, of(&LayoutSpec::grid), "Sensor points nx,ny (cell centres)", 2));
    t.push_back(opt("--laser", "m", T::Numbers, of(&LayoutSpec::lasers),
                    "laser layout: laser points x,y[,x,y...] on the wall"));
    t.push_back(
        opt("--laser-grid", "", T::Integers, of(&LayoutSpec::laser_grid), "exhaustive layout: laser points nx,ny", 2));
    t.push_back(opt_nodefault("--laser-aperture", "m", T::Numbers, of(&LayoutSpec::laser_aperture),
                              "exhaustive layout: laser aperture w,h (default: --aperture)", 2));
    t.push_back(opt_nodefault("--capture", "", T::Path, of(&LayoutSpec::capture),
                              "capture layout: a capture file whose grids give the layout"));
}

// --- cone -------------------------------------------------------------------------------------------

std::vector<AnalyzeOption> cone_options() {
    std::vector<AnalyzeOption> t;
    add_layout(t, [](AnalyzeArgs& a) -> LayoutSpec& { return a.cone.o.layout; });
    t.push_back(
        opt("--point", "m", T::Numbers, NLOS_ARG(cone.o.point), "Point p = x,y,z in the wall frame (z > 0)", 3));
    t.push_back(opt("--azimuths", "", T::Integer, NLOS_ARG(cone.o.azimuths), "Azimuth samples of the cone boundary"));
    t.push_back(opt("--analytic-only", "", T::NegatedFlag, NLOS_ARG(cone.o.numerical), "Skip the numerical MTF"));
    t.push_back(opt("--model", "", T::Text, NLOS_ARG(cone.model), "Numerical model: planar | spherical | elliptical"));
    t.push_back(opt("--window", "m", T::Number, NLOS_ARG(cone.o.mtf.window), "Window side around p (metres)"));
    t.push_back(opt("--n", "", T::Count, NLOS_ARG(cone.o.mtf.n), "Voxels per window side (even)"));
    t.push_back(opt("--nu", "cycles/m", T::Number, NLOS_ARG(cone.o.mtf.nu_c),
                    "Pulse centre path frequency (cycles per metre of path)"));
    t.push_back(
        opt("--bandwidth", "", T::Number, NLOS_ARG(cone.o.mtf.rel_bandwidth), "Pulse spectrum FWHM relative to --nu"));
    t.push_back(opt("--falloff", "", T::Flag, NLOS_ARG(cone.o.mtf.falloff), "Include the 1/r^2 falloff per leg"));
    t.push_back(opt("--threads", "", T::Integer, NLOS_ARG(cone.o.mtf.threads), "FFT threads (0: all)"));
    t.push_back(opt("--out", "", T::Prefix, NLOS_ARG(cone.o.out), "Output prefix"));
    return t;
}

nlohmann::json run_cone(AnalyzeArgs& a) {
    a.cone.o.mtf.model = mtf_model_from_string(a.cone.model);
    return run_cone_report(a.cone.o);
}

std::string cone_summary(const AnalyzeArgs& a, const nlohmann::json& j) {
    const ConeReportOptions& o = a.cone.o;
    return format("cone at (%g, %g, %g): half-angle %.2f deg along x, %.2f deg along the diagonal, tilt %.2f deg\n",
                  o.point[0], o.point[1], o.point[2], j["analytic"]["half_angle_deg"][0].get<double>(),
                  j["analytic"]["half_angle_deg"][o.azimuths / 8].get<double>(),
                  j["analytic"]["tilt_deg"].get<double>());
}

// --- visibility ---------------------------------------------------------------------------------------

const char* const kVisibilityFooter =
    "Reconstructions (--method, --volumes) are scored in the JSON by the energy of the Hann-tapered box around "
    "--point in the --recon-band shell, normalised by Parseval: energy = sum over the band of |DFT|^2 / N "
    "(N voxels in the box); total_energy is the same over every frequency (the tapered box's sum of squares), "
    "so energy <= total_energy, both in (voxel value)^2 summed over voxels; untapered_energy is the box's sum "
    "of squares without the taper. A perspective volume is taken at its planes' true positions.";

// The feature and the prediction's spectrum.
void add_feature_options(std::vector<AnalyzeOption>& t) {
    t.push_back(
        opt("--feature", "", T::Text, NLOS_ARG(visibility.feature), "Feature: patch | edge | corner | gap | curved"));
    t.push_back(opt("--point", "m", T::Numbers, NLOS_ARG(visibility.point), "Feature centre x,y,z", 3));
    t.push_back(opt("--normal", "", T::Numbers, NLOS_ARG(visibility.normal), "Feature normal at psi = 0", 3));
    t.push_back(opt("--size", "m", T::Number, NLOS_ARG(visibility.o.feature.size), "Feature size (metres)"));
    t.push_back(opt("--corner-angle", "deg", T::Number, NLOS_ARG(visibility.o.feature.angle_deg),
                    "Corner interior angle (deg)"));
    t.push_back(opt("--gap", "m", T::Number, NLOS_ARG(visibility.o.feature.gap), "Gap width (metres)"));
    t.push_back(opt("--radius", "m", T::Number, NLOS_ARG(visibility.o.feature.radius),
                    "Curved: sphere radius (> 0 convex toward the wall)"));
    t.push_back(opt_nodefault("--psi", "deg", T::Numbers, NLOS_ARG(visibility.o.psi),
                              "Rotation angles about y (deg); default 0,5,...,60"));
    t.push_back(opt("--band", "cycles/m", T::Numbers, NLOS_ARG(visibility.band),
                    "Path-frequency band nu_lo,nu_hi (cycles/m) of the prediction", 2));
    t.push_back(opt("--window", "m", T::Number, NLOS_ARG(visibility.o.spectral.window),
                    "Window side for the feature's spectrum (metres)"));
    t.push_back(opt("--n", "", T::Count, NLOS_ARG(visibility.o.spectral.n), "Voxels per window side (even)"));
}

// The reconstructions and the outputs.
void add_reconstruction_options(std::vector<AnalyzeOption>& t) {
    t.push_back(opt_nodefault("--method", "", T::Text, NLOS_ARG(visibility.o.method),
                              "Also reconstruct synthetic captures of the rotated patch with this method"));
    t.push_back(opt("--voxel", "m", T::Number, NLOS_ARG(visibility.o.recon.voxel), "Reconstruction voxel (metres)"));
    t.push_back(
        opt("--box", "m", T::Number, NLOS_ARG(visibility.o.recon.box), "Half-side of the scored box (0: 0.75 x size)"));
    t.push_back(opt("--recon-band", "cycles/m", T::Numbers, NLOS_ARG(visibility.recon_band),
                    "Spatial band f_lo,f_hi (cycles/m) scored in reconstructions", 2));
    t.push_back(opt("--pulse-fwhm", "m", T::Number, NLOS_ARG(visibility.o.recon.pulse_fwhm),
                    "Synthetic pulse FWHM (metres of path)"));
    t.push_back(
        opt("--delta-t", "m", T::Number, NLOS_ARG(visibility.o.recon.delta_t), "Synthetic bin width (metres of path)"));
    t.push_back(opt_nodefault("--volumes", "", T::Paths, NLOS_ARG(visibility.o.volumes),
                              "Reconstructions of the rotated patch, one per --psi (e.g. rendered); energies as the "
                              "footer says"));
    t.push_back(opt_nodefault("--spectra", "deg", T::Numbers, NLOS_ARG(visibility.o.spectra_psi),
                              "Also write the feature's spectrum in the k_y = 0 plane, with the cone's mask, at these "
                              "angles (deg) into the JSON (\"spectra\")"));
    t.push_back(opt("--out", "", T::Prefix, NLOS_ARG(visibility.o.out), "Output prefix"));
}

std::vector<AnalyzeOption> visibility_options() {
    std::vector<AnalyzeOption> t;
    add_layout(t, [](AnalyzeArgs& a) -> LayoutSpec& { return a.visibility.o.layout; });
    add_feature_options(t);
    add_reconstruction_options(t);
    return t;
}

nlohmann::json run_visibility(AnalyzeArgs& args) {
    VisibilityArgs& a = args.visibility;
    VisibilityReportOptions& o = a.o;
    o.feature.kind = feature_from_string(a.feature);
    o.feature.p = {a.point[0], a.point[1], a.point[2]};
    o.feature.n = normalize(Vec3(a.normal[0], a.normal[1], a.normal[2]));
    if (length(Vec3(a.normal[0], a.normal[1], a.normal[2])) == 0)
        throw InputError("--normal", "normal must be non-zero");
    o.spectral.nu_lo = a.band[0];
    o.spectral.nu_hi = a.band[1];
    o.recon.f_lo = a.recon_band[0];
    o.recon.f_hi = a.recon_band[1];
    return run_visibility_report(o);
}

std::string visibility_summary(const AnalyzeArgs& a, const nlohmann::json& j) {
    std::string s = format("predicted psi_1/2: %s deg\n", j["predicted"]["psi_half_deg"].dump().c_str());
    if (j.contains("volumes")) s += format("volumes psi_1/2: %s deg\n", j["volumes"]["psi_half_deg"].dump().c_str());
    if (j.contains("reconstructed"))
        s += format("reconstructed psi_1/2 (%s): %s deg\n", a.visibility.o.method.c_str(),
                    j["reconstructed"]["psi_half_deg"].dump().c_str());
    return s;
}

// --- walls, psf, wdf ------------------------------------------------------------------------------------

std::vector<AnalyzeOption> walls_options() {
    std::vector<AnalyzeOption> t;
    t.push_back(opt("--theta", "deg", T::Numbers, NLOS_ARG(walls.theta_deg), "Wall angles (deg)"));
    t.push_back(opt("--x0-max", "m", T::Number, NLOS_ARG(walls.x0_max), "Sensors span [0, x0-max] (metres)"));
    t.push_back(opt("--sensors", "", T::Integer, NLOS_ARG(walls.sensors), "Number of sensors"));
    t.push_back(opt("--bins", "", T::Integer, NLOS_ARG(walls.bins), "Time bins"));
    t.push_back(opt("--delta-t", "m", T::Number, NLOS_ARG(walls.delta_t), "Bin width (metres of round-trip path)"));
    t.push_back(opt("--length", "m", T::Number, NLOS_ARG(walls.length), "Simulated wall length (metres)"));
    t.push_back(opt("--ds", "m", T::Number, NLOS_ARG(walls.ds), "Simulated arc-length step (metres)"));
    t.push_back(opt("--no-falloff", "", T::NegatedFlag, NLOS_ARG(walls.falloff),
                    "Simulate without the 1/r^4 falloff and its correction"));
    t.push_back(opt("--out", "", T::Prefix, NLOS_ARG(walls.out), "Output prefix"));
    return t;
}

// The phasor-field wavelength, named as `nlos recon` names it; --lambda is its former name.
AnalyzeOption wavelength(ArgsFieldRef f, std::string help) {
    AnalyzeOption o = opt("--wavelength", "m", T::Number, std::move(f), std::move(help));
    o.aliases = {"--lambda"};
    return o;
}

std::vector<AnalyzeOption> psf_options() {
    std::vector<AnalyzeOption> t;
    t.push_back(wavelength(NLOS_ARG(psf.lambda), "Phasor-field wavelength (metres)"));
    t.push_back(opt("--aperture", "m", T::Numbers, NLOS_ARG(psf.aperture), "Aperture half-widths wx,wy (metres)", 2));
    t.push_back(opt("--spacing", "m", T::Number, NLOS_ARG(psf.spacing), "Wall sampling (metres)"));
    t.push_back(opt("--depths", "m", T::Numbers, NLOS_ARG(psf.depths), "Target depths (metres)"));
    t.push_back(opt("--offsets", "m", T::Numbers, NLOS_ARG(psf.offsets), "Target lateral offsets along x (metres)"));
    t.push_back(
        opt("--illumination", "", T::Text, NLOS_ARG(psf.illumination), "oneway | confocal (wave number doubled)"));
    t.push_back(opt("--gamma", "m", T::Number, NLOS_ARG(psf.gamma),
                    "Confocal pulse FWHM for the time-domain PSF (metres of path)"));
    t.push_back(opt("--image-n", "", T::Integer, NLOS_ARG(psf.image_n), "PSF image size (even)"));
    t.push_back(opt("--image-step", "m", T::Number, NLOS_ARG(psf.image_step), "PSF image pixel (metres)"));
    t.push_back(opt("--map-depths", "", T::Integer, NLOS_ARG(psf.map_depths), "Fresnel error map: depth samples"));
    t.push_back(opt("--map-offsets", "", T::Integer, NLOS_ARG(psf.map_offsets), "Fresnel error map: offset samples"));
    t.push_back(opt("--out", "", T::Prefix, NLOS_ARG(psf.out), "Output prefix"));
    return t;
}

std::vector<AnalyzeOption> wdf_options() {
    std::vector<AnalyzeOption> t;
    t.push_back(wavelength(NLOS_ARG(wdf.lambda), "Wavelength (metres)"));
    t.push_back(opt("--n", "", T::Integer, NLOS_ARG(wdf.n), "Samples (even)"));
    t.push_back(opt("--dx", "m", T::Number, NLOS_ARG(wdf.dx), "Sample spacing (metres, <= lambda/4)"));
    t.push_back(opt("--z", "m", T::Numbers, NLOS_ARG(wdf.z), "Propagation distances (metres)"));
    t.push_back(opt("--sigma", "m", T::Number, NLOS_ARG(wdf.sigma), "Gaussian source width (metres)"));
    t.push_back(opt("--aperture", "m", T::Number, NLOS_ARG(wdf.half_aperture),
                    "Confocal illumination aperture half-width (metres)"));
    t.push_back(opt("--laser-x", "m", T::Number, NLOS_ARG(wdf.x_i), "Point illumination position x_i (metres)"));
    t.push_back(opt("--out", "", T::Prefix, NLOS_ARG(wdf.out), "Output prefix"));
    return t;
}

// --- metrics ---------------------------------------------------------------------------------------------

std::vector<AnalyzeOption> metrics_options() {
    std::vector<AnalyzeOption> t;
    t.push_back(opt_nodefault("--volume", "", T::Path, NLOS_ARG(metrics.volume), "Reconstructed volume (HDF5)"));
    t.push_back(opt_nodefault("--ground-truth", "", T::Path, NLOS_ARG(metrics.ground_truth),
                              "Capture whose scene_info holds ground_truth, or a JSON file"));
    t[0].required = t[1].required = true;
    t.push_back(opt("--threshold", "", T::Number, NLOS_ARG(metrics.depth_threshold),
                    "Depth mask: fraction of the global maximum"));
    t.push_back(opt_nodefault("--bar-widths", "m", T::Numbers, NLOS_ARG(metrics.bar_widths),
                              "Bar chart group widths (metres), bars_scene layout"));
    t.push_back(opt("--bars", "", T::Integer, NLOS_ARG(metrics.bars), "Bars per group"));
    t.push_back(opt("--bar-length", "m", T::Number, NLOS_ARG(metrics.bar_length), "Bar length (metres)"));
    t.push_back(opt("--bar-gap", "m", T::Number, NLOS_ARG(metrics.bar_gap), "Gap between groups (metres)"));
    t.push_back(
        opt("--bar-center", "m", T::Numbers, NLOS_ARG(metrics.bar_center), "Chart centre x,y in the wall frame", 2));
    t.push_back(opt("--out", "", T::Prefix, NLOS_ARG(metrics.out), "Output prefix"));
    return t;
}

std::string metrics_summary(const AnalyzeArgs&, const nlohmann::json& j) {
    return format("depth RMSE %s m, MAE %s m, PSNR %s dB, SSIM %.4f, shape IoU %.4f, NCC %.4f\n",
                  j["depth"]["rmse_m"].dump().c_str(), j["depth"]["mae_m"].dump().c_str(),
                  j["front_projection"]["psnr_db"].dump().c_str(), j["front_projection"]["ssim"].get<double>(),
                  j["front_projection"]["shape_iou"].get<double>(), j["front_projection"]["ncc"].get<double>());
}

}  // namespace

const Registry<Analysis>& analyses() {
    static const Registry<Analysis> table({
        {"cone", "Local Fourier cone at a point: analytic half-angles and numerical MTF", "", cone_options(), run_cone,
         cone_summary},
        {"visibility", "Feature visibility under rotation: cone prediction and reconstructions", kVisibilityFooter,
         visibility_options(), run_visibility, visibility_summary},
        {"walls", "Invisible walls: 2D confocal data of walls at angle theta (Fig. 5.6)", "", walls_options(),
         [](AnalyzeArgs& a) { return run_walls_report(a.walls); }, no_summary},
        {"psf", "RSD PSF of a finite aperture, resolution closed forms, Fresnel error map", "", psf_options(),
         [](AnalyzeArgs& a) { return run_psf_report(a.psf); }, no_summary},
        {"wdf", "Wigner distributions of 1D wavefronts: RSD vs Fresnel (Fig. 4.2, 4.4)", "", wdf_options(),
         [](AnalyzeArgs& a) { return run_wdf_report(a.wdf); }, no_summary},
        {"metrics", "Score a reconstructed volume against the renderer's ground truth", "", metrics_options(),
         [](AnalyzeArgs& a) { return run_metrics_report(a.metrics); }, metrics_summary},
    });
    return table;
}

}  // namespace nlos::analysis

// nlos analyze cone|visibility|walls|psf|wdf|metrics: the missing-cone and resolution analyses.
// Each subcommand writes <out>.json and <out>_*.png; bad input exits with code 2.
#include <cstdio>
#include <memory>

#include "analysis/report.h"
#include "apps/command.h"
#include "core/error.h"

namespace {

using namespace nlos::analysis;

void add_layout(CLI::App* s, LayoutSpec& l) {
    s->add_option("--layout", l.type, "Measurement layout: confocal | laser | exhaustive | capture")
        ->capture_default_str();
    s->add_option("--aperture", l.aperture, "Sensor aperture w,h (metres), centred on the wall")
        ->delimiter(',')
        ->expected(2)
        ->capture_default_str();
    s->add_option("--grid", l.grid, "Sensor points nx,ny (cell centres)")
        ->delimiter(',')
        ->expected(2)
        ->capture_default_str();
    s->add_option("--laser", l.lasers, "laser layout: laser points x,y[,x,y...] on the wall")
        ->delimiter(',')
        ->capture_default_str();
    s->add_option("--laser-grid", l.laser_grid, "exhaustive layout: laser points nx,ny")
        ->delimiter(',')
        ->expected(2)
        ->capture_default_str();
    s->add_option("--laser-aperture", l.laser_aperture, "exhaustive layout: laser aperture w,h (default: --aperture)")
        ->delimiter(',')
        ->expected(2);
    s->add_option("--capture", l.capture, "capture layout: a capture file whose grids give the layout");
}

void print_files(const nlohmann::json& j) {
    for (auto& f : j["files"]) std::printf("wrote %s\n", f.get<std::string>().c_str());
}

// One `nlos analyze` subcommand: added to the command with its options by an add_* function
// below; `run` writes the report and returns its JSON (the files it wrote under "files").
struct Report {
    CLI::App* sub;
    std::function<nlohmann::json()> run;
};

Report add_cone(CLI::App& app) {
    auto o = std::make_shared<ConeReportOptions>();
    auto model = std::make_shared<std::string>("planar");
    CLI::App* c = app.add_subcommand("cone", "Local Fourier cone at a point: analytic half-angles and numerical MTF");
    add_layout(c, o->layout);
    c->add_option("--point", o->point, "Point p = x,y,z in the wall frame (z > 0)")
        ->delimiter(',')
        ->expected(3)
        ->capture_default_str();
    c->add_option("--azimuths", o->azimuths, "Azimuth samples of the cone boundary")->capture_default_str();
    c->add_flag("!--analytic-only", o->numerical, "Skip the numerical MTF");
    c->add_option("--model", *model, "Numerical model: planar | spherical | elliptical")->capture_default_str();
    c->add_option("--window", o->mtf.window, "Window side around p (metres)")->capture_default_str();
    c->add_option("--n", o->mtf.n, "Voxels per window side (even)")->capture_default_str();
    c->add_option("--nu", o->mtf.nu_c, "Pulse centre path frequency (cycles per metre of path)")->capture_default_str();
    c->add_option("--bandwidth", o->mtf.rel_bandwidth, "Pulse spectrum FWHM relative to --nu")->capture_default_str();
    c->add_flag("--falloff", o->mtf.falloff, "Include the 1/r^2 falloff per leg");
    c->add_option("--threads", o->mtf.threads, "FFT threads (0: all)")->capture_default_str();
    c->add_option("--out", o->out, "Output prefix")->capture_default_str();
    return {c, [o, model] {
                o->mtf.model = mtf_model_from_string(*model);
                nlohmann::json j = run_cone_report(*o);
                std::printf(
                    "cone at (%g, %g, %g): half-angle %.2f deg along x, %.2f deg along the diagonal, tilt %.2f deg\n",
                    o->point[0], o->point[1], o->point[2], j["analytic"]["half_angle_deg"][0].get<double>(),
                    j["analytic"]["half_angle_deg"][o->azimuths / 8].get<double>(),
                    j["analytic"]["tilt_deg"].get<double>());
                return j;
            }};
}

// The options `nlos analyze visibility` reads as lists before they become VisibilityReportOptions.
struct VisibilityArgs {
    VisibilityReportOptions o;
    std::string feature = "patch";
    std::vector<double> point{0, 0, 1}, normal{0, 0, -1}, band{20, 45}, recon_band{10, 25};
};

nlohmann::json run_visibility(VisibilityArgs& a) {
    VisibilityReportOptions& o = a.o;
    o.feature.kind = feature_from_string(a.feature);
    o.feature.p = {a.point[0], a.point[1], a.point[2]};
    o.feature.n = nlos::normalize(nlos::Vec3(a.normal[0], a.normal[1], a.normal[2]));
    if (nlos::length(nlos::Vec3(a.normal[0], a.normal[1], a.normal[2])) == 0)
        throw nlos::InputError("--normal", "normal must be non-zero");
    o.spectral.nu_lo = a.band[0];
    o.spectral.nu_hi = a.band[1];
    o.recon.f_lo = a.recon_band[0];
    o.recon.f_hi = a.recon_band[1];
    nlohmann::json j = run_visibility_report(o);
    std::printf("predicted psi_1/2: %s deg\n", j["predicted"]["psi_half_deg"].dump().c_str());
    if (j.contains("volumes")) std::printf("volumes psi_1/2: %s deg\n", j["volumes"]["psi_half_deg"].dump().c_str());
    if (j.contains("reconstructed"))
        std::printf("reconstructed psi_1/2 (%s): %s deg\n", o.method.c_str(),
                    j["reconstructed"]["psi_half_deg"].dump().c_str());
    return j;
}

Report add_visibility(CLI::App& app) {
    auto a = std::make_shared<VisibilityArgs>();
    VisibilityReportOptions& o = a->o;
    CLI::App* v =
        app.add_subcommand("visibility", "Feature visibility under rotation: cone prediction and reconstructions");
    v->footer(
        "Reconstructions (--method, --volumes) are scored in the JSON by the energy of the Hann-tapered box around "
        "--point in the --recon-band shell, normalised by Parseval: energy = sum over the band of |DFT|^2 / N "
        "(N voxels in the box); total_energy is the same over every frequency (the tapered box's sum of squares), "
        "so energy <= total_energy, both in (voxel value)^2 summed over voxels; untapered_energy is the box's sum "
        "of squares without the taper. A perspective volume is taken at its planes' true positions.");
    add_layout(v, o.layout);
    v->add_option("--feature", a->feature, "Feature: patch | edge | corner | gap | curved")->capture_default_str();
    v->add_option("--point", a->point, "Feature centre x,y,z")->delimiter(',')->expected(3)->capture_default_str();
    v->add_option("--normal", a->normal, "Feature normal at psi = 0")
        ->delimiter(',')
        ->expected(3)
        ->capture_default_str();
    v->add_option("--size", o.feature.size, "Feature size (metres)")->capture_default_str();
    v->add_option("--corner-angle", o.feature.angle_deg, "Corner interior angle (deg)")->capture_default_str();
    v->add_option("--gap", o.feature.gap, "Gap width (metres)")->capture_default_str();
    v->add_option("--radius", o.feature.radius, "Curved: sphere radius (> 0 convex toward the wall)")
        ->capture_default_str();
    v->add_option("--psi", o.psi, "Rotation angles about y (deg); default 0,5,...,60")->delimiter(',');
    v->add_option("--band", a->band, "Path-frequency band nu_lo,nu_hi (cycles/m) of the prediction")
        ->delimiter(',')
        ->expected(2)
        ->capture_default_str();
    v->add_option("--window", o.spectral.window, "Window side for the feature's spectrum (metres)")
        ->capture_default_str();
    v->add_option("--n", o.spectral.n, "Voxels per window side (even)")->capture_default_str();
    v->add_option("--method", o.method, "Also reconstruct synthetic captures of the rotated patch with this method");
    v->add_option("--voxel", o.recon.voxel, "Reconstruction voxel (metres)")->capture_default_str();
    v->add_option("--box", o.recon.box, "Half-side of the scored box (0: 0.75 x size)")->capture_default_str();
    v->add_option("--recon-band", a->recon_band, "Spatial band f_lo,f_hi (cycles/m) scored in reconstructions")
        ->delimiter(',')
        ->expected(2)
        ->capture_default_str();
    v->add_option("--pulse-fwhm", o.recon.pulse_fwhm, "Synthetic pulse FWHM (metres of path)")->capture_default_str();
    v->add_option("--delta-t", o.recon.delta_t, "Synthetic bin width (metres of path)")->capture_default_str();
    v->add_option("--volumes", o.volumes,
                  "Reconstructions of the rotated patch, one per --psi (e.g. rendered); energies as the footer says")
        ->delimiter(',');
    v->add_option("--spectra", o.spectra_psi,
                  "Also write the feature's spectrum in the k_y = 0 plane, with the cone's mask, at these angles "
                  "(deg) into the JSON (\"spectra\")")
        ->delimiter(',');
    v->add_option("--out", o.out, "Output prefix")->capture_default_str();
    return {v, [a] { return run_visibility(*a); }};
}

Report add_walls(CLI::App& app) {
    auto o = std::make_shared<WallsReportOptions>();
    CLI::App* w = app.add_subcommand("walls", "Invisible walls: 2D confocal data of walls at angle theta (Fig. 5.6)");
    w->add_option("--theta", o->theta_deg, "Wall angles (deg)")->delimiter(',')->capture_default_str();
    w->add_option("--x0-max", o->x0_max, "Sensors span [0, x0-max] (metres)")->capture_default_str();
    w->add_option("--sensors", o->sensors, "Number of sensors")->capture_default_str();
    w->add_option("--bins", o->bins, "Time bins")->capture_default_str();
    w->add_option("--delta-t", o->delta_t, "Bin width (metres of round-trip path)")->capture_default_str();
    w->add_option("--length", o->length, "Simulated wall length (metres)")->capture_default_str();
    w->add_option("--ds", o->ds, "Simulated arc-length step (metres)")->capture_default_str();
    w->add_flag("!--no-falloff", o->falloff, "Simulate without the 1/r^4 falloff and its correction");
    w->add_option("--out", o->out, "Output prefix")->capture_default_str();
    return {w, [o] { return run_walls_report(*o); }};
}

Report add_psf(CLI::App& app) {
    auto o = std::make_shared<PsfReportOptions>();
    CLI::App* p = app.add_subcommand("psf", "RSD PSF of a finite aperture, resolution closed forms, Fresnel error map");
    p->add_option("--lambda", o->lambda, "Phasor-field wavelength (metres)")->capture_default_str();
    p->add_option("--aperture", o->aperture, "Aperture half-widths wx,wy (metres)")
        ->delimiter(',')
        ->expected(2)
        ->capture_default_str();
    p->add_option("--spacing", o->spacing, "Wall sampling (metres)")->capture_default_str();
    p->add_option("--depths", o->depths, "Target depths (metres)")->delimiter(',')->capture_default_str();
    p->add_option("--offsets", o->offsets, "Target lateral offsets along x (metres)")
        ->delimiter(',')
        ->capture_default_str();
    p->add_option("--illumination", o->illumination, "oneway | confocal (wave number doubled)")->capture_default_str();
    p->add_option("--gamma", o->gamma, "Confocal pulse FWHM for the time-domain PSF (metres of path)")
        ->capture_default_str();
    p->add_option("--image-n", o->image_n, "PSF image size (even)")->capture_default_str();
    p->add_option("--image-step", o->image_step, "PSF image pixel (metres)")->capture_default_str();
    p->add_option("--map-depths", o->map_depths, "Fresnel error map: depth samples")->capture_default_str();
    p->add_option("--map-offsets", o->map_offsets, "Fresnel error map: offset samples")->capture_default_str();
    p->add_option("--out", o->out, "Output prefix")->capture_default_str();
    return {p, [o] { return run_psf_report(*o); }};
}

Report add_wdf(CLI::App& app) {
    auto o = std::make_shared<WdfReportOptions>();
    CLI::App* d = app.add_subcommand("wdf", "Wigner distributions of 1D wavefronts: RSD vs Fresnel (Fig. 4.2, 4.4)");
    d->add_option("--lambda", o->lambda, "Wavelength (metres)")->capture_default_str();
    d->add_option("--n", o->n, "Samples (even)")->capture_default_str();
    d->add_option("--dx", o->dx, "Sample spacing (metres, <= lambda/4)")->capture_default_str();
    d->add_option("--z", o->z, "Propagation distances (metres)")->delimiter(',')->capture_default_str();
    d->add_option("--sigma", o->sigma, "Gaussian source width (metres)")->capture_default_str();
    d->add_option("--aperture", o->half_aperture, "Confocal illumination aperture half-width (metres)")
        ->capture_default_str();
    d->add_option("--laser-x", o->x_i, "Point illumination position x_i (metres)")->capture_default_str();
    d->add_option("--out", o->out, "Output prefix")->capture_default_str();
    return {d, [o] { return run_wdf_report(*o); }};
}

Report add_metrics(CLI::App& app) {
    auto o = std::make_shared<MetricsReportOptions>();
    CLI::App* m = app.add_subcommand("metrics", "Score a reconstructed volume against the renderer's ground truth");
    m->add_option("--volume", o->volume, "Reconstructed volume (HDF5)")->required();
    m->add_option("--ground-truth", o->ground_truth, "Capture whose scene_info holds ground_truth, or a JSON file")
        ->required();
    m->add_option("--threshold", o->depth_threshold, "Depth mask: fraction of the global maximum")
        ->capture_default_str();
    m->add_option("--bar-widths", o->bar_widths, "Bar chart group widths (metres), bars_scene layout")->delimiter(',');
    m->add_option("--bars", o->bars, "Bars per group")->capture_default_str();
    m->add_option("--bar-length", o->bar_length, "Bar length (metres)")->capture_default_str();
    m->add_option("--bar-gap", o->bar_gap, "Gap between groups (metres)")->capture_default_str();
    m->add_option("--bar-center", o->bar_center, "Chart centre x,y in the wall frame")
        ->delimiter(',')
        ->expected(2)
        ->capture_default_str();
    m->add_option("--out", o->out, "Output prefix")->capture_default_str();
    return {m, [o] {
                nlohmann::json j = run_metrics_report(*o);
                std::printf(
                    "depth RMSE %s m, MAE %s m, PSNR %s dB, SSIM %.4f, shape IoU %.4f, NCC %.4f\n",
                    j["depth"]["rmse_m"].dump().c_str(), j["depth"]["mae_m"].dump().c_str(),
                    j["front_projection"]["psnr_db"].dump().c_str(), j["front_projection"]["ssim"].get<double>(),
                    j["front_projection"]["shape_iou"].get<double>(), j["front_projection"]["ncc"].get<double>());
                return j;
            }};
}

std::function<int()> setup(CLI::App& app) {
    app.require_subcommand(1);
    std::vector<Report> reports;
    for (auto add : {add_cone, add_visibility, add_walls, add_psf, add_wdf, add_metrics}) reports.push_back(add(app));
    return [reports] {
        for (const Report& r : reports)
            if (r.sub->parsed()) print_files(r.run());
        return 0;
    };
}

}  // namespace

nlos::app::Command nlos::app::analyze_command() {
    return {"analyze", "Missing-cone analysis: Fourier cones, feature visibility, invisible walls, PSFs, WDFs, metrics",
            setup};
}

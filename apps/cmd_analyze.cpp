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
    s->add_option("--layout", l.type, "Measurement layout: confocal | laser | exhaustive | capture")->capture_default_str();
    s->add_option("--aperture", l.aperture, "Sensor aperture w,h (metres), centred on the wall")
        ->delimiter(',')->expected(2)->capture_default_str();
    s->add_option("--grid", l.grid, "Sensor points nx,ny (cell centres)")->delimiter(',')->expected(2)->capture_default_str();
    s->add_option("--laser", l.lasers, "laser layout: laser points x,y[,x,y...] on the wall")
        ->delimiter(',')->capture_default_str();
    s->add_option("--laser-grid", l.laser_grid, "exhaustive layout: laser points nx,ny")
        ->delimiter(',')->expected(2)->capture_default_str();
    s->add_option("--laser-aperture", l.laser_aperture, "exhaustive layout: laser aperture w,h (default: --aperture)")
        ->delimiter(',')->expected(2);
    s->add_option("--capture", l.capture, "capture layout: a capture file whose grids give the layout");
}

void print_files(const nlohmann::json& j) {
    for (auto& f : j["files"]) std::printf("wrote %s\n", f.get<std::string>().c_str());
}

const nlos::app::Registration reg(
    "analyze", "Missing-cone analysis: Fourier cones, feature visibility, invisible walls, PSFs, WDFs, metrics",
    [](CLI::App& app) {
        app.require_subcommand(1);
        auto cone = std::make_shared<ConeReportOptions>();
        auto vis = std::make_shared<VisibilityReportOptions>();
        auto walls = std::make_shared<WallsReportOptions>();
        auto psf = std::make_shared<PsfReportOptions>();
        auto wdf = std::make_shared<WdfReportOptions>();
        auto met = std::make_shared<MetricsReportOptions>();
        auto strs = std::make_shared<std::vector<std::string>>(3);  // cone model, vis feature, vis normal-as-text
        auto vis_point = std::make_shared<std::vector<double>>(std::vector<double>{0, 0, 1});
        auto vis_normal = std::make_shared<std::vector<double>>(std::vector<double>{0, 0, -1});
        auto vis_band = std::make_shared<std::vector<double>>(std::vector<double>{20, 45});
        auto rec_band = std::make_shared<std::vector<double>>(std::vector<double>{10, 25});
        (*strs)[0] = "planar";
        (*strs)[1] = "patch";

        CLI::App* c = app.add_subcommand("cone", "Local Fourier cone at a point: analytic half-angles and numerical MTF");
        add_layout(c, cone->layout);
        c->add_option("--point", cone->point, "Point p = x,y,z in the wall frame (z > 0)")
            ->delimiter(',')->expected(3)->capture_default_str();
        c->add_option("--azimuths", cone->azimuths, "Azimuth samples of the cone boundary")->capture_default_str();
        c->add_flag("!--analytic-only", cone->numerical, "Skip the numerical MTF");
        c->add_option("--model", (*strs)[0], "Numerical model: planar | spherical | elliptical")->capture_default_str();
        c->add_option("--window", cone->mtf.window, "Window side around p (metres)")->capture_default_str();
        c->add_option("--n", cone->mtf.n, "Voxels per window side (even)")->capture_default_str();
        c->add_option("--nu", cone->mtf.nu_c, "Pulse centre path frequency (cycles per metre of path)")->capture_default_str();
        c->add_option("--bandwidth", cone->mtf.rel_bandwidth, "Pulse spectrum FWHM relative to --nu")->capture_default_str();
        c->add_flag("--falloff", cone->mtf.falloff, "Include the 1/r^2 falloff per leg");
        c->add_option("--threads", cone->mtf.threads, "FFT threads (0: all)")->capture_default_str();
        c->add_option("--out", cone->out, "Output prefix")->capture_default_str();

        CLI::App* v = app.add_subcommand("visibility", "Feature visibility under rotation: cone prediction and reconstructions");
        add_layout(v, vis->layout);
        v->add_option("--feature", (*strs)[1], "Feature: patch | edge | corner | gap | curved")->capture_default_str();
        v->add_option("--point", *vis_point, "Feature centre x,y,z")->delimiter(',')->expected(3)->capture_default_str();
        v->add_option("--normal", *vis_normal, "Feature normal at psi = 0")->delimiter(',')->expected(3)->capture_default_str();
        v->add_option("--size", vis->feature.size, "Feature size (metres)")->capture_default_str();
        v->add_option("--corner-angle", vis->feature.angle_deg, "Corner interior angle (deg)")->capture_default_str();
        v->add_option("--gap", vis->feature.gap, "Gap width (metres)")->capture_default_str();
        v->add_option("--radius", vis->feature.radius, "Curved: sphere radius (> 0 convex toward the wall)")->capture_default_str();
        v->add_option("--psi", vis->psi, "Rotation angles about y (deg); default 0,5,...,60")->delimiter(',');
        v->add_option("--band", *vis_band, "Path-frequency band nu_lo,nu_hi (cycles/m) of the prediction")
            ->delimiter(',')->expected(2)->capture_default_str();
        v->add_option("--window", vis->spectral.window, "Window side for the feature's spectrum (metres)")->capture_default_str();
        v->add_option("--n", vis->spectral.n, "Voxels per window side")->capture_default_str();
        v->add_option("--method", vis->method, "Also reconstruct synthetic captures of the rotated patch with this method");
        v->add_option("--voxel", vis->recon.voxel, "Reconstruction voxel (metres)")->capture_default_str();
        v->add_option("--box", vis->recon.box, "Half-side of the scored box (0: 0.75 x size)")->capture_default_str();
        v->add_option("--recon-band", *rec_band, "Spatial band f_lo,f_hi (cycles/m) scored in reconstructions")
            ->delimiter(',')->expected(2)->capture_default_str();
        v->add_option("--pulse-fwhm", vis->recon.pulse_fwhm, "Synthetic pulse FWHM (metres of path)")->capture_default_str();
        v->add_option("--delta-t", vis->recon.delta_t, "Synthetic bin width (metres of path)")->capture_default_str();
        v->add_option("--volumes", vis->volumes, "Reconstructions of the rotated patch, one per --psi (e.g. rendered)")
            ->delimiter(',');
        v->add_option("--out", vis->out, "Output prefix")->capture_default_str();

        CLI::App* w = app.add_subcommand("walls", "Invisible walls: 2D confocal data of walls at angle theta (Fig. 5.6)");
        w->add_option("--theta", walls->theta_deg, "Wall angles (deg)")->delimiter(',')->capture_default_str();
        w->add_option("--x0-max", walls->x0_max, "Sensors span [0, x0-max] (metres)")->capture_default_str();
        w->add_option("--sensors", walls->sensors, "Number of sensors")->capture_default_str();
        w->add_option("--bins", walls->bins, "Time bins")->capture_default_str();
        w->add_option("--delta-t", walls->delta_t, "Bin width (metres of round-trip path)")->capture_default_str();
        w->add_option("--length", walls->length, "Simulated wall length (metres)")->capture_default_str();
        w->add_option("--ds", walls->ds, "Simulated arc-length step (metres)")->capture_default_str();
        w->add_flag("!--no-falloff", walls->falloff, "Simulate without the 1/r^4 falloff and its correction");
        w->add_option("--out", walls->out, "Output prefix")->capture_default_str();

        CLI::App* p = app.add_subcommand("psf", "RSD PSF of a finite aperture, resolution closed forms, Fresnel error map");
        p->add_option("--lambda", psf->lambda, "Phasor-field wavelength (metres)")->capture_default_str();
        p->add_option("--aperture", psf->aperture, "Aperture half-widths wx,wy (metres)")->delimiter(',')->expected(2)->capture_default_str();
        p->add_option("--spacing", psf->spacing, "Wall sampling (metres)")->capture_default_str();
        p->add_option("--depths", psf->depths, "Target depths (metres)")->delimiter(',')->capture_default_str();
        p->add_option("--offsets", psf->offsets, "Target lateral offsets along x (metres)")->delimiter(',')->capture_default_str();
        p->add_option("--illumination", psf->illumination, "oneway | confocal (wave number doubled)")->capture_default_str();
        p->add_option("--gamma", psf->gamma, "Confocal pulse FWHM for the time-domain PSF (metres of path)")->capture_default_str();
        p->add_option("--image-n", psf->image_n, "PSF image size (even)")->capture_default_str();
        p->add_option("--image-step", psf->image_step, "PSF image pixel (metres)")->capture_default_str();
        p->add_option("--map-depths", psf->map_depths, "Fresnel error map: depth samples")->capture_default_str();
        p->add_option("--map-offsets", psf->map_offsets, "Fresnel error map: offset samples")->capture_default_str();
        p->add_option("--out", psf->out, "Output prefix")->capture_default_str();

        CLI::App* d = app.add_subcommand("wdf", "Wigner distributions of 1D wavefronts: RSD vs Fresnel (Fig. 4.2, 4.4)");
        d->add_option("--lambda", wdf->lambda, "Wavelength (metres)")->capture_default_str();
        d->add_option("--n", wdf->n, "Samples")->capture_default_str();
        d->add_option("--dx", wdf->dx, "Sample spacing (metres, <= lambda/4)")->capture_default_str();
        d->add_option("--z", wdf->z, "Propagation distances (metres)")->delimiter(',')->capture_default_str();
        d->add_option("--sigma", wdf->sigma, "Gaussian source width (metres)")->capture_default_str();
        d->add_option("--aperture", wdf->half_aperture, "Confocal illumination aperture half-width (metres)")->capture_default_str();
        d->add_option("--laser-x", wdf->x_i, "Point illumination position x_i (metres)")->capture_default_str();
        d->add_option("--out", wdf->out, "Output prefix")->capture_default_str();

        CLI::App* m = app.add_subcommand("metrics", "Score a reconstructed volume against the renderer's ground truth");
        m->add_option("--volume", met->volume, "Reconstructed volume (HDF5)")->required();
        m->add_option("--ground-truth", met->ground_truth, "Capture whose scene_info holds ground_truth, or a JSON file")->required();
        m->add_option("--threshold", met->depth_threshold, "Depth mask: fraction of the global maximum")->capture_default_str();
        m->add_option("--bar-widths", met->bar_widths, "Bar chart group widths (metres), bars_scene layout")->delimiter(',');
        m->add_option("--bars", met->bars, "Bars per group")->capture_default_str();
        m->add_option("--bar-length", met->bar_length, "Bar length (metres)")->capture_default_str();
        m->add_option("--bar-gap", met->bar_gap, "Gap between groups (metres)")->capture_default_str();
        m->add_option("--bar-center", met->bar_center, "Chart centre x,y in the wall frame")->delimiter(',')->expected(2)->capture_default_str();
        m->add_option("--out", met->out, "Output prefix")->capture_default_str();

        return std::function<int()>([=]() {
            nlohmann::json j;
            if (c->parsed()) {
                cone->mtf.model = mtf_model_from_string((*strs)[0]);
                j = run_cone_report(*cone);
                std::printf("cone at (%g, %g, %g): half-angle %.2f deg along x, %.2f deg along the diagonal, tilt %.2f deg\n",
                            cone->point[0], cone->point[1], cone->point[2], j["analytic"]["half_angle_deg"][0].get<double>(),
                            j["analytic"]["half_angle_deg"][cone->azimuths / 8].get<double>(),
                            j["analytic"]["tilt_deg"].get<double>());
            } else if (v->parsed()) {
                vis->feature.kind = feature_from_string((*strs)[1]);
                vis->feature.p = {(*vis_point)[0], (*vis_point)[1], (*vis_point)[2]};
                vis->feature.n = nlos::normalize(nlos::Vec3((*vis_normal)[0], (*vis_normal)[1], (*vis_normal)[2]));
                if (nlos::length(nlos::Vec3((*vis_normal)[0], (*vis_normal)[1], (*vis_normal)[2])) == 0)
                    throw nlos::InputError("--normal", "normal must be non-zero");
                vis->spectral.nu_lo = (*vis_band)[0];
                vis->spectral.nu_hi = (*vis_band)[1];
                vis->recon.f_lo = (*rec_band)[0];
                vis->recon.f_hi = (*rec_band)[1];
                j = run_visibility_report(*vis);
                std::printf("predicted psi_1/2: %s deg\n", j["predicted"]["psi_half_deg"].dump().c_str());
                if (j.contains("volumes"))
                    std::printf("volumes psi_1/2: %s deg\n", j["volumes"]["psi_half_deg"].dump().c_str());
                if (j.contains("reconstructed"))
                    std::printf("reconstructed psi_1/2 (%s): %s deg\n", vis->method.c_str(),
                                j["reconstructed"]["psi_half_deg"].dump().c_str());
            } else if (w->parsed()) {
                j = run_walls_report(*walls);
            } else if (p->parsed()) {
                j = run_psf_report(*psf);
            } else if (d->parsed()) {
                j = run_wdf_report(*wdf);
            } else if (m->parsed()) {
                j = run_metrics_report(*met);
                std::printf("depth RMSE %s m, MAE %s m, PSNR %s dB, SSIM %.4f\n", j["depth"]["rmse_m"].dump().c_str(),
                            j["depth"]["mae_m"].dump().c_str(), j["front_projection"]["psnr_db"].dump().c_str(),
                            j["front_projection"]["ssim"].get<double>());
            }
            print_files(j);
            return 0;
        });
    });

}  // namespace

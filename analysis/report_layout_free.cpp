// Reports for the layout-free analyses: invisible walls, PSF / resolution, Wigner distributions,
// and the metrics of a reconstruction against ground truth.
#include <algorithm>
#include <cmath>
#include <fstream>

#include "analysis/figure.h"
#include "analysis/metrics.h"
#include "analysis/psf.h"
#include "analysis/report.h"
#include "analysis/walls.h"
#include "analysis/wdf.h"
#include "core/atomic_file.h"
#include "core/capture_io.h"
#include "core/error.h"
#include "core/volume.h"

namespace nlos::analysis {

namespace {

std::string fmt(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", v);
    return b;
}

std::string checked(const std::string& path) {
    check_output_path(path);
    return path;
}

// Row-major picture of a WDF: rows = mu from +max (top) to -max, columns = x.
std::vector<float> wdf_picture(const Wdf& w, bool absolute) {
    std::size_t n = w.grid.n, m = w.nmu;
    std::vector<float> px(n * m);
    for (std::size_t r = 0; r < m; ++r)
        for (std::size_t c = 0; c < n; ++c) {
            double v = w.w[c * m + (m - 1 - r)];
            px[r * n + c] = float(absolute ? std::abs(v) : std::max(0.0, v));
        }
    return px;
}

}  // namespace

nlohmann::json run_walls_report(const WallsReportOptions& o) {
    if (o.theta_deg.empty()) throw InputError("--theta", "need at least one wall angle");
    if (o.sensors < 1) throw InputError("--sensors", "layout has no points: need at least one sensor");
    if (o.bins < 1) throw InputError("--bins", "need at least one bin");
    if (!(o.x0_max >= 0)) throw InputError("--x0-max", "must be >= 0");
    std::vector<double> x0;
    for (int i = 0; i < o.sensors; ++i) x0.push_back(o.sensors == 1 ? 0.0 : o.x0_max * i / (o.sensors - 1));
    std::string json_path = checked(o.out + ".json");
    std::vector<std::string> files = {json_path};
    nlohmann::json j;
    j["figure"] = "invisible walls: 2D confocal data of a wall at angle theta (the thesis's Eq. 5.4-5.5, Fig. 5.6)";
    j["sensors_x0_m"] = x0;
    j["bins"] = o.bins;
    j["delta_t_m"] = o.delta_t;
    j["falloff_corrected"] = o.falloff;
    std::vector<WallData> counts, sims;
    nlohmann::json walls = nlohmann::json::array();
    for (double th : o.theta_deg) {
        WallData c = wall_signal_count(th, x0, std::size_t(o.bins), o.delta_t);
        WallData s = wall_signal_simulated(th, x0, std::size_t(o.bins), o.delta_t, o.length, o.ds, o.falloff);
        std::string png = checked(o.out + "_theta" + fmt(th) + ".png");
        std::string pngc = checked(o.out + "_theta" + fmt(th) + "_count.png");
        // Rows: sensors (x0 = 0 at the top), columns: bins; the simulated rows each scaled to their maximum.
        std::vector<float> img(s.g.size()), imc(c.g.size());
        for (std::size_t r = 0; r < x0.size(); ++r) {
            double mx = 0;
            for (std::size_t i = 0; i < s.bins; ++i) mx = std::max(mx, s.g[r * s.bins + i]);
            for (std::size_t i = 0; i < s.bins; ++i) {
                img[r * s.bins + i] = mx > 0 ? float(s.g[r * s.bins + i] / mx) : 0.0f;
                imc[r * s.bins + i] = float(c.g[r * s.bins + i]);
            }
        }
        write_map_png(png, img, s.bins, x0.size());
        write_map_png(pngc, imc, c.bins, x0.size());
        files.push_back(png);
        files.push_back(pngc);
        walls.push_back({{"theta_deg", th}, {"count", c.g}, {"simulated", s.g}, {"png", png}, {"png_count", pngc}});
        counts.push_back(std::move(c));
        sims.push_back(std::move(s));
    }
    j["walls"] = walls;
    // Identity beyond pi/2: every pair of walls with theta > 90 deg.
    nlohmann::json same = nlohmann::json::array();
    for (std::size_t a = 0; a < counts.size(); ++a)
        for (std::size_t b = a + 1; b < counts.size(); ++b) {
            double ta = o.theta_deg[a], tb = o.theta_deg[b];
            double amp = 0, mx = 0;
            for (std::size_t i = 0; i < sims[a].g.size(); ++i) {
                amp = std::max(amp, std::abs(sims[a].g[i] - sims[b].g[i]));
                mx = std::max(mx, std::abs(sims[a].g[i]));
            }
            same.push_back({{"theta_deg", {ta, tb}},
                            {"counts_identical", counts[a].g == counts[b].g},
                            {"simulated_support_identical", wall_support(sims[a]) == wall_support(sims[b])},
                            {"simulated_max_relative_difference", mx > 0 ? amp / mx : 0.0}});
        }
    j["comparisons"] = same;
    j["files"] = files;
    write_json_figure(json_path, j);
    return j;
}

nlohmann::json run_psf_report(const PsfReportOptions& o) {
    if (o.aperture.size() != 2) throw InputError("--aperture", "need two half-widths wx,wy");
    if (o.depths.empty()) throw InputError("--depths", "need at least one depth");
    if (o.illumination != "oneway" && o.illumination != "confocal")
        throw InputError("--illumination", "oneway or confocal");
    // Before the profile's range (a multiple of the resolution) is derived from it.
    if (!(o.lambda > 0)) throw InputError("--wavelength", "wavelength must be positive");
    Illumination il = o.illumination == "confocal" ? Illumination::Confocal : Illumination::OneWay;
    Aperture a{o.aperture[0], o.aperture[1], o.spacing};
    for (double z : o.depths)
        if (!(z > 0)) throw InputError("--depths", "targets must be in the hidden scene (z > 0)");
    std::string json_path = checked(o.out + ".json");
    std::vector<std::string> files = {json_path};
    nlohmann::json j;
    j["figure"] =
        "RSD PSF with a finite aperture (the thesis's Eq. 4.16, Fig. 4.3) and the Fresnel focusing error (Eq. 4.20, "
        "Fig. 4.5)";
    j["lambda_m"] = o.lambda;
    j["aperture_half_m"] = o.aperture;
    j["spacing_m"] = o.spacing;
    j["illumination"] = o.illumination;
    nlohmann::json targets = nlohmann::json::array();
    for (double z : o.depths)
        for (double xt : o.offsets) {
            double t[3] = {xt, 0, z};
            double cf = phasor_resolution(o.lambda, a.half_x, z, il);
            PsfProfile p = rsd_psf_profile(a, o.lambda, il, t, 4 * cf, 161);
            PsfImage img = rsd_psf_image(a, o.lambda, il, t, std::size_t(o.image_n), o.image_step);
            double lo, hi;
            rsd_spectrum_bounds(o.lambda, a.half_x, xt, z, il, lo, hi);
            std::string tag = o.out + "_z" + fmt(z) + "_x" + fmt(xt);
            std::string p1 = checked(tag + "_psf.png"), p2 = checked(tag + "_spectrum.png");
            write_map_png(p1, img.intensity, img.n, img.n);
            write_map_png(p2, img.spectrum, img.n, img.n, 3);
            files.push_back(p1);
            files.push_back(p2);
            targets.push_back({{"target_m", {xt, 0, z}},
                               {"first_zero_m", p.first_zero},
                               {"fwhm_m", p.fwhm},
                               {"closed_form_m", cf},
                               {"closed_form_applies", std::abs(xt) < 1e-12},
                               {"spectrum_support_fx_cycles_per_m", {img.f_lo, img.f_hi}},
                               {"expected_support_fx_cycles_per_m", {lo, hi}},
                               {"fft_bin_cycles_per_m", 1 / (img.n * img.step)},
                               {"profile_offset_m", p.offset},
                               {"profile", p.intensity}});
        }
    j["targets"] = targets;
    nlohmann::json conf = nlohmann::json::array();
    for (double z : o.depths) {
        double t[3] = {0, 0, z};
        double dx = confocal_lateral_resolution(o.gamma, a.half_x, z), dz = confocal_axial_resolution(o.gamma);
        ConfocalPsf p = confocal_bp_psf(a, o.gamma, t, 4 * std::max(dx, dz), 161);
        conf.push_back({{"depth_m", z},
                        {"lateral_hwhm_m", p.lateral_hwhm},
                        {"closed_form_dx_m", dx},
                        {"axial_fwhm_m", 2 * p.axial_hwhm},
                        {"closed_form_dz_m", dz}});
    }
    j["confocal_time_domain"] = {
        {"gamma_m", o.gamma}, {"backprojection", "unfiltered, Gaussian pulse"}, {"depths", conf}};
    double zmax = *std::max_element(o.depths.begin(), o.depths.end());
    double zmin = *std::min_element(o.depths.begin(), o.depths.end());
    if (o.map_depths < 2 || o.map_offsets < 2) throw InputError("--map", "the error map needs at least 2 x 2 cells");
    std::vector<double> md = linspace(zmin, std::max(zmax, zmin * 1.01), std::size_t(o.map_depths));
    std::vector<double> mo = linspace(0, a.half_x, std::size_t(o.map_offsets));
    FresnelErrorMap em = fresnel_error_map(a.half_x, o.spacing, o.lambda, il, md, mo,
                                           2 * phasor_resolution(o.lambda, a.half_x, zmin, il), 9);
    std::string mp = checked(o.out + "_fresnel_error.png");
    std::vector<float> pic(em.error.size());
    for (std::size_t r = 0; r < md.size(); ++r)  // rows: depth, nearest at the top
        for (std::size_t c = 0; c < mo.size(); ++c) pic[r * mo.size() + c] = em.error[r * mo.size() + c];
    write_map_png(mp, pic, mo.size(), md.size());
    files.push_back(mp);
    j["fresnel_error"] = {{"quantity", "||U_RSD - U_Fresnel|| / ||U_RSD|| around the target, 1D aperture"},
                          {"depth_m", md},
                          {"offset_m", mo},
                          {"error", em.error}};
    j["files"] = files;
    write_json_figure(json_path, j);
    return j;
}

nlohmann::json run_wdf_report(const WdfReportOptions& o) {
    // Even: the mu axis is centred on bin n/2 (wdf.h, Wdf::mu), which an odd n would put half a bin off.
    if (o.n < 8 || o.n > 2048 || o.n % 2) throw InputError("--n", "need an even number of samples, 8..2048");
    if (o.z.empty()) throw InputError("--z", "need at least one distance");
    if (!(o.sigma > 0)) throw InputError("--sigma", "source width must be positive");
    Grid1 g = centred_grid(std::size_t(o.n), o.dx);
    std::string json_path = checked(o.out + ".json");
    std::vector<std::string> files = {json_path};
    Field1 src(g.n), obj(g.n);
    for (std::size_t i = 0; i < g.n; ++i) {
        double u = g.x(i) / o.sigma;
        src[i] = std::exp(-0.5 * u * u);
        obj[i] = (std::abs(g.x(i)) < 0.05 && std::abs(g.x(i)) > 0.02) ? 1.0 : 0.0;  // two slits
    }
    Wdf wi = wigner(src, g);
    nlohmann::json j;
    j["figure"] = "WDF of 1D phasor-field wavefronts: RSD (Eq. 4.8) vs Fresnel (Eq. 4.9), Fig. 4.2 and 4.4";
    j["lambda_m"] = o.lambda;
    j["grid"] = {{"n", g.n}, {"dx_m", g.dx}, {"dmu_cycles_per_m", wi.dmu}};
    std::string pin = checked(o.out + "_input.png");
    write_map_png(pin, wdf_picture(wi, false), g.n, wi.nmu);
    files.push_back(pin);
    nlohmann::json rows = nlohmann::json::array();
    for (double z : o.z) {
        Wdf wr = wigner(propagate_rsd(src, g, z, o.lambda), g);
        Wdf wf = wigner(propagate_fresnel(src, g, z, o.lambda), g);
        Wdf ws = fresnel_shear(wi, z, o.lambda);
        Wdf wc = rsd_wdf_convolution(wi, z, o.lambda);
        IlluminationWdfs con = illumination_wdfs(obj, g, z, o.lambda, true, o.half_aperture, o.x_i);
        IlluminationWdfs pt = illumination_wdfs(obj, g, z, o.lambda, false, o.half_aperture, o.x_i);
        std::string tag = o.out + "_z" + fmt(z);
        std::vector<std::pair<std::string, std::vector<float>>> pics = {
            {"_rsd.png", wdf_picture(wr, false)},
            {"_fresnel.png", wdf_picture(wf, false)},
            {"_diff.png", wdf_picture(wdf_abs_difference(wr, wf), true)},
            {"_confocal_diff.png", wdf_picture(wdf_abs_difference(con.rsd, con.fresnel), true)},
            {"_point_diff.png", wdf_picture(wdf_abs_difference(pt.rsd, pt.fresnel), true)}};
        for (auto& [suffix, px] : pics) {
            std::string path = checked(tag + suffix);
            write_map_png(path, px, g.n, wi.nmu);
            files.push_back(path);
        }
        rows.push_back({{"z_m", z},
                        {"rsd_vs_fresnel", wdf_difference(wr, wf)},
                        {"shear_vs_direct_fresnel", wdf_difference(wf, ws)},
                        {"xconvolution_vs_direct_rsd", wdf_difference(wr, wc)},
                        {"confocal_rsd_vs_fresnel", con.difference},
                        {"point_rsd_vs_fresnel", pt.difference}});
    }
    j["source_sigma_m"] = o.sigma;
    j["object"] = "two slits, 0.02 < |x| < 0.05 m";
    j["distances"] = rows;
    j["difference_metric"] = "||a/max|a| - b/max|b||| / ||a/max|a|||";
    j["files"] = files;
    write_json_figure(json_path, j);
    return j;
}

nlohmann::json run_metrics_report(const MetricsReportOptions& o) {
    if (o.volume.empty()) throw InputError("--volume", "a reconstructed volume is required");
    if (o.ground_truth.empty()) throw InputError("--ground-truth", "a capture (or JSON) with ground truth is required");
    nlohmann::json info;
    if (o.ground_truth.size() > 5 && o.ground_truth.substr(o.ground_truth.size() - 5) == ".json") {
        std::ifstream f(o.ground_truth);
        if (!f) throw InputError(o.ground_truth, "cannot open");
        try {
            info = nlohmann::json::parse(f);
        } catch (const std::exception& e) { throw InputError(o.ground_truth, std::string("not JSON: ") + e.what()); }
    } else {
        info = read_capture(o.ground_truth).scene_info;
    }
    GroundTruthMaps gt = parse_ground_truth(info, o.ground_truth);
    Volume v = read_volume(o.volume);
    std::vector<BarGroup> bars;
    if (!o.bar_widths.empty()) {
        if (o.bar_center.size() != 2) throw InputError("--bar-center", "need x,y");
        bars = bar_chart_groups(o.bar_widths, o.bars, o.bar_length, o.bar_gap, o.bar_center[0], o.bar_center[1]);
    }
    std::string json_path = checked(o.out + ".json");
    std::string pe = checked(o.out + "_estimate.png"), pg = checked(o.out + "_truth.png"),
                pd = checked(o.out + "_depth.png");
    VolumeScore s = score_volume(v, gt, o.depth_threshold, bars);
    std::size_t nx = gt.x.size(), ny = gt.y.size();
    auto picture = [&](const std::vector<float>& a) {  // rows = y from top, columns = x
        std::vector<float> px(nx * ny);
        for (std::size_t r = 0; r < ny; ++r)
            for (std::size_t c = 0; c < nx; ++c) px[r * nx + c] = std::max(0.0f, a[c * ny + (ny - 1 - r)]);
        return px;
    };
    write_map_png(pe, picture(s.est_image), nx, ny);
    write_map_png(pg, picture(s.gt_image), nx, ny);
    write_map_png(pd, picture(s.est_depth), nx, ny);
    nlohmann::json j;
    j["volume"] = o.volume;
    j["ground_truth"] = o.ground_truth;
    j["depth_threshold"] = o.depth_threshold;
    j["volume_axes"] =
        s.wall_frame
            ? nlohmann::json{{"frame", "perspective"},
                             {"scored_on",
                              "each plane resampled (bilinear) at its true lateral positions "
                              "(info.perspective.scale) onto shared wall-frame axes of the nearest plane's spacing"},
                             {"scored_samples", {s.scored_nx, s.scored_ny}}}
            : nlohmann::json{{"frame", "shared"},
                             {"scored_on", "the volume's x, y axes (every plane shares them)"},
                             {"scored_samples", {s.scored_nx, s.scored_ny}}};
    j["depth"] = {{"rmse_m", json_number(s.depth.rmse)},
                  {"mae_m", json_number(s.depth.mae)},
                  {"median_abs_m", json_number(s.depth.median)},
                  {"pixels", s.depth.count},
                  {"coverage", s.depth.coverage}};
    j["front_projection"] = {{"psnr_db", json_number(s.psnr)},
                             {"psnr_infinite", std::isinf(s.psnr)},
                             {"ssim", s.ssim},
                             {"shape_iou", s.iou},
                             {"shape_iou_level", kShapeIouLevel},
                             {"ncc", s.ncc},
                             {"ncc_form",
                              "zero-mean normalised cross-correlation of the front view (max over z) on the volume's "
                              "x, y with the ground truth's albedo resampled onto them (cell means)"}};
    if (!bars.empty()) {
        j["bars"] = {
            {"widths_m", o.bar_widths},
            {"criterion_dip", kRayleighDip},
            {"resolved_width_m", s.resolved_width < 0 ? nlohmann::json(nullptr) : nlohmann::json(s.resolved_width)}};
        nlohmann::json dips = nlohmann::json::array();
        for (auto& b : bars) dips.push_back(bar_dip(s.est_image, gt.x, gt.y, b));
        j["bars"]["dips"] = dips;
    }
    j["files"] = {json_path, pe, pg, pd};
    write_json_figure(json_path, j);
    return j;
}

}  // namespace nlos::analysis

// Reports for the layout-dependent analyses: the cone (analytic and numerical) and feature visibility.
#include <algorithm>
#include <cmath>

#include "analysis/cone.h"
#include "analysis/figure.h"
#include "analysis/report.h"
#include "core/atomic_file.h"
#include "core/capture_io.h"
#include "core/error.h"
#include "core/volume.h"

namespace nlos::analysis {

namespace {

Vec3 vec3(const std::vector<double>& v, const std::string& where) {
    if (v.size() != 3) throw InputError(where, "expected three numbers x,y,z");
    return {v[0], v[1], v[2]};
}

nlohmann::json jvec(const Vec3& v) { return {v.x, v.y, v.z}; }

void need_grid(const std::vector<int>& g, const std::string& where) {
    if (g.size() != 2 || g[0] < 1 || g[1] < 1)
        throw InputError(where, "layout has no points: need two positive counts nx,ny");
    if (double(g[0]) * g[1] > 1e6) throw InputError(where, "more than a million points");
}

void need_size(const std::vector<double>& a, const std::string& where) {
    if (a.size() != 2 || !(a[0] > 0) || !(a[1] > 0)) throw InputError(where, "need two positive sizes w,h (metres)");
}

std::vector<std::string> outputs(const std::string& out, std::initializer_list<const char*> suffixes) {
    std::vector<std::string> v;
    for (auto s : suffixes) {
        v.push_back(out + s);
        check_output_path(v.back());
    }
    return v;
}

}  // namespace

Layout build_layout(const LayoutSpec& s) {
    Layout l;
    if (s.type == "capture") {
        if (s.capture.empty()) throw InputError("--capture", "layout 'capture' needs a capture file");
        l = layout_of_capture(read_capture(s.capture));
    } else {
        need_size(s.aperture, "--aperture");
        need_grid(s.grid, "--grid");
        if (s.type == "confocal") {
            l = confocal_layout(s.aperture[0], s.aperture[1], s.grid[0], s.grid[1]);
        } else if (s.type == "laser") {
            if (s.lasers.empty() || s.lasers.size() % 2)
                throw InputError("--laser", "layout has no laser points: give x,y pairs");
            std::vector<Vec3> pts;
            for (std::size_t i = 0; i + 1 < s.lasers.size(); i += 2)
                pts.emplace_back(s.lasers[i], s.lasers[i + 1], 0.0);
            l = laser_points_layout(pts, s.aperture[0], s.aperture[1], s.grid[0], s.grid[1]);
        } else if (s.type == "exhaustive") {
            need_grid(s.laser_grid, "--laser-grid");
            std::vector<double> la = s.laser_aperture.empty() ? s.aperture : s.laser_aperture;
            need_size(la, "--laser-aperture");
            l = exhaustive_layout(la[0], la[1], s.laser_grid[0], s.laser_grid[1], s.aperture[0], s.aperture[1],
                                  s.grid[0], s.grid[1]);
        } else {
            throw InputError("--layout", "unknown layout '" + s.type + "' (confocal, laser, exhaustive, capture)");
        }
    }
    validate_layout(l, "--layout");
    return l;
}

nlohmann::json layout_json(const LayoutSpec& s, const Layout& l) {
    nlohmann::json j = {{"type", s.type},
                        {"lasers", l.lasers.size()},
                        {"sensors", l.sensors.size()},
                        {"pairs", l.pairs()},
                        {"confocal", l.confocal()}};
    if (s.type == "capture")
        j["capture"] = s.capture;
    else
        j["aperture_m"] = s.aperture, j["grid"] = s.grid;
    if (s.type == "laser") j["lasers_xy"] = s.lasers;
    if (s.type == "exhaustive") j["laser_grid"] = s.laser_grid;
    return j;
}

nlohmann::json run_cone_report(const ConeReportOptions& o) {
    Layout l = build_layout(o.layout);
    Vec3 p = vec3(o.point, "--point");
    validate_point(p, "--point");
    if (o.azimuths < 1 || o.azimuths > 3600) throw InputError("--azimuths", "need 1..3600 azimuths");
    auto files = outputs(o.out, {".json", "_half_angles.png"});
    ConeAnalysis c = analytic_cone(p, l, std::size_t(o.azimuths));
    nlohmann::json j;
    j["figure"] = "local Fourier cone (the thesis, Sec. 5.4, Fig. 5.3, 5.5)";
    j["layout"] = layout_json(o.layout, l);
    j["point_m"] = jvec(p);
    j["analytic"] = {{"axis", jvec(c.axis)},         {"azimuth_frame", {{"e1", jvec(c.e1)}, {"e2", jvec(c.e2)}}},
                     {"tilt_deg", c.tilt_deg},       {"b_magnitude_range", {c.m_min, c.m_max}},
                     {"azimuth_deg", c.azimuth_deg}, {"half_angle_deg", c.half_angle_deg}};
    nlohmann::json hull = nlohmann::json::array();
    for (auto& h : c.hull) hull.push_back({h[0], h[1]});
    j["analytic"]["gnomonic_hull_tan"] = hull;
    std::vector<PlotSeries> plot = {{c.azimuth_deg, c.half_angle_deg, 0, 0, 0}};
    double ymax = *std::max_element(c.half_angle_deg.begin(), c.half_angle_deg.end());
    if (o.numerical) {
        auto more = outputs(o.out, {"_mtf_xz.png", "_mtf_yz.png", "_cone_xz.png", "_mtf3d.h5", "_cone3d.h5"});
        files.insert(files.end(), more.begin(), more.end());
        Mtf3 m = numerical_mtf(p, l, o.mtf);
        double nu_lo = o.mtf.nu_c * (1 - 0.5 * o.mtf.rel_bandwidth),
               nu_hi = o.mtf.nu_c * (1 + 0.5 * o.mtf.rel_bandwidth);
        double f_lo = nu_lo * c.m_min, f_hi = nu_hi * c.m_max;
        auto meas = measured_half_angles(m, c, c.azimuth_deg, f_lo, f_hi);
        double bound = mtf_angular_resolution_deg(m, f_lo);
        j["numerical"] = {{"model", to_string(o.mtf.model)},
                          {"falloff", o.mtf.falloff},
                          {"window_m", o.mtf.window},
                          {"voxels_per_side", m.n},
                          {"fft_bin_cycles_per_m", m.df},
                          {"nu_c_cycles_per_m", o.mtf.nu_c},
                          {"relative_bandwidth", o.mtf.rel_bandwidth},
                          {"radial_band_cycles_per_m", {f_lo, f_hi}},
                          {"half_angle_deg", meas},
                          {"angular_bin_deg", bound},
                          {"threshold", 0.5}};
        plot.push_back({c.azimuth_deg, meas, 0.85f, 0.1f, 0.1f});
        ymax = std::max(ymax, *std::max_element(meas.begin(), meas.end()));
        write_map_png(files[2], m.slice_xz(), m.n, m.n, 3);
        write_map_png(files[3], m.slice_yz(), m.n, m.n, 3);
        // The analytic cone on the same frequency grid: 1 where +-f is sampled by the band.
        Volume mv, cv;
        for (std::size_t i = 0; i < m.n; ++i) {
            double f = (double(i) - 0.5 * m.n) * m.df;
            mv.x.push_back(f);
            mv.y.push_back(f);
            mv.z.push_back(f);
        }
        cv.x = mv.x;
        cv.y = mv.y;
        cv.z = mv.z;
        mv.data = m.mag;
        cv.allocate();
        for (std::size_t ix = 0; ix < m.n; ++ix)
            for (std::size_t iy = 0; iy < m.n; ++iy)
                for (std::size_t iz = 0; iz < m.n; ++iz)
                    cv.at(ix, iy, iz) = c.samples_frequency({mv.x[ix], mv.y[iy], mv.z[iz]}, nu_lo, nu_hi) ? 1.0f : 0.0f;
        std::vector<float> cs(m.n * m.n);
        for (std::size_t r = 0; r < m.n; ++r)
            for (std::size_t col = 0; col < m.n; ++col) cs[r * m.n + col] = cv.at(col, m.n / 2, m.n - 1 - r);
        write_map_png(files[4], cs, m.n, m.n);
        nlohmann::json info = {{"content", "numerical local MTF |F|, axes in cycles per metre"},
                               {"point_m", jvec(p)},
                               {"model", to_string(o.mtf.model)}};
        mv.info = info;
        cv.info = {{"content", "analytic cone mask (1 sampled), axes in cycles per metre"}, {"point_m", jvec(p)}};
        write_volume(files[5], mv);
        write_volume(files[6], cv);
    }
    write_plot_png(files[1], plot, 0, 360, 0, std::ceil(ymax / 10 + 0.5) * 10);
    j["files"] = files;
    write_json_figure(files[0], j);
    return j;
}

namespace {
const char* const kEnergyNormalisation =
    "Parseval: energy = sum over the band of |DFT|^2 / N (N voxels in the box), total_energy the same over every "
    "frequency (= the Hann-tapered box's sum of squares), both in (voxel value)^2 summed over voxels, so energy / "
    "total_energy is the fraction in the band; untapered_energy: the box's sum of squares without the taper";
// The feature's k_y = 0 spectrum slice and the cone's mask there at each of o.spectra_psi.
nlohmann::json spectra_json(const VisibilityReportOptions& o, const Layout& l) {
    nlohmann::json spectra = nlohmann::json::array();
    for (double a : o.spectra_psi) {
        if (!std::isfinite(a)) throw InputError("--spectra", "angles must be finite");
        Feature f = o.feature;
        f.n = rotate_normal(o.feature.n, a);
        SpectrumSlice sl;
        SpectralVisibility sv = spectral_visibility(f, l, o.spectral, &sl);
        std::vector<double> k(sl.n);
        for (std::size_t i = 0; i < sl.n; ++i) k[i] = (double(i) - double(sl.n / 2)) * sl.df;
        nlohmann::json power = nlohmann::json::array(), mask = nlohmann::json::array();
        for (std::size_t iz = 0; iz < sl.n; ++iz) {
            power.push_back(std::vector<float>(sl.power.begin() + iz * sl.n, sl.power.begin() + (iz + 1) * sl.n));
            mask.push_back(std::vector<int>(sl.cone.begin() + iz * sl.n, sl.cone.begin() + (iz + 1) * sl.n));
        }
        spectra.push_back({{"psi_deg", a},
                           {"k_cycles_per_m", k},
                           {"power", power},
                           {"in_cone", mask},
                           {"band_cycles_per_m", {sv.band_f_lo, sv.band_f_hi}},
                           {"fraction", sv.fraction}});
    }
    return nlohmann::json{{"plane",
                           "k_y = 0 (the rotation's plane): power[iz][ix] = |F(k_x, 0, k_z)|^2 of the "
                           "rasterised, tapered feature, k = (i - n/2) df; in_cone: the analytic cone's mask"},
                          {"slices", spectra}};
}

}  // namespace

nlohmann::json run_visibility_report(const VisibilityReportOptions& o) {
    Layout l = build_layout(o.layout);
    validate_point(o.feature.p, "--point");
    std::vector<double> psi = o.psi;
    if (psi.empty())
        for (int a = 0; a <= 60; a += 5) psi.push_back(a);
    auto files = outputs(o.out, {".json", "_curve.png"});
    AngleCurve pred = predicted_patch_curve(o.feature, l, o.spectral, psi);
    nlohmann::json j;
    j["figure"] = "feature visibility under rotation (the thesis, Sec. 5.5, Fig. 5.4, 5.7, 5.8)";
    j["layout"] = layout_json(o.layout, l);
    j["feature"] = {{"kind", to_string(o.feature.kind)},
                    {"point_m", jvec(o.feature.p)},
                    {"normal", jvec(o.feature.n)},
                    {"size_m", o.feature.size},
                    {"corner_angle_deg", o.feature.angle_deg},
                    {"gap_m", o.feature.gap},
                    {"radius_m", o.feature.radius}};
    std::vector<bool> normal_ok;
    std::vector<double> margin;
    ConeAnalysis cone = analytic_cone(o.feature.p, l, 72);
    for (double a : psi) {
        Vec3 n = rotate_normal(o.feature.n, a);
        normal_ok.push_back(cone.contains_direction(n));
        margin.push_back(cone.direction_margin_deg(n));
    }
    j["psi_deg"] = psi;
    j["predicted"] = {{"quantity", "fraction of the feature's in-band spectral energy inside the analytic cone"},
                      {"band_path_cycles_per_m", {o.spectral.nu_lo, o.spectral.nu_hi}},
                      {"window_m", o.spectral.window},
                      {"fraction", pred.value},
                      {"relative", pred.relative},
                      {"psi_half_deg", json_number(pred.psi_half_deg)},
                      {"normal_visible", normal_ok},
                      {"normal_margin_deg", margin}};
    j["cone_half_angle_x_deg"] = cone.half_angle_at(0);
    if (!o.spectra_psi.empty()) j["spectra"] = spectra_json(o, l);
    std::vector<PlotSeries> plot = {{psi, pred.relative, 0, 0, 0}};
    if (!o.method.empty()) {
        if (o.feature.kind != FeatureKind::Patch)
            throw InputError("--method", "the reconstruction experiment rotates a patch (--feature patch)");
        ReconVisibilityOptions r = o.recon;
        r.method = o.method;
        if (o.layout.type == "laser") {
            if (o.layout.lasers.size() != 2)
                throw InputError("--laser", "the reconstruction experiment takes one laser");
            r.confocal = false;
            r.laser = Vec3(o.layout.lasers[0], o.layout.lasers[1], 0);
        } else if (o.layout.type != "confocal") {
            throw InputError("--layout", "the reconstruction experiment runs confocal or single-laser layouts");
        }
        r.aperture = o.layout.aperture[0];
        r.wall_n = std::size_t(o.layout.grid[0]);
        AngleCurve rc = recon_patch_curve(o.feature, r, psi);
        j["reconstructed"] = {
            {"method", r.method},
            {"source", "synthetic point cloud on the patch (recon/synthetic.h), 1/r^2, no object cosines"},
            {"quantity", "energy of the reconstruction's box around p in the spatial band"},
            {"band_cycles_per_m", {r.f_lo, r.f_hi}},
            {"voxel_m", r.voxel},
            {"energy", rc.value},
            {"relative", rc.relative},
            {"total_energy", rc.total},
            {"untapered_energy", rc.untapered},
            {"energy_normalisation", kEnergyNormalisation},
            {"psi_half_deg", json_number(rc.psi_half_deg)}};
        plot.push_back({psi, rc.relative, 0.85f, 0.1f, 0.1f});
    }
    if (!o.volumes.empty()) {
        if (o.volumes.size() != psi.size()) throw InputError("--volumes", "need one volume per rotation angle (--psi)");
        std::vector<Volume> vols;
        for (auto& f : o.volumes) vols.push_back(read_volume(f));
        double box = o.recon.box > 0 ? o.recon.box : 0.75 * o.feature.size;
        AngleCurve vc = volume_patch_curve(vols, psi, o.feature.p, box, o.recon.f_lo, o.recon.f_hi);
        j["volumes"] = {{"files", o.volumes},
                        {"quantity", "energy of the reconstruction's box around p in the spatial band"},
                        {"band_cycles_per_m", {o.recon.f_lo, o.recon.f_hi}},
                        {"box_half_m", box},
                        {"energy", vc.value},
                        {"relative", vc.relative},
                        {"total_energy", vc.total},
                        {"untapered_energy", vc.untapered},
                        {"energy_normalisation", kEnergyNormalisation},
                        {"psi_half_deg", json_number(vc.psi_half_deg)}};
        plot.push_back({psi, vc.relative, 0.1f, 0.3f, 0.85f});
    }
    double ymax = 1.0;
    for (auto& s : plot)
        for (double v : s.y) ymax = std::max(ymax, v);
    write_plot_png(files[1], plot, psi.front(), std::max(psi.back(), psi.front() + 1), 0, ymax * 1.05);
    j["files"] = files;
    write_json_figure(files[0], j);
    return j;
}

}  // namespace nlos::analysis

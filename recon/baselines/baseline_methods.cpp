// The baseline methods' entries (bp, fbp, lct, fk, pf-lct): each resolves its grid, checks the
// scan type and the memory it will need before any heavy work, runs, resamples its native grid
// onto the requested one and records every parameter and its run time in Volume.info.
#include <cmath>
#include <cstdio>
#include <memory>

#include "core/error.h"
#include "core/fft.h"
#include "core/memory.h"
#include "core/progress.h"
#include "core/threads.h"
#include "recon/background.h"
#include "recon/baselines/bp.h"
#include "recon/baselines/confocal_cube.h"
#include "recon/baselines/fbp.h"
#include "recon/baselines/fk.h"
#include "recon/baselines/lct.h"
#include "recon/baselines/midpoint.h"
#include "recon/baselines/pf_lct.h"
#include "recon/baselines/resample.h"
#include "recon/method.h"
#include "recon/method_memory.h"
#include "recon/rsd/phasor_bp.h"
#include "recon/scan_pairs.h"

namespace nlos::recon {

namespace {

void require_time_domain(const Capture& c, const std::string& method) {
    if (is_fourier(c.h_format))
        throw InputError("--method " + method, method + " needs time-domain data; this capture is Fourier-domain (" +
                                                   to_string(c.h_format) + ")");
}

nlohmann::json spec_json(const VolumeSpec& s) {
    auto val = [](double x) -> nlohmann::json { return std::isnan(x) ? nlohmann::json("auto") : nlohmann::json(x); };
    auto cnt = [](std::size_t n) -> nlohmann::json { return n ? nlohmann::json(n) : nlohmann::json("auto"); };
    return {{"x", {val(s.x_min), val(s.x_max)}}, {"y", {val(s.y_min), val(s.y_max)}},
            {"z", {val(s.z_min), val(s.z_max)}}, {"voxel", val(s.voxel)},
            {"voxel_z", val(s.voxel_z)},         {"counts", {cnt(s.nx), cnt(s.ny), cnt(s.nz)}}};
}

// run_time_s is recorded for every method by the method table (recon/registry.cpp).
void record_common(Volume& v, const Capture& c, const Params& p) {
    v.info["volume_spec"] = spec_json(p.volume);
    v.info["scan_type"] = scan_type_name(c);
    v.info["threads"] = p.threads;
    v.info["volume_shape"] = {v.nx(), v.ny(), v.nz()};
    v.info["peak_memory_bytes"] = peak_memory_bytes();
}

void record_native(Volume& v, const NativeVolume& nv) {
    v.info["native_grid"] = {{"x0", nv.x0},
                             {"y0", nv.y0},
                             {"z0", nv.z0},
                             {"dx", nv.dx},
                             {"dy", nv.dy},
                             {"dz", nv.dz},
                             {"shape", {nv.nx, nv.ny, nv.nz}}};
}

// The confocal cube for lct / fk / pf-lct: the capture itself, or its midpoint approximation.
// Checks the scan type (InputError naming the method, the scan type and --midpoint) and memory
// (`extra(nx, ny, n)`: the method's own bytes) before building anything heavy.
template <class Extra>
ConfocalCube prepare_cube(const Capture& c, const Params& p, const Grid3& g, Extra extra, Volume& v) {
    const std::string& m = p.method;
    require_time_domain(c, m);
    const bool confocal = c.is_confocal();
    if (!confocal && !p.midpoint)
        throw InputError("--method " + m, m + " needs confocal data; this capture is " + scan_type_name(c) + " (" +
                                              to_string(c.h_format) +
                                              "); pass --midpoint to approximate confocal data at the "
                                              "laser-sensor midpoints, or use fbp or rsd, which reconstruct "
                                              "any scan geometry");
    if (confocal) {
        const std::string off = off_lattice_reason(c);
        if (!off.empty())
            throw InputError("--method " + m, m +
                                                  " needs confocal data on a regular planar X_Y_3 grid; this capture "
                                                  "is confocal, but " +
                                                  off +
                                                  ". fbp (direct integration) and rsd (phasor-field backprojection) "
                                                  "reconstruct any geometry");
    }
    const double max_path = max_confocal_path(c, g);
    std::size_t nx, ny, n;
    double cube_bytes;
    if (confocal) {
        nx = c.sensor_grid.nx();
        ny = c.sensor_grid.ny();
        n = confocal_cube_bins(c, max_path);
        cube_bytes = confocal_cube_bytes(c, max_path);
    } else {
        midpoint_dims(c, nx, ny);
        cube_bytes = midpoint_cube_bytes(c, max_path);
        n = static_cast<std::size_t>(cube_bytes / (4.0 * std::max<std::size_t>(1, nx * ny)));
    }
    double out_bytes = 4.0 * g.x.size() * g.y.size() * g.z.size();
    check_method_memory(
        cube_bytes + extra(nx, ny, n) + out_bytes, p,
        m + " on a " + std::to_string(nx) + " x " + std::to_string(ny) + " x " + std::to_string(n) + " confocal cube");
    v.info["midpoint"] = !confocal;
    if (!confocal)
        v.info["midpoint_approximation"] =
            "x_m = (x_l + x_s) / 2 on a regular grid (bilinear splat, averaged), t_c = sqrt(t^2 - |x_l - x_s|^2) "
            "(normal moveout)";
    v.info["max_path"] = max_path;
    const Background bg = estimate_background(c, p.background);
    v.info["background"] = bg.info();
    ConfocalCube cube = confocal ? confocal_cube(c, "--method " + m, max_path, &bg.floor, bg.floor_from)
                                 : midpoint_cube(c, "--method " + m, max_path, true, &bg.floor, bg.floor_from);
    cube.falloff_cap = bg.signal_end;
    if (p.compensate_falloff && std::isfinite(bg.signal_end)) v.info["falloff_cap_path"] = bg.signal_end;
    if (p.compensate_falloff && !bg.gain.empty()) {
        cube.gain = bg.gain;
        v.info["falloff_gain"] = "S / (S + N) of the data per path (background.falloff_gain)";
    }
    return cube;
}

// lct_reconstruct's and lct_backproject's own bytes for an nx x ny x n cube (phasor: pf-lct's).
auto lct_bytes(bool phasor) {
    return [phasor](std::size_t nx, std::size_t ny, std::size_t n) {
        return lct_memory_bytes(padded_shape(nx, ny, n, 1, 1, 1), phasor);
    };
}

// The light-cone methods' common part: the confocal cube (prepare_cube, `extra` the method's own
// bytes), `reconstruct(cube, info)` on it, its native grid resampled onto `g` and recorded in `v`.
template <class Extra, class Reconstruct>
void cube_to_grid(const Capture& c, const Params& p, const Grid3& g, Extra extra, Reconstruct reconstruct, Volume& v) {
    ConfocalCube cube = prepare_cube(c, p, g, extra, v);
    NativeVolume nv = reconstruct(cube, v.info);
    cube = ConfocalCube();
    resample_to_grid(nv, g, v);
    record_native(v, nv);
}

// lct, fk, pf-lct: the volume of `g` from cube_to_grid, with the common fields recorded.
template <class Extra, class Reconstruct>
Volume reconstruct_cube(const Capture& c, const Params& p, const Grid3& g, Extra extra, Reconstruct reconstruct) {
    Volume v = make_volume(g, p);
    cube_to_grid(c, p, g, extra, reconstruct, v);
    record_common(v, c, p);
    return v;
}

Volume run_lct(const Capture& c, const Params& p) {
    const ThreadLimit limit(p.threads);
    if (!(p.snr > 0 && std::isfinite(p.snr)) && !std::isnan(p.snr)) {  // NaN: auto
        char got[32];
        std::snprintf(got, sizeof got, "%g", p.snr);
        throw InputError("--snr", std::string("must be a positive number or auto, got '") + got + "'");
    }
    Grid3 g = resolve_volume(c, p.volume);
    LctOptions o;
    o.snr = p.snr;
    o.compensate_falloff = p.compensate_falloff;
    return reconstruct_cube(c, p, g, lct_bytes(false), [&](const ConfocalCube& cube, nlohmann::json& info) {
        return lct_reconstruct(cube, o, info);
    });
}

Volume run_fk(const Capture& c, const Params& p) {
    const ThreadLimit limit(p.threads);
    Grid3 g = resolve_volume(c, p.volume);
    auto fk_bytes = [](std::size_t nx, std::size_t ny, std::size_t n) {
        return fk_memory_bytes(padded_shape(nx, ny, n, 1, 1, 1));
    };
    return reconstruct_cube(c, p, g, fk_bytes, [&](const ConfocalCube& cube, nlohmann::json& info) {
        return fk_reconstruct(cube, p.compensate_falloff, info);
    });
}

Volume run_pf_lct(const Capture& c, const Params& p) {
    const ThreadLimit limit(p.threads);
    Grid3 g = resolve_volume(c, p.volume);
    require_time_domain(c, p.method);
    PfLctOptions o;
    o.cycles = p.cycles;
    o.compensate_falloff = p.compensate_falloff;
    // Checked before the cube is built: the wall spacing of the (midpoint) grid sets the wavelength.
    double spacing = wall_spacing(c) * (!c.is_confocal() && c.laser_grid.size() == 1 ? 0.5 : 1.0);
    o.wavelength = pf_wavelength(p.wavelength, spacing, c.delta_t, p.allow_aliasing);
    return reconstruct_cube(c, p, g, lct_bytes(true), [&](const ConfocalCube& cube, nlohmann::json& info) {
        return pf_lct_reconstruct(cube, o, info);
    });
}

// bp / fbp: confocal data (and --midpoint) through the light cone (lct_backproject), exact up to
// its resampling; any other scan, or --direct, by direct ellipsoidal integration.
Volume run_bp_common(const Capture& c, const Params& p, bool filtered) {
    const ThreadLimit limit(p.threads);
    require_time_domain(c, p.method);
    if (filtered && p.filter != "laplacian" && p.filter != "log" && p.filter != "auto")
        throw InputError("--filter", "unknown filter '" + p.filter + "' (known: auto, laplacian, log)");
    Grid3 g = resolve_volume(c, p.volume);
    Volume v = make_volume(g, p);
    // The light cone needs confocal data on a regular planar grid (or the midpoint approximation);
    // anything else is integrated directly, whatever the geometry.
    const std::string off = c.is_confocal() ? off_lattice_reason(c) : std::string();
    const bool light_cone = !p.direct && ((c.is_confocal() && off.empty()) || p.midpoint);
    if (!light_cone)
        v.info["backprojection_reason"] = p.direct          ? "--direct"
                                          : c.is_confocal() ? "confocal, but " + off
                                                            : scan_type_name(c) + " scan (no --midpoint)";
    if (light_cone) {
        cube_to_grid(
            c, p, g, lct_bytes(false),
            [&](const ConfocalCube& cube, nlohmann::json& info) {
                return lct_backproject(cube, p.compensate_falloff, info);
            },
            v);
    } else {
        check_method_memory(bp_memory_bytes(c, g) * (filtered ? 1.5 : 1.0), p,
                            p.method + " of " + std::to_string(pair_count(c)) + " scan pairs");
        const Background bg = estimate_background(c, p.background);
        v.info["background"] = bg.info();
        backproject(c, g, p.compensate_falloff, p.quiet, v, v.info, &bg.floor, bg.signal_end,
                    p.compensate_falloff ? &bg : nullptr, bg.floor_from);
        if (p.compensate_falloff && std::isfinite(bg.signal_end)) v.info["falloff_cap_path"] = bg.signal_end;
        if (p.compensate_falloff && !bg.gain.empty())
            v.info["falloff_gain"] = "S / (S + N) of the data per path (background.falloff_gain)";
    }
    v.info["backprojection"] =
        light_cone ? "light cone (confocal cube, t -> t^2, one 3D convolution)" : "direct ellipsoidal integration";
    if (filtered) {
        const double voxel = g.x.size() > 1 ? g.x[1] - g.x[0] : g.z[1] - g.z[0];
        double sigma = std::isnan(p.log_sigma) ? kLogSigmaVoxels * voxel : p.log_sigma;
        std::string filter = p.filter;
        if (filter == "auto") {
            // The LoG where counting noise rivals the signal: a floor was found and the signal's counts
            // stand less than kLogBelowSnr times above its noise over the window; else the Laplacian
            // (on the real-like letter the LoG loses 0.1-0.2 of the Laplacian's shape IoU from 60 signal
            // photons a point up, and wins by up to 0.5 at 20: README, "Noise").
            const nlohmann::json bg = v.info.value("background", nlohmann::json::object());
            const bool floor = bg.value("mean_counts_per_bin", 0.0) > 0;
            const double snr = bg.value("signal_to_noise", 0.0);
            const bool noisy = floor && snr < kLogBelowSnr;
            filter = noisy ? "log" : "laplacian";
            char why[160];
            if (!floor)
                std::snprintf(why, sizeof why, "laplacian: no background floor");
            else
                std::snprintf(why, sizeof why, "%s: a floor, and the signal's counts %.3g times its noise (%s %g)",
                              noisy ? "log" : "laplacian", snr, noisy ? "below" : "at least", kLogBelowSnr);
            v.info["filter_auto"] = why;
        }
        fbp_filter(v, filter, sigma, v.info);
    }
    record_common(v, c, p);
    return v;
}

}  // namespace

std::vector<MethodInfo> baseline_methods() {
    return {
        {"bp",
         "backprojection: confocal data on a regular planar grid (and --midpoint) through the light cone, "
         "else (and --direct) direct ellipsoidal integration, any scan geometry, O(voxels x pairs)",
         [](const Capture& c, const Params& p) { return run_bp_common(c, p, false); }},
        {"fbp",
         "filtered backprojection: bp then a 3D Laplacian (--filter laplacian) or LoG (--filter log); "
         "auto: LoG where the counting noise rivals the signal",
         [](const Capture& c, const Params& p) { return run_bp_common(c, p, true); }},
        {"lct", "light-cone transform with Wiener filter (O'Toole et al. 2018), confocal or --midpoint", run_lct},
        {"fk", "f-k migration with Stolt interpolation (Lindell et al. 2019), confocal or --midpoint", run_fk},
        {"pf-lct", "phasor-field filter, then LCT's light-cone backprojection, magnitude; confocal or --midpoint",
         run_pf_lct},
    };
}

}  // namespace nlos::recon

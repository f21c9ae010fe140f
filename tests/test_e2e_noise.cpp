// Reconstructions that survive counting noise and ambient light: the stock letter "4" rendered
// noiselessly and through the sensor model (2000 signal photons per scan point, ambient 1 and dark
// 0.1 counts per bin, 60 ps jitter: the photon-budget chart's 100 ms), every method's front view
// scored against the ground-truth albedo map. With the default background model, falloff cap,
// fbp filter and lct's automatic Wiener term every method keeps at least half of its noiseless score (the criterion);
// with the earlier defaults (no background model: the t^4 compensation multiplies the floor's
// late bins; fbp's Laplacian; lct's snr 0.1) lct, fbp and pf-lct fall below it, which the test checks too.
// On a capture that fails like a real one (scenes/stock/letter4_reallike.json, render/sensor.h: zeroed
// leading bins, a floor varying across the wall and drifting, a slow tail) each method's default
// must keep 0.8 of the shape IoU of the best setting of a small grid of its parameters
// (benchmarks/reallike_chart.py, the chart of the same class).
#include <catch2/catch.hpp>

#include <cstdio>
#include <fstream>
#include <map>
#include <vector>

#include "analysis/metrics.h"
#include "recon/method.h"
#include "render/config.h"
#include "render/render.h"

using namespace nlos;

namespace {

Capture render_letter(bool noisy) {
    nlohmann::json j = {
        {"scene", "letter4.gltf"},
        {"relay_wall",
         {{"center", {0, 0, 0}}, {"normal", {0, 0, 1}}, {"up", {0, 1, 0}}, {"size", {1, 1}}, {"albedo", 0.8}}},
        {"scan", {{"type", "confocal"}, {"sensor_grid", {32, 32}}}},
        {"time", {{"bins", 512}, {"bin_width_ps", 32}, {"start_ps", 0}}},
        {"render", {{"samples_per_point", 2048}, {"max_bounces", 3}, {"seed", 1}}},
        {"sensor", {{"jitter_fwhm_ps", 60}}},
        {"output", "unused.h5"}};
    if (noisy)
        j["sensor"] = {{"jitter_fwhm_ps", 60},
                       {"photons_per_point", 2000.0},
                       {"ambient_per_bin", 1.0},
                       {"dark_counts_per_bin", 0.1}};
    render::RenderConfig cfg = render::parse_render_config(j, "test", NLOS_SOURCE_DIR "/scenes/stock");
    return render::render_capture(cfg, {}).capture;
}

double front_ssim(const Capture& c, const std::string& method, bool old_defaults) {
    recon::Params p;
    p.method = method;
    p.quiet = true;
    if (old_defaults) {
        p.background = "none";
        p.filter = "laplacian";
        p.snr = 0.1;  // lct's constant Wiener snr before the automatic rule
    }
    Volume v = recon::find_method(method).run(c, p);
    auto gt = analysis::parse_ground_truth(c.scene_info, "capture");
    return analysis::score_volume(v, gt).ssim;
}

}  // namespace

TEST_CASE("every method keeps half its noiseless front view under counting noise and ambient light", "[e2e][noise]") {
    const Capture clean = render_letter(false), noisy = render_letter(true);
    const std::vector<std::string> methods = {"rsd", "lct", "fk", "pf-lct", "bp", "fbp"};
    std::map<std::string, double> base;
    for (const auto& m : methods) base[m] = front_ssim(clean, m, false);
    bool old_failed_all = true;
    for (const auto& m : methods) {
        const double now = front_ssim(noisy, m, false), before = front_ssim(noisy, m, true);
        std::printf("%-7s SSIM noiseless %.3f, noisy %.3f (earlier defaults %.3f)\n", m.c_str(), base[m], now, before);
        INFO(m << ": noiseless " << base[m] << ", noisy " << now << ", earlier defaults " << before);
        CHECK(now >= 0.5 * base[m]);
        if (m == "lct" || m == "fbp" || m == "pf-lct") old_failed_all = old_failed_all && before < 0.5 * base[m];
    }
    CHECK(old_failed_all);
}

namespace {

// A small capture of the real-like class (scenes/stock/letter4_reallike.json at 32 x 32 and 256
// paths a point): 380 signal photons a point on a floor of 2 counts a bin varying 2x across the
// wall and drifting 2.5 %, a slow tail of 0.3 of the floor, the first 300 of 512 bins of 16 ps zeroed.
Capture render_reallike() {
    std::ifstream f(NLOS_SOURCE_DIR "/scenes/stock/letter4_reallike.json");
    nlohmann::json j = nlohmann::json::parse(f);
    j["scan"]["sensor_grid"] = {32, 32};
    j["render"]["samples_per_point"] = 256;
    render::RenderConfig cfg = render::parse_render_config(j, "letter4_reallike.json", NLOS_SOURCE_DIR "/scenes/stock");
    return render::render_capture(cfg, {}).capture;
}

std::string num(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", v);
    return b;
}

double front_iou(const Capture& c, const analysis::GroundTruthMaps& gt, const recon::Params& p0) {
    recon::Params p = p0;
    p.quiet = true;
    Volume v = recon::find_method(p.method).run(c, p);
    return analysis::score_volume(v, gt).iou;
}

}  // namespace

TEST_CASE("on a real-like capture every method's default keeps 0.8 of its best setting's shape IoU",
          "[e2e][noise][reallike]") {
    const Capture c = render_reallike();
    const auto gt = analysis::parse_ground_truth(c.scene_info, "capture");
    const double spacing = 1.0 / 32;
    // A small grid per method (benchmarks/reallike_chart.py runs the full one at 64 x 64).
    std::map<std::string, std::vector<std::pair<std::string, recon::Params>>> grid;
    auto add = [&](const std::string& m, const std::string& label, auto set) {
        recon::Params p;
        p.method = m;
        set(p);
        grid[m].emplace_back(label, p);
    };
    for (double snr : {0.01, 0.1, 1.0, 10.0})
        for (bool cf : {true, false})
            add("lct", "snr " + num(snr) + (cf ? "" : ", no falloff"), [&](recon::Params& p) {
                p.snr = snr;
                p.compensate_falloff = cf;
            });
    for (double f : {4.0, 8.0}) {
        add("rsd", "wavelength " + num(f) + "x", [&](recon::Params& p) { p.wavelength = f * spacing; });
        for (bool cf : {true, false})
            add("pf-lct", "wavelength " + num(f) + "x" + (cf ? "" : ", no falloff"), [&](recon::Params& p) {
                p.wavelength = f * spacing;
                p.compensate_falloff = cf;
            });
    }
    for (bool cf : {true, false}) {
        const std::string tag = cf ? "" : ", no falloff";
        add("fbp", "laplacian" + tag, [&](recon::Params& p) {
            p.filter = "laplacian";
            p.compensate_falloff = cf;
        });
        for (double s : {1.0, 2.0})
            add("fbp", "log sigma " + num(s) + " vox" + tag, [&](recon::Params& p) {
                p.filter = "log";
                p.log_sigma = s * spacing;
                p.compensate_falloff = cf;
            });
        add("fk", cf ? "falloff" : "no falloff", [&](recon::Params& p) { p.compensate_falloff = cf; });
        add("bp", cf ? "falloff" : "no falloff", [&](recon::Params& p) { p.compensate_falloff = cf; });
    }
    for (const std::string m : {"rsd", "lct", "fk", "pf-lct", "bp", "fbp"}) {
        recon::Params def;
        def.method = m;
        const double d = front_iou(c, gt, def);
        double best = -1;
        std::string best_label;
        for (const auto& [label, p] : grid[m]) {
            const double s = front_iou(c, gt, p);
            if (s > best) {
                best = s;
                best_label = label;
            }
        }
        std::printf("%-7s shape IoU default %.3f, best of the grid %.3f (%s): ratio %.2f\n", m.c_str(), d, best,
                    best_label.c_str(), best > 0 ? d / best : 0.0);
        INFO(m << ": default IoU " << d << ", best " << best << " (" << best_label << ")");
        CHECK(d >= 0.8 * best);
    }
}

// Reconstructions that survive counting noise and ambient light: the stock letter "4" rendered
// noiselessly and through the sensor model (2000 signal photons per scan point, ambient 1 and dark
// 0.1 counts per bin, 60 ps jitter: the photon-budget chart's 100 ms), every method's front view
// scored against the ground-truth albedo map. With the default background model, falloff cap,
// fbp filter and lct's automatic Wiener term every method keeps at least half of its noiseless score (the criterion);
// with the earlier defaults (no background model: the t^4 compensation multiplies the floor's
// late bins; fbp's Laplacian; lct's snr 0.1) lct, fbp and pf-lct fall below it, which the test checks too.
#include <catch2/catch.hpp>

#include <cstdio>
#include <map>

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

// The sensor model (jitter, Poisson counts with dark and ambient counts; the real capture's floor:
// per-point variation, drift, slow tail, hot points, and the leading bins a preparer zeroes) and
// the Fourier-domain histogram output (the thesis's Eq. 2.21), and the glossy BSDF's sampling
// against its evaluation.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <set>

#include "core/capture_io.h"
#include "core/error.h"
#include "core/units.h"
#include "render/bsdf.h"
#include "render/render.h"
#include "render/sampling.h"
#include "render/sensor.h"
#include "test_files.h"

using namespace nlos;
using namespace nlos::render;

TEST_CASE("timing jitter is a normalised Gaussian of the given FWHM", "[render][sensor]") {
    const std::size_t nt = 201;
    std::vector<float> H(nt, 0.f);
    H[100] = 1.f;
    SensorModel m;
    double dt = ps_to_m(4.0);
    m.jitter_fwhm = ps_to_m(60.0);
    apply_sensor_model(H, nt, 1, dt, m);
    double s0 = 0, s1 = 0, s2 = 0;
    for (std::size_t t = 0; t < nt; ++t) {
        s0 += H[t];
        s1 += H[t] * double(t);
    }
    double mean = s1 / s0;
    for (std::size_t t = 0; t < nt; ++t) s2 += H[t] * (t - mean) * (t - mean);
    double sigma = 60.0 / 4.0 / (2 * std::sqrt(2 * std::log(2.0)));
    CHECK(s0 == Approx(1.0).epsilon(1e-6));  // energy kept (float sum)
    CHECK(mean == Approx(100.0).epsilon(1e-6));
    // A Gaussian integrated over unit bins has variance sigma^2 + 1/12 (truncation at 5 sigma: < 1e-5).
    CHECK(s2 / s0 == Approx(sigma * sigma + 1.0 / 12).epsilon(2e-4));
}

TEST_CASE("photon counts are Poisson around the scaled expected H plus background", "[render][sensor]") {
    const std::size_t nt = 400, S = 50;
    std::vector<float> H0(nt * S);
    for (std::size_t t = 0; t < nt; ++t)
        for (std::size_t p = 0; p < S; ++p) H0[t * S + p] = 1e-3f * float(1 + (t % 7));
    double sumH = 0;
    for (float v : H0) sumH += v;
    SensorModel m;
    m.photons_per_point = 2000;
    m.dark_counts_per_bin = 0.5;
    m.ambient_per_bin = 1.5;
    m.seed = 4;
    auto H = H0;
    SensorResult r = apply_sensor_model(H, nt, S, 1.0, m);
    CHECK(r.counts_per_unit_H == Approx(2000.0 * S / sumH));
    // Mean and variance of (count - lambda) over all bins: 0 and mean lambda (Poisson), within
    // 5 standard errors (SE of the mean: sqrt(mean lambda / n); of the variance: ~ sqrt(2/n) var).
    double n = double(nt * S), d1 = 0, d2 = 0, lam_mean = 0;
    for (std::size_t i = 0; i < H.size(); ++i) {
        double lam = r.counts_per_unit_H * H0[i] + 2.0;
        CHECK(H[i] == std::floor(H[i]));
        d1 += H[i] - lam;
        d2 += (H[i] - lam) * (H[i] - lam);
        lam_mean += lam / n;
    }
    CHECK(std::abs(d1 / n) <= 5 * std::sqrt(lam_mean / n));
    CHECK(std::abs(d2 / n - lam_mean) <= 5 * std::sqrt(2.0 / n) * lam_mean + 1e-9);
    // Seeded and repeatable.
    auto H2 = H0;
    apply_sensor_model(H2, nt, S, 1.0, m);
    CHECK(H2 == H);
    m.seed = 5;
    auto H3 = H0;
    apply_sensor_model(H3, nt, S, 1.0, m);
    CHECK(H3 != H);
}

namespace {

// The law of render/sensor.h written out independently: the expected count of column p, bin k.
double expected_count(const SensorModel& m, double scale, double h, std::size_t p, std::size_t k, std::size_t nt,
                      double dt, bool hot) {
    const double b = m.dark_counts_per_bin + m.ambient_per_bin;
    const double u = m.point_u.empty() ? 0.5 : m.point_u[p];
    const double F = b * (1 + m.floor_variation * (u - 0.5));
    const double drift = 1 + m.floor_drift * std::sin(2 * kPi * (k + 0.5) / double(nt));
    const double tk = m.t_start + (k + 0.5) * dt;
    const double tail = m.tail_fraction > 0 && tk >= m.tail_start
                            ? m.tail_fraction * std::exp(-(tk - m.tail_start) / m.tail_decay)
                            : 0.0;
    return scale * h + F * (hot ? kHotFactor : 1.0) * drift + F * tail;
}

// Mean of the counts minus their expectation over a set of (p, k), in standard errors (the Poisson
// error of the mean: sqrt(sum lambda) / n).
struct Deviation {
    double sum = 0, lam = 0;
    std::size_t n = 0;
    void add(double count, double lambda) {
        sum += count - lambda;
        lam += lambda;
        ++n;
    }
    double z() const { return lam > 0 ? sum / std::sqrt(lam) : 0.0; }
};

}  // namespace

TEST_CASE("the per-point floor varies as b (1 + v (u - 1/2)) across the wall's x", "[render][sensor][floor]") {
    const std::size_t nt = 4000, S = 21;
    std::vector<float> H0(nt * S, 0.0f);
    for (std::size_t p = 0; p < S; ++p) H0[200 * S + p] = 1.0f;  // one signal bin per point
    SensorModel m;
    m.photons_per_point = 300;
    m.dark_counts_per_bin = 0.2;
    m.ambient_per_bin = 1.8;
    m.floor_variation = 0.667;
    m.seed = 3;
    for (std::size_t p = 0; p < S; ++p) m.point_u.push_back(double(p) / (S - 1));
    auto H = H0;
    SensorResult r = apply_sensor_model(H, nt, S, 1.0, m);
    CHECK(r.counts_per_unit_H == Approx(300.0));
    CHECK(r.hot_columns.empty());
    std::vector<double> mean(S, 0.0);
    for (std::size_t p = 0; p < S; ++p) {
        Deviation d;
        for (std::size_t k = 0; k < nt; ++k) {
            double lam = expected_count(m, r.counts_per_unit_H, H0[k * S + p], p, k, nt, 1.0, false);
            d.add(H[k * S + p], lam);
            if (k != 200) mean[p] += H[k * S + p] / double(nt - 1);
        }
        INFO("point " << p << ": " << d.z() << " standard errors");
        CHECK(std::abs(d.z()) <= 5);
    }
    // The two sides of the wall: floors (1 -+ v/2) b, 2x apart at v = 2/3 (each mean's error ~ 1 %).
    CHECK(mean[S - 1] / mean[0] == Approx((1 + 0.667 / 2) / (1 - 0.667 / 2)).epsilon(0.06));
    CHECK(mean[S / 2] == Approx(2.0).epsilon(0.05));
}

TEST_CASE("the floor drifts by d sin(2 pi (k + 1/2) / nt) over the window", "[render][sensor][floor]") {
    const std::size_t nt = 50, S = 4000;
    std::vector<float> H0(nt * S, 0.0f);
    SensorModel m;
    m.photons_per_point = 10;  // no signal: the scale is 0, the counts are the floor's
    m.ambient_per_bin = 4;
    m.floor_drift = 0.1;
    m.seed = 8;
    auto H = H0;
    apply_sensor_model(H, nt, S, 1.0, m);
    double a_num = 0, a_den = 0, lam_sum = 0;
    for (std::size_t k = 0; k < nt; ++k) {
        Deviation d;
        double mk = 0;
        for (std::size_t p = 0; p < S; ++p) {
            d.add(H[k * S + p], expected_count(m, 0, 0, p, k, nt, 1.0, false));
            mk += H[k * S + p] / double(S);
        }
        INFO("bin " << k << ": " << d.z() << " standard errors");
        CHECK(std::abs(d.z()) <= 5);
        double sk = std::sin(2 * kPi * (k + 0.5) / nt);
        a_num += (mk - 4.0) * sk;
        a_den += sk * sk;
        lam_sum += 4.0 * (1 + 0.1 * sk);
    }
    // The fitted amplitude is b d = 0.4, within 5 standard errors (sqrt(b / S / sum sin^2)).
    CHECK(std::abs(a_num / a_den - 0.4) <= 5 * std::sqrt(4.0 / S / a_den));
}

TEST_CASE("the slow tail adds a F_p exp(-(t - t0) / tau) from t0 on, proportional to each point's floor",
          "[render][sensor][floor]") {
    const std::size_t nt = 100, S = 2000;
    std::vector<float> H0(nt * S, 0.0f);
    SensorModel m;
    m.photons_per_point = 10;
    m.dark_counts_per_bin = 1;
    m.ambient_per_bin = 2;
    m.tail_fraction = 0.5;
    m.t_start = 10;     // bin k centred at 10.5 + k (metres of path)
    m.tail_start = 40;  // from bin 30 on
    m.tail_decay = 20;
    m.floor_variation = 1.0;
    m.seed = 9;
    for (std::size_t p = 0; p < S; ++p) m.point_u.push_back((p % 2) ? 1.0 : 0.0);  // floors 1.5 and 4.5
    auto H = H0;
    apply_sensor_model(H, nt, S, 1.0, m);
    for (std::size_t k = 0; k < nt; ++k)
        for (int side = 0; side < 2; ++side) {
            Deviation d;
            for (std::size_t p = side; p < S; p += 2)
                d.add(H[k * S + p], expected_count(m, 0, 0, p, k, nt, 1.0, false));
            INFO("bin " << k << ", side " << side << ": " << d.z() << " standard errors");
            CHECK(std::abs(d.z()) <= 5);
        }
    // Before t0 the floor alone; at t0 + 1/2 a bin it is (1 + a e^{-1/40}) times the floor on each side.
    for (int side = 0; side < 2; ++side) {
        const double F = 3.0 * (side ? 1.5 : 0.5);
        double before = 0, at = 0;
        for (std::size_t p = side; p < S; p += 2) {
            for (std::size_t k = 0; k < 29; ++k) before += H[k * S + p] / (29.0 * S / 2);
            at += H[30 * S + p] / (S / 2.0);
        }
        CHECK(std::abs(before - F) <= 5 * std::sqrt(F / (29.0 * S / 2)));
        const double want = F * (1 + 0.5 * std::exp(-0.5 / 20));
        CHECK(std::abs(at - want) <= 5 * std::sqrt(want / (S / 2.0)));
    }
}

TEST_CASE("hot points: a seeded set of columns with kHotFactor times their floor", "[render][sensor][floor]") {
    const std::size_t nt = 200, S = 500;
    std::vector<float> H0(nt * S, 0.0f);
    for (std::size_t k = 0; k < nt; ++k)
        for (std::size_t p = 0; p < S; ++p) H0[k * S + p] = 1e-3f * float(1 + (k + p) % 5);
    SensorModel m;
    m.photons_per_point = 50;
    m.dark_counts_per_bin = 1;
    m.hot_points = 7;
    m.seed = 4;
    auto H = H0;
    SensorResult r = apply_sensor_model(H, nt, S, 1.0, m);
    REQUIRE(r.hot_columns.size() == 7);
    CHECK(std::is_sorted(r.hot_columns.begin(), r.hot_columns.end()));
    CHECK(std::set<std::size_t>(r.hot_columns.begin(), r.hot_columns.end()).size() == 7);
    CHECK(r.hot_columns == hot_point_columns(4, 7, S));
    const std::set<std::size_t> hot(r.hot_columns.begin(), r.hot_columns.end());
    for (std::size_t p = 0; p < S; ++p) {
        Deviation d;
        for (std::size_t k = 0; k < nt; ++k)
            d.add(H[k * S + p], expected_count(m, r.counts_per_unit_H, H0[k * S + p], p, k, nt, 1.0, hot.count(p) > 0));
        INFO("column " << p << (hot.count(p) ? " (hot)" : "") << ": " << d.z() << " standard errors");
        CHECK(std::abs(d.z()) <= 5);
    }
    // Another seed, another set; the draw is uniform over the columns (each column's frequency over
    // 4000 seeds within 5 binomial standard errors of count / S).
    CHECK(hot_point_columns(5, 7, S) != r.hot_columns);
    CHECK(hot_point_columns(1, 10, 10).size() == 10);
    CHECK_THROWS_AS(hot_point_columns(1, 11, 10), Error);
    std::vector<double> freq(10, 0.0);
    const int seeds = 4000;
    for (int sd = 0; sd < seeds; ++sd)
        for (std::size_t c : hot_point_columns(std::uint64_t(sd), 3, 10)) freq[c] += 1.0 / seeds;
    for (double f : freq) CHECK(std::abs(f - 0.3) <= 5 * std::sqrt(0.3 * 0.7 / seeds));
}

TEST_CASE("zeroed leading bins are exactly zero and leave the other bins' counts as they were", "[render][sensor]") {
    const std::size_t nt = 120, S = 30;
    std::vector<float> H0(nt * S);
    for (std::size_t k = 0; k < nt; ++k)
        for (std::size_t p = 0; p < S; ++p) H0[k * S + p] = 1e-2f * float(1 + (k * 7 + p) % 11);
    SensorModel m;
    m.photons_per_point = 400;
    m.ambient_per_bin = 2;
    m.floor_drift = 0.02;
    m.tail_fraction = 0.3;
    m.tail_start = 20;
    m.tail_decay = 50;
    m.seed = 12;
    auto full = H0;
    SensorResult rf = apply_sensor_model(full, nt, S, 1.0, m);
    m.zero_leading_bins = 37;
    auto cut = H0;
    SensorResult rc = apply_sensor_model(cut, nt, S, 1.0, m);
    CHECK(rc.counts_per_unit_H == rf.counts_per_unit_H);  // the budget counts the signal before the cut
    std::size_t nonzero_before = 0;
    for (std::size_t k = 0; k < nt; ++k)
        for (std::size_t p = 0; p < S; ++p) {
            if (k < 37) {
                CHECK(cut[k * S + p] == 0.0f);
                nonzero_before += full[k * S + p] != 0.0f;
            } else {
                CHECK(cut[k * S + p] == full[k * S + p]);
            }
        }
    CHECK(nonzero_before > 0);
    // Without counts the cut applies to the expected H.
    SensorModel e;
    e.zero_leading_bins = 5;
    auto ex = H0;
    apply_sensor_model(ex, nt, S, 1.0, e);
    for (std::size_t i = 0; i < ex.size(); ++i) CHECK(ex[i] == (i < 5 * S ? 0.0f : H0[i]));
}

TEST_CASE("the real-capture sensor keys are parsed and checked", "[render][sensor][config]") {
    auto base = [] {
        return nlohmann::json::parse(R"({"scene": "q.gltf", "scan": {"type": "confocal", "sensor_grid": [4, 4]},
            "time": {"bins": 64, "bin_width_ps": 32},
            "sensor": {"photons_per_point": 100, "ambient_per_bin": 2, "dark_counts_per_bin": 0.1}})");
    };
    nlohmann::json j = base();
    j["sensor"]["zero_leading_bins"] = 10;
    j["sensor"]["floor_variation"] = 0.667;
    j["sensor"]["floor_drift"] = 0.025;
    j["sensor"]["slow_tail"] = {{"fraction", 0.3}, {"start_ps", 320}, {"decay_ps", 4000}};
    j["sensor"]["hot_points"] = 3;
    RenderConfig c = parse_render_config(j, "cap.json", "/base");
    CHECK(c.zero_leading_bins == 10);
    CHECK(c.floor_variation == 0.667);
    CHECK(c.floor_drift == 0.025);
    CHECK(c.tail_fraction == 0.3);
    CHECK(c.tail_start_ps == 320);
    CHECK(c.tail_decay_ps == 4000);
    CHECK(c.hot_points == 3);
    RenderConfig d = parse_render_config(base(), "cap.json", "/base");  // defaults: off
    CHECK(d.zero_leading_bins == 0);
    CHECK(d.floor_variation == 0);
    CHECK(d.floor_drift == 0);
    CHECK(d.tail_fraction == 0);
    CHECK(d.hot_points == 0);
    const nlohmann::json bad = nlohmann::json::parse(R"([
        [{"sensor": {"zero_leading_bins": 64}}, "cap.json: sensor.zero_leading_bins"],
        [{"sensor": {"zero_leading_bins": -1}}, "cap.json: sensor.zero_leading_bins"],
        [{"sensor": {"zero_leading_bins": 2.5}}, "cap.json: sensor.zero_leading_bins"],
        [{"sensor": {"floor_variation": 2}}, "cap.json: sensor.floor_variation"],
        [{"sensor": {"floor_variation": -0.1}}, "cap.json: sensor.floor_variation"],
        [{"sensor": {"floor_drift": 1}}, "cap.json: sensor.floor_drift"],
        [{"sensor": {"floor_drift": "some"}}, "cap.json: sensor.floor_drift"],
        [{"sensor": {"slow_tail": 0.3}}, "cap.json: sensor.slow_tail"],
        [{"sensor": {"slow_tail": {"fraction": 0.3, "start_ps": 0}}}, "cap.json: sensor.slow_tail.decay_ps"],
        [{"sensor": {"slow_tail": {"fraction": 0.3, "start_ps": 0, "decay_ps": 0}}}, "cap.json: sensor.slow_tail.decay_ps"],
        [{"sensor": {"slow_tail": {"fraction": -1, "start_ps": 0, "decay_ps": 5}}}, "cap.json: sensor.slow_tail.fraction"],
        [{"sensor": {"slow_tail": {"fraction": 0.3, "start_ps": 0, "decay_ps": 5, "decay": 1}}}, "cap.json: sensor.slow_tail.decay"],
        [{"sensor": {"hot_points": 17}}, "cap.json: sensor.hot_points"],
        [{"sensor": {"hot_points": -2}}, "cap.json: sensor.hot_points"],
        [{"sensor": {"hot_point": 2}}, "cap.json: sensor.hot_point"],
        [{"sensor": {"ambient_per_bin": 0, "dark_counts_per_bin": 0, "floor_drift": 0.1}}, "cap.json: sensor.floor_drift"],
        [{"sensor": {"ambient_per_bin": 0, "dark_counts_per_bin": 0, "hot_points": 1}}, "cap.json: sensor.hot_points"]
    ])");
    for (const auto& b : bad) {
        nlohmann::json k = base();
        k.merge_patch(b[0]);
        INFO(b[0].dump());
        std::string msg;
        try {
            parse_render_config(k, "cap.json", "/base");
        } catch (const InputError& e) { msg = e.what(); }
        CHECK(msg.find(b[1].get<std::string>()) != std::string::npos);
    }
    // The Fourier-domain output has no bins to zero.
    nlohmann::json f = nlohmann::json::parse(R"({"scene": "q.gltf", "time": {"bins": 64},
        "sensor": {"fourier_frequencies": [1, 2], "zero_leading_bins": 3}})");
    std::string msg;
    try {
        parse_render_config(f, "cap.json", "/base");
    } catch (const InputError& e) { msg = e.what(); }
    CHECK(msg.find("cap.json: sensor.zero_leading_bins") != std::string::npos);
}

TEST_CASE("the stock real-like config zeroes the bins up to shortly before the letter's return",
          "[render][sensor][stock]") {
    RenderConfig c = load_render_config(NLOS_SOURCE_DIR "/scenes/stock/letter4_reallike.json");
    CHECK(c.sensor_nx == 64);
    CHECK(c.sensor_ny == 64);
    CHECK(c.bins == 512);
    CHECK(c.bin_width == Approx(ps_to_m(16.0)));
    CHECK(c.photons_per_point == 380);
    CHECK(c.dark_counts_per_bin + c.ambient_per_bin == Approx(2.0));
    CHECK(c.floor_variation == 0.667);
    CHECK(c.floor_drift == 0.025);
    CHECK(c.tail_fraction == 0.3);
    CHECK(c.tail_decay_ps / 16.0 == Approx(250));  // decays over 250 bins
    // The letter's nearest point is 0.8 m from the wall: its first confocal return is at path 1.6 m.
    const double first_return_bin = 1.6 / c.bin_width;
    CHECK(c.zero_leading_bins < first_return_bin);
    CHECK(c.zero_leading_bins > first_return_bin - 50);
    CHECK(c.tail_start_ps == Approx(16.0 * c.zero_leading_bins));  // the tail starts at the first live bin
}

TEST_CASE("a rendered capture's floor follows the wall's x, its tail the time axis, its hot points scene_info",
          "[render][sensor][floor]") {
    std::vector<Triangle> tris = {
        make_triangle(Vec3(-0.05, -0.05, 0.3), Vec3(-0.05, 0.05, 0.3), Vec3(0.05, 0.05, 0.3), 0, false),
        make_triangle(Vec3(-0.05, -0.05, 0.3), Vec3(0.05, 0.05, 0.3), Vec3(0.05, -0.05, 0.3), 0, false)};
    Material mat;
    mat.albedo = 0.5;
    WallSpec wall;
    wall.size_u = wall.size_v = 1;
    Scene scene = Scene::from_triangles(tris, {mat}, {}, wall);
    RenderConfig cfg;
    cfg.json = nlohmann::json::object();
    cfg.sensor_nx = 8;
    cfg.sensor_ny = 32;
    cfg.samples_per_point = 16;
    cfg.bins = 300;
    cfg.bin_width = ps_to_m(32.0);
    cfg.start_given = true;
    cfg.t_start = ps_to_m(320.0);  // bin k centred at (330 + 32 k) ps
    cfg.gt_resolution = 4;
    cfg.photons_per_point = 100;
    cfg.ambient_per_bin = 4;
    cfg.floor_variation = 1.0;
    cfg.tail_fraction = 0.5;
    cfg.tail_start_ps = 320.0 + 32 * 200;  // from bin 200 on
    cfg.tail_decay_ps = 32 * 30;
    cfg.hot_points = 2;
    cfg.zero_leading_bins = 12;
    cfg.seed = 6;
    Capture c = render_scene(scene, cfg, {}).capture;
    REQUIRE(c.shape == std::vector<std::size_t>{300, 8, 32});
    const auto& sm = c.scene_info["sensor_model"];
    CHECK(sm["zero_leading_bins"] == 12);
    CHECK(sm["floor_variation"] == 1.0);
    CHECK(sm["slow_tail"]["fraction"] == 0.5);
    CHECK(sm["hot_point_columns"].size() == 2);
    CHECK(sm.contains("floor_law"));
    CHECK_FALSE(sm.contains("floor_drift"));
    std::set<std::size_t> hot;
    for (auto& h : sm["hot_point_columns"]) hot.insert(h.get<std::size_t>());
    const std::vector<std::size_t> drawn = hot_point_columns(6, 2, 256);
    CHECK(hot == std::set<std::size_t>(drawn.begin(), drawn.end()));
    const std::size_t S = 256;
    for (std::size_t k = 0; k < 12; ++k)
        for (std::size_t p = 0; p < S; ++p) CHECK(c.H[k * S + p] == 0.0f);
    // The patch's light ends by path 2 x 0.834 m (bin 164): bins 180.. hold the floor and the tail.
    // Column ix of the wall (u = ix / 7) against 4 (1 + (u - 1/2)) (1 + tail), over its 32 rows.
    for (std::size_t ix = 0; ix < 8; ++ix) {
        const double F = 4.0 * (1 + (ix / 7.0 - 0.5));
        double sum = 0, lam = 0;
        for (std::size_t iy = 0; iy < 32; ++iy) {
            const std::size_t p = ix * 32 + iy;
            if (hot.count(p)) continue;
            for (std::size_t k = 180; k < 300; ++k) {
                double tk = 320.0 + 32 * (k + 0.5), t0 = 320.0 + 32 * 200;
                sum += c.H[k * S + p];
                lam += F * (1 + (tk >= t0 ? 0.5 * std::exp(-(tk - t0) / (32 * 30)) : 0.0));
            }
        }
        INFO("wall column " << ix << ": " << (sum - lam) / std::sqrt(lam) << " standard errors");
        CHECK(std::abs(sum - lam) <= 5 * std::sqrt(lam));
    }
    for (std::size_t p : hot) {
        double sum = 0, lam = 0;
        const double F = 4.0 * (1 + ((p / 32) / 7.0 - 0.5));
        for (std::size_t k = 180; k < 200; ++k) {
            sum += c.H[k * S + p];
            lam += kHotFactor * F;
        }
        CHECK(std::abs(sum - lam) <= 5 * std::sqrt(lam));
    }
}

TEST_CASE("Fourier-domain output equals the transform of the same paths' arrival times", "[render][fourier]") {
    const test::ScratchDir dir("test_render_sensor");
    std::vector<Triangle> tris = {
        make_triangle(Vec3(-0.1, -0.1, 0.7), Vec3(-0.1, 0.1, 0.7), Vec3(0.1, 0.1, 0.7), 0, false),
        make_triangle(Vec3(-0.1, -0.1, 0.7), Vec3(0.1, 0.1, 0.7), Vec3(0.1, -0.1, 0.7), 0, false)};
    Material mat;
    mat.albedo = 0.5;
    Scene scene = Scene::from_triangles(tris, {mat}, {}, WallSpec{});
    RenderConfig cfg;
    cfg.estimator = Estimator::MonteCarlo;  // the time bins and the frequencies of the same paths
    cfg.json = nlohmann::json::object();
    cfg.sensor_nx = cfg.sensor_ny = 2;
    cfg.samples_per_point = 2000;
    cfg.bin_width = 1e-3;  // 1 mm bins
    cfg.gt_resolution = 4;
    Capture T = render_scene(scene, cfg, {}).capture;
    cfg.fourier_frequencies = {0.0, 2.0, 7.5};  // cycles per metre of path
    Capture F = render_scene(scene, cfg, {}).capture;
    REQUIRE(F.h_format == HFormat::F_Sx_Sy);
    REQUIRE(F.shape == std::vector<std::size_t>{3, 2, 2});
    for (std::size_t p = 0; p < 4; ++p) {
        double total = 0;
        for (std::size_t b = 0; b < T.nt(); ++b) total += T.H[b * 4 + p];
        for (std::size_t k = 0; k < 3; ++k) {
            double f = cfg.fourier_frequencies[k];
            std::complex<double> binned = 0;
            for (std::size_t b = 0; b < T.nt(); ++b) {
                double t = T.t_start + (b + 0.5) * T.delta_t;
                binned += double(T.H[b * 4 + p]) * std::exp(std::complex<double>(0, -2 * kPi * f * t));
            }
            // Same seed, same paths: each arrival's phase differs from its bin centre's by at most
            // pi f dt, so |F - binned| <= pi f dt * total (plus float rounding).
            double bound = kPi * f * T.delta_t * total + 1e-5 * total;
            CHECK(std::abs(std::complex<double>(F.Hf[k * 4 + p]) - binned) <= bound);
        }
        CHECK(F.Hf[p].real() == Approx(total).epsilon(1e-5));
    }
    write_capture(dir / "f.h5", F);
    Capture R = read_capture(dir / "f.h5");
    CHECK(R.h_format == HFormat::F_Sx_Sy);
    CHECK(R.frequencies == cfg.fourier_frequencies);
    CHECK(R.Hf == F.Hf);
}

TEST_CASE("BSDF sampling weights integrate to the BSDF's albedo", "[render][bsdf]") {
    // E[f cos / pdf] under bsdf_sample must equal the hemisphere integral of f cos, computed here
    // by a midpoint rule in (cos theta, phi). Tolerance: 5 Monte Carlo standard errors plus the
    // quadrature's error, estimated by halving its resolution.
    struct Case {
        double albedo, metallic, alpha, theta_deg;
    };
    for (Case c :
         {Case{0.7, 0.0, 1.0, 30}, Case{0.9, 1.0, 0.3, 10}, Case{0.5, 0.5, 0.5, 60}, Case{0.8, 1.0, 0.6, 75}}) {
        Material m;
        m.albedo = c.albedo;
        m.metallic = c.metallic;
        m.alpha = c.alpha;
        Vec3 n(0, 0, 1);
        double th = c.theta_deg * kPi / 180;
        Vec3 wi(std::sin(th), 0, std::cos(th));
        auto quad = [&](int M) {
            double s = 0, sp = 0;
            for (int i = 0; i < M; ++i)
                for (int j = 0; j < 2 * M; ++j) {
                    double ct = (i + 0.5) / M, st = std::sqrt(1 - ct * ct), ph = (j + 0.5) / (2 * M) * 2 * kPi;
                    Vec3 wo(st * std::cos(ph), st * std::sin(ph), ct);
                    double dw = (1.0 / M) * (2 * kPi / (2 * M));
                    s += bsdf_eval(m, n, wi, wo) * ct * dw;
                    sp += bsdf_pdf(m, n, wi, wo) * dw;
                    // Reciprocity.
                    if (i % 97 == 0 && j % 89 == 0)
                        CHECK(bsdf_eval(m, n, wi, wo) == Approx(bsdf_eval(m, n, wo, wi)).epsilon(1e-9));
                }
            return std::pair<double, double>(s, sp);
        };
        auto [q, qp] = quad(800);
        auto [q2, qp2] = quad(400);
        Pcg32 rng(11, 3);
        const int N = 400000;
        double s1 = 0, s2 = 0;
        for (int k = 0; k < N; ++k) {
            Vec3 wo;
            double w = bsdf_sample(m, n, wi, rng.uniform(), rng.uniform(), rng.uniform(), wo);
            s1 += w;
            s2 += w * w;
        }
        double mean = s1 / N, se = std::sqrt(std::max(0.0, s2 / N - mean * mean) / N);
        INFO("albedo " << c.albedo << " metallic " << c.metallic << " alpha " << c.alpha << ": sampled " << mean
                       << " +- " << se << ", quadrature " << q << " (" << q2 << ")");
        CHECK(std::abs(mean - q) <= 5 * se + 2 * std::abs(q - q2) + 1e-6);
        CHECK(q <= 1.0 + 1e-3);                            // energy conservation
        CHECK(qp <= 1.0 + 2 * std::abs(qp - qp2) + 1e-3);  // lobes reflected below the horizon are lost
        if (c.metallic == 0) CHECK(q == Approx(c.albedo).epsilon(1e-3));
    }
}

// The sensor model (jitter, Poisson counts with dark and ambient counts) and the Fourier-domain
// histogram output (the thesis's Eq. 2.21), and the glossy BSDF's sampling against its evaluation.
#include <catch2/catch.hpp>

#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>

#include "core/capture_io.h"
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

TEST_CASE("Fourier-domain output equals the transform of the same paths' arrival times", "[render][fourier]") {
    const test::ScratchDir dir("test_render_sensor");
    std::vector<Triangle> tris = {
        make_triangle(Vec3(-0.1, -0.1, 0.7), Vec3(-0.1, 0.1, 0.7), Vec3(0.1, 0.1, 0.7), 0, false),
        make_triangle(Vec3(-0.1, -0.1, 0.7), Vec3(0.1, 0.1, 0.7), Vec3(0.1, -0.1, 0.7), 0, false)};
    Material mat;
    mat.albedo = 0.5;
    Scene scene = Scene::from_triangles(tris, {mat}, {}, WallSpec{});
    RenderConfig cfg;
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

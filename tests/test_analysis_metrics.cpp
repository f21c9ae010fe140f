// Metrics against ground truth on inputs with known answers.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "analysis/metrics.h"
#include "core/error.h"

using namespace nlos;
using namespace nlos::analysis;

TEST_CASE("depth errors of known shifts", "[metrics]") {
    std::vector<float> gt = {1.0f, 1.2f, -1.0f, 0.8f, 1.0f, -1.0f};
    std::vector<float> est = gt;
    for (std::size_t i = 0; i < est.size(); ++i)
        if (gt[i] >= 0) est[i] += (i % 2 ? 0.03f : -0.04f);
    est[5] = 2.0f;  // no ground truth here: not scored
    DepthError e = depth_error(est, gt);
    // pixels 0, 4: -0.04; pixels 1, 3: +0.03 -> RMSE sqrt((2*0.0016 + 2*0.0009)/4), MAE 0.035.
    CHECK(e.count == 4);
    CHECK(e.rmse == Approx(std::sqrt(0.0025 / 2)).epsilon(1e-5));
    CHECK(e.mae == Approx(0.035).epsilon(1e-5));
    est[3] = -1.0f;  // the estimate's own mask: one pixel fewer
    DepthError e2 = depth_error(est, gt);
    CHECK(e2.count == 3);
    CHECK(e2.coverage == Approx(0.75));
    CHECK_THROWS_AS(depth_error({1.0f}, gt), InputError);
}

TEST_CASE("PSNR and SSIM of identical, offset and unrelated images", "[metrics]") {
    std::size_t nx = 32, ny = 24;
    std::vector<float> a(nx * ny), b;
    for (std::size_t i = 0; i < a.size(); ++i) a[i] = 0.5f + 0.4f * std::sin(0.3 * i) * std::cos(0.11 * i);
    CHECK(std::isinf(psnr(a, a)));
    CHECK(ssim(a, a, nx, ny) == Approx(1.0).epsilon(1e-12));
    // MSE 0.01 with peak 1: exactly 20 dB.
    std::vector<float> z(nx * ny, 0.0f), c(nx * ny, 0.1f);
    CHECK(psnr(z, c) == Approx(20.0).epsilon(1e-6));
    // Uniform images 0.5 and 0.6: the structure terms are (0 + C2) / (0 + C2) = 1, the luminance
    // term (2 * 0.3 + C1) / (0.25 + 0.36 + C1) with C1 = 1e-4.
    std::vector<float> u5(nx * ny, 0.5f), u6(nx * ny, 0.6f);
    CHECK(ssim(u5, u6, nx, ny) == Approx((0.6 + 1e-4) / (0.61 + 1e-4)).epsilon(1e-5));
    // An unrelated pattern scores well below 1.
    b = a;
    for (std::size_t i = 0; i < b.size(); ++i) b[i] = 0.5f + 0.4f * std::cos(0.7 * i + 1.0);
    CHECK(ssim(a, b, nx, ny) < 0.5);
    CHECK_THROWS_AS(ssim(a, b, nx, ny + 1), InputError);
}

TEST_CASE("resolved line width of a Gaussian-blurred bar chart", "[metrics]") {
    std::vector<double> widths = {0.08, 0.05, 0.02};
    auto groups = bar_chart_groups(widths, 3, 0.3, 0.06, 0, 0);
    std::vector<double> x, y;
    for (int i = 0; i < 400; ++i) x.push_back(-0.6 + 1.2 * i / 399);
    for (int i = 0; i < 60; ++i) y.push_back(-0.3 + 0.6 * i / 59);
    auto image = [&](double sigma) {
        std::vector<float> img(x.size() * y.size());
        for (std::size_t i = 0; i < x.size(); ++i)
            for (std::size_t j = 0; j < y.size(); ++j) {
                double v = 0;
                for (auto& g : groups)
                    for (int b = 0; b < g.bars; ++b) {
                        double xl = g.x_left + 2 * b * g.width, xr = xl + g.width;
                        if (std::abs(y[j] - g.y) > 0.5 * g.length) continue;
                        v += sigma > 0 ? 0.5 * (std::erf((x[i] - xl) / (sigma * std::sqrt(2.0))) -
                                                std::erf((x[i] - xr) / (sigma * std::sqrt(2.0))))
                                       : (x[i] >= xl && x[i] <= xr);
                    }
                img[i * y.size() + j] = float(v);
            }
        return img;
    };
    // Sharp bars: every group resolved (sampling 3 mm, smallest bar 20 mm).
    CHECK(resolved_line_width(image(0), x, y, groups) == Approx(0.02));
    // sigma = 2 cm: a square wave of half-period w keeps exp(-pi^2 sigma^2 / (2 w^2)) of its
    // fundamental: 0.45 at w = 5 cm (dip ~0.6, resolved), 0.007 at w = 2 cm (no dip).
    CHECK(resolved_line_width(image(0.02), x, y, groups) == Approx(0.05));
    CHECK(bar_dip(image(0.02), x, y, groups[2]) < 0.05);
    // sigma = 6 cm: nothing resolved.
    CHECK(resolved_line_width(image(0.06), x, y, groups) == -1);
}

TEST_CASE("score a volume against ground-truth maps", "[metrics]") {
    Volume v;
    v.x = linspace(-0.5, 0.5, 21);
    v.y = linspace(-0.5, 0.5, 21);
    v.z = linspace(0.5, 1.0, 26);  // 2 cm voxels
    v.allocate();
    // A plane at z = 0.8 (iz = 15) over x, y in [-0.25, 0.25].
    auto fill = [&](std::size_t iz) {
        std::fill(v.data.begin(), v.data.end(), 0.0f);
        for (std::size_t ix = 0; ix < v.nx(); ++ix)
            for (std::size_t iy = 0; iy < v.ny(); ++iy)
                if (std::abs(v.x[ix]) <= 0.25 + 1e-9 && std::abs(v.y[iy]) <= 0.25 + 1e-9) v.at(ix, iy, iz) = 1.0f;
    };
    nlohmann::json gt;
    gt["extent"] = {1.0, 1.0};
    nlohmann::json depth = nlohmann::json::array(), albedo = nlohmann::json::array();
    for (int i = 0; i < 20; ++i) {
        nlohmann::json dr = nlohmann::json::array(), ar = nlohmann::json::array();
        for (int j = 0; j < 20; ++j) {
            double px = (i + 0.5) / 20 - 0.5, py = (j + 0.5) / 20 - 0.5;
            bool hit = std::abs(px) < 0.25 && std::abs(py) < 0.25;
            dr.push_back(hit ? 0.8 : -1.0);
            ar.push_back(hit ? 0.7 : -1.0);
        }
        depth.push_back(dr);
        albedo.push_back(ar);
    }
    gt["depth"] = depth;
    gt["albedo"] = albedo;
    GroundTruthMaps maps = parse_ground_truth(nlohmann::json{{"ground_truth", gt}}, "test");
    fill(15);
    VolumeScore s = score_volume(v, maps);
    CHECK(s.depth.count == 100);
    CHECK(s.depth.rmse == Approx(0.0).margin(1e-6));
    fill(17);  // two voxels deeper: every scored pixel is off by 4 cm
    s = score_volume(v, maps);
    CHECK(s.depth.rmse == Approx(0.04).epsilon(1e-5));
    CHECK(s.depth.mae == Approx(0.04).epsilon(1e-5));
    CHECK_THROWS_AS(parse_ground_truth(nlohmann::json{{"ground_truth", {{"depth", 1}}}}, "test"), InputError);
}

// Metrics against ground truth on inputs with known answers.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>

#include "analysis/metrics.h"
#include "core/error.h"
#include "core/units.h"
#include "core/volume.h"

using namespace nlos;
using namespace nlos::analysis;

namespace {

// Ground-truth maps of a 1 m x 1 m wall on a 20 x 20 grid: a square |x|, |y| < half at depth 0.8 m
// of albedo 0.7, nothing (-1) elsewhere.
GroundTruthMaps square_ground_truth(double half) {
    nlohmann::json gt;
    gt["extent"] = {1.0, 1.0};
    nlohmann::json depth = nlohmann::json::array(), albedo = nlohmann::json::array();
    for (int i = 0; i < 20; ++i) {
        nlohmann::json dr = nlohmann::json::array(), ar = nlohmann::json::array();
        for (int j = 0; j < 20; ++j) {
            double px = (i + 0.5) / 20 - 0.5, py = (j + 0.5) / 20 - 0.5;
            bool hit = std::abs(px) < half && std::abs(py) < half;
            dr.push_back(hit ? 0.8 : -1.0);
            ar.push_back(hit ? 0.7 : -1.0);
        }
        depth.push_back(dr);
        albedo.push_back(ar);
    }
    gt["depth"] = depth;
    gt["albedo"] = albedo;
    return parse_ground_truth(nlohmann::json{{"ground_truth", gt}}, "test");
}

}  // namespace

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

TEST_CASE("shape IoU ignores noise below half the peak and falls with blur and with spikes", "[metrics]") {
    const std::size_t n = 128;
    std::vector<float> gt(n * n, 0.0f);
    // A 4 x 4 pixel square, pixels 62..65 on both axes (its centre at 63.5, 63.5).
    auto in_square = [](std::size_t i) { return i >= 62 && i <= 65; };
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = 0; j < n; ++j)
            if (in_square(i) && in_square(j)) gt[i * n + j] = 1.0f;
    CHECK(shape_iou(gt, gt) == 1.0);
    // Noise everywhere, at most 0.4 of the peak: the shape is unchanged, SSIM is not.
    std::vector<float> noisy = gt;
    unsigned state = 12345;
    for (float& v : noisy) {
        state = state * 1664525u + 1013904223u;
        v = std::max(v, 0.4f * static_cast<float>(state >> 8) / static_cast<float>(1u << 24));
    }
    CHECK(shape_iou(noisy, gt) == 1.0);
    CHECK(ssim(noisy, gt, n, n) < 0.5);
    // Ten background spikes at the peak join the shape: 16 / (16 + 10).
    std::vector<float> spiky = gt;
    for (std::size_t k = 0; k < 10; ++k) spiky[(10 + 7 * k) * n + 20] = 1.0f;
    CHECK(shape_iou(spiky, gt) == Approx(16.0 / 26.0).epsilon(1e-12));
    // Blur by a Gaussian of sigma = 20 pixels: the square becomes (to 1e-3 in sigma) a Gaussian of
    // sigma' = sqrt(sigma^2 + a^2 / 12), whose half-maximum region is a disc of radius
    // sigma' sqrt(2 ln 2): IoU = 16 / (pi r^2). The disc's pixel count differs from pi r^2 by less
    // than its perimeter's pixels, 2 sqrt(2) pi r (the lattice points within a pixel's diagonal
    // of the circle), the tolerance below.
    const double sigma = 20.0;
    std::vector<float> blurred(n * n, 0.0f);
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = 0; j < n; ++j) {
            double acc = 0;
            for (std::size_t a = 62; a <= 65; ++a)
                for (std::size_t b = 62; b <= 65; ++b) {
                    const double dx = double(i) - double(a), dy = double(j) - double(b);
                    acc += std::exp(-(dx * dx + dy * dy) / (2 * sigma * sigma));
                }
            blurred[i * n + j] = static_cast<float>(acc);
        }
    const double sp = std::sqrt(sigma * sigma + 16.0 / 12.0), r = sp * std::sqrt(2 * std::log(2.0));
    const double disc = kPi * r * r, slack = 2 * std::sqrt(2.0) * kPi * r;
    const double got = shape_iou(blurred, gt);
    CHECK(got >= 16.0 / (disc + slack));
    CHECK(got <= 16.0 / (disc - slack));
    CHECK(got < 0.02);
    // Empty shapes: nothing against nothing is 1, a zero estimate against a shape 0.
    std::vector<float> zero(n * n, 0.0f);
    CHECK(shape_iou(zero, zero) == 1.0);
    CHECK(shape_iou(zero, gt) == 0.0);
    CHECK_THROWS_AS(shape_iou(zero, std::vector<float>(3, 0.0f)), InputError);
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
    GroundTruthMaps maps = square_ground_truth(0.25);
    fill(15);
    VolumeScore s = score_volume(v, maps);
    CHECK(s.depth.count == 100);
    CHECK(s.depth.rmse == Approx(0.0).margin(1e-6));
    CHECK(s.iou > 0);
    CHECK(s.iou == shape_iou(s.est_image, s.gt_image));
    fill(17);  // two voxels deeper: every scored pixel is off by 4 cm
    s = score_volume(v, maps);
    CHECK(s.depth.rmse == Approx(0.04).epsilon(1e-5));
    CHECK(s.depth.mae == Approx(0.04).epsilon(1e-5));
    CHECK_THROWS_AS(parse_ground_truth(nlohmann::json{{"ground_truth", {{"depth", 1}}}}, "test"), InputError);
}

TEST_CASE("NCC of the front view against the albedo resampled onto the volume's grid", "[metrics]") {
    // ncc: 1 for the same image up to gain and offset, -1 for its negative, 0 for a constant.
    std::vector<float> a = {0, 1, 2, 5, 3, 1}, b(a.size()), c(a.size()), k(a.size(), 2.0f);
    for (std::size_t i = 0; i < a.size(); ++i) {
        b[i] = 3.0f * a[i] + 7.0f;
        c[i] = -a[i];
    }
    CHECK(ncc(a, b) == Approx(1.0));
    CHECK(ncc(a, c) == Approx(-1.0));
    CHECK(ncc(a, k) == 0.0);
    // Against the formula written out, over a mask.
    std::vector<float> d = {1, 0, 2, 2, 0, 1};
    std::vector<char> mask = {1, 1, 1, 0, 1, 1};
    double ma = (0 + 1 + 2 + 3 + 1) / 5.0, md = (1 + 0 + 2 + 0 + 1) / 5.0, sab = 0, saa = 0, sdd = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (mask[i]) {
            sab += (a[i] - ma) * (d[i] - md);
            saa += (a[i] - ma) * (a[i] - ma);
            sdd += (d[i] - md) * (d[i] - md);
        }
    CHECK(ncc(a, d, mask) == Approx(sab / std::sqrt(saa * sdd)));
    CHECK_THROWS_AS(ncc(a, std::vector<float>(3)), InputError);

    // The 20 x 20 ground truth (5 cm pixels) on a 10 x 10 grid of 10 cm cells: each cell holds 2 x 2
    // pixels, so the square |x|, |y| < 0.25 (albedo 0.7) is 0.7 in the cells inside it, 0.35 on its
    // edges (half their pixels inside; the square's edge runs through the middle of those cells) and
    // 0.175 at its corners.
    GroundTruthMaps maps = square_ground_truth(0.25);
    std::vector<double> x = linspace(-0.45, 0.45, 10), y = x;
    std::vector<char> inside;
    std::vector<float> g = albedo_on_grid(maps, x, y, inside);
    REQUIRE(g.size() == 100);
    for (char in : inside) CHECK(in == 1);
    auto frac = [](double p) { return std::abs(p) < 0.2 ? 1.0 : std::abs(p) < 0.3 ? 0.5 : 0.0; };
    for (std::size_t i = 0; i < 10; ++i)
        for (std::size_t j = 0; j < 10; ++j) CHECK(g[i * 10 + j] == Approx(0.7 * frac(x[i]) * frac(y[j])));
    // Grid points beyond the ground truth's extent are outside.
    std::vector<double> wide = linspace(-0.7, 0.7, 15);
    albedo_on_grid(maps, wide, wide, inside);
    CHECK(inside[0] == 0);
    CHECK(inside[7 * 15 + 7] == 1);

    // score_volume: a plane shaped as the truth scores 1, a uniform volume 0, a blurred one less.
    Volume v;
    v.x = linspace(-0.5, 0.5, 21);
    v.y = linspace(-0.5, 0.5, 21);
    v.z = linspace(0.5, 1.0, 26);
    v.allocate();
    std::vector<char> in21;
    const std::vector<float> truth = albedo_on_grid(maps, v.x, v.y, in21);
    for (std::size_t ix = 0; ix < 21; ++ix)
        for (std::size_t iy = 0; iy < 21; ++iy) v.at(ix, iy, 15) = 5.0f * truth[ix * 21 + iy] + 1.0f;
    CHECK(score_volume(v, maps).ncc == Approx(1.0));
    std::fill(v.data.begin(), v.data.end(), 1.0f);
    CHECK(score_volume(v, maps).ncc == 0.0);
    std::fill(v.data.begin(), v.data.end(), 0.0f);
    for (std::size_t ix = 0; ix < 21; ++ix)
        for (std::size_t iy = 0; iy < 21; ++iy)
            v.at(ix, iy, 15) = static_cast<float>(std::exp(-(v.x[ix] * v.x[ix] + v.y[iy] * v.y[iy]) / 0.08));
    const double blurred = score_volume(v, maps).ncc;
    CHECK(blurred > 0.3);
    CHECK(blurred < 0.95);
}

namespace {

// A perspective volume as rsd-perspective records it (recon/rsd/rsd_driver.cpp): plane iz's sample i at
// x[nx/2] + (x[i] - x[nx/2]) * scale[iz], scale growing linearly in depth from 1 to 1 / alpha.
Volume perspective_volume(double alpha, const std::function<float(double, double, std::size_t)>& value) {
    Volume v;
    v.x = linspace(-0.5, 0.5, 41);  // 2.5 cm, centre sample x[20] = 0
    v.y = linspace(-0.5, 0.5, 41);
    v.z = linspace(0.5, 1.0, 26);
    v.allocate();
    std::vector<double> scale(v.nz());
    for (std::size_t iz = 0; iz < v.nz(); ++iz) scale[iz] = 1.0 + (1.0 / alpha - 1.0) * iz / (v.nz() - 1.0);
    for (std::size_t ix = 0; ix < v.nx(); ++ix)
        for (std::size_t iy = 0; iy < v.ny(); ++iy)
            for (std::size_t iz = 0; iz < v.nz(); ++iz) {
                double px = v.x[20] + (v.x[ix] - v.x[20]) * scale[iz], py = v.y[20] + (v.y[iy] - v.y[20]) * scale[iz];
                v.at(ix, iy, iz) = value(px, py, iz);
            }
    v.info["perspective"] = {{"axes", "x, y are the nearest plane's"}, {"scale", scale}};
    return v;
}

}  // namespace

TEST_CASE("wall_frame puts a perspective volume's planes at their true positions", "[metrics]") {
    // A field bilinear in the true position is reproduced exactly (to float rounding) by bilinear
    // resampling, on every plane, wherever the plane has samples; 0 outside its footprint.
    auto g = [](double x, double y, std::size_t iz) { return float(1.0 + 0.3 * x - 0.2 * y + 0.01 * iz); };
    Volume v = perspective_volume(0.5, g);
    auto scale = lateral_scale(v);
    REQUIRE(scale.size() == v.nz());
    Volume w = wall_frame(v);
    CHECK(w.info.contains("wall_frame"));
    CHECK_FALSE(w.info.contains("perspective"));
    CHECK(lateral_scale(w).empty());
    // The far plane (scale 2) covers [-1, 1]: 81 samples of the same 2.5 cm spacing.
    REQUIRE(w.nx() == 81);
    REQUIRE(w.ny() == 81);
    CHECK(w.x.front() == Approx(-1.0));
    CHECK(w.x[40] == Approx(0.0).margin(1e-12));
    std::size_t inside = 0, outside = 0;
    for (std::size_t ix = 0; ix < w.nx(); ++ix)
        for (std::size_t iy = 0; iy < w.ny(); ++iy)
            for (std::size_t iz = 0; iz < w.nz(); ++iz) {
                double half = 0.5 * scale[iz];  // the plane's footprint
                if (std::abs(w.x[ix]) <= half + 1e-9 && std::abs(w.y[iy]) <= half + 1e-9) {
                    // |g| <= 1.6: float rounding of the weights and values, a few ulps.
                    CHECK(w.at(ix, iy, iz) == Approx(g(w.x[ix], w.y[iy], iz)).margin(1e-5));
                    ++inside;
                } else {
                    CHECK(w.at(ix, iy, iz) == 0.0f);
                    ++outside;
                }
            }
    CHECK(inside > 0);
    CHECK(outside > 0);
    // Cropped to a window: only the samples within it (widened by one sample) remain.
    Volume c = wall_frame(v, -0.21, 0.21, -0.11, 0.11);
    CHECK(c.x.front() == Approx(-0.225));
    CHECK(c.x.back() == Approx(0.225));
    CHECK(c.y.front() == Approx(-0.125));
    CHECK(c.nx() == 19);
    // Scale 1 everywhere (alpha = 1): an exact copy.
    Volume one = perspective_volume(1.0, g);
    Volume w1 = wall_frame(one);
    REQUIRE(w1.nx() == one.nx());
    CHECK(w1.data == one.data);
    CHECK(w1.x == one.x);
    // A volume with shared axes comes back unchanged; a malformed scale is an input error.
    one.info.erase("perspective");
    CHECK(wall_frame(one).data == one.data);
    one.info["perspective"] = {{"scale", {1.0, 2.0}}};
    CHECK_THROWS_AS(lateral_scale(one), InputError);
    one.info["perspective"] = {{"scale", std::vector<double>(one.nz(), -1.0)}};
    CHECK_THROWS_AS(wall_frame(one), InputError);
}

TEST_CASE("a perspective volume scores as the alpha = 1 volume of the same target", "[metrics]") {
    // The target: a tent T(x) T(y) on the plane z = 0.8 (iz = 15), T(x) = max(0, 1 - |x| / a), a =
    // 0.24 m. At alpha = 0.5 that plane has scale 1.6, samples every 4 cm, and the tent's kinks
    // (x = 0, +-a = 6 samples) lie on them, so the tent is bilinear within every cell of the plane
    // and bilinear resampling onto the 2.5 cm wall frame reproduces it exactly: the two volumes' scored
    // images agree to float rounding (1e-7 relative). SSIM moves by at most |dSSIM/dpixel| ~ 1/C2 ~
    // 1e3 times that per pixel, averaged: 1e-4 bounds it; PSNR's MSE moves by 1e-6 relative: 1e-4 dB.
    const double a = 0.24;
    auto tent = [&](double x, double y, std::size_t iz) {
        return iz == 15 ? float(std::max(0.0, 1 - std::abs(x) / a) * std::max(0.0, 1 - std::abs(y) / a)) : 0.0f;
    };
    Volume flat = perspective_volume(1.0, tent), persp = perspective_volume(0.5, tent);
    REQUIRE(lateral_scale(persp)[15] == Approx(1.6));
    GroundTruthMaps maps = square_ground_truth(0.2);
    VolumeScore sf = score_volume(flat, maps), sp = score_volume(persp, maps);
    std::printf("alpha 1: SSIM %.6f PSNR %.4f dB coverage %.4f; alpha 0.5: SSIM %.6f PSNR %.4f dB coverage %.4f\n",
                sf.ssim, sf.psnr, sf.depth.coverage, sp.ssim, sp.psnr, sp.depth.coverage);
    CHECK(sp.wall_frame);
    CHECK(sp.ssim == Approx(sf.ssim).margin(1e-4));
    CHECK(sp.psnr == Approx(sf.psnr).margin(1e-4));
    CHECK(sp.depth.count == sf.depth.count);
    CHECK(sp.depth.coverage == Approx(sf.depth.coverage).margin(1e-12));
    CHECK(sp.depth.rmse == Approx(sf.depth.rmse).margin(1e-6));
    double worst = 0;  // the scored images themselves, pixel by pixel
    for (std::size_t k = 0; k < sf.est_image.size(); ++k)
        worst = std::max(worst, std::abs(double(sp.est_image[k]) - double(sf.est_image[k])));
    CHECK(worst < 1e-6);
    // Read on the nearest plane's axes (the scale ignored), the tent shrinks to a = 0.15 m: the
    // scores differ by far more than the bounds above.
    Volume raw = persp;
    raw.info.erase("perspective");
    VolumeScore sr = score_volume(raw, maps);
    CHECK_FALSE(sr.wall_frame);
    CHECK(std::abs(sr.depth.coverage - sf.depth.coverage) > 0.1);
    CHECK(std::abs(sr.ssim - sf.ssim) > 1e-2);
}

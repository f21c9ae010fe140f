// Backprojection equals the direct double loop over voxels and scan pairs of its definition, for
// confocal, single-laser and exhaustive captures with an offset time window and device legs; the
// FBP filters are the discrete Laplacian they claim to be.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <random>

#include "recon/baselines/fbp.h"
#include "recon/method.h"
#include "recon/synthetic.h"

using namespace nlos;
using namespace nlos::recon;

namespace {

// Random H, a time window starting 0.05 m of path late, device legs in the times.
void randomise(Capture& c, bool legs) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(0, 1);
    for (auto& v : c.H) v = u(rng);
    c.t_start = 0.05;
    if (legs) {
        c.t_accounts_first_and_last_bounces = true;
        c.laser_xyz = Vec3(0.3, 0.1, -0.8);
        c.sensor_xyz = Vec3(-0.2, 0.0, -0.9);
    }
}

// The definition, written out: for each voxel, for each laser point l and sensor point s that
// H pairs, read H at path |v - x_l| + |v - x_s| (+ device legs) by linear interpolation between
// bin centres t_start + (k + 1/2) dt, weight by r_l^2 r_s^2 when compensating.
double brute(const Capture& c, const Vec3& v, bool compensate) {
    const std::size_t nt = c.nt(), L = c.laser_grid.size(), S = c.sensor_grid.size();
    const bool exhaustive = c.h_format == HFormat::T_Lx_Ly_Sx_Sy;
    double acc = 0;
    for (std::size_t l = 0; l < L; ++l)
        for (std::size_t s = 0; s < S; ++s) {
            bool paired = exhaustive || L == 1 || l == s;
            if (!paired) continue;
            std::size_t col = exhaustive ? l * S + s : s;
            Vec3 xl = c.laser_grid.xyz[l], xs = c.sensor_grid.xyz[s];
            double rl = length(v - xl), rs = length(v - xs);
            double t = rl + rs;
            if (c.t_accounts_first_and_last_bounces) t += length(xl - c.laser_xyz) + length(xs - c.sensor_xyz);
            double u = (t - c.t_start) / c.delta_t - 0.5;
            double h = 0;
            for (std::size_t k = 0; k < nt; ++k) {
                double w = 1 - std::abs(u - double(k));
                if (w > 0) h += w * c.H[k * c.spatial_size() + col];
            }
            acc += h * (compensate ? rl * rl * rs * rs : 1.0);
        }
    return acc;
}

void compare(const Capture& c, bool compensate) {
    Params p;
    p.quiet = true;
    p.direct = true;  // confocal bp goes through the light cone unless asked (tested below)
    p.compensate_falloff = compensate;
    // Random values in every bin are what a constant floor looks like (recon/background.h): the
    // brute-force sum below reads the data as they are.
    p.background = "none";
    p.volume.x_min = -0.2;
    p.volume.x_max = 0.2;
    p.volume.y_min = -0.1;
    p.volume.y_max = 0.15;
    p.volume.z_min = 0.2;
    p.volume.z_max = 0.4;
    p.volume.nx = 4;
    p.volume.ny = 3;
    p.volume.nz = 5;
    Volume v = find_method("bp").run(c, p);
    REQUIRE(v.nx() == 4);
    REQUIRE(v.nz() == 5);
    double max_ref = 0, max_err = 0;
    for (std::size_t i = 0; i < v.nx(); ++i)
        for (std::size_t j = 0; j < v.ny(); ++j)
            for (std::size_t k = 0; k < v.nz(); ++k) {
                // The synthetic walls lie on z = 0 centred at the origin, so wall frame = world.
                double ref = brute(c, Vec3(v.x[i], v.y[j], v.z[k]), compensate);
                max_ref = std::max(max_ref, std::abs(ref));
                max_err = std::max(max_err, std::abs(ref - v.at(i, j, k)));
            }
    // bp runs in float32 (eps = 6e-8): each pair's path u = t / dt is off by at most ~4 eps u (the
    // squared distance's three rounded terms, the square root, the sum and the scale), which moves
    // the linear interpolation by 4 eps u |H[k+1] - H[k]| (<= 4 eps u_max for data in [0, 1]), and
    // the weight r_l^2 r_s^2 by 12 eps of itself; summed over the P pairs, plus the volume's own
    // rounding. (In double the difference was 1e-6 of the peak.)
    const double eps = 6e-8, P = static_cast<double>(c.spatial_size());
    double u_max = 0, w_max = 1;
    for (double z : v.z)
        for (const Vec3& x : c.sensor_grid.xyz) {
            double r = length(Vec3(0.3, 0.3, z) - x) + 0.6;  // beyond any voxel-to-point distance here
            u_max = std::max(u_max, (2 * r + 4.0) / c.delta_t);
            if (compensate) w_max = std::max(w_max, r * r * r * r);
        }
    const double tol = P * eps * (4 * u_max + 12 * w_max) + eps * max_ref;
    INFO("max |bp - brute| " << max_err << " of max " << max_ref << " (tolerance " << tol << ")");
    REQUIRE(max_ref > 0);
    CHECK(max_err <= tol);
}

}  // namespace

TEST_CASE("light-cone bp equals the brute-force double loop up to its resampling", "[recon][bp]") {
    // A point target's response with a pulse of 8 bins FWHM (sigma = 3.4 bins): the light cone
    // resamples t -> t^2 by bin integrals (a box of one bin: relative error (1/24) / sigma^2 = 0.4%
    // at a Gaussian's peak) and splits each light cone linearly between two u bins (linear
    // interpolation: (1/8) / sigma^2 = 1.1%), and the volume is resampled back to z the same way;
    // we allow 3% of the peak.
    SynthOptions o;
    o.bins = 256;
    o.delta_t = 0.008;
    o.pulse_fwhm = 8 * o.delta_t;
    o.t_start = 0.04;  // a window that does not start at the wall (the cube realigns it)
    Capture c = synth_confocal({{{0.03, -0.02, 0.5}, 1.0}}, 16, 16, 0.6, o);
    for (bool compensate : {false, true}) {
        Params p;
        p.quiet = true;
        p.compensate_falloff = compensate;
        p.volume.z_min = 0.35;
        p.volume.z_max = 0.65;
        Volume fast = find_method("bp").run(c, p);
        p.direct = true;
        Volume direct = find_method("bp").run(c, p);
        REQUIRE(fast.data.size() == direct.data.size());
        CHECK(fast.info["backprojection"].get<std::string>().rfind("light cone", 0) == 0);
        double peak = 0, err = 0;
        for (std::size_t i = 0; i < direct.data.size(); ++i) {
            peak = std::max(peak, double(direct.data[i]));
            err = std::max(err, std::abs(double(fast.data[i]) - direct.data[i]));
        }
        INFO("compensate " << compensate << ": max |light cone - direct| " << err << " of peak " << peak);
        std::printf("light-cone bp (compensate %d): max error %.4f of the peak\n", compensate, err / peak);
        CHECK(err < 0.03 * peak);
    }
}

TEST_CASE("bp equals the brute-force double loop", "[recon][bp]") {
    SynthOptions o;
    o.bins = 256;  // window to 3.1 m of path: holds the device legs (~1.8 m) plus the wall-to-voxel paths
    o.delta_t = 0.012;
    SECTION("confocal") {
        Capture c = synth_confocal({}, 5, 4, 0.6, o);
        randomise(c, true);
        compare(c, false);
        compare(c, true);
    }
    SECTION("single laser") {
        Capture c = synth_single_laser({}, Vec3(0.1, -0.05, 0), 5, 4, 0.6, o);
        randomise(c, true);
        compare(c, true);
    }
    SECTION("exhaustive") {
        Capture c = synth_exhaustive({}, 2, 3, 3, 4, 0.6, o);
        randomise(c, false);
        compare(c, false);
    }
}

TEST_CASE("fbp's Laplacian is the negative second difference with physical spacings", "[recon][fbp]") {
    // v = x^2 + 2 y^2 + 3 z^2 has Laplacian 12 everywhere; -12 clamps to 0. v = -(that) gives 12.
    Volume v;
    v.x = linspace(0, 0.4, 5);
    v.y = linspace(0, 0.3, 4);
    v.z = linspace(0.1, 0.2, 6);
    v.allocate();
    for (std::size_t i = 0; i < 5; ++i)
        for (std::size_t j = 0; j < 4; ++j)
            for (std::size_t k = 0; k < 6; ++k)
                v.at(i, j, k) = -static_cast<float>(v.x[i] * v.x[i] + 2 * v.y[j] * v.y[j] + 3 * v.z[k] * v.z[k]);
    Volume w = v;
    nlohmann::json info;
    fbp_filter(w, "laplacian", 0, info);
    // Interior voxels: exact for a quadratic up to float rounding of the inputs (values ~0.1,
    // rounding 1e-8, divided by h^2 ~ 4e-4: errors ~ 1e-4 on 12).
    for (std::size_t i = 1; i < 4; ++i)
        for (std::size_t j = 1; j < 3; ++j)
            for (std::size_t k = 1; k < 5; ++k) CHECK(w.at(i, j, k) == Approx(12.0).epsilon(1e-3));
    Volume pos = v;
    for (auto& x : pos.data) x = -x;
    fbp_filter(pos, "laplacian", 0, info);
    CHECK(pos.at(2, 1, 2) == 0.0f);
    // LoG of a constant volume is zero (the blur keeps it constant, the Laplacian removes it).
    Volume c = v;
    for (auto& x : c.data) x = 3.0f;
    fbp_filter(c, "log", 0.05, info);
    for (float x : c.data) CHECK(std::abs(x) < 1e-3);
}

// Baseline reconstructions (bp, fbp, lct, fk, pf-lct, midpoint): a synthesized point target is
// found where it is, LCT and f-k agree, and bad requests fail with InputError before any work.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"
#include "recon/baselines/lct.h"
#include "recon/method.h"
#include "recon/synthetic.h"
#include "test_captures.h"

using namespace nlos;
using namespace nlos::recon;

namespace {

// Test scene: a 1 m wall sampled 32 x 32 (spacing 31.25 mm), 256 bins of 1 cm of path (depth
// voxels of 5 mm), a point at a position on none of the grids.
const Vec3 kTarget(0.1, -0.05, 0.5);

SynthOptions synth_options() { return test::synth_options(256, 0.01); }

struct Peak {
    double x, y, z;
    float value;
};

Peak peak_of(const Volume& v) {
    std::size_t best = 0;
    for (std::size_t i = 0; i < v.data.size(); ++i)
        if (v.data[i] > v.data[best]) best = i;
    std::size_t iz = best % v.nz(), iy = (best / v.nz()) % v.ny(), ix = best / (v.nz() * v.ny());
    return {v.x[ix], v.y[iy], v.z[iz], v.data[best]};
}

double spacing(const std::vector<double>& a) { return (a.back() - a.front()) / (a.size() - 1.0); }

// "Within one voxel": the peak voxel's centre lies within one voxel spacing of the target along
// each axis. Grid quantisation alone allows half a voxel; the other half covers the methods' own
// discretisation (linear time splat of the synthetic data, LCT's t^2 bins, f-k's linear Stolt
// interpolation, and the trilinear resampling of a native grid that is offset by half a voxel).
void require_found(const Volume& v, const Vec3& target, const std::string& what) {
    Peak p = peak_of(v);
    INFO(what << ": peak at (" << p.x << ", " << p.y << ", " << p.z << "), target (" << target.x << ", " << target.y
              << ", " << target.z << "), voxel " << spacing(v.x) << " x " << spacing(v.y) << " x " << spacing(v.z));
    REQUIRE(p.value > 0);
    REQUIRE(std::isfinite(p.value));
    CHECK(std::abs(p.x - target.x) <= spacing(v.x) * (1 + 1e-9));
    CHECK(std::abs(p.y - target.y) <= spacing(v.y) * (1 + 1e-9));
    CHECK(std::abs(p.z - target.z) <= spacing(v.z) * (1 + 1e-9));
}

Volume run(const std::string& method, const Capture& c, Params p) {
    p.quiet = true;
    return find_method(method).run(c, p);
}

// bp is O(voxels x pairs): restrict its depth range around the target.
Params bp_params() {
    Params p;
    p.volume.z_min = 0.35;
    p.volume.z_max = 0.65;
    return p;
}

}  // namespace

TEST_CASE("every baseline is registered with a description", "[recon][baselines]") {
    for (const char* m : {"bp", "fbp", "lct", "fk", "pf-lct"}) {
        const MethodInfo& info = find_method(m);
        CHECK(info.name == m);
        CHECK(!info.description.empty());
    }
}

TEST_CASE("a confocal point target is found within one voxel by every baseline", "[recon][baselines]") {
    Capture c = synth_confocal({{kTarget, 1.0}}, 32, 32, 1.0, synth_options());
    for (const char* m : {"lct", "fk", "pf-lct"}) {
        Volume v = run(m, c, Params());
        require_found(v, kTarget, m);
        CHECK(v.info.at("method") == m);
        CHECK(v.info.contains("run_time_s"));
        CHECK(v.info.contains("compensate_falloff"));
        if (std::string(m) == "pf-lct")
            CHECK(v.info.at("wavelength").get<double>() == Approx(4.0 / 32));  // 4 x spacing
        if (std::string(m) == "lct") {
            // The default snr is auto; noiseless data get the floor 1 / kLctMaxSnr.
            CHECK(v.info.at("snr") == "auto");
            CHECK(v.info.at("wiener_alpha").get<double>() == Approx(1 / recon::kLctMaxSnr));
            Params fixed;
            fixed.snr = 0.5;
            CHECK(run(m, c, fixed).info.at("wiener_alpha").get<double>() == Approx(2.0));
        }
    }
    Volume b = run("bp", c, bp_params());
    require_found(b, kTarget, "bp");
    Params pl = bp_params();
    pl.filter = "laplacian";
    Volume fl = run("fbp", c, pl);
    require_found(fl, kTarget, "fbp laplacian");
    CHECK(fl.info.at("filter") == "laplacian");
    Params pg = bp_params();
    pg.filter = "log";
    Volume fg = run("fbp", c, pg);
    require_found(fg, kTarget, "fbp log");
    CHECK(fg.info.at("log_sigma").get<double>() > 0);
}

TEST_CASE("a time window that does not start at the wall is realigned", "[recon][baselines]") {
    // t_start of 30.5 bins: LCT must shift by a fractional number of bins to keep t = 0 at the wall.
    SynthOptions o = synth_options();
    o.t_start = 0.305;
    o.bins = 200;
    Capture c = synth_confocal({{kTarget, 1.0}}, 32, 32, 1.0, o);
    require_found(run("lct", c, Params()), kTarget, "lct, t_start 0.305 m");
    require_found(run("fk", c, Params()), kTarget, "fk, t_start 0.305 m");
    // Device legs included in the times: delay each scan point's series by its two legs (a
    // linear fractional shift); the methods must remove them per scan point.
    SynthOptions lo = synth_options();
    lo.bins = 512;
    Capture d = synth_confocal({{kTarget, 1.0}}, 32, 32, 1.0, lo);
    Capture shifted = d;
    shifted.sensor_xyz = shifted.laser_xyz = Vec3(0, -0.3, -1.0);
    shifted.t_accounts_first_and_last_bounces = true;
    std::fill(shifted.H.begin(), shifted.H.end(), 0.0f);
    const std::size_t S = d.spatial_size(), nt = d.nt();
    std::size_t extra_max = 0;
    for (std::size_t p = 0; p < S; ++p) {
        double legs = 2 * length(d.sensor_grid.xyz[p] - shifted.sensor_xyz) / d.delta_t;
        std::size_t k = static_cast<std::size_t>(std::floor(legs));
        double f = legs - k;
        extra_max = std::max(extra_max, k);
        for (std::size_t t = 0; t + k + 1 < nt; ++t) {
            shifted.H[(t + k) * S + p] += static_cast<float>((1 - f) * d.H[t * S + p]);
            shifted.H[(t + k + 1) * S + p] += static_cast<float>(f * d.H[t * S + p]);
        }
    }
    REQUIRE(extra_max > 200);  // legs of over 2 m: more than the whole target delay
    Params p;
    p.volume.z_max = 0.8;
    require_found(run("lct", shifted, p), kTarget, "lct, device legs in the times");
    require_found(run("bp", shifted, bp_params()), kTarget, "bp, device legs in the times");
}

TEST_CASE("single-laser and exhaustive data: bp directly, lct / fk / pf-lct through the midpoint approximation",
          "[recon][baselines][midpoint]") {
    Capture s = synth_single_laser({{kTarget, 1.0}}, Vec3(0, 0, 0), 32, 32, 1.0, synth_options());
    require_found(run("bp", s, bp_params()), kTarget, "bp single laser");
    Params pf = bp_params();
    pf.filter = "log";
    require_found(run("fbp", s, pf), kTarget, "fbp log single laser");
    Params mp;
    mp.midpoint = true;
    for (const char* m : {"lct", "fk", "pf-lct"}) {
        Volume v = run(m, s, mp);
        require_found(v, kTarget, std::string(m) + " --midpoint, single laser");
        CHECK(v.info.at("midpoint") == true);
    }
    Capture e = synth_exhaustive({{kTarget, 1.0}}, 4, 4, 16, 16, 1.0, synth_options());
    require_found(run("bp", e, bp_params()), kTarget, "bp exhaustive");
    require_found(run("lct", e, mp), kTarget, "lct --midpoint, exhaustive");
}

namespace {

// Front maximum projection normalised to unit peak, and the depth index of each pixel's maximum.
void front_view(const Volume& v, std::vector<double>& img, std::vector<std::size_t>& depth) {
    img.assign(v.nx() * v.ny(), 0.0);
    depth.assign(v.nx() * v.ny(), 0);
    float mx = 0;
    for (float x : v.data) mx = std::max(mx, x);
    for (std::size_t i = 0; i < img.size(); ++i)
        for (std::size_t k = 0; k < v.nz(); ++k)
            if (v.data[i * v.nz() + k] / mx > img[i]) {
                img[i] = v.data[i * v.nz() + k] / mx;
                depth[i] = k;
            }
}

double pearson(const std::vector<double>& a, const std::vector<double>& b) {
    double ma = 0, mb = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        ma += a[i];
        mb += b[i];
    }
    ma /= a.size();
    mb /= b.size();
    double saa = 0, sbb = 0, sab = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        saa += (a[i] - ma) * (a[i] - ma);
        sbb += (b[i] - mb) * (b[i] - mb);
        sab += (a[i] - ma) * (b[i] - mb);
    }
    return sab / std::sqrt(saa * sbb);
}

}  // namespace

TEST_CASE("LCT and f-k agree on confocal data", "[recon][baselines]") {
    // Two points at different depths and offsets, one brighter. The methods weigh depths
    // differently (LCT inverts the 1/r^4 model, f-k's migration gain falls with depth), so the
    // brighter point dominates both by a wide margin.
    const Vec3 a(0.1, -0.05, 0.45), b(-0.15, 0.12, 0.6);
    Capture c = synth_confocal({{a, 1.0}, {b, 0.3}}, 32, 32, 1.0, synth_options());
    Volume l = run("lct", c, Params()), f = run("fk", c, Params());
    REQUIRE(l.data.size() == f.data.size());
    Peak pl = peak_of(l), pk = peak_of(f);
    CHECK(std::abs(pl.x - pk.x) <= spacing(l.x) * (1 + 1e-9));
    CHECK(std::abs(pl.y - pk.y) <= spacing(l.y) * (1 + 1e-9));
    CHECK(std::abs(pl.z - pk.z) <= spacing(l.z) * (1 + 1e-9));
    std::vector<double> il, ik;
    std::vector<std::size_t> dl, dk;
    front_view(l, il, dl);
    front_view(f, ik, dk);
    // Pearson correlation of the front projections. Measured 0.85; a control with the two points'
    // brightness swapped in the f-k input correlates at 0.68, so the bound 0.8 separates "same
    // scene" from "different scene" and the control must stay below it.
    double corr = pearson(il, ik);
    Capture swapped = synth_confocal({{a, 0.3}, {b, 1.0}}, 32, 32, 1.0, synth_options());
    Volume fs = run("fk", swapped, Params());
    std::vector<double> is;
    std::vector<std::size_t> ds;
    front_view(fs, is, ds);
    double control = pearson(il, is);
    INFO("front-projection correlation " << corr << ", control " << control);
    CHECK(corr > 0.8);
    CHECK(control < 0.8);
}

TEST_CASE("LCT and f-k agree on the depth of a tilted patch", "[recon][baselines]") {
    // 7 x 7 points above every other wall sample (x = -0.484 + 0.03125 (15 + 2i)), depth rising by
    // 20 mm (4 depth voxels) per column from 0.42 to 0.54 m: an extended surface whose depth
    // each method must report above every point.
    std::vector<PointTarget> patch;
    auto wall_x = [](int k) { return -0.484375 + 0.03125 * k; };
    for (int i = -3; i <= 3; ++i)
        for (int j = -3; j <= 3; ++j)
            patch.push_back({Vec3(wall_x(15 + 2 * i), wall_x(15 + 2 * j), 0.48 + 0.02 * i), 1.0});
    Capture c = synth_confocal(patch, 32, 32, 1.0, synth_options());
    Volume l = run("lct", c, Params()), f = run("fk", c, Params());
    std::vector<double> il, ik;
    std::vector<std::size_t> dl, dk;
    front_view(l, il, dl);
    front_view(f, ik, dk);
    // Above each point, the depth of the maximum is within one depth voxel (5 mm) of the point
    // for both methods (so within two of each other); a neighbouring column is 4 voxels away.
    std::size_t ok_l = 0, ok_k = 0;
    for (int i = -3; i <= 3; ++i)
        for (int j = -3; j <= 3; ++j) {
            std::size_t pix = std::size_t(15 + 2 * i) * 32 + std::size_t(15 + 2 * j);
            double z = 0.48 + 0.02 * i, dz = spacing(l.z) * (1 + 1e-9);
            if (std::abs(l.z[dl[pix]] - z) <= dz) ++ok_l;
            if (std::abs(f.z[dk[pix]] - z) <= dz) ++ok_k;
        }
    INFO("points at the right depth: lct " << ok_l << ", fk " << ok_k << " of 49; front correlation "
                                           << pearson(il, ik));
    CHECK(ok_l == 49);
    CHECK(ok_k == 49);
    // The front projections are the same image: correlation above 0.8 (see the single-point case).
    CHECK(pearson(il, ik) > 0.8);
}

TEST_CASE("unsupported scan types and absurd volumes are InputErrors before any work", "[recon][baselines][errors]") {
    Capture s = synth_single_laser({{kTarget, 1.0}}, Vec3(0, 0, 0), 16, 16, 1.0, synth_options());
    for (const char* m : {"lct", "fk", "pf-lct"}) {
        try {
            run(m, s, Params());
            FAIL("expected an InputError for " << m);
        } catch (const InputError& e) {
            std::string w = e.what();
            INFO(w);
            CHECK(w.find(m) != std::string::npos);
            CHECK(w.find("single-laser") != std::string::npos);
            CHECK(w.find("--midpoint") != std::string::npos);
        }
    }
    Capture c = synth_confocal({{kTarget, 1.0}}, 16, 16, 1.0, synth_options());
    Capture fourier = c;
    fourier.h_format = HFormat::F_Sx_Sy;
    for (const char* m : {"bp", "fbp", "lct", "fk", "pf-lct"}) CHECK_THROWS_AS(run(m, fourier, Params()), InputError);
    Params absurd;
    absurd.volume.nx = 100000;
    absurd.volume.ny = 100000;
    absurd.volume.nz = 1000;
    for (const char* m : {"bp", "fbp", "lct", "fk", "pf-lct"}) CHECK_THROWS_AS(run(m, c, absurd), InputError);
    Params tight;
    tight.max_memory_bytes = 1e5;  // far below what any method needs here
    for (const char* m : {"bp", "fbp", "lct", "fk", "pf-lct"}) CHECK_THROWS_AS(run(m, c, tight), InputError);
    Params inverted;
    inverted.volume.z_min = 0.6;
    inverted.volume.z_max = 0.4;
    CHECK_THROWS_AS(run("lct", c, inverted), InputError);
    Params badfilter = bp_params();
    badfilter.filter = "sobel";
    CHECK_THROWS_AS(run("fbp", c, badfilter), InputError);
    Params shortwave;
    shortwave.wavelength = 0.02;  // below twice the 62.5 mm spacing
    CHECK_THROWS_AS(run("pf-lct", c, shortwave), InputError);
    Params badsnr;
    badsnr.snr = 0;
    CHECK_THROWS_AS(run("lct", c, badsnr), InputError);
}

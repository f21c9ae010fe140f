// Point targets synthesised from the measurement equation (recon/synthetic.h) at a known position
// must be found within one voxel by every RSD camera in the modes it supports. One voxel is the
// grid's own quantisation (the target lies between lattice points) and the RSD's resolution is
// several voxels wide (lambda_c = 4 spacings), so a peak more than one voxel off is a real error
// (a sign, offset, flip or gate mistake shifts it by many voxels).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "core/error.h"
#include "core/units.h"
#include "recon/method.h"
#include "recon/synthetic.h"
#include "test_captures.h"

using namespace nlos;
using namespace nlos::recon;

namespace {

struct Peak {
    std::size_t ix, iy, iz;
    float value;
};

Peak find_peak(const Volume& v, std::size_t frame = 0) {
    Peak p{0, 0, 0, -1};
    std::size_t off = frame * v.voxels();
    for (std::size_t ix = 0; ix < v.nx(); ++ix)
        for (std::size_t iy = 0; iy < v.ny(); ++iy)
            for (std::size_t iz = 0; iz < v.nz(); ++iz) {
                float a = v.data[off + (ix * v.ny() + iy) * v.nz() + iz];
                if (a > p.value) p = {ix, iy, iz, a};
            }
    return p;
}

std::size_t nearest(const std::vector<double>& axis, double x) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < axis.size(); ++i)
        if (std::abs(axis[i] - x) < std::abs(axis[best] - x)) best = i;
    return best;
}

long diff(std::size_t a, std::size_t b) { return std::labs(static_cast<long>(a) - static_cast<long>(b)); }

const Vec3 kTarget(0.05, -0.07, 0.45);

SynthOptions synth_opts() { return test::synth_options(200, 0.006); }

Params params(const char* method) {
    Params p;
    p.method = method;
    p.quiet = true;
    p.volume.z_min = 0.3;
    p.volume.z_max = 0.6;
    return p;
}

void check_found(const Volume& v, const char* what, bool lateral_only = false, const Vec3& target = kTarget) {
    Peak pk = find_peak(v);
    std::size_t ex = nearest(v.x, target.x), ey = nearest(v.y, target.y), ez = nearest(v.z, target.z);
    std::printf("%s: peak (%zu, %zu, %zu) = (%.3f, %.3f, %.3f) m, expected (%zu, %zu, %zu)\n", what, pk.ix, pk.iy,
                pk.iz, v.x[pk.ix], v.y[pk.iy], v.z[pk.iz], ex, ey, ez);
    CHECK(diff(pk.ix, ex) <= 1);
    CHECK(diff(pk.iy, ey) <= 1);
    if (!lateral_only) CHECK(diff(pk.iz, ez) <= 1);
}

}  // namespace

TEST_CASE("rsd finds a point target in confocal data", "[rsd]") {
    Capture c = synth_confocal({{kTarget, 1.0}}, 32, 32, 0.5, synth_opts());
    Volume v = find_method("rsd").run(c, params("rsd"));
    CHECK(v.info["scan"] == "confocal");
    check_found(v, "rsd confocal");
}

TEST_CASE("rsd finds a point target in single-laser data", "[rsd]") {
    Capture c = synth_single_laser({{kTarget, 1.0}}, Vec3(-0.1, 0.05, 0), 32, 32, 0.5, synth_opts());
    Volume v = find_method("rsd").run(c, params("rsd"));
    CHECK(v.info["scan"] == "single-laser");
    check_found(v, "rsd single laser");
}

TEST_CASE("rsd finds a point target in exhaustive data", "[rsd]") {
    Capture c = synth_exhaustive({{kTarget, 1.0}}, 3, 3, 24, 24, 0.5, synth_opts());
    Params p = params("rsd");
    Volume v = find_method("rsd").run(c, p);
    CHECK(v.info["scan"] == "exhaustive");
    check_found(v, "rsd exhaustive");
}

TEST_CASE("rsd-fresnel finds a point target in confocal data", "[rsd]") {
    Capture c = synth_confocal({{kTarget, 1.0}}, 32, 32, 0.5, synth_opts());
    Volume v = find_method("rsd-fresnel").run(c, params("rsd-fresnel"));
    check_found(v, "rsd-fresnel confocal");
    // The auto volume reaches down to the wall, where the paraxial kernel's samples alias over a
    // large wall (here 96 x 96 points over 2 m, a target at 0.92 m): without the kernel's band
    // limit the 1/z amplitude of the aliased sum puts the maximum on the nearest plane (checked).
    const SynthOptions so = test::synth_options(256, 0.0096);
    const Vec3 far(0.0, 0.0, 0.92);
    Capture wide = synth_confocal({{far, 1.0}}, 96, 96, 2.0, so);
    Params p;
    p.method = "rsd-fresnel";
    p.quiet = true;
    Volume a = find_method("rsd-fresnel").run(wide, p);
    check_found(a, "rsd-fresnel confocal, auto volume, 96 x 96 wall", false, far);
}

TEST_CASE("rsd-photo finds a point target laterally", "[rsd]") {
    Capture c = synth_single_laser({{kTarget, 1.0}}, Vec3(-0.1, 0.05, 0), 32, 32, 0.5, synth_opts());
    Volume v = find_method("rsd-photo").run(c, params("rsd-photo"));
    check_found(v, "rsd-photo single laser", true);
}

TEST_CASE("rsd-perspective finds a point target; its axes scale per plane", "[rsd]") {
    Capture c = synth_confocal({{kTarget, 1.0}}, 32, 32, 0.5, synth_opts());
    Params p = params("rsd-perspective");
    p.perspective_alpha = 0.8;
    Volume v = find_method("rsd-perspective").run(c, p);
    Peak pk = find_peak(v);
    auto scale = v.info["perspective"]["scale"].get<std::vector<double>>();
    REQUIRE(scale.size() == v.nz());
    CHECK(scale.front() == Approx(1.0));
    CHECK(scale.back() == Approx(1.25));
    // Per-plane axes: x_iz[i] = x[nx/2] + (x[i] - x[nx/2]) * scale[iz].
    std::size_t ez = nearest(v.z, kTarget.z);
    CHECK(diff(pk.iz, ez) <= 1);
    std::vector<double> xs(v.nx()), ys(v.ny());
    for (std::size_t i = 0; i < v.nx(); ++i) xs[i] = v.x[v.nx() / 2] + (v.x[i] - v.x[v.nx() / 2]) * scale[pk.iz];
    for (std::size_t j = 0; j < v.ny(); ++j) ys[j] = v.y[v.ny() / 2] + (v.y[j] - v.y[v.ny() / 2]) * scale[pk.iz];
    std::printf("rsd-perspective: peak (%zu, %zu, %zu) = (%.3f, %.3f, %.3f) m, scale %.3f\n", pk.ix, pk.iy, pk.iz,
                xs[pk.ix], ys[pk.iy], v.z[pk.iz], scale[pk.iz]);
    CHECK(diff(pk.ix, nearest(xs, kTarget.x)) <= 1);
    CHECK(diff(pk.iy, nearest(ys, kTarget.y)) <= 1);
}

TEST_CASE("rsd-transient: the gated frame holds the target", "[rsd]") {
    Capture c = synth_confocal({{kTarget, 1.0}}, 24, 24, 0.5, synth_opts());
    Params p = params("rsd-transient");
    p.frames = 50;
    Volume v = find_method("rsd-transient").run(c, p);
    REQUIRE(v.t.size() == 50);
    // Confocal frames show a planar virtual pulse: the brightest voxel over the movie is the target,
    // in the frame whose time is nearest 2 z of the target.
    float best = -1;
    std::size_t bf = 0;
    for (std::size_t f = 0; f < v.t.size(); ++f) {
        Peak pk = find_peak(v, f);
        if (pk.value > best) {
            best = pk.value;
            bf = f;
        }
    }
    Peak pk = find_peak(v, bf);
    std::printf("rsd-transient: frame %zu (t = %.3f m), peak z %.3f\n", bf, v.t[bf], v.z[pk.iz]);
    CHECK(std::abs(v.t[bf] - 2 * kTarget.z) <= (v.t[1] - v.t[0]));
    CHECK(diff(pk.ix, nearest(v.x, kTarget.x)) <= 1);
    CHECK(diff(pk.iy, nearest(v.y, kTarget.y)) <= 1);
}

TEST_CASE("rsd rejects bad parameters before heavy work", "[rsd]") {
    Capture c = synth_confocal({{kTarget, 1.0}}, 16, 16, 0.5, synth_opts());
    Params p = params("rsd");
    p.wavelength = 1.5 * wall_spacing(c);  // below 2x the spacing
    CHECK_THROWS_AS(find_method("rsd").run(c, p), InputError);
    p.allow_aliasing = true;  // asked for: reconstructs, and says the wavefront was undersampled
    Volume aliased = find_method("rsd").run(c, p);
    CHECK(aliased.info["wavelength_undersampled"].get<bool>());
    p = params("rsd");
    p.max_memory_bytes = 1e5;
    CHECK_THROWS_AS(find_method("rsd").run(c, p), InputError);
    p = params("rsd");
    p.volume.voxel = 0.7 * wall_spacing(c);  // off the wall lattice
    CHECK_THROWS_AS(find_method("rsd").run(c, p), InputError);
    Capture e = synth_exhaustive({{kTarget, 1.0}}, 2, 2, 8, 8, 0.5, synth_opts());
    CHECK_THROWS_AS(find_method("rsd-transient").run(e, params("rsd-transient")), InputError);
}

TEST_CASE("rsd depth sections reproduce the single-section volume", "[rsd]") {
    Capture c = synth_confocal({{kTarget, 1.0}, {Vec3(-0.1, 0.1, 0.35), 0.2}}, 24, 24, 0.5, synth_opts());
    Params p = params("rsd");
    Volume one = find_method("rsd").run(c, p);
    p.sections = 3;
    Volume three = find_method("rsd").run(c, p);
    REQUIRE(three.info["sections"].size() == 3);
    double num = 0, den = 0, dmax = 0, vmax = 0;
    for (std::size_t i = 0; i < one.data.size(); ++i) {
        num += (one.data[i] - three.data[i]) * double(one.data[i] - three.data[i]);
        den += one.data[i] * double(one.data[i]);
        dmax = std::max(dmax, double(std::abs(one.data[i] - three.data[i])));
        vmax = std::max(vmax, double(one.data[i]));
    }
    std::printf("rsd sections 3 vs 1: rel l2 %.3g, max diff / peak %.3g\n", std::sqrt(num / den), dmax / vmax);
    // Each section keeps the time window its voxels can receive light from, plus 8 pulse sigmas
    // (the Gaussian beyond is below exp(-32)), and samples the spectrum on its own, coarser grid,
    // so the time-periodic extension the frequency samples imply is shorter. The band-limited
    // transfer function's sharp edge in kappa gives the kernel faint tails beyond its window
    // (rsd_spectral.h), which that shorter period folds back differently: measured 1.4% l2 (0.3%
    // of the peak at worst, in the deepest, darkest planes; the sampled-kernel engine this one
    // replaced measured 0.3%). We allow 3%: a wrong window, phase origin or quadrature weight (the
    // sections' frequency spacings differ by 2x) gives tens of percent.
    CHECK(std::sqrt(num / den) < 3e-2);
    CHECK(dmax / vmax < 1e-2);
    check_found(three, "rsd 3 sections");
}

TEST_CASE("rsd reads Fourier-domain (F_) captures", "[rsd]") {
    Capture t = synth_confocal({{kTarget, 1.0}}, 32, 32, 0.5, synth_opts());
    // H_F(f) = sum_k H[k] exp(-i 2 pi f t_k) at bin centres t_k, f in cycles per metre (Eq. 2.21).
    Capture c = t;
    c.h_format = HFormat::F_Sx_Sy;
    std::size_t nf = 80;
    double df = 1.0 / (t.nt() * t.delta_t);
    c.frequencies.clear();
    for (std::size_t i = 0; i < nf; ++i) c.frequencies.push_back(i * df);
    c.shape[0] = nf;
    std::size_t S = t.spatial_size();
    c.Hf.assign(nf * S, std::complex<float>(0));
    for (std::size_t i = 0; i < nf; ++i)
        for (std::size_t k = 0; k < t.nt(); ++k) {
            double tk = t.t_start + (k + 0.5) * t.delta_t;
            std::complex<float> ph =
                static_cast<std::complex<float>>(std::polar(1.0, -2 * kPi * c.frequencies[i] * tk));
            for (std::size_t s = 0; s < S; ++s) c.Hf[i * S + s] += t.H[k * S + s] * ph;
        }
    c.H.clear();
    c.validate("test");
    Volume vf = find_method("rsd").run(c, params("rsd"));
    check_found(vf, "rsd from F_ capture");
}

TEST_CASE("rsd-transient, single laser: the virtual source's wave reaches the target at |y - x_ls|", "[rsd]") {
    const Vec3 laser(-0.1, 0.05, 0);
    Capture c = synth_single_laser({{kTarget, 1.0}}, laser, 24, 24, 0.5, synth_opts());
    Params p = params("rsd-transient");
    p.frames = 100;
    Volume v = find_method("rsd-transient").run(c, p);
    // Frames are absolute path times from the virtual source. At t = |y - x_ls| the back-propagated
    // field is coherent over the whole aperture only at y (|y - x_c| = |x_v - x_c| for every wall
    // point x_c forces x_v = y), so that frame's brightest voxel is the target. (Over all frames the
    // 4D maximum need not be: between the wall and y the field is partly coherent at later times.)
    double expect_t = length(kTarget - laser);
    std::size_t bf = nearest(v.t, expect_t);
    Peak pk = find_peak(v, bf);
    std::printf("rsd-transient single laser: frame t = %.3f m (|y - x_ls| = %.3f), peak (%.3f, %.3f, %.3f)\n", v.t[bf],
                expect_t, v.x[pk.ix], v.y[pk.iy], v.z[pk.iz]);
    CHECK(diff(pk.ix, nearest(v.x, kTarget.x)) <= 1);
    CHECK(diff(pk.iy, nearest(v.y, kTarget.y)) <= 1);
    CHECK(diff(pk.iz, nearest(v.z, kTarget.z)) <= 1);
}

TEST_CASE("frequency blocks give the volume of all frequencies at once", "[rsd][memory]") {
    // The gated and photography cameras are sums over frequencies; splitting the sum into blocks
    // only reorders float additions (and, for the gated camera, adds one inverse FFT per block),
    // so the volumes agree to float32 rounding: a relative l2 difference of a few 1e-7 per
    // operation, bounded here by 1e-5 (an index or quadrature-weight error is of order 1).
    Capture conf = synth_confocal({{kTarget, 1.0}}, 24, 24, 0.5, synth_opts());
    Capture single = synth_single_laser({{kTarget, 1.0}}, Vec3(0.1, 0, 0), 24, 24, 0.5, synth_opts());
    // With depth sections the gated camera's complex accumulator spans one section at a time.
    struct Case {
        const char* method;
        const Capture* c;
        int sections;
    };
    for (Case k : {Case{"rsd", &conf, 1}, Case{"rsd", &single, 1}, Case{"rsd-photo", &conf, 1},
                   Case{"rsd-fresnel", &conf, 1}, Case{"rsd", &conf, 3}, Case{"rsd", &single, 3}}) {
        Params all = params(k.method);
        all.sections = k.sections;
        Params blk = all;
        blk.frequency_block = 7;
        Volume a = find_method(k.method).run(*k.c, all);
        Volume b = find_method(k.method).run(*k.c, blk);
        REQUIRE(a.data.size() == b.data.size());
        REQUIRE(b.info["frequency_blocks"].get<int>() > 1);
        double num = 0, den = 0;
        for (std::size_t i = 0; i < a.data.size(); ++i) {
            num += (a.data[i] - b.data[i]) * double(a.data[i] - b.data[i]);
            den += a.data[i] * double(a.data[i]);
        }
        INFO(k.method << (k.c == &single ? " single-laser" : " confocal") << ", sections " << k.sections);
        CHECK(std::sqrt(num / den) < 1e-5);
    }
    Params bad = params("rsd");
    bad.frequency_block = -1;
    CHECK_THROWS_AS(find_method("rsd").run(conf, bad), InputError);
}

TEST_CASE("rsd cameras give the same volume on every run", "[rsd]") {
    // The field cameras sum over frequencies in per-thread accumulators; frequencies are dealt to them
    // by index, not by the scheduler, so two runs with the same thread count agree bit for bit.
    Capture single = synth_single_laser({{kTarget, 1.0}}, Vec3(0.1, 0, 0), 24, 24, 0.5, synth_opts());
    Capture conf = synth_confocal({{kTarget, 1.0}}, 24, 24, 0.5, synth_opts());
    struct Case {
        const char* method;
        const Capture* c;
    };
    for (Case k : {Case{"rsd", &single}, Case{"rsd-photo", &conf}, Case{"rsd", &conf}}) {
        Params p = params(k.method);
        Volume a = find_method(k.method).run(*k.c, p), b = find_method(k.method).run(*k.c, p);
        REQUIRE(a.data.size() == b.data.size());
        std::size_t differ = 0;
        for (std::size_t i = 0; i < a.data.size(); ++i) differ += a.data[i] != b.data[i];
        INFO(k.method << (k.c == &single ? " single-laser" : " confocal"));
        CHECK(differ == 0);
    }
}

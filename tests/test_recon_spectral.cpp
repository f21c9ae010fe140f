// The spectral RSD engine (rsd_spectral.h, rsd_synthesis.h, rsd_fields.h) against direct sums, as
// FINUFFT checks every fast path against the slow sum it replaces.
//
// Two kinds of comparison:
//  - the fast paths against a double-precision evaluation of the same band-limited sum (the same
//    transfer function, the same band-limit decisions): these differ by float32 rounding only. A
//    float FFT of N points has a relative l2 error of order eps log2 N (eps = 6e-8), the
//    recurrence exp(i (j+1) dz kz) = exp(i j dz kz) exp(i dz kz) adds about 3 eps per plane, so we
//    allow 50 eps log2 N + 30 eps n_planes: 50x and 10x the scales, so a wrong index, sign, scale,
//    phase origin or plane (errors of order 1) cannot pass;
//  - the band-limited transfer function against the direct sum of Eq. 3.5 (the thesis's sampled
//    kernel): two discretisations of the same RSD integral that differ near the propagation
//    circle and at the kernel window's edge, by an amount that shrinks as the wall grows. There the
//    test is physical: the difference falls with the wall's sample count, and the focus of a point
//    source is the same.
#include <catch2/catch.hpp>

#include <cmath>
#include <complex>
#include <cstdio>
#include <random>

#include "core/units.h"
#include "field_compare.h"
#include "recon/fast_math.h"
#include "recon/method.h"
#include "recon/rsd/phasor.h"
#include "recon/rsd/rsd_fields.h"
#include "recon/rsd/rsd_kernel.h"
#include "recon/rsd/rsd_spectral.h"
#include "recon/rsd/rsd_synthesis.h"
#include "recon/synthetic.h"
#include "test_captures.h"

using namespace nlos;
using namespace nlos::recon;
using nlos::test::random_field;
using nlos::test::rel_l2;

namespace {

constexpr double kEps = 6e-8;

double tolerance(double n_fft, double planes) { return 50 * kEps * std::log2(n_fft) + 30 * kEps * planes; }

Wavefronts wavefronts(std::vector<double> omega, std::size_t npoints, unsigned seed) {
    Wavefronts w;
    w.npoints = npoints;
    w.band.omega = std::move(omega);
    w.band.weight.assign(w.band.omega.size(), 1.0f);
    for (std::size_t f = 0; f < w.band.omega.size(); ++f) w.band.rows.push_back(f);
    auto u = random_field(w.band.omega.size() * npoints, seed);
    w.data = FftBuffer(u.size());
    std::copy(u.begin(), u.end(), w.data.data());
    return w;
}

// Output positions of an equal-sampling geometry in the plane's coordinates.
std::vector<double> axis_positions(std::size_t n, long offset, double d) {
    std::vector<double> x(n);
    for (std::size_t i = 0; i < n; ++i) x[i] = (static_cast<double>(i) + offset) * d;
    return x;
}

}  // namespace

TEST_CASE("fast sincos agrees with libm to float rounding", "[spectral]") {
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-2e4, 2e4);
    double ed = 0, ef = 0;
    for (int i = 0; i < 200000; ++i) {
        double x = i < 8 ? (i - 4) * 0.785398163397448 : u(rng), c, s;
        float cf, sf;
        sincos_d(x, c, s);
        sincos_f(x, cf, sf);
        ed = std::max({ed, std::abs(c - std::cos(x)), std::abs(s - std::sin(x))});
        ef = std::max({ef, std::abs(cf - std::cos(x)), std::abs(sf - std::sin(x))});
    }
    std::printf("sincos_d max error %.3g, sincos_f %.3g\n", ed, ef);
    // The double polynomials truncate below 2e-12 (the reduction by pi/2 loses |x| 1e-16 at most);
    // the float ones round the reduced argument to float (|r| <= pi/4: 5e-8) and evaluate in float
    // (a few ulps of 1, 6e-8 each): 3 ulps = 1.8e-7 bounds both.
    CHECK(ed < 1e-11);
    CHECK(ef < 1.8e-7);
}

TEST_CASE("vector band-limit decisions equal the scalar rule", "[spectral]") {
    OffsetWindow w{-0.31, 0.27, -0.22, 0.35};
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> kap(-300, 300), kk(50, 400);
    for (KernelKind kind : {KernelKind::Rsd, KernelKind::Fresnel}) {
        std::size_t n = 4096, mismatches = 0, active = 0;
        std::vector<double> k(n), ky(n), kz(n);
        std::vector<int> lo(n), len(n);
        double kx = kap(rng);
        for (std::size_t i = 0; i < n; ++i) {
            k[i] = kk(rng);
            ky[i] = i % 97 == 0 ? 0.0 : kap(rng);
        }
        term_planes(kind, k.data(), kx, ky.data(), n, w, 0.05, 0.013, 90, kz.data(), lo.data(), len.data());
        for (std::size_t i = 0; i < n; ++i) {
            TfTerm t = tf_term(kind, kx, ky[i], k[i], w);
            PlaneRange r = active_planes(t, 0.05, 0.013, 90);
            bool on = r.hi >= r.lo;
            active += on;
            if (on != (lo[i] != kInactivePlane) || (on && (r.lo != lo[i] || r.hi != lo[i] + len[i])) ||
                (t.amp > 0 && kz[i] != t.kz))
                ++mismatches;
        }
        std::printf("decisions (%s): %zu of %zu active, %zu mismatches\n", kind == KernelKind::Rsd ? "rsd" : "fresnel",
                    active, n, mismatches);
        CHECK(mismatches == 0);
        CHECK(active > n / 10);
    }
}

TEST_CASE("per-frequency fields equal the double-precision band-limited sum", "[spectral]") {
    for (KernelKind kind : {KernelKind::Rsd, KernelKind::Fresnel}) {
        const PlaneGeometry g = test::shifted_window_geometry();
        SpectralPlane sp = SpectralPlane::equal(g, kind);
        auto out = make_equal_output(sp, g);
        // Three frequencies, k up to twice the lattice's Nyquist (confocal data doubles k).
        Wavefronts w = wavefronts({150.0, 210.0, 260.0}, g.nx_in * g.ny_in, 7);
        const double z0 = 0.02, dz = 0.037, kf = 2.0;
        const std::size_t nz = 7;
        FieldPropagator fp(sp, *out, w.band.omega, kf, z0, dz, nz);
        fp.load(w);
        std::vector<std::vector<cfloat>> got(3 * nz);
        auto sink = [&](std::size_t f, std::size_t j, const cfloat* u, std::size_t) {
            got[f * nz + j].assign(u, u + g.nx_out * g.ny_out);
        };
        fp.run(0, 3, sink);  // two runs: the state carries over
        fp.run(3, nz, sink);
        auto xs = axis_positions(g.nx_out, g.ox, g.dx), ys = axis_positions(g.ny_out, g.oy, g.dy);
        double worst = 0;
        for (std::size_t f = 0; f < 3; ++f)
            for (std::size_t j = 0; j < nz; ++j) {
                auto ref =
                    spectral_propagate_reference(sp, &w.data[f * w.npoints], kf * w.band.omega[f], z0, dz, j, xs, ys);
                worst = std::max(worst, rel_l2(got[f * nz + j], ref));
            }
        double tol = tolerance(double(sp.plane()), nz);
        std::printf("fields (%s): worst rel l2 %.3g (tol %.3g), padded %zux%zu\n",
                    kind == KernelKind::Rsd ? "rsd" : "fresnel", worst, tol, sp.mx(), sp.my());
        CHECK(worst < tol);
    }
}

TEST_CASE("the confocal spectral sum equals the double-precision band-limited sum", "[spectral]") {
    for (KernelKind kind : {KernelKind::Rsd, KernelKind::Fresnel}) {
        PlaneGeometry g;
        g.nx_in = g.nx_out = 14;
        g.ny_in = g.ny_out = 11;  // 11: a lane group that is not full
        g.dx = 0.01;
        g.dy = 0.011;
        SpectralPlane sp = SpectralPlane::equal(g, kind);
        std::vector<double> omega;
        for (int f = 0; f < 9; ++f) omega.push_back(90.0 + 17.0 * f);  // 9: a chunk of 4 that is not full
        Wavefronts w = wavefronts(omega, g.nx_in * g.ny_in, 9);
        const double z0 = 0.03, dz = 0.021;
        const std::size_t nz = 12;
        GatedSynthesis syn(sp, omega, 2.0);
        syn.load(w);
        std::vector<cfloat> S(nz * sp.plane());
        syn.synthesize(z0, dz, 0, 5, S.data());  // two runs of planes, as the driver splits them
        syn.synthesize(z0, dz, 5, nz, S.data() + 5 * sp.plane());
        double worst = 0;
        for (std::size_t j : {0, 4, 5, 11}) {
            const std::size_t ja = j < 5 ? 0 : 5;
            auto ref = gated_spectrum_reference(sp, w, 2.0, z0 + ja * dz, dz, j - ja);
            std::vector<cfloat> plane(S.begin() + j * sp.plane(), S.begin() + (j + 1) * sp.plane());
            worst = std::max(worst, rel_l2(plane, ref));
        }
        double tol = tolerance(double(sp.plane()), 7) * std::sqrt(omega.size());
        std::printf("spectral sum (%s): worst rel l2 %.3g (tol %.3g)\n", kind == KernelKind::Rsd ? "rsd" : "fresnel",
                    worst, tol);
        CHECK(worst < tol);
    }
}

TEST_CASE("scaled (perspective) outputs equal the double-precision band-limited sum", "[spectral]") {
    // A wall of 12 x 10 samples and outputs on a grid 1.0x and 1.7x as wide, centred off the wall's centre.
    const std::size_t nx = 12, ny = 10, nxo = 9, nyo = 8;
    const double dx = 0.01, dy = 0.012, cx = 0.07, cy = 0.045;
    std::vector<double> spacing = {0.01, 0.017};
    OffsetWindow w{cx - (nxo / 2) * 0.017 - (nx - 0.5) * dx, cx + (nxo / 2) * 0.017 + 0.5 * dx,
                   cy - (nyo / 2) * 0.017 - (ny - 0.5) * dy, cy + (nyo / 2) * 0.017 + 0.5 * dy};
    SpectralPlane sp(nx, ny, dx, dy, next_fast_size(40), next_fast_size(40), w, KernelKind::Rsd);
    auto out = make_scaled_output(sp, nxo, nyo, cx, cy, spacing);
    Wavefronts wf = wavefronts({180.0}, nx * ny, 13);
    FieldPropagator fp(sp, *out, wf.band.omega, 1.0, 0.2, 0.05, 2);
    fp.load(wf);
    double worst = 0;
    fp.run(0, 2, [&](std::size_t, std::size_t j, const cfloat* u, std::size_t) {
        std::vector<double> xs(nxo), ys(nyo);
        for (std::size_t i = 0; i < nxo; ++i) xs[i] = cx + (double(i) - double(nxo / 2)) * spacing[j];
        for (std::size_t i = 0; i < nyo; ++i) ys[i] = cy + (double(i) - double(nyo / 2)) * spacing[j];
        auto ref = spectral_propagate_reference(sp, wf.data.data(), 180.0, 0.2, 0.05, j, xs, ys);
        std::vector<cfloat> got(u, u + nxo * nyo);
        worst = std::max(worst, rel_l2(got, ref));
    });
    double tol = tolerance(4.0 * sp.plane(), 2);
    std::printf("scaled outputs: worst rel l2 %.3g (tol %.3g)\n", worst, tol);
    CHECK(worst < tol);
}

// The band-limited transfer function and the thesis's sampled kernel (Eq. 3.5) discretise the same
// RSD integral over the wall. The wavefront of a point source p (u = exp(-i k r) / r on the wall,
// the conjugate of what p radiates) refocuses at p; there the direct sum is sum dA / r^2 (the
// phases cancel exactly), a Riemann sum of the smooth wall integral, and the band-limited result is
// the same integral of the band-limited interpolant of u. The two must agree at the focus within
// the interpolant's ringing at the wall's edges, a fraction of order (edge samples) / (wall
// samples) that shrinks as the sample count grows; over the whole plane they must converge.
// Measured: focus 6.6%, 0.32%, 0.41% and plane l2 11.6%, 7.6%, 4.8% at 24, 48, 96 samples.
TEST_CASE("the band-limited transfer function converges to the direct sum of Eq. 3.5", "[spectral]") {
    const double wall = 1.0, lambda_factor = 4.0;
    double prev_l2 = 1e9;
    for (std::size_t n : {24, 48, 96}) {
        PlaneGeometry g;
        g.nx_in = g.ny_in = g.nx_out = g.ny_out = n;
        g.dx = g.dy = wall / n;
        SpectralPlane sp = SpectralPlane::equal(g, KernelKind::Rsd);
        auto out = make_equal_output(sp, g);
        const double k = 2 * kPi / (lambda_factor * g.dx);
        const Vec3 p(0.1 * wall, -0.05 * wall, 0.6 * wall);
        std::vector<cfloat> u(n * n);
        for (std::size_t a = 0; a < n; ++a)
            for (std::size_t b = 0; b < n; ++b) {
                double r = length(Vec3(a * g.dx, b * g.dy, 0) - Vec3(p.x + wall / 2, p.y + wall / 2, p.z));
                u[a * n + b] = static_cast<cfloat>(std::polar(1.0 / r, -k * r));
            }
        Wavefronts w;
        w.npoints = n * n;
        w.band.omega = {k};
        w.band.weight = {1.0f};
        w.band.rows = {0};
        w.data = FftBuffer(u.size());
        std::copy(u.begin(), u.end(), w.data.data());
        FieldPropagator fp(sp, *out, {k}, 1.0, p.z, 1.0, 1);
        fp.load(w);
        std::vector<cfloat> got;
        fp.run(0, 1, [&](std::size_t, std::size_t, const cfloat* f, std::size_t) { got.assign(f, f + n * n); });
        auto ref = rsd_direct(g, KernelKind::Rsd, u.data(), k, p.z);
        const std::size_t ia = static_cast<std::size_t>(std::lround((p.x + wall / 2) / g.dx)),
                          ib = static_cast<std::size_t>(std::lround((p.y + wall / 2) / g.dy));
        // The focus: the brightest sample of each, and its value.
        std::size_t best = 0, best_ref = 0;
        for (std::size_t i = 0; i < n * n; ++i) {
            if (std::abs(got[i]) > std::abs(got[best])) best = i;
            if (std::abs(ref[i]) > std::abs(ref[best_ref])) best_ref = i;
        }
        double focus = std::abs(std::abs(got[ia * n + ib]) / std::abs(ref[ia * n + ib]) - 1), l2 = rel_l2(got, ref);
        std::printf("band limit vs Eq. 3.5, %zu^2 wall: focus %.4f, plane rel l2 %.4f, peaks at %zu / %zu\n", n, focus,
                    l2, best, best_ref);
        CHECK(best == best_ref);
        CHECK(best == ia * n + ib);
        // Ringing of edge width w samples over n: O(w / n) at the focus, O(sqrt(w / n)) in l2 over
        // the plane, so the l2 difference falls by 1/sqrt(2) per doubling (0.8 allows for the
        // constant's variation); at the focus 1% once the wall has 48 samples (w = 4: 8%, 24 samples).
        if (n >= 48) CHECK(focus < 0.01);
        CHECK(l2 < 0.8 * prev_l2);
        prev_l2 = l2;
    }
}

// The cameras end to end against the same band-limited propagation evaluated directly in double
// precision, per frequency and plane (spectral_propagate_reference), then combined as each camera's
// equation says: confocal time-gated |sum_f u_f| (Eq. 2.20, wavenumber 2 Omega), single laser
// |sum_f u_f exp(i Omega_f |x_v - x_ls|)| (Eq. 2.16), photography sum_f |u_f|^2 / (dOmega / 2 pi).
// The volume's z range keeps the whole capture in the driver's time window, so both sides use the
// same wavefronts. Float32 tolerance as above, with the sum over the band's frequencies.
TEST_CASE("rsd cameras equal their equations evaluated directly", "[spectral]") {
    const SynthOptions so = test::synth_options(200, 0.006);
    const Vec3 target(0.03, -0.04, 0.45), laser(0.06, 0.0, 0.0);
    Capture conf = synth_confocal({{target, 1.0}}, 12, 12, 0.5, so);
    Capture single = synth_single_laser({{target, 1.0}}, laser, 12, 12, 0.5, so);
    struct Case {
        const char* method;
        const Capture* c;
        int kind;  // 0 gated confocal, 1 gated single laser, 2 photo (confocal)
    };
    for (Case k : {Case{"rsd", &conf, 0}, Case{"rsd", &single, 1}, Case{"rsd-photo", &conf, 2}}) {
        const Capture& c = *k.c;
        Params p;
        p.method = k.method;
        p.quiet = true;
        p.volume.z_min = 0.35;
        p.volume.z_max = 0.55;
        p.volume.nz = 5;
        Volume v = find_method(k.method).run(c, p);
        PhasorPulse pulse = make_pulse(c, p);
        Wavefronts w = make_wavefronts(c, 0, pulse, p.spectrum_threshold);
        REQUIRE(v.info["frequencies"].get<std::size_t>() == w.band.size());
        PlaneGeometry g;
        g.nx_in = g.nx_out = 12;
        g.ny_in = g.ny_out = 12;
        g.dx = v.x[1] - v.x[0];
        g.dy = v.y[1] - v.y[0];
        SpectralPlane sp = SpectralPlane::equal(g, KernelKind::Rsd);
        auto xs = axis_positions(12, 0, g.dx), ys = axis_positions(12, 0, g.dy);
        const double kf = k.kind == 1 ? 1.0 : 2.0, dz = v.z[1] - v.z[0];
        std::vector<double> ref(v.data.size(), 0.0);
        for (std::size_t j = 0; j < v.nz(); ++j) {
            std::vector<std::complex<double>> sum(144, 0.0);
            std::vector<double> power(144, 0.0);
            for (std::size_t f = 0; f < w.band.size(); ++f) {
                auto u = spectral_propagate_reference(sp, &w.data[f * w.npoints], kf * w.band.omega[f], v.z[0], dz, j,
                                                      xs, ys);
                for (std::size_t q = 0; q < 144; ++q) {
                    const std::size_t i = q / 12, jj = q % 12;
                    double t = length(Vec3(v.x[i], v.y[jj], v.z[j]) - laser);
                    sum[q] += k.kind == 1 ? u[q] * std::polar(1.0, w.band.omega[f] * t) : u[q];
                    power[q] += std::norm(u[q]);
                }
            }
            for (std::size_t q = 0; q < 144; ++q)
                ref[q * v.nz() + j] = k.kind == 2 ? power[q] / w.quadrature : std::abs(sum[q]);
        }
        double tol = tolerance(double(sp.plane()), v.nz()) * std::sqrt(double(w.band.size()));
        double e = rel_l2(v.data, ref);
        std::printf("%s (%s) against its equation: rel l2 %.3g (tol %.3g), %zu frequencies\n", k.method,
                    k.kind == 1 ? "single laser" : "confocal", e, tol, w.band.size());
        CHECK(e < tol);
    }
}

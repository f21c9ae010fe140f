// The FFT-based RSD steps against direct summation (FINUFFT's habit: every fast transform is
// checked against the slow sum it replaces, with a tolerance per precision).
//
// Tolerance: the fast paths run in float32 (eps = 6e-8). A float FFT of N points has a relative
// l2 error of order eps * log2(N) (each of the log2 N butterfly stages adds O(eps)); the
// convolution chains three such transforms and a float product, and the inputs are rounded to
// float once. We allow 50 * eps * log2(N_total), about 4e-5 for the grids below: 50x the bound's
// scale, so a wrong index, sign, scale or wrap (errors of order 1) cannot pass.
#include <catch2/catch.hpp>

#include <cmath>
#include <complex>
#include <cstdio>
#include <random>

#include "core/units.h"
#include "recon/rsd_engine.h"
#include "recon/rsd_kernel.h"
#include "recon/rsd_scaled_fft.h"

using namespace nlos;
using namespace nlos::recon;

namespace {

std::vector<cfloat> random_field(std::size_t n, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<float> g(0.0f, 1.0f);
    std::vector<cfloat> u(n);
    for (auto& v : u) v = {g(rng), g(rng)};
    return u;
}

template <class A>
double rel_l2(const A& fast, const std::vector<std::complex<double>>& ref) {
    double num = 0, den = 0;
    for (std::size_t i = 0; i < ref.size(); ++i) {
        num += std::norm(std::complex<double>(fast[i]) - ref[i]);
        den += std::norm(ref[i]);
    }
    return std::sqrt(num / den);
}

double tolerance(double n_total) { return 50 * 6e-8 * std::log2(n_total); }

}  // namespace

TEST_CASE("RSD FFT convolution equals the direct sum of Eq. 3.5 (2.14)", "[rsd]") {
    for (KernelKind kind : {KernelKind::Rsd, KernelKind::Fresnel}) {
        PlaneGeometry g;
        g.nx_in = 12; g.ny_in = 10; g.nx_out = 9; g.ny_out = 11;
        g.ox = 2; g.oy = -3;  // an output window shifted against the wall lattice
        g.dx = 0.01; g.dy = 0.012;
        RsdPropagator p(g, kind, 1);
        auto u1 = random_field(g.nx_in * g.ny_in, 7);
        for (double z : {0.05, 0.4}) {
            double k = 2 * kPi / 0.04;
            std::vector<cfloat> u2(g.nx_out * g.ny_out);
            p.propagate(u1.data(), k, z, u2.data());
            auto ref = rsd_direct(g, kind, u1.data(), k, z);
            double e = rel_l2(u2, ref), tol = tolerance(double(p.plane()));
            std::printf("rsd conv (%s, z=%.2f): rel l2 %.3g (tol %.3g), padded %zux%zu\n",
                        kind == KernelKind::Rsd ? "rsd" : "fresnel", z, e, tol, p.mx(), p.my());
            CHECK(e < tol);
        }
    }
}

TEST_CASE("Kernel table stepped across frequencies equals direct sampling", "[rsd]") {
    PlaneGeometry g;
    g.nx_in = 16; g.ny_in = 16; g.nx_out = 16; g.ny_out = 16; g.dx = g.dy = 0.01;
    RsdPropagator p(g, KernelKind::Rsd, 1);
    KernelTable t(p, 0.7);
    double k0 = 100, dk = 1.3;
    t.set(k0);
    t.set_step(dk);
    for (int i = 0; i < 120; ++i) t.advance();
    std::vector<cfloat> a(p.plane()), b(p.plane());
    t.scatter(a.data());
    p.sample_kernel(k0 + 120 * dk, 0.7, b.data());
    std::vector<std::complex<double>> ref(b.begin(), b.end());
    // 120 double-precision complex products (error ~1e-14) then one float rounding (6e-8).
    CHECK(rel_l2(a, ref) < 1e-6);
}

TEST_CASE("Chirp scaled DFT equals the direct sum of Eq. 3.9", "[rsd]") {
    for (auto [mx, my, ax, ay] : {std::tuple<std::size_t, std::size_t, double, double>{12, 9, 0.7, 1.3},
                                  {16, 16, 1.0, 1.0}, {15, 8, 0.5, 0.8}}) {
        ScaledDft2 s(mx, my);
        auto w = s.make_work();
        auto u = random_field(mx * my, 3);
        std::vector<cfloat> out(mx * my);
        s.apply(ax, ay, u.data(), out.data(), w);
        auto ref = scaled_dft2_direct(u, mx, my, ax, ay);
        double e = rel_l2(out, ref), tol = tolerance(4.0 * mx * my);
        std::printf("scaled dft %zux%zu (a=%.2f,%.2f): rel l2 %.3g (tol %.3g)\n", mx, my, ax, ay, e, tol);
        CHECK(e < tol);
    }
    // 1D reference agrees with the 2D one on a single row (my = 1 makes the y transform trivial).
    auto u = random_field(10, 5);
    auto r1 = scaled_dft_direct(u, 0.6);
    auto r2 = scaled_dft2_direct(u, 10, 1, 0.6, 1.0);
    CHECK(rel_l2(r1, r2) < 1e-12);
}

// Eq. 3.10 is exact only for a kernel band-limited on the delta_out grid. The sampled RSD kernel is
// not quite (its 1/r envelope, and the kink of its periodic extension at +-M/2), so the scaled-DFT
// route interpolates the kernel with an error that depends on the samples per wavelength at
// delta_out: measured 0.1-2% for lambda / delta_out >= 2.5, growing to 10-50% near 1 (aliasing).
// At scale 1 (delta_out = delta_in) the route is exact to float precision, and is held to the
// FFT tolerance above; at lambda / delta_out = 2.5 (scale 1.6, lambda = 4 delta_in) we allow 3%.
TEST_CASE("Perspective (fractional sampling) propagation equals the direct sum of Eq. 3.4", "[rsd]") {
    PerspectiveGeometry g;
    g.nx_in = 16; g.ny_in = 14; g.nx_out = 12; g.ny_out = 13;
    g.dx_in = 0.01; g.dy_in = 0.01; g.voxel = 0.01;
    g.cx = 0.013; g.cy = -0.02;
    g.min_scale = 1.0; g.max_scale = 2.0;
    auto u1 = random_field(g.nx_in * g.ny_in, 11);
    for (double scale : {1.0, 1.6}) {
        double k = 2 * kPi / 0.04, z = 0.5;
        auto fast = perspective_propagate(g, KernelKind::Rsd, u1, k, z, scale);
        auto ref = perspective_direct(g, KernelKind::Rsd, u1, k, z, scale);
        double e = rel_l2(fast, ref);
        std::printf("perspective (scale %.2f): rel l2 %.3g\n", scale, e);
        CHECK(e < (scale == 1.0 ? tolerance(4.0 * 64 * 64) : 3e-2));
    }
}

TEST_CASE("Even-kernel (half-grid) path equals the full 2D FFT path", "[rsd]") {
    for (std::size_t n : {12, 13}) {  // even and odd padded sizes
        PlaneGeometry g;
        g.nx_in = g.nx_out = n; g.ny_in = g.ny_out = n + 3;
        g.dx = 0.01; g.dy = 0.011;
        Wavefronts w;
        w.npoints = g.nx_in * g.ny_in;
        w.band.uniform = true;
        w.band.d_omega = 3.0;
        for (int f = 0; f < 5; ++f) {
            w.band.omega.push_back(150.0 + 3.0 * f);
            w.band.weight.push_back(1.0f);
            w.band.rows.push_back(f);
        }
        w.data = random_field(5 * w.npoints, 21);
        auto fast = make_rsd_engine(g, KernelKind::Rsd, 2, true), full = make_rsd_engine(g, KernelKind::Rsd, 2, false);
        fast->load(w);
        full->load(w);
        auto wf = fast->make_work(), wu = full->make_work();
        // Compared on the output window: the propagated fields, per frequency and summed.
        const std::size_t nout = g.nx_out * g.ny_out;
        for (bool summed : {false, true}) {
            fast->begin_plane(0.3, 1.0, 2.0, *wf);
            full->begin_plane(0.3, 1.0, 2.0, *wu);
            wf->acc.zero();
            wu->acc.zero();
            std::vector<std::complex<double>> ref;
            std::vector<cfloat> got;
            std::vector<cfloat> a(nout), b(nout);
            for (std::size_t f0 = 0; f0 < 5; f0 += 2) {
                std::size_t nb = std::min<std::size_t>(2, 5 - f0);
                fast->products(f0, nb, *wf, summed ? wf->acc.data() : nullptr);
                full->products(f0, nb, *wu, summed ? wu->acc.data() : nullptr);
                if (summed) continue;
                fast->inverse_batch(*wf);
                full->inverse_batch(*wu);
                for (std::size_t k = 0; k < nb; ++k) {
                    fast->crop(wf->batch.data() + k * fast->plane(), a.data());
                    full->crop(wu->batch.data() + k * full->plane(), b.data());
                    got.insert(got.end(), a.begin(), a.end());
                    ref.insert(ref.end(), b.begin(), b.end());
                }
            }
            if (summed) {
                fast->inverse_one(*wf);
                full->inverse_one(*wu);
                fast->crop(wf->acc.data(), a.data());
                full->crop(wu->acc.data(), b.data());
                got.assign(a.begin(), a.end());
                ref.assign(b.begin(), b.end());
            }
            double e = rel_l2(got, ref);
            std::printf("even-kernel path (n=%zu, %s): rel l2 %.3g\n", n, summed ? "summed" : "per frequency", e);
            CHECK(e < tolerance(double(full->plane())));
        }
    }
}

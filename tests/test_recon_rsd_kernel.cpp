// The thesis's sampled-kernel RSD convolution (Sec. 3.3, the spectral engine's reference) against
// direct summation (FINUFFT's habit: every fast transform is checked against the slow sum it
// replaces, with a tolerance per precision).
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
#include "field_compare.h"
#include "recon/rsd/rsd_kernel.h"

using namespace nlos;
using namespace nlos::recon;
using nlos::test::random_field;
using nlos::test::rel_l2;

namespace {

double tolerance(double n_total) { return 50 * 6e-8 * std::log2(n_total); }

}  // namespace

TEST_CASE("RSD FFT convolution equals the direct sum of Eq. 3.5 (2.14)", "[rsd]") {
    for (KernelKind kind : {KernelKind::Rsd, KernelKind::Fresnel}) {
        const PlaneGeometry g = test::shifted_window_geometry();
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

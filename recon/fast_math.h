// Array kernels for the spectral RSD engine's hot loops, written so GCC vectorises them (nlos_recon
// is compiled with -O3; no fast-math), with clones for AVX2/FMA and AVX-512 picked at load time
// (NLOS_CLONES: GCC's target_clones, so the binaries stay portable x86-64). A clone may contract
// a * b + c into one FMA, so two machines can differ in the last bits; one machine always picks the
// same clone, so results stay deterministic for a fixed planner and thread count.
#pragma once
#include <cmath>
#include <cstddef>

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(NLOS_NO_CLONES)
#define NLOS_CLONES __attribute__((target_clones("default", "arch=x86-64-v3", "arch=x86-64-v4")))
#else
#define NLOS_CLONES
#endif

namespace nlos::recon {

// cos and sin of a double-precision phase (any magnitude up to ~1e9 rad), to float precision:
// Cody-Waite reduction by pi/2 in double, then Taylor polynomials of degree 13 / 14 on
// [-pi/4, pi/4] (truncation below 2e-12), so the error is float rounding: |error| <= 6e-8
// (tests/test_recon_spectral.cpp checks it against libm). Inline so callers' loops vectorise.
inline void sincos_d(double x, double& c, double& s) {
    const double q = std::nearbyint(x * 0.63661977236758134308);
    double r = x - q * 1.57079632679489655800e+00;
    r -= q * 6.12323399573676603587e-17;
    const long iq = static_cast<long>(q);
    const double r2 = r * r;
    const double sn =
        r + r * r2 *
                (-1.66666666666666666667e-01 +
                 r2 * (8.33333333333333333333e-03 +
                       r2 * (-1.98412698412698412698e-04 +
                             r2 * (2.75573192239858906526e-06 +
                                   r2 * (-2.50521083854417187751e-08 + r2 * 1.60590438368216145994e-10)))));
    const double cs =
        1.0 +
        r2 * (-0.5 + r2 * (4.16666666666666666667e-02 +
                           r2 * (-1.38888888888888888889e-03 +
                                 r2 * (2.48015873015873015873e-05 +
                                       r2 * (-2.75573192239858906526e-07 +
                                             r2 * (2.08767569878680989792e-09 + r2 * -1.14707455977297247139e-11))))));
    const bool swap = iq & 1;
    const double a = swap ? cs : sn, b = swap ? sn : cs;
    s = (iq & 2) ? -a : a;
    c = ((iq + 1) & 2) ? -b : b;
}

// The same to float precision at half the cost of the double polynomials: the reduction by pi/2 in
// double (so large phases lose nothing), then Cephes' single-precision minimax polynomials on
// [-pi/4, pi/4] (|error| <= 1.2e-7).
inline void sincos_f(double x, float& c, float& s) {
    const double q = std::nearbyint(x * 0.63661977236758134308);
    double rd = x - q * 1.57079632679489655800e+00;
    rd -= q * 6.12323399573676603587e-17;
    const long iq = static_cast<long>(q);
    const float r = static_cast<float>(rd), r2 = r * r;
    const float sn = r + r * r2 * (-1.6666654611e-1f + r2 * (8.3321608736e-3f + r2 * -1.9515295891e-4f));
    const float cs = 1.0f - 0.5f * r2 +
                     r2 * r2 * (4.166664568298827e-2f + r2 * (-1.388731625493765e-3f + r2 * 2.443315711809948e-5f));
    const bool swap = iq & 1;
    const float a = swap ? cs : sn, b = swap ? sn : cs;
    s = (iq & 2) ? -a : a;
    c = ((iq + 1) & 2) ? -b : b;
}

// c[i] + i s[i] = exp(i phase[i]).
NLOS_CLONES inline void sincos_array(const double* phase, float* c, float* s, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
        double cc, ss;
        sincos_d(phase[i], cc, ss);
        c[i] = static_cast<float>(cc);
        s[i] = static_cast<float>(ss);
    }
}

}  // namespace nlos::recon

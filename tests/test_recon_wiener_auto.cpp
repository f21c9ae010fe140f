// LCT's automatic Wiener term (recon/baselines/lct.h choose_wiener_alpha) on spectra whose signal and noise
// are known: Y_f = P_f X_f + N_f with complex Gaussian X (power S) and N (power sigma^2), and a
// light cone that passes almost nothing on a tenth of the frequencies.
//
// Statistics behind the tolerances. The noise estimate is the median of |Y_f|^2 over the 5 % of
// frequencies with the weakest |P_f|, over ln 2: |N_f|^2 is exponential, and the sample median of
// M exponential values of mean mu has variance 1 / (4 M f^2) = mu^2 / M (the density at the median
// ln2 mu is f = 1 / (2 mu)), a relative standard error of 1 / (ln2 sqrt(M)).
// The chosen alpha solves sum |Y|^2 (alpha / (|P|^2 + alpha))^2 = M_all sigma^2 on this one draw;
// its expectation, solved here independently on a log grid (sum (|P|^2 S + sigma^2) (...)^2), is
// off by the draw's relative error of those sums and of the noise estimate, which moves alpha by
// at most its own factor (the residual is convex in log alpha with slope <= 2).
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

#include "core/fft.h"
#include "recon/baselines/lct.h"

using namespace nlos;
using namespace nlos::recon;

namespace {

struct Draw {
    PaddedShape s;
    FftBuffer data, psf;
    std::vector<double> p2;  // |P_f|^2
};

// A half spectrum of px x py x (pn / 2 + 1) values: |P| uniform in [0.5, 1.5] with a random phase,
// except on every tenth frequency (the missing cone's stand-in) where it is 0.
Draw make_draw(double signal_power, double noise_power, unsigned seed) {
    Draw d;
    d.s.px = d.s.py = 16;
    d.s.pn = 128;
    d.s.nx = d.s.ny = 8;
    d.s.n = 64;
    const std::size_t n = d.s.half_padded();
    d.data = FftBuffer(n);
    d.psf = FftBuffer(n);
    d.p2.resize(n);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> mag(0.5, 1.5), phase(0, 2 * 3.14159265358979323846);
    std::normal_distribution<double> g(0, 1);
    for (std::size_t i = 0; i < n; ++i) {
        const double a = i % 10 == 0 ? 0.0 : mag(rng);
        const std::complex<double> p = std::polar(a, phase(rng));
        const std::complex<double> x(g(rng) * std::sqrt(signal_power / 2), g(rng) * std::sqrt(signal_power / 2));
        const std::complex<double> e(g(rng) * std::sqrt(noise_power / 2), g(rng) * std::sqrt(noise_power / 2));
        d.psf[i] = cfloat(p);
        d.data[i] = cfloat(p * x + e);
        d.p2[i] = std::norm(std::complex<double>(d.psf[i]));
    }
    return d;
}

double weight(const PaddedShape& s, std::size_t i) {
    const std::size_t k = i % s.half();
    return (k == 0 || 2 * k == s.pn) ? 1.0 : 2.0;
}

// The alpha (relative to mean |P|^2) whose expected residual equals the expected noise energy.
double expected_alpha(const Draw& d, double signal_power, double noise_power) {
    double msum = 0, p2sum = 0;
    for (std::size_t i = 0; i < d.p2.size(); ++i) {
        msum += weight(d.s, i);
        p2sum += weight(d.s, i) * d.p2[i];
    }
    const double mean = p2sum / msum, target = noise_power * msum;
    double best = 0, best_gap = INFINITY;
    for (double la = std::log(1e-6); la < std::log(1e6); la += 1e-3) {
        const double a = std::exp(la) * mean;
        double r = 0;
        for (std::size_t i = 0; i < d.p2.size(); ++i) {
            const double f = a / (d.p2[i] + a);
            r += weight(d.s, i) * (d.p2[i] * signal_power + noise_power) * f * f;
        }
        if (std::abs(std::log(r / target)) < best_gap) {
            best_gap = std::abs(std::log(r / target));
            best = std::exp(la);
        }
    }
    return best;
}

}  // namespace

TEST_CASE("the automatic Wiener term estimates the noise and solves the discrepancy equation", "[recon][lct]") {
    const double S = 1.0;
    double previous = 0;
    for (double sigma2 : {0.01, 0.1, 1.0}) {
        CAPTURE(sigma2);
        const Draw d = make_draw(S, sigma2, 7);
        const WienerChoice w = choose_wiener_alpha(d.s, d.data, d.psf);
        // The weakest 5 %: 0.05 * 16 * 16 * 65 = 832 values (all on the zero frequencies, a tenth).
        const double m = 0.05 * d.s.half_padded();
        const double se = 1.0 / (std::log(2.0) * std::sqrt(m));
        CHECK(std::abs(w.noise_power / sigma2 - 1) < 4 * se);  // 4 standard errors: 0.2 relative
        CHECK(w.clipped.empty());
        const double expect = expected_alpha(d, S, sigma2);
        CHECK(std::abs(std::log(w.alpha / expect)) < 2 * 4 * se + 0.01);
        CHECK(w.alpha > previous);  // more noise, more regularisation
        previous = w.alpha;
    }
}

TEST_CASE("noise-free spectra get the smallest Wiener term, pure noise the largest", "[recon][lct]") {
    const Draw clean = make_draw(1.0, 0.0, 3);
    CHECK(choose_wiener_alpha(clean.s, clean.data, clean.psf).clipped == "low");
    const Draw noise = make_draw(0.0, 1.0, 5);
    const WienerChoice w = choose_wiener_alpha(noise.s, noise.data, noise.psf);
    // The residual reaches the noise's energy only as alpha / (|P|^2 + alpha) -> 1: alpha far above
    // |P|^2 ~ 1, or the top of the range when the estimate exceeds this draw's mean |N|^2. A 2-sigma
    // low estimate (7 %) still needs alpha / (1 + alpha) = 0.96, alpha ~ 27.
    CHECK((w.alpha > 10 || w.clipped == "high"));
    CHECK(w.noise_fraction > 0.8);  // the data are all noise (the estimate's own error aside)
}

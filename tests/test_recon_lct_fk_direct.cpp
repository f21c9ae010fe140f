// LCT's light-cone filter and f-k migration against their formulas evaluated directly: every
// FFT of the fast paths replaced by the plain DFT sum (in double), on a 4 x 3 x 16 cube whose
// padded domain is 8 x 6 x 32, so axis mix-ups, wrong pads, wraps, scales or filter terms show.
//
// Tolerances come from float rounding. An FFT in float of P points, evaluated in log2 P butterfly
// stages, each a rounded twiddle product and sum, errs per output by at most about
// 3 log2(P) eps times the sum of its inputs' magnitudes (every intermediate value is a partial
// sum bounded by that). The bounds below add that term for each transform a fast path runs, with
// the factor by which an error passes on to the output.
#include <catch2/catch.hpp>

#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "recon/baselines/fk.h"
#include "recon/baselines/lct.h"

using namespace nlos;
using namespace nlos::recon;

namespace {

using cd = std::complex<double>;
const double kEps = std::numeric_limits<float>::epsilon();
const double kTwoPi = 2 * 3.14159265358979323846;

// X[a][b][m] = sum_{x,y,k} v[x][y][k] e^{sign 2 pi i (a x / px + b y / py + m k / pn)} over the
// padded domain, layout PaddedShape::index, summed plainly (zeros skipped).
std::vector<cd> dft3(const PaddedShape& s, const std::vector<cd>& v, int sign) {
    auto table = [&](std::size_t n) {
        std::vector<cd> w(n);
        for (std::size_t j = 0; j < n; ++j) w[j] = std::polar(1.0, sign * kTwoPi * double(j) / double(n));
        return w;
    };
    const std::vector<cd> wx = table(s.px), wy = table(s.py), wt = table(s.pn);
    struct Term {
        std::size_t x, y, k;
        cd v;
    };
    std::vector<Term> terms;
    for (std::size_t x = 0; x < s.px; ++x)
        for (std::size_t y = 0; y < s.py; ++y)
            for (std::size_t k = 0; k < s.pn; ++k)
                if (v[s.index(x, y, k)] != 0.0) terms.push_back({x, y, k, v[s.index(x, y, k)]});
    std::vector<cd> out(s.padded());
    for (std::size_t a = 0; a < s.px; ++a)
        for (std::size_t b = 0; b < s.py; ++b)
            for (std::size_t m = 0; m < s.pn; ++m) {
                cd acc = 0;
                for (const Term& t : terms) acc += t.v * wx[a * t.x % s.px] * wy[b * t.y % s.py] * wt[m * t.k % s.pn];
                out[s.index(a, b, m)] = acc;
            }
    return out;
}

double sum_abs(const std::vector<cd>& v) {
    double a = 0;
    for (const cd& x : v) a += std::abs(x);
    return a;
}

// The light cone of lct.h on the padded domain: for wall offset (i, j), |i| < nx, |j| < ny (at
// i mod px, j mod py), the shift u - v = 4 (i^2 dx^2 + j^2 dy^2) in u bins of n dt^2, split
// linearly between bins floor(shift) and floor(shift) + 1, each kept when below n. Unit l2 norm
// over the domain, or (unit_l2 false) the taps as they are, summing to one per offset.
std::vector<cd> light_cone(const PaddedShape& s, bool unit_l2) {
    std::vector<cd> f(s.padded());
    const long nx = long(s.nx), ny = long(s.ny);
    for (long i = -(nx - 1); i < nx; ++i)
        for (long j = -(ny - 1); j < ny; ++j) {
            double shift = 4 * (i * s.dx * i * s.dx + j * s.dy * j * s.dy) / (double(s.n) * s.dt * s.dt);
            double k0 = std::floor(shift), frac = shift - k0;
            std::size_t x = std::size_t((i + long(s.px)) % long(s.px)), y = std::size_t((j + long(s.py)) % long(s.py));
            if (k0 < double(s.n)) f[s.index(x, y, std::size_t(k0))] += 1 - frac;
            if (k0 + 1 < double(s.n)) f[s.index(x, y, std::size_t(k0) + 1)] += frac;
        }
    if (unit_l2) {
        double l2 = 0;
        for (const cd& v : f) l2 += std::norm(v);
        for (cd& v : f) v /= std::sqrt(l2);
    }
    return f;
}

struct Reference {
    std::vector<cd> y;  // the filtered data on the padded domain
    double tol;         // bound on |fast - y| per value
};

// The filter of lct.h written out: y = IDFT(H DFT(x)) / P with F = DFT(light cone) and
// H = conj(F) / (|F|^2 + alpha) (wiener) or conj(F).
//
// Bound: with S_x = sum |x|, N_x = ||x||_2, S_f = sum |f| and H_max = max |H|. The data's
// transform errs by 3 log2(P) eps S_x per value, which reaches y (an average of P values) through
// |H| <= H_max. The PSF's errs by 3 log2(P) eps S_f per value and moves H by at most L times that
// (L = |dH/dF| + |dH/dF*|: 1 for conj(F), 1 / (|F|^2 + alpha) <= 1 / alpha for the Wiener filter),
// which reaches y through (1/P) sum |DFT(x)| <= N_x (Cauchy-Schwarz and Parseval). The inverse of
// H DFT(x) / P, whose inputs sum to at most H_max N_x likewise, adds 3 log2(P) eps H_max N_x.
// With the filter's few float operations: 4 log2(P) eps (H_max (S_x + N_x) + L S_f N_x).
Reference lct_direct(const PaddedShape& s, const std::vector<cd>& x, bool wiener, double alpha, bool unit_l2) {
    std::vector<cd> f = light_cone(s, unit_l2), F = dft3(s, f, -1), X = dft3(s, x, -1), G(s.padded());
    double h_max = 0, n_x = 0;
    for (std::size_t i = 0; i < s.padded(); ++i) {
        cd h = std::conj(F[i]);
        if (wiener) h /= std::norm(F[i]) + alpha;
        h_max = std::max(h_max, std::abs(h));
        G[i] = h * X[i] / double(s.padded());
        n_x += std::norm(x[i]);
    }
    n_x = std::sqrt(n_x);
    const double lip = wiener ? 1 / alpha : 1.0;
    const double tol = 4 * std::log2(double(s.padded())) * kEps * (h_max * (sum_abs(x) + n_x) + lip * sum_abs(f) * n_x);
    return {dft3(s, G, +1), tol};
}

PaddedShape small_shape() { return padded_shape(4, 3, 16, 0.1, 0.125, 0.075); }

// f(ix, iy, k) for every value of the (nx, ny, n) corner t fastest.
template <class F>
void for_corner(const PaddedShape& s, F f) {
    for (std::size_t ix = 0; ix < s.nx; ++ix)
        for (std::size_t iy = 0; iy < s.ny; ++iy)
            for (std::size_t k = 0; k < s.n; ++k) f(ix, iy, k);
}

// Data of the (nx, ny, n) corner, zero elsewhere: uniform in [0, 1) (real) or the unit square.
std::vector<cd> corner_data(const PaddedShape& s, bool complex, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0, 1);
    std::vector<cd> x(s.padded());
    for_corner(s, [&](std::size_t ix, std::size_t iy, std::size_t k) {
        float re = u(rng), im = complex ? u(rng) : 0.0f;
        x[s.index(ix, iy, k)] = cd(re, im);
    });
    return x;
}

}  // namespace

TEST_CASE("LCT's light-cone filter equals its formula summed directly", "[recon][lct]") {
    const PaddedShape s = small_shape();
    REQUIRE(s.px == 8);
    REQUIRE(s.py == 6);
    REQUIRE(s.pn == 32);
    struct Case {
        const char* what;
        bool complex, wiener, unit_l2;
        double alpha;
    };
    // lct (real, Wiener with the default snr 0.1), its backprojection (real, unit-sum taps),
    // pf-lct (complex, plain conj(F)), and the complex Wiener filter.
    for (const Case& c : {Case{"lct", false, true, true, 1 / 0.1}, Case{"lct bp", false, false, false, 0.0},
                          Case{"pf-lct", true, false, true, 0.0}, Case{"complex wiener", true, true, true, 0.5}}) {
        INFO(c.what);
        std::vector<cd> x = corner_data(s, c.complex, 3);
        nlohmann::json info;
        std::vector<cd> fast(s.padded());
        if (c.complex) {
            FftBuffer buf = big_buffer(s.padded());
            for (std::size_t i = 0; i < s.padded(); ++i) buf[i] = cfloat(float(x[i].real()), float(x[i].imag()));
            lct_filter(s, buf, c.wiener, c.alpha, info);
            for (std::size_t i = 0; i < s.padded(); ++i) fast[i] = buf[i];
        } else {
            FftBuffer buf = big_buffer(s.half_padded());
            float* r = reinterpret_cast<float*>(buf.data());
            for_corner(s, [&](std::size_t ix, std::size_t iy, std::size_t k) {
                r[s.rindex(ix, iy, k)] = float(x[s.index(ix, iy, k)].real());
            });
            lct_filter_real(s, buf, c.wiener, c.alpha, info, c.unit_l2);
            for_corner(s, [&](std::size_t ix, std::size_t iy, std::size_t k) {
                fast[s.index(ix, iy, k)] = r[s.rindex(ix, iy, k)];
            });
        }
        Reference ref = lct_direct(s, x, c.wiener, c.alpha, c.unit_l2);
        double err = 0, peak = 0;
        for_corner(s, [&](std::size_t ix, std::size_t iy, std::size_t k) {
            std::size_t i = s.index(ix, iy, k);
            err = std::max(err, std::abs(fast[i] - ref.y[i]));
            peak = std::max(peak, std::abs(ref.y[i]));
        });
        std::printf("%s: max error %.3g (bound %.3g), peak %.3g\n", c.what, err, ref.tol, peak);
        CHECK(peak > 100 * ref.tol);  // the bound is below 1% of the output: a wrong term shows
        CHECK(err <= ref.tol);
    }
}

TEST_CASE("f-k migration equals its Stolt-mapped spectrum summed directly", "[recon][fk]") {
    // A cube on the grid of small_shape(), its histograms uniform in [0, 1).
    const PaddedShape s = small_shape();
    const std::vector<cd> x = corner_data(s, false, 5);
    ConfocalCube cube;
    cube.nx = s.nx;
    cube.ny = s.ny;
    cube.nt = s.n;
    cube.data.resize(s.nx * s.ny * s.n);
    for_corner(s, [&](std::size_t ix, std::size_t iy, std::size_t k) {
        cube.column(ix, iy)[k] = float(x[s.index(ix, iy, k)].real());
    });
    cube.dx = s.dx;
    cube.dy = s.dy;
    cube.dt = s.dt;
    for (bool compensate : {true, false}) {
        INFO("compensate_falloff " << compensate);
        nlohmann::json info;
        NativeVolume nv = fk_reconstruct(cube, compensate, info);
        REQUIRE(nv.nx == cube.nx);
        REQUIRE(nv.ny == cube.ny);
        REQUIRE(nv.nz == cube.nt);
        // fk.h's field: samples at t_k = k dt (mean of the bins centred at (k -/+ 1/2) dt),
        // amplitude sqrt(max(0, tau)), times t_k when compensating, zero padded.
        std::vector<cd> p(s.padded());
        for_corner(s, [&](std::size_t ix, std::size_t iy, std::size_t k) {
            const float* col = cube.column(ix, iy);
            double tau = 0.5 * (col[k] + (k > 0 ? col[k - 1] : 0.0f));
            p[s.index(ix, iy, k)] = std::sqrt(std::max(tau, 0.0)) * (compensate ? k * s.dt : 1.0);
        });
        std::vector<cd> X = dft3(s, p, -1), S(s.padded());
        // Stolt: depth frequency q (0 < q < pn / 2) reads the temporal frequency
        // m = sqrt(q^2 + (pn dt / 2)^2 (fx^2 + fy^2)), fx = signed lateral index / (px dx), linearly
        // between floor(m) and floor(m) + 1, when m <= pn / 2 - 1, times the Jacobian q / m.
        const double top = double(s.pn / 2 - 1), c = 0.5 * double(s.pn) * s.dt;
        for (std::size_t a = 0; a < s.px; ++a)
            for (std::size_t b = 0; b < s.py; ++b) {
                double fx = (a < s.px / 2 ? double(a) : double(a) - double(s.px)) / (double(s.px) * s.dx);
                double fy = (b < s.py / 2 ? double(b) : double(b) - double(s.py)) / (double(s.py) * s.dy);
                for (std::size_t q = 1; q <= std::size_t(top); ++q) {
                    double m = std::sqrt(double(q * q) + c * c * (fx * fx + fy * fy));
                    if (m > top) continue;
                    std::size_t m0 = std::size_t(m);
                    double frac = m - double(m0);
                    cd v = (1 - frac) * X[s.index(a, b, m0)] + (frac > 0 ? frac * X[s.index(a, b, m0 + 1)] : 0.0);
                    S[s.index(a, b, q)] = v * (double(q) / m);
                }
            }
        std::vector<cd> psi = dft3(s, S, +1);
        // Bound on the amplitude z = psi / P, with A the sum of the field's magnitudes: the forward
        // transform errs by 3 log2(P) eps A per value, which Stolt passes on with weights summing to
        // at most 1 and z, a sum of P / 2 values over P, at most halves: 1.5 log2(P) eps A. The
        // inverse's inputs sum to at most (P / 2) A, so after the 1 / P it adds 1.5 log2(P) eps A
        // more. The float input, Stolt's and the scaling's roundings stay within the rest of
        // delta = 6 log2(P) eps A. The output |z|^2 then errs by at most delta (2 |z| + delta).
        const double delta = 6 * std::log2(double(s.padded())) * kEps * sum_abs(p);
        double worst = 0, peak = 0;
        for_corner(s, [&](std::size_t ix, std::size_t iy, std::size_t k) {
            double z = std::abs(psi[s.index(ix, iy, k)]) / double(s.padded());
            double fast = nv.data[(ix * s.ny + iy) * s.n + k];
            worst = std::max(worst, std::abs(fast - z * z) / (delta * (2 * z + delta)));
            peak = std::max(peak, z * z);
        });
        std::printf("fk (compensate %d): max error / bound %.3g, peak %.3g, delta %.3g\n", int(compensate), worst, peak,
                    delta);
        CHECK(peak > 100 * delta * (2 * std::sqrt(peak) + delta));  // below 1% of the peak, as above
        CHECK(worst <= 1.0);
    }
}

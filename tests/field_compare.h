// Helpers of the tests that hold a fast transform against its direct sum: random complex fields,
// the relative l2 difference of two arrays, and a plane geometry that exercises the windows.
#pragma once
#include <cmath>
#include <complex>
#include <cstddef>
#include <random>
#include <vector>

#include "recon/rsd/rsd_kernel.h"

namespace nlos::test {

// A 12 x 10 wall lattice of 1 cm x 1.2 cm and a 9 x 11 output window shifted by (2, -3) lattice
// steps against it.
inline recon::PlaneGeometry shifted_window_geometry() {
    recon::PlaneGeometry g;
    g.nx_in = 12;
    g.ny_in = 10;
    g.nx_out = 9;
    g.ny_out = 11;
    g.ox = 2;
    g.oy = -3;
    g.dx = 0.01;
    g.dy = 0.012;
    return g;
}

inline std::vector<std::complex<float>> random_field(std::size_t n, unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<float> g(0.0f, 1.0f);
    std::vector<std::complex<float>> u(n);
    for (auto& v : u) v = {g(rng), g(rng)};
    return u;
}

// ||fast - ref|| / ||ref|| over ref.size() entries (any element types convertible to complex<double>).
template <class A, class B>
double rel_l2(const A& fast, const B& ref) {
    double num = 0, den = 0;
    for (std::size_t i = 0; i < ref.size(); ++i) {
        num += std::norm(std::complex<double>(fast[i]) - std::complex<double>(ref[i]));
        den += std::norm(std::complex<double>(ref[i]));
    }
    return std::sqrt(num / den);
}

}  // namespace nlos::test

// Helpers of the tests that hold a fast transform against its direct sum: random complex fields
// and the relative l2 difference of two arrays.
#pragma once
#include <cmath>
#include <complex>
#include <cstddef>
#include <random>
#include <vector>

namespace nlos::test {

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

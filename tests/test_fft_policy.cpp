// The FFT planning policy (core/fft.h): plans made with the policy never disturb data already in
// their arrays (measurement happens on scratch arrays, or the plan comes from wisdom), they compute
// the DFT, and measured wisdom reaches the policy's file.
#include <catch2/catch.hpp>

#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <vector>

#include "core/fft.h"

using namespace nlos;

namespace {

std::vector<cfloat> test_data(std::size_t n, unsigned seed) {
    std::vector<cfloat> v(n);
    unsigned s = seed;
    for (auto& x : v) {
        s = s * 1664525u + 1013904223u;
        float a = static_cast<float>((s >> 8) % 2001) / 1000.0f - 1.0f;
        s = s * 1664525u + 1013904223u;
        float b = static_cast<float>((s >> 8) % 2001) / 1000.0f - 1.0f;
        x = cfloat(a, b);
    }
    return v;
}

// Direct 2D DFT in double, sign -1 (FFTW_FORWARD).
std::vector<std::complex<double>> dft2(const cfloat* x, int n0, int n1) {
    std::vector<std::complex<double>> X(static_cast<std::size_t>(n0) * n1);
    const double pi = std::acos(-1.0);
    for (int k0 = 0; k0 < n0; ++k0)
        for (int k1 = 0; k1 < n1; ++k1) {
            std::complex<double> s = 0;
            for (int j0 = 0; j0 < n0; ++j0)
                for (int j1 = 0; j1 < n1; ++j1)
                    s += std::complex<double>(x[j0 * n1 + j1]) *
                         std::polar(1.0, -2 * pi * (double(k0) * j0 / n0 + double(k1) * j1 / n1));
            X[k0 * n1 + k1] = s;
        }
    return X;
}

// Largest |a - b| over the largest |b|. Float32 FFT rounding grows like eps * log2(N) * ||x||
// (eps = 6e-8, log2(N) ~ 12 here): 1e-5 leaves a margin of ~10 over that bound.
double rel_err(const cfloat* a, const std::vector<std::complex<double>>& b) {
    double e = 0, m = 0;
    for (std::size_t i = 0; i < b.size(); ++i) {
        e = std::max(e, std::abs(std::complex<double>(a[i]) - b[i]));
        m = std::max(m, std::abs(b[i]));
    }
    return e / m;
}

// Empties FFTW's in-memory wisdom, so the next plan of any shape must be measured (the policy reads
// the wisdom file once per process, already done by then).
void forget_wisdom() {
    FftBuffer a(16);
    FftPlan warm({16}, 1, a.data(), a.data(), FFTW_FORWARD);  // makes sure the file was read already
    std::lock_guard<std::mutex> lock(fft_plan_mutex());
    fftwf_forget_wisdom();
}

}  // namespace

TEST_CASE("policy plans leave the data in their arrays untouched and compute the DFT", "[fft]") {
    const int n0 = 48, n1 = 40, howmany = 3;
    const std::size_t plane = static_cast<std::size_t>(n0) * n1;
    auto ref = test_data(howmany * plane, 7);
    forget_wisdom();

    SECTION("in place") {
        FftBuffer buf(howmany * plane);
        std::copy(ref.begin(), ref.end(), buf.data());
        FftPlan plan({n0, n1}, howmany, buf.data(), buf.data(), FFTW_FORWARD);
        for (std::size_t i = 0; i < ref.size(); ++i) REQUIRE(buf[i] == ref[i]);  // bitwise: planning wrote nothing
        plan.execute();
        for (int b = 0; b < howmany; ++b)
            CHECK(rel_err(buf.data() + b * plane, dft2(ref.data() + b * plane, n0, n1)) < 1e-5);
    }
    SECTION("out of place") {
        FftBuffer in(howmany * plane), out(howmany * plane);
        std::copy(ref.begin(), ref.end(), in.data());
        out.zero();
        FftPlan plan({n0, n1}, howmany, in.data(), out.data(), FFTW_FORWARD);
        for (std::size_t i = 0; i < ref.size(); ++i) REQUIRE(in[i] == ref[i]);
        plan.execute(in.data(), out.data());
        CHECK(rel_err(out.data() + plane, dft2(ref.data() + plane, n0, n1)) < 1e-5);
    }
}

TEST_CASE("raw plans on live data come from scratch-made wisdom, never from measuring the data", "[fft]") {
    const int n0 = 24, n1 = 20, n2 = 18;
    const std::size_t nc = static_cast<std::size_t>(n0) * n1 * (n2 / 2 + 1);
    FftBuffer buf(nc), scratch(nc);
    float* r = reinterpret_cast<float*>(buf.data());
    std::vector<float> ref(2 * nc);
    for (std::size_t i = 0; i < ref.size(); ++i) ref[i] = static_cast<float>(std::sin(0.37 * i));
    forget_wisdom();
    std::copy(ref.begin(), ref.end(), r);
    auto on = [&](FftBuffer& b) {
        return [&b, n0, n1, n2](unsigned flags) {
            float* x = reinterpret_cast<float*>(b.data());
            return fftwf_plan_dft_r2c_3d(n0, n1, n2, x, reinterpret_cast<fftwf_complex*>(b.data()), flags);
        };
    };
    FftPlan plan(fft_make_plan(1, false, on(buf), on(scratch)));
    REQUIRE(plan.valid());
    for (std::size_t i = 0; i < ref.size(); ++i) REQUIRE(r[i] == ref[i]);
}

TEST_CASE("measured wisdom is written to the policy's file", "[fft]") {
    const FftPolicy& pol = fft_policy();
    if (pol.planner == "estimate" || pol.wisdom_file.empty()) {
        WARN("planner 'estimate' or no wisdom file: nothing is measured or saved");
        return;
    }
    forget_wisdom();  // so the next plan is measured, and saved (merged into the file), again
    namespace fs = std::filesystem;
    std::error_code ec;
    const bool existed = fs::exists(pol.wisdom_file);
    const auto before = existed ? fs::last_write_time(pol.wisdom_file) : fs::file_time_type::min();
    FftBuffer a(30 * 22);
    FftPlan plan({30, 22}, 1, a.data(), a.data(), FFTW_BACKWARD, kFftPolicy | kFftArraysFree);
    REQUIRE(plan.valid());
    REQUIRE(fs::exists(pol.wisdom_file));
    CHECK(fs::last_write_time(pol.wisdom_file) > before);  // rewritten by this plan's measurement
    std::ifstream f(pol.wisdom_file);
    REQUIRE(f.good());
    std::string head;
    std::getline(f, head);
    CHECK(head.rfind("(fftw-3", 0) == 0);
}

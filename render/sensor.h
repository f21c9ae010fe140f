// Sensor model applied to the expected H: Gaussian timing jitter (the expected histogram of a
// jittered detector: H convolved with the jitter's density integrated over each bin), then
// Poisson photon counts for a photon budget per scan point plus dark counts and ambient light
// per bin. Seeded and repeatable: the noise of scan point p is a pure function of (seed, p).
#pragma once
#include <cstdint>
#include <vector>

namespace nlos::render {

struct SensorModel {
    double jitter_fwhm = 0;        // metres of path (0: none)
    double photons_per_point = 0;  // mean detected signal photons per scan point (0: expected H)
    double dark_counts_per_bin = 0;
    double ambient_per_bin = 0;
    std::uint64_t seed = 1;
    // > 0: use this counts-per-unit-H scale instead of deriving it from the budget (per-bounce
    // captures share the total's scale).
    double counts_per_unit_H = 0;
};

struct SensorResult {
    double counts_per_unit_H = 0;  // scale from H to expected signal counts (0: not counted)
};

// H: nt x spatial (time on axis 0, C order), bin width delta_t (metres). In place.
SensorResult apply_sensor_model(std::vector<float>& H, std::size_t nt, std::size_t spatial, double delta_t,
                                const SensorModel& m);

// The discrete kernel: weight of a bin offset k = integral of a Gaussian of std sigma_bins
// (in bins) over [k - 1/2, k + 1/2], truncated at 5 sigma and renormalised.
std::vector<double> jitter_kernel(double sigma_bins);

}  // namespace nlos::render

// Sensor model applied to the expected H: Gaussian timing jitter (the expected histogram of a
// jittered detector: H convolved with the jitter's density integrated over each bin), then
// Poisson photon counts for a photon budget per scan point plus a floor of dark counts and
// ambient light per bin, then the leading bins a preparer zeroes. Seeded and repeatable: the noise
// of scan point p is a pure function of (seed, p), so the counts do not depend on the thread count.
//
// The floor of a real capture is not one constant (README, "The capture config"): with
// b = dark_counts_per_bin + ambient_per_bin, scan point (column of H) p at the position u_p in
// [0, 1] across the wall's x axis, and bin k (k = 0 .. nt-1) centred at t_k (metres of path), the
// expected count is
//   lambda(p, k) = s H(p, k) + F_p h_p (1 + d sin(2 pi (k + 1/2) / nt)) + a F_p exp(-(t_k - t_0) / tau) [t_k >= t_0]
// with F_p = b (1 + v (u_p - 1/2)) the point's floor (floor_variation v: floors 1 - v/2 .. 1 + v/2
// of b from one side of the wall to the other), h_p = kHotFactor at the hot_points hot points and 1
// elsewhere (a detector or wall defect: the floor only, not the tail), floor_drift d (one period of
// a sine over the window: +-d of the floor), and the slow tail of light that has not decayed at the
// window's end (tail_fraction a of the point's floor at tail_start t_0, decaying with tail_decay tau).
// With every addition off lambda is s H + b, computed as it always was (bit-identical captures).
#pragma once
#include <cstdint>
#include <vector>

namespace nlos::render {

// Floor of a hot point, in multiples of its floor.
constexpr double kHotFactor = 20.0;

struct SensorModel {
    double jitter_fwhm = 0;        // metres of path (0: none)
    double photons_per_point = 0;  // mean detected signal photons per scan point (0: expected H)
    double dark_counts_per_bin = 0;
    double ambient_per_bin = 0;
    std::uint64_t seed = 1;
    // > 0: use this counts-per-unit-H scale instead of deriving it from the budget (per-bounce
    // captures share the total's scale).
    double counts_per_unit_H = 0;

    // The shaped floor (above; each 0 = off). They need photon counts and a floor b > 0.
    double floor_variation = 0;  // v in [0, 2)
    double floor_drift = 0;      // d in [0, 1)
    double tail_fraction = 0;    // a >= 0
    double tail_start = 0;       // t_0, metres of path on the capture's time axis
    double tail_decay = 0;       // tau > 0, metres of path (when tail_fraction > 0)
    std::size_t hot_points = 0;  // at most the number of columns
    double t_start = 0;          // the time axis: bin k is centred at t_start + (k + 1/2) delta_t
    // u_p per column of H (size `spatial`), in [0, 1]; empty: 1/2 everywhere (no variation).
    std::vector<double> point_u;
    // Bins [0, zero_leading_bins) set to 0 after the counts (or, without counts, after the jitter),
    // as a preparer cuts the wall's own light; the budget counts the signal before the cut.
    std::size_t zero_leading_bins = 0;
};

struct SensorResult {
    double counts_per_unit_H = 0;          // scale from H to expected signal counts (0: not counted)
    std::vector<std::size_t> hot_columns;  // the hot points' columns, ascending
};

// H: nt x spatial (time on axis 0, C order), bin width delta_t (metres). In place.
SensorResult apply_sensor_model(std::vector<float>& H, std::size_t nt, std::size_t spatial, double delta_t,
                                const SensorModel& m);

// The hot points' columns for (seed, count, spatial): `count` distinct columns drawn by a partial
// Fisher-Yates shuffle from a generator seeded by the seed alone, ascending. Error if count > spatial.
std::vector<std::size_t> hot_point_columns(std::uint64_t seed, std::size_t count, std::size_t spatial);

// The discrete kernel: weight of a bin offset k = integral of a Gaussian of std sigma_bins
// (in bins) over [k - 1/2, k + 1/2], truncated at 5 sigma and renormalised.
std::vector<double> jitter_kernel(double sigma_bins);

}  // namespace nlos::render

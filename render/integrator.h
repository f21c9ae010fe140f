// The transient path tracer: estimates H (docs/design.md, "What H means") for every (laser, sensor)
// pair of a scan, as bins of optical path length or as Fourier coefficients.
//
// Estimator (docs/design.md, "The renderer's estimator"): paths start at the laser spot x_p. The first hidden vertex
// is sampled by area over the hidden triangles (pdf 1/A) for a share c of the samples and by a
// cosine direction from x_p for the rest; each is weighted by the balance heuristic
// f / (c p_area + (1 - c) p_dir) (Veach's multi-sample MIS with fixed sample counts). Both
// techniques draw their 2D samples from a seed-rotated R2 sequence (randomised QMC). At every
// vertex y_k the path connects to each sensor spot of the laser point
// (f cos cos_c / r^2 V rho_w/pi) and adds the result to the bin holding its path length (box
// binning: the bin is the integral of H over it). The path continues by BSDF sampling; the wall
// is a valid middle vertex; Russian roulette applies only above `exact_bounces`.
//
// Determinism: the samples of a laser point are split into fixed blocks; each (point, block) has
// its own accumulator and blocks are added in index order, so the output does not depend on the
// thread count.
#pragma once
#include <complex>
#include <cstdint>
#include <vector>

#include "render/config.h"
#include "render/scene.h"

namespace nlos::render {

struct IntegratorOptions {
    std::size_t samples_per_point = 1024;
    std::uint64_t seed = 1;
    int max_bounces = 3;    // bounce order counts wall, object, wall = 3
    int exact_bounces = 3;  // Russian roulette above this order
    FirstVertex first_vertex = FirstVertex::Mis;
    double area_fraction = 0.5;
    std::size_t bins = 1;
    double t_start = 0, delta_t = 1;  // metres of path
    std::vector<double> frequencies;  // non-empty: accumulate sum w exp(-i 2 pi f t) instead of bins
    bool per_bounce = false;          // one slot per bounce order 3..max_bounces
    bool include_wall_legs = false;   // add |laser - x_p| and |x_c - sensor| to t
    bool device_falloff = false;      // multiply by cos/d^2 of both device legs
    Vec3 laser_position, sensor_position;
    // Auto: the third bounce by render/third_bounce.h, orders 4 and up by the paths below (which
    // then skip their third-bounce connections); MonteCarlo: every order by paths; Deterministic:
    // the third bounce alone (max_bounces 3).
    Estimator estimator = Estimator::MonteCarlo;
    double tolerance = 1e-2;  // the deterministic part's relative error per bin
    bool quiet = true;
    std::size_t block_size = 256;  // samples per block (fixed: part of the output's definition;
                                   // scans with more than 16 sensors per laser use fewer)
    // Only laser points [laser_begin, laser_end) (laser_end 0: to the last). Each point's entries
    // are exactly those of the full render, so ranges rendered apart and concatenated in laser
    // order give the full result.
    std::size_t laser_begin = 0, laser_end = 0;
};

struct IntegratorResult {
    std::size_t slots = 1, lasers = 0, sensors_per_laser = 0, bins = 0;
    std::size_t laser_begin = 0;  // global index of the first laser point held (laser ranges)
    // [laser][slot][sensor][bin] (time) or [laser][slot][sensor][frequency] (Fourier), laser
    // counted from laser_begin.
    std::vector<double> H;
    std::vector<std::complex<double>> F;
    std::uint64_t paths = 0, rays = 0;  // rays: both estimators'
    double seconds = 0;
    // The deterministic third bounce's share (zero when it did not run).
    bool deterministic = false;
    std::uint64_t pieces = 0, deterministic_rays = 0;
    double deterministic_seconds = 0;
    double at(std::size_t slot, std::size_t l, std::size_t s, std::size_t b) const { return H[index(slot, l, s, b)]; }
    std::size_t index(std::size_t slot, std::size_t l, std::size_t s, std::size_t b) const {
        return ((l * slots + slot) * sensors_per_laser + s) * bins + b;
    }
};

IntegratorResult integrate(const Scene& scene, const ScanGeometry& scan, const IntegratorOptions& opt);

}  // namespace nlos::render

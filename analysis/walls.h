// The invisible walls (the thesis, Sec. 5.5, Eq. 5.4-5.5, Fig. 5.6): a 2D confocal measurement along
// the relay line y = 0 (sensor at (x0, 0), x0 >= 0) of a smooth wall through the origin,
// delta(cos(theta) x - sin(theta) y) for y >= 0. Beyond theta = pi/2 the wall leans away from the
// aperture's side and every sensor sees its nearest wall point at the origin: the data no longer
// depend on theta.
#pragma once
#include <cstddef>
#include <vector>

namespace nlos::analysis {

struct WallData {
    double theta_deg = 0;
    std::vector<double> x0;  // sensor positions (metres)
    std::size_t bins = 0;
    double delta_t = 0;     // bin width, metres of round-trip path (bin i: R = (i + 0.5) delta_t / 2)
    std::vector<double> g;  // g[s * bins + i]
};

// Eq. (5.5) read as the thesis does: the number (0, 1 or 2) of wall points at distance R_i from the
// sensor, i.e. of roots y >= 0 of (tan(theta) y - x0)^2 + y^2 = R_i^2, at each bin centre.
WallData wall_signal_count(double theta_deg, const std::vector<double>& x0, std::size_t bins, double delta_t);

// The wall sampled along its length (arc step ds up to `length` metres) and histogrammed by the
// round-trip path 2|w - x0|, each sample weighted ds (times 1/r^4 with the falloff, then corrected
// by R_i^4: the thesis's C(i)). InputError for non-positive steps or an empty sensor list.
WallData wall_signal_simulated(double theta_deg, const std::vector<double>& x0, std::size_t bins, double delta_t,
                               double length, double ds, bool falloff);

// Bins holding signal (g > threshold * max over the data), per sensor: the support of the data.
std::vector<unsigned char> wall_support(const WallData& d, double threshold = 1e-9);

}  // namespace nlos::analysis

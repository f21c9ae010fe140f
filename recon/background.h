// The constant floor of a time-domain capture (ambient light and dark counts: the same expected
// count in every bin of a scan point), estimated from the capture itself and removed before any
// method reads it (`--background auto | none | <counts>`).
//
// Estimate (auto). A floor makes every bin live (nonzero at some scan point): leading dead bins are
// the window before light or bins zeroed by a preparer or --skip-bins and are skipped, and a run of
// 8 dead bins after them means there is no floor (a noiseless render; nothing changes). The rest of
// the time axis is cut into 16 segments; the mean over every scan point of each segment is the
// floor plus what signal reaches that time, averaged over the wall. Two models of it:
//  - plateau: the segments within a tolerance of the lowest hold no signal (the quiet segments; at
//    least three needed). The tolerance is three standard errors (the Poisson error of a mean of
//    P x bins counts when every value is an integer, else 1e-3 of it) or kFloorDrift (5 %) of the
//    floor, whichever is larger: with thousands of points a segment's standard error is a fraction
//    of a percent, below the few percent by which a real floor wanders over a window.
//  - tail fit: after the brightest segment the wall-mean is floor + A r^j, the slow tail of light
//    (multibounce, the scene around the target) that has not decayed when the window ends. Fitted
//    by least squares (r on a grid), it holds when it matches to the same tolerance with a positive
//    floor. Where the fitted tail is still above the tolerance at the window's end, the plateau
//    (which would be its slope) gives way to it.
// The plateau's floor is each point's mean over the quiet segments (hundreds of bins: a standard
// error of sqrt(b / n)), leaving out a segment that holds the point's own late signal; the tail
// fit's is each point's mean over the last three segments times the fitted floor's share there.
// Neither model fitting, no floor is removed and `reason` says why (recorded in info). Tested on
// synthetic captures with drifting floors, floors 2x apart, hot points, tails, non-counts and low
// floors against their truth (tests/test_recon_background.cpp).
// The floor is subtracted, so the data the methods see have zero mean where they hold no signal;
// their noise remains (Poisson: variance b per bin). A method that compensates the 1/r^4 falloff
// multiplies that noise by t^4; past `signal_end` there is nothing to compensate, so the weight is
// held at its value there (recon/baselines/confocal_cube.h, ConfocalCube::falloff_cap).
#pragma once
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/capture.h"

namespace nlos::recon {

// How far a real floor wanders over a capture's window, as a fraction of it (ambient light and
// detector drift): segments within this of the lowest hold no signal.
constexpr double kFloorDrift = 0.05;

// Values tabulated per bin of wall-to-wall path (v[i] at path0 + i dt), read by linear
// interpolation and held at the ends; empty: 1 everywhere.
struct PathTable {
    std::vector<float> v;
    double path0 = 0, dt = 1;
    bool empty() const { return v.empty(); }
    double at(double path) const {
        if (v.empty()) return 1.0;
        const double u = (path - path0) / dt;
        if (!(u > 0)) return v.front();
        const std::size_t i = static_cast<std::size_t>(u);
        if (i + 1 >= v.size()) return v.back();
        const double f = u - static_cast<double>(i);
        return (1 - f) * v[i] + f * v[i + 1];
    }
};

struct Background {
    std::string mode = "none";  // "auto", "none" or "value"
    std::string estimate;       // auto: "plateau" or "tail fit" (empty: no floor found)
    std::string reason;         // auto without a floor: why
    nlohmann::json tail;        // auto, tail fit: floor, amplitude, ratio per segment, rms
    std::vector<float> floor;   // per spatial index of H (empty: nothing to subtract)
    // The first live bin: the leading bins that are zero at every scan point (the window before
    // light, or bins a preparer or --skip-bins zeroed) hold no floor, and subtracting it there
    // would put a step into every histogram. The methods subtract the floor from bin floor_from on.
    std::size_t floor_from = 0;
    // With a floor: the signal's counts a point over the window (beyond the floor) against the
    // floor's counting noise over it, sqrt(floor x bins): 0 when unknown.
    double signal_to_noise = 0;
    double mean = 0;             // mean floor, counts per bin
    std::size_t quiet_bins = 0;  // bins per scan point the estimate averaged (auto)
    // Wall-to-wall path (metres) where the last time segment holding signal ends (its mean above
    // the quiet segments' level by more than 5 standard errors); infinite when unknown (no floor,
    // or a given one).
    // The falloff compensation stops growing there: beyond it the data hold noise only.
    double signal_end = std::numeric_limits<double>::infinity();
    // The falloff compensation's gain per wall-to-wall path (empty: 1 everywhere), for counts data:
    // g = S / (S + N) per bin, S the signal's energy per point (the variance across the scan points
    // beyond the Poisson variance, i.e. what the floor and the counting noise cannot explain), N the
    // counting noise's (the mean count), both averaged over 9 bins. Where the data hold signal
    // g is near 1 and the compensation is the plain t^4 kin; where they hold noise and smooth
    // light only (the far bins, a slow tail, the gaps between objects) it falls toward 0, so the
    // compensation cannot amplify them past the signal. Noiseless and non-count data keep 1.
    PathTable gain;
    double gain_peak = 1;  // the largest gain over the live bins (1: no gain)
    bool noisy() const { return mean > 0; }
    // floor[p], or 0 when there is none.
    float at(std::size_t p) const { return floor.empty() ? 0.0f : floor[p]; }
    nlohmann::json info() const;
};

// `spec`: "auto", "none", or a number of counts per bin (the same for every scan point).
// InputError naming --background for anything else, or a negative / non-finite number.
// Fourier-domain captures: a constant floor lies at frequency 0, which no method uses; mode "none".
Background estimate_background(const Capture& c, const std::string& spec);

}  // namespace nlos::recon

// Synthetic captures of point scatterers, straight from the measurement equation (no renderer):
// for tests, analysis and benchmarks. Each point y with weight a adds, for every (laser x_l,
// sensor x_s) pair, a * G / (|y-x_l|^2 |y-x_s|^2) at path length |y-x_l| + |y-x_s| (G = the cosine
// terms at the wall when `cosines`, else 1), spread linearly over the two nearest bins, or as a
// Gaussian of the given FWHM (metres of path).
#pragma once
#include <vector>

#include "core/capture.h"

namespace nlos::recon {

struct PointTarget {
    Vec3 position;
    double weight = 1.0;
};

struct SynthOptions {
    std::size_t bins = 256;
    double delta_t = 0.01;  // metres of path
    double t_start = 0.0;
    bool falloff = true;      // include 1/r^2 per leg
    bool cosines = false;     // include cos at the wall points
    double pulse_fwhm = 0.0;  // 0: linear splat between the two nearest bins
};

// Confocal capture over a regular nx x ny grid of side `size` on the plane z = 0.
Capture synth_confocal(const std::vector<PointTarget>& pts, std::size_t nx, std::size_t ny, double size,
                       const SynthOptions& o);
// Single-laser capture: one laser point, sensor grid as above (T_Sx_Sy, non-confocal).
Capture synth_single_laser(const std::vector<PointTarget>& pts, const Vec3& laser, std::size_t nx, std::size_t ny,
                           double size, const SynthOptions& o);
// Exhaustive capture: laser grid lx x ly and sensor grid nx x ny, both of side `size` (T_Lx_Ly_Sx_Sy).
Capture synth_exhaustive(const std::vector<PointTarget>& pts, std::size_t lx, std::size_t ly, std::size_t nx,
                         std::size_t ny, double size, const SynthOptions& o);

// Any geometry: the spatial layout (h_format, grids: lists, irregular or non-planar points, paired
// spots) is taken from `layout` (its H is ignored) and H is synthesised for it; the cosines, when
// asked, use the layout's normals.
Capture synth_layout(const std::vector<PointTarget>& pts, const Capture& layout, const SynthOptions& o);

}  // namespace nlos::recon

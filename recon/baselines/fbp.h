// Filtered backprojection: direct backprojection (bp.h) followed by a filter on the volume, as
// Velten et al. 2012 and the phasor-field paper's FBP baselines:
//  - "laplacian": the negative 3D Laplacian -(d2/dx2 + d2/dy2 + d2/dz2) by second differences
//    with the physical voxel spacings (edge voxels replicated), the frequency response
//    |k|^2 of the planar filtered backprojection (the thesis's Eq. 5.20);
//  - "log": the same after a separable Gaussian blur of standard deviation `sigma` metres
//    (Laplacian of Gaussian), which keeps the filter from amplifying voxel-scale noise.
// The output keeps the positive part (negative lobes are the filter's ringing).
#pragma once
#include <string>

#include <nlohmann/json.hpp>

#include "core/volume.h"

namespace nlos::recon {

// The LoG's default sigma, in lateral voxels: on the real-like letter (20-2000 signal photons a point,
// floors 0.5-5 counts a bin) half a voxel keeps 0.66-0.82 of the shape IoU where one voxel kept
// 0.55-0.68, and is never below it (benchmarks/README.md, "Real-like captures").
inline constexpr double kLogSigmaVoxels = 0.5;
// fbp's automatic filter takes the LoG on data with a floor whose signal stands less than this many
// times above the floor's counting noise over the window (Background::signal_to_noise).
inline constexpr double kLogBelowSnr = 2.0;

// Filters v in place. filter: "laplacian" or "log" (InputError otherwise); sigma > 0 for "log".
void fbp_filter(Volume& v, const std::string& filter, double sigma, nlohmann::json& info);

}  // namespace nlos::recon

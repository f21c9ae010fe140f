// Direct-integration (ellipsoidal) backprojection for any scan geometry: confocal, single laser,
// exhaustive, and point lists. Every voxel v sums, over every scan pair p = (x_l, x_s),
//     w_p(v) * H_p(t),  t = |v - x_l| + |v - x_s|  (wall-to-wall path),
// with H_p read by linear interpolation between bin centres (bin k's centre at
// path_offset + (k + 1/2) dt, zero outside the window) and w_p = |v - x_l|^2 |v - x_s|^2 when
// compensating the measurement equation's 1/r^2 per leg, else 1. O(voxels x pairs), TBB over
// voxel columns. Peak memory: H transposed to [pair][bin] plus the volume.
#pragma once
#include <limits>

#include <nlohmann/json.hpp>

#include "core/capture.h"
#include "recon/method.h"

namespace nlos::recon {

double bp_memory_bytes(const Capture& c, const Grid3& g);

// Fills v (axes from g). Throws InputError for Fourier-domain data.
// `floor`: per scan pair, subtracted from every bin first (recon/background.h; nullptr: none).
// `falloff_cap`: the falloff weight's path stops growing there (Background::signal_end).
// `gain`: its Background::gain multiplies the data by the falloff compensation's gain at each bin's
// path (nullptr: none).
struct Background;
void backproject(const Capture& c, const Grid3& g, bool compensate_falloff, bool quiet, Volume& v, nlohmann::json& info,
                 const std::vector<float>* floor = nullptr,
                 double falloff_cap = std::numeric_limits<double>::infinity(), const Background* gain = nullptr,
                 std::size_t floor_from = 0);

}  // namespace nlos::recon

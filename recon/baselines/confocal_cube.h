// The confocal cube the confocal baselines (LCT, f-k, phasor fields in the LCT domain) work on: confocal
// data on a regular wall grid with time measured from the wall, and what it will cost.
#pragma once
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "core/capture.h"
#include "core/wall_frame.h"
#include "recon/background.h"
#include "recon/method.h"

namespace nlos::recon {

// Confocal data on a regular wall grid: bin k of column (ix, iy) holds the signal of wall-to-wall
// path [k dt, (k+1) dt) at wall point (x0 + ix dx, y0 + iy dy) of `frame` (dx, dy > 0).
struct ConfocalCube {
    WallFrame frame;
    std::size_t nx = 0, ny = 0, nt = 0;
    double x0 = 0, y0 = 0, dx = 0, dy = 0, dt = 0;
    // Falloff compensation (t^4 and its kin) stops growing at this wall-to-wall path: past it the
    // data hold noise only (recon/background.h, Background::signal_end).
    double falloff_cap = std::numeric_limits<double>::infinity();
    double falloff_t(double t) const { return t < falloff_cap ? t : falloff_cap; }
    // The compensation's gain per wall-to-wall path (recon/background.h, Background::gain; empty:
    // 1): the methods multiply their falloff weight by falloff_gain(t).
    PathTable gain;
    double falloff_gain(double t) const { return gain.at(t); }
    std::vector<float> data;  // [ix][iy][k]
    float* column(std::size_t ix, std::size_t iy) { return data.data() + (ix * ny + iy) * nt; }
    const float* column(std::size_t ix, std::size_t iy) const { return data.data() + (ix * ny + iy) * nt; }
};

// The confocal cube of a confocal capture on a regular X_Y_3 grid, realigned so that bin 0 starts
// when light reaches the wall (t_start and, when included, the device legs removed; fractional
// shifts by linear overlap). Bins past `max_path` (metres of wall-to-wall path, 0: none) are
// dropped. Throws InputError naming `method` for other scan types or irregular grids.
// `floor`: per spatial index of H, subtracted from every bin first (the background model,
// recon/background.h; nullptr: none).
// `floor_from`: the first bin of H it is subtracted from (Background::floor_from).
ConfocalCube confocal_cube(const Capture& c, const std::string& method, double max_path = 0,
                           const std::vector<float>* floor = nullptr, std::size_t floor_from = 0);

// Bytes confocal_cube would hold (for memory checks before the work).
double confocal_cube_bytes(const Capture& c, double max_path);
// Bins confocal_cube (and midpoint_cube, recon/baselines/midpoint.h) would keep: up to the latest end of any
// pair's window in wall-to-wall path, cut at max_path (> 0).
std::size_t confocal_cube_bins(const Capture& c, double max_path);

// Largest wall-to-wall path a confocal method needs to reconstruct grid g from the capture's wall
// points: 2 sqrt(z_max^2 + d_max^2), d_max the largest lateral distance from a voxel to a point
// of the sensor grid's bounding box. Later bins cannot reach any voxel of g and are dropped.
double max_confocal_path(const Capture& c, const Grid3& g);

}  // namespace nlos::recon

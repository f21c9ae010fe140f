// A validated Capture from arrays: the histograms, the wall points, optional normals and device
// positions, the time axis; with the preprocessing a real capture needs before it is tal data. The
// CLI (`nlos convert` of .npz / .mat named arrays) and Python (`nlos.Capture.from_arrays`) both
// build their captures here, so the same arrays give the same file.
//
// The format follows from the shapes (H time-first after `time_axis` is moved to axis 0; its other
// axes are the "point axes"; a point array is (3,) or (1, 3) for one point, (N, 3) for a list,
// (X, Y, 3) for a grid):
//  - no laser points, or laser points equal to the sensor points (numpy's allclose): confocal;
//  - one laser point: single laser;
//  - laser and sensor arrays of one length matching H's point axes: paired (histogram i = laser
//    point i and sensor point i); one sensor point with such a laser array: paired, the sensor
//    point repeated;
//  - H's point axes are the laser array's axes followed by the sensor array's: exhaustive.
// Lists give T_Si (paired) / T_Li_Si (exhaustive), grids T_Sx_Sy / T_Lx_Ly_Sx_Sy; a list whose
// length is X * Y with H's (X, Y) point axes is taken in H's C order. Exhaustive captures mixing a
// grid with a list are stored as lists (T_Li_Si), which is only a reshape of H.
//
// Missing normals: every point gets the unit normal of the least-squares plane through all the
// given points (sensor and laser), oriented toward +z, where the hidden scene is in the usual frame
// (the relay wall near z = 0); a plane containing the z axis is turned toward +x, then +y. Points
// that determine no plane (fewer than three, or all on one line) get (0, 0, 1), the default wall's
// normal. Given normals are normalised; a zero normal is an error.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/capture.h"
#include "core/named_arrays.h"

namespace nlos {

// One input array and how messages name it: "sensor_points" (Python), "--sensor-points
// (points.mat: detectpoints)" (the CLI).
struct ArrayArg {
    std::string where;
    NumericArray array;
};

struct CaptureArrays {
    ArrayArg H;              // histograms; time on axis ArrayOptions::time_axis
    ArrayArg sensor_points;  // (3,), (1, 3), (N, 3) or (X, Y, 3), metres (or indices: point_scale)
    std::optional<ArrayArg> laser_points;
    std::optional<ArrayArg> sensor_normals, laser_normals;    // one normal, or one per point (shaped as the points)
    std::optional<ArrayArg> sensor_position, laser_position;  // the devices, (3,), metres
    double delta_t = 0;                                       // bin width of H as given, metres of optical path (> 0)
    double t_start = 0;  // path length at the start of bin 0 (its centre with bin_centred), metres
    bool t_accounts_first_and_last_bounces = false;
    nlohmann::json scene_info = nlohmann::json::object();
};

// The preprocessing, in the order applied. Zero / false / empty: not done.
struct ArrayOptions {
    int time_axis = 0;           // H's time axis (negative: from the end), moved to axis 0
    std::size_t first_rows = 0;  // keep the first N histograms of a list (H with one point axis)
    // Reshape a list of grid_nx * grid_ny histograms into an nx x ny grid, row-major (histogram
    // r = ix * ny + iy); `serpentine`: odd rows were scanned backwards (r = ix * ny + ny - 1 - iy).
    std::size_t grid_nx = 0, grid_ny = 0;
    bool serpentine = false;
    // Per-histogram shifts in bins: each histogram is rolled left by round(shift) (half away from
    // zero, as MATLAB's round), zero-filled, not wrapped (a negative shift rolls right). Several
    // arrays: their mean. Each holds one value, one per histogram in H's order ((N,) / (1, N) /
    // (N, 1) lists, in the order of H's rows: first_rows and serpentine apply), or one per grid
    // point ((nx, ny), in grid order).
    std::vector<ArrayArg> shift_bins;
    std::size_t downsample_t = 1;  // sum this many consecutive bins (after the shift)
    std::size_t max_bins = 0;      // keep at most this many bins (after downsampling)
    std::size_t skip_bins = 0;     // zero the first K bins (after max_bins)
    // Bin k of H is centred on t_start + k * delta_t (the stored t_start is then t_start - delta_t / 2);
    // otherwise bin k starts there.
    bool bin_centred = false;
    // Point arrays (sensor_points, laser_points; not normals or positions) given as indices: column
    // c is multiplied by point_scale[c] (one value: every column), then column c is coordinate
    // point_columns[c] (0 x, 1 y, 2 z). Empty: metres, columns x, y, z.
    std::vector<double> point_scale;
    std::vector<int> point_columns;
    // Reorder a grid (H, points, normals together; never resampled) so that its first axis runs
    // along +x and its second along +y as closely as the points allow: transposed and / or
    // reversed. Reconstructions take the wall's frame from the sensor grid's first axis, so this
    // puts their views in the world's x, y.
    bool orient_grid = false;
    // How messages name options: "first_rows" (Python) or "--first-rows" (the CLI).
    bool cli_names = false;

    std::string name(const std::string& key) const;
};

// Builds the capture, checks every argument (InputError naming it: shapes, NaN / Inf, empty
// arrays, points that are not 3-vectors, non-positive delta_t, options out of range), then
// Capture::validate(where). scene_info gets "from_arrays": the preprocessing applied. Points,
// normals and device positions are rounded to float32, as the tal file stores them, so that the
// capture equals the file it is written to (and a reconstruction of either is the same).
Capture capture_from_arrays(const CaptureArrays& in, const ArrayOptions& opt, const std::string& where);

// "z,x,y" -> {2, 0, 1}: which coordinate each column of the point arrays holds. InputError naming
// `where` unless it is a permutation of x, y, z.
std::vector<int> parse_point_columns(const std::string& text, const std::string& where);

}  // namespace nlos

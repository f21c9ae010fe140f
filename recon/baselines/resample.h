// A method's native volume (its own uniform voxel grid) and its trilinear resampling onto the
// requested grid.
#pragma once
#include <cstddef>
#include <vector>

#include "recon/method.h"

namespace nlos::recon {

// A method's own voxel grid (uniform axes in the wall frame), data [ix][iy][iz].
struct NativeVolume {
    double x0 = 0, y0 = 0, z0 = 0, dx = 1, dy = 1, dz = 1;
    std::size_t nx = 0, ny = 0, nz = 0;
    std::vector<float> data;
};
// Fills v (axes from g, allocated here) by trilinear interpolation of nv; zero outside nv's
// extent; a straight copy when the grids coincide.
void resample_to_grid(const NativeVolume& nv, const Grid3& g, Volume& v);

}  // namespace nlos::recon

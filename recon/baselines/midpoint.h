// The midpoint approximation of non-confocal data by confocal data (Lindell et al. 2019; the
// thesis's Figs. 2.7-2.8): the signal of each (laser x_l, sensor x_s) pair is placed at the midpoint
// x_m = (x_l + x_s) / 2, splatted bilinearly onto a regular grid and averaged per grid point.
// Its time is mapped by the normal-moveout correction t_c = sqrt(t^2 - |x_l - x_s|^2) (exact for a
// point beneath the midpoint; f-k's treatment of non-confocal data), or kept as it is
// (`moveout` false), which gives a point at depth z the curvature of one at z/2 and defocuses
// every depth. The grid covers the midpoints' bounding box in the sensor wall's frame
// at the sensor spacing (half of it for a single laser point, whose midpoints are twice as dense).
#pragma once
#include <string>
#include <vector>

#include "core/capture.h"
#include "recon/baselines/confocal_cube.h"

namespace nlos::recon {

// Throws InputError naming `method` for Fourier-domain data or a capture that is already confocal.
// Bins past `max_path` (wall-to-wall path, 0: none) are dropped.
// `floor`: per spatial index of H, subtracted from every bin first (recon/background.h).
ConfocalCube midpoint_cube(const Capture& c, const std::string& method, double max_path = 0, bool moveout = true,
                           const std::vector<float>* floor = nullptr, std::size_t floor_from = 0);

// Grid size midpoint_cube would use.
void midpoint_dims(const Capture& c, std::size_t& nx, std::size_t& ny);
// Bytes midpoint_cube would hold.
double midpoint_cube_bytes(const Capture& c, double max_path);

}  // namespace nlos::recon

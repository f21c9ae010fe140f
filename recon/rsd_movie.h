// The transient camera's movie: per frame, the front maximum projection (x-y, seen from the wall)
// of |P(x_v, t)|, all frames on one brightness scale. Written as an animated GIF through
// OpenImageIO (its GIF writer takes subimages as frames), atomically.
#pragma once
#include <string>

#include "core/volume.h"

namespace nlos::recon {

// Writes <prefix>_movie.gif from a 4D volume (Volume.t non-empty); returns the path.
// Throws InputError if the volume has no time axis.
std::string write_transient_movie(const std::string& prefix, const Volume& v, double fps = 12);

}  // namespace nlos::recon

// The transient camera's movie: per frame, the front maximum projection (x-y, seen from the wall)
// of |P(x_v, t)|, all frames on one brightness scale. Written as an animated GIF (core/image.h's
// write_animation: OpenImageIO's GIF writer, through the image plugin), atomically; or as float EXR frames.
#pragma once
#include <string>
#include <vector>

#include "core/volume.h"

namespace nlos::recon {

// Writes <prefix>_movie.gif from a 4D volume (Volume.t non-empty); returns the path.
// Throws InputError if the volume has no time axis.
std::string write_transient_movie(const std::string& prefix, const Volume& v, double fps = 12);

// Writes <prefix>_frame0000.exr, ... from a 4D volume: each frame's front projection as 32-bit
// floats, unscaled (the movie's frames before their common normalisation). Returns the paths.
std::vector<std::string> write_transient_frames(const std::string& prefix, const Volume& v);

// What `nlos recon --png P --exr E` (and nlos.recon(png=, exr=)) writes beside the volume: under P
// the PNG views (core/image.h) and, for a 4D volume, the movie; under E the float EXR views and,
// for a 4D volume, one EXR frame per time step. An empty prefix writes nothing. Returns the paths.
std::vector<std::string> write_recon_images(const Volume& v, const std::string& png_prefix,
                                            const std::string& exr_prefix);

}  // namespace nlos::recon

// Image output through OpenImageIO (PNG, EXR, ... by extension), and the standard views of a volume.
// OpenImageIO is reached through the image plugin nlos-image.so (core/plugins/image_oiio.cpp),
// opened on the first image written or read (core/plugin.h says where it is looked for): Error if
// it cannot be found.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "core/volume.h"

namespace nlos {

// Writes a single-channel float image (row-major, row 0 at the top), atomically.
// For 8/16-bit formats (PNG) values are normalised to [0, max] first; EXR keeps them as they are.
void write_image(const std::string& path, const std::vector<float>& pixels, std::size_t width, std::size_t height,
                 bool normalize = true);
// RGB (interleaved), values in [0,1] for 8-bit formats.
void write_image_rgb(const std::string& path, const std::vector<float>& rgb, std::size_t width, std::size_t height);

// Writes `path` atomically through OpenImageIO, which picks its writer from the file name's
// extension: write(tmp) writes the file at tmp, a temporary beside `path` with the same extension,
// which is then renamed into place. Nothing is left behind if write() throws.
void write_image_file(const std::string& path, const std::function<void(const std::string& tmp)>& write);

// Writes an animation (an animated GIF for ".gif") of `frames` RGB frames, w x h each, at `fps`
// (rounded to an integer), looping forever, atomically: frame(f, rgb) fills frame f's 3 w h
// interleaved values in [0, 1], row 0 at the top.
void write_animation(const std::string& path, std::size_t width, std::size_t height, std::size_t frames, double fps,
                     const std::function<void(std::size_t frame, float* rgb)>& frame);

// Reads a single-channel image (the first channel of a multi-channel one) as floats, row 0 at the
// top; 8-bit formats give values in [0, 1]. InputError naming the file if it cannot be read.
std::vector<float> read_image(const std::string& path, std::size_t& width, std::size_t& height);

// Png: 8-bit images normalised to their maximum, the depth map as brightness (near = bright,
// masked = black). Exr: 32-bit float values as computed, the depth map in metres (NaN masked).
enum class ViewFormat { Png, Exr };

// Maximum projections of |volume| and a depth map (z of the maximum along each wall pixel, masked
// where the maximum is below `depth_threshold` of the global maximum). Writes <prefix>_front, _top,
// _side and _depth (.png or .exr); for a 4D volume the projections of the time-summed magnitude.
// One convention, as a person standing at the wall sees the hidden scene (the wall's normal at
// their back, its y axis up), so that text facing the wall reads right:
//   front, depth: ny x nx, seen from the wall: row 0 the largest y, column 0 the largest x (x runs
//                 right to left, since the wall frame's x, y, z are right-handed with z away from it);
//   top:          nz x nx, seen from above with the wall along the bottom edge: row 0 the farthest
//                 depth, columns as the front view's;
//   side:         ny x nz, seen from the viewer's right: column 0 nearest the wall, row 0 the largest y.
// Python's Volume.views() returns the same arrays. A perspective volume (info.perspective.scale) is viewed on its wall-frame resampling
// (core/volume.h's wall_frame), so the images are larger than nx x ny. Returns the paths written.
std::vector<std::string> write_volume_views(const std::string& prefix, const Volume& v, double depth_threshold = 0.2,
                                            ViewFormat format = ViewFormat::Png);

// Front maximum projection (nx by ny, index ix*ny+iy) and the z of that maximum per pixel.
void front_projection(const Volume& v, std::vector<float>& maxv, std::vector<float>& depth);

}  // namespace nlos

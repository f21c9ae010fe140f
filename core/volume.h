// A reconstructed volume in the wall's frame: x, y along the wall's axes, z the distance from it.
// data is C order (Nx, Ny, Nz), or (Nt, Nx, Ny, Nz) for a transient (4D) reconstruction.
#pragma once
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace nlos {

struct Volume {
    std::vector<double> x, y, z;  // axes, metres
    std::vector<double> t;        // time axis (metres of path) for 4D volumes; empty for 3D
    std::vector<float> data;
    nlohmann::json info = nlohmann::json::object();  // method, every parameter, input file, run time

    std::size_t nx() const { return x.size(); }
    std::size_t ny() const { return y.size(); }
    std::size_t nz() const { return z.size(); }
    std::size_t nt() const { return t.empty() ? 1 : t.size(); }
    std::size_t voxels() const { return nx() * ny() * nz(); }
    float& at(std::size_t ix, std::size_t iy, std::size_t iz) { return data[(ix * ny() + iy) * nz() + iz]; }
    float at(std::size_t ix, std::size_t iy, std::size_t iz) const { return data[(ix * ny() + iy) * nz() + iz]; }
    // Zero-filled data; large volumes are backed by transparent huge pages (core/fft.h).
    void allocate();
};

// Uniform axis of n points from lo to hi inclusive (n == 1: the midpoint).
std::vector<double> linspace(double lo, double hi, std::size_t n);

// Per-plane lateral scale of a perspective volume (info.perspective.scale, written by
// rsd-perspective, recon/rsd/rsd_driver.cpp): plane iz's sample i lies at x[nx/2] + (x[i] - x[nx/2]) *
// scale[iz], likewise y. Empty for a volume whose planes share the axes x, y. InputError when the
// entry is not nz positive finite numbers.
std::vector<double> lateral_scale(const Volume& v);

// The volume on axes every plane shares (the wall frame): each plane (and frame) resampled
// bilinearly at the true positions of the new grid's samples, 0 outside the plane's footprint.
// The grid keeps the centre samples x[nx/2], y[ny/2] and the spacing of x, y (that of a plane of
// scale 1) and covers every plane's footprint; with finite bounds it keeps only the samples within
// [x_lo, x_hi] x [y_lo, y_hi] widened by one sample (all of them if none lies there). A volume
// with shared axes comes back unchanged (a copy). info loses "perspective" and gets "wall_frame"
// (what was done, the scales and the bounds).
constexpr double kNoBound = std::numeric_limits<double>::infinity();
Volume wall_frame(const Volume& v, double x_lo = -kNoBound, double x_hi = kNoBound, double y_lo = -kNoBound,
                  double y_hi = kNoBound);

void write_volume(const std::string& path, const Volume& v);  // atomic
Volume read_volume(const std::string& path);

}  // namespace nlos

// A reconstructed volume in the wall's frame: x, y along the wall's axes, z the distance from it.
// data is C order (Nx, Ny, Nz), or (Nt, Nx, Ny, Nz) for a transient (4D) reconstruction.
#pragma once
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

void write_volume(const std::string& path, const Volume& v);  // atomic
Volume read_volume(const std::string& path);

}  // namespace nlos

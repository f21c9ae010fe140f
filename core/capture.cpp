#include "core/capture.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace nlos {

const char* to_string(HFormat f) {
    switch (f) {
        case HFormat::T_Sx_Sy: return "T_Sx_Sy";
        case HFormat::T_Lx_Ly_Sx_Sy: return "T_Lx_Ly_Sx_Sy";
        case HFormat::T_Si: return "T_Si";
        case HFormat::T_Li_Si: return "T_Li_Si";
        case HFormat::F_Sx_Sy: return "F_Sx_Sy";
        case HFormat::F_Lx_Ly_Sx_Sy: return "F_Lx_Ly_Sx_Sy";
        case HFormat::F_Si: return "F_Si";
        case HFormat::F_Li_Si: return "F_Li_Si";
        default: return "UNKNOWN";
    }
}

bool is_fourier(HFormat f) { return static_cast<int>(f) >= 10; }

HFormat hformat_from_int(long long v, const std::string& where) {
    switch (v) {
        case 1: case 2: case 3: case 4: case 10: case 11: case 12: case 13: return static_cast<HFormat>(v);
        default:
            throw InputError(where, "value " + std::to_string(v) +
                                        " is not a known H format (tal's HFormat: T_Sx_Sy 1, T_Lx_Ly_Sx_Sy 2, T_Si 3, "
                                        "T_Li_Si 4, F_Sx_Sy 10, F_Lx_Ly_Sx_Sy 11, F_Si 12, F_Li_Si 13)");
    }
}

WallGrid WallGrid::regular(const Vec3& center, const Vec3& u, const Vec3& v, const Vec3& normal,
                           double size_u, double size_v, std::size_t nx, std::size_t ny) {
    WallGrid g;
    g.format = GridFormat::X_Y_3;
    g.dims = {nx, ny};
    g.xyz.resize(nx * ny);
    g.normals.assign(nx * ny, normal);
    for (std::size_t i = 0; i < nx; ++i)
        for (std::size_t j = 0; j < ny; ++j) {
            double a = (static_cast<double>(i) + 0.5) / nx - 0.5;
            double b = (static_cast<double>(j) + 0.5) / ny - 0.5;
            g.xyz[i * ny + j] = center + u * (a * size_u) + v * (b * size_v);
        }
    return g;
}

WallGrid WallGrid::list(std::vector<Vec3> xyz, std::vector<Vec3> normals) {
    WallGrid g;
    g.format = GridFormat::N_3;
    g.dims = {xyz.size()};
    g.xyz = std::move(xyz);
    g.normals = std::move(normals);
    return g;
}

std::size_t Capture::spatial_size() const {
    std::size_t n = 1;
    for (std::size_t i = 1; i < shape.size(); ++i) n *= shape[i];
    return shape.size() < 2 ? 0 : n;
}

std::size_t Capture::element_count() const { return shape.empty() ? 0 : nt() * spatial_size(); }

bool Capture::is_laser_paired_to_sensor() const {
    HFormat f = h_format;
    if (f == HFormat::T_Sx_Sy || f == HFormat::T_Si || f == HFormat::F_Sx_Sy || f == HFormat::F_Si)
        return sensor_grid.format == laser_grid.format && sensor_grid.dims == laser_grid.dims;
    return false;
}

bool Capture::is_exhaustive() const {
    HFormat f = h_format;
    return f == HFormat::T_Lx_Ly_Sx_Sy || f == HFormat::T_Li_Si || f == HFormat::F_Lx_Ly_Sx_Sy ||
           f == HFormat::F_Li_Si;
}

bool Capture::is_confocal() const {
    if (!is_laser_paired_to_sensor()) return false;
    if (sensor_grid.xyz.size() != laser_grid.xyz.size()) return false;
    // np.allclose(sensor, laser) with its default tolerances (rtol 1e-5, atol 1e-8).
    for (std::size_t i = 0; i < sensor_grid.xyz.size(); ++i)
        for (int k = 0; k < 3; ++k) {
            double a = sensor_grid.xyz[i][k], b = laser_grid.xyz[i][k];
            if (std::abs(a - b) > 1e-8 + 1e-5 * std::abs(b)) return false;
        }
    return true;
}

void Capture::validate(const std::string& where) const {
    validate_layout(where);
    auto fail = [&](const std::string& field, const std::string& what) {
        throw InputError(where + (field.empty() ? "" : ": " + field), what);
    };
    if (is_fourier(h_format)) {
        if (Hf.size() != element_count()) fail("H", "complex data size does not match its shape");
        for (auto& v : Hf)
            if (!std::isfinite(v.real()) || !std::isfinite(v.imag())) fail("H", "contains NaN or Inf");
    } else {
        if (H.size() != element_count()) fail("H", "data size does not match its shape");
        for (float v : H)
            if (!std::isfinite(v)) fail("H", "contains NaN or Inf");
    }
}

void Capture::validate_layout(const std::string& where) const {
    auto fail = [&](const std::string& field, const std::string& what) {
        throw InputError(where + (field.empty() ? "" : ": " + field), what);
    };
    std::size_t expected_rank = 0;
    switch (h_format) {
        case HFormat::T_Sx_Sy: case HFormat::F_Sx_Sy: expected_rank = 3; break;
        case HFormat::T_Lx_Ly_Sx_Sy: case HFormat::F_Lx_Ly_Sx_Sy: expected_rank = 5; break;
        case HFormat::T_Si: case HFormat::F_Si: expected_rank = 2; break;
        case HFormat::T_Li_Si: case HFormat::F_Li_Si: expected_rank = 3; break;
        default: fail("H_format", "unknown H format " + std::to_string(static_cast<int>(h_format)));
    }
    if (shape.size() != expected_rank)
        fail("H", std::string("H_format ") + to_string(h_format) + " needs " + std::to_string(expected_rank) +
                      " dimensions, H has " + std::to_string(shape.size()));
    for (std::size_t i = 0; i < shape.size(); ++i)
        if (shape[i] == 0) fail("H", "dimension " + std::to_string(i) + " is empty (zero bins or points)");
    if (is_fourier(h_format)) {
        if (frequencies.size() != nt())
            fail("scene_info.fourier.frequencies", "needs one frequency per row of H (" + std::to_string(nt()) + ")");
        for (double f : frequencies)
            if (!std::isfinite(f)) fail("scene_info.fourier.frequencies", "contains NaN or Inf");
    }
    if (!std::isfinite(delta_t) || delta_t <= 0) fail("delta_t", "must be a positive bin width (metres of path)");
    if (!std::isfinite(t_start)) fail("t_start", "must be finite");
    auto check_grid = [&](const WallGrid& g, const std::string& name) {
        if (g.xyz.empty()) fail(name + "_grid_xyz", "is empty");
        std::size_t n = 1;
        for (auto d : g.dims) n *= d;
        if (n != g.xyz.size()) fail(name + "_grid_xyz", "point count does not match its grid dimensions");
        if (g.normals.size() != g.xyz.size())
            fail(name + "_grid_normals", "has " + std::to_string(g.normals.size()) + " normals for " +
                                             std::to_string(g.xyz.size()) + " points");
        for (auto& p : g.xyz)
            if (!is_finite(p)) fail(name + "_grid_xyz", "contains NaN or Inf");
        for (auto& p : g.normals)
            if (!is_finite(p)) fail(name + "_grid_normals", "contains NaN or Inf");
    };
    check_grid(sensor_grid, "sensor");
    check_grid(laser_grid, "laser");
    // H's spatial axes must match the grids.
    auto grid_dims_match = [](const WallGrid& g, const std::vector<std::size_t>& d) {
        if (g.format == GridFormat::X_Y_3) return d.size() == 2 && g.dims == d;
        std::size_t n = 1;
        for (auto x : d) n *= x;
        return n == g.size();
    };
    std::vector<std::size_t> spatial(shape.begin() + 1, shape.end());
    if (is_exhaustive()) {
        std::size_t half = spatial.size() / 2;
        std::vector<std::size_t> ld(spatial.begin(), spatial.begin() + half), sd(spatial.begin() + half, spatial.end());
        if (!grid_dims_match(laser_grid, ld)) fail("laser_grid_xyz", "does not match H's laser axes");
        if (!grid_dims_match(sensor_grid, sd)) fail("sensor_grid_xyz", "does not match H's sensor axes");
    } else {
        if (!grid_dims_match(sensor_grid, spatial)) fail("sensor_grid_xyz", "does not match H's sensor axes");
        // Paired (confocal) data has as many laser points as sensor points; otherwise one laser point.
        if (laser_grid.size() != sensor_grid.size() && laser_grid.size() != 1)
            fail("laser_grid_xyz", "must hold one point per sensor point (confocal) or a single point");
    }
}

static double read_proc_kb(const char* file, const char* key) {
    std::ifstream f(file);
    std::string line;
    std::string k = key;
    while (std::getline(f, line)) {
        if (line.compare(0, k.size(), k) == 0) {
            std::istringstream is(line.substr(k.size()));
            double v = 0;
            is >> v;
            return v * 1024.0;
        }
    }
    return -1;
}

double available_memory_bytes() {
    double v = read_proc_kb("/proc/meminfo", "MemAvailable:");
    return v > 0 ? v : 1e15;
}

double peak_memory_bytes() {
    double v = read_proc_kb("/proc/self/status", "VmHWM:");
    return v > 0 ? v : 0;
}

void check_fits_in_memory(double bytes, const std::string& where, const std::string& what) {
    double avail = available_memory_bytes();
    if (!(bytes <= 0.9 * avail)) {
        char buf[256];
        std::snprintf(buf, sizeof buf, "%s needs %.2f GiB but only %.2f GiB of memory is available", what.c_str(),
                      bytes / (1024.0 * 1024 * 1024), avail / (1024.0 * 1024 * 1024));
        throw InputError(where, buf);
    }
}

}  // namespace nlos

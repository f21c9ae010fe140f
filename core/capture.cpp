#include "core/capture.h"

#include <cmath>

#include "core/error.h"

namespace nlos {

namespace {

// The one table of tal's HFormat members: name, value, and what the format says of H's axes.
struct HFormatInfo {
    HFormat format;
    const char* name;
    bool exhaustive;  // laser axes before the sensor axes
    bool grid;        // points on (X, Y) axes rather than one list axis
};
constexpr HFormatInfo kHFormats[] = {
    {HFormat::T_Sx_Sy, "T_Sx_Sy", false, true}, {HFormat::T_Lx_Ly_Sx_Sy, "T_Lx_Ly_Sx_Sy", true, true},
    {HFormat::T_Si, "T_Si", false, false},      {HFormat::T_Li_Si, "T_Li_Si", true, false},
    {HFormat::F_Sx_Sy, "F_Sx_Sy", false, true}, {HFormat::F_Lx_Ly_Sx_Sy, "F_Lx_Ly_Sx_Sy", true, true},
    {HFormat::F_Si, "F_Si", false, false},      {HFormat::F_Li_Si, "F_Li_Si", true, false},
};

const HFormatInfo* find_format(HFormat f) {
    for (const HFormatInfo& i : kHFormats)
        if (i.format == f) return &i;
    return nullptr;
}

}  // namespace

const char* to_string(HFormat f) {
    const HFormatInfo* i = find_format(f);
    return i ? i->name : "UNKNOWN";
}

const std::vector<std::pair<std::string, int>>& hformat_members() {
    static const std::vector<std::pair<std::string, int>> members = [] {
        std::vector<std::pair<std::string, int>> m = {{"UNKNOWN", 0}};
        for (const HFormatInfo& i : kHFormats) m.emplace_back(i.name, static_cast<int>(i.format));
        return m;
    }();
    return members;
}

HFormat hformat_from_int(long long v, const std::string& where) {
    for (const HFormatInfo& i : kHFormats)
        if (static_cast<long long>(i.format) == v) return i.format;
    std::string known;
    for (const HFormatInfo& i : kHFormats)
        known += (known.empty() ? "" : ", ") + std::string(i.name) + " " + std::to_string(static_cast<int>(i.format));
    throw InputError(where, "value " + std::to_string(v) + " is not a known H format (tal's HFormat: " + known + ")");
}

bool is_fourier(HFormat f) { return static_cast<int>(f) >= 10; }

bool is_exhaustive_format(HFormat f) {
    const HFormatInfo* i = find_format(f);
    return i && i->exhaustive;
}

bool is_paired_format(HFormat f) {
    const HFormatInfo* i = find_format(f);
    return i && !i->exhaustive;
}

bool is_grid_format(HFormat f) {
    const HFormatInfo* i = find_format(f);
    return i && i->grid;
}

std::size_t hformat_rank(HFormat f) {
    const HFormatInfo* i = find_format(f);
    if (!i) return 0;
    return 1 + (i->grid ? 2 : 1) * (i->exhaustive ? 2 : 1);
}

const char* to_string(ScanKind k) {
    switch (k) {
        case ScanKind::Confocal: return "confocal";
        case ScanKind::SingleLaser: return "single-laser";
        case ScanKind::Exhaustive: return "exhaustive";
        case ScanKind::PairedNonConfocal: return "paired non-confocal";
    }
    return "?";
}

WallGrid WallGrid::regular(const Vec3& center, const Vec3& u, const Vec3& v, const Vec3& normal, double size_u,
                           double size_v, std::size_t nx, std::size_t ny) {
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
    return is_paired_format(h_format) && sensor_grid.format == laser_grid.format && sensor_grid.dims == laser_grid.dims;
}

bool Capture::is_exhaustive() const { return is_exhaustive_format(h_format); }

ScanKind Capture::scan_kind() const {
    if (is_exhaustive()) return ScanKind::Exhaustive;
    if (is_confocal()) return ScanKind::Confocal;
    if (laser_grid.size() == 1) return ScanKind::SingleLaser;
    return ScanKind::PairedNonConfocal;
}

std::string scan_type_name(const Capture& c) {
    if (is_fourier(c.h_format)) return "Fourier-domain";
    return to_string(c.scan_kind());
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
    if (stream) return;  // the values are checked as they are read (core/capture_stream.h)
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
    const std::size_t expected_rank = hformat_rank(h_format);
    if (expected_rank == 0) fail("H_format", "unknown H format " + std::to_string(static_cast<int>(h_format)));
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

}  // namespace nlos

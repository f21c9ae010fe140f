#include "analysis/layout.h"

#include <cmath>

#include "core/error.h"
#include "core/wall_frame.h"

namespace nlos::analysis {

bool Layout::confocal() const {
    if (!paired || lasers.size() != sensors.size()) return false;
    for (std::size_t i = 0; i < sensors.size(); ++i)
        if (length(lasers[i] - sensors[i]) > 1e-12) return false;
    return true;
}

std::vector<Vec3> wall_points(double w, double h, std::size_t nx, std::size_t ny) {
    std::vector<Vec3> out;
    out.reserve(nx * ny);
    for (std::size_t ix = 0; ix < nx; ++ix)
        for (std::size_t iy = 0; iy < ny; ++iy)
            out.emplace_back(-0.5 * w + (ix + 0.5) * w / nx, -0.5 * h + (iy + 0.5) * h / ny, 0.0);
    return out;
}

Layout confocal_layout(double w, double h, std::size_t nx, std::size_t ny) {
    Layout l;
    l.sensors = wall_points(w, h, nx, ny);
    l.lasers = l.sensors;
    l.paired = true;
    return l;
}

Layout laser_points_layout(const std::vector<Vec3>& lasers, double w, double h, std::size_t nx, std::size_t ny) {
    Layout l;
    l.lasers = lasers;
    l.sensors = wall_points(w, h, nx, ny);
    return l;
}

Layout exhaustive_layout(double lw, double lh, std::size_t lnx, std::size_t lny, double w, double h, std::size_t nx,
                         std::size_t ny) {
    Layout l;
    l.lasers = wall_points(lw, lh, lnx, lny);
    l.sensors = wall_points(w, h, nx, ny);
    return l;
}

Layout layout_of_capture(const Capture& c) {
    WallFrame f = wall_frame_of(c.sensor_grid);
    Layout l;
    for (auto& s : c.sensor_grid.xyz) l.sensors.push_back(f.to_local(s));
    for (auto& s : c.laser_grid.xyz) l.lasers.push_back(f.to_local(s));
    if (c.is_confocal()) {
        l.lasers = l.sensors;
        l.paired = true;
    } else if (c.is_laser_paired_to_sensor() && l.lasers.size() == l.sensors.size()) {
        l.paired = true;
    }
    for (auto* v : {&l.sensors, &l.lasers})
        for (auto& p : *v)
            if (std::abs(p.z) < 1e-6) p.z = 0;  // flatten round-off of the frame change
    return l;
}

void validate_layout(const Layout& l, const std::string& where) {
    if (l.sensors.empty()) throw InputError(where, "layout has no sensor points");
    if (l.lasers.empty()) throw InputError(where, "layout has no laser points");
    if (l.paired && l.lasers.size() != l.sensors.size())
        throw InputError(where, "paired layout needs as many laser points as sensor points");
    for (auto* v : {&l.sensors, &l.lasers})
        for (auto& p : *v) {
            if (!is_finite(p)) throw InputError(where, "layout point is not finite");
            if (std::abs(p.z) > 1e-9) throw InputError(where, "layout point is not on the wall plane z = 0");
        }
}

void validate_point(const Vec3& p, const std::string& where) {
    if (!is_finite(p)) throw InputError(where, "point is not finite");
    if (!(p.z > 0))
        throw InputError(where, "point must be in the hidden scene (z > 0), got z = " + std::to_string(p.z));
}

}  // namespace nlos::analysis

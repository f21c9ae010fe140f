// Measurement layouts for the analysis: laser and sensor points on the relay wall, in the wall's
// frame (the plane z = 0, hidden scene at z > 0). A layout is either paired (measurement i uses
// lasers[i] and sensors[i]; confocal when they coincide) or crossed (every laser with every sensor).
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include "core/capture.h"
#include "core/vec.h"

namespace nlos::analysis {

struct Layout {
    std::vector<Vec3> lasers, sensors;
    bool paired = false;

    std::size_t pairs() const { return paired ? sensors.size() : lasers.size() * sensors.size(); }
    bool confocal() const;
    // Calls f(laser, sensor) for every measured pair.
    template <class F>
    void for_each_pair(F&& f) const {
        if (paired) {
            for (std::size_t i = 0; i < sensors.size(); ++i) f(lasers[i], sensors[i]);
        } else {
            for (auto& l : lasers)
                for (auto& s : sensors) f(l, s);
        }
    }
};

// nx x ny points at cell centres of a w x h rectangle centred at the wall's origin.
std::vector<Vec3> wall_points(double w, double h, std::size_t nx, std::size_t ny);
// Confocal layout over a w x h aperture.
Layout confocal_layout(double w, double h, std::size_t nx, std::size_t ny);
// One or more laser points, every sensor of an nx x ny grid over w x h.
Layout laser_points_layout(const std::vector<Vec3>& lasers, double w, double h, std::size_t nx, std::size_t ny);
// Every laser of an lnx x lny grid over lw x lh with every sensor of an nx x ny grid over w x h.
Layout exhaustive_layout(double lw, double lh, std::size_t lnx, std::size_t lny, double w, double h, std::size_t nx,
                         std::size_t ny);
// The layout a capture measures, in its wall frame (core/wall_frame.h).
Layout layout_of_capture(const Capture& c);

// InputError naming `where` when the layout has no lasers or no sensors, the paired lists differ
// in length, or a point is not finite or not on the wall plane (|z| > 1e-9).
void validate_layout(const Layout& l, const std::string& where);
// InputError naming `where` when p is not in the hidden half-space (z <= 0) or not finite.
void validate_point(const Vec3& p, const std::string& where);

}  // namespace nlos::analysis

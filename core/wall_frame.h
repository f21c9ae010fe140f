// The relay wall's frame: origin at its centre, u (x) and v (y) along the wall, n its normal
// pointing into the hidden scene. Volumes live in this frame.
#pragma once
#include "core/capture.h"
#include "core/vec.h"

namespace nlos {

struct WallFrame {
    Vec3 center{0, 0, 0}, u{1, 0, 0}, v{0, 1, 0}, n{0, 0, 1};
    Vec3 to_local(const Vec3& p) const {
        Vec3 d = p - center;
        return {dot(d, u), dot(d, v), dot(d, n)};
    }
    Vec3 to_world(const Vec3& l) const { return center + u * l.x + v * l.y + n * l.z; }
};

// Frame of a capture's sensor grid: centre = mean of the points, n = mean normal, u along the
// grid's first axis (X_Y_3) or the world axis most orthogonal to n (lists).
WallFrame wall_frame_of(const WallGrid& g);

}  // namespace nlos

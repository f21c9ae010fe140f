// The scan's (laser, sensor) pairs: pair p indexes H's spatial axes in C order. Shared by every
// method that reads H pair by pair (backprojection, the confocal and midpoint cubes).
#pragma once
#include <cstddef>

#include "core/capture.h"

namespace nlos::recon {

// Laser and sensor point of scan pair p (p indexes H's spatial axes in C order).
struct PairIndex {
    std::size_t laser, sensor;
};
std::size_t pair_count(const Capture& c);
PairIndex pair_of(const Capture& c, std::size_t p);
// Path length outside the wall-to-wall legs for pair p: t_start, minus the device legs when the
// capture's times include them. Wall-to-wall path of bin k's start = k * delta_t + path_offset.
double path_offset(const Capture& c, std::size_t p);
// The shortest laser leg plus the shortest sensor leg (device to wall) when the capture's times
// include them, else 0: what turns its window into wall-to-wall path, to the earliest pair.
double shortest_device_legs(const Capture& c);

}  // namespace nlos::recon

#include "recon/scan_pairs.h"

#include <algorithm>

namespace nlos::recon {

std::size_t pair_count(const Capture& c) { return c.spatial_size(); }

PairIndex pair_of(const Capture& c, std::size_t p) {
    if (c.is_exhaustive()) {
        std::size_t s = c.sensor_grid.size();
        return {p / s, p % s};
    }
    if (c.laser_grid.size() == 1) return {0, p};
    return {p, p};
}

double path_offset(const Capture& c, std::size_t p) {
    double off = c.t_start;
    if (c.t_accounts_first_and_last_bounces) {
        PairIndex q = pair_of(c, p);
        off -= length(c.laser_grid.xyz[q.laser] - c.laser_xyz) + length(c.sensor_grid.xyz[q.sensor] - c.sensor_xyz);
    }
    return off;
}

double shortest_device_legs(const Capture& c) {
    if (!c.t_accounts_first_and_last_bounces) return 0;
    double dmin = 1e30, lmin = 1e30;
    for (auto& p : c.sensor_grid.xyz) dmin = std::min(dmin, length(p - c.sensor_xyz));
    for (auto& p : c.laser_grid.xyz) lmin = std::min(lmin, length(p - c.laser_xyz));
    return dmin + lmin;
}

}  // namespace nlos::recon

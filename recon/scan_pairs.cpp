#include "recon/scan_pairs.h"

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

}  // namespace nlos::recon

#include "core/wall_frame.h"

#include <cmath>

namespace nlos {

WallFrame wall_frame_of(const WallGrid& g) {
    WallFrame f;
    if (g.xyz.empty()) return f;
    Vec3 c, n;
    for (auto& p : g.xyz) c += p;
    for (auto& q : g.normals) n += q;
    c = c / static_cast<double>(g.xyz.size());
    n = length(n) > 0 ? normalize(n) : Vec3(0, 0, 1);
    Vec3 u;
    if (g.format == GridFormat::X_Y_3 && g.nx() > 1) {
        u = g.xyz[(g.nx() - 1) * g.ny()] - g.xyz[0];
    } else {
        u = std::abs(n.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
    }
    u = normalize(u - n * dot(u, n));
    f.center = c;
    f.n = n;
    f.u = u;
    f.v = cross(n, u);
    return f;
}

}  // namespace nlos

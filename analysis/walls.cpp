#include "analysis/walls.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/units.h"

namespace nlos::analysis {

namespace {

// Unit direction of the wall's half-line (y >= 0) for angle theta.
void wall_direction(double theta_deg, double& dx, double& dy) {
    double t = theta_deg * kPi / 180;
    dx = std::sin(t);
    dy = std::cos(t);
    if (dy < 0) {
        dx = -dx;
        dy = -dy;
    }
}

void check(const std::vector<double>& x0, std::size_t bins, double delta_t) {
    if (x0.empty()) throw InputError("--x0", "no sensor positions");
    if (bins == 0) throw InputError("--bins", "need at least one bin");
    if (!(delta_t > 0)) throw InputError("--delta-t", "bin width must be positive");
    for (double x : x0)
        if (!(x >= 0)) throw InputError("--x0", "sensor positions must be >= 0 (the aperture's side)");
}

}  // namespace

WallData wall_signal_count(double theta_deg, const std::vector<double>& x0, std::size_t bins, double delta_t) {
    check(x0, bins, delta_t);
    WallData d{theta_deg, x0, bins, delta_t, std::vector<double>(x0.size() * bins, 0.0)};
    double dx, dy;
    wall_direction(theta_deg, dx, dy);
    for (std::size_t s = 0; s < x0.size(); ++s)
        for (std::size_t i = 0; i < bins; ++i) {
            double R = (i + 0.5) * delta_t / 2;
            // |s d - (x0, 0)|^2 = R^2  ->  s^2 - 2 s x0 dx + x0^2 - R^2 = 0, roots with s >= 0.
            double b = x0[s] * dx, disc = b * b - x0[s] * x0[s] + R * R;
            if (disc < 0) continue;
            double q = std::sqrt(disc);
            int n = 0;
            if (b + q >= 0) ++n;
            if (q > 0 && b - q >= 0) ++n;
            d.g[s * bins + i] = n;
        }
    return d;
}

WallData wall_signal_simulated(double theta_deg, const std::vector<double>& x0, std::size_t bins, double delta_t,
                               double length, double ds, bool falloff) {
    check(x0, bins, delta_t);
    if (!(length > 0) || !(ds > 0)) throw InputError("--length", "wall length and step must be positive");
    WallData d{theta_deg, x0, bins, delta_t, std::vector<double>(x0.size() * bins, 0.0)};
    double dx, dy;
    wall_direction(theta_deg, dx, dy);
    std::size_t steps = static_cast<std::size_t>(std::ceil(length / ds));
    for (std::size_t s = 0; s < x0.size(); ++s) {
        for (std::size_t k = 0; k < steps; ++k) {
            double a = (k + 0.5) * ds;
            double wx = a * dx - x0[s], wy = a * dy;
            double r = std::sqrt(wx * wx + wy * wy);
            double t = 2 * r;
            long i = static_cast<long>(std::floor(t / delta_t));
            if (i < 0 || i >= static_cast<long>(bins)) continue;
            double w = ds;
            if (falloff) w /= r * r * r * r;
            d.g[s * bins + i] += w;
        }
        if (falloff)
            for (std::size_t i = 0; i < bins; ++i) {
                double R = (i + 0.5) * delta_t / 2;
                d.g[s * bins + i] *= R * R * R * R;
            }
    }
    return d;
}

std::vector<unsigned char> wall_support(const WallData& d, double threshold) {
    double mx = 0;
    for (double v : d.g) mx = std::max(mx, v);
    std::vector<unsigned char> s(d.g.size(), 0);
    for (std::size_t i = 0; i < d.g.size(); ++i) s[i] = d.g[i] > threshold * mx;
    return s;
}

}  // namespace nlos::analysis

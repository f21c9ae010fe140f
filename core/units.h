// Units: lengths in metres, time stored as optical path length in metres (t*c), as tal does.
// Picoseconds are accepted at the edges (configs, CLI) and converted once with these helpers.
#pragma once

namespace nlos {

constexpr double kSpeedOfLight = 299792458.0;  // m/s
constexpr double kPi = 3.14159265358979323846;
constexpr double kInvPi = 1.0 / kPi;

constexpr double ps_to_m(double ps) { return ps * 1e-12 * kSpeedOfLight; }
constexpr double m_to_ps(double m) { return m / kSpeedOfLight * 1e12; }

}  // namespace nlos

// The Hann taper every windowed spectrum in analysis/ uses: sample i of n, centred on cell centres.
// Its spectrum falls to half its peak exactly one bin off a line (the bound the MTF tests use).
#pragma once
#include <cmath>
#include <cstddef>

#include "core/units.h"

namespace nlos::analysis {

inline double hann(std::size_t i, std::size_t n) { return 0.5 - 0.5 * std::cos(2 * kPi * (i + 0.5) / n); }

}  // namespace nlos::analysis

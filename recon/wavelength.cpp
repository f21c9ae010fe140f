#include "recon/wavelength.h"

#include <cmath>
#include <string>

#include "core/error.h"

namespace nlos::recon {

bool below_sampling_limit(double wavelength, double spacing, const WavelengthRule& rule) {
    return !(wavelength >= 2.0 * spacing * (1 - rule.tolerance));
}

double resolve_wavelength(double requested, double spacing, bool allow_aliasing, const WavelengthRule& rule,
                          const std::function<double()>& auto_default) {
    if (std::isnan(requested)) return auto_default();
    if (!(requested > 0) || !std::isfinite(requested))
        throw InputError("--wavelength", "must be a positive number of metres");
    if (!allow_aliasing && below_sampling_limit(requested, spacing, rule))
        throw InputError("--wavelength", std::string(rule.what) + " " + std::to_string(requested) +
                                             " m is below twice the wall spacing (" + std::to_string(2 * spacing) +
                                             " m): " + rule.aliasing + " (--allow-aliasing to reconstruct anyway)");
    if (!(requested >= rule.min_path))
        throw InputError("--wavelength", std::string(rule.what) + " " + std::to_string(requested) +
                                             " m is below two time bins (" + std::to_string(rule.min_path) + " m)");
    return requested;
}

}  // namespace nlos::recon

// The phasor-field wavelength (--wavelength), resolved once for every phasor method (the RSD
// cameras through make_pulse, recon/rsd/phasor.h; pf-lct through pf_wavelength, recon/baselines/pf_lct.h).
// The methods differ only in their automatic default and in how they word a refusal, which each
// passes in; the checks of a given wavelength are these, in this order:
//  - positive and finite (InputError "--wavelength: must be a positive number of metres");
//  - at least twice the wall spacing (the smallest wavelength the wall samples, the thesis's
//    Sec. 2.2), within a relative `tolerance`, unless allow_aliasing;
//  - at least `min_path` metres (pf-lct: two time bins; 0: no such limit).
#pragma once
#include <functional>

namespace nlos::recon {

struct WavelengthRule {
    const char* what;      // how the refusal names it: "central wavelength", "phasor-field wavelength"
    const char* aliasing;  // what an aliased one would do: "the wall cannot sample it", "it would alias"
    double tolerance = 0;  // relative slack on twice the spacing
    double min_path = 0;   // metres; a given wavelength below it is refused ("below two time bins")
};

// `requested` NaN: auto_default() (the method's automatic wavelength); otherwise `requested`,
// checked as above against the wall `spacing`.
double resolve_wavelength(double requested, double spacing, bool allow_aliasing, const WavelengthRule& rule,
                          const std::function<double()>& auto_default);

// Whether a wavelength is below twice the spacing by more than the rule's tolerance (the
// undersampled case allow_aliasing lets through).
bool below_sampling_limit(double wavelength, double spacing, const WavelengthRule& rule);

}  // namespace nlos::recon

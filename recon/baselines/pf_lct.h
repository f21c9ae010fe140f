// Phasor fields in the LCT domain (the thesis's Fig. 2.9, row 3): each confocal time series is
// convolved with the phasor-field illumination, a Gaussian-modulated sinusoid of central
// wavelength lambda (metres of path) and `cycles` cycles,
//     K(t) = exp(i 2 pi t / lambda) exp(-t^2 / (2 sigma^2)),  sigma = cycles lambda / 6
// (so +-3 sigma holds `cycles` periods; K normalised to unit sum of its envelope), then
// backprojected with LCT's light-cone convolution (conj(F), no Wiener term) on the complex data;
// the magnitude is taken in the u = t^2 domain and resampled to depth, as the authors'
// cnlos_reconstruction.m (alg 3) does (their window: gausswin over cycles * lambda, sigma about
// cycles lambda / 6.7). Radiometric pre-scale t^4 as LCT when compensating (the authors' phasor
// fields use none: pass compensate_falloff = false to match).
// Peak memory: LCT's two padded complex64 arrays plus a complex copy of the cube.
#pragma once
#include <nlohmann/json.hpp>

#include "recon/baselines/lct.h"

namespace nlos::recon {

// Resolves the wavelength (recon/wavelength.h): auto (NaN) = 4 x the wall spacing or 4 bins,
// whichever is longer; InputError when an explicit value is below twice the spacing or below two
// bins (aliased).
double pf_wavelength(double requested, double spacing, double dt, bool allow_aliasing = false);

struct PfLctOptions {
    double wavelength = 0;
    double cycles = 4;
    bool compensate_falloff = true;
};

// Native grid as lct_reconstruct.
NativeVolume pf_lct_reconstruct(const ConfocalCube& cube, const PfLctOptions& o, nlohmann::json& info);

}  // namespace nlos::recon

// f-k migration (Lindell, Wetzstein, O'Toole, SIGGRAPH 2019) for confocal data, as the authors'
// fk.m in this project's units: data resampled to time samples t_k = k dt (bin centres
// interpolated), sqrt(max(0, tau) t^2) (the wave field of an exploding reflector with 1/r
// amplitude; plain sqrt without falloff compensation), zero padded to at least 2N per axis, 3D
// FFT, Stolt interpolation (linear, along each (kx, ky) column, in place) from temporal to
// depth frequency with the Jacobian kz / sqrt(...), inverse FFT, |.|^2.
// The data are real, so the forward FFT is real-to-complex in place: it yields exactly the
// non-negative temporal frequencies Stolt reads, and Stolt writes only positive depth
// frequencies, so the one-sided spectrum is mapped in place; the inverse runs over (kx, ky) on
// that array and then, per output column, over kz from a per-thread buffer.
// Peak memory: one px * py * (pn/2 + 1) complex64 array plus the cube and the volume, about half
// of the authors' full padded complex array.
#pragma once
#include <nlohmann/json.hpp>

#include "recon/baselines/lct.h"

namespace nlos::recon {

double fk_memory_bytes(const PaddedShape& s);

// Native grid: the cube's wall points, depths z_q = q dt / 2.
NativeVolume fk_reconstruct(const ConfocalCube& cube, bool compensate_falloff, nlohmann::json& info);

}  // namespace nlos::recon

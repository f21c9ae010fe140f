// Phasor-field backprojection: the thesis's RSD (Eq. 2.10) summed directly over the measured wall
// points, for captures the lattice engine (rsd_driver.h) cannot take: point lists, irregular or
// non-planar scans, paired laser and sensor spots (the phasor-field backprojection of the papers on
// irregular relay surfaces). For every voxel x_v and scan pair p = (x_l, x_s)
//     P(x_v) = sum_p w_p(x_v) P_p(|x_v - x_l| + |x_v - x_s|),
//     P_p(tau) = sum_Omega P_F(Omega) H_F,p(Omega) e^{i Omega tau} dOmega / 2pi,
// i.e. each histogram filtered by the virtual illumination pulse (Eq. 2.11-2.12, the same band and
// pulse as rsd) and read at the voxel's wall-to-wall path: the illumination focused on x_v at time
// zero (Eq. 2.16, 2.18) and the RSD kernel's phase e^{i Omega r_s}. The image is |P(x_v)|.
// w_p = h^2 / r_s: the RSD kernel's 1/r on the sensor leg (confocal data: the doubled-distance
// kernel's 1/r, Eq. 2.20; the illumination is focused by delay alone, Eq. 2.18) times the area
// element of the wall spacing h (wall_spacing: the lattice's, or the mean nearest-neighbour
// distance of a list), so that on a lattice the sum is the lattice engine's, value for value (it
// evaluates the same convolution integral). Points are not weighted by their local density.
//
// P_p is sampled at 32 samples per period of the band's highest frequency (its inverse DFT over
// the band, zero-padded) and read by linear interpolation between samples: relative error below
// (pi/32)^2 / 2 = 0.5 % of a term. O(voxels x pairs): float32, vectorised over depth.
#pragma once
#include <string>

#include "core/capture.h"
#include "core/volume.h"
#include "recon/method.h"

namespace nlos::recon {

// Why the lattice engine cannot take this capture ("" when it can): a list, a non-planar or
// irregular grid, or paired non-confocal spots.
std::string off_lattice_reason(const Capture& c);

// rsd's volume by direct summation (Params: the volume, wavelength, cycles, spectrum threshold,
// background, threads, memory budget). `reason` is recorded in Volume.info.
Volume phasor_backproject(const Capture& c, const Params& p, const std::string& reason);

}  // namespace nlos::recon

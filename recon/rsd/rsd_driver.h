// The phasor-field virtual cameras (the thesis, Ch. 2) on the spectral RSD engine (rsd_spectral.h).
//
//  Gated     (`rsd`, `rsd-fresnel`, `rsd-perspective`): the confocal time-gated camera, virtual
//            light focused at each voxel, |P(x_v)| with
//            - confocal data: the RSD with doubled distances (Eq. 2.20): wavenumber 2 Omega, t = 0;
//            - single-laser data: a virtual point source at the laser point, the field time-gated
//              at t = |x_v - x_ls| (Eq. 2.15-2.16);
//            - exhaustive data: every laser point's sub-capture is reconstructed as single-laser data
//              and the complex gated fields are summed over laser points. This is the illumination of
//              Eq. 2.18 (focused on x_v) over the whole laser grid; single-laser data is its
//              one-point case and confocal data its diagonal.
//  Transient (`rsd-transient`): the 4D field |P(x_v, t)| (Eq. 2.15), frames t on the capture's bins.
//            Single-laser: t is the path from the virtual source (the frame t = |x_v - x_ls| is the
//            gated image). Confocal: P(x_v, t) = sum_Omega e^{i Omega (t - 2 z_v)} R_2Omega, the
//            movie of a planar virtual pulse reaching depth t/2 at time t (the frame t = 2 z_v is
//            the gated image).
//  Photo     (`rsd-photo`): sum over frequencies (and laser points) of |P_F(x_v, Omega)|^2, no time
//            gating and no illumination position (confocal data still propagates at 2 Omega).
// The image is |P| (the thesis omits the square, which only changes contrast).
#pragma once
#include "core/capture.h"
#include "core/volume.h"
#include "recon/method.h"
#include "recon/rsd/rsd_kernel.h"

namespace nlos::recon {

enum class RsdCamera { Gated, Transient, Photo };

struct RsdOptions {
    RsdCamera camera = RsdCamera::Gated;
    KernelKind kernel = KernelKind::Rsd;
    bool perspective = false;
};

Volume run_rsd(const Capture& c, const Params& p, const RsdOptions& o);

}  // namespace nlos::recon

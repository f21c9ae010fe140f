// The phasor-field RSD methods' entries (rsd, rsd-transient, rsd-photo, rsd-perspective, rsd-fresnel):
// one camera of recon/rsd/rsd_driver.h each, with its kernel and sampling.
#include "recon/method.h"
#include "recon/rsd/rsd_driver.h"

namespace nlos::recon {

namespace {

MethodInfo rsd_entry(const char* name, const char* description, RsdOptions o) {
    return {name, description, [o](const Capture& c, const Params& p) { return run_rsd(c, p, o); }, true};
}

}  // namespace

std::vector<MethodInfo> rsd_methods() {
    return {
        rsd_entry("rsd",
                  "phasor-field RSD, time-gated camera focused at each voxel (confocal: doubled distances, Eq. 2.20; "
                  "single laser: gate t = |x_v - x_ls|, Eq. 2.16; exhaustive: coherent sum over laser points)",
                  {RsdCamera::Gated, KernelKind::Rsd, false}),
        rsd_entry("rsd-fresnel", "phasor-field RSD with the Fresnel (paraxial) kernel (Fig. 2.9)",
                  {RsdCamera::Gated, KernelKind::Fresnel, false}),
        rsd_entry(
            "rsd-perspective",
            "phasor-field RSD, fractional sampling: lateral spacing grows with depth to voxel/alpha (Eq. 3.7-3.15)",
            {RsdCamera::Gated, KernelKind::Rsd, true}),
        rsd_entry("rsd-photo", "phasor-field photography camera: frequency-wise intensities summed, no time gating",
                  {RsdCamera::Photo, KernelKind::Rsd, false}),
        rsd_entry("rsd-transient", "phasor-field transient camera: the 4D field |P(x_v, t)| (Eq. 2.15), a movie",
                  {RsdCamera::Transient, KernelKind::Rsd, false}),
    };
}

}  // namespace nlos::recon

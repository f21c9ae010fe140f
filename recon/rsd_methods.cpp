// Phasor-field RSD methods register here (rsd, rsd-transient, rsd-photo, rsd-perspective, rsd-fresnel).
#include "recon/method.h"

namespace nlos::recon {

void register_rsd_methods(std::vector<MethodInfo>& out) {}

}  // namespace nlos::recon

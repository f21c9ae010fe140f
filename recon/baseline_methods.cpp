// Baseline methods register here (bp, fbp, lct, fk, pf-lct).
#include "recon/method.h"

namespace nlos::recon {

void register_baseline_methods(std::vector<MethodInfo>& out) {}

}  // namespace nlos::recon

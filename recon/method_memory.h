// The memory check a method makes before its heavy work.
#pragma once
#include <string>

#include "recon/method.h"

namespace nlos::recon {

// Memory check before heavy work: `bytes` against Params::max_memory_bytes (when set) and the
// machine's available memory. InputError naming the method otherwise.
void check_method_memory(double bytes, const Params& p, const std::string& what);

}  // namespace nlos::recon

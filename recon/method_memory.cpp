#include "recon/method_memory.h"

#include "core/error.h"
#include "core/format.h"
#include "core/memory.h"
#include "core/progress.h"

namespace nlos::recon {

void check_method_memory(double bytes, const Params& p, const std::string& what) {
    const std::string where = "--method " + p.method;
    if (p.max_memory_bytes > 0 && bytes > p.max_memory_bytes)
        throw InputError(where, what + " needs " + format_bytes(bytes) + ", more than the limit of " +
                                    format_bytes(p.max_memory_bytes));
    check_fits_in_memory(bytes, where, what);
}

}  // namespace nlos::recon

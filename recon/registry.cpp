#include <algorithm>

#include "core/error.h"
#include "core/progress.h"
#include "core/threads.h"
#include "recon/method.h"

namespace nlos::recon {

const Registry<MethodInfo>& methods() {
    static const Registry<MethodInfo> all = [] {
        std::vector<MethodInfo> v = rsd_methods();
        for (MethodInfo& m : baseline_methods()) v.push_back(std::move(m));
        std::sort(v.begin(), v.end(), [](auto& a, auto& b) { return a.name < b.name; });
        // Each entry runs with Params::method set to its own name (it names the method in errors and info),
        // after the one check of Params::threads (core/threads.h) every method relies on.
        // Its info's run_time_s is the whole call, timed here: the method's set-up, its work and the
        // release of its buffers (the destructors of its locals run before it returns; freeing a few
        // hundred MiB of touched scratch is milliseconds, a tenth of rsd's time at 64 x 64).
        for (MethodInfo& m : v)
            m.run = [name = m.name, run = std::move(m.run)](const Capture& c, const Params& p) {
                check_thread_count(p.threads);
                const Timer timer;
                Params q = p;
                q.method = name;
                Volume out = run(c, q);
                out.info["run_time_s"] = timer.seconds();
                return out;
            };
        return Registry<MethodInfo>(std::move(v));
    }();
    return all;
}

const MethodInfo& find_method(const std::string& name) { return methods().get(name, "--method", "method"); }

}  // namespace nlos::recon

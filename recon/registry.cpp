#include <algorithm>

#include "core/error.h"
#include "recon/method.h"

namespace nlos::recon {

const Registry<MethodInfo>& methods() {
    static const Registry<MethodInfo> all = [] {
        std::vector<MethodInfo> v = rsd_methods();
        for (MethodInfo& m : baseline_methods()) v.push_back(std::move(m));
        std::sort(v.begin(), v.end(), [](auto& a, auto& b) { return a.name < b.name; });
        // Each entry runs with Params::method set to its own name (it names the method in errors and info).
        for (MethodInfo& m : v)
            m.run = [name = m.name, run = std::move(m.run)](const Capture& c, const Params& p) {
                Params q = p;
                q.method = name;
                return run(c, q);
            };
        return Registry<MethodInfo>(std::move(v));
    }();
    return all;
}

const MethodInfo& find_method(const std::string& name) { return methods().get(name, "--method", "method"); }

}  // namespace nlos::recon

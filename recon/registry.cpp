#include <algorithm>

#include "core/error.h"
#include "recon/method.h"

namespace nlos::recon {

const std::vector<MethodInfo>& methods() {
    static const std::vector<MethodInfo> all = [] {
        std::vector<MethodInfo> v;
        register_rsd_methods(v);
        register_baseline_methods(v);
        std::sort(v.begin(), v.end(), [](auto& a, auto& b) { return a.name < b.name; });
        return v;
    }();
    return all;
}

const MethodInfo& find_method(const std::string& name) {
    for (auto& m : methods())
        if (m.name == name) return m;
    std::string known;
    for (auto& m : methods()) known += (known.empty() ? "" : ", ") + m.name;
    throw InputError("--method", "unknown method '" + name + "' (known: " + known + ")");
}

}  // namespace nlos::recon

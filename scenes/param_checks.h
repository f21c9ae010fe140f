// Parameter checks shared by the scene generators: each throws InputError("scene <kind>: <name>").
#pragma once
#include <cmath>
#include <initializer_list>
#include <sstream>
#include <string>
#include <utility>

#include "core/error.h"
#include "core/vec.h"

namespace nlos::scenes {

inline std::string param_where(const std::string& kind, const std::string& name) {
    return "scene " + kind + ": " + name;
}
inline std::string num(double v) {
    std::ostringstream o;
    o << v;
    return o.str();
}
inline void require_finite(const std::string& kind, const std::string& name, double v) {
    if (!std::isfinite(v)) throw InputError(param_where(kind, name), "must be a finite number");
}
inline void require_finite(const std::string& kind, const std::string& name, const Vec3& v) {
    if (!is_finite(v)) throw InputError(param_where(kind, name), "must be finite");
}
inline void require_positive(const std::string& kind, const std::string& name, double v) {
    if (!(std::isfinite(v) && v > 0)) throw InputError(param_where(kind, name), "must be positive, got " + num(v));
}
// Each (name, value) of `values` in turn, as above.
inline void require_positive(const std::string& kind, std::initializer_list<std::pair<const char*, double>> values) {
    for (auto& [name, v] : values) require_positive(kind, name, v);
}
inline void require_nonnegative(const std::string& kind, const std::string& name, double v) {
    if (!(std::isfinite(v) && v >= 0)) throw InputError(param_where(kind, name), "must be >= 0, got " + num(v));
}
inline void require_albedo(const std::string& kind, const std::string& name, double v) {
    if (!(v >= 0 && v <= 1)) throw InputError(param_where(kind, name), "must be in [0, 1], got " + num(v));
}

}  // namespace nlos::scenes

// The generator kinds of `nlos scene`, their parameters with defaults (as text), and building a
// scene from parameter strings. Unknown kinds, unknown parameters and malformed values are
// InputErrors naming the kind and parameter.
#pragma once
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "scenes/mesh.h"

namespace nlos::scenes {

struct ParamSpec {
    std::string name, default_value, help;
};

struct SceneKind {
    std::string name, description;
    std::vector<ParamSpec> params;
};

const std::vector<SceneKind>& scene_kinds();
const SceneKind* find_scene_kind(const std::string& name);

// Builds the scene of `kind`; parameters missing from `values` take their defaults.
SceneModel build_scene(const std::string& kind, const std::map<std::string, std::string>& values);

// A text table of every kind and parameter with its default, for --help.
std::string scene_kinds_help();

}  // namespace nlos::scenes

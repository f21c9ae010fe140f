// The generator kinds of `nlos scene`: one table (core/registry.h) of entries, each with its
// parameters (name, default as text, help) and the function that builds its scene from them.
// A kind reads its parameters as text, the form the CLI and nlos.scene() give them; a dataset
// family that draws a kind's numbers (dataset/families.h) writes them so that they read back
// exactly. Unknown kinds, unknown parameters and malformed values are InputErrors naming the
// kind and parameter; an unknown kind is never built as another.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "core/registry.h"
#include "scenes/mesh.h"

namespace nlos::scenes {

struct ParamSpec {
    std::string name, default_value, help;
    bool integer = false;  // a whole number (read with SceneArgs::integer)
};

// Typed access to one kind's parameter strings with the defaults filled in (scene_kinds.cpp).
class SceneArgs;

struct SceneKind {
    std::string name, description;
    std::vector<ParamSpec> params;
    SceneModel (*build)(const SceneArgs&);
};

// Every kind, in the order of `nlos scene --help`.
const Registry<SceneKind>& scene_kinds();

// Builds the scene of `kind` (InputError "scene" listing the known kinds if there is none);
// parameters missing from `values` take their defaults.
SceneModel build_scene(const std::string& kind, const std::map<std::string, std::string>& values);

// A text table of every kind and parameter with its default, for --help.
std::string scene_kinds_help();

}  // namespace nlos::scenes

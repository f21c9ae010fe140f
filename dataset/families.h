// Scene families of a dataset: one table (core/registry.h, family_kinds()) of entries, each with
// its parameters (config key, default, integer), the checks of its config entry, and the function
// that draws an item's hidden scene from the item's keyed draws.
//
//  letters      a string of stroke-font letters / digits (one of `strings`, or `length` characters
//               drawn from `charset`) as thin plates
//  patches      `count` planar rectangles, each with its own size, position and rotation
//  composition  `count` objects (patch, box, sphere, letter) in depth order, laterally
//               overlapping so that nearer objects occlude farther ones
//  shelf, room  the scene kinds of those names (scenes/scene_kinds.h) with every parameter drawn:
//               their parameters, defaults and checks are the kind's, built by the kind itself
//  models       glTF models from `folder`, each placed with a drawn pose, scale and material
//
// Placement (letters, patches, composition, models): x, y (metres), depth (z of the centre),
// yaw_deg / pitch_deg / roll_deg (scenes/mesh.h Rotation); material: albedo, metallic, roughness.
#pragma once
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/config.h"
#include "core/registry.h"
#include "dataset/params.h"
#include "scenes/mesh.h"

namespace nlos::dataset {

struct FamilySpec;
struct FamilyScene;

struct FamilyParam {
    std::string key;  // the config key
    double value;     // its default
    bool integer;
};

// One entry of the family table.
struct FamilyKind {
    std::string name, description;
    std::vector<FamilyParam> params;  // parsed in this order, before `parse` runs
    bool placed;                      // has the placement and material parameters (and double_sided)
    // Checks the parsed parameters, reads the entry's other keys into the spec and returns the
    // bounding radius of the largest object it can draw (placed families: checked against depth).
    double (*parse)(ConfigNode& n, const std::string& base_dir, FamilySpec& f);
    // Adds the scene, its drawn parameters and its objects to `out`.
    void (*build)(const FamilySpec& f, const Draw& d, FamilyScene& out);
};

// Every family, in the order of the list above.
const Registry<FamilyKind>& family_kinds();

struct ModelMesh {  // a user model, centred on its bounding box and scaled to largest extent 1
    std::string file;
    std::vector<Vec3> positions;  // three per triangle
};

struct FamilySpec {
    const FamilyKind* family = nullptr;  // its entry in family_kinds()
    std::string name;                    // the family's config name
    std::string where;                   // "file: families[i]" for messages
    double weight = 1;
    std::map<std::string, Param> params;
    std::vector<std::string> strings, kinds;  // letters' strings; composition's object kinds
    std::string charset;
    std::string folder;             // models: as resolved
    std::vector<ModelMesh> models;  // models: loaded, sorted by file name
    bool double_sided = true;
    const Param& p(const std::string& key) const { return params.at(key); }
    // Everything that shapes the drawn scenes (models by file name; their bytes are hashed
    // by the spec's digest), not where the models folder is.
    nlohmann::json to_json() const;
};

// Parses and validates one entry of "families" (an unknown family, listing the known ones; unknown
// keys, ranges, fit in front of the wall, models folder); base_dir resolves the models folder.
// Builds the scene at the parameters' extremes so that a generator's own checks fail here, before
// any rendering.
FamilySpec parse_family(ConfigNode& n, const std::string& base_dir);

struct FamilyScene {
    scenes::SceneModel scene;
    nlohmann::json params;   // what was drawn
    nlohmann::json objects;  // per object: kind, name(s), centre, rotation, size, material
};
FamilyScene make_family_scene(const FamilySpec& f, const Draw& d);

}  // namespace nlos::dataset

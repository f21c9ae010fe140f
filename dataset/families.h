// Scene families of a dataset: each draws a hidden scene from an item's keyed draws.
//
//  letters      a string of stroke-font letters / digits (one of `strings`, or `length` characters
//               drawn from `charset`) as thin plates
//  patches      `count` planar rectangles, each with its own size, position and rotation
//  composition  `count` objects (patch, box, sphere, letter) in depth order, laterally
//               overlapping so that nearer objects occlude farther ones
//  shelf, room  the scenes/ shelf and room generators with their dimensions drawn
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
#include "dataset/params.h"
#include "scenes/mesh.h"

namespace nlos::dataset {

enum class Family { Letters, Patches, Composition, Shelf, Room, Models };

struct ModelMesh {  // a user model, centred on its bounding box and scaled to largest extent 1
    std::string file;
    std::vector<Vec3> positions;  // three per triangle
};

struct FamilySpec {
    Family family = Family::Letters;
    std::string name;   // the family's config name
    std::string where;  // "file: families[i]" for messages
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

// Parses and validates one entry of "families" (unknown keys, ranges, fit in front of the wall,
// models folder); base_dir resolves the models folder. Builds the scene at the parameters'
// extremes so that a generator's own checks fail here, before any rendering.
FamilySpec parse_family(ConfigNode& n, const std::string& base_dir);

struct FamilyScene {
    scenes::SceneModel scene;
    nlohmann::json params;   // what was drawn
    nlohmann::json objects;  // per object: kind, name(s), centre, rotation, size, material
};
FamilyScene make_family_scene(const FamilySpec& f, const Draw& d);

const std::vector<std::string>& family_names();

}  // namespace nlos::dataset

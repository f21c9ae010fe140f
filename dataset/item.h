// One dataset item: its plan (a pure function of the dataset config and the item index), its
// files, whether they are complete, and rendering it (in one process, or with its laser points
// split over the ranks of a Comm).
//
// Files of item i in <output_dir>/items/: item_<i>.gltf (the scene), item_<i>.h5 (the capture,
// tal schema, with ground truth and the item's parameters in scene_info; per-bounce captures
// item_<i>_bounce<k>.h5 with render.per_bounce) and item_<i>.json (the sidecar: parameters,
// object transforms, totals, timing). Each is written atomically and the sidecar last, so an item
// is complete exactly when its sidecar matches the config and every file it names reads back.
// Captures and scenes hold nothing time- or host-dependent: regenerating an item gives the same
// bytes; timings live in the sidecar only.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dataset/comm.h"
#include "dataset/families.h"
#include "dataset/spec.h"
#include "render/render.h"

namespace nlos::dataset {

struct ItemPaths {
    std::string stem;                     // "item_000042"
    std::string scene, capture, sidecar;  // absolute (under output_dir/items)
    std::vector<std::string> bounces;     // per-bounce captures, if any
    std::string failed;                   // "<stem>.failed.json": the last error, if any
};

struct ItemPlan {
    std::size_t index = 0;
    std::uint64_t seed = 0;
    std::size_t family = 0;  // index into DatasetSpec::families
    FamilyScene scene;
    nlohmann::json capture;  // the item's capture config (scene relative to the items folder)
    ItemPaths paths;
};

std::string items_dir(const DatasetSpec& s);
ItemPaths item_paths(const DatasetSpec& s, std::size_t i, const nlohmann::json& capture);
ItemPlan plan_item(const DatasetSpec& s, std::size_t i);

// True if the sidecar names this item, seed and config digest and every file reads back valid.
bool item_complete(const DatasetSpec& s, const ItemPlan& plan);

// Renders the item and writes its files; returns the sidecar. Removes stale temporary files of
// the item first. With `comm` of several ranks every rank must call it: each traces a range of
// the laser points and rank 0 gathers them and writes the files (others return null).
nlohmann::json render_item(const DatasetSpec& s, const ItemPlan& plan, const render::RenderRun& run,
                           Comm* comm = nullptr);

// Writes `text` to `path` atomically (temporary file, then rename); Error naming the path on failure.
void write_text(const std::string& path, const std::string& text);

}  // namespace nlos::dataset

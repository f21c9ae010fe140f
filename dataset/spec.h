// The dataset config (docs/dataset.md): name, seed, item count, output folder, scene families
// with their parameter ranges, and the capture template. Parsed strictly and validated in full
// (every range, every family's fit in front of the wall, the capture template at its extremes)
// so that a bad config fails before anything is rendered.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dataset/families.h"

namespace nlos::dataset {

struct DatasetSpec {
    std::string file;  // the config file (messages, manifest)
    std::string name;
    std::uint64_t seed = 1;
    std::size_t items = 0;
    std::string output_dir;  // resolved against the config's directory (or the override)
    std::vector<FamilySpec> families;
    nlohmann::json capture = nlohmann::json::object();  // the capture template
    nlohmann::json json;                                // the config as given
    // Hash of everything that determines the items (seed, families, capture template, and the
    // models' contents), so that an item made under another config is never taken as complete.
    std::string digest;
};

// output_override: if non-empty, replaces "output_dir".
DatasetSpec load_dataset_spec(const std::string& path, const std::string& output_override = "");
DatasetSpec parse_dataset_spec(const nlohmann::json& j, const std::string& file, const std::string& base_dir,
                               const std::string& output_override = "");

}  // namespace nlos::dataset

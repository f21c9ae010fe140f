// The dataset's manifest and summary, rebuilt from the item sidecars so that shards, ranks and
// reruns all end in one consistent pair of files:
//  - <output_dir>/manifest.jsonl: one JSON object per complete item, in item order (the sidecar:
//    item, seed, family, parameters, objects, capture config, files relative to output_dir,
//    totals, timing);
//  - <output_dir>/summary.json: counts (items, complete, missing, failed), summed render time,
//    the failures with their errors, and the last run's statistics.
#pragma once
#include <nlohmann/json.hpp>

#include "dataset/spec.h"

namespace nlos::dataset {

// Scans the sidecars (a sidecar of another config digest counts as missing); writes both files
// atomically and returns the summary. `last_run` (may be null) is stored as summary.last_run.
nlohmann::json rebuild_manifest(const DatasetSpec& s, const nlohmann::json& last_run);

}  // namespace nlos::dataset

// Running a dataset: which items this process renders (shard k of n, then rank r of the Comm),
// skipping complete items, recording failures, and rebuilding the manifest at the end.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "dataset/comm.h"
#include "dataset/spec.h"

namespace nlos::dataset {

struct RunOptions {
    std::size_t shard = 0, shards = 1;  // items i with i % shards == shard
    std::vector<std::size_t> only;      // non-empty: just these items (regeneration)
    std::size_t limit = 0;              // > 0: render at most this many items (per process)
    bool split_points = false;          // with several ranks: split each item's laser points
    bool force = false;                 // redo complete items too
    int threads = 0;
    bool quiet = false;
};

struct RunStats {
    std::size_t assigned = 0, rendered = 0, skipped = 0, failed = 0, left = 0;  // left: not reached (limit)
    double seconds = 0;
    std::vector<std::pair<std::size_t, std::string>> failures;
    nlohmann::json to_json() const;
};

// "k/n" -> (k, n); InputError naming --shard for anything else.
void parse_shard(const std::string& text, std::size_t& k, std::size_t& n);

// Renders this process's items. Every rank of `comm` must call it; the returned stats are summed
// over the ranks (after all are done). The caller rebuilds the manifest (dataset/manifest.h).
RunStats run_dataset(const DatasetSpec& s, const RunOptions& o, Comm& comm);

}  // namespace nlos::dataset

#include "dataset/dataset_job.h"

#include <cstdio>

#include "core/error.h"
#include "core/format.h"
#include "core/progress.h"
#include "dataset/item.h"
#include "dataset/manifest.h"
#include "dataset/runner.h"

namespace nlos::dataset {

std::unique_ptr<Comm> DatasetJob::open_comm() const {
    if (!mpi_available() && launched_by_mpirun() && launcher_size() > 1)
        throw InputError("mpirun", "started as " + std::to_string(launcher_size()) +
                                       " processes, but this nlos was built without MPI: each would render every "
                                       "item; use --shard k/n, or build with MPI");
    return (mpi || (launched_by_mpirun() && mpi_available())) ? make_mpi_comm() : make_serial_comm();
}

bool DatasetJob::run(Comm& comm, bool& validated) const {
    std::size_t k = 0, n = 1;
    parse_shard(shard, k, n);
    const DatasetSpec s = load_dataset_spec(config, output);
    validated = true;
    if (check) {
        check_items(s, comm.rank() == 0);
        return true;
    }
    return render_items(s, comm);
}

void DatasetJob::check_items(const DatasetSpec& s, bool root) const {
    std::size_t tris = 0;
    for (std::size_t i = 0; i < s.items; ++i) {
        ItemPlan p = plan_item(s, i);
        for (auto& m : p.scene.scene.meshes) tris += m.triangle_count();
    }
    if (root)
        std::printf("dataset %s: %zu items, %zu families, output %s, digest %s, %zu triangles in all: OK\n",
                    s.name.c_str(), s.items, s.families.size(), s.output_dir.c_str(), s.digest.c_str(), tris);
}

bool DatasetJob::render_items(const DatasetSpec& s, Comm& comm) const {
    RunStats st;
    if (!manifest) {
        RunOptions o;
        parse_shard(shard, o.shard, o.shards);
        o.only = items;
        o.limit = limit;
        o.split_points = split;
        o.force = force;
        o.threads = threads;
        o.quiet = quiet;
        st = run_dataset(s, o, comm);
    }
    if (comm.rank() != 0) return st.failed == 0;
    nlohmann::json last = st.to_json();
    last["shard"] = shard;
    last["processes"] = comm.describe();
    last["threads"] = threads;
    nlohmann::json sum = rebuild_manifest(s, manifest ? nlohmann::json() : last);
    if (!quiet || st.failed > 0)
        std::fprintf(stderr,
                     "dataset %s: this run (shard %s, %s): %zu rendered, %zu skipped, %zu failed, %zu left in %s; "
                     "manifest: %zu of %zu items complete, %zu failed, %zu missing\n",
                     s.name.c_str(), shard.c_str(), comm.describe().c_str(), st.rendered, st.skipped, st.failed,
                     st.left, format_seconds(st.seconds).c_str(), sum["complete"].get<std::size_t>(), s.items,
                     sum["failed"].get<std::size_t>(), sum["missing"].get<std::size_t>());
    return st.failed == 0;
}

// --- The declarations -----------------------------------------------------------------------------

namespace {

using render::OptionCheck;
using render::OptionPlace;
using render::OptionType;

// One declaration: flags, type, the field (a captureless lambda), help (no Python face: no
// docstring paragraph).
DatasetOption opt(std::string flags, OptionType type, render::JobFieldRef<DatasetJob> field, std::string help,
                  OptionCheck check = OptionCheck::None) {
    return {std::move(flags), "", type, field, std::move(help), OptionPlace::Optional, check, "", false};
}

// clang-format off
#define NLOS_FIELD(expr) (+[](DatasetJob& j) -> auto& { return j.expr; })
// clang-format on

std::vector<DatasetOption> declare() {
    using T = OptionType;
    std::vector<DatasetOption> t;
    t.push_back(opt("config", T::Path, NLOS_FIELD(config), "Dataset config (JSON; see docs/dataset.md)"));
    t.back().place = OptionPlace::Positional;
    t.push_back(
        opt("-o,--output-dir", T::Path, NLOS_FIELD(output), "Output folder (default: the config's \"output_dir\")"));
    t.push_back(opt("--shard", T::Text, NLOS_FIELD(shard), "Render only items i with i % n == k (job arrays)"));
    t.push_back(
        opt("--item", T::Items, NLOS_FIELD(items), "Render only these items (repeatable; regenerates them alone)"));
    t.push_back(opt("--limit", T::Count, NLOS_FIELD(limit), "Render at most N items in this run (per process)"));
    t.push_back(opt("--threads", T::Integer, NLOS_FIELD(threads),
                    "Worker threads per process (0: all cores); outputs do not depend on it",
                    OptionCheck::NonNegative));
    t.push_back(opt("--split-points", T::Flag, NLOS_FIELD(split),
                    "Under MPI: split each item's scan points over the ranks (large captures)"));
    t.push_back(opt("--mpi", T::Flag, NLOS_FIELD(mpi), "Initialise MPI even if no MPI launcher is detected"));
    t.push_back(opt("--force", T::Flag, NLOS_FIELD(force), "Redo items that are already complete"));
    t.push_back(
        opt("--check", T::Flag, NLOS_FIELD(check), "Validate the config and draw every item's scene; render nothing"));
    t.push_back(opt("--manifest-only", T::Flag, NLOS_FIELD(manifest),
                    "Only rebuild manifest.jsonl and summary.json (after a job array)"));
    t.push_back(opt("-q,--quiet", T::Flag, NLOS_FIELD(quiet), "No per-item progress lines"));
    return t;
}

#undef NLOS_FIELD

}  // namespace

const std::vector<DatasetOption>& dataset_options() {
    static const std::vector<DatasetOption> t = declare();
    return t;
}

}  // namespace nlos::dataset

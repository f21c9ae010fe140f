// nlos dataset cfg.json [-o dir] [--shard k/n] [--item i ...] [--limit N] [--threads N]
//              [--split-points] [--mpi] [--force] [--check] [--manifest-only] [--quiet]
#include <cstdio>
#include <memory>

#include "apps/command.h"
#include "core/error.h"
#include "core/progress.h"
#include "dataset/comm.h"
#include "dataset/item.h"
#include "dataset/manifest.h"
#include "dataset/runner.h"
#include "dataset/spec.h"

namespace {

struct DatasetArgs {
    std::string config, output, shard = "0/1";
    std::vector<std::size_t> items;
    std::size_t limit = 0;
    int threads = 0;
    bool split = false, mpi = false, force = false, check = false, manifest = false, quiet = false;
};

// `validated` is set once the arguments and the config have passed: errors before that happen on
// every rank alike; errors after it may be one rank's alone.
int run(const DatasetArgs& a, nlos::dataset::Comm& comm, bool& validated) {
    using namespace nlos::dataset;
    RunOptions o;
    parse_shard(a.shard, o.shard, o.shards);
    DatasetSpec s = load_dataset_spec(a.config, a.output);
    validated = true;
    const bool root = comm.rank() == 0;
    if (a.check) {
        // Draws every item's parameters and scene: nothing is rendered or written.
        std::size_t tris = 0;
        for (std::size_t i = 0; i < s.items; ++i) {
            ItemPlan p = plan_item(s, i);
            for (auto& m : p.scene.scene.meshes) tris += m.triangle_count();
        }
        if (root)
            std::printf("dataset %s: %zu items, %zu families, output %s, digest %s, %zu triangles in all: OK\n",
                        s.name.c_str(), s.items, s.families.size(), s.output_dir.c_str(), s.digest.c_str(), tris);
        return 0;
    }
    RunStats st;
    if (!a.manifest) {
        o.only = a.items;
        o.limit = a.limit;
        o.split_points = a.split;
        o.force = a.force;
        o.threads = a.threads;
        o.quiet = a.quiet;
        st = run_dataset(s, o, comm);
    }
    if (!root) return st.failed > 0 ? 1 : 0;
    nlohmann::json last = st.to_json();
    last["shard"] = a.shard;
    last["processes"] = comm.describe();
    last["threads"] = a.threads;
    nlohmann::json sum = rebuild_manifest(s, a.manifest ? nlohmann::json() : last);
    if (!a.quiet || st.failed > 0)
        std::fprintf(stderr,
                     "dataset %s: this run (shard %s, %s): %zu rendered, %zu skipped, %zu failed, %zu left in %s; "
                     "manifest: %zu of %zu items complete, %zu failed, %zu missing\n",
                     s.name.c_str(), a.shard.c_str(), comm.describe().c_str(), st.rendered, st.skipped, st.failed,
                     st.left, nlos::format_seconds(st.seconds).c_str(), sum["complete"].get<std::size_t>(), s.items,
                     sum["failed"].get<std::size_t>(), sum["missing"].get<std::size_t>());
    return st.failed > 0 ? 1 : 0;
}

std::function<int()> setup(CLI::App& app) {
    auto a = std::make_shared<DatasetArgs>();
    app.add_option("config", a->config, "Dataset config (JSON; see docs/dataset.md)")->required();
    app.add_option("-o,--output-dir", a->output, "Output folder (default: the config's \"output_dir\")");
    app.add_option("--shard", a->shard, "Render only items i with i % n == k (job arrays)");
    app.add_option("--item", a->items, "Render only these items (repeatable; regenerates them alone)");
    app.add_option("--limit", a->limit, "Render at most N items in this run (per process)");
    app.add_option("--threads", a->threads, "Worker threads per process (0: all cores); outputs do not depend on it")
        ->check(CLI::NonNegativeNumber);
    app.add_flag("--split-points", a->split,
                 "Under MPI: split each item's scan points over the ranks (large captures)");
    app.add_flag("--mpi", a->mpi, "Initialise MPI even if no MPI launcher is detected");
    app.add_flag("--force", a->force, "Redo items that are already complete");
    app.add_flag("--check", a->check, "Validate the config and draw every item's scene; render nothing");
    app.add_flag("--manifest-only", a->manifest, "Only rebuild manifest.jsonl and summary.json (after a job array)");
    app.add_flag("-q,--quiet", a->quiet, "No per-item progress lines");
    return std::function<int()>([a]() {
        using namespace nlos::dataset;
        if (!mpi_available() && launched_by_mpirun() && launcher_size() > 1)
            throw nlos::InputError("mpirun",
                                   "started as " + std::to_string(launcher_size()) +
                                       " processes, but this nlos was built without MPI: each would render every "
                                       "item; use --shard k/n, or build with MPI");
        std::unique_ptr<Comm> comm =
            (a->mpi || (launched_by_mpirun() && mpi_available())) ? make_mpi_comm() : make_serial_comm();
        bool validated = false;
        if (comm->size() == 1) return run(*a, *comm, validated);
        // Under MPI every rank validates the same config and fails the same way (rank 0
        // reports it); any later error may be one rank's alone and must end every rank.
        try {
            return run(*a, *comm, validated);
        } catch (const std::exception& e) {
            bool input = dynamic_cast<const nlos::InputError*>(&e) != nullptr;
            if (!validated) {
                if (comm->rank() == 0) std::fprintf(stderr, "error: %s\n", e.what());
                return input ? 2 : 1;
            }
            std::fprintf(stderr, "error: [rank %d] %s\n", comm->rank(), e.what());
            comm->abort(input ? 2 : 1);
            return input ? 2 : 1;
        }
    });
}

}  // namespace

nlos::app::Command nlos::app::dataset_command() {
    return {"dataset", "Render a synthetic dataset (randomised scenes and captures) from a dataset config", setup};
}

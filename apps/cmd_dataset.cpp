// nlos dataset cfg.json [-o dir] [--shard k/n] [--item i ...] [--limit N] [--threads N]
//              [--split-points] [--mpi] [--force] [--check] [--manifest-only] [--quiet]
// A dataset::DatasetJob (dataset/dataset_job.h) from the options its declarations make
// (dataset_options()); this file maps its errors to exit codes, rank by rank under MPI.
#include <cstdio>
#include <memory>

#include "apps/command.h"
#include "apps/job_options.h"
#include "core/error.h"
#include "dataset/comm.h"
#include "dataset/dataset_job.h"

namespace {

using nlos::dataset::DatasetJob;

int run(const DatasetJob& job) {
    std::unique_ptr<nlos::dataset::Comm> comm = job.open_comm();
    bool validated = false;
    if (comm->size() == 1) return job.run(*comm, validated) ? 0 : 1;
    // Under MPI every rank validates the same config and fails the same way (rank 0
    // reports it); any later error may be one rank's alone and must end every rank.
    try {
        return job.run(*comm, validated) ? 0 : 1;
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
}

std::function<int()> setup(CLI::App& app) {
    auto job = std::make_shared<DatasetJob>();
    nlos::app::add_job_options(app, nlos::dataset::dataset_options(), *job);
    return std::function<int()>([job]() { return run(*job); });
}

}  // namespace

nlos::app::Command nlos::app::dataset_command() {
    return {"dataset", "Render a synthetic dataset (randomised scenes and captures) from a dataset config", setup};
}

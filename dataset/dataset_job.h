// One `nlos dataset` run (apps/cmd_dataset.cpp): the arguments and the config checked, then either
// every item's scene drawn (--check), or this process's items rendered and the manifest rebuilt
// (dataset/runner.h, dataset/manifest.h), with the run's summary on stderr. A DatasetJob holds
// every parameter of the run (its fields are filled from dataset_options(), the one declaration
// of the parameters); the command only parses its arguments into it and maps its errors to exit
// codes.
#pragma once
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "dataset/comm.h"
#include "dataset/spec.h"
#include "render/options.h"

namespace nlos::dataset {

struct DatasetJob {
    std::string config, output, shard = "0/1";
    std::vector<std::size_t> items;
    std::size_t limit = 0;
    int threads = 0;
    bool split = false, mpi = false, force = false, check = false, manifest = false, quiet = false;

    // The processes of this run: MPI's when --mpi is given or an MPI launcher started this one
    // (and MPI is built in), else this process alone. InputError when a launcher started several
    // processes of an nlos without MPI (each would render every item).
    std::unique_ptr<Comm> open_comm() const;
    // The run on every rank of `comm`; true unless an item failed. `validated` is set once the
    // arguments and the config have passed: errors before that happen on every rank alike, errors
    // after it may be one rank's alone.
    bool run(Comm& comm, bool& validated) const;

private:
    // --check: draws every item's parameters and scene (nothing is rendered or written).
    void check_items(const DatasetSpec& s, bool root) const;
    // This process's items rendered (unless --manifest-only), the manifest rebuilt, the summary.
    bool render_items(const DatasetSpec& s, Comm& comm) const;
};

// --- The parameters: one declaration each ------------------------------------------------------

using DatasetOption = render::JobOption<DatasetJob>;

// Every parameter of a dataset run, in the order of `nlos dataset --help`.
const std::vector<DatasetOption>& dataset_options();

}  // namespace nlos::dataset

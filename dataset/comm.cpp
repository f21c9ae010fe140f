#include "dataset/comm.h"

#include <cstdlib>

#include "core/error.h"
#include "core/plugin.h"

namespace nlos::dataset {

bool launched_by_mpirun() {
    for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "MPI_LOCALNRANKS"})
        if (std::getenv(v)) return true;
    return false;
}

int launcher_size() {
    for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
        if (const char* x = std::getenv(v)) return std::atoi(x);
    return 0;
}

bool mpi_available() {
#ifdef NLOS_HAVE_MPI
    return true;
#else
    return false;
#endif
}

std::unique_ptr<Comm> make_serial_comm() { return std::make_unique<Comm>(); }

#ifdef NLOS_HAVE_MPI
// MPI's communicator from the plugin nlos-mpi.so (dataset/plugins/mpi_comm.cpp), opened with its
// symbols global: Open MPI's own components, which it opens, look for libmpi's symbols there.
std::unique_ptr<Comm> make_mpi_comm() {
#ifdef NLOS_MPI_PLUGIN_PATH
    const char* built = NLOS_MPI_PLUGIN_PATH;
#else
    const char* built = nullptr;
#endif
    auto entry = reinterpret_cast<Comm* (*)()>(plugin_symbol("nlos-mpi.so", "NLOS_MPI_PLUGIN", built, "nlos_mpi_comm",
                                                             "MPI (--mpi, or a run under an MPI launcher)",
                                                             /*global=*/true));
    return std::unique_ptr<Comm>(entry());
}
#else
std::unique_ptr<Comm> make_mpi_comm() {
    throw InputError("--mpi", "this nlos was built without MPI (configure with -DNLOS_MPI=ON and an MPI library)");
}
#endif

}  // namespace nlos::dataset

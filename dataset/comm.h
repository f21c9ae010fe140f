// The process group a dataset run is spread over: one process (Serial), or the ranks of an MPI
// job when the project is built with MPI (NLOS_HAVE_MPI) and started under mpirun. Plain `nlos`
// never initialises MPI unless launched_by_mpirun() or asked to.
#pragma once
#include <memory>
#include <string>
#include <vector>

namespace nlos::dataset {

class Comm {
public:
    virtual ~Comm() = default;
    virtual int rank() const { return 0; }
    virtual int size() const { return 1; }
    virtual void barrier() {}
    // Every rank gets the element-wise sum.
    virtual std::vector<double> sum(const std::vector<double>& v) { return v; }
    // Rank 0 gets every rank's values appended in rank order; the others get nothing.
    virtual std::vector<double> gather(const std::vector<double>& mine) { return mine; }
    // Rank 0's string on every rank.
    virtual std::string broadcast(const std::string& s) { return s; }
    // Ends the whole job (after an error on one rank, so that no rank waits forever).
    virtual void abort(int code) {}
    virtual std::string describe() const { return "1 process"; }
};

// True when the environment says this process was started by an MPI launcher (Open MPI's
// OMPI_COMM_WORLD_SIZE, PMI_SIZE of MPICH / Slurm's PMI, PMIX_RANK) with more than one rank
// known or a PMIx rank.
bool launched_by_mpirun();
// The number of processes the launcher says it started (0: not said).
int launcher_size();
bool mpi_available();  // built with MPI
// Initialises MPI (once; finalised at exit). Error if not built with MPI.
std::unique_ptr<Comm> make_mpi_comm();
std::unique_ptr<Comm> make_serial_comm();

}  // namespace nlos::dataset

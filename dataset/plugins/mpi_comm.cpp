// nlos-mpi.so: the MPI communicator of dataset/comm.h (`nlos dataset` under mpirun or --mpi).
// Opened by dataset/comm.cpp's make_mpi_comm(), so that a run that does not ask for MPI loads no
// MPI library.
#define OMPI_SKIP_MPICXX 1  // the C API only
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <thread>

#include "dataset/comm.h"

namespace nlos::dataset {

namespace {

struct Finalizer {
    ~Finalizer() {
        int init = 0, fin = 0;
        MPI_Initialized(&init);
        MPI_Finalized(&fin);
        if (init && !fin) MPI_Finalize();
    }
};

// Messages stay below MPI's int counts.
constexpr std::size_t kChunk = std::size_t(1) << 26;

// Waits without spinning: ranks that wait for rank 0 to finish and write an item would otherwise
// busy-poll a core that rank 0 (or another job) needs.
void idle_wait(MPI_Request& r) {
    int done = 0;
    for (;;) {
        MPI_Test(&r, &done, MPI_STATUS_IGNORE);
        if (done) return;
        std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
}

class MpiComm : public Comm {
public:
    MpiComm() {
        MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
        MPI_Comm_size(MPI_COMM_WORLD, &size_);
    }
    int rank() const override { return rank_; }
    int size() const override { return size_; }
    void barrier() override {
        MPI_Request r;
        MPI_Ibarrier(MPI_COMM_WORLD, &r);
        idle_wait(r);
    }
    std::vector<double> sum(const std::vector<double>& v) override {
        std::vector<double> out(v.size(), 0.0);
        for (std::size_t o = 0; o < v.size(); o += kChunk) {
            int n = static_cast<int>(std::min(kChunk, v.size() - o));
            MPI_Request r;
            MPI_Iallreduce(v.data() + o, out.data() + o, n, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD, &r);
            idle_wait(r);
        }
        return out;
    }
    std::vector<double> gather(const std::vector<double>& mine) override {
        unsigned long long n = mine.size();
        std::vector<unsigned long long> counts(static_cast<std::size_t>(size_));
        MPI_Request req;
        MPI_Igather(&n, 1, MPI_UNSIGNED_LONG_LONG, counts.data(), 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD, &req);
        idle_wait(req);
        if (rank_ != 0) {
            for (std::size_t o = 0; o < mine.size(); o += kChunk) {
                MPI_Isend(mine.data() + o, static_cast<int>(std::min(kChunk, mine.size() - o)), MPI_DOUBLE, 0, 7,
                          MPI_COMM_WORLD, &req);
                idle_wait(req);
            }
            return {};
        }
        std::size_t total = 0;
        for (auto c : counts) total += c;
        std::vector<double> all(total);  // one allocation, each rank's part received in place
        std::copy(mine.begin(), mine.end(), all.begin());
        std::size_t at = mine.size();
        for (int r = 1; r < size_; ++r) {
            for (std::size_t o = 0; o < counts[static_cast<std::size_t>(r)]; o += kChunk) {
                int c = static_cast<int>(std::min<std::size_t>(kChunk, counts[static_cast<std::size_t>(r)] - o));
                MPI_Irecv(all.data() + at + o, c, MPI_DOUBLE, r, 7, MPI_COMM_WORLD, &req);
                idle_wait(req);
            }
            at += counts[static_cast<std::size_t>(r)];
        }
        return all;
    }
    std::string broadcast(const std::string& s) override {
        unsigned long long n = s.size();
        MPI_Request r;
        MPI_Ibcast(&n, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD, &r);
        idle_wait(r);
        std::string out = rank_ == 0 ? s : std::string(n, '\0');
        if (n > 0) {
            MPI_Ibcast(out.data(), static_cast<int>(n), MPI_CHAR, 0, MPI_COMM_WORLD, &r);
            idle_wait(r);
        }
        return out;
    }
    void abort(int code) override { MPI_Abort(MPI_COMM_WORLD, code); }
    std::string describe() const override { return std::to_string(size_) + " MPI ranks"; }

private:
    int rank_ = 0, size_ = 1;
};

}  // namespace

}  // namespace nlos::dataset

// The plugin's entry point: MPI initialised (once; finalised at exit), and its communicator.
extern "C" __attribute__((visibility("default"))) nlos::dataset::Comm* nlos_mpi_comm() {
    using namespace nlos::dataset;
    static Finalizer fin;
    int init = 0;
    MPI_Initialized(&init);
    if (!init) {
        int provided = 0;
        MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    }
    return new MpiComm();
}

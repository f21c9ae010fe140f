// Per-frequency fields of the spectral engine, for the cameras that need them (photography,
// transient, time-gated with a laser point, exhaustive): for each kept frequency f and depth plane
// j, the propagated field u_{f,j} = out_j(FFT(u_f) T(.; k_f, z_j)) (rsd_spectral.h), with no
// transform of the kernel. The spectrum of each frequency is kept only on its propagating pixels
// (|kappa| < k_f), as the state Y_f = FFT(u_f) i amp exp(i z_j kz) of the current plane, advanced
// plane by plane by one complex multiply (exp(i dz kz)); the band limit's interval decides per
// pixel and plane which terms are on. Runs of planes are processed in order, frequencies in
// parallel: each (f, j) costs one pruned inverse transform.
#pragma once
#include <complex>
#include <cstddef>
#include <functional>
#include <memory>
#include <vector>

#include <tbb/enumerable_thread_specific.h>

#include "core/fft.h"
#include "recon/rsd/phasor.h"
#include "recon/rsd/rsd_spectral.h"

namespace nlos::recon {

class FieldPropagator {
public:
    // `omega`: the band (radians per metre); wavenumbers kfactor * omega; depths z0 + j dz, j < nz.
    FieldPropagator(const SpectralPlane& p, const PlaneOutput& out, std::vector<double> omega, double kfactor,
                    double z0, double dz, std::size_t nz);
    ~FieldPropagator();
    // Bytes of the kept spectra, and of one thread's scratch (memory estimates before any work).
    double state_bytes() const { return 8.0 * stored_; }
    double work_bytes() const;
    // Transforms the wavefronts (one per frequency of the band); they may be freed afterwards.
    void load(const Wavefronts& w);
    // Planes [ja, jb); runs must follow one another from plane 0. For every frequency f and plane j,
    // sink(f, j, field, slot): field holds out.nx() * out.ny() values; slot in [0, slots()) names the
    // sequence of calls this one belongs to (for the sink's per-slot accumulators): slot s receives
    // frequencies s, s + n, s + 2n, ... in order, n = min(slots(), band size), one slot per task,
    // slots in parallel, so the sums a sink makes are deterministic for a given thread count.
    using Sink = std::function<void(std::size_t f, std::size_t j, const cfloat* field, std::size_t slot)>;
    void run(std::size_t ja, std::size_t jb, const Sink& sink);
    static std::size_t slots();  // the arena's concurrency

private:
    struct Row {
        std::size_t qx = 0, half = 0, offset = 0;  // stored qy: |signed qy| <= half, or the whole row
        bool full = false;
        std::size_t count(std::size_t my) const { return full ? my : 2 * half + 1; }
    };
    struct Freq {
        std::vector<Row> rows;
        std::size_t offset = 0, count = 0, row_half = 0;
    };
    const SpectralPlane* p_;
    const PlaneOutput* out_;
    std::vector<double> omega_;
    double kfactor_, z0_, dz_;
    std::size_t nz_, next_ = 0, stored_ = 0;
    std::vector<Freq> freqs_;
    FftBuffer state_;
    struct Work;
    void run_frequency(std::size_t f, std::size_t slot, std::size_t ja, std::size_t jb, bool first, const Sink& sink);
    std::unique_ptr<tbb::enumerable_thread_specific<std::unique_ptr<Work>>> works_;  // kept across runs
};

}  // namespace nlos::recon

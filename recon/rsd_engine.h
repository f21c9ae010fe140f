// Plane engines: the per-(frequency, depth) spectral products of the RSD cameras.
//  - RsdEngine: equal sampling (Eq. 3.5-3.6); the output plane is a window of the wall lattice.
//  - PerspectiveEngine: fractional sampling (Eq. 3.7-3.10); the output spacing of plane z is
//    delta_out(z) = voxel * scale(z), the input's scaled DFT (Eq. 3.9, rsd_scaled_fft.h) times the
//    DFT of the kernel sampled at delta_out(z) gives the spectrum whose inverse DFT is the output.
// Both fill, for a batch of frequencies, the padded-grid spectra S_f = FFT(u_f) * FFT(g_f(z)) in
// FFT order, so the cameras (rsd_camera.cpp) only sum, invert, crop and gate.
#pragma once
#include <memory>
#include <vector>

#include "core/fft.h"
#include "recon/phasor.h"
#include "recon/rsd_kernel.h"
#include "recon/rsd_scaled_fft.h"

namespace nlos::recon {

// Per-thread scratch; allocated once per thread, reused for every plane.
struct EngineWork {
    FftBuffer batch;  // batch x plane
    FftBuffer acc;    // one plane
    FftBuffer rows, cols;  // symmetric-kernel path: half-grid row and column transforms
    std::vector<cfloat> quarter;  // symmetric-kernel path: the unique quarter of one kernel spectrum
    std::unique_ptr<KernelTable> table;
    std::unique_ptr<ScaledDft2::Work> sdft;
    std::vector<cfloat> scaled;  // one plane (perspective)
    std::vector<double> len, amp;                 // perspective kernel table (full plane)
    std::vector<std::complex<double>> val, step;
    double z = 0, scale = 1, kfactor = 1;
    std::size_t fidx = 0;  // frequency index the kernel table holds (uniform bands)
};

class PlaneEngine {
public:
    virtual ~PlaneEngine() = default;
    virtual std::size_t mx() const = 0;
    virtual std::size_t my() const = 0;
    std::size_t plane() const { return mx() * my(); }
    virtual std::size_t batch() const = 0;
    virtual std::string name() const = 0;
    // Per section and source: takes the wavefronts (kept by reference until the next load).
    virtual void load(const Wavefronts& w) = 0;
    // `sum_only`: the caller only ever passes `acc` to products() (the confocal gated camera), so
    // scratch that only the per-frequency outputs need may be left out.
    virtual std::unique_ptr<EngineWork> make_work(bool sum_only = false) const = 0;
    // Starts plane z for wavenumbers kfactor * omega_f (kfactor 2: confocal doubled distances).
    virtual void begin_plane(double z, double scale, double kfactor, EngineWork& w) const = 0;
    // S_f for f = f0 .. f0 + nb - 1 into w.batch (frequencies must be visited in increasing order);
    // with `acc`, sum_f S_f is added to acc instead (w.batch then holds the kernel spectra).
    virtual void products(std::size_t f0, std::size_t nb, EngineWork& w, cfloat* acc = nullptr) const = 0;
    virtual void inverse_batch(EngineWork& w) const = 0;
    virtual void inverse_one(EngineWork& w) const = 0;
    // out[i * ny_out + j] = the propagated field at output sample (i, j) from an inverse-transformed plane.
    virtual void crop(const cfloat* padded, cfloat* out) const = 0;
    // Bytes of the loaded spectra and of one EngineWork (memory estimates).
    virtual double loaded_bytes(std::size_t nf) const = 0;
    virtual double work_bytes(bool sum_only = false) const = 0;
};

// When the kernel offsets are symmetric (output window = input window, the default volume) the
// padded kernel is even in x and y, so its DFT is too: only (mx/2+1) rows are transformed along y and
// (my/2+1) columns along x, and the spectrum is read back by folding (about half the FFT work).
// `allow_symmetric = false` forces the plain 2D FFT (tests compare the two).
std::unique_ptr<PlaneEngine> make_rsd_engine(const PlaneGeometry& g, KernelKind kind, std::size_t batch,
                                             bool allow_symmetric = true);

// Perspective geometry: input lattice nx_in x ny_in at (dx_in, dy_in), centred at the wall point
// of index (nx_in/2, ny_in/2); output nx_out x ny_out at spacing voxel*scale, centred at the output
// sample (nx_out/2, ny_out/2), whose offset from the input centre is (cx, cy) metres.
struct PerspectiveGeometry {
    std::size_t nx_in = 0, ny_in = 0, nx_out = 0, ny_out = 0;
    double dx_in = 0, dy_in = 0, voxel = 0;
    double cx = 0, cy = 0;
    double min_scale = 1, max_scale = 1;  // range of scale(z) over the volume
};
std::unique_ptr<PlaneEngine> make_perspective_engine(const PerspectiveGeometry& g, KernelKind kind, std::size_t batch);

// One frequency, one depth of the perspective engine (the test's entry point): u2 = Eq. 3.4 with
// delta_out = voxel * scale, computed as Eq. 3.10.
std::vector<cfloat> perspective_propagate(const PerspectiveGeometry& g, KernelKind kind, const std::vector<cfloat>& u1,
                                          double k, double z, double scale);
// Direct sum of Eq. 3.4 with delta_in != delta_out (reference).
std::vector<std::complex<double>> perspective_direct(const PerspectiveGeometry& g, KernelKind kind,
                                                     const std::vector<cfloat>& u1, double k, double z, double scale);

}  // namespace nlos::recon

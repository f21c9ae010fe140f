// The phasor-field cameras that need the propagated field per frequency (rsd_fields.h), as
// strategies the RSD driver (rsd_driver.cpp) feeds: for each run of depth planes the driver calls
// begin(), then add() for every (frequency, plane) from any thread, then finish(); the confocal
// time-gated camera needs no per-frequency field and is not one of them (rsd_synthesis.h).
//  - Gated:     P(x_v) = sum_f u_f(x_v) exp(i Omega_f t_v), t_v = |x_v - x_ls| (Eq. 2.15-2.16); for
//               exhaustive data, or a band in blocks, the complex field is summed into an
//               accumulator over laser points and blocks before the magnitude.
//  - Photo:     sum_f |u_f(x_v)|^2 dOmega / 2 pi (the quadrature weight is applied once, Parseval).
//  - Transient: P(x_v, t) = sum_f u_f(x_v) exp(i Omega_f (t - t_ref)) on the chosen frames, t_ref = 2
//               z_v for confocal data (a planar virtual pulse) and 0 for a laser point.
#pragma once
#include <complex>
#include <cstddef>
#include <memory>
#include <vector>

#include "core/fft.h"
#include "core/volume.h"
#include "recon/rsd/phasor.h"

namespace nlos::recon {

// What the cameras know of the volume: output samples per plane (nout = nx * ny, C order), planes,
// and for gating the wall-frame position of every output sample of a plane.
struct CameraGrid {
    std::size_t nx = 0, ny = 0, nz = 0;
    std::vector<double> x, y, z;  // grid axes
    std::vector<double> scale;    // per plane lateral scale about the centre sample (perspective), else 1
    std::size_t nout() const { return nx * ny; }
    // Wall-frame position of output sample (i, j) of plane iz.
    double px(std::size_t i, std::size_t iz) const { return x[nx / 2] + (x[i] - x[nx / 2]) * scale[iz]; }
    double py(std::size_t j, std::size_t iz) const { return y[ny / 2] + (y[j] - y[ny / 2]) * scale[iz]; }
};

class FieldCamera {
public:
    virtual ~FieldCamera() = default;
    // The band of the run that follows (frequency f of add() indexes it) and the quadrature weight
    // its wavefronts carry; for gating, the virtual source (wall frame) of the run.
    virtual void set_run(const SpectralBand& band, double quadrature, const Vec3& source) = 0;
    // Planes [za, zb) (global indices) are about to be computed by `slots` threads.
    virtual void begin(std::size_t za, std::size_t zb, std::size_t slots) = 0;
    // The field of band frequency f on plane iz (nout values), from thread `slot`.
    virtual void add(std::size_t f, std::size_t iz, const cfloat* field, std::size_t slot) = 0;
    // Every add() of planes [za, zb) is done: combine the threads' sums and write the volume.
    virtual void finish(std::size_t za, std::size_t zb) = 0;
    // After the last run: anything still held (the gated camera's complex accumulator) into the volume.
    virtual void complete() {}
    // Bytes this camera holds for a run of `planes` planes of a band of nf frequencies with `slots`
    // threads, and for the whole reconstruction (memory estimates before any work).
    virtual double run_bytes(std::size_t planes, std::size_t slots, std::size_t nf) const = 0;
    virtual double held_bytes() const { return 0; }
};

// A complex volume summed over laser points and frequency blocks, held as the output volume's own
// data (the real parts, in the volume's [q][iz] order) and one float array of the imaginary parts:
// 8 bytes a voxel in all, and the magnitudes are taken in place at the end, so the volume and a
// complex copy of it are never held together.
class ComplexAccumulator {
public:
    ComplexAccumulator(Volume& v, std::size_t nout, std::size_t nz);
    // Plane iz's nout complex values added (planes may be added from several threads at once).
    void add(std::size_t iz, const cfloat* u);
    void add(std::size_t iz, std::size_t q, cfloat u) {
        v_.data[q * nz_ + iz] += u.real();
        im_[q * nz_ + iz] += u.imag();
    }
    // The magnitudes into the volume; the imaginary parts freed.
    void finish();
    static double bytes(std::size_t nout, std::size_t nz) { return 8.0 * nout * nz; }

private:
    Volume& v_;
    std::size_t nout_, nz_;
    std::vector<float> im_;
};

// `accumulate`: sum the complex field over runs of the same planes (several laser points or
// frequency blocks) and take the magnitude in complete(); otherwise each run's planes are final.
std::unique_ptr<FieldCamera> make_gated_camera(const CameraGrid& g, Volume& v, bool accumulate);
std::unique_ptr<FieldCamera> make_photo_camera(const CameraGrid& g, Volume& v);
// Frames at capture bins frame_bins (t = tau0 + bin * dt, metres of path); n_tr: the temporal FFT
// length of the band (its n_fft); confocal: t_ref = 2 z.
std::unique_ptr<FieldCamera> make_transient_camera(const CameraGrid& g, Volume& v, std::vector<std::size_t> frame_bins,
                                                   std::size_t n_tr, double tau0, bool confocal);

}  // namespace nlos::recon

// The confocal time-gated camera in the spectral domain (rsd, rsd-fresnel, rsd-perspective on
// confocal data). With the gate at t = 0 (Eq. 2.20) the camera is the sum over frequencies of the
// propagated fields, and the sum commutes with the inverse transform:
//     P^(kappa, z_j) = sum_f c_f(kappa) exp(i z_j kz_f(kappa)) [term f active at z_j],
//     c_f = FFT(u_f)(kappa) i amp_f(kappa),        P(., z_j) = IFFT(P^(., z_j)) / M^2,
// with kz_f and amp_f the transfer function of wavenumber 2 Omega_f (rsd_spectral.h). For each
// spectral pixel this is an exponential sum from the kept frequencies to the uniform depths; it is
// evaluated directly, O(N_f N_z) per pixel, by a complex recurrence in z (one multiply per term and
// plane) over 16 pixels at a time in vector lanes, with each term's band-limit interval (the depths
// where its stationary offset stays on the wall) applied exactly. Only the (pixel, frequency) pairs
// that propagate (|kappa| < 2 Omega_f) are stored, so no transform of the kernel and no spectrum
// per (frequency, depth) is ever formed: per depth plane one inverse transform.
#pragma once
#include <complex>
#include <cstddef>
#include <memory>
#include <vector>

#include "core/fft.h"
#include "recon/rsd/phasor.h"
#include "recon/rsd/rsd_spectral.h"

namespace nlos::recon {

class GatedSynthesis {
public:
    static constexpr std::size_t kLanes = 16;
    // `omega`: the band (ascending, radians per metre); wavenumbers are kfactor * omega.
    GatedSynthesis(const SpectralPlane& p, std::vector<double> omega, double kfactor);
    // Bytes of the coefficient store for this band (memory estimates before any work).
    double store_bytes() const { return 4.0 * stored_floats_; }
    // Transforms the wavefronts (one per frequency of the band, w.npoints wall points each) and keeps
    // the coefficients c_f of the propagating pairs. The wavefronts may be freed afterwards.
    void load(const Wavefronts& w) { load(w, 0); }
    // The same for frequencies [first, first + w.band.size()) of the band: the band loaded in parts
    // (each part's wavefronts made and freed in turn) keeps the same coefficients.
    void load(const Wavefronts& w, std::size_t first);
    // Planes [ja, jb) of the depths z_j = z0 + j dz into out[(j - ja) * plane() + q] (FFT order).
    void synthesize(double z0, double dz, std::size_t ja, std::size_t jb, cfloat* out) const;

private:
    struct Group {
        std::size_t qx = 0, qy0 = 0, lanes = 0, f_lo = 0, offset = 0;  // offset: floats into store_
    };
    const SpectralPlane* p_;
    std::vector<double> omega_;
    double kfactor_;
    std::vector<Group> groups_;
    std::size_t stored_floats_ = 0;
    FftBuffer store_;  // as floats: per group, per kept frequency: kLanes real parts, then kLanes imaginary
};

// Direct double-precision reference of synthesize() for plane j of a run starting at za (tests):
// the sum over the band of DFT(u_f) T(kappa; kfactor Omega_f, za + j dz), from the wavefronts, with
// the band limit decided per term as synthesize() decides it (active_planes from za).
std::vector<std::complex<double>> gated_spectrum_reference(const SpectralPlane& p, const Wavefronts& w, double kfactor,
                                                           double za, double dz, std::size_t j);

}  // namespace nlos::recon

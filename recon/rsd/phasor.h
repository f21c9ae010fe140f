// The phasor-field virtual illumination and the wavefronts it produces on the relay wall.
//
// Conventions (all times are metres of optical path, so angular frequencies Omega are radians per
// metre and double as wavenumbers k = Omega):
//  - the pulse is P(t) = exp(i Omega_c t) exp(-t^2 / (2 sigma^2)) (Eq. 2.11, t0 = 0), with
//    Omega_c = 2 pi / lambda_c and sigma = cycles * lambda_c / 6 (the +-3 sigma window holds
//    `cycles` periods); its spectrum P_F(Omega) = exp(-sigma^2 (Omega - Omega_c)^2 / 2) (Eq. 2.12,
//    normalised to 1 at Omega_c);
//  - H_F(Omega) = sum_t H(t) exp(-i Omega t), t the centre of each bin (Eq. 2.21's sign);
//  - a wavefront is P_F(x, Omega) = P_F(Omega) H_F(x, Omega) for the frequencies where
//    P_F >= spectrum_threshold (Sec. 2.2: Omega in [Omega_c - dOmega, Omega_c + dOmega]).
#pragma once
#include <cstddef>
#include <limits>
#include <vector>

#include "core/capture.h"
#include "core/fft.h"
#include "recon/method.h"

namespace nlos::recon {

struct PhasorPulse {
    double wavelength = 0;  // lambda_c, metres
    double cycles = 4;
    double sigma = 0;                   // metres of path
    bool limited_by_bin_width = false;  // auto wavelength raised above 4x spacing by the bin width
    bool undersampled = false;          // below twice the wall spacing (only with allow_aliasing)
    double noise_factor = 1;            // auto wavelength lengthened for noise (make_pulse's gain_peak)

    double omega_c() const;
    // |P_F(Omega)| / |P_F(Omega_c)|
    double spectrum(double omega) const;
    // Half-width of the band where spectrum() >= threshold (radians per metre).
    double half_band(double threshold) const;
};

// Resolves the pulse for a capture: lambda_c auto = 4x the wall spacing, raised when the bin width
// cannot carry the pulse's band below its Nyquist frequency; an explicit value below
// 2x the spacing, or cycles <= 0, is an InputError (the thesis, Sec. 2.2: the smallest usable
// wavelength is twice the largest neighbour distance).
// `gain_peak`: the capture's Background::gain_peak (1: clean data or unknown). Where even the
// strongest bin's signal energy is small against the counting noise (a peak gain below 0.2), the
// automatic wavelength grows linearly to 6x the wall spacing at a peak gain of 0.1 and below: a
// longer pulse averages more of the noise. Measured on the real-like letter: at 20 signal photons a
// point on 5 counts a bin (peak gain 0.11) rsd's shape IoU is 0.48 at 4x and 0.78 at 6x; on 2 and
// 0.5 counts (0.19, 0.41) and from 60 photons up, 4x is best (README, "Noise").
PhasorPulse make_pulse(const Capture& c, const Params& p, double gain_peak = 1);

// The selected frequencies. For time-domain data they are the FFT bins m0 .. m0 + n - 1 of an
// n_fft-point transform (uniform, step d_omega); for Fourier-domain captures, the rows `rows`
// of Capture::Hf (uniform only if the file's frequencies are).
struct SpectralBand {
    std::vector<double> omega;      // radians per metre of path
    std::vector<float> weight;      // P_F(omega)
    std::vector<std::size_t> rows;  // F_ data: row of Hf; T data: FFT bin
    std::size_t n_fft = 0;          // 0 for F_ data
    bool uniform = false;
    double d_omega = 0;
    double omega_max = 0;  // largest |omega| of the whole band, also when this is one block of it
    std::size_t size() const { return omega.size(); }
};

// A time window in metres of wall-to-wall path; bins outside are not used (depth sections).
struct TimeWindow {
    double lo = -std::numeric_limits<double>::infinity();
    double hi = std::numeric_limits<double>::infinity();
};

// Frequencies an n_fft-point FFT of bin width dt keeps for this pulse. Throws InputError when the
// band reaches the Nyquist frequency (wavelength too short for the bin width) or is empty.
SpectralBand select_band(const PhasorPulse& pulse, std::size_t n_fft, double dt, double threshold);

// Wavefronts of one virtual source: data[f * npoints + s] = P_F(Omega_f) H_F(x_l -> x_s, Omega_f)
// for every sensor point s of laser point `laser` (confocal / single-laser data: laser = 0 and the
// sensor grid's own pairing). When the capture's t includes the device legs, they are removed by
// the phase exp(+i Omega d) per point (the thesis's remark after Eq. 2.21).
struct Wavefronts {
    SpectralBand band;
    std::size_t npoints = 0;
    FftBuffer data;             // band.size() * npoints values (huge pages: big_buffer)
    std::size_t bins_used = 0;  // time bins inside the window (T data)
    // Quadrature weight dOmega / (2 pi) of the frequency integral of Eq. 2.15, already applied to
    // data, so results do not depend on the frequency spacing (i.e. on the time window's length).
    double quadrature = 1;
};
// A streamed capture (Capture::stream) is read in tiles of about this many bytes
// (core/capture_stream.h): each tile's points over the window's bins.
constexpr double kStreamTileBytes = 8.0 * (1 << 20);
// Only frequencies [f_begin, f_end) of the selected band are kept (a frequency block); the
// quadrature weight stays that of the whole band.
// `floor`: per spatial index of H, subtracted from every bin first (recon/background.h).
Wavefronts make_wavefronts(const Capture& c, std::size_t laser, const PhasorPulse& pulse, double threshold,
                           const TimeWindow& window = {}, std::size_t f_begin = 0,
                           std::size_t f_end = std::numeric_limits<std::size_t>::max(),
                           const std::vector<float>* floor = nullptr, std::size_t floor_from = 0);

// The band make_wavefronts would keep (ascending; for plans and memory estimates before heavy work),
// and its size.
SpectralBand capture_band(const Capture& c, const PhasorPulse& pulse, double threshold, const TimeWindow& window = {});
std::size_t count_band(const Capture& c, const PhasorPulse& pulse, double threshold, const TimeWindow& window = {});

// Number of virtual sources (laser points whose sub-captures are reconstructed): 1 for confocal and
// single-laser data, the laser grid's size for exhaustive data.
std::size_t source_count(const Capture& c);
// Position of a source's laser point (confocal: unused).
Vec3 source_position(const Capture& c, std::size_t laser);

}  // namespace nlos::recon

// The light-cone transform (O'Toole, Lindell, Wetzstein, Nature 2018) for confocal data.
// Pipeline, as the authors' cnlos_reconstruction.m, in this project's units (t metres of path,
// depth z = t/2): radiometric pre-scale (t^4, the diffuse 1/r^4 falloff, when compensating),
// resample t -> u = t^2 (SquareResampler), 3D FFT convolution with the light-cone PSF in a domain
// zero padded to at least 2N per axis, Wiener deconvolution conj(F) / (|F|^2 + 1/snr) (or plain
// conj(F): LCT's backprojection), inverse resample v -> z, and max(real, 0).
// Real data go through real-to-complex FFTs: peak memory is two half-spectrum complex64 arrays
// of px * py * (pn/2 + 1) values (the data in place and the PSF spectrum) plus the cube and the
// volume; pf-lct's complex data need full complex arrays.
#pragma once
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

#include "core/fft.h"
#include "recon/baselines/confocal_cube.h"
#include "recon/baselines/resample.h"

namespace nlos::recon {

// The padded FFT domain of an LCT / f-k run: (px, py, pn) >= 2 (nx, ny, n), even fast FFT
// sizes, layout [x][y][t] (t contiguous). Complex arrays: index(). Real arrays transformed in
// place by r2c: rows of 2 * half() floats (rindex), whose spectrum has half() values (hindex).
struct PaddedShape {
    std::size_t nx = 0, ny = 0, n = 0, px = 0, py = 0, pn = 0;
    double dx = 0, dy = 0, dt = 0;
    std::size_t padded() const { return px * py * pn; }
    std::size_t half() const { return pn / 2 + 1; }
    std::size_t half_padded() const { return px * py * half(); }
    std::size_t index(std::size_t ix, std::size_t iy, std::size_t k) const { return (ix * py + iy) * pn + k; }
    std::size_t hindex(std::size_t ix, std::size_t iy, std::size_t k) const { return (ix * py + iy) * half() + k; }
    std::size_t rindex(std::size_t ix, std::size_t iy, std::size_t k) const { return (ix * py + iy) * 2 * half() + k; }
};
PaddedShape padded_shape(std::size_t nx, std::size_t ny, std::size_t n, double dx, double dy, double dt);
// The (nx, ny, n) volume LCT-family methods produce on the cube's lateral grid, depth step half
// the bin width starting at z0, zero-filled.
NativeVolume native_volume(const ConfocalCube& cube, const PaddedShape& s, double z0);

// Bytes LCT holds at its peak for a cube of this shape (complex_cube: pf-lct's complex copy).
double lct_memory_bytes(const PaddedShape& s, bool complex_cube);

// In-place 3D real-to-complex (forward) or complex-to-real (inverse) plan on a buffer of
// s.half_padded() values, with the FFT planning policy (core/fft.h). `arrays_free`: b holds no data
// yet and the planner may measure on it; otherwise the plan comes from wisdom (or FFTW_ESTIMATE),
// so plan on a free buffer of the same shape first.
FftPlan plan_real_3d(const PaddedShape& s, FftBuffer& b, bool forward, bool arrays_free);

// The convolution step in the u = t^2 domain. On entry `buf` (s.padded() values) holds the
// resampled data in its (nx, ny, n) corner and zeros elsewhere; on exit the corner holds the
// filtered volume in v = (2z)^2. wiener: conj(F) / (|F|^2 + alpha), else conj(F). The PSF is
// normalised to unit l2 norm over the padded domain, as the authors' definePsf does.
void lct_filter(const PaddedShape& s, FftBuffer& buf, bool wiener, double alpha, nlohmann::json& info);
// The same for real data in the r2c layout (buf: s.half_padded() values, real rows rindex()).
// unit_psf = false: the PSF's taps sum to one per wall offset instead (a plain backprojection).
void lct_filter_real(const PaddedShape& s, FftBuffer& buf, bool wiener, double alpha, nlohmann::json& info,
                     bool unit_psf = true);

// The Wiener term chosen from the data (LctOptions::snr NaN, "auto"): on the spectra of the data
// and the PSF, before the filter is applied. alpha in units of the mean |P_f|^2.
struct WienerChoice {
    double alpha = 0.1;
    double p2_mean = 1;         // mean |P_f|^2 over the full spectrum
    double noise_power = 0;     // expected |N_f|^2 per frequency
    double noise_fraction = 0;  // the noise's share of the data's energy
    double p2_cut = 0;          // |P_f|^2 / mean below which frequencies gave the noise estimate
    std::string clipped = "";   // "low" / "high" when alpha hit the search range's end
};
WienerChoice choose_wiener_alpha(const PaddedShape& s, const FftBuffer& data, const FftBuffer& psf);

// The range the automatic rule keeps snr in. Highest, 3: the light-cone model's own error
// (discretisation, cosine terms, occlusion, non-Lambertian reflectance) is not in the data's noise
// estimate, so on noiseless data the discrepancy principle would ask for no regularisation; at
// snr 3 the noiseless stock letter, NLOS and three patches score 0.90 / 0.58 / 0.64 shape IoU
// against 0.86 / 0.56 / 0.63 at 0.8, tal's default and the authors' for their public captures
// (NCC likewise; S U's view is the same). Lowest, 1: where the noise estimate nears the data's
// energy the principle asks for 7 to 550 on the real-like letter (leading bins zeroed, floors of
// 0.5-5 counts a bin varying 2x across the wall, a slow tail; 20-200 signal photons a point),
// which blurs the letter away, while with the falloff gain (recon/background.h) every fixed snr
// from 0.3 to 3 does better there, 3 best (README, "Noise").
inline constexpr double kLctMaxSnr = 3.0;
inline constexpr double kLctMinSnr = 1.0;

struct LctOptions {
    bool compensate_falloff = true;
    // Wiener term alpha = 1 / snr (the authors' `snr`). NaN ("auto"): chosen from the data
    // (choose_wiener_alpha, then held within [1 / kLctMaxSnr, 1 / kLctMinSnr]).
    double snr = std::numeric_limits<double>::quiet_NaN();
};

// LCT of a confocal cube. Native grid: the cube's wall points, depths z_m = (m + 1/2) dt / 2.
NativeVolume lct_reconstruct(const ConfocalCube& cube, const LctOptions& o, nlohmann::json& info);

// Backprojection of a confocal cube through the light cone (O'Toole et al.'s code, without the
// filter): bp's sum over wall points of H at the round trip 2 |v - x_p| (times |v - x_p|^4 when
// compensating), exact up to the t -> t^2 resampling, in the time of one LCT. Same native grid.
NativeVolume lct_backproject(const ConfocalCube& cube, bool compensate_falloff, nlohmann::json& info);

}  // namespace nlos::recon

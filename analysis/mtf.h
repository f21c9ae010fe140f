// The numerical local MTF (the thesis's Fig. 5.3, 5.9, 5.10): the local kernel of the measurement's
// normal operator at p, K(x) = sum over pairs of Y(x) Y(p) s(t(x) - t(p)) inside a tapered cube
// around p, and its 3D FFT. t(x) is the pair's path length |x-l| + |x-s| (spherical: confocal,
// elliptical: non-confocal) or its tangent-plane linearisation t(p) - (u_l+u_s).(x-p) (planar
// Radon); Y = 1/(|x-l|^2 |x-s|^2) with the falloff, else 1; s is a complex Gaussian-modulated
// sinusoid at path frequency nu_c; the stored MTF is that of the real pulse, (|F(f)| + |F(-f)|)/2.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include "analysis/cone.h"
#include "analysis/layout.h"

namespace nlos::analysis {

enum class MtfModel { Planar, Spherical, Elliptical };
const char* to_string(MtfModel m);
MtfModel mtf_model_from_string(const std::string& s);  // InputError for unknown names

struct MtfOptions {
    MtfModel model = MtfModel::Planar;
    double window = 0.25;        // cube side (metres) centred at p
    std::size_t n = 64;          // voxels per side (even)
    bool falloff = false;        // include 1/r^2 per leg
    double nu_c = 45;            // centre path frequency, cycles per metre of path
    double rel_bandwidth = 0.3;  // FWHM of the pulse spectrum relative to nu_c
    int threads = 0;
};

struct Mtf3 {
    std::size_t n = 0;
    double df = 0;  // FFT bin (cycles/m) = 1 / window
    double voxel = 0;
    std::vector<float> mag;  // |F|, fft-shifted: bin i holds frequency (i - n/2) * df; index (ix*n+iy)*n+iz
    float at(std::size_t ix, std::size_t iy, std::size_t iz) const { return mag[(ix * n + iy) * n + iz]; }
    // Trilinear |F| at frequency f (cycles/m); 0 outside the grid.
    double sample(const Vec3& f) const;
    // Central slices: fx-fz (fy = 0), fy-fz (fx = 0), rows = fz from top (+) to bottom, columns fx/fy.
    std::vector<float> slice_xz() const;
    std::vector<float> slice_yz() const;
};

// Throws InputError for an empty layout, p with z <= 0, a window reaching the wall (p.z <= window/2),
// a spherical model on a non-confocal layout, n < 8, or a band beyond the voxel Nyquist frequency.
Mtf3 numerical_mtf(const Vec3& p, const Layout& layout, const MtfOptions& o);

// Boundary angle (deg from cone.axis) of the numerical MTF per azimuth of `cone`: the largest
// polar angle theta whose maximum |F| over the radial band [f_lo, f_hi] reaches `threshold` times
// the maximum along that azimuth. Scans theta in `step_deg`.
std::vector<double> measured_half_angles(const Mtf3& m, const ConeAnalysis& cone,
                                         const std::vector<double>& azimuth_deg, double f_lo, double f_hi,
                                         double threshold = 0.5, double step_deg = 0.25);

// Angular discretisation of the numerical MTF at radius f (deg): one FFT bin (1/window) seen from
// radius f. The Hann taper's spectrum falls to half its peak exactly one bin off a line, so a
// boundary found at threshold 0.5 lies within this angle of the sampled set's edge.
double mtf_angular_resolution_deg(const Mtf3& m, double f);

}  // namespace nlos::analysis

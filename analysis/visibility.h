// Feature visibility (the thesis, Sec. 5.5, Fig. 5.4, 5.7, 5.8): local scene features at a point p,
// the fraction of their spectral energy the sampled Fourier cone holds, the first-order normal
// criterion, and the same measured on reconstructions of a rotating patch.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "analysis/cone.h"
#include "analysis/layout.h"
#include "core/vec.h"
#include "core/volume.h"

namespace nlos::analysis {

enum class FeatureKind { Patch, Edge, Corner, Gap, Curved };
const char* to_string(FeatureKind k);
FeatureKind feature_from_string(const std::string& s);  // InputError for unknown names

// A local feature centred at p with unit normal n. Patch: a square of side `size`. Edge: the
// half of that square on one side of the centre line. Corner: two half-squares meeting at the
// centre line at `angle_deg` (90: a right-angled corner). Gap: the square with a slot of width
// `gap` across its centre. Curved: a spherical cap of radius `radius` (convex toward the wall
// when radius > 0) and footprint `size`.
struct Feature {
    FeatureKind kind = FeatureKind::Patch;
    Vec3 p{0, 0, 1};
    Vec3 n{0, 0, -1};
    double size = 0.1;
    double angle_deg = 90;
    double gap = 0.02;
    double radius = 0.1;
};

// Unit normal n0 rotated by psi (deg) about the wall's y axis (toward +x for psi > 0).
Vec3 rotate_normal(const Vec3& n0, double psi_deg);

struct SpectralOptions {
    double window = 0.25;           // cube side around p (metres)
    std::size_t n = 48;             // voxels per side
    double nu_lo = 20, nu_hi = 45;  // path-frequency band of the signal, cycles per metre of path
};

struct SpectralVisibility {
    double fraction = 0;                  // energy inside the sampled cone / energy in the band's shell
    double band_f_lo = 0, band_f_hi = 0;  // spatial-frequency shell considered (cycles/m)
    bool normal_visible = false;          // the normal criterion: n lies among the sampled directions
    double normal_margin_deg = 0;
};

// The k_y = 0 plane of the feature's spectrum (the plane the rotation about y turns the normal in):
// n x n values, row iz (k_z) by column ix (k_x), both axes k = (i - n/2) * df cycles/m (centred).
struct SpectrumSlice {
    std::size_t n = 0;
    double df = 0;                   // cycles per metre between samples
    std::vector<float> power;        // |F|^2, [iz * n + ix]
    std::vector<std::uint8_t> cone;  // 1 where the direction (k_x, 0, k_z) lies inside the analytic cone
};

// Rasterises the feature into a tapered cube around f.p (thickness 1 voxel), FFTs it and
// integrates |F|^2 inside and outside the analytic cone of `layout` at f.p. InputError for an
// empty layout, p on the wall, a window reaching the wall or a band beyond the voxel Nyquist.
// slice: also the k_y = 0 plane of |F|^2 and the cone's mask there.
SpectralVisibility spectral_visibility(const Feature& f, const Layout& layout, const SpectralOptions& o,
                                       SpectrumSlice* slice = nullptr);

// Curve of a quantity E(psi) and the angle where it first falls to half of E(psi_0).
struct AngleCurve {
    std::vector<double> psi_deg, value, relative;
    // Reconstructions: the tapered box's whole energy (every frequency), on value's scale, so
    // value / total is the fraction in the band; and the box's sum of squares without the taper.
    std::vector<double> total, untapered;
    double psi_half_deg = -1;  // -1: never halves within the sweep
};
// Linear interpolation of the first crossing of relative = 0.5.
void finish_curve(AngleCurve& c);

// The cone's prediction: spectral visibility of a patch rotated by each psi (from normal n0).
AngleCurve predicted_patch_curve(const Feature& patch, const Layout& layout, const SpectralOptions& o,
                                 const std::vector<double>& psi_deg);

struct ReconVisibilityOptions {
    std::string method = "bp";
    std::size_t wall_n = 32;  // sensor grid per side (square aperture of side `aperture`)
    double aperture = 1.0;
    bool confocal = true;  // else one laser at `laser`
    Vec3 laser{0, 0, 0};
    double point_spacing = 0.005;  // spacing of the point cloud sampling the patch (metres)
    std::size_t bins = 0;          // 0: enough for the patch's farthest path
    double delta_t = 0.005;
    double pulse_fwhm = 0.01;     // metres of path
    double voxel = 0.01;          // reconstruction voxel
    double box = 0;               // half-side of the measurement box around p (0: 0.75 patch size)
    double f_lo = 10, f_hi = 25;  // spatial-frequency band scored (cycles/m)
};

// Renderer-free reconstruction experiment: the patch sampled by point scatterers
// (recon/synthetic.h, 1/r^2 falloff, no object cosines), reconstructed by `method` through
// recon::find_method. E(psi) = energy of the Hann-tapered box around p in the spatial-frequency
// shell [f_lo, f_hi] (the DC and low frequencies, always inside the cone, are left out, as in the
// prediction); relative = E(psi) / E(psi[0]). Compare with predicted_patch_curve over the path
// band [f_lo/2, f_hi/2] for confocal layouts.
AngleCurve recon_patch_curve(const Feature& patch, const ReconVisibilityOptions& o, const std::vector<double>& psi_deg);

// Energy of the part of v within the cube of half-side `box` around p, in the spatial-frequency
// shell [f_lo, f_hi] after a Hann taper (the measure recon_patch_curve uses), normalised by
// Parseval: sum over the shell of |DFT|^2 / N (N voxels in the box), in (voxel value)^2 summed over
// voxels. `total` gets the same over every frequency, i.e. the tapered box's sum of squares, so
// energy <= total and energy / total is the fraction in the band; `untapered`, if given, the box's
// sum of squares without the taper. A perspective volume (info.perspective.scale) is taken at its
// planes' true positions (core/volume.h's wall_frame). InputError when the box holds fewer than 2
// voxels per axis.
double box_band_energy(const Volume& v, const Vec3& p, double box, double f_lo, double f_hi, double& total,
                       double* untapered = nullptr);

// E(psi) from existing reconstructions (e.g. rendered captures of the rotated patch), one volume
// per angle, scored as box_band_energy.
AngleCurve volume_patch_curve(const std::vector<Volume>& volumes, const std::vector<double>& psi_deg, const Vec3& p,
                              double box, double f_lo, double f_hi);

}  // namespace nlos::analysis

// The reconstruction interface shared by every method: parameters, the volume they fill, and the
// method table (core/registry.h) `nlos recon --method NAME` dispatches through.
#pragma once
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "core/capture.h"
#include "core/registry.h"
#include "core/volume.h"
#include "core/wall_frame.h"

namespace nlos::recon {

constexpr double kAuto = std::numeric_limits<double>::quiet_NaN();

// The volume to reconstruct, in the wall's frame (x, y along the wall, z away from it).
// NaN bounds / zero counts mean "auto": x, y over the wall's extent at the wall's spacing,
// z over the depths the capture's time window can hold (model no more than the scene needs).
struct VolumeSpec {
    double x_min = kAuto, x_max = kAuto, y_min = kAuto, y_max = kAuto, z_min = kAuto, z_max = kAuto;
    double voxel = kAuto;                // lateral voxel size (metres); auto: the wall spacing
    double voxel_z = kAuto;              // depth voxel size; auto: the bin width (confocal: half of it)
    std::size_t nx = 0, ny = 0, nz = 0;  // override counts (0: from extent / voxel)
};

// Every field a user sets is declared once in recon_options() (recon/recon_job.cpp): its flag,
// help and default there generate `nlos recon`'s option and nlos.recon()'s keyword.
struct Params {
    std::string method;
    VolumeSpec volume;
    // Phasor field (rsd*, pf-lct): central wavelength (metres; auto: 4x the wall spacing, never
    // below 2x) and the number of cycles of the Gaussian-modulated sinusoid.
    double wavelength = kAuto;
    double cycles = 4.0;
    // Accept a wavelength below twice the wall spacing (an undersampled, aliased wavefront: for
    // sampling studies; without it such a wavelength is an InputError).
    bool allow_aliasing = false;
    // Spectral energy threshold: frequencies whose pulse-spectrum magnitude is below this fraction
    // of the peak are not propagated.
    double spectrum_threshold = 1e-3;
    // rsd-perspective: output spacing at the far plane relative to the near plane (alpha = 1: none).
    double perspective_alpha = 0.5;
    // rsd: number of depth sections (the thesis's "spatial sections"), 1 = one section.
    int sections = 1;
    // rsd, rsd-fresnel, rsd-perspective, rsd-photo: propagate at most this many frequencies at a
    // time (0: automatic, all at once unless the memory budget needs blocks). Lowers peak memory
    // to one block's spectra, at the cost of one more inverse FFT per depth plane per block (the
    // confocal gated cameras) and a complex accumulator of the volume (time-gated cameras).
    int frequency_block = 0;
    // rsd-transient: number of output frames (0: every bin of the time window).
    int frames = 0;
    // LCT / f-k / FBP
    // LCT Wiener filter: signal-to-noise ratio (regulariser 1/snr, as in the LCT code); NaN: auto,
    // from the data's noise (recon/baselines/lct.h choose_wiener_alpha).
    double snr = std::numeric_limits<double>::quiet_NaN();
    // fbp: laplacian | log | auto (the Laplacian, or the Laplacian of Gaussian when the background
    // model finds a floor whose signal stands less than 2x above its counting noise: a bare second
    // difference then only amplifies the noise)
    std::string filter = "auto";
    double log_sigma = kAuto;  // fbp LoG sigma (metres; auto: half a lateral voxel)
    bool midpoint = false;     // non-confocal data -> midpoint confocal approximation
    // bp / fbp: direct ellipsoidal integration even for confocal data on a regular planar grid; rsd:
    // the phasor-field backprojection (recon/rsd/phasor_bp.h) even on a lattice. Off such a grid both are
    // chosen by themselves.
    bool direct = false;
    bool compensate_falloff = true;  // LCT / f-k radiometric (r^2 / r^4) correction
    // The capture's constant floor (ambient + dark counts) removed before any method reads it:
    // "auto" (estimated from the capture, recon/background.h), "none", or counts per bin.
    std::string background = "auto";
    int threads = 0;  // 0: all cores
    bool quiet = false;
    double max_memory_bytes = 0;  // 0: the machine's available memory
    std::string input_path;       // recorded in Volume.info
};

// One entry of the method table. Every method reads the fields of Params it documents (there is
// one Params for all of them); `run` sees Params::method set to `name` whatever the caller passed
// (methods() sets it: it names the method in errors and in Volume.info).
struct MethodInfo {
    std::string name;
    std::string description;
    std::function<Volume(const Capture&, const Params&)> run;
    // run() takes a capture whose H stays in its file (Capture::stream): the RSD engine reads it in
    // pieces and never holds it whole. Other methods are given resident captures.
    bool streams = false;
};

// The method table, sorted by name: the entries of rsd_methods() and baseline_methods().
const Registry<MethodInfo>& methods();
const MethodInfo& find_method(const std::string& name);  // InputError("--method") listing the known names

// Each source file family lists its own entries (name, description, run); methods() joins them.
std::vector<MethodInfo> rsd_methods();       // rsd_methods.cpp
std::vector<MethodInfo> baseline_methods();  // baseline_methods.cpp

// The resolved voxel grid for a spec and a capture: axes in the wall frame.
struct Grid3 {
    WallFrame frame;
    std::vector<double> x, y, z;
};
// Resolves "auto" entries: depth from half the (wall-to-wall) path length of the time window,
// depth step half a bin. Throws InputError for empty, inverted or absurd grids (more than
// `max_voxels` voxels).
Grid3 resolve_volume(const Capture& c, const VolumeSpec& spec, std::size_t max_voxels = std::size_t(1) << 31);
// Mean spacing of the sensor grid along its axes (metres); lists: the mean nearest-neighbour
// distance of their distinct points. When every sensor point coincides (one detection spot, many
// laser spots), the laser points'. 0 when no two points of either differ.
double wall_spacing(const Capture& c);
// The wall points that set the auto volume's frame and extent: the sensor points; for paired
// non-confocal scans the sensor and laser points together (both bound what the scan sees); the
// laser points alone when every sensor point is one point.
WallGrid scan_points(const Capture& c);
// The sensor points' bounding rectangle in the local x, y of `frame` (metres).
struct WallExtent {
    double lo_x = 1e300, hi_x = -1e300, lo_y = 1e300, hi_y = -1e300;
};
WallExtent sensor_extent(const Capture& c, const WallFrame& frame);

// Volume with axes from the grid and info filled with the common fields (method, input, grid).
Volume make_volume(const Grid3& g, const Params& p);

}  // namespace nlos::recon

// Steps shared by the confocal baselines (LCT, f-k, phasor fields in the LCT domain) and by
// backprojection: the scan's (laser, sensor) pairs, the confocal cube on a regular wall grid with
// time measured from the wall, LCT's t -> t^2 change of variables, and trilinear resampling of a
// method's native volume onto the requested grid.
#pragma once
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "core/capture.h"
#include "core/wall_frame.h"
#include "recon/method.h"

namespace nlos::recon {

// "confocal", "single-laser", "exhaustive", "paired non-confocal" or "Fourier-domain".
std::string scan_type_name(const Capture& c);

// Laser and sensor point of scan pair p (p indexes H's spatial axes in C order).
struct PairIndex {
    std::size_t laser, sensor;
};
std::size_t pair_count(const Capture& c);
PairIndex pair_of(const Capture& c, std::size_t p);
// Path length outside the wall-to-wall legs for pair p: t_start, minus the device legs when the
// capture's times include them. Wall-to-wall path of bin k's start = k * delta_t + path_offset.
double path_offset(const Capture& c, std::size_t p);

// Confocal data on a regular wall grid: bin k of column (ix, iy) holds the signal of wall-to-wall
// path [k dt, (k+1) dt) at wall point (x0 + ix dx, y0 + iy dy) of `frame` (dx, dy > 0).
struct ConfocalCube {
    WallFrame frame;
    std::size_t nx = 0, ny = 0, nt = 0;
    double x0 = 0, y0 = 0, dx = 0, dy = 0, dt = 0;
    // Falloff compensation (t^4 and its kin) stops growing at this wall-to-wall path: past it the
    // data hold noise only (recon/background.h, Background::signal_end).
    double falloff_cap = std::numeric_limits<double>::infinity();
    double falloff_t(double t) const { return t < falloff_cap ? t : falloff_cap; }
    std::vector<float> data;  // [ix][iy][k]
    float* column(std::size_t ix, std::size_t iy) { return data.data() + (ix * ny + iy) * nt; }
    const float* column(std::size_t ix, std::size_t iy) const { return data.data() + (ix * ny + iy) * nt; }
};

// The confocal cube of a confocal capture on a regular X_Y_3 grid, realigned so that bin 0 starts
// when light reaches the wall (t_start and, when included, the device legs removed; fractional
// shifts by linear overlap). Bins past `max_path` (metres of wall-to-wall path, 0: none) are
// dropped. Throws InputError naming `method` for other scan types or irregular grids.
// `floor`: per spatial index of H, subtracted from every bin first (the background model,
// recon/background.h; nullptr: none).
ConfocalCube confocal_cube(const Capture& c, const std::string& method, double max_path = 0,
                          const std::vector<float>* floor = nullptr);

// Bytes confocal_cube would hold (for memory checks before the work).
double confocal_cube_bytes(const Capture& c, double max_path);
// Bins confocal_cube would keep.
std::size_t confocal_cube_bins(const Capture& c, double max_path);

// Largest wall-to-wall path a confocal method needs to reconstruct grid g from the capture's wall
// points: 2 sqrt(z_max^2 + d_max^2), d_max the largest lateral distance from a voxel to a point
// of the sensor grid's bounding box. Later bins cannot reach any voxel of g and are dropped.
double max_confocal_path(const Capture& c, const Grid3& g);

// LCT's change of variables u = t^2 on n uniform bins. Bin k of t covers [k, k+1) (units of dt),
// bin k of u covers [k n, (k+1) n) (units of dt^2). forward: each u bin receives the integral of
// the piecewise-constant t signal over the t interval whose square is that bin (so sums are
// conserved and a delta in t bin m lands in the u bins covering [m^2, (m+1)^2)). inverse: each t
// bin receives the integral of the piecewise-constant u signal over [m^2, (m+1)^2), also
// conserving sums (the density change v = (2z)^2 -> z of the reconstructed volume).
class SquareResampler {
public:
    explicit SquareResampler(std::size_t n);
    std::size_t size() const { return n_; }
    template <class T>
    void forward(const T* in, T* out) const { apply(fwd_, in, out); }
    template <class T>
    void inverse(const T* in, T* out) const { apply(inv_, in, out); }

private:
    struct Sparse {
        std::vector<std::size_t> start;  // n + 1 row offsets
        std::vector<std::size_t> col;
        std::vector<float> w;
    };
    template <class T>
    void apply(const Sparse& s, const T* in, T* out) const {
        for (std::size_t k = 0; k < n_; ++k) {
            T acc = T(0);
            for (std::size_t e = s.start[k]; e < s.start[k + 1]; ++e) acc += in[s.col[e]] * s.w[e];
            out[k] = acc;
        }
    }
    std::size_t n_;
    Sparse fwd_, inv_;
};

// A method's own voxel grid (uniform axes in the wall frame), data [ix][iy][iz].
struct NativeVolume {
    double x0 = 0, y0 = 0, z0 = 0, dx = 1, dy = 1, dz = 1;
    std::size_t nx = 0, ny = 0, nz = 0;
    std::vector<float> data;
};
// Fills v (axes from g, allocated here) by trilinear interpolation of nv; zero outside nv's
// extent; a straight copy when the grids coincide.
void resample_to_grid(const NativeVolume& nv, const Grid3& g, Volume& v);

// Memory check before heavy work: `bytes` against Params::max_memory_bytes (when set) and the
// machine's available memory. InputError naming the method otherwise.
void check_method_memory(double bytes, const Params& p, const std::string& what);

}  // namespace nlos::recon

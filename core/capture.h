// The capture: an impulse response H(x_l -> x_s, t) on the relay wall, in tal's data model.
// H is stored in C order with time (or frequency) on axis 0, exactly as tal / h5py see it.
#pragma once
#include <complex>
#include <cstddef>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/vec.h"

namespace nlos {

class CaptureStream;  // core/capture_stream.h

// tal's HFormat; 10-13 are the Fourier-domain (frequency on axis 0, complex64) versions.
enum class HFormat : int {
    Unknown = 0,
    T_Sx_Sy = 1,
    T_Lx_Ly_Sx_Sy = 2,
    T_Si = 3,
    T_Li_Si = 4,
    F_Sx_Sy = 10,
    F_Lx_Ly_Sx_Sy = 11,
    F_Si = 12,
    F_Li_Si = 13,
};
enum class GridFormat : int { Unknown = 0, N_3 = 1, X_Y_3 = 2 };

// tal's member names ("T_Sx_Sy", ...; "UNKNOWN" for 0 and any value outside the enum), from the one
// table of HFormat members that hformat_members() also returns.
const char* to_string(HFormat f);
// Every member of tal's HFormat as (name, value), UNKNOWN first: the HDF5 enum type of H_format.
const std::vector<std::pair<std::string, int>>& hformat_members();
// tal's HFormat for a stored integer; InputError naming `where` for a value outside the enum
// (0, UNKNOWN, included: no method can read data of an unknown layout).
HFormat hformat_from_int(long long v, const std::string& where);

// What a format says of H's layout. Each is false for UNKNOWN.
// Frequency on axis 0 (complex64 data): the F_ formats.
bool is_fourier(HFormat f);
// H holds every laser x sensor pair, laser axes before sensor axes: T_Lx_Ly_Sx_Sy, T_Li_Si, F_ versions.
bool is_exhaustive_format(HFormat f);
// H's spatial axes hold one laser point per sensor point, or a single laser point: T_Sx_Sy, T_Si, F_ versions.
bool is_paired_format(HFormat f);
// The points (sensor, and laser when exhaustive) are (X, Y) grid axes of H rather than one list
// axis: T_Sx_Sy, T_Lx_Ly_Sx_Sy, F_ versions.
bool is_grid_format(HFormat f);
// Rank of H: one time (or frequency) axis, then one or two axes per grid; 0 for UNKNOWN.
std::size_t hformat_rank(HFormat f);

// How the laser points pair with the sensor points, whatever the domain of H (Capture::scan_kind()).
enum class ScanKind { Confocal, SingleLaser, Exhaustive, PairedNonConfocal };
// "confocal", "single-laser", "exhaustive", "paired non-confocal": the words of messages and of
// Volume.info.
const char* to_string(ScanKind k);

// Points on the relay wall: either a list (N_3, dims = {N}) or a grid (X_Y_3, dims = {X, Y}).
// xyz and normals are in C order: index = ix * Y + iy for a grid.
struct WallGrid {
    GridFormat format = GridFormat::Unknown;
    std::vector<std::size_t> dims;
    std::vector<Vec3> xyz;
    std::vector<Vec3> normals;

    std::size_t size() const { return xyz.size(); }
    std::size_t nx() const { return dims.empty() ? 0 : dims[0]; }
    std::size_t ny() const { return dims.size() < 2 ? 1 : dims[1]; }

    // A regular grid centred at `center` spanning `size` (metres) along unit axes u (x) and v (y),
    // with nx*ny points at cell centres, normals all equal to `normal`.
    static WallGrid regular(const Vec3& center, const Vec3& u, const Vec3& v, const Vec3& normal, double size_u,
                            double size_v, std::size_t nx, std::size_t ny);
    static WallGrid list(std::vector<Vec3> xyz, std::vector<Vec3> normals);
};

struct Capture {
    HFormat h_format = HFormat::Unknown;
    std::vector<std::size_t> shape;       // shape of H, axis 0 = time bins (or frequencies)
    std::vector<float> H;                 // real data (time formats)
    std::vector<std::complex<float>> Hf;  // complex data (Fourier formats)
    std::vector<double> frequencies;      // F_ formats: temporal frequency of each row, cycles per metre of path
    Vec3 sensor_xyz, laser_xyz;           // device positions
    WallGrid sensor_grid, laser_grid;
    int volume_format = 2;  // tal's VolumeFormat (deprecated), X_Y_Z_3
    double delta_t = 0;     // bin width, metres of optical path
    double t_start = 0;     // time of bin 0, metres of optical path
    bool t_accounts_first_and_last_bounces = false;
    nlohmann::json scene_info = nlohmann::json::object();  // YAML/JSON dictionary
    // scene_info as read, when it was block YAML (not JSON); written back with scene_info's keys appended
    std::string scene_info_text;
    // Set when H stays in its file and is read in pieces (core/capture_stream.h; the RSD engine
    // streams it): H and Hf are then empty. Null: H (or Hf) holds the data.
    std::shared_ptr<const CaptureStream> stream;
    bool resident() const { return !stream; }

    std::size_t nt() const { return shape.empty() ? 0 : shape[0]; }
    // Number of spatial samples per time bin (product of shape[1..]).
    std::size_t spatial_size() const;
    std::size_t element_count() const;
    bool is_confocal() const;
    // True when each sensor point has exactly one laser point (confocal or paired lists).
    bool is_laser_paired_to_sensor() const;
    // Exhaustive (T_Lx_Ly_Sx_Sy / T_Li_Si) data holds every laser x sensor pair.
    bool is_exhaustive() const;
    // Exhaustive, else confocal, else single-laser (one laser point), else paired non-confocal.
    ScanKind scan_kind() const;

    // Throws InputError (naming `where` and the field) when shapes, grids or values are inconsistent,
    // H holds NaN/Inf, or there are no bins. A streamed capture's values are checked as they are read.
    void validate(const std::string& where) const;
    // The part of validate() that needs no data: the format, H's shape against it and against the
    // grids, the grids, delta_t and t_start. Loaders call it with `shape` set and H still unread, so
    // a file whose H claims more points than its grids hold fails before anything is allocated.
    void validate_layout(const std::string& where) const;
};

// The scan as messages and Volume.info["scan_type"] name it: "Fourier-domain" for Fourier-domain
// data, else to_string(c.scan_kind()).
std::string scan_type_name(const Capture& c);

}  // namespace nlos

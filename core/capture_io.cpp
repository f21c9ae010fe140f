#include "core/capture_io.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <numeric>

#include "core/atomic_file.h"
#include "core/capture_stream.h"
#include "core/error.h"
#include "core/hdf5_file.h"
#include "core/mat_v5.h"
#include "core/memory.h"
#include "core/named_arrays.h"
#include "core/units.h"
#include "core/yaml_json.h"

namespace nlos {

namespace {

const std::vector<std::pair<std::string, int>> kGridFormatMembers = {{"UNKNOWN", 0}, {"N_3", 1}, {"X_Y_3", 2}};
const std::vector<std::pair<std::string, int>> kVolumeFormatMembers = {
    {"UNKNOWN", 0}, {"N_3", 1}, {"X_Y_Z_3", 2}, {"X_Y_3", 3}};

std::vector<Vec3> to_vec3(const std::vector<double>& v) {
    std::vector<Vec3> out(v.size() / 3);
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = {v[3 * i], v[3 * i + 1], v[3 * i + 2]};
    return out;
}

// Reverses all axes of a C-order array (numpy's .transpose() with no arguments).
std::vector<double> full_transpose(const std::vector<double>& v, std::vector<std::size_t>& dims) {
    std::size_t r = dims.size();
    if (r < 2) return v;
    std::vector<std::size_t> nd(dims.rbegin(), dims.rend());
    std::vector<double> out(v.size());
    std::vector<std::size_t> idx(r, 0);
    for (std::size_t lin = 0; lin < v.size(); ++lin) {
        // idx is the multi-index of lin in `dims`; destination index uses reversed order.
        std::size_t dst = 0;
        for (std::size_t k = 0; k < r; ++k) dst = dst * nd[k] + idx[r - 1 - k];
        out[dst] = v[lin];
        for (std::size_t k = r; k-- > 0;) {
            if (++idx[k] < dims[k]) break;
            idx[k] = 0;
        }
    }
    dims = nd;
    return out;
}

WallGrid read_grid(const H5File& f, const std::string& xyz_name, const std::string& n_name, int format) {
    std::vector<std::size_t> d;
    auto xyz = f.read_double(xyz_name, &d);
    WallGrid g;
    if (d.empty() || d.back() != 3) throw InputError(f.path() + ": " + xyz_name, "last dimension must be 3 (x, y, z)");
    g.xyz = to_vec3(xyz);
    g.dims.assign(d.begin(), d.end() - 1);
    if (g.dims.empty()) g.dims = {1};
    g.format = g.dims.size() == 2 ? GridFormat::X_Y_3 : GridFormat::N_3;
    if (format == 1 || format == 2) {
        GridFormat want = static_cast<GridFormat>(format);
        if (want == GridFormat::N_3 && g.dims.size() == 2) {
            g.dims = {g.dims[0] * g.dims[1]};
        } else if (want != g.format) {
            throw InputError(f.path() + ": " + xyz_name, "shape does not match its grid format");
        }
        g.format = want;
    }
    if (f.has(n_name) && !f.is_null(n_name)) {
        std::vector<std::size_t> nd;
        auto nv = f.read_double(n_name, &nd);
        g.normals = to_vec3(nv);
        if (g.normals.size() == 1 && g.xyz.size() > 1) g.normals.assign(g.xyz.size(), g.normals[0]);
    } else {
        g.normals.assign(g.xyz.size(), Vec3(0, 0, 1));
    }
    return g;
}

// Everything of a tal file; H too unless `read_h` is false (the caller streams it).
Capture read_tal(const H5File& f, bool read_h = true) {
    const std::string& p = f.path();
    Capture c;
    for (auto& k : f.keys()) {
        static const char* known[] = {"H",
                                      "H_format",
                                      "sensor_xyz",
                                      "sensor_grid_xyz",
                                      "sensor_grid_normals",
                                      "sensor_grid_format",
                                      "laser_xyz",
                                      "laser_grid_xyz",
                                      "laser_grid_normals",
                                      "laser_grid_format",
                                      "volume_format",
                                      "delta_t",
                                      "t_start",
                                      "t_accounts_first_and_last_bounces",
                                      "scene_info"};
        if (std::find_if(std::begin(known), std::end(known), [&](const char* s) { return k == s; }) == std::end(known))
            throw InputError(p + ": " + k, "unknown top-level key (tal's schema has no such field)");
    }
    c.h_format = hformat_from_int(f.read_int("H_format"), p + ": H_format");
    if (!f.has("H")) throw InputError(p + ": H", "missing dataset");
    c.shape = f.dims("H");
    int sgf =
        f.has("sensor_grid_format") && !f.is_null("sensor_grid_format") ? (int)f.read_int("sensor_grid_format") : 0;
    int lgf = f.has("laser_grid_format") && !f.is_null("laser_grid_format") ? (int)f.read_int("laser_grid_format") : 0;
    c.sensor_grid = read_grid(f, "sensor_grid_xyz", "sensor_grid_normals", sgf);
    c.laser_grid = read_grid(f, "laser_grid_xyz", "laser_grid_normals", lgf);
    auto vec3_or = [&](const std::string& name) {
        if (!f.has(name) || f.is_null(name)) return Vec3();
        auto v = f.read_double(name);
        if (v.size() != 3) throw InputError(p + ": " + name, "expected 3 values");
        return Vec3(v[0], v[1], v[2]);
    };
    c.sensor_xyz = vec3_or("sensor_xyz");
    c.laser_xyz = vec3_or("laser_xyz");
    if (f.has("volume_format") && !f.is_null("volume_format")) c.volume_format = (int)f.read_int("volume_format");
    c.delta_t = f.read_scalar("delta_t");
    c.t_start = f.has("t_start") && !f.is_null("t_start") ? f.read_scalar("t_start") : 0.0;
    c.t_accounts_first_and_last_bounces =
        f.has("t_accounts_first_and_last_bounces") && !f.is_null("t_accounts_first_and_last_bounces")
            ? f.read_int("t_accounts_first_and_last_bounces") != 0
            : false;
    if (f.has("scene_info") && !f.is_null("scene_info") && f.is_string("scene_info")) {
        std::string text = f.read_string("scene_info");
        if (!parse_yaml_flow(text, c.scene_info)) c.scene_info_text = text;
    }
    if (is_fourier(c.h_format)) {
        auto& fr = c.scene_info["fourier"]["frequencies"];
        if (!fr.is_array())
            throw InputError(p + ": scene_info.fourier.frequencies", "missing for a Fourier-domain capture");
        for (auto& v : fr) {
            if (!v.is_number()) throw InputError(p + ": scene_info.fourier.frequencies", "must be numbers");
            c.frequencies.push_back(v.get<double>());
        }
    }
    // Everything H's shape must agree with is known: check it before reading (or allocating) H.
    c.validate_layout(p);
    if (!read_h) return c;
    double bytes = is_fourier(c.h_format) ? 8.0 : 4.0;
    for (auto d : c.shape) bytes *= static_cast<double>(d);
    check_fits_in_memory(bytes, p + ": H", "H");
    std::vector<std::size_t> read_shape;
    if (is_fourier(c.h_format))
        c.Hf = f.read_complex("H", &read_shape);
    else
        c.H = f.read_float("H", &read_shape);
    if (read_shape != c.shape) throw InputError(p + ": H", "shape changed while reading");
    return c;
}

// np.moveaxis(H, range(n), dest) followed by a sum over the first two axes (colors, bounces),
// as tal converts Zaragoza data.
std::vector<float> move_and_sum(const std::vector<float>& src, const std::vector<std::size_t>& sd,
                                const std::vector<int>& dest, std::vector<std::size_t>& out_dims) {
    std::size_t r = sd.size();
    std::vector<std::size_t> dd(r);
    for (std::size_t k = 0; k < r; ++k) dd[dest[k]] = sd[k];
    out_dims.assign(dd.begin() + 2, dd.end());
    std::size_t out_n = 1;
    for (auto x : out_dims) out_n *= x;
    std::vector<double> acc(out_n, 0.0);
    std::vector<std::size_t> idx(r, 0), didx(r);
    for (std::size_t lin = 0; lin < src.size(); ++lin) {
        for (std::size_t k = 0; k < r; ++k) didx[dest[k]] = idx[k];
        std::size_t o = 0;
        for (std::size_t k = 2; k < r; ++k) o = o * dd[k] + didx[k];
        acc[o] += src[lin];
        for (std::size_t k = r; k-- > 0;) {
            if (++idx[k] < sd[k]) break;
            idx[k] = 0;
        }
    }
    // squeeze unit dimensions (e.g. a single laser point)
    std::vector<std::size_t> sq;
    for (std::size_t k = 0; k < out_dims.size(); ++k)
        if (out_dims[k] != 1 || k == 0) sq.push_back(out_dims[k]);
    out_dims = sq;
    return std::vector<float>(acc.begin(), acc.end());
}

Capture read_zaragoza(const H5File& f) {
    const std::string& p = f.path();
    Capture c;
    std::vector<std::size_t> d = f.dims("data");
    double bytes = 4.0;
    for (auto x : d) bytes *= static_cast<double>(x);
    check_fits_in_memory(bytes * 1.5, p + ": data", "data");  // the array and its sum over colours and bounces
    auto data = f.read_float("data", &d);
    std::vector<int> dest;
    if (d.size() == 7) {
        if (d[4] == 6)
            dest = {4, 3, 6, 5, 1, 2, 0};
        else if (d[2] == 6)
            dest = {0, 2, 1, 6, 5, 4, 3};
        else
            throw InputError(p + ": data", "7-dimensional data in an unrecognised axis order");
    } else if (d.size() == 5) {
        if (d[0] == d[1])
            dest = {3, 4, 1, 2, 0};
        else if (d[3] == d[4])
            dest = {0, 2, 1, 4, 3};
        else
            throw InputError(p + ": data", "5-dimensional data in an unrecognised axis order");
    } else {
        throw InputError(p + ": data",
                         "expected 5 (confocal) or 7 (exhaustive) dimensions, found " + std::to_string(d.size()));
    }
    c.H = move_and_sum(data, d, dest, c.shape);
    c.h_format = c.shape.size() == 3 ? HFormat::T_Sx_Sy : HFormat::T_Lx_Ly_Sx_Sy;
    auto grid = [&](const std::string& name, const std::string& nname) {
        std::vector<std::size_t> gd;
        auto v = f.read_double(name, &gd);
        if (gd.size() < 2 || (gd[0] != 3 && gd.back() != 3))
            throw InputError(p + ": " + name,
                             "expected points of 3 coordinates (an array of shape (3, ...) or (..., 3))");
        if (gd[0] == 3) v = full_transpose(v, gd);
        WallGrid g;
        g.format = GridFormat::X_Y_3;
        g.dims.assign(gd.begin(), gd.end() - 1);
        g.xyz = to_vec3(v);
        if (f.has(nname)) {
            std::vector<std::size_t> nd;
            auto nv = f.read_double(nname, &nd);
            if (!nd.empty() && nd[0] == 3) nv = full_transpose(nv, nd);
            if (nv.size() != v.size())
                throw InputError(p + ": " + nname, "holds " + std::to_string(nv.size() / 3) + " normals for " +
                                                       std::to_string(v.size() / 3) + " points");
            g.normals = to_vec3(nv);
        } else {
            g.normals.assign(g.xyz.size(), Vec3(0, 0, 1));
        }
        if (g.dims.size() != 2) {
            g.format = GridFormat::N_3;
            g.dims = {g.xyz.size()};
        }
        return g;
    };
    c.sensor_grid = grid("cameraGridPositions", "cameraGridNormals");
    c.laser_grid = grid("laserGridPositions", "laserGridNormals");
    auto v3 = [&](const std::string& name) {
        auto v = f.read_double(name);
        if (v.size() != 3) throw InputError(p + ": " + name, "expected 3 values");
        return Vec3(v[0], v[1], v[2]);
    };
    c.sensor_xyz = v3("cameraPosition");
    c.laser_xyz = v3("laserPosition");
    c.delta_t = f.read_scalar("deltaT");
    c.t_start = f.read_scalar("t0");
    c.t_accounts_first_and_last_bounces = true;
    c.scene_info = {{"original_format", "HDF5_ZNLOS"}};
    if (f.has("hiddenVolumePosition")) {
        auto pos = f.read_double("hiddenVolumePosition");
        auto size = f.read_double("hiddenVolumeSize");
        if (size.size() == 1) size.assign(3, size[0]);
        c.scene_info["volume"] = {{"center", pos}, {"size", size}};
    }
    if (c.h_format == HFormat::T_Sx_Sy && c.laser_grid.size() != c.sensor_grid.size() && c.laser_grid.size() != 1)
        throw InputError(p + ": laserGridPositions", "confocal data needs one laser point per sensor point");
    return c;
}

// LCT / f-k captures: a confocal (x, y, t) cube in MATLAB's column-major order, t = 0 when light
// reaches the wall (f-k's `tofgrid` gives a per-pixel offset in picoseconds that is removed here).
// Axis convention: MATLAB index (i, j) is wall point (x_i, y_{N1-1-j}); with it the letters of the
// authors' "S U" capture read upright and unmirrored seen from the wall, as the front views are drawn
// (core/image.h; checked on data_s_u.mat): the letters face the wall, to be read from it.
Capture read_mat(const std::string& path, CaptureFileKind kind, const MatReadOptions& opt) {
    check_mat_v5(path);
    MatFile mf(path);
    const char* name = kind == CaptureFileKind::LctMat ? "rect_data" : "meas";
    {
        MatVar info(Mat_VarReadInfo(mf.m, name));
        if (!info.v) throw InputError(path + ": " + name, "missing variable");
        if (info.v->rank != 3) throw InputError(path + ": " + name, "expected a 3D (x, y, t) array");
        double elems = 1;
        for (int i = 0; i < 3; ++i) elems *= static_cast<double>(info.v->dims[i]);
        if (elems == 0) throw InputError(path + ": " + name, "is empty");
        // matio's copy (at most 8 bytes a value), its conversion to double, and the float capture
        check_fits_in_memory(elems * 20.0, path + ": " + name, "the capture");
    }
    MatVar data(Mat_VarRead(mf.m, name));
    if (!data.v || !data.v->data) throw InputError(path + ": " + name, "cannot read the variable (damaged file?)");
    if (data.v->rank != 3) throw InputError(path + ": " + name, "expected a 3D (x, y, t) array");
    std::size_t n0 = data.v->dims[0], n1 = data.v->dims[1], nt_raw = data.v->dims[2];
    if (data.v->data_size <= 0 ||
        static_cast<double>(data.v->nbytes) < static_cast<double>(n0) * n1 * nt_raw * data.v->data_size)
        throw InputError(path + ": " + name, "holds fewer values than its dimensions say (damaged file?)");
    auto vals = mat_to_double(data.v, path + ": " + name);
    double half = opt.half_width;
    if (half <= 0) {
        MatVar w(Mat_VarRead(mf.m, "width"));
        if (w.v) {
            auto wv = mat_to_double(w.v, path + ": width");
            if (wv.size() != 1 || !(std::isfinite(wv[0]) && wv[0] > 0))
                throw InputError(path + ": width", "expected one positive half-width in metres");
            half = wv[0];
        } else {
            half = 1.0;
        }
    }
    double bin_ps = opt.bin_width_ps > 0 ? opt.bin_width_ps : (kind == CaptureFileKind::LctMat ? 4.0 : 32.0);
    std::vector<double> shift(n0 * n1, 0.0);  // bins to shift each pixel earlier
    if (kind == CaptureFileKind::FkMat) {
        MatVar tg(Mat_VarRead(mf.m, "tofgrid"));
        if (tg.v) {
            auto t = mat_to_double(tg.v, path + ": tofgrid");
            if (t.size() != n0 * n1) throw InputError(path + ": tofgrid", "must have one entry per pixel");
            for (std::size_t k = 0; k < t.size(); ++k) {
                if (!(std::abs(t[k]) < 1e12))
                    throw InputError(path + ": tofgrid", "holds a non-finite or absurd offset");
                shift[k] = std::floor(t[k] / bin_ps);
            }
        }
    }
    std::size_t ds = std::max<std::size_t>(1, opt.downsample_t);
    std::size_t nt = nt_raw / ds;
    if (opt.max_bins > 0) nt = std::min(nt, opt.max_bins);
    if (nt == 0) throw InputError(path + ": " + name, "no time bins");
    Capture c;
    c.h_format = HFormat::T_Sx_Sy;
    std::size_t nx = n0, ny = n1;
    c.shape = {nt, nx, ny};
    c.H.assign(nt * nx * ny, 0.0f);
    for (std::size_t i = 0; i < n0; ++i)
        for (std::size_t j = 0; j < n1; ++j) {
            std::size_t ix = i, iy = n1 - 1 - j;
            long sh = static_cast<long>(shift[i + n0 * j]);
            for (std::size_t t = 0; t < nt * ds; ++t) {
                long src_t = static_cast<long>(t) + sh;
                if (src_t < 0 || src_t >= static_cast<long>(nt_raw)) continue;
                c.H[(t / ds) * nx * ny + ix * ny + iy] += static_cast<float>(vals[i + n0 * (j + n1 * src_t)]);
            }
        }
    c.sensor_grid = WallGrid::regular({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, 2 * half, 2 * half, nx, ny);
    // LCT's grid runs from -width to +width inclusive; match that spacing exactly.
    for (std::size_t ix = 0; ix < nx; ++ix)
        for (std::size_t iy = 0; iy < ny; ++iy) {
            double x = nx > 1 ? -half + 2 * half * ix / (nx - 1.0) : 0;
            double y = ny > 1 ? -half + 2 * half * iy / (ny - 1.0) : 0;
            c.sensor_grid.xyz[ix * ny + iy] = {x, y, 0};
        }
    c.laser_grid = c.sensor_grid;
    c.delta_t = ps_to_m(bin_ps) * ds;
    c.t_start = 0;
    c.t_accounts_first_and_last_bounces = false;
    c.scene_info = {{"original_format", kind == CaptureFileKind::LctMat ? "MAT_LCT" : "MAT_FK"},
                    {"bin_width_ps", bin_ps * ds},
                    {"half_width", half}};
    return c;
}

// The zip signature numpy's .npz files start with.
bool has_zip_magic(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    char h[4] = {0};
    in.read(h, 4);
    return h[0] == 'P' && h[1] == 'K' && ((h[2] == 3 && h[3] == 4) || (h[2] == 5 && h[3] == 6));
}

CaptureFileKind hdf5_capture_kind(const H5File& f) {
    if (f.has("data")) return CaptureFileKind::ZaragozaHdf5;
    if (f.has("H")) return CaptureFileKind::TalHdf5;
    if (f.has("rect_data")) return CaptureFileKind::LctMat;  // MATLAB v7.3 files are HDF5
    if (f.has("meas")) return CaptureFileKind::FkMat;
    throw InputError(f.path(), "unrecognised capture file: no `H` (tal) or `data` (Zaragoza) dataset");
}

}  // namespace

CaptureFileKind detect_capture_kind(const std::string& path) {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw InputError(path, "file does not exist or cannot be read");
    if (has_mat_magic(path)) {
        MatFile mf(path);
        MatVar a(Mat_VarReadInfo(mf.m, "rect_data"));
        if (a.v) return CaptureFileKind::LctMat;
        MatVar b(Mat_VarReadInfo(mf.m, "meas"));
        if (b.v) return CaptureFileKind::FkMat;
        std::string holds;
        if (is_mat_v5(path)) {
            std::vector<std::string> none;
            holds = "; it holds " + read_mat_arrays(path, &none).listing();
        }
        throw InputError(path, "MATLAB file has neither `rect_data` (LCT) nor `meas` (f-k)" + holds +
                                   ". Named arrays convert with nlos convert " + path +
                                   " --H VAR --sensor-points [FILE:]VAR [--laser-points [FILE:]VAR] --bin-width-ps PS "
                                   "(or --delta-t M) -o out.h5 (docs/captures.md)");
    }
    if (has_zip_magic(path))
        throw InputError(path, "an .npz of named arrays, not a capture: convert it first with nlos convert " + path +
                                   " -o out.h5 (--H VAR --sensor-points [FILE:]VAR ... name its arrays; "
                                   "docs/captures.md)");
    return hdf5_capture_kind(H5File(path, H5File::Mode::Read));
}

Capture read_capture(const std::string& path, const MatReadOptions& mat) {
    Capture c;
    if (has_mat_magic(path)) {
        c = read_mat(path, detect_capture_kind(path), mat);
    } else {
        if (has_zip_magic(path)) detect_capture_kind(path);  // refused, naming what to do with it
        H5File f(path, H5File::Mode::Read);                  // opened (and probed) once
        CaptureFileKind kind = hdf5_capture_kind(f);
        if (kind == CaptureFileKind::LctMat || kind == CaptureFileKind::FkMat)
            c = read_mat(path, kind, mat);
        else
            c = kind == CaptureFileKind::TalHdf5 ? read_tal(f) : read_zaragoza(f);
    }
    c.validate(path);
    return c;
}

Capture read_capture_streamed(const std::string& path, std::size_t zero_bins) {
    if (has_mat_magic(path) || has_zip_magic(path) || detect_capture_kind(path) != CaptureFileKind::TalHdf5) return {};
    auto f = std::make_shared<const H5File>(path, H5File::Mode::Read);
    Capture c = read_tal(*f, false);
    f->check_readable("H", is_fourier(c.h_format));
    c.stream = std::make_shared<const CaptureStream>(f, c.shape, is_fourier(c.h_format), zero_bins);
    c.validate(path);
    return c;
}

void write_capture(const std::string& path, const Capture& c) {
    c.validate(path);
    AtomicOutput out(path);
    {
        H5File f(out.temp_path(), H5File::Mode::Truncate);
        if (is_fourier(c.h_format))
            f.write_complex("H", c.Hf.data(), c.shape);
        else
            f.write_float("H", c.H.data(), c.shape);
        f.write_enum("H_format", static_cast<int>(c.h_format), hformat_members());
        auto write_grid = [&](const WallGrid& g, const std::string& prefix) {
            std::vector<std::size_t> dims = g.dims;
            dims.push_back(3);
            std::vector<float> xyz(g.size() * 3), nrm(g.size() * 3);
            for (std::size_t i = 0; i < g.size(); ++i)
                for (int k = 0; k < 3; ++k) {
                    xyz[3 * i + k] = static_cast<float>(g.xyz[i][k]);
                    nrm[3 * i + k] = static_cast<float>(g.normals[i][k]);
                }
            f.write_float(prefix + "_grid_xyz", xyz.data(), dims);
            f.write_float(prefix + "_grid_normals", nrm.data(), dims);
            f.write_enum(prefix + "_grid_format", static_cast<int>(g.format), kGridFormatMembers);
        };
        write_grid(c.sensor_grid, "sensor");
        write_grid(c.laser_grid, "laser");
        float s3[3] = {(float)c.sensor_xyz.x, (float)c.sensor_xyz.y, (float)c.sensor_xyz.z};
        float l3[3] = {(float)c.laser_xyz.x, (float)c.laser_xyz.y, (float)c.laser_xyz.z};
        f.write_float("sensor_xyz", s3, {3});
        f.write_float("laser_xyz", l3, {3});
        f.write_enum("volume_format", c.volume_format, kVolumeFormatMembers);
        f.write_double_scalar("delta_t", c.delta_t);
        f.write_double_scalar("t_start", c.t_start);
        f.write_bool("t_accounts_first_and_last_bounces", c.t_accounts_first_and_last_bounces);
        nlohmann::json info = c.scene_info;
        if (is_fourier(c.h_format)) info["fourier"]["frequencies"] = c.frequencies;
        std::string text;
        if (c.scene_info_text.empty()) {
            text = to_yaml_flow(info);
        } else {
            // Block YAML kept from the input (e.g. tal's yaml.dump): our keys are appended as
            // top-level `key: {flow value}` lines, which a YAML reader merges into the same mapping.
            text = c.scene_info_text;
            if (!text.empty() && text.back() != '\n') text += '\n';
            if (info.is_object())
                for (auto it = info.begin(); it != info.end(); ++it)
                    text += nlohmann::json(it.key()).dump() + ": " + to_yaml_flow(it.value());
        }
        f.write_string("scene_info", text);
    }
    out.commit();
}

}  // namespace nlos

// nlos.Capture, nlos.Volume, nlos.read_capture, nlos.read_volume.
#include <cstring>

#include "core/atomic_file.h"
#include "core/image.h"
#include "python/src/bindings.h"
#include "python/src/call.h"
#include "recon/recon_images.h"

namespace nlos::pyglue {

namespace {

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles to be viewed by numpy");

// A read-only numpy view of `n` Vec3 (shape dims + (3,)) inside `owner`.
py::array vec3_view(const std::vector<Vec3>& v, std::vector<std::size_t> dims, py::handle owner) {
    if (dims.empty()) dims = {v.size()};
    dims.push_back(3);
    std::vector<py::ssize_t> shape(dims.begin(), dims.end());
    py::array a(py::dtype::of<double>(), shape, reinterpret_cast<const double*>(v.data()), owner);
    a.attr("setflags")(py::arg("write") = false);
    return a;
}

py::array point_view(const Vec3& p, py::handle owner) {
    py::array a(py::dtype::of<double>(), std::vector<py::ssize_t>{3}, &p.x, owner);
    a.attr("setflags")(py::arg("write") = false);
    return a;
}

template <class T>
py::array vector_view(const std::vector<T>& v, py::handle owner, bool writeable = false) {
    py::array a(py::dtype::of<T>(), std::vector<py::ssize_t>{static_cast<py::ssize_t>(v.size())}, v.data(), owner);
    if (!writeable) a.attr("setflags")(py::arg("write") = false);
    return a;
}

const char* grid_format_name(GridFormat f) {
    return f == GridFormat::X_Y_3 ? "X_Y_3" : f == GridFormat::N_3 ? "N_3" : "UNKNOWN";
}

// scene_info.ground_truth's maps as arrays (depth X x Y, normals X x Y x 3, albedo X x Y).
py::object ground_truth_arrays(const Capture& c) {
    if (!c.scene_info.is_object() || !c.scene_info.contains("ground_truth")) return py::none();
    const nlohmann::json& gt = c.scene_info["ground_truth"];
    py::dict out;
    for (auto it = gt.begin(); it != gt.end(); ++it) {
        const std::string& k = it.key();
        if (k != "depth" && k != "normals" && k != "albedo") {
            out[py::str(k)] = to_python(it.value());
            continue;
        }
        const nlohmann::json& rows = it.value();
        const std::size_t nx = rows.size(), ny = nx ? rows[0].size() : 0, nc = k == "normals" ? 3 : 1;
        std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(nx), static_cast<py::ssize_t>(ny)};
        if (nc == 3) shape.push_back(3);
        py::array_t<double> a(shape);
        double* d = a.mutable_data();
        const std::string where = "scene_info.ground_truth." + k;
        for (std::size_t i = 0; i < nx; ++i) {
            if (!rows[i].is_array() || rows[i].size() != ny) throw InputError(where, "ragged rows");
            for (std::size_t j = 0; j < ny; ++j) {
                const nlohmann::json& e = rows[i][j];
                if (nc == 1) {
                    if (!e.is_number()) throw InputError(where, "must hold numbers");
                    d[i * ny + j] = e.get<double>();
                } else {
                    if (!e.is_array() || e.size() != 3) throw InputError(where, "must hold 3-vectors");
                    for (std::size_t q = 0; q < 3; ++q) d[(i * ny + j) * 3 + q] = e[q].get<double>();
                }
            }
        }
        out[py::str(k)] = a;
    }
    return std::move(out);
}

std::string capture_repr(const CaptureObj& o) {
    const Capture& c = *o.c;
    std::string s = "<nlos.Capture " + std::string(to_string(c.h_format)) + " H";
    for (std::size_t i = 0; i < c.shape.size(); ++i) s += (i ? " x " : " ") + std::to_string(c.shape[i]);
    if (!is_fourier(c.h_format)) {
        char b[96];
        std::snprintf(b, sizeof b, ", %zu bins of %.4g m from %.4g m", c.nt(), c.delta_t, c.t_start);
        s += b;
    }
    if (!o.path.empty()) s += ", " + o.path;
    return s + ">";
}

// Getter of the read-only view of one array (xyz or normals) of the capture's sensor or laser grid.
auto grid_array(WallGrid Capture::*grid, std::vector<Vec3> WallGrid::*array) {
    return [grid, array](py::object self) {
        const WallGrid& g = (*self.cast<const CaptureObj&>().c).*grid;
        return vec3_view(g.*array, g.dims, self);
    };
}

// Getter of the name of the format of the capture's sensor or laser grid.
auto grid_format(WallGrid Capture::*grid) {
    return [grid](const CaptureObj& o) { return std::string(grid_format_name(((*o.c).*grid).format)); };
}

// Getter of the read-only view of the capture's sensor or laser device position.
auto device_point(Vec3 Capture::*device) {
    return [device](py::object self) { return point_view((*self.cast<const CaptureObj&>().c).*device, self); };
}

// Getter of the read-only view of one axis of the volume.
auto volume_axis(std::vector<double> Volume::*axis) {
    return [axis](py::object self) { return vector_view((*self.cast<const VolumeObj&>().v).*axis, self); };
}

// Runs f, a library call reading or writing `path`, through locked_call; its InputErrors are
// raised as Python exceptions naming `path`.
template <class F>
auto hdf5_call(const std::string& path, F&& f) -> decltype(f()) {
    return guarded({path}, [&] { return locked_call(f); });
}

}  // namespace

py::object read_capture_impl(const std::string& path, const MatReadOptions& mat) {
    auto o = std::make_shared<CaptureObj>();
    o->path = path;
    o->mat = mat;
    *o->c = hdf5_call(path, [&] { return read_capture(path, mat); });
    return py::cast(o);
}

namespace {

using CaptureClass = py::class_<CaptureObj, std::shared_ptr<CaptureObj>>;
using VolumeClass = py::class_<VolumeObj, std::shared_ptr<VolumeObj>>;

// H and its axis: format, shape, time bins or frequencies.
void capture_data(CaptureClass& cap) {
    cap.def_property_readonly(
           "H",
           [](py::object self) -> py::array {
               const CaptureObj& o = self.cast<const CaptureObj&>();
               const Capture& c = *o.c;
               std::vector<py::ssize_t> shape(c.shape.begin(), c.shape.end());
               if (is_fourier(c.h_format))
                   return py::array(py::dtype::of<std::complex<float>>(), shape, c.Hf.data(), self);
               return py::array(py::dtype::of<float>(), shape, c.H.data(), self);
           },
           "The measurement, time (or frequency) on axis 0: float32 (complex64 for F_ formats), C order, "
           "a view of the capture's memory (no copy; writable).")
        .def_property_readonly(
            "h_format", [](const CaptureObj& o) { return std::string(to_string(o.c->h_format)); },
            "tal's H_format as a name: T_Sx_Sy (confocal or single laser grid), T_Lx_Ly_Sx_Sy (exhaustive), "
            "T_Si, T_Li_Si, or the F_ (Fourier-domain) versions.")
        .def_property_readonly(
            "h_format_code", [](const CaptureObj& o) { return static_cast<int>(o.c->h_format); },
            "tal's H_format enum value (1-4, 10-13).")
        .def_property_readonly(
            "shape", [](const CaptureObj& o) { return py::tuple(py::cast(o.c->shape)); }, "Shape of H.")
        .def_property_readonly(
            "nt", [](const CaptureObj& o) { return o.c->nt(); },
            "Number of time bins (frequencies for F_ formats): H.shape[0].")
        .def_property_readonly(
            "delta_t", [](const CaptureObj& o) { return o.c->delta_t; }, "Bin width, metres of optical path.")
        .def_property_readonly(
            "t_start", [](const CaptureObj& o) { return o.c->t_start; },
            "Time of bin 0's start, metres of optical path.")
        .def_property_readonly(
            "t",
            [](const CaptureObj& o) -> py::object {
                const Capture& c = *o.c;
                if (is_fourier(c.h_format)) return py::none();
                py::array_t<double> t(static_cast<py::ssize_t>(c.nt()));
                double* d = t.mutable_data();
                for (std::size_t i = 0; i < c.nt(); ++i) d[i] = c.t_start + static_cast<double>(i) * c.delta_t;
                return std::move(t);
            },
            "Start of each time bin in metres of optical path (t_start + i * delta_t, as tal); None for "
            "Fourier-domain captures (see frequencies).")
        .def_property_readonly(
            "frequencies",
            [](py::object self) -> py::object {
                const CaptureObj& o = self.cast<const CaptureObj&>();
                if (!is_fourier(o.c->h_format)) return py::none();
                return vector_view(o.c->frequencies, self);
            },
            "F_ captures: the temporal frequency of each row of H, cycles per metre of path; None otherwise.");
}

// Where the laser and sensor points and devices are.
void capture_geometry(CaptureClass& cap) {
    cap.def_property_readonly("sensor_grid_xyz", grid_array(&Capture::sensor_grid, &WallGrid::xyz),
                              "Sensor points on the wall, metres: (X, Y, 3) for a grid (X_Y_3), (N, 3) for a list "
                              "(N_3). Read-only view.")
        .def_property_readonly("sensor_grid_normals", grid_array(&Capture::sensor_grid, &WallGrid::normals),
                               "Wall normals at the sensor points, shaped as sensor_grid_xyz. Read-only view.")
        .def_property_readonly("laser_grid_xyz", grid_array(&Capture::laser_grid, &WallGrid::xyz),
                               "Laser points on the wall, metres: (X, Y, 3) or (N, 3). Read-only view.")
        .def_property_readonly("laser_grid_normals", grid_array(&Capture::laser_grid, &WallGrid::normals),
                               "Wall normals at the laser points, shaped as laser_grid_xyz. Read-only view.")
        .def_property_readonly("sensor_grid_format", grid_format(&Capture::sensor_grid),
                               "'X_Y_3' (a grid) or 'N_3' (a list).")
        .def_property_readonly("laser_grid_format", grid_format(&Capture::laser_grid),
                               "'X_Y_3' (a grid) or 'N_3' (a list).")
        .def_property_readonly("sensor_xyz", device_point(&Capture::sensor_xyz),
                               "Position of the sensor device, metres.")
        .def_property_readonly("laser_xyz", device_point(&Capture::laser_xyz), "Position of the laser device, metres.")
        .def_property_readonly(
            "t_accounts_first_and_last_bounces",
            [](const CaptureObj& o) { return o.c->t_accounts_first_and_last_bounces; },
            "Whether t includes the device-to-wall legs.")
        .def_property_readonly(
            "is_confocal", [](const CaptureObj& o) { return o.c->is_confocal(); },
            "Laser points equal sensor points (T_Sx_Sy with equal grids).")
        .def_property_readonly(
            "is_exhaustive", [](const CaptureObj& o) { return o.c->is_exhaustive(); },
            "H holds every laser x sensor pair (T_Lx_Ly_Sx_Sy / T_Li_Si).");
}

// What the capture records about itself: scene_info, ground truth, per-bounce captures, statistics, file.
void capture_metadata(CaptureClass& cap) {
    cap.def_property(
           "scene_info", [](const CaptureObj& o) { return to_python(o.c->scene_info); },
           [](CaptureObj& o, py::handle d) {
               if (!py::isinstance<py::dict>(d)) throw py::type_error("scene_info must be a dict");
               o.c->scene_info = from_python(d, "scene_info");
           },
           "scene_info as a dict (a copy: assign a dict to change it). Renders hold the full config, the tool "
           "version, scene bounds, render statistics and the ground truth.")
        .def_property_readonly(
            "ground_truth", [](const CaptureObj& o) { return ground_truth_arrays(*o.c); },
            "The renderer's ground truth as arrays: 'depth' (X, Y; -1 where nothing is hit), 'normals' (X, Y, 3), "
            "'albedo' (X, Y), plus its metadata (extent, resolution, ...); None if the capture has none.")
        .def_property_readonly(
            "bounces", [](const CaptureObj& o) { return o.bounces; },
            "Renders with render.per_bounce: {order k: Capture of bounce order k} (the capture itself holds their "
            "sum); empty otherwise.")
        .def_property_readonly(
            "render_stats", [](const CaptureObj& o) { return to_python(o.stats); },
            "For a capture rendered in this process: paths traced, rays cast and tracing seconds (what `nlos "
            "render` prints); None otherwise.")
        .def_property_readonly(
            "path",
            [](const CaptureObj& o) -> py::object {
                if (o.path.empty()) return py::none();
                return py::str(o.path);
            },
            "The file this capture was read from or last written to, or None.");
}

// write, copy and the representation.
void capture_methods(CaptureClass& cap) {
    cap.def(
           "write",
           [](CaptureObj& o, py::handle path) {
               std::string p = fspath(path, "Capture.write: path");
               hdf5_call(p, [&] {
                   write_capture(p, *o.c);
                   return 0;
               });
               o.path = p;
           },
           py::arg("path"),
           "Writes the capture as tal's HDF5 schema (as `nlos render` and `nlos convert` do), atomically: a "
           "temporary name renamed on success, so a failure or Ctrl-C leaves nothing behind.")
        .def(
            "copy",
            [](const CaptureObj& o) {
                auto n = std::make_shared<CaptureObj>();
                *n->c = *o.c;
                n->path = o.path;
                n->mat = o.mat;
                return n;
            },
            "A deep copy (its own H).")
        .def(
            "_h_address",
            [](const CaptureObj& o) {
                return reinterpret_cast<std::uintptr_t>(is_fourier(o.c->h_format)
                                                            ? static_cast<const void*>(o.c->Hf.data())
                                                            : static_cast<const void*>(o.c->H.data()));
            },
            "Address of the C++ capture's H buffer (for tests of the no-copy views).")
        .def("__repr__", &capture_repr);
}

// nlos.Capture and nlos.read_capture.
void bind_capture(py::module_& m) {
    CaptureClass cap(m, "Capture", R"doc(
A transient capture: the impulse response H(x_l -> x_s, t) on the relay wall, in tal's data model.

Obtained from nlos.render() or nlos.read_capture(). ``H`` is a numpy view of the C++ capture's
own buffer (no copy): writing to it changes what recon() and write() see.
)doc");
    capture_data(cap);
    capture_geometry(cap);
    capture_metadata(cap);
    capture_methods(cap);

    m.def(
        "read_capture",
        [](py::handle path, double bin_width_ps, double half_width, long long downsample_t, long long max_bins) {
            std::string p = fspath(path, "read_capture: path");
            MatReadOptions mat;
            mat.bin_width_ps = bin_width_ps;
            mat.half_width = half_width;
            if (downsample_t < 1) throw InputError("--downsample-t", "must be >= 1");
            if (max_bins < 0) throw InputError("--max-bins", "must be >= 0");
            mat.downsample_t = static_cast<std::size_t>(downsample_t);
            mat.max_bins = static_cast<std::size_t>(max_bins);
            return read_capture_impl(p, mat);
        },
        py::arg("path"), py::kw_only(), py::arg("bin_width_ps") = 0.0, py::arg("half_width") = 0.0,
        py::arg("downsample_t") = 1, py::arg("max_bins") = 0,
        R"doc(Reads any capture the CLI reads: tal HDF5, the Zaragoza dataset's HDF5, the LCT (rect_data) and f-k (meas) .mat files.

The keywords are `nlos recon`'s / `nlos convert`'s options for .mat captures: bin_width_ps (0: the
authors' 4 ps / 32 ps), half_width (metres; 0: the file's width, f-k 1 m), downsample_t (sum this
many bins), max_bins (0: all). Raises FileNotFoundError for a missing file and ValueError (the CLI's
message, naming the file and field) for a malformed one.)doc");
}

// The volume and its axes, and its info.
void volume_properties(VolumeClass& vol) {
    vol.def_property_readonly(
           "data",
           [](py::object self) {
               const Volume& v = *self.cast<const VolumeObj&>().v;
               std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(v.nx()), static_cast<py::ssize_t>(v.ny()),
                                              static_cast<py::ssize_t>(v.nz())};
               if (!v.t.empty()) shape.insert(shape.begin(), static_cast<py::ssize_t>(v.t.size()));
               return py::array(py::dtype::of<float>(), shape, v.data.data(), self);
           },
           "The volume, float32, C order (nx, ny, nz) or (nt, nx, ny, nz): a view of the volume's memory "
           "(no copy; writable).")
        .def_property_readonly("x", volume_axis(&Volume::x), "x axis (metres, wall frame). Read-only view.")
        .def_property_readonly("y", volume_axis(&Volume::y), "y axis (metres, wall frame). Read-only view.")
        .def_property_readonly("z", volume_axis(&Volume::z), "z axis: distance from the wall (metres). Read-only view.")
        .def_property_readonly(
            "t",
            [](py::object self) -> py::object {
                const Volume& v = *self.cast<const VolumeObj&>().v;
                if (v.t.empty()) return py::none();
                return vector_view(v.t, self);
            },
            "Transient reconstructions: the time of each frame (metres of path); None for a 3D volume.")
        .def_property_readonly(
            "shape", [](py::object self) { return self.attr("data").attr("shape"); }, "Shape of data.")
        .def_property(
            "info", [](const VolumeObj& o) { return to_python(o.v->info); },
            [](VolumeObj& o, py::handle d) {
                if (!py::isinstance<py::dict>(d)) throw py::type_error("info must be a dict");
                o.v->info = from_python(d, "info");
            },
            "What the volume's file records in `info`, as a dict (a copy: assign to change it): the method, "
            "every parameter used, the input, the run time.");
}

// write, write_views and the representation.
void volume_methods(VolumeClass& vol) {
    vol.def(
           "write",
           [](const VolumeObj& o, py::handle path) {
               std::string p = fspath(path, "Volume.write: path");
               hdf5_call(p, [&] {
                   write_volume(p, *o.v);
                   return 0;
               });
           },
           py::arg("path"), "Writes the volume as `nlos recon -o` does (HDF5: volume, x, y, z[, t], info), atomically.")
        .def(
            "write_views",
            [](const VolumeObj& o, py::handle prefix) {
                std::string p = fspath(prefix, "Volume.write_views: prefix");
                return guarded({p + "_front.png"}, [&] {
                    return run_call(
                        [&] {
                            check_output_path(p + "_front.png");
                            std::vector<std::string> w = write_volume_views(p, *o.v);
                            if (!o.v->t.empty()) w.push_back(recon::write_transient_movie(p, *o.v));
                            return w;
                        },
                        py::none());
                });
            },
            py::arg("prefix"),
            "Writes the PNG views as `nlos recon --png prefix` does (<prefix>_front/_top/_side/_depth.png; a "
            "transient volume also _movie.gif). Returns the paths written.")
        .def(
            "wall_frame",
            [](const VolumeObj& o) {
                auto w = std::make_shared<VolumeObj>();
                *w->v = run_call([&] { return wall_frame(*o.v); }, py::none());
                return w;
            },
            "This volume on axes every plane shares: a perspective (rsd-perspective) volume's planes "
            "resampled (bilinear) at their true lateral positions x[nx/2] + (x[i] - x[nx/2]) * scale[iz] "
            "(info['perspective']['scale']) onto a grid of the x, y spacing covering every plane; any other "
            "volume is returned as a copy. What write_views, views() and `nlos analyze metrics` use.")
        .def(
            "_data_address", [](const VolumeObj& o) { return reinterpret_cast<std::uintptr_t>(o.v->data.data()); },
            "Address of the C++ volume's buffer (for tests of the no-copy views).")
        .def("__repr__", [](const VolumeObj& o) {
            const Volume& v = *o.v;
            std::string s = "<nlos.Volume " + std::to_string(v.nx()) + " x " + std::to_string(v.ny()) + " x " +
                            std::to_string(v.nz());
            if (!v.t.empty()) s += " x " + std::to_string(v.t.size()) + " frames";
            if (v.info.contains("method") && v.info["method"].is_string())
                s += ", method " + v.info["method"].get<std::string>();
            return s + ">";
        });
}

// nlos.Volume and nlos.read_volume.
void bind_volume(py::module_& m) {
    VolumeClass vol(m, "Volume", R"doc(
A reconstructed volume in the wall's frame (x, y along the wall, z away from it).

``data`` is a numpy view of the C++ volume's buffer (no copy): (nx, ny, nz) float32, or
(nt, nx, ny, nz) for a transient (rsd-transient) reconstruction with its ``t`` axis.
)doc");
    volume_properties(vol);
    volume_methods(vol);

    m.def(
        "read_volume",
        [](py::handle path) {
            std::string p = fspath(path, "read_volume: path");
            auto o = std::make_shared<VolumeObj>();
            *o->v = hdf5_call(p, [&] { return read_volume(p); });
            return o;
        },
        py::arg("path"), "Reads a volume written by `nlos recon -o` or Volume.write().");
}

}  // namespace

void bind_objects(py::module_& m) {
    bind_capture(m);
    bind_volume(m);
}

}  // namespace nlos::pyglue

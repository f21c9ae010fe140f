// nlos.Capture.from_arrays and nlos.load_arrays: captures the project did not write, from numpy
// arrays, through the library code `nlos convert` uses for named arrays (core/capture_arrays.h),
// and the named arrays of .npz / MATLAB level-5 files read by the project's own readers
// (core/named_arrays.h), so no scipy is needed.
#include <pybind11/numpy.h>

#include <cstring>

#include "core/capture_arrays.h"
#include "core/named_arrays.h"
#include "python/src/bindings.h"
#include "python/src/call.h"

namespace nlos::pyglue {

namespace {

// A numpy array (or anything numpy.asarray takes) of a real numeric dtype, copied into the
// library's array: float32 for H (`as_float32`), float64 otherwise. ValueError naming `where`.
ArrayArg to_array(py::handle obj, const std::string& where, bool as_float32) {
    py::module_ np = py::module_::import("numpy");
    py::array a;
    try {
        a = np.attr("asarray")(obj);
    } catch (py::error_already_set&) { throw InputError(where, "must be a numeric array"); }
    const char kind = a.dtype().kind();
    if (kind != 'b' && kind != 'i' && kind != 'u' && kind != 'f')
        throw InputError(where,
                         "must be an array of real numbers, got dtype " + std::string(py::str(a.dtype().attr("name"))));
    ArrayArg out;
    out.where = where;
    for (py::ssize_t k = 0; k < a.ndim(); ++k) out.array.shape.push_back(static_cast<std::size_t>(a.shape(k)));
    if (as_float32) {
        auto f = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
        if (!f) throw py::error_already_set();
        out.array.dtype = DType::Float32;
        out.array.bytes.resize(static_cast<std::size_t>(f.size()) * sizeof(float));
        if (f.size()) std::memcpy(out.array.bytes.data(), f.data(), out.array.bytes.size());
    } else {
        auto d = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
        if (!d) throw py::error_already_set();
        out.array.dtype = DType::Float64;
        out.array.bytes.resize(static_cast<std::size_t>(d.size()) * sizeof(double));
        if (d.size()) std::memcpy(out.array.bytes.data(), d.data(), out.array.bytes.size());
    }
    return out;
}

std::optional<ArrayArg> optional_array(py::handle obj, const std::string& where) {
    if (obj.is_none()) return std::nullopt;
    return to_array(obj, where, false);
}

std::size_t count_arg(long long v, const std::string& where, long long min = 0) {
    if (v < min) throw InputError(where, "must be >= " + std::to_string(min) + ", got " + std::to_string(v));
    return static_cast<std::size_t>(v);
}

// A NumericArray as a numpy array of its own dtype (a copy).
py::array to_numpy(const NumericArray& a) {
    std::vector<py::ssize_t> shape(a.shape.begin(), a.shape.end());
    py::array out(py::dtype(to_string(a.dtype)), shape);
    if (!a.bytes.empty()) std::memcpy(out.mutable_data(), a.bytes.data(), a.bytes.size());
    return out;
}

py::object from_arrays(py::handle H, double delta_t, double t_start, py::handle sensor_points, py::handle laser_points,
                       py::handle sensor_normals, py::handle laser_normals, py::handle sensor_position,
                       py::handle laser_position, bool t_accounts, py::handle scene_info, long long time_axis,
                       long long first_rows, py::handle grid, bool serpentine, py::handle shift_bins,
                       long long downsample_t, long long max_bins, long long skip_bins, bool bin_centred,
                       py::handle point_scale, py::handle point_columns, bool orient_grid) {
    CaptureArrays in;
    in.H = to_array(H, "H", true);
    in.sensor_points = to_array(sensor_points, "sensor_points", false);
    in.laser_points = optional_array(laser_points, "laser_points");
    in.sensor_normals = optional_array(sensor_normals, "sensor_normals");
    in.laser_normals = optional_array(laser_normals, "laser_normals");
    in.sensor_position = optional_array(sensor_position, "sensor_position");
    in.laser_position = optional_array(laser_position, "laser_position");
    in.delta_t = delta_t;
    in.t_start = t_start;
    in.t_accounts_first_and_last_bounces = t_accounts;
    if (!scene_info.is_none()) {
        if (!py::isinstance<py::dict>(scene_info)) throw InputError("scene_info", "must be a dict");
        in.scene_info = from_python(scene_info, "scene_info");
    }
    ArrayOptions opt;
    if (time_axis < -64 || time_axis > 64) throw InputError("time_axis", "is not an axis of H");
    opt.time_axis = static_cast<int>(time_axis);
    opt.first_rows = count_arg(first_rows, "first_rows");
    if (!grid.is_none()) {
        std::vector<long long> g;
        try {
            g = grid.cast<std::vector<long long>>();
        } catch (const py::cast_error&) {}
        if (g.size() != 2 || g[0] < 1 || g[1] < 1)
            throw InputError("grid", "must be two positive integers (nx, ny), got " + std::string(py::repr(grid)));
        opt.grid_nx = static_cast<std::size_t>(g[0]);
        opt.grid_ny = static_cast<std::size_t>(g[1]);
    }
    opt.serpentine = serpentine;
    if (!shift_bins.is_none()) {
        // Several arrays (their mean) as a list or tuple of arrays; anything else is one array.
        bool several =
            (py::isinstance<py::list>(shift_bins) || py::isinstance<py::tuple>(shift_bins)) && py::len(shift_bins) > 0;
        if (several)
            for (py::handle x : shift_bins) several = several && py::hasattr(x, "shape");
        if (several) {
            std::size_t i = 0;
            for (py::handle x : shift_bins)
                opt.shift_bins.push_back(to_array(x, "shift_bins[" + std::to_string(i++) + "]", false));
        } else {
            opt.shift_bins.push_back(to_array(shift_bins, "shift_bins", false));
        }
    }
    opt.downsample_t = count_arg(downsample_t, "downsample_t", 1);
    opt.max_bins = count_arg(max_bins, "max_bins");
    opt.skip_bins = count_arg(skip_bins, "skip_bins");
    opt.bin_centred = bin_centred;
    if (!point_scale.is_none()) {
        ArrayArg s = to_array(point_scale, "point_scale", false);
        opt.point_scale = s.array.to_double();
    }
    if (!point_columns.is_none()) {
        std::string cols;
        if (py::isinstance<py::str>(point_columns)) {
            cols = point_columns.cast<std::string>();
        } else {
            try {
                for (py::handle x : point_columns) cols += x.cast<std::string>() + ",";
            } catch (const py::cast_error&) {
                throw InputError("point_columns",
                                 "must be a string such as 'z,x,y' or a sequence such as ('z', 'x', 'y')");
            }
        }
        opt.point_columns = parse_point_columns(cols, "point_columns");
    }
    opt.orient_grid = orient_grid;
    auto o = std::make_shared<CaptureObj>();
    *o->c = run_call([&] { return capture_from_arrays(in, opt, "Capture.from_arrays"); }, py::none());
    return py::cast(o);
}

}  // namespace

void bind_arrays(py::module_& m) {
    auto cap = py::reinterpret_borrow<py::class_<CaptureObj, std::shared_ptr<CaptureObj>>>(m.attr("Capture"));
    // Capture() itself makes no capture: say where one comes from.
    cap.def(py::init([]() -> std::shared_ptr<CaptureObj> {
        throw py::type_error(
            "nlos.Capture() makes no capture: use nlos.Capture.from_arrays(H, delta_t=..., sensor_points=...), "
            "nlos.read_capture(path) or nlos.render(config)");
    }));
    cap.def_static(
        "from_arrays", &from_arrays, py::arg("H"), py::kw_only(), py::arg("delta_t"), py::arg("t_start") = 0.0,
        py::arg("sensor_points"), py::arg("laser_points") = py::none(), py::arg("sensor_normals") = py::none(),
        py::arg("laser_normals") = py::none(), py::arg("sensor_position") = py::none(),
        py::arg("laser_position") = py::none(), py::arg("t_accounts_first_and_last_bounces") = false,
        py::arg("scene_info") = py::none(), py::arg("time_axis") = 0, py::arg("first_rows") = 0,
        py::arg("grid") = py::none(), py::arg("serpentine") = false, py::arg("shift_bins") = py::none(),
        py::arg("downsample_t") = 1, py::arg("max_bins") = 0, py::arg("skip_bins") = 0, py::arg("bin_centred") = false,
        py::arg("point_scale") = py::none(), py::arg("point_columns") = py::none(), py::arg("orient_grid") = false,
        R"doc(A capture from arrays, checked as `nlos convert` checks named arrays (the same library code, so the same arrays give the same file).

H: the histograms, time on axis 0 as tal (or on ``time_axis``), any real numeric dtype (copied to
    float32); the other axes are the scan's points.
delta_t: bin width, metres of optical path (bin_width_ps * 1e-12 * 299792458).
t_start: path length at bin 0, metres: its start, or its centre with bin_centred.
sensor_points, laser_points: wall points, metres: one point (3,), a list (N, 3) in the order of
    H's points, or a grid (X, Y, 3). The format follows from the shapes: no laser points, or laser
    points equal to the sensor points: confocal; one laser point: single laser (T_Sx_Sy / T_Si);
    laser and sensor arrays of one length matching H: paired (histogram i = laser i, sensor i); H
    with laser axes then sensor axes: exhaustive (T_Lx_Ly_Sx_Sy / T_Li_Si).
sensor_normals, laser_normals: one normal or one per point; default the unit normal of the
    least-squares plane through all points, toward +z (the hidden side of a wall near z = 0).
sensor_position, laser_position: the devices (3,), metres; default the origin.
t_accounts_first_and_last_bounces: t includes the device-to-wall legs (tal's flag).
scene_info: a dict stored in the file (gets "from_arrays": the preprocessing applied).

The preprocessing real captures need, in this order (as `nlos convert`'s flags):
time_axis: the axis of H holding time (negative from the end). first_rows: keep the first N
histograms of a list. grid=(nx, ny): the list is an nx x ny grid scanned row by row; serpentine:
odd rows backwards. shift_bins: an array, or a list of arrays (their mean), of per-histogram shifts:
each histogram rolled left by round(shift) bins (half away from zero), zero-filled; a list in H's
order, or (nx, ny) in grid order. downsample_t: sum this many bins. max_bins: keep at most this
many. skip_bins: zero the first K. bin_centred: bin k is centred on t_start + k * delta_t.
point_scale, point_columns: point arrays given as indices: each column times point_scale (one
number or three), column c holding coordinate point_columns[c] ('z,x,y'). orient_grid: reorder a
grid so that its first axis runs along +x and its second along +y (reconstructions take the wall's
frame from the grid's first axis).

Raises ValueError naming the argument for every inconsistency (shapes, NaN / Inf, empty arrays,
points that are not 3-vectors, delta_t <= 0, options out of range).)doc");

    m.def(
        "load_arrays",
        [](py::handle path) {
            std::string p = fspath(path, "load_arrays: path");
            NamedArrays f = guarded({p}, [&] { return run_call([&] { return read_named_arrays(p); }, py::none()); });
            py::dict out;
            for (const NamedArray& a : f.arrays) out[py::str(a.name)] = to_numpy(a.array);
            return out;
        },
        py::arg("path"),
        R"doc(The named numeric arrays of an .npz (numpy.savez / savez_compressed) or a MATLAB level-5 .mat file, as a dict of numpy arrays in their own dtype and C order (MATLAB's dimensions kept, as scipy.io.loadmat gives them), read by the project's readers (no scipy needed).

MATLAB char, cell, struct and complex variables and non-.npy zip members are left out. A damaged
file raises ValueError naming the file and the member (every size and offset is checked),
FileNotFoundError a missing one.)doc");
}

}  // namespace nlos::pyglue

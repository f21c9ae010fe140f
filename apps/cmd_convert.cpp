// nlos convert in -o out.h5: any capture the project reads (tal, Zaragoza HDF5, LCT / f-k .mat) to
// tal's HDF5 schema, optionally binned in time; and captures the project did not write, from the
// named arrays of an .npz or a MATLAB level-5 .mat file (core/capture_arrays.h builds and checks
// them; this file only says which array is which).
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>

#include "apps/command.h"
#include "core/capture_arrays.h"
#include "core/capture_io.h"
#include "core/error.h"
#include "core/mat_v5.h"
#include "core/named_arrays.h"
#include "core/units.h"

namespace {

struct ConvertArgs {
    std::string input, output;
    nlos::MatReadOptions mat;
    // Named arrays: [FILE:]VAR of each argument, and the preprocessing.
    std::string H, sensor_points, laser_points, sensor_normals, laser_normals, sensor_position, laser_position;
    std::vector<std::string> shift_bins;
    std::string grid, point_columns, point_scale;
    double delta_t = 0, t_start = 0;
    bool t_accounts = false;
    nlos::ArrayOptions opt;
};

// The flags that only mean something for named arrays (refused for capture files).
const char* const kArrayFlags[] = {"--H",
                                   "--sensor-points",
                                   "--laser-points",
                                   "--sensor-normals",
                                   "--laser-normals",
                                   "--sensor-position",
                                   "--laser-position",
                                   "--time-axis",
                                   "--delta-t",
                                   "--t-start",
                                   "--bin-centred",
                                   "--t-accounts-first-and-last-bounces",
                                   "--first-rows",
                                   "--grid",
                                   "--serpentine",
                                   "--shift-bins",
                                   "--skip-bins",
                                   "--point-columns",
                                   "--point-scale",
                                   "--orient-grid"};

// A number as typed on the command line (the whole text), or nullopt.
std::optional<double> number(const std::string& s) {
    if (s.empty()) return std::nullopt;
    char* end = nullptr;
    double v = std::strtod(s.c_str(), &end);
    if (end != s.c_str() + s.size() || !std::isfinite(v)) return std::nullopt;
    return v;
}

std::vector<std::string> split(const std::string& s, char sep) {
    std::vector<std::string> out;
    std::string cur;
    for (char ch : s) {
        if (ch == sep) {
            out.push_back(cur);
            cur.clear();
        } else if (ch != ' ') {
            cur += ch;
        }
    }
    out.push_back(cur);
    return out;
}

// Where an argument's array is: FILE (an existing file: its only array), FILE:VAR (the part before
// the last colon an existing file), or VAR (in the input file).
struct Source {
    std::string file, var;
};
Source resolve(const std::string& spec, const std::string& input) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(spec, ec)) return {spec, ""};
    const std::size_t colon = spec.rfind(':');
    if (colon != std::string::npos && colon > 0 && std::filesystem::is_regular_file(spec.substr(0, colon), ec))
        return {spec.substr(0, colon), spec.substr(colon + 1)};
    return {input, spec};
}

// Reads each file once, with just the arrays asked of it.
class ArrayFiles {
public:
    void want(const Source& s) { names_[s.file].push_back(s.var); }
    void load() {
        for (auto& [file, names] : names_) {
            bool whole = false;  // a FILE argument wants its only array: decode them all
            for (auto& n : names) whole = whole || n.empty();
            files_.emplace(file, nlos::read_named_arrays(file, whole ? nullptr : &names));
        }
    }
    bool has(const std::string& file, const std::string& var) const {
        return files_.count(file) && files_.at(file).find(var);
    }
    // The array an argument names; InputError naming the file, the flag and what the file holds.
    nlos::ArrayArg get(const Source& s, const std::string& flag) const {
        const nlos::NamedArrays& f = files_.at(s.file);
        std::string var = s.var;
        if (var.empty()) {
            if (f.arrays.size() != 1)
                throw nlos::InputError(s.file, "holds " + std::to_string(f.arrays.size()) + " arrays (" + f.listing() +
                                                   "): name one as " + flag + " " + s.file + ":VAR");
            var = f.arrays[0].name;
        }
        const nlos::NumericArray* a = f.find(var);
        if (!a)
            throw nlos::InputError(s.file,
                                   "has no numeric array `" + var + "` (" + flag + "); it holds " + f.listing());
        return {flag + " (" + s.file + ": " + var + ")", *a};
    }

private:
    std::map<std::string, std::vector<std::string>> names_;
    std::map<std::string, nlos::NamedArrays> files_;
};

// The named-array conversion.
nlos::Capture convert_arrays(const ConvertArgs& a, const CLI::App& app) {
    nlos::ArrayOptions opt = a.opt;
    opt.cli_names = true;
    opt.downsample_t = a.mat.downsample_t;
    opt.max_bins = a.mat.max_bins;
    if (!a.grid.empty()) {
        const std::size_t x = a.grid.find_first_of("xX");
        auto nx = number(a.grid.substr(0, x)),
             ny = x == std::string::npos ? std::nullopt : number(a.grid.substr(x + 1));
        if (!nx || !ny || *nx < 1 || *ny < 1 || *nx != std::floor(*nx) || *ny != std::floor(*ny))
            throw nlos::InputError("--grid", "'" + a.grid + "' is not NXxNY (such as 64x64)");
        opt.grid_nx = static_cast<std::size_t>(*nx);
        opt.grid_ny = static_cast<std::size_t>(*ny);
    }
    if (!a.point_columns.empty()) opt.point_columns = nlos::parse_point_columns(a.point_columns, "--point-columns");
    if (!a.point_scale.empty()) {
        for (const std::string& s : split(a.point_scale, ',')) {
            // "16ps": the path light travels in 16 ps, metres (core/units.h's c)
            const bool ps = s.size() > 2 && s.compare(s.size() - 2, 2, "ps") == 0;
            auto v = number(ps ? s.substr(0, s.size() - 2) : s);
            if (!v)
                throw nlos::InputError("--point-scale", "'" + s + "' is not a number (metres, or picoseconds as 16ps)");
            opt.point_scale.push_back(ps ? nlos::ps_to_m(*v) : *v);
        }
    }

    // Which array is which: the flags, else the names nlos.Capture.from_arrays takes.
    ArrayFiles files;
    const std::string& in = a.input;
    struct Arg {
        const char* flag;
        const char* name;  // the default variable
        const std::string* spec;
        bool positional_numbers;  // "x,y,z" accepted
    };
    const Arg args[] = {{"--H", "H", &a.H, false},
                        {"--sensor-points", "sensor_points", &a.sensor_points, false},
                        {"--laser-points", "laser_points", &a.laser_points, false},
                        {"--sensor-normals", "sensor_normals", &a.sensor_normals, false},
                        {"--laser-normals", "laser_normals", &a.laser_normals, false},
                        {"--sensor-position", "sensor_position", &a.sensor_position, true},
                        {"--laser-position", "laser_position", &a.laser_position, true}};
    std::map<std::string, Source> sources;
    std::map<std::string, nlos::Vec3> typed_positions;
    for (const Arg& g : args) {
        if (g.positional_numbers && !g.spec->empty()) {
            std::vector<std::string> parts = split(*g.spec, ',');
            if (parts.size() == 3 && number(parts[0]) && number(parts[1]) && number(parts[2])) {
                typed_positions[g.flag] = nlos::Vec3(*number(parts[0]), *number(parts[1]), *number(parts[2]));
                continue;
            }
        }
        sources[g.flag] = g.spec->empty() ? Source{in, g.name} : resolve(*g.spec, in);
        files.want(sources[g.flag]);
    }
    std::vector<Source> shift_sources;
    for (const std::string& s : a.shift_bins) {
        shift_sources.push_back(resolve(s, in));
        files.want(shift_sources.back());
    }
    files.want({in, "delta_t"});
    files.want({in, "t_start"});
    files.load();

    nlos::CaptureArrays c;
    auto required = [&](const Arg& g) {
        const Source& s = sources.at(g.flag);
        if (g.spec->empty() && !files.has(s.file, s.var))
            throw nlos::InputError(in, std::string("no ") + g.flag + " given and no array named `" + g.name +
                                           "`: name the array as " + g.flag + " [FILE:]VAR");
        return files.get(s, g.flag);
    };
    auto optional = [&](const Arg& g) -> std::optional<nlos::ArrayArg> {
        if (typed_positions.count(g.flag)) {
            const nlos::Vec3 p = typed_positions.at(g.flag);
            return nlos::ArrayArg{g.flag, nlos::NumericArray::from_doubles({3}, {p.x, p.y, p.z})};
        }
        const Source& s = sources.at(g.flag);
        if (g.spec->empty() && !files.has(s.file, s.var)) return std::nullopt;
        return files.get(s, g.flag);
    };
    c.H = required(args[0]);
    c.sensor_points = required(args[1]);
    c.laser_points = optional(args[2]);
    c.sensor_normals = optional(args[3]);
    c.laser_normals = optional(args[4]);
    c.sensor_position = optional(args[5]);
    c.laser_position = optional(args[6]);
    for (std::size_t i = 0; i < shift_sources.size(); ++i)
        opt.shift_bins.push_back(files.get(shift_sources[i], "--shift-bins"));

    // The time axis: flags, else the file's delta_t / t_start scalars.
    auto scalar = [&](const char* var, const char* flag) {
        nlos::ArrayArg v = files.get({in, var}, flag);
        if (v.array.size() != 1) throw nlos::InputError(v.where, "must hold one number");
        return v.array.at(0);
    };
    const bool dt_flag = app.count("--delta-t") > 0, ps_flag = app.count("--bin-width-ps") > 0;
    if (dt_flag && ps_flag) throw nlos::InputError("--delta-t", "give the bin width once: --delta-t or --bin-width-ps");
    if (ps_flag) {
        if (!(a.mat.bin_width_ps > 0)) throw nlos::InputError("--bin-width-ps", "must be a positive number of ps");
        c.delta_t = nlos::ps_to_m(a.mat.bin_width_ps);
    } else if (dt_flag) {
        c.delta_t = a.delta_t;
    } else if (files.has(in, "delta_t")) {
        c.delta_t = scalar("delta_t", "--delta-t");
    } else {
        throw nlos::InputError("--delta-t", "the bin width is needed: --delta-t (metres of path) or --bin-width-ps");
    }
    c.t_start = app.count("--t-start") || !files.has(in, "t_start") ? a.t_start : scalar("t_start", "--t-start");
    c.t_accounts_first_and_last_bounces = a.t_accounts;
    return nlos::capture_from_arrays(c, opt, in);
}

// Whether the input holds named arrays rather than a capture: an .npz, or a MATLAB level-5 file
// given --H, holding `H`, or holding neither LCT's nor f-k's variables (an error listing them).
bool is_named_arrays(const ConvertArgs& a) {
    if (nlos::has_mat_magic(a.input)) {
        if (!a.H.empty()) return true;
        if (!nlos::is_mat_v5(a.input)) return false;  // 7.3: only LCT / f-k captures
        std::vector<std::string> none;
        const nlos::NamedArrays f = nlos::read_mat_arrays(a.input, &none);
        for (const std::string& c : f.contents) {
            const std::string name = c.substr(0, c.find(' '));
            if (name == "rect_data" || name == "meas") return false;
            if (name == "H") return true;
        }
        return false;  // read_capture names what the file holds and the flags to pass
    }
    std::error_code ec;
    if (!std::filesystem::is_regular_file(a.input, ec)) return false;  // read_capture names the missing file
    try {
        return nlos::detect_array_file(a.input) == nlos::ArrayFileKind::Npz;
    } catch (const nlos::InputError&) { return false; }
}

std::function<int()> setup(CLI::App& app) {
    auto a = std::make_shared<ConvertArgs>();
    app.add_option("input", a->input,
                   "Input: a capture (tal or Zaragoza HDF5, LCT rect_data / f-k meas .mat), or an .npz or MATLAB "
                   "level-5 .mat file of named arrays (then the flags below say which array is which)")
        ->required();
    app.add_option("-o,--output", a->output, "Output tal HDF5 file")->required();
    app.add_option("--bin-width-ps", a->mat.bin_width_ps,
                   "Bin width in ps: of .mat captures (default: 4 for LCT rect_data, 32 for f-k meas), or of named "
                   "arrays' H (converted to metres of path with c = 299792458 m/s; or --delta-t)");
    app.add_option("--half-width", a->mat.half_width,
                   "Half side of a .mat capture's scanned square, m (default: file's `width`, f-k: 1)");
    app.add_option("--downsample-t", a->mat.downsample_t,
                   "Sum this many consecutive bins into one (.mat captures and named arrays; after --shift-bins)")
        ->default_val(1)
        ->check(CLI::PositiveNumber);
    app.add_option("--max-bins", a->mat.max_bins,
                   "Keep at most this many bins, after --downsample-t (.mat captures and named arrays; 0: all)")
        ->default_val(0);

    auto* g =
        "Named arrays (.npz, .mat): [FILE:]VAR is a variable of the input, or of FILE; FILE alone is its only array";
    app.add_option("--H,--histograms", a->H,
                   "[FILE:]VAR: the histograms, time on --time-axis; the other axes are the scan's points (default: "
                   "the array `H`)")
        ->group(g);
    app.add_option("--sensor-points", a->sensor_points,
                   "[FILE:]VAR: the sensor's wall points, (N, 3) in the order of H's rows, (X, Y, 3) in grid order, or "
                   "one point (default: `sensor_points`)")
        ->group(g);
    app.add_option(
           "--laser-points", a->laser_points,
           "[FILE:]VAR: the laser's wall points; none or equal to the sensor points: confocal; one point: single "
           "laser; one per histogram: paired; H with laser axes then sensor axes: exhaustive (default: "
           "`laser_points` if present)")
        ->group(g);
    app.add_option("--sensor-normals", a->sensor_normals,
                   "[FILE:]VAR: the wall normals at the sensor points, one or one per point (default: `sensor_normals` "
                   "if present, else the normal of the least-squares plane through all points, toward +z)")
        ->group(g);
    app.add_option("--laser-normals", a->laser_normals,
                   "[FILE:]VAR: as --sensor-normals, at the laser points (confocal: the sensor normals)")
        ->group(g);
    app.add_option("--sensor-position", a->sensor_position,
                   "x,y,z or [FILE:]VAR: the sensor device, metres (default: `sensor_position` if present, else 0,0,0)")
        ->group(g);
    app.add_option("--laser-position", a->laser_position,
                   "x,y,z or [FILE:]VAR: the laser device, metres (default: `laser_position` if present, else 0,0,0)")
        ->group(g);
    app.add_option("--time-axis", a->opt.time_axis, "The axis of H that holds time (negative: from the end)")
        ->default_val(0)
        ->group(g);
    app.add_option("--delta-t", a->delta_t,
                   "Bin width of H in metres of optical path (or --bin-width-ps; default: the scalar `delta_t`)")
        ->group(g);
    app.add_option("--t-start", a->t_start,
                   "Path length at bin 0, metres: its start, or its centre with --bin-centred (default: the scalar "
                   "`t_start`, else 0)")
        ->group(g);
    app.add_flag("--bin-centred", a->opt.bin_centred,
                 "Bin k is centred on t-start + k * dt (stored as tal's t_start = t-start - dt/2); without it bin k "
                 "starts there")
        ->group(g);
    app.add_flag("--t-accounts-first-and-last-bounces", a->t_accounts,
                 "t includes the laser-to-wall and wall-to-sensor legs (tal's flag; default: it does not)")
        ->group(g);
    app.add_option("--first-rows", a->opt.first_rows, "Keep the first N histograms of a list (H with one point axis)")
        ->default_val(0)
        ->group(g);
    app.add_option("--grid", a->grid,
                   "NXxNY: the list of NX*NY histograms is a grid scanned row by row (row-major: histogram "
                   "ix*NY + iy)")
        ->group(g);
    app.add_flag("--serpentine", a->opt.serpentine,
                 "With --grid: odd rows were scanned backwards (histogram ix*NY + NY-1-iy)")
        ->group(g);
    app.add_option("--shift-bins", a->shift_bins,
                   "[FILE:]VAR: roll each histogram left by round(shift) bins (half away from zero), zero-filled, not "
                   "wrapped; one value, one per histogram (a list, in H's row order) or (NX, NY) in grid order; "
                   "repeated: their mean")
        ->allow_extra_args(false)
        ->group(g);
    app.add_option("--skip-bins", a->opt.skip_bins, "Zero the first K bins, after --max-bins (the wall's own light)")
        ->default_val(0)
        ->group(g);
    app.add_option("--point-columns", a->point_columns,
                   "Which coordinate each column of the point arrays holds, such as z,x,y (default: x,y,z)")
        ->group(g);
    app.add_option(
           "--point-scale", a->point_scale,
           "Multiply the point arrays' columns (in the file's order) by these, for points given as indices: one "
           "number or three, metres, or ps as 16ps (the path of 16 ps)")
        ->group(g);
    app.add_flag("--orient-grid", a->opt.orient_grid,
                 "Reorder a grid (H, points, normals, shifts together; transposed and/or reversed, never resampled) "
                 "so that its first axis runs along +x and its second along +y, as reconstructions take the wall's "
                 "frame from the grid's first axis")
        ->group(g);
    return std::function<int()>([a, &app]() {
        nlos::Capture c;
        if (is_named_arrays(*a)) {
            c = convert_arrays(*a, app);
        } else {
            std::error_code ec;
            if (!std::filesystem::is_regular_file(a->input, ec))
                throw nlos::InputError(a->input, "file does not exist or cannot be read");
            for (const char* flag : kArrayFlags)
                if (app.count(flag))
                    throw nlos::InputError(
                        flag, "applies to .npz and .mat files of named arrays; " + a->input + " is a capture file");
            c = nlos::read_capture(a->input, a->mat);
        }
        c.scene_info["converted_from"] = a->input;
        nlos::write_capture(a->output, c);
        return 0;
    });
}

}  // namespace

nlos::app::Command nlos::app::convert_command() {
    return {"convert",
            "Convert a capture (Zaragoza HDF5, LCT/f-k .mat, tal), or the named arrays of an .npz / .mat, to tal's "
            "HDF5",
            setup};
}

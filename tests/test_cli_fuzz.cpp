// Fuzz corpus: every input kind the tools read, mutated by a seeded mutator, must either load
// (exit 0) holding what its file holds, or be refused as bad input (InputError, exit 2) — never a
// crash, a hang, another exception (exit 1) or a quiet wrong answer.
//
// Seeds (written here, valid): tal HDF5 captures (time domain confocal, also chunked + gzip in the
// latest file format, and exhaustive, Fourier domain), a Zaragoza HDF5 capture, LCT and f-k MATLAB
// captures (compressed, and one uncompressed), an .npz of named arrays (a paired capture, deflated
// and stored members, ZIP64 fields), a reconstructed volume, a glTF scene and a GLB, a render
// config, a dataset config and a
// ground-truth JSON. Mutations: bit flips, byte spans overwritten, truncation at a random offset,
// spans deleted or inserted, 32/64-bit "interesting" integers written over headers; for HDF5 files
// datasets deleted, retyped, given huge / zero / swapped dimensions, never-written storage, NaN/Inf
// values, unknown keys; for JSON (configs, glTF, the GLB's JSON chunk) keys deleted, values retyped,
// huge / negative / non-finite numbers, arrays reversed, unknown keys; for the uncompressed MATLAB
// file its dimensions and class.
//
// Each mutant is loaded in a forked child (the loaders the commands use; a child of a process that
// never started TBB), so a crash is a signal and a hang a timeout, both failures. A loaded mutant is
// checked against an independent read of its file: raw HDF5 / matio reads of the arrays, the glTF
// JSON's material factors, the config's own values. A sample of mutants also goes through the
// `nlos convert` command: exit 0 or 2, and the output exists exactly when it succeeded, with no
// temporary left. Failing mutants are copied to <scratch>/failures for minimising; minimised ones
// that once failed live in tests/fuzz_regressions/ and are checked on every run (each must exit 2).
//
// Budget: NLOS_FUZZ_MUTANTS (default 2400) within 120 s; NLOS_FUZZ_SEED varies the sequence.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <hdf5.h>
#include <matio.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/metrics.h"
#include "cli_run.h"
#include "core/capture_arrays.h"
#include "core/capture_io.h"
#include "core/error.h"
#include "core/hdf5_file.h"
#include "core/units.h"
#include "core/volume.h"
#include "dataset/spec.h"
#include "mat_capture.h"
#include "npz_file.h"
#include "render/config.h"
#include "render/scene.h"
#include "test_captures.h"
#include "test_files.h"

using namespace nlos;
namespace fs = std::filesystem;
using Bytes = std::vector<char>;

namespace {

enum class Kind {
    TalTime,
    TalExhaustive,
    TalFourier,
    Zaragoza,
    LctMat,
    LctMatPlain,
    FkMat,
    Npz,
    Volume,
    Gltf,
    Glb,
    RenderJson,
    DatasetJson,
    TruthJson
};

struct Seed {
    std::string name;
    Kind kind;
    std::string path;
    Bytes bytes;
};

bool is_hdf5(Kind k) {
    return k == Kind::TalTime || k == Kind::TalExhaustive || k == Kind::TalFourier || k == Kind::Zaragoza ||
           k == Kind::Volume;
}
bool is_json(Kind k) {
    return k == Kind::Gltf || k == Kind::RenderJson || k == Kind::DatasetJson || k == Kind::TruthJson;
}
bool is_capture(Kind k) {
    return k == Kind::TalTime || k == Kind::TalExhaustive || k == Kind::TalFourier || k == Kind::Zaragoza ||
           k == Kind::LctMat || k == Kind::LctMatPlain || k == Kind::FkMat || k == Kind::Npz;
}

using test::slurp_bytes;
void spit(const std::string& path, const Bytes& b) { test::spit_bytes(path, b); }
void spit(const std::string& path, const std::string& s) { spit(path, Bytes(s.begin(), s.end())); }

// ---- Seeds -------------------------------------------------------------------------------------

Capture confocal(std::size_t nt, std::size_t n) {
    Capture c;
    c.h_format = HFormat::T_Sx_Sy;
    c.shape = {nt, n, n};
    c.H.resize(nt * n * n);
    for (std::size_t i = 0; i < c.H.size(); ++i) c.H[i] = static_cast<float>((i * 37) % 11) * 0.5f;
    c.sensor_grid = WallGrid::regular({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, 1.0, 1.0, n, n);
    c.laser_grid = c.sensor_grid;
    c.delta_t = ps_to_m(32);
    c.scene_info = {{"note", "fuzz seed"}};
    return c;
}

void write_mat(const std::string& path, const char* var, std::size_t n, std::size_t nt, bool compress, bool tofgrid) {
    test::write_mat_capture(path, var, n, nt, compress, tofgrid);
}

void write_zaragoza(const std::string& path, std::size_t nt, std::size_t n) {
    fs::remove(path);
    H5File f(path, H5File::Mode::Truncate);
    std::vector<float> data(nt * 3 * n * n);
    for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<float>((i * 13) % 7);
    f.write_float("data", data.data(), {1, nt, 3, n, n});  // (colours, t, bounces, sx, sy)
    std::vector<float> grid(3 * n * n), normals(3 * n * n);
    for (std::size_t k = 0; k < 3; ++k)
        for (std::size_t i = 0; i < n; ++i)
            for (std::size_t j = 0; j < n; ++j) {
                double u = -0.5 + static_cast<double>(i) / (n - 1), v = -0.5 + static_cast<double>(j) / (n - 1);
                grid[(k * n + j) * n + i] = static_cast<float>(k == 0 ? u : k == 1 ? v : 0.0);
                normals[(k * n + j) * n + i] = k == 2 ? 1.0f : 0.0f;
            }
    f.write_float("cameraGridPositions", grid.data(), {3, n, n});
    f.write_float("cameraGridNormals", normals.data(), {3, n, n});
    f.write_float("laserGridPositions", grid.data(), {3, n, n});
    f.write_float("laserGridNormals", normals.data(), {3, n, n});
    float dev[3] = {0, 0, 1};
    f.write_float("cameraPosition", dev, {3, 1});
    f.write_float("laserPosition", dev, {3, 1});
    f.write_double_scalar("deltaT", 0.001);
    f.write_double_scalar("t0", 0.5);
    float pos[3] = {0, 0, 0.5};
    f.write_float("hiddenVolumePosition", pos, {3});
    f.write_double_scalar("hiddenVolumeSize", 0.5);
}

// The named-array seed: a paired list capture under nlos.Capture.from_arrays's names (what
// `nlos convert` reads from an .npz given no flags), H deflated with ZIP64 fields as numpy's savez
// writes them.
void write_npz(const std::string& path) {
    std::vector<double> h(24 * 5), s, l;
    for (std::size_t i = 0; i < h.size(); ++i) h[i] = static_cast<double>((i * 11) % 9);
    for (int i = 0; i < 5; ++i) {
        s.insert(s.end(), {0.1 * i, 0.02 * i * i, 0.0});
        l.insert(l.end(), {0.1 * i + 0.3, 0.02 * i * i, 0.0});
    }
    test::spit_bytes(path, [&] {
        test::Bytes8 z = test::zip_archive({{"H.npy", test::npy_f8({24, 5}, h), true, true},
                                            {"sensor_points.npy", test::npy_f8({5, 3}, s)},
                                            {"laser_points.npy", test::npy_f8({5, 3}, l), true},
                                            {"delta_t.npy", test::npy_f8({}, {0.0096})}});
        return Bytes(z.begin(), z.end());
    }());
}

// An .npz capture as `nlos convert` builds it from the names nlos.Capture.from_arrays takes.
Capture read_npz_capture(const std::string& path) {
    NamedArrays f = read_named_arrays(path);
    auto get = [&](const char* name) {
        const NumericArray* a = f.find(name);
        if (!a) throw InputError(path, std::string("no array ") + name);
        return ArrayArg{name, *a};
    };
    CaptureArrays in;
    in.H = get("H");
    in.sensor_points = get("sensor_points");
    if (f.find("laser_points")) in.laser_points = get("laser_points");
    const ArrayArg dt = get("delta_t");
    if (dt.array.size() != 1) throw InputError(path, "delta_t: one number");
    in.delta_t = dt.array.at(0);
    return capture_from_arrays(in, {}, path);
}

std::string base64_decode(const std::string& s) {
    auto val = [](char c) -> int {
        if (c >= 'A' && c <= 'Z') return c - 'A';
        if (c >= 'a' && c <= 'z') return c - 'a' + 26;
        if (c >= '0' && c <= '9') return c - '0' + 52;
        return c == '+' ? 62 : c == '/' ? 63 : -1;
    };
    std::string out;
    std::uint32_t acc = 0;
    int bits = 0;
    for (char c : s) {
        int v = val(c);
        if (v < 0) continue;
        acc = ((acc << 6) | static_cast<std::uint32_t>(v)) & 0xffffffu;
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            out.push_back(static_cast<char>((acc >> bits) & 0xff));
        }
    }
    return out;
}

// A GLB (JSON chunk, BIN chunk) with `json`'s first buffer as its binary chunk.
Bytes make_glb(nlohmann::json j, const std::string& bin) {
    j["buffers"] = nlohmann::json::array({{{"byteLength", bin.size()}}});
    std::string js = j.dump();
    while (js.size() % 4) js.push_back(' ');
    std::string b = bin;
    while (b.size() % 4) b.push_back('\0');
    auto u32 = [](Bytes& o, std::uint32_t v) {
        for (int k = 0; k < 4; ++k) o.push_back(static_cast<char>((v >> (8 * k)) & 0xff));
    };
    Bytes o;
    u32(o, 0x46546C67);  // "glTF"
    u32(o, 2);
    u32(o, static_cast<std::uint32_t>(12 + 8 + js.size() + 8 + b.size()));
    u32(o, static_cast<std::uint32_t>(js.size()));
    u32(o, 0x4E4F534A);  // JSON
    o.insert(o.end(), js.begin(), js.end());
    u32(o, static_cast<std::uint32_t>(b.size()));
    u32(o, 0x004E4942);  // BIN
    o.insert(o.end(), b.begin(), b.end());
    return o;
}

// The JSON of a glTF or GLB file (empty object if it does not parse).
nlohmann::json gltf_document(const Bytes& b, bool glb) {
    std::string text;
    if (glb) {
        if (b.size() < 20) return nlohmann::json::object();
        std::uint32_t len = 0;
        std::memcpy(&len, b.data() + 12, 4);
        if (len > b.size() - 20) return nlohmann::json::object();
        text.assign(b.data() + 20, len);
    } else {
        text.assign(b.begin(), b.end());
    }
    auto j = nlohmann::json::parse(text, nullptr, false);
    return j.is_discarded() ? nlohmann::json::object() : j;
}

// `src` (a tal file) rewritten in the latest HDF5 format with H chunked, shuffled and gzip'd.
void write_chunked_gzip(const std::string& src, const std::string& dst) {
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    H5Pset_libver_bounds(fapl, H5F_LIBVER_LATEST, H5F_LIBVER_LATEST);
    hid_t in = H5Fopen(src.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    hid_t out = H5Fcreate(dst.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
    REQUIRE(in >= 0);
    REQUIRE(out >= 0);
    H5G_info_t info;
    H5Gget_info(in, &info);
    for (hsize_t i = 0; i < info.nlinks; ++i) {
        char name[256];
        H5Lget_name_by_idx(in, ".", H5_INDEX_NAME, H5_ITER_INC, i, name, sizeof name, H5P_DEFAULT);
        if (std::string(name) != "H") {
            REQUIRE(H5Ocopy(in, name, out, name, H5P_DEFAULT, H5P_DEFAULT) >= 0);
            continue;
        }
        hid_t d = H5Dopen2(in, name, H5P_DEFAULT), sp = H5Dget_space(d);
        std::vector<float> h(H5Sget_simple_extent_npoints(sp));
        REQUIRE(H5Dread(d, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, h.data()) >= 0);
        hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
        hsize_t chunk[3] = {4, 2, 4};
        H5Pset_chunk(dcpl, 3, chunk);
        H5Pset_shuffle(dcpl);
        H5Pset_deflate(dcpl, 6);
        hid_t nd = H5Dcreate2(out, name, H5T_IEEE_F32LE, sp, H5P_DEFAULT, dcpl, H5P_DEFAULT);
        REQUIRE(H5Dwrite(nd, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, h.data()) >= 0);
        H5Dclose(nd);
        H5Pclose(dcpl);
        H5Sclose(sp);
        H5Dclose(d);
    }
    H5Fclose(out);
    H5Fclose(in);
    H5Pclose(fapl);
}

std::vector<Seed> make_seeds(const std::string& dir) {
    std::vector<Seed> s;
    auto add = [&](const std::string& name, Kind k) {
        std::string p = dir + "/" + name;
        s.push_back({name, k, p, slurp_bytes(p)});
        REQUIRE(!s.back().bytes.empty());
    };
    write_capture(dir + "/tal_time.h5", confocal(16, 4));
    add("tal_time.h5", Kind::TalTime);
    // The same capture stored as h5py and tal write big or compressed files: H chunked with shuffle
    // and gzip, in the latest file format (a fixed-array chunk index). A loader that refuses such
    // a file fails the seed check below.
    write_chunked_gzip(dir + "/tal_time.h5", dir + "/tal_chunked.h5");
    add("tal_chunked.h5", Kind::TalTime);
    {
        Capture c = confocal(8, 3);
        c.h_format = HFormat::T_Lx_Ly_Sx_Sy;
        c.laser_grid = WallGrid::regular({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, 0.5, 0.5, 2, 2);
        c.shape = {8, 2, 2, 3, 3};
        c.H.resize(8 * 4 * 9);
        for (std::size_t i = 0; i < c.H.size(); ++i) c.H[i] = static_cast<float>(i % 5);
        write_capture(dir + "/tal_exhaustive.h5", c);
        add("tal_exhaustive.h5", Kind::TalExhaustive);
    }
    {
        Capture c = confocal(6, 4);
        c.h_format = HFormat::F_Sx_Sy;
        c.Hf.resize(c.H.size());
        for (std::size_t i = 0; i < c.Hf.size(); ++i) c.Hf[i] = {c.H[i], -0.5f * c.H[i]};
        c.H.clear();
        c.frequencies = {1, 2, 3, 4, 5, 6};
        write_capture(dir + "/tal_fourier.h5", c);
        add("tal_fourier.h5", Kind::TalFourier);
    }
    write_zaragoza(dir + "/zaragoza.hdf5", 12, 4);
    add("zaragoza.hdf5", Kind::Zaragoza);
    write_mat(dir + "/lct.mat", "rect_data", 4, 32, true, false);
    add("lct.mat", Kind::LctMat);
    write_mat(dir + "/lct_plain.mat", "rect_data", 4, 16, false, false);
    add("lct_plain.mat", Kind::LctMatPlain);
    write_mat(dir + "/fk.mat", "meas", 4, 32, true, true);
    add("fk.mat", Kind::FkMat);
    write_npz(dir + "/arrays.npz");
    add("arrays.npz", Kind::Npz);
    {
        Volume v;
        v.x = linspace(-0.5, 0.5, 4);
        v.y = linspace(-0.5, 0.5, 3);
        v.z = linspace(0.2, 1.0, 5);
        v.allocate();
        for (std::size_t i = 0; i < v.data.size(); ++i) v.data[i] = static_cast<float>(i % 7);
        v.info = {{"method", "fuzz"}};
        write_volume(dir + "/volume.h5", v);
        add("volume.h5", Kind::Volume);
    }
    fs::copy_file(std::string(NLOS_SOURCE_DIR) + "/scenes/stock/three_patches.gltf", dir + "/scene.gltf",
                  fs::copy_options::overwrite_existing);
    add("scene.gltf", Kind::Gltf);
    {
        Bytes g = slurp_bytes(std::string(NLOS_SOURCE_DIR) + "/scenes/stock/patch.gltf");
        nlohmann::json j = nlohmann::json::parse(std::string(g.begin(), g.end()));
        std::string uri = j["buffers"][0]["uri"].get<std::string>();
        spit(dir + "/scene.glb", make_glb(j, base64_decode(uri.substr(uri.find(',') + 1))));
        add("scene.glb", Kind::Glb);
    }
    spit(dir + "/render.json", nlohmann::json::parse(R"({
        "scene": "scene.gltf", "relay_wall": {"size": [1, 1], "albedo": 0.8},
        "scan": {"type": "confocal", "sensor_grid": [8, 8]},
        "time": {"bins": 64, "bin_width_ps": 64, "start_ps": 0},
        "render": {"samples_per_point": 16, "max_bounces": 3, "seed": 2},
        "sensor": {"jitter_fwhm_ps": 30, "photons_per_point": 100, "ambient_per_bin": 0.1},
        "output": "out.h5"})")
                                   .dump(1));
    add("render.json", Kind::RenderJson);
    spit(dir + "/dataset.json", test::tiny_dataset_config("fuzz", 3).dump(1));
    add("dataset.json", Kind::DatasetJson);
    {
        nlohmann::json depth = nlohmann::json::array(), albedo = nlohmann::json::array();
        for (int i = 0; i < 6; ++i) {
            nlohmann::json dr = nlohmann::json::array(), ar = nlohmann::json::array();
            for (int j = 0; j < 5; ++j) {
                bool hit = i > 1 && i < 4 && j > 0 && j < 4;
                dr.push_back(hit ? 0.8 : -1.0);
                ar.push_back(hit ? 0.7 : -1.0);
            }
            depth.push_back(dr);
            albedo.push_back(ar);
        }
        spit(dir + "/truth.json",
             nlohmann::json{{"ground_truth", {{"depth", depth}, {"albedo", albedo}, {"extent", {1.0, 1.0}}}}}.dump(1));
        add("truth.json", Kind::TruthJson);
    }
    return s;
}

// ---- Mutators ----------------------------------------------------------------------------------

struct Rng {
    std::mt19937_64 g;
    explicit Rng(std::uint64_t seed) : g(seed) {}
    std::size_t below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(g() % n); }
    bool coin(double p = 0.5) { return std::uniform_real_distribution<double>(0, 1)(g) < p; }
};

const std::int64_t kInteresting[] = {0,
                                     1,
                                     -1,
                                     2,
                                     7,
                                     255,
                                     256,
                                     65535,
                                     65536,
                                     0x7fffffff,
                                     -0x80000000LL,
                                     0xffffffffLL,
                                     1LL << 40,
                                     1LL << 62,
                                     -(1LL << 62),
                                     0x7fffffffffffffffLL};

std::string mutate_bytes(Bytes& b, Rng& r) {
    if (b.empty()) return "empty";
    switch (r.below(7)) {
        case 0: {
            std::size_t k = 1 + r.below(8);
            for (std::size_t i = 0; i < k; ++i) b[r.below(b.size())] ^= static_cast<char>(1u << r.below(8));
            return std::to_string(k) + " bit flips";
        }
        case 1: {
            std::size_t at = r.below(b.size()), len = std::min<std::size_t>(1 + r.below(16), b.size() - at);
            int mode = static_cast<int>(r.below(3));
            for (std::size_t i = 0; i < len; ++i)
                b[at + i] = static_cast<char>(mode == 0 ? 0 : mode == 1 ? 0xff : static_cast<int>(r.below(256)));
            return "span of " + std::to_string(len) + " overwritten at " + std::to_string(at);
        }
        case 2: {
            std::size_t at = r.below(b.size());
            b.resize(at);
            return "truncated at " + std::to_string(at);
        }
        case 3: {
            std::size_t at = r.below(b.size()), len = std::min<std::size_t>(1 + r.below(64), b.size() - at);
            b.erase(b.begin() + static_cast<long>(at), b.begin() + static_cast<long>(at + len));
            return "deleted " + std::to_string(len) + " at " + std::to_string(at);
        }
        case 4: {
            std::size_t at = r.below(b.size() + 1), len = 1 + r.below(32);
            Bytes ins(len);
            for (auto& c : ins) c = static_cast<char>(r.below(256));
            b.insert(b.begin() + static_cast<long>(at), ins.begin(), ins.end());
            return "inserted " + std::to_string(len) + " at " + std::to_string(at);
        }
        default: {
            std::int64_t v = kInteresting[r.below(std::size(kInteresting))];
            std::size_t w = r.coin() ? 4 : 8;
            if (b.size() < w) return "too short";
            std::size_t at = r.below(b.size() - w + 1);
            std::memcpy(b.data() + at, &v, w);
            return "int " + std::to_string(v) + " (" + std::to_string(w) + " bytes) at " + std::to_string(at);
        }
    }
}

// A random value's JSON pointer in j (the root excluded unless it is all there is).
std::vector<nlohmann::json::json_pointer> pointers(const nlohmann::json& j) {
    std::vector<nlohmann::json::json_pointer> out;
    std::function<void(const nlohmann::json&, const nlohmann::json::json_pointer&)> walk =
        [&](const nlohmann::json& v, const nlohmann::json::json_pointer& p) {
            if (!p.empty()) out.push_back(p);
            if (v.is_object())
                for (auto it = v.begin(); it != v.end(); ++it) walk(*it, p / it.key());
            else if (v.is_array())
                for (std::size_t i = 0; i < v.size(); ++i) walk(v[i], p / i);
        };
    walk(j, nlohmann::json::json_pointer());
    return out;
}

// Skips the (long) data URIs of a glTF: their bytes are mutated by mutate_bytes instead.
std::string mutate_json(std::string& text, Rng& r) {
    auto j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_discarded()) return "unparsable";
    auto ps = pointers(j);
    if (ps.empty()) return "no values";
    auto p = ps[r.below(ps.size())];
    std::string what = p.to_string();
    static const char* kNonFinite[] = {"NaN", "Infinity", "-Infinity", "1e999", "-1e999"};
    std::string marker;
    switch (r.below(8)) {
        case 0: {
            auto parent = p.parent_pointer();
            auto& holder = j[parent];
            if (holder.is_object())
                holder.erase(p.back());
            else if (holder.is_array())
                holder.erase(static_cast<std::size_t>(std::stoul(p.back())));
            what += " deleted";
            break;
        }
        case 1: {
            static const nlohmann::json kTypes[] = {
                "x",     7,    -3.5, nlohmann::json::array({1, 2}), nlohmann::json::object(),
                nullptr, true, "",   nlohmann::json::array()};
            j[p] = kTypes[r.below(std::size(kTypes))];
            what += " retyped to " + j[p].dump();
            break;
        }
        case 2: {
            static const double kNum[] = {1e308, -1e308, 9.3e18, -1, 0, 1e-320, 4294967296.0, -2147483649.0, 0.5};
            j[p] = kNum[r.below(std::size(kNum))];
            what += " = " + j[p].dump();
            break;
        }
        case 3: {
            static const long long kInt[] = {0, -1, 1LL << 31, 1LL << 40, -(1LL << 40), 9223372036854775807LL};
            j[p] = kInt[r.below(std::size(kInt))];
            what += " = " + j[p].dump();
            break;
        }
        case 4:
            marker = kNonFinite[r.below(std::size(kNonFinite))];
            j[p] = "__FUZZ_TOKEN__";
            what += " = " + marker;
            break;
        case 5:
            if (j[p].is_array())
                std::reverse(j[p].begin(), j[p].end());
            else
                j[p] = nlohmann::json::array({j[p], j[p]});
            what += " reversed / doubled";
            break;
        case 6: {
            auto parent = p.parent_pointer();
            auto& holder = parent.empty() ? j : j[parent];
            if (holder.is_object())
                holder["fuzz_unknown_key"] = 1;
            else
                holder.push_back(holder.empty() ? nlohmann::json(1) : holder[0]);
            what += " sibling added";
            break;
        }
        default:
            if (j[p].is_string())
                j[p] = j[p].get<std::string>() + std::string(r.below(3) * 4000, 'a') + "/../\x01";
            else
                j[p] = j[p].is_number() ? nlohmann::json(-j[p].get<double>()) : nlohmann::json(0);
            what += " string/sign changed";
    }
    text = j.dump(r.coin() ? -1 : 1);
    if (!marker.empty()) {
        auto at = text.find("\"__FUZZ_TOKEN__\"");
        if (at != std::string::npos) text.replace(at, 16, marker);
    }
    return what;
}

// HDF5 structural mutations, made through the HDF5 API on a copy of the seed file.
std::string mutate_hdf5(const std::string& path, Rng& r) {
    hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    if (f < 0) return "cannot open";
    std::vector<std::string> names;
    H5G_info_t gi;
    H5Gget_info(f, &gi);
    for (hsize_t i = 0; i < gi.nlinks; ++i) {
        char buf[256] = {0};
        H5Lget_name_by_idx(f, ".", H5_INDEX_NAME, H5_ITER_INC, i, buf, sizeof buf, H5P_DEFAULT);
        names.push_back(buf);
    }
    std::string name = names.empty() ? "H" : names[r.below(names.size())];
    std::string what = name;
    // The dataset's values as doubles and its dimensions (numeric datasets only).
    std::vector<hsize_t> dims;
    std::vector<double> vals;
    bool numeric = false;
    if (H5Lexists(f, name.c_str(), H5P_DEFAULT) > 0) {
        hid_t d = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
        if (d >= 0) {
            hid_t s = H5Dget_space(d), t = H5Dget_type(d);
            int rank = H5Sget_simple_extent_ndims(s);
            dims.resize(rank > 0 ? rank : 0);
            if (rank > 0) H5Sget_simple_extent_dims(s, dims.data(), nullptr);
            H5T_class_t c = H5Tget_class(t);
            numeric = c == H5T_FLOAT || c == H5T_INTEGER;
            if (numeric) {
                vals.resize(static_cast<std::size_t>(H5Sget_simple_extent_npoints(s)));
                if (!vals.empty()) H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, vals.data());
            }
            H5Tclose(t);
            H5Sclose(s);
            H5Dclose(d);
        }
    }
    auto recreate = [&](hid_t type, const std::vector<hsize_t>& d, const void* data, bool chunked_unwritten) {
        H5Ldelete(f, name.c_str(), H5P_DEFAULT);
        hid_t s = d.empty() ? H5Screate(H5S_SCALAR) : H5Screate_simple(static_cast<int>(d.size()), d.data(), nullptr);
        hid_t pl = H5Pcreate(H5P_DATASET_CREATE);
        if (chunked_unwritten && !d.empty()) {
            std::vector<hsize_t> ch(d.size());
            for (std::size_t k = 0; k < d.size(); ++k) ch[k] = std::max<hsize_t>(1, std::min<hsize_t>(d[k], 64));
            H5Pset_chunk(pl, static_cast<int>(ch.size()), ch.data());
        }
        hid_t ds = H5Dcreate2(f, name.c_str(), type, s, H5P_DEFAULT, pl, H5P_DEFAULT);
        if (ds >= 0 && data)
            H5Dwrite(ds, type == H5T_NATIVE_DOUBLE ? H5T_NATIVE_DOUBLE : type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
        if (ds >= 0) H5Dclose(ds);
        H5Pclose(pl);
        H5Sclose(s);
    };
    switch (r.below(8)) {
        case 0:
            H5Ldelete(f, name.c_str(), H5P_DEFAULT);
            what += " deleted";
            break;
        case 1: {
            hid_t st = H5Tcopy(H5T_C_S1);
            H5Tset_size(st, 4);
            recreate(st, {}, "abc", false);
            H5Tclose(st);
            what += " retyped to a string";
            break;
        }
        case 2: {
            double v[2] = {3, 4};
            recreate(H5T_NATIVE_DOUBLE, r.coin() ? std::vector<hsize_t>{} : std::vector<hsize_t>{2}, v, false);
            what += " retyped to a scalar / pair";
            break;
        }
        case 3: {
            auto d = dims.empty() ? std::vector<hsize_t>{1} : dims;
            std::size_t k = r.below(d.size());
            static const hsize_t kBig[] = {1000, 1 << 20, 1ULL << 31, 1ULL << 40};
            d[k] = std::max<hsize_t>(1, d[k]) * kBig[r.below(std::size(kBig))];
            recreate(H5T_NATIVE_FLOAT, d, nullptr, true);
            what += " huge dims, never written";
            break;
        }
        case 4: {
            auto d = dims.empty() ? std::vector<hsize_t>{1} : dims;
            d[r.below(d.size())] = 0;
            recreate(H5T_NATIVE_FLOAT, d, nullptr, false);
            what += " a zero dimension";
            break;
        }
        case 5:
            if (numeric && !vals.empty()) {
                static const double kBad[] = {NAN, INFINITY, -INFINITY, 1e300, -1e300};
                std::size_t n = 1 + r.below(3);
                for (std::size_t i = 0; i < n; ++i) vals[r.below(vals.size())] = kBad[r.below(std::size(kBad))];
                hid_t d = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
                H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, vals.data());
                H5Dclose(d);
                what += " NaN/Inf/huge values";
            } else {
                what += " (not numeric: unchanged)";
            }
            break;
        case 6:
            if (numeric && dims.size() >= 2) {
                auto d = dims;
                if (r.coin())
                    std::reverse(d.begin(), d.end());
                else
                    std::swap(d[0], d[d.size() - 1 - r.below(d.size() - 1)]);
                recreate(H5T_NATIVE_DOUBLE, d, vals.data(), false);
                what += " axes swapped";
            } else if (numeric) {
                recreate(H5T_NATIVE_DOUBLE, {1, vals.size()}, vals.data(), false);
                what += " rank raised";
            }
            break;
        default: {
            double one = 1;
            std::string keep = name;
            name = "fuzz_unknown_key";
            recreate(H5T_NATIVE_DOUBLE, {}, &one, false);
            name = keep;
            what = "unknown key added";
        }
    }
    H5Fclose(f);
    return what;
}

// The uncompressed MATLAB seed: its first array's dimensions (bytes 160..171) or class (byte 144).
std::string mutate_mat_header(Bytes& b, Rng& r) {
    if (b.size() < 176) return "too short";
    if (r.coin(0.7)) {
        std::int32_t v = static_cast<std::int32_t>(kInteresting[r.below(std::size(kInteresting))]);
        std::size_t at = 160 + 4 * r.below(3);
        std::memcpy(b.data() + at, &v, 4);
        return "dimension at " + std::to_string(at) + " = " + std::to_string(v);
    }
    b[144] = static_cast<char>(r.below(20));
    return "array class = " + std::to_string(static_cast<int>(b[144]));
}

// ---- Loading a mutant --------------------------------------------------------------------------

enum Outcome { kLoaded = 0, kFailed = 1, kInputError = 2, kMismatch = 3 };

// Raw reads with the HDF5 C API, for the "holds what its file holds" checks.
std::vector<double> raw_h5(const std::string& path, const std::string& name, bool complex_pairs) {
    std::vector<double> out;
    hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0) return out;
    // libhdf5 refuses a link heap with a damaged free list on the first lookup and reads it on the
    // next (as the loader's second lookup does): try twice.
    hid_t d = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
    if (d < 0) d = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
    if (d >= 0) {
        hid_t s = H5Dget_space(d);
        std::size_t n = static_cast<std::size_t>(H5Sget_simple_extent_npoints(s));
        if (complex_pairs) {
            hid_t ct = H5Tcreate(H5T_COMPOUND, 16);
            H5Tinsert(ct, "r", 0, H5T_NATIVE_DOUBLE);
            H5Tinsert(ct, "i", 8, H5T_NATIVE_DOUBLE);
            out.resize(2 * n);
            if (H5Dread(d, ct, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0) out.clear();
            H5Tclose(ct);
        } else {
            out.resize(n);
            if (H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0) out.clear();
        }
        H5Sclose(s);
        H5Dclose(d);
    }
    H5Fclose(f);
    return out;
}

bool same_float(double raw, float loaded) {
    return static_cast<float>(raw) == loaded || (std::isnan(raw) && std::isnan(loaded));
}

// The f-k seed's capture as read from the same file written without tofgrid (set before forking).
Capture g_fk_without_tofgrid;

// What a child checks after a successful load; false = the loaded data differ from the file's.
bool holds_file(const Seed& seed, const std::string& path, const Capture* seed_capture) {
    switch (seed.kind) {
        case Kind::TalTime:
        case Kind::TalExhaustive:
        case Kind::TalFourier: {
            Capture c = read_capture(path);
            bool fourier = seed.kind == Kind::TalFourier;
            auto raw = raw_h5(path, "H", fourier);
            if (raw.empty() && seed_capture) {
                // The reference read failed where ours did not (a damaged link heap that our order of
                // opening survives): the damage is then outside H and delta_t, which must be as in the seed file.
                return c.H == seed_capture->H && c.Hf == seed_capture->Hf && c.shape == seed_capture->shape &&
                       c.delta_t == seed_capture->delta_t;
            }
            if (fourier) {
                if (raw.size() != 2 * c.Hf.size()) return false;
                for (std::size_t i = 0; i < c.Hf.size(); ++i)
                    if (!same_float(raw[2 * i], c.Hf[i].real()) || !same_float(raw[2 * i + 1], c.Hf[i].imag()))
                        return false;
            } else {
                if (raw.size() != c.H.size()) return false;
                for (std::size_t i = 0; i < c.H.size(); ++i)
                    if (!same_float(raw[i], c.H[i])) return false;
            }
            auto dt = raw_h5(path, "delta_t", false);
            return dt.size() == 1 && dt[0] == c.delta_t;
        }
        case Kind::Zaragoza: {
            Capture c = read_capture(path);
            auto raw = raw_h5(path, "data", false);
            double a = 0, b = 0, scale = 0;
            for (double v : raw) a += v, scale += std::abs(v);
            for (float v : c.H) b += v;
            return std::abs(a - b) <= 1e-6 * scale + 1e-30;
        }
        case Kind::LctMat:
        case Kind::FkMat:
        case Kind::LctMatPlain: {
            Capture c = read_capture(path);
            if (seed.kind == Kind::FkMat) {
                // A truncation at an element boundary leaves a valid file without tofgrid (MAT v5 does
                // not count its variables): then it must hold what the seed file written without one holds.
                mat_t* m = Mat_Open(path.c_str(), MAT_ACC_RDONLY);
                matvar_t* tg = m ? Mat_VarReadInfo(m, "tofgrid") : nullptr;
                bool has_tof = tg != nullptr;
                if (tg) Mat_VarFree(tg);
                if (m) Mat_Close(m);
                if (!has_tof) return c.H == g_fk_without_tofgrid.H && c.shape == g_fk_without_tofgrid.shape;
            }
            if (seed.kind != Kind::LctMatPlain)
                return seed_capture && c.H == seed_capture->H && c.shape == seed_capture->shape;
            // Uncompressed: any value may have changed; compare with matio's own read, in the loader's
            // documented axis convention (MATLAB (i, j) is wall point (i, N1-1-j)).
            mat_t* m = Mat_Open(path.c_str(), MAT_ACC_RDONLY);
            if (!m) return false;
            matvar_t* v = Mat_VarRead(m, "rect_data");
            // The array class decides the type matio converts the stored data to (as MATLAB does):
            // the reference values are matio's, in that type, widened to double.
            bool ok = v && v->rank == 3 && !v->isComplex;
            std::vector<double> ref;
            if (ok) {
                std::size_t n = v->dims[0] * v->dims[1] * v->dims[2];
                auto widen = [&](auto* q) { ref.assign(q, q + n); };
                switch (v->data_type) {
                    case MAT_T_DOUBLE: widen(static_cast<const double*>(v->data)); break;
                    case MAT_T_SINGLE: widen(static_cast<const float*>(v->data)); break;
                    case MAT_T_INT8: widen(static_cast<const std::int8_t*>(v->data)); break;
                    case MAT_T_UINT8: widen(static_cast<const std::uint8_t*>(v->data)); break;
                    case MAT_T_INT16: widen(static_cast<const std::int16_t*>(v->data)); break;
                    case MAT_T_UINT16: widen(static_cast<const std::uint16_t*>(v->data)); break;
                    case MAT_T_INT32: widen(static_cast<const std::int32_t*>(v->data)); break;
                    case MAT_T_UINT32: widen(static_cast<const std::uint32_t*>(v->data)); break;
                    case MAT_T_INT64: widen(static_cast<const std::int64_t*>(v->data)); break;
                    case MAT_T_UINT64: widen(static_cast<const std::uint64_t*>(v->data)); break;
                    default: ok = false;
                }
            }
            if (ok) {
                std::size_t n0 = v->dims[0], n1 = v->dims[1], nt = v->dims[2];
                const double* p = ref.data();
                ok = c.shape == std::vector<std::size_t>{nt, n0, n1};
                for (std::size_t t = 0; ok && t < nt; ++t)
                    for (std::size_t i = 0; ok && i < n0; ++i)
                        for (std::size_t j = 0; ok && j < n1; ++j)
                            ok = same_float(p[i + n0 * (j + n1 * t)], c.H[(t * n0 + i) * n1 + (n1 - 1 - j)]);
            }
            if (v) Mat_VarFree(v);
            Mat_Close(m);
            return ok;
        }
        case Kind::Npz: {
            // Every member's data carry a CRC-32, so a mutant that loads holds the seed's arrays
            // (a mutation outside the data: times, versions, attributes, a comment).
            Capture c = read_npz_capture(path);
            return seed_capture && c.H == seed_capture->H && c.shape == seed_capture->shape &&
                   c.sensor_grid.xyz == seed_capture->sensor_grid.xyz &&
                   c.laser_grid.xyz == seed_capture->laser_grid.xyz && c.delta_t == seed_capture->delta_t;
        }
        case Kind::Volume: {
            Volume v = read_volume(path);
            auto raw = raw_h5(path, "volume", false);
            if (raw.size() != v.data.size()) return false;
            for (std::size_t i = 0; i < raw.size(); ++i)
                if (!same_float(raw[i], v.data[i])) return false;
            return true;
        }
        case Kind::Gltf:
        case Kind::Glb: {
            render::WallSpec wall;
            render::Scene s = render::Scene::load_gltf(path, wall, false);
            nlohmann::json j = gltf_document(slurp_bytes(path), seed.kind == Kind::Glb);
            if (!j.contains("materials") || !j["materials"].is_array()) return true;  // nothing to compare
            const auto& mats = j["materials"];
            if (s.materials().size() != mats.size() + 2) return false;  // glTF's, the default, the wall's
            for (std::size_t i = 0; i < mats.size(); ++i) {
                const auto& m = mats[i];
                auto pbr = m.value("pbrMetallicRoughness", nlohmann::json::object());
                auto f = pbr.value("baseColorFactor", nlohmann::json::array({1.0, 1.0, 1.0, 1.0}));
                double albedo = (f[0].get<double>() + f[1].get<double>() + f[2].get<double>()) / 3.0;
                double rough = pbr.value("roughnessFactor", 1.0), metal = pbr.value("metallicFactor", 1.0);
                const auto& got = s.materials()[i];
                if (std::abs(got.albedo - albedo) > 1e-12 || std::abs(got.metallic - metal) > 1e-12 ||
                    std::abs(got.alpha - std::max(rough * rough, 1e-3)) > 1e-12)
                    return false;
            }
            return true;
        }
        case Kind::RenderJson: {
            render::RenderConfig cfg = render::load_render_config(path);
            auto j = nlohmann::json::parse(std::string(slurp_bytes(path).data(), slurp_bytes(path).size()));
            if (j.contains("time") && j["time"].contains("bins") && cfg.bins != j["time"]["bins"].get<std::size_t>())
                return false;
            if (j.contains("render") && j["render"].contains("samples_per_point") &&
                cfg.samples_per_point != j["render"]["samples_per_point"].get<std::size_t>())
                return false;
            if (j.contains("scan") && j["scan"].contains("sensor_grid") &&
                (cfg.sensor_nx != j["scan"]["sensor_grid"][0].get<std::size_t>() ||
                 cfg.sensor_ny != j["scan"]["sensor_grid"][1].get<std::size_t>()))
                return false;
            return true;
        }
        case Kind::DatasetJson: {
            dataset::DatasetSpec spec = dataset::load_dataset_spec(path);
            auto j = nlohmann::json::parse(std::string(slurp_bytes(path).data(), slurp_bytes(path).size()));
            return spec.items == j["items"].get<std::size_t>() && spec.families.size() == j["families"].size();
        }
        case Kind::TruthJson: {
            auto b = slurp_bytes(path);
            nlohmann::json info;
            try {
                info = nlohmann::json::parse(std::string(b.begin(), b.end()));
            } catch (const std::exception& e) {
                throw InputError(path, std::string("not JSON: ") + e.what());  // as `analyze metrics`
            }
            analysis::GroundTruthMaps g = analysis::parse_ground_truth(info, path);
            return g.depth.size() == g.x.size() * g.y.size() && g.albedo.size() == g.depth.size();
        }
    }
    return false;
}

struct Result {
    int outcome = -1;  // Outcome, or -1
    int signal = 0;    // killed by this signal
    bool timeout = false;
};

Result run_child(const Seed& seed, const std::string& path, const Capture* seed_capture, int timeout_s) {
    pid_t pid = fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
        int devnull = ::open("/dev/null", O_WRONLY);
        if (devnull >= 0) {
            ::dup2(devnull, 1);
            ::dup2(devnull, 2);
        }
        ::alarm(static_cast<unsigned>(timeout_s));
        int code = kFailed;
        try {
            code = holds_file(seed, path, seed_capture) ? kLoaded : kMismatch;
        } catch (const InputError&) { code = kInputError; } catch (...) {
            code = kFailed;
        }
        ::_exit(code);
    }
    int st = 0;
    waitpid(pid, &st, 0);
    Result r;
    if (WIFEXITED(st))
        r.outcome = WEXITSTATUS(st);
    else if (WIFSIGNALED(st)) {
        r.signal = WTERMSIG(st);
        r.timeout = r.signal == SIGALRM;
    }
    return r;
}

std::string describe(const Result& r) {
    if (r.timeout) return "hang (timeout)";
    if (r.signal) return "crash (signal " + std::to_string(r.signal) + ")";
    switch (r.outcome) {
        case kFailed: return "exit 1 (an exception that is not an InputError)";
        case kMismatch: return "loaded, but holds other data than its file";
        default: return "exit " + std::to_string(r.outcome);
    }
}

}  // namespace

TEST_CASE("mutants of every input kind load correctly or are refused as bad input", "[fuzz][errors]") {
    const std::string dir = test::scratch_dir("fuzz");
    const std::string mdir = dir + "/mutants", fail_dir = dir + "/failures";
    fs::create_directories(mdir);
    fs::create_directories(fail_dir);
    auto seeds = make_seeds(dir);
    // Some mutants are compared with their seed's capture (read here: HDF5, matio and our loader
    // only, no TBB in this process before it forks).
    std::vector<Capture> seed_caps(seeds.size());
    for (std::size_t i = 0; i < seeds.size(); ++i)
        if (is_capture(seeds[i].kind))
            seed_caps[i] = seeds[i].kind == Kind::Npz ? read_npz_capture(seeds[i].path) : read_capture(seeds[i].path);
    write_mat(dir + "/fk_without_tofgrid.mat", "meas", 4, 32, true, false);
    g_fk_without_tofgrid = read_capture(dir + "/fk_without_tofgrid.mat");
    for (std::size_t i = 0; i < seeds.size(); ++i) {
        Result r = run_child(seeds[i], seeds[i].path, &seed_caps[i], 20);
        INFO("seed " << seeds[i].name << ": " << describe(r));
        CHECK(r.outcome == kLoaded);  // every seed is valid and holds its file
    }
    std::uint64_t seed = 20261216;
    if (const char* s = std::getenv("NLOS_FUZZ_SEED")) seed = std::strtoull(s, nullptr, 10);
    std::size_t want = 2400;
    if (const char* s = std::getenv("NLOS_FUZZ_MUTANTS")) want = std::strtoull(s, nullptr, 10);
    Rng rng(seed);
    auto t0 = std::chrono::steady_clock::now();
    std::size_t done = 0, loaded = 0, refused = 0;
    std::vector<std::size_t> tried(seeds.size()), kind_loaded(seeds.size());
    std::vector<std::string> failures;
    std::vector<std::pair<std::size_t, std::string>> cli_sample;  // (seed index, mutant path)
    for (std::size_t i = 0; i < want; ++i) {
        if (std::chrono::steady_clock::now() - t0 > std::chrono::seconds(110)) break;
        const std::size_t si = i % seeds.size();
        const Seed& s = seeds[si];
        std::string mpath = mdir + "/m" + std::to_string(i) + "_" + s.name;
        std::string what;
        Bytes b = s.bytes;
        int mode = static_cast<int>(rng.below(3));
        if (is_hdf5(s.kind) && mode > 0) {
            spit(mpath, b);
            what = "hdf5: " + mutate_hdf5(mpath, rng);
            if (mode == 2) {  // and a byte-level mutation on top
                Bytes m = slurp_bytes(mpath);
                what += "; " + mutate_bytes(m, rng);
                spit(mpath, m);
            }
        } else if (is_json(s.kind) && mode > 0) {
            std::string text(b.begin(), b.end());
            what = "json: " + mutate_json(text, rng);
            if (mode == 2) what += " then " + mutate_json(text, rng);
            spit(mpath, text);
        } else if (s.kind == Kind::Glb && mode > 0) {
            nlohmann::json j = gltf_document(b, true);
            std::uint32_t jl = 0;
            std::memcpy(&jl, b.data() + 12, 4);
            std::string bin(b.begin() + 20 + jl + 8, b.end());
            std::string text = j.dump();
            what = "glb json: " + mutate_json(text, rng);
            auto jj = nlohmann::json::parse(text, nullptr, false);
            if (jj.is_discarded() || !jj.is_object()) {
                spit(mpath, text);  // not JSON any more: written as the whole file
            } else {
                jj.erase("buffers");
                spit(mpath, make_glb(jj, bin));
            }
        } else if (s.kind == Kind::LctMatPlain && mode > 0) {
            what = "mat header: " + mutate_mat_header(b, rng);
            spit(mpath, b);
        } else {
            what = "bytes: " + mutate_bytes(b, rng);
            if (rng.coin(0.3)) what += "; " + mutate_bytes(b, rng);
            spit(mpath, b);
        }
        Result r = run_child(s, mpath, &seed_caps[si], 20);
        ++done;
        ++tried[si];
        if (r.outcome == kLoaded)
            ++loaded, ++kind_loaded[si];
        else if (r.outcome == kInputError)
            ++refused;
        else {
            std::string keep = fail_dir + "/" + fs::path(mpath).filename().string();
            fs::copy_file(mpath, keep, fs::copy_options::overwrite_existing);
            failures.push_back(keep + " (" + what + "): " + describe(r));
        }
        if (i % 40 == 0)
            cli_sample.push_back({si, mpath});
        else
            fs::remove(mpath);
    }
    double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    WARN("fuzz: " << done << " mutants in " << secs << " s (seed " << seed << "): " << loaded << " loaded, " << refused
                  << " refused, " << failures.size() << " failed");
    std::string per_kind;
    for (std::size_t i = 0; i < seeds.size(); ++i)
        per_kind += (i ? ", " : "") + seeds[i].name + " " + std::to_string(tried[i]) + " (" +
                    std::to_string(kind_loaded[i]) + " loaded)";
    WARN("per seed: " << per_kind);
    for (auto& f : failures) UNSCOPED_INFO(f);
    CHECK(failures.empty());
    CHECK(done >= std::min<std::size_t>(want, 2000));

    // The command itself on a sample: exit 0 or 2, the output exactly when it succeeded, no temporary.
    const std::string cdir = dir + "/cli";
    fs::create_directories(cdir);
    for (auto& [si, mpath] : cli_sample) {
        const Seed& s = seeds[si];
        std::string cmd, out;
        if (is_capture(s.kind)) {
            out = cdir + "/out.h5";
            cmd = "convert " + mpath + " -o " + out;
        } else if (s.kind == Kind::DatasetJson) {
            cmd = "dataset " + mpath + " --check";
        } else {
            continue;  // the other kinds are covered in process above
        }
        auto r = test::run_cli(cmd, cdir);
        INFO(cmd << " -> exit " << r.code << ": " << r.err);
        CHECK((r.code == 0 || r.code == 2));
        if (!out.empty()) {
            CHECK(fs::exists(out) == (r.code == 0));
            fs::remove(out);
        }
        for (auto& e : fs::directory_iterator(cdir))
            CHECK(e.path().filename().string().find(".tmp") == std::string::npos);
        fs::remove(mpath);
    }
    if (failures.empty()) fs::remove_all(dir);
}

TEST_CASE("minimised mutants that once failed are refused as bad input", "[fuzz][errors]") {
    const std::string reg = std::string(NLOS_SOURCE_DIR) + "/tests/fuzz_regressions";
    const test::ScratchDir scratch("fuzz_regressions");
    const std::string& dir = scratch.path();
    std::size_t n = 0;
    for (auto& e : fs::directory_iterator(reg)) {
        std::string name = e.path().filename().string();
        if (name == "README.md") continue;
        std::string ext = e.path().extension().string();
        std::string cmd;
        if (ext == ".h5" || ext == ".hdf5" || ext == ".mat")
            cmd = "info " + e.path().string();
        else if (ext == ".gltf" || ext == ".glb")
            cmd = "render " + dir + "/cfg_" + name + ".json -o " + dir + "/out.h5 -q";
        else if (ext == ".json" && name.rfind("dataset", 0) == 0)
            cmd = "dataset " + e.path().string() + " --check";
        else if (ext == ".json")
            cmd = "render " + e.path().string() + " -o " + dir + "/out.h5 -q";
        else
            continue;
        if (ext == ".gltf" || ext == ".glb")
            spit(dir + "/cfg_" + name + ".json",
                 nlohmann::json{{"scene", e.path().string()},
                                {"scan", {{"type", "confocal"}, {"sensor_grid", {4, 4}}}},
                                {"time", {{"bins", 16}}},
                                {"render", {{"samples_per_point", 4}}}}
                     .dump());
        auto r = test::run_cli(cmd, dir);
        INFO(name << ": exit " << r.code << ": " << r.err);
        CHECK(r.code == 2);
        CHECK(r.err.find(name) != std::string::npos);  // the message names the file
        CHECK_FALSE(fs::exists(dir + "/out.h5"));
        ++n;
    }
    CHECK(n >= 4);
}

// Replays one mutant in process, for minimising: NLOS_FUZZ_REPLAY=<mutant> NLOS_FUZZ_KIND=<seed file name,
// e.g. tal_time.h5> test_cli_fuzz '[.replay]'. Prints what the loader said.
TEST_CASE("replay one mutant", "[.replay]") {
    const char* path = std::getenv("NLOS_FUZZ_REPLAY");
    const char* kind = std::getenv("NLOS_FUZZ_KIND");
    REQUIRE(path);
    REQUIRE(kind);
    const test::ScratchDir scratch("fuzz_replay");
    const std::string& dir = scratch.path();
    auto seeds = make_seeds(dir);
    for (std::size_t i = 0; i < seeds.size(); ++i) {
        if (seeds[i].name != kind) continue;
        Capture seed_cap;
        if (is_capture(seeds[i].kind))
            seed_cap = seeds[i].kind == Kind::Npz ? read_npz_capture(seeds[i].path) : read_capture(seeds[i].path);
        write_mat(dir + "/fk_without_tofgrid.mat", "meas", 4, 32, true, false);
        g_fk_without_tofgrid = read_capture(dir + "/fk_without_tofgrid.mat");
        try {
            WARN("holds its file: " << holds_file(seeds[i], path, &seed_cap));
        } catch (const InputError& e) { WARN("InputError: " << e.what()); } catch (const std::exception& e) {
            WARN("other exception: " << e.what());
        }
    }
}

// The seeds: one valid file of every input kind the tools read, written here. Part of the fuzz test
// (tests/test_cli_fuzz.cpp; see its opening comment).
#pragma once
#include <hdf5.h>
#include <matio.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "../mat_capture.h"
#include "../npz_file.h"
#include "../test_captures.h"
#include "core/capture_arrays.h"
#include "core/capture_io.h"
#include "core/error.h"
#include "core/hdf5_file.h"
#include "core/units.h"
#include "core/volume.h"
#include "kinds.h"

namespace nlos::fuzz {

// ---- Seeds -------------------------------------------------------------------------------------

inline Capture confocal(std::size_t nt, std::size_t n) {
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

inline void write_mat(const std::string& path, const char* var, std::size_t n, std::size_t nt, bool compress,
                      bool tofgrid) {
    test::write_mat_capture(path, var, n, nt, compress, tofgrid);
}

inline void write_zaragoza(const std::string& path, std::size_t nt, std::size_t n) {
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
inline void write_npz(const std::string& path) {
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
inline Capture read_npz_capture(const std::string& path) {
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

inline std::string base64_decode(const std::string& s) {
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
inline Bytes make_glb(nlohmann::json j, const std::string& bin) {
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
inline nlohmann::json gltf_document(const Bytes& b, bool glb) {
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
inline void write_chunked_gzip(const std::string& src, const std::string& dst) {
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

inline std::vector<Seed> make_seeds(const std::string& dir) {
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

}  // namespace nlos::fuzz

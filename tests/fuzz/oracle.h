// The oracle: a loaded mutant must hold what its file holds, read independently of the loaders. Part of the fuzz test
// (tests/test_cli_fuzz.cpp; see its opening comment).
#pragma once
#include <hdf5.h>
#include <matio.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/metrics.h"
#include "core/capture_arrays.h"
#include "core/capture_io.h"
#include "core/error.h"
#include "core/volume.h"
#include "dataset/spec.h"
#include "kinds.h"
#include "render/config.h"
#include "render/scene.h"
#include "seeds.h"

namespace nlos::fuzz {

// ---- Loading a mutant --------------------------------------------------------------------------

enum Outcome { kLoaded = 0, kFailed = 1, kInputError = 2, kMismatch = 3 };

// Raw reads with the HDF5 C API, for the "holds what its file holds" checks.
inline std::vector<double> raw_h5(const std::string& path, const std::string& name, bool complex_pairs) {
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

inline bool same_float(double raw, float loaded) {
    return static_cast<float>(raw) == loaded || (std::isnan(raw) && std::isnan(loaded));
}

// The f-k seed's capture as read from the same file written without tofgrid (set before forking).
inline Capture g_fk_without_tofgrid;

// What a child checks after a successful load; false = the loaded data differ from the file's.
inline bool holds_file(const Seed& seed, const std::string& path, const Capture* seed_capture) {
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

}  // namespace nlos::fuzz

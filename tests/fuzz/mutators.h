// The mutators: seeded changes to bytes, JSON documents, HDF5 files and a MATLAB header. Part of the fuzz test
// (tests/test_cli_fuzz.cpp; see its opening comment).
#pragma once
#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "kinds.h"

namespace nlos::fuzz {

// ---- Mutators ----------------------------------------------------------------------------------

struct Rng {
    std::mt19937_64 g;
    explicit Rng(std::uint64_t seed) : g(seed) {}
    std::size_t below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(g() % n); }
    bool coin(double p = 0.5) { return std::uniform_real_distribution<double>(0, 1)(g) < p; }
};

inline const std::int64_t kInteresting[] = {0,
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

inline std::string mutate_bytes(Bytes& b, Rng& r) {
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
inline std::vector<nlohmann::json::json_pointer> pointers(const nlohmann::json& j) {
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
inline std::string mutate_json(std::string& text, Rng& r) {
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
inline std::string mutate_hdf5(const std::string& path, Rng& r) {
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
inline std::string mutate_mat_header(Bytes& b, Rng& r) {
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

}  // namespace nlos::fuzz

// The input kinds the fuzz test mutates, one seed file per kind, and small file helpers. Part of the fuzz test
// (tests/test_cli_fuzz.cpp; see its opening comment).
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "../test_files.h"

namespace nlos::fuzz {

namespace fs = std::filesystem;
using Bytes = std::vector<char>;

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

inline bool is_hdf5(Kind k) {
    return k == Kind::TalTime || k == Kind::TalExhaustive || k == Kind::TalFourier || k == Kind::Zaragoza ||
           k == Kind::Volume;
}
inline bool is_json(Kind k) {
    return k == Kind::Gltf || k == Kind::RenderJson || k == Kind::DatasetJson || k == Kind::TruthJson;
}
inline bool is_capture(Kind k) {
    return k == Kind::TalTime || k == Kind::TalExhaustive || k == Kind::TalFourier || k == Kind::Zaragoza ||
           k == Kind::LctMat || k == Kind::LctMatPlain || k == Kind::FkMat || k == Kind::Npz;
}

using test::slurp_bytes;
inline void spit(const std::string& path, const Bytes& b) { test::spit_bytes(path, b); }
inline void spit(const std::string& path, const std::string& s) { spit(path, Bytes(s.begin(), s.end())); }

}  // namespace nlos::fuzz

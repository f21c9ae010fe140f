// LCT / f-k captures as the authors' MATLAB code writes them, through matio (test_capture_io,
// test_cli_fuzz; both link matio).
#pragma once
#include <matio.h>
#include <catch2/catch.hpp>

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace nlos::test {

// A confocal capture as the authors' MATLAB code saves it: `var` (`rect_data` for LCT, `meas` for
// f-k), an (n, n, nt) cube of doubles, then `width` = 0.5, and for f-k optionally `tofgrid`
// (64 ps, two 32 ps bins, per pixel). `compress`: zlib, MATLAB's default for level-5 files.
inline void write_mat_capture(const std::string& path, const char* var, std::size_t n, std::size_t nt, bool compress,
                              bool tofgrid) {
    std::filesystem::remove(path);
    mat_t* m = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5);
    REQUIRE(m);
    auto z = compress ? MAT_COMPRESSION_ZLIB : MAT_COMPRESSION_NONE;
    auto put = [&](const char* name, std::size_t rank, std::size_t* dims, void* data) {
        matvar_t* x = Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, static_cast<int>(rank), dims, data, 0);
        REQUIRE(Mat_VarWrite(m, x, z) == 0);
        Mat_VarFree(x);
    };
    std::vector<double> v(n * n * nt);
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = static_cast<double>((i * 7919) % 13);
    std::size_t dims[3] = {n, n, nt};
    put(var, 3, dims, v.data());
    double w = 0.5;
    std::size_t d1[2] = {1, 1};
    put("width", 2, d1, &w);
    if (tofgrid) {
        std::vector<double> t(n * n, 64.0);
        std::size_t d2[2] = {n, n};
        put("tofgrid", 2, d2, t.data());
    }
    Mat_Close(m);
}

}  // namespace nlos::test

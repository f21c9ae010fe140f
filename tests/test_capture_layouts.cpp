// Valid HDF5 storage layouts: a capture written contiguous, chunked (every chunk index type of
// libhdf5's earliest and latest file formats), compressed, checksummed, compact, as float64 or
// float16, must read bit-identically to the contiguous file (so every method sees the same input).
// Beside them the files that must still be refused: chunks never written, and a compressor this
// libhdf5 lacks (named in the message, not called damage).
#include <catch2/catch.hpp>

#include <hdf5.h>

#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "core/capture_io.h"
#include "core/error.h"
#include "core/units.h"
#include "test_files.h"

using namespace nlos;

namespace {

std::string tmp(const std::string& name) {
    static const test::ScratchDir dir("test_capture_layouts");
    return dir / name;
}

// A confocal capture whose dimensions (37 bins, 11 x 9 points) are no multiple of any chunk side
// used below, so edge chunks are partial. Values are multiples of 1/4 below 25: exact in float16.
Capture reference_capture() {
    Capture c;
    c.h_format = HFormat::T_Sx_Sy;
    const std::size_t nt = 37, nx = 11, ny = 9;
    c.shape = {nt, nx, ny};
    c.H.resize(nt * nx * ny);
    for (std::size_t i = 0; i < c.H.size(); ++i) c.H[i] = static_cast<float>((i * 7919) % 97) * 0.25f;
    c.sensor_grid = WallGrid::regular({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, 1.0, 0.8, nx, ny);
    c.laser_grid = c.sensor_grid;
    c.delta_t = ps_to_m(32);
    c.t_start = 0;
    return c;
}

// How one rewritten file stores its datasets: the file format bounds, the creation properties of
// H (and of the other array datasets when `all_arrays`), H's file type.
struct Layout {
    std::string name;
    bool latest = false;
    std::function<void(hid_t dcpl, std::vector<hsize_t>& maxdims)> dcpl;
    bool all_arrays = false;
    hid_t (*file_type)() = nullptr;  // nullptr: as in the source file
};

hid_t float16_type() {
    hid_t t = H5Tcopy(H5T_IEEE_F32LE);
    H5Tset_fields(t, 15, 10, 5, 0, 10);
    H5Tset_precision(t, 16);
    H5Tset_size(t, 2);
    H5Tset_ebias(t, 15);
    return t;
}
hid_t float64_type() { return H5Tcopy(H5T_IEEE_F64LE); }

void chunk(hid_t dcpl, hsize_t a, hsize_t b, hsize_t c) {
    hsize_t d[3] = {a, b, c};
    H5Pset_chunk(dcpl, 3, d);
}

// Copies every dataset of `src` into a new file `dst`, recreating H (and the other array datasets
// when asked) with the layout's creation properties and writing their values through libhdf5's
// conversion, the way h5py or tal write them.
void rewrite(const std::string& src, const std::string& dst, const Layout& L) {
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    if (L.latest) H5Pset_libver_bounds(fapl, H5F_LIBVER_LATEST, H5F_LIBVER_LATEST);
    hid_t in = H5Fopen(src.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    hid_t out = H5Fcreate(dst.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
    REQUIRE(in >= 0);
    REQUIRE(out >= 0);
    H5G_info_t info;
    H5Gget_info(in, &info);
    for (hsize_t i = 0; i < info.nlinks; ++i) {
        char name[256];
        H5Lget_name_by_idx(in, ".", H5_INDEX_NAME, H5_ITER_INC, i, name, sizeof name, H5P_DEFAULT);
        hid_t d = H5Dopen2(in, name, H5P_DEFAULT);
        hid_t type = H5Dget_type(d), space = H5Dget_space(d);
        const int rank = H5Sget_simple_extent_ndims(space);
        const bool is_h = std::strcmp(name, "H") == 0;
        const bool recreate = H5Tget_class(type) == H5T_FLOAT && rank >= 1 && (is_h || L.all_arrays);
        if (!recreate) {
            REQUIRE(H5Ocopy(in, name, out, name, H5P_DEFAULT, H5P_DEFAULT) >= 0);
        } else {
            std::vector<hsize_t> dims(rank), maxdims;
            H5Sget_simple_extent_dims(space, dims.data(), nullptr);
            std::vector<double> values(H5Sget_simple_extent_npoints(space));
            REQUIRE(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) >= 0);
            hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
            if (is_h) {
                L.dcpl(dcpl, maxdims);
            } else {  // a grid's (X, Y, 3) or a point's (3): one chunk, the layout's filters
                std::vector<hsize_t> cd = dims;
                H5Pset_chunk(dcpl, rank, cd.data());
                if (L.all_arrays) H5Pset_deflate(dcpl, 6);
            }
            hid_t fspace = H5Screate_simple(rank, dims.data(), maxdims.empty() ? nullptr : maxdims.data());
            hid_t ftype = is_h && L.file_type ? L.file_type() : H5Tcopy(type);
            hid_t nd = H5Dcreate2(out, name, ftype, fspace, H5P_DEFAULT, dcpl, H5P_DEFAULT);
            REQUIRE(nd >= 0);
            REQUIRE(H5Dwrite(nd, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) >= 0);
            H5Dclose(nd);
            H5Tclose(ftype);
            H5Sclose(fspace);
            H5Pclose(dcpl);
        }
        H5Tclose(type);
        H5Sclose(space);
        H5Dclose(d);
    }
    H5Fclose(out);
    H5Fclose(in);
    H5Pclose(fapl);
}

// The corpus. Under the latest file format libhdf5 picks H's chunk index from the dataset's shape,
// maximum shape and allocation time: one chunk -> single-chunk index; fixed dimensions with early
// allocation and no filter -> implicit; fixed dimensions -> fixed array; one unlimited axis ->
// extensible array; several -> v2 B-tree. The earliest format always uses a v1 B-tree.
std::vector<Layout> layouts() {
    std::vector<Layout> v;
    auto plain = [](std::function<void(hid_t)> f) { return [f](hid_t p, std::vector<hsize_t>&) { f(p); }; };
    v.push_back({"contiguous", false, plain([](hid_t) {})});
    v.push_back({"compact", false, plain([](hid_t p) { H5Pset_layout(p, H5D_COMPACT); })});
    v.push_back({"chunked (v1 B-tree)", false, plain([](hid_t p) { chunk(p, 8, 4, 4); })});
    v.push_back({"one chunk (v1 B-tree)", false, plain([](hid_t p) { chunk(p, 37, 11, 9); })});
    v.push_back({"gzip 1", false, plain([](hid_t p) {
                     chunk(p, 8, 4, 4);
                     H5Pset_deflate(p, 1);
                 })});
    v.push_back({"gzip 9, every array (tal's compressed writer)", false, plain([](hid_t p) {
                     chunk(p, 16, 11, 9);
                     H5Pset_deflate(p, 9);
                 }),
                 true});
    v.push_back({"shuffle + gzip", false, plain([](hid_t p) {
                     chunk(p, 8, 4, 4);
                     H5Pset_shuffle(p);
                     H5Pset_deflate(p, 4);
                 })});
    v.push_back({"fletcher32", false, plain([](hid_t p) {
                     chunk(p, 8, 4, 4);
                     H5Pset_fletcher32(p);
                 })});
    v.push_back({"latest: single-chunk index", true, plain([](hid_t p) { chunk(p, 37, 11, 9); })});
    v.push_back({"latest: implicit index (early allocation)", true, plain([](hid_t p) {
                     chunk(p, 8, 4, 4);
                     H5Pset_alloc_time(p, H5D_ALLOC_TIME_EARLY);
                 })});
    v.push_back({"latest: fixed-array index", true, plain([](hid_t p) { chunk(p, 8, 4, 4); })});
    v.push_back({"latest: extensible-array index (time unlimited)", true, [](hid_t p, std::vector<hsize_t>& m) {
                     chunk(p, 8, 4, 4);
                     m = {H5S_UNLIMITED, 11, 9};
                 }});
    v.push_back({"latest: v2 B-tree index (two unlimited axes)", true, [](hid_t p, std::vector<hsize_t>& m) {
                     chunk(p, 8, 4, 4);
                     m = {H5S_UNLIMITED, H5S_UNLIMITED, 9};
                 }});
    v.push_back({"latest: gzip + shuffle", true, plain([](hid_t p) {
                     chunk(p, 8, 4, 4);
                     H5Pset_shuffle(p);
                     H5Pset_deflate(p, 6);
                 })});
    v.push_back({"float64", false, plain([](hid_t) {}), false, float64_type});
    v.push_back({"float16, chunked", false, plain([](hid_t p) { chunk(p, 8, 4, 4); }), false, float16_type});
    return v;
}

// A stand-in for a compressor this libhdf5 lacks: registered under h5py's lzf id while the file
// is written (identity transform), unregistered before it is read.
size_t identity_filter(unsigned, size_t, const unsigned[], size_t nbytes, size_t*, void**) { return nbytes; }
const H5Z_class2_t kFakeLzf = {H5Z_CLASS_T_VERS, 32000, 1, 1, "lzf", nullptr, nullptr, identity_filter};

std::string input_error(const std::string& path) {
    try {
        read_capture(path);
    } catch (const InputError& e) { return e.what(); }
    return "";
}

}  // namespace

TEST_CASE("every valid HDF5 layout reads bit-identically to the contiguous file", "[io][layouts]") {
    const std::string ref = tmp("reference.h5");
    write_capture(ref, reference_capture());
    const Capture want = read_capture(ref);
    int n = 0;
    for (const Layout& L : layouts()) {
        const std::string p = tmp("layout" + std::to_string(n++) + ".h5");
        INFO(L.name);
        rewrite(ref, p, L);
        Capture got;
        REQUIRE_NOTHROW(got = read_capture(p));
        CHECK(got.shape == want.shape);
        REQUIRE(got.H.size() == want.H.size());
        CHECK(std::memcmp(got.H.data(), want.H.data(), 4 * want.H.size()) == 0);
        for (std::size_t i = 0; i < want.sensor_grid.size(); ++i) {
            CHECK(got.sensor_grid.xyz[i].x == want.sensor_grid.xyz[i].x);
            CHECK(got.sensor_grid.xyz[i].y == want.sensor_grid.xyz[i].y);
        }
        CHECK(got.delta_t == want.delta_t);
    }
    CHECK(n >= 16);
}

TEST_CASE("a chunked capture with chunks never written is still refused", "[io][layouts][errors]") {
    const std::string ref = tmp("ref_partial.h5");
    write_capture(ref, reference_capture());
    // The same file with H recreated chunked and only its first 16 bins written (a writer
    // interrupted mid-stream): 2 of its 5 time chunks are missing.
    const std::string p = tmp("partial.h5");
    rewrite(ref, p, {"chunked", false, [](hid_t d, std::vector<hsize_t>&) { chunk(d, 8, 11, 9); }});
    {
        hid_t f = H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
        H5Ldelete(f, "H", H5P_DEFAULT);
        hsize_t dims[3] = {37, 11, 9}, cd[3] = {8, 11, 9}, start[3] = {0, 0, 0}, count[3] = {16, 11, 9};
        hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
        H5Pset_chunk(dcpl, 3, cd);
        hid_t sp = H5Screate_simple(3, dims, nullptr);
        hid_t d = H5Dcreate2(f, "H", H5T_IEEE_F32LE, sp, H5P_DEFAULT, dcpl, H5P_DEFAULT);
        H5Sselect_hyperslab(sp, H5S_SELECT_SET, start, nullptr, count, nullptr);
        hid_t mem = H5Screate_simple(3, count, nullptr);
        std::vector<float> part(16 * 11 * 9, 1.0f);
        REQUIRE(H5Dwrite(d, H5T_NATIVE_FLOAT, mem, sp, H5P_DEFAULT, part.data()) >= 0);
        H5Sclose(mem);
        H5Dclose(d);
        H5Sclose(sp);
        H5Pclose(dcpl);
        H5Fclose(f);
    }
    const std::string e = input_error(p);
    CHECK(e.find("partial.h5: H") != std::string::npos);
    CHECK(e.find("only 2 of its 5 chunks were ever written") != std::string::npos);
}

TEST_CASE("a compressor libhdf5 lacks is named, not called damage", "[io][layouts][errors]") {
    const std::string ref = tmp("ref_lzf.h5");
    write_capture(ref, reference_capture());
    const std::string p = tmp("lzf.h5");
    REQUIRE(H5Zregister(&kFakeLzf) >= 0);
    rewrite(ref, p, {"lzf", false, [](hid_t d, std::vector<hsize_t>&) {
                         chunk(d, 8, 4, 4);
                         H5Pset_filter(d, 32000, H5Z_FLAG_MANDATORY, 0, nullptr);
                     }});
    REQUIRE(H5Zunregister(32000) >= 0);
    const std::string e = input_error(p);
    CHECK(e.find("lzf.h5: H") != std::string::npos);
    CHECK(e.find("'lzf' (HDF5 filter 32000)") != std::string::npos);
    CHECK(e.find("damaged") == std::string::npos);
}

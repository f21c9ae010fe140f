#include "core/hdf5_file.h"

#include <hdf5.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/hdf5_probe.h"
#include "core/memory.h"

namespace nlos {

namespace {
struct Silence {  // HDF5 prints error stacks by default; we report errors ourselves.
    Silence() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }
};
const Silence silence;

struct Handle {
    hid_t id;
    herr_t (*close)(hid_t);
    Handle(hid_t i, herr_t (*c)(hid_t)) : id(i), close(c) {}
    ~Handle() {
        if (id >= 0) close(id);
    }
    Handle(const Handle&) = delete;
    operator hid_t() const { return id; }
};

std::vector<std::size_t> space_dims(hid_t space) {
    if (H5Sget_simple_extent_type(space) == H5S_NULL) return {0};
    int rank = H5Sget_simple_extent_ndims(space);
    std::vector<hsize_t> d(rank > 0 ? rank : 0);
    if (rank > 0) H5Sget_simple_extent_dims(space, d.data(), nullptr);
    return std::vector<std::size_t>(d.begin(), d.end());
}
std::size_t count_of(const std::vector<std::size_t>& d) {
    if (d.size() == 1 && d[0] == 0) return 0;
    std::size_t n = 1;
    for (auto x : d) n *= x;
    return n;
}
// The element count of a dataset about to be read, checked: no overflow, and the array fits in
// memory (a damaged header can claim any dimensions).
std::size_t checked_count(const std::vector<std::size_t>& d, std::size_t elem_bytes, const std::string& where) {
    if (d.size() == 1 && d[0] == 0) return 0;
    double bytes = static_cast<double>(elem_bytes);
    std::size_t n = 1;
    for (auto x : d) {
        bytes *= static_cast<double>(x);
        n *= x;
    }
    if (!(bytes < 9.0e18)) throw InputError(where, "claims an impossible size");
    check_fits_in_memory(bytes, where, "this dataset");
    return n;
}

// A float type must be IEEE 754 binary16/32/64 (what numpy and h5py write): HDF5 converts from any
// layout it can describe, so a damaged type message (an exponent bias of 151) would read as
// plausible, wrongly scaled numbers.
void check_ieee(hid_t t, const std::string& where) {
    if (H5Tget_class(t) != H5T_FLOAT) return;
    std::size_t spos, epos, esize, mpos, msize;
    if (H5Tget_fields(t, &spos, &epos, &esize, &mpos, &msize) < 0) throw InputError(where, "has a damaged float type");
    const std::size_t size = H5Tget_size(t), bias = H5Tget_ebias(t);
    const bool ok = H5Tget_offset(t) == 0 && mpos == 0 && H5Tget_norm(t) == H5T_NORM_IMPLIED &&
                    ((size == 2 && spos == 15 && epos == 10 && esize == 5 && msize == 10 && bias == 15) ||
                     (size == 4 && spos == 31 && epos == 23 && esize == 8 && msize == 23 && bias == 127) ||
                     (size == 8 && spos == 63 && epos == 52 && esize == 11 && msize == 52 && bias == 1023));
    if (!ok) throw InputError(where, "has a float type that is not IEEE 754 (a damaged file?)");
}

// A complex dataset's type: h5py's compound of two IEEE floats (r, i).
void check_complex_type(hid_t t, const std::string& where) {
    if (H5Tget_class(t) != H5T_COMPOUND || H5Tget_nmembers(t) != 2)
        throw InputError(where, "expected a complex (compound r, i) dataset");
    for (unsigned k = 0; k < 2; ++k) {
        Handle m(H5Tget_member_type(t, k), H5Tclose);
        if (m < 0 || H5Tget_class(m) != H5T_FLOAT) throw InputError(where, "expected a complex dataset of two floats");
        check_ieee(m, where);
    }
}

// Every filter of a chunked dataset's pipeline must be one this libhdf5 can decode: a compressor it
// lacks (h5py's lzf, 32000; Blosc, 32001; bitshuffle, 32008; ...) makes every read fail, and the
// message names the filter rather than calling the file damaged.
void check_filters(hid_t plist, const std::string& where) {
    const int n = H5Pget_nfilters(plist);
    if (n < 0) throw InputError(where, "has a damaged filter pipeline");
    for (int k = 0; k < n; ++k) {
        unsigned flags = 0, config = 0;
        std::size_t nvals = 0;
        char name[256] = {0};
        const H5Z_filter_t id =
            H5Pget_filter2(plist, static_cast<unsigned>(k), &flags, &nvals, nullptr, sizeof name, name, &config);
        if (id < 0) throw InputError(where, "has a damaged filter pipeline");
        unsigned info = 0;
        const bool avail =
            H5Zfilter_avail(id) > 0 && H5Zget_filter_info(id, &info) >= 0 && (info & H5Z_FILTER_CONFIG_DECODE_ENABLED);
        if (avail) continue;
        std::string label = name[0] ? std::string("'") + name + "'" : std::string("an unnamed filter");
        if (!name[0] && id == 32000) label = "'lzf'";
        throw InputError(where, "is compressed with " + label + " (HDF5 filter " + std::to_string(id) +
                                    "), which this build of libhdf5 cannot decode; rewrite it with gzip or "
                                    "without compression (h5py: compression='gzip')");
    }
}

// A dataset whose storage was never (completely) written reads back as fill values: a partial
// download or an interrupted writer looks like an empty capture. Refused: every chunk of a chunked
// dataset must exist, and a contiguous one must have storage.
void check_written(hid_t d, const std::vector<std::size_t>& dims, const std::string& where) {
    if (count_of(dims) == 0) return;
    Handle plist(H5Dget_create_plist(d), H5Pclose);
    H5D_layout_t layout = H5Pget_layout(plist);
    if (layout != H5D_COMPACT && H5Dget_storage_size(d) == 0)
        throw InputError(where, "was never written (an incomplete or damaged file)");
    if (layout == H5D_CONTIGUOUS || layout == H5D_COMPACT) {
        // The layout message records the stored size apart from the dataspace's dimensions: a
        // damaged dimension claims more values than are stored.
        Handle t(H5Dget_type(d), H5Tclose);
        const double need = static_cast<double>(count_of(dims)) * static_cast<double>(H5Tget_size(t));
        if (static_cast<double>(H5Dget_storage_size(d)) < need)
            throw InputError(where, "claims " + std::to_string(count_of(dims)) + " values but stores " +
                                        std::to_string(H5Dget_storage_size(d)) + " bytes (a damaged file)");
    }
    if (layout == H5D_CHUNKED) {
        check_filters(plist, where);
        int rank = H5Pget_chunk(plist, 0, nullptr);
        std::vector<hsize_t> chunk(rank > 0 ? rank : 0);
        if (rank <= 0 || H5Pget_chunk(plist, rank, chunk.data()) != rank || chunk.size() != dims.size())
            throw InputError(where, "has a damaged chunk layout");
        double total = 1;
        for (std::size_t k = 0; k < dims.size(); ++k) {
            if (chunk[k] == 0) throw InputError(where, "has a damaged chunk layout");
            total *= static_cast<double>((dims[k] + chunk[k] - 1) / chunk[k]);
        }
        // H5Dget_num_chunks counts the chunks allocated within a selection of the file dataspace; libhdf5
        // 1.10 refuses H5S_ALL there ("invalid dataspace identifier"), so the dataset's own space is passed.
        Handle fspace(H5Dget_space(d), H5Sclose);
        hsize_t have = 0;
        if (fspace < 0 || H5Dget_num_chunks(d, fspace, &have) < 0)
            throw InputError(where, "cannot read its chunk index (damaged file?)");
        if (static_cast<double>(have) < total)
            throw InputError(where, "only " + std::to_string(have) + " of its " +
                                        std::to_string(static_cast<long long>(total)) +
                                        " chunks were ever written (an incomplete or damaged file)");
    } else if (layout == H5D_CONTIGUOUS) {
        // A contiguous dataset's storage lies in the file: one that claims more than the file holds
        // is truncated or has damaged dimensions (read, it would only fail, after the allocation).
        Handle f(H5Iget_file_id(d), H5Fclose);
        hsize_t file_bytes = 0;
        if (H5Fget_filesize(f, &file_bytes) >= 0 && H5Dget_storage_size(d) > file_bytes)
            throw InputError(where, "claims " + std::to_string(H5Dget_storage_size(d)) + " bytes in a file of " +
                                        std::to_string(file_bytes) + " (a truncated or damaged file)");
    } else if (layout != H5D_COMPACT) {
        throw InputError(where, "has an unsupported storage layout");
    }
}

hid_t complex_type() {
    hid_t t = H5Tcreate(H5T_COMPOUND, 2 * sizeof(float));
    H5Tinsert(t, "r", 0, H5T_NATIVE_FLOAT);
    H5Tinsert(t, "i", sizeof(float), H5T_NATIVE_FLOAT);
    return t;
}
// Dataset creation without object modification times: the same content gives the same bytes
// (as h5py writes by default), so files can be compared byte for byte.
struct UntimedDcpl {
    hid_t id;
    UntimedDcpl() : id(H5Pcreate(H5P_DATASET_CREATE)) { H5Pset_obj_track_times(id, 0); }
    ~UntimedDcpl() {
        if (id >= 0) H5Pclose(id);
    }
    UntimedDcpl(const UntimedDcpl&) = delete;
    operator hid_t() const { return id; }
};
hid_t make_space(const std::vector<std::size_t>& dims) {
    if (dims.empty()) return H5Screate(H5S_SCALAR);
    std::vector<hsize_t> d(dims.begin(), dims.end());
    return H5Screate_simple(static_cast<int>(d.size()), d.data(), nullptr);
}
}  // namespace

H5File::H5File(const std::string& path, Mode mode) : path_(path) {
    if (mode == Mode::Read) {
        if (!std::filesystem::exists(path)) throw InputError(path, "file does not exist");
        if (H5Fis_hdf5(path.c_str()) <= 0) throw InputError(path, "not an HDF5 file");
        detail::probe_before_reading(path);
        id_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
        if (id_ < 0) throw InputError(path, "cannot open HDF5 file");
    } else {
        id_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
        if (id_ < 0) throw InputError(path, "cannot create file (is the directory writable?)");
    }
}

H5File::~H5File() {
    if (id_ >= 0) H5Fclose(id_);
}

bool H5File::has(const std::string& name) const { return H5Lexists(id_, name.c_str(), H5P_DEFAULT) > 0; }

std::vector<std::string> H5File::keys() const {
    std::vector<std::string> out;
    H5G_info_t info;
    if (H5Gget_info(id_, &info) < 0) return out;
    for (hsize_t i = 0; i < info.nlinks; ++i) {
        ssize_t n = H5Lget_name_by_idx(id_, ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
        if (n < 0) continue;
        std::string s(static_cast<std::size_t>(n) + 1, '\0');
        H5Lget_name_by_idx(id_, ".", H5_INDEX_NAME, H5_ITER_INC, i, s.data(), s.size(), H5P_DEFAULT);
        s.resize(static_cast<std::size_t>(n));
        out.push_back(s);
    }
    return out;
}

std::int64_t H5File::open_dataset(const std::string& name) const {
    if (!has(name)) throw InputError(where(name), "missing dataset");
    hid_t d = H5Dopen2(id_, name.c_str(), H5P_DEFAULT);
    if (d < 0) throw InputError(where(name), "is not a dataset");
    return d;
}

std::vector<std::size_t> H5File::dims(const std::string& name) const {
    Handle d(open_dataset(name), H5Dclose);
    Handle s(H5Dget_space(d), H5Sclose);
    return space_dims(s);
}

bool H5File::is_null(const std::string& name) const {
    auto d = dims(name);
    return d.size() == 1 && d[0] == 0;
}

bool H5File::is_string(const std::string& name) const {
    Handle d(open_dataset(name), H5Dclose);
    Handle t(H5Dget_type(d), H5Tclose);
    return H5Tget_class(t) == H5T_STRING;
}

template <typename T>
static std::vector<T> read_numeric(hid_t file, const std::string& name, const std::string& where, hid_t memtype,
                                   std::vector<std::size_t>* dims_out, std::size_t expect_count = 0) {
    Handle d(H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose);
    Handle s(H5Dget_space(d), H5Sclose);
    Handle t(H5Dget_type(d), H5Tclose);
    auto dims = space_dims(s);
    H5T_class_t c = H5Tget_class(t);
    if (c != H5T_FLOAT && c != H5T_INTEGER && c != H5T_ENUM) throw InputError(where, "expected a numeric dataset");
    check_ieee(t, where);
    if (expect_count && count_of(dims) != expect_count)
        throw InputError(where, "expected a single value, found " + std::to_string(count_of(dims)));
    const std::size_t n = checked_count(dims, sizeof(T), where);
    if (n) check_written(d, dims, where);  // before the allocation: damaged dimensions cost nothing
    std::vector<T> out(n);
    if (!out.empty()) {
        if (c == H5T_ENUM) {  // read through the enum's base integer type
            Handle base(H5Tget_super(t), H5Tclose);
            std::vector<long long> tmp(out.size());
            Handle native(H5Tget_native_type(base, H5T_DIR_ASCEND), H5Tclose);
            std::vector<unsigned char> raw(out.size() * H5Tget_size(t));
            if (H5Dread(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data()) < 0) throw InputError(where, "cannot read");
            std::size_t sz = H5Tget_size(t);
            if (sz != 1 && sz != 2 && sz != 4 && sz != 8) throw InputError(where, "an enum of unsupported size");
            bool sign = H5Tget_sign(base) == H5T_SGN_2;
            for (std::size_t i = 0; i < out.size(); ++i) {
                long long v = 0;
                if (sz == 1)
                    v = sign ? static_cast<long long>(reinterpret_cast<int8_t*>(raw.data())[i]) : raw[i];
                else if (sz == 2) {
                    int16_t x;
                    std::memcpy(&x, &raw[2 * i], 2);
                    v = sign ? x : static_cast<uint16_t>(x);
                } else if (sz == 4) {
                    int32_t x;
                    std::memcpy(&x, &raw[4 * i], 4);
                    v = sign ? x : static_cast<uint32_t>(x);
                } else {
                    int64_t x;
                    std::memcpy(&x, &raw[8 * i], 8);
                    v = x;
                }
                out[i] = static_cast<T>(v);
            }
        } else if (H5Dread(d, memtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0) {
            throw InputError(where, "cannot read (unsupported type?)");
        }
    }
    if (dims_out) *dims_out = dims;
    return out;
}

std::vector<float> H5File::read_float(const std::string& name, std::vector<std::size_t>* d) const {
    Handle check(open_dataset(name), H5Dclose);
    return read_numeric<float>(id_, name, where(name), H5T_NATIVE_FLOAT, d);
}

std::vector<double> H5File::read_double(const std::string& name, std::vector<std::size_t>* d) const {
    Handle check(open_dataset(name), H5Dclose);
    return read_numeric<double>(id_, name, where(name), H5T_NATIVE_DOUBLE, d);
}

std::vector<std::complex<float>> H5File::read_complex(const std::string& name,
                                                      std::vector<std::size_t>* dims_out) const {
    Handle d(open_dataset(name), H5Dclose);
    Handle s(H5Dget_space(d), H5Sclose);
    Handle t(H5Dget_type(d), H5Tclose);
    check_complex_type(t, where(name));
    auto dims = space_dims(s);
    const std::size_t n = checked_count(dims, sizeof(std::complex<float>), where(name));
    if (n) check_written(d, dims, where(name));
    std::vector<std::complex<float>> out(n);
    Handle ct(complex_type(), H5Tclose);
    if (!out.empty() && H5Dread(d, ct, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
        throw InputError(where(name), "cannot read complex data");
    if (dims_out) *dims_out = dims;
    return out;
}

namespace {
// The memory and file dataspaces of a box; InputError when it leaves the dataset.
void select_box(hid_t space, const std::vector<std::size_t>& lo, const std::vector<std::size_t>& count,
                const std::string& where) {
    const auto dims = space_dims(space);
    if (dims.size() != lo.size() || lo.size() != count.size()) throw InputError(where, "box of the wrong rank");
    for (std::size_t k = 0; k < dims.size(); ++k)
        if (lo[k] + count[k] > dims[k]) throw InputError(where, "box outside the dataset");
    std::vector<hsize_t> l(lo.begin(), lo.end()), c(count.begin(), count.end());
    if (H5Sselect_hyperslab(space, H5S_SELECT_SET, l.data(), nullptr, c.data(), nullptr) < 0)
        throw InputError(where, "cannot select a box");
}

void read_box(hid_t file, const std::string& name, const std::string& where, hid_t memtype,
              const std::vector<std::size_t>& lo, const std::vector<std::size_t>& count, void* out) {
    std::size_t n = 1;
    for (auto x : count) n *= x;
    if (n == 0) return;
    Handle d(H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose);
    if (d < 0) throw InputError(where, "is not a dataset");
    Handle fs(H5Dget_space(d), H5Sclose);
    select_box(fs, lo, count, where);
    const hsize_t m = n;
    Handle ms(H5Screate_simple(1, &m, nullptr), H5Sclose);
    if (H5Dread(d, memtype, ms, fs, H5P_DEFAULT, out) < 0) throw InputError(where, "cannot read");
}
}  // namespace

void H5File::read_float_box(const std::string& name, const std::vector<std::size_t>& lo,
                            const std::vector<std::size_t>& count, float* out) const {
    read_box(id_, name, where(name), H5T_NATIVE_FLOAT, lo, count, out);
}

void H5File::read_complex_box(const std::string& name, const std::vector<std::size_t>& lo,
                              const std::vector<std::size_t>& count, std::complex<float>* out) const {
    Handle ct(complex_type(), H5Tclose);
    read_box(id_, name, where(name), ct, lo, count, out);
}

std::vector<std::size_t> H5File::chunk_dims(const std::string& name) const {
    Handle d(open_dataset(name), H5Dclose);
    Handle plist(H5Dget_create_plist(d), H5Pclose);
    if (H5Pget_layout(plist) != H5D_CHUNKED) return {};
    const int rank = H5Pget_chunk(plist, 0, nullptr);
    std::vector<hsize_t> c(rank > 0 ? rank : 0);
    if (rank <= 0 || H5Pget_chunk(plist, rank, c.data()) != rank)
        throw InputError(where(name), "has a damaged chunk layout");
    return std::vector<std::size_t>(c.begin(), c.end());
}

void H5File::check_readable(const std::string& name, bool complex) const {
    Handle d(open_dataset(name), H5Dclose);
    Handle s(H5Dget_space(d), H5Sclose);
    Handle t(H5Dget_type(d), H5Tclose);
    const std::string w = where(name);
    if (complex) {
        check_complex_type(t, w);
    } else {
        const H5T_class_t c = H5Tget_class(t);
        if (c != H5T_FLOAT && c != H5T_INTEGER) throw InputError(w, "expected a numeric dataset");
        check_ieee(t, w);
    }
    const auto dims = space_dims(s);
    if (count_of(dims)) check_written(d, dims, w);
}

long long H5File::read_int(const std::string& name) const {
    Handle check(open_dataset(name), H5Dclose);
    auto v = read_numeric<double>(id_, name, where(name), H5T_NATIVE_DOUBLE, nullptr, 1);
    if (v.size() != 1) throw InputError(where(name), "expected a single value");
    if (!(std::abs(v[0]) < 9.0e15) || v[0] != std::floor(v[0]))
        throw InputError(where(name), "expected an integer, found " + std::to_string(v[0]));
    return static_cast<long long>(v[0]);
}

double H5File::read_scalar(const std::string& name) const {
    Handle check(open_dataset(name), H5Dclose);
    auto v = read_numeric<double>(id_, name, where(name), H5T_NATIVE_DOUBLE, nullptr, 1);
    if (v.size() != 1) throw InputError(where(name), "expected a single value, found " + std::to_string(v.size()));
    return v[0];
}

std::string H5File::read_string(const std::string& name) const {
    Handle d(open_dataset(name), H5Dclose);
    Handle t(H5Dget_type(d), H5Tclose);
    Handle s(H5Dget_space(d), H5Sclose);
    if (H5Tget_class(t) != H5T_STRING) throw InputError(where(name), "expected a string");
    if (H5Sget_simple_extent_npoints(s) != 1) throw InputError(where(name), "expected a single string");
    if (H5Tis_variable_str(t) > 0) {
        detail::check_vlen_heap(d, id_, where(name));
        char* p = nullptr;
        Handle mt(H5Tcopy(H5T_C_S1), H5Tclose);
        H5Tset_size(mt, H5T_VARIABLE);
        H5Tset_cset(mt, H5Tget_cset(t));
        if (H5Dread(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, &p) < 0) throw InputError(where(name), "cannot read string");
        std::string out = p ? p : "";
        H5free_memory(p);
        return out;
    }
    std::size_t n = H5Tget_size(t);
    if (n == 0 || n > (std::size_t(1) << 30)) throw InputError(where(name), "a string of impossible size");
    std::string out(n, '\0');
    if (H5Dread(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
        throw InputError(where(name), "cannot read string");
    out.resize(std::strlen(out.c_str()));
    return out;
}

void H5File::write_float(const std::string& name, const float* data, const std::vector<std::size_t>& dims) {
    Handle s(make_space(dims), H5Sclose);
    Handle d(H5Dcreate2(id_, name.c_str(), H5T_IEEE_F32LE, s, H5P_DEFAULT, UntimedDcpl(), H5P_DEFAULT), H5Dclose);
    if (d < 0 || H5Dwrite(d, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
        throw Error(where(name) + ": cannot write dataset");
}

void H5File::write_complex(const std::string& name, const std::complex<float>* data,
                           const std::vector<std::size_t>& dims) {
    Handle s(make_space(dims), H5Sclose);
    Handle ct(complex_type(), H5Tclose);
    Handle d(H5Dcreate2(id_, name.c_str(), ct, s, H5P_DEFAULT, UntimedDcpl(), H5P_DEFAULT), H5Dclose);
    if (d < 0 || H5Dwrite(d, ct, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
        throw Error(where(name) + ": cannot write dataset");
}

void H5File::write_double_scalar(const std::string& name, double v) {
    Handle s(H5Screate(H5S_SCALAR), H5Sclose);
    Handle d(H5Dcreate2(id_, name.c_str(), H5T_IEEE_F64LE, s, H5P_DEFAULT, UntimedDcpl(), H5P_DEFAULT), H5Dclose);
    if (d < 0 || H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &v) < 0)
        throw Error(where(name) + ": cannot write dataset");
}

void H5File::write_enum(const std::string& name, int value, const std::vector<std::pair<std::string, int>>& members) {
    Handle t(H5Tenum_create(H5T_NATIVE_INT32), H5Tclose);
    for (auto& m : members) {
        int32_t v = m.second;
        H5Tenum_insert(t, m.first.c_str(), &v);
    }
    hsize_t one = 1;
    Handle s(H5Screate_simple(1, &one, nullptr), H5Sclose);
    Handle d(H5Dcreate2(id_, name.c_str(), t, s, H5P_DEFAULT, UntimedDcpl(), H5P_DEFAULT), H5Dclose);
    int32_t v = value;
    if (d < 0 || H5Dwrite(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, &v) < 0)
        throw Error(where(name) + ": cannot write dataset");
}

void H5File::write_bool(const std::string& name, bool b) {
    Handle t(H5Tenum_create(H5T_NATIVE_INT8), H5Tclose);
    int8_t f = 0, tr = 1;
    H5Tenum_insert(t, "FALSE", &f);
    H5Tenum_insert(t, "TRUE", &tr);
    Handle s(H5Screate(H5S_SCALAR), H5Sclose);
    Handle d(H5Dcreate2(id_, name.c_str(), t, s, H5P_DEFAULT, UntimedDcpl(), H5P_DEFAULT), H5Dclose);
    int8_t v = b ? 1 : 0;
    if (d < 0 || H5Dwrite(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, &v) < 0)
        throw Error(where(name) + ": cannot write dataset");
}

void H5File::write_string(const std::string& name, const std::string& str) {
    Handle t(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(t, H5T_VARIABLE);
    H5Tset_cset(t, H5T_CSET_UTF8);
    Handle s(H5Screate(H5S_SCALAR), H5Sclose);
    Handle d(H5Dcreate2(id_, name.c_str(), t, s, H5P_DEFAULT, UntimedDcpl(), H5P_DEFAULT), H5Dclose);
    const char* p = str.c_str();
    if (d < 0 || H5Dwrite(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, &p) < 0)
        throw Error(where(name) + ": cannot write dataset");
}

}  // namespace nlos

// Thin RAII layer over the HDF5 C API: just what the capture and volume files need.
// Datasets are C-order arrays; every read checks the dataset's class and converts to the
// requested native type; every failure throws InputError naming the file and dataset.
#pragma once
#include <complex>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace nlos {

class H5File {
public:
    enum class Mode { Read, Truncate };
    H5File(const std::string& path, Mode mode);
    ~H5File();
    H5File(const H5File&) = delete;
    H5File& operator=(const H5File&) = delete;

    const std::string& path() const { return path_; }
    bool has(const std::string& name) const;
    std::vector<std::string> keys() const;
    // Dimensions of a dataset (empty for a scalar; {0} marks an HDF5 null / h5py.Empty dataset).
    std::vector<std::size_t> dims(const std::string& name) const;
    bool is_null(const std::string& name) const;
    bool is_string(const std::string& name) const;

    std::vector<float> read_float(const std::string& name, std::vector<std::size_t>* dims = nullptr) const;
    std::vector<double> read_double(const std::string& name, std::vector<std::size_t>* dims = nullptr) const;
    std::vector<std::complex<float>> read_complex(const std::string& name,
                                                  std::vector<std::size_t>* dims = nullptr) const;
    // A box of a float dataset (checked as read_float checks the whole): values [lo, lo + count) along
    // each axis, converted to float, into out in the box's C order. For reading a large array in
    // pieces (core/capture_stream.h); a chunked dataset is read chunk by chunk, so a box that covers
    // whole chunks decompresses each once.
    void read_float_box(const std::string& name, const std::vector<std::size_t>& lo,
                        const std::vector<std::size_t>& count, float* out) const;
    // The same for a complex (compound r, i) dataset.
    void read_complex_box(const std::string& name, const std::vector<std::size_t>& lo,
                          const std::vector<std::size_t>& count, std::complex<float>* out) const;
    // The chunk shape of a chunked dataset; empty for a contiguous or compact one.
    std::vector<std::size_t> chunk_dims(const std::string& name) const;
    // Checks what read_float / read_complex check before reading a dataset (numeric or complex
    // type, IEEE floats, storage written, filters decodable) without reading it.
    void check_readable(const std::string& name, bool complex) const;
    // Integer, enum or boolean (h5py's bool enum) or float scalar / one-element dataset.
    long long read_int(const std::string& name) const;
    double read_scalar(const std::string& name) const;
    std::string read_string(const std::string& name) const;

    void write_float(const std::string& name, const float* data, const std::vector<std::size_t>& dims);
    void write_complex(const std::string& name, const std::complex<float>* data, const std::vector<std::size_t>& dims);
    void write_double_scalar(const std::string& name, double v);
    // An int32 enum dataset of shape (1,), as tal writes its HFormat / GridFormat / VolumeFormat.
    void write_enum(const std::string& name, int value, const std::vector<std::pair<std::string, int>>& members);
    // h5py's boolean: an int8 enum {FALSE = 0, TRUE = 1}, scalar.
    void write_bool(const std::string& name, bool v);
    // Variable-length UTF-8 string, scalar (what h5py writes for a Python str).
    void write_string(const std::string& name, const std::string& s);

private:
    std::int64_t id_ = -1;
    std::string path_;
    std::string where(const std::string& name) const { return path_ + ": " + name; }
    std::int64_t open_dataset(const std::string& name) const;
};

// Every HDF5 file opened for reading is first opened in another process, the probe (hdf5_probe_process.cpp:
// damaged metadata can crash libhdf5, and the probe dies instead of this process). A file that probed clean
// and whose ctime was over a second old then is not probed again in this process until it changes.
// The number of probes run so far (for tests and benchmarks).
std::size_t hdf5_probe_count();
// The process id of the probe helper this process keeps (nlos-h5probe), or 0 while none runs
// (before the first probe, after a probe that ended it, or where files are probed by fork).
long hdf5_probe_helper_pid();

}  // namespace nlos

// Named numeric arrays from files the project did not write: numpy's .npz (a zip of .npy members,
// stored or deflated) and MATLAB level-5 .mat files of named variables. The arrays are what
// numpy.load and scipy.io.loadmat return: the file's element type, C (row-major) order, MATLAB's
// dimensions kept as they are (a MATLAB vector is 1 x N).
//
// Every size and offset a file states is checked against the file before it is used: a damaged
// file is an InputError naming the file and the member or variable, never a crash, and no buffer is
// larger than the data actually found (a deflated member grows as it inflates, up to the size it
// declares; a member that inflates past it, or short of it, is refused).
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace nlos {

// numpy's real element types (complex, structured and object arrays are not read).
enum class DType { Bool, Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Float32, Float64 };
// numpy's names: "bool", "int8", ..., "float64".
const char* to_string(DType t);
std::size_t dtype_size(DType t);

struct NumericArray {
    DType dtype = DType::Float64;
    std::vector<std::size_t> shape;    // C order; {} is a 0-d (scalar) array
    std::vector<unsigned char> bytes;  // the elements in C order, native byte order

    std::size_t size() const;  // number of elements (product of shape)
    // Element i (C order) as a double (int64 values beyond 2^53 are rounded, as numpy's astype).
    double at(std::size_t i) const;
    std::vector<double> to_double() const;
    // "int32 16384 x 1024", for messages and listings.
    std::string describe() const;

    static NumericArray from_doubles(std::vector<std::size_t> shape, const std::vector<double>& values);
    static NumericArray from_floats(std::vector<std::size_t> shape, const std::vector<float>& values);
};

// Calls f(const T*) with the array's elements as their C++ type (bool as uint8).
template <class F>
void visit_elements(const NumericArray& a, F&& f) {
    const unsigned char* p = a.bytes.data();
    switch (a.dtype) {
        case DType::Bool:
        case DType::UInt8: f(reinterpret_cast<const std::uint8_t*>(p)); break;
        case DType::Int8: f(reinterpret_cast<const std::int8_t*>(p)); break;
        case DType::Int16: f(reinterpret_cast<const std::int16_t*>(p)); break;
        case DType::UInt16: f(reinterpret_cast<const std::uint16_t*>(p)); break;
        case DType::Int32: f(reinterpret_cast<const std::int32_t*>(p)); break;
        case DType::UInt32: f(reinterpret_cast<const std::uint32_t*>(p)); break;
        case DType::Int64: f(reinterpret_cast<const std::int64_t*>(p)); break;
        case DType::UInt64: f(reinterpret_cast<const std::uint64_t*>(p)); break;
        case DType::Float32: f(reinterpret_cast<const float*>(p)); break;
        case DType::Float64: f(reinterpret_cast<const double*>(p)); break;
    }
}

struct NamedArray {
    std::string name;
    NumericArray array;
};

// The arrays of one file, in the file's order. `contents` describes every member or variable in
// the file's order, as "name (int32 16384 x 1024)", including those not decoded (`only`) and those
// that are not real numeric arrays ("name (char)", "name (complex double 2 x 2)", a zip member that
// is not .npy), for messages.
struct NamedArrays {
    std::string path;
    std::vector<NamedArray> arrays;
    std::vector<std::string> contents;

    const NumericArray* find(const std::string& name) const;
    // contents, joined: what the file holds, for messages.
    std::string listing() const;
};

enum class ArrayFileKind { Npz, Mat };

// By content: a zip (the .npz's "PK" signature) or a MATLAB level-5 file. InputError otherwise
// (naming the file, and what it is when it is a capture or a MATLAB 7.3 file).
ArrayFileKind detect_array_file(const std::string& path);

// Reads the named arrays of an .npz or a MATLAB level-5 file. `only`: when not null, only these
// arrays are decoded (the others are listed by name and shape alone, without reading their data);
// a name in `only` that the file does not hold is not an error here (the caller names the flag).
NamedArrays read_named_arrays(const std::string& path, const std::vector<std::string>* only = nullptr);
NamedArrays read_npz(const std::string& path, const std::vector<std::string>* only = nullptr);
NamedArrays read_mat_arrays(const std::string& path, const std::vector<std::string>* only = nullptr);

// Parses one .npy image (header and data) held in memory; `where` names it in messages.
NumericArray parse_npy(const unsigned char* data, std::size_t size, const std::string& where);

}  // namespace nlos

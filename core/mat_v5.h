// MATLAB level-5 files: the structural check every reader runs before matio reads anything, and
// the matio handles the readers share (capture_io.cpp's LCT / f-k captures, named_arrays.cpp's
// named-array files). Included by core's own sources only (matio is core's private dependency).
#pragma once
#include <matio.h>

#include <string>
#include <vector>

#include "core/error.h"

namespace nlos {

// True when the file starts with MATLAB's text header ("MATLAB ...": levels 5 and 7.3 alike).
bool has_mat_magic(const std::string& path);

// True for a level-5 file (version 0x0100 in its header); 7.3 files are HDF5 inside.
bool is_mat_v5(const std::string& path);

// Walks a level-5 file's data elements: every element must lie within the file, every compressed
// element must inflate to its end with a valid checksum, and every numeric matrix must hold
// exactly the elements its dimensions claim (matio reads what the dimensions say, past a short
// data element, into uninitialised memory; and a cut compressed array comes back as zeros).
// Throws InputError naming `path`. Files of other versions are left to their reader.
void check_mat_v5(const std::string& path);

struct MatFile {
    mat_t* m;
    explicit MatFile(const std::string& path) : m(Mat_Open(path.c_str(), MAT_ACC_RDONLY)) {
        if (!m) throw InputError(path, "cannot open as a MATLAB file");
    }
    ~MatFile() { Mat_Close(m); }
    MatFile(const MatFile&) = delete;
    MatFile& operator=(const MatFile&) = delete;
};
struct MatVar {
    matvar_t* v;
    explicit MatVar(matvar_t* x) : v(x) {}
    ~MatVar() {
        if (v) Mat_VarFree(v);
    }
    MatVar(const MatVar&) = delete;
    MatVar& operator=(const MatVar&) = delete;
};

// A real numeric matrix's values as doubles, in MATLAB's (column-major) order; InputError naming
// `where` for a complex, cell, struct or char array.
std::vector<double> mat_to_double(matvar_t* v, const std::string& where);

}  // namespace nlos

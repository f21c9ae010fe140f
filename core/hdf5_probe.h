// The probe that stands between a damaged HDF5 file and libhdf5: its walk (hdf5_probe.cpp, shared
// by the library and its helper nlos-h5probe, core/h5probe/main.cpp) and the process it runs in
// (hdf5_probe_process.cpp).
#pragma once
#include <hdf5.h>

#include <string>

namespace nlos::detail {

// Opens every object of the file, reads every dataset's header, and reads its small datasets (up
// to 4 MiB) and strings whole: what H5File will do. libhdf5 1.10 trusts the metadata of files
// written without checksums (h5py's and tal's default format), and some damaged object headers
// make it read out of bounds and crash, or loop; this walk meets them first, in a process that
// may die of it (the probe, hdf5_probe_process.cpp). Errors libhdf5 reports are not this walk's concern:
// H5File reports them when it reads.
void hdf5_probe_walk(const char* path);

// Throws InputError (naming `where`) if the scalar variable-length string `d` of `file` points into
// a global heap collection that libhdf5 could not walk safely (see hdf5_probe.cpp).
void check_vlen_heap(hid_t d, hid_t file, const std::string& where);

// Probes the file in another process before H5File opens it for reading (hdf5_probe_process.cpp);
// throws InputError if the probe crashed, failed or ran past 10 s on it. A file that probed clean
// and had settled is not probed again until it changes.
void probe_before_reading(const std::string& path);

}  // namespace nlos::detail

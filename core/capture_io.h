// Reading and writing captures.
//  - tal's HDF5 schema (read and write), field for field as tal/io/capture_data.py reads it;
//  - the Zaragoza NLOS dataset's HDF5 (`data`, `cameraGridPositions`, `deltaT`, `t0`, ...), read;
//  - the LCT (`rect_data` + `width`) and f-k (`meas` + `tofgrid`) MATLAB captures, read.
#pragma once
#include <string>

#include "core/capture.h"

namespace nlos {

struct MatReadOptions {
    // Bin width of MATLAB captures, which do not store it. <= 0: the authors' values
    // (4 ps for LCT `rect_data`, 32 ps for f-k `meas`).
    double bin_width_ps = 0;
    // Half the side of the scanned square, metres. <= 0: the file's `width` or f-k's 1 m.
    double half_width = 0;
    // Keep only the first `max_bins` bins after optional temporal downsampling (0: all).
    std::size_t max_bins = 0;
    // Sum this many consecutive bins into one (1: none).
    std::size_t downsample_t = 1;
};

enum class CaptureFileKind { TalHdf5, ZaragozaHdf5, LctMat, FkMat };

// Detects the file kind from its contents and reads it; validates the result.
// Throws InputError naming the file and the field at fault.
Capture read_capture(const std::string& path, const MatReadOptions& mat = {});
CaptureFileKind detect_capture_kind(const std::string& path);
// A tal HDF5 capture whose H stays in the file (Capture::stream, core/capture_stream.h): everything
// but H is read and checked as read_capture checks it, and H's values are checked as they are read
// (NaN or Inf: InputError "<path>: H"). Bins [0, zero_bins) read as zero (--skip-bins). An empty
// Capture (shape empty) for any other kind of file, which read_capture reads whole.
Capture read_capture_streamed(const std::string& path, std::size_t zero_bins = 0);

// Writes tal's HDF5 schema atomically (temporary name, then rename). Validates first.
void write_capture(const std::string& path, const Capture& c);

}  // namespace nlos

// Reading a capture's H in pieces, whether it is resident (Capture::H, Capture::Hf) or stays in its
// tal HDF5 file (Capture::stream, read by core/capture_io.h's read_capture_streamed):
//  - time slabs (every spatial point over a range of bins), for passes along the time axis (the
//    background estimate, recon/background.h);
//  - point tiles (a box of one sub-capture's sensor points over a range of bins), for per-point
//    transforms (the RSD wavefronts, recon/rsd/phasor.h);
//  - rows of a Fourier-domain capture (one frequency, one sub-capture).
// A file's pieces follow its chunks, so a chunked or compressed H is decompressed once a pass, and
// every value read is checked finite (InputError "<path>: H", as Capture::validate words it).
#pragma once
#include <complex>
#include <cstddef>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "core/capture.h"

namespace nlos {

class H5File;

class CaptureStream {
public:
    // H of `file` (already checked readable), of the given shape; bins [0, zero_bins) read as zero.
    CaptureStream(std::shared_ptr<const H5File> file, std::vector<std::size_t> shape, bool complex,
                  std::size_t zero_bins);
    ~CaptureStream();
    const std::string& path() const;
    const std::vector<std::size_t>& shape() const { return shape_; }
    // H's chunk shape (empty: contiguous).
    const std::vector<std::size_t>& chunk() const { return chunk_; }
    std::size_t zero_bins() const { return zero_bins_; }
    // The box [lo, lo + count) of H (every axis, time or frequency first) into out, in C order.
    void read(const std::vector<std::size_t>& lo, const std::vector<std::size_t>& count, float* out) const;
    void read(const std::vector<std::size_t>& lo, const std::vector<std::size_t>& count,
              std::complex<float>* out) const;
    // Bytes read from the file so far (for tests and benchmarks).
    double bytes_read() const { return bytes_read_; }

private:
    std::shared_ptr<const H5File> file_;
    std::vector<std::size_t> shape_, chunk_;
    bool complex_ = false;
    std::size_t zero_bins_ = 0;
    mutable std::mutex mutex_;  // libhdf5 is not thread-safe
    mutable double bytes_read_ = 0;
};

// Calls fn(t0, t1, rows) for consecutive slabs of bins covering [t_begin, t_end), in order, with
// rows[(t - t0) * P + p] = H[t, p] (P = c.spatial_size(), time-domain data), until fn returns
// false. Resident: one call on c.H itself. Streamed: slabs of about max_bytes (whole chunks along
// time).
void for_each_time_slab(const Capture& c, std::size_t t_begin, std::size_t t_end,
                        const std::function<bool(std::size_t, std::size_t, const float*)>& fn,
                        double max_bytes = 16.0 * (1 << 20));

// A box of one sub-capture's sensor points read together: [x0, x1) x [y0, y1) of a grid's (X, Y)
// axes, or [x0, x1) of a list (y0 = 0, y1 = ny = 1).
struct PointTile {
    std::size_t x0 = 0, x1 = 0, y0 = 0, y1 = 1, ny = 1;  // ny: the sensor grid's Y extent
    std::size_t size() const { return (x1 - x0) * (y1 - y0); }
    // The sensor index of the tile's point i (C order within the box).
    std::size_t point(std::size_t i) const { return (x0 + i / (y1 - y0)) * ny + y0 + i % (y1 - y0); }
};

// Tiles covering every sensor point. Resident: one tile. Streamed: boxes aligned with H's chunks,
// each holding about max_bytes of `bins` bins (at least one chunk's spatial extent).
std::vector<PointTile> point_tiles(const Capture& c, std::size_t bins, double max_bytes);

// The bins [t0, t1) of a tile's points for laser `laser` (0 unless exhaustive):
// data[(t - t0) * stride + i] is H at bin t and the tile's point i. Resident: a view into c.H for a
// tile of whole rows (`buffer` untouched), else copied into `buffer`. Streamed: read into `buffer`.
struct TileView {
    const float* data = nullptr;
    std::size_t stride = 0;
};
TileView read_tile(const Capture& c, std::size_t laser, std::size_t t0, std::size_t t1, const PointTile& tile,
                   std::vector<float>& buffer);

// The tiles of one sub-capture in order, the next read ahead on another thread while the caller
// works on the current one (a streamed H: reading, often decompressing, is single-threaded). Holds
// two tiles' buffers. Resident: the views of read_tile, nothing read ahead.
class TileStream {
public:
    TileStream(const Capture& c, std::size_t laser, std::size_t t0, std::size_t t1, std::vector<PointTile> tiles);
    ~TileStream();
    std::size_t size() const { return tiles_.size(); }
    const PointTile& tile(std::size_t i) const { return tiles_[i]; }
    // Tile i's bins (call with i = 0, 1, ... in turn; the view lasts until the call for i + 1).
    TileView get(std::size_t i);

private:
    struct Ahead;
    const Capture& c_;
    std::size_t laser_, t0_, t1_;
    std::vector<PointTile> tiles_;
    std::vector<float> buf_[2];
    std::unique_ptr<Ahead> ahead_;
};

// Row `row` of a Fourier-domain capture for laser `laser`: the ns sensor values into out.
void read_fourier_row(const Capture& c, std::size_t laser, std::size_t row, std::complex<float>* out);

// The capture with its H resident: a copy of c, H read whole when c is streamed (the memory check
// of read_capture first).
Capture resident_capture(const Capture& c);

}  // namespace nlos

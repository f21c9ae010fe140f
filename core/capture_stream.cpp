#include "core/capture_stream.h"

#include <algorithm>
#include <cmath>
#include <future>

#include "core/error.h"
#include "core/hdf5_file.h"
#include "core/memory.h"

namespace nlos {

CaptureStream::CaptureStream(std::shared_ptr<const H5File> file, std::vector<std::size_t> shape, bool complex,
                             std::size_t zero_bins)
    : file_(std::move(file)), shape_(std::move(shape)), complex_(complex), zero_bins_(zero_bins) {
    chunk_ = file_->chunk_dims("H");
}

CaptureStream::~CaptureStream() = default;

const std::string& CaptureStream::path() const { return file_->path(); }

namespace {
std::size_t product(const std::vector<std::size_t>& v, std::size_t from = 0) {
    std::size_t n = 1;
    for (std::size_t k = from; k < v.size(); ++k) n *= v[k];
    return n;
}
}  // namespace

void CaptureStream::read(const std::vector<std::size_t>& lo, const std::vector<std::size_t>& count, float* out) const {
    if (complex_) throw InputError(path() + ": H", "is complex (a Fourier-domain capture), read as real");
    const std::size_t n = product(count);
    {
        std::lock_guard<std::mutex> lock(mutex_);
        file_->read_float_box("H", lo, count, out);
        bytes_read_ += 4.0 * n;
    }
    if (!std::all_of(out, out + n, [](float v) { return std::isfinite(v); }))
        throw InputError(path() + ": H", "contains NaN or Inf");
    if (lo[0] < zero_bins_) {
        const std::size_t row = n / count[0], rows = std::min(count[0], zero_bins_ - lo[0]);
        std::fill(out, out + rows * row, 0.0f);
    }
}

void CaptureStream::read(const std::vector<std::size_t>& lo, const std::vector<std::size_t>& count,
                         std::complex<float>* out) const {
    if (!complex_) throw InputError(path() + ": H", "is real (a time-domain capture), read as complex");
    const std::size_t n = product(count);
    {
        std::lock_guard<std::mutex> lock(mutex_);
        file_->read_complex_box("H", lo, count, out);
        bytes_read_ += 8.0 * n;
    }
    if (!std::all_of(out, out + n,
                     [](std::complex<float> v) { return std::isfinite(v.real()) && std::isfinite(v.imag()); }))
        throw InputError(path() + ": H", "contains NaN or Inf");
}

namespace {

// The leading indices of H's axes after time that select laser `laser`'s sub-capture (exhaustive
// formats), else none.
std::vector<std::size_t> laser_index(const Capture& c, std::size_t laser) {
    switch (c.h_format) {
        case HFormat::T_Lx_Ly_Sx_Sy:
        case HFormat::F_Lx_Ly_Sx_Sy: return {laser / c.shape[2], laser % c.shape[2]};
        case HFormat::T_Li_Si:
        case HFormat::F_Li_Si: return {laser};
        default: return {};
    }
}

// The box of H holding rows [t0, t1) of a tile of laser `laser`.
void tile_box(const Capture& c, std::size_t laser, std::size_t t0, std::size_t t1, const PointTile& tile,
              std::vector<std::size_t>& lo, std::vector<std::size_t>& count) {
    lo = {t0};
    count = {t1 - t0};
    for (std::size_t l : laser_index(c, laser)) {
        lo.push_back(l);
        count.push_back(1);
    }
    lo.push_back(tile.x0);
    count.push_back(tile.x1 - tile.x0);
    if (is_grid_format(c.h_format)) {
        lo.push_back(tile.y0);
        count.push_back(tile.y1 - tile.y0);
    }
}

// Every sensor point of a sub-capture: H's last two axes (a grid) or its last (a list).
PointTile whole_tile(const Capture& c) {
    const bool grid = is_grid_format(c.h_format);
    const std::size_t X = grid ? c.shape[c.shape.size() - 2] : c.shape.back(), Y = grid ? c.shape.back() : 1;
    return {0, X, 0, Y, Y};
}

std::size_t laser_offset(const Capture& c, std::size_t laser) {
    return c.is_exhaustive() ? laser * c.sensor_grid.size() : 0;
}

}  // namespace

void for_each_time_slab(const Capture& c, std::size_t t_begin, std::size_t t_end,
                        const std::function<bool(std::size_t, std::size_t, const float*)>& fn, double max_bytes) {
    const std::size_t P = c.spatial_size();
    t_end = std::min(t_end, c.nt());
    if (t_begin >= t_end) return;
    if (c.resident()) {
        fn(t_begin, t_end, c.H.data() + t_begin * P);
        return;
    }
    const CaptureStream& s = *c.stream;
    const std::size_t ct = s.chunk().empty() ? 1 : s.chunk()[0];
    const std::size_t fit = static_cast<std::size_t>(std::max(1.0, max_bytes / (4.0 * P)));
    const std::size_t rows = ct * std::max<std::size_t>(1, fit / ct);
    // Slabs [t0, t1): whole chunks but at the ends. The next is read ahead on another thread while fn
    // works on this one (two buffers).
    std::vector<std::pair<std::size_t, std::size_t>> slabs;
    for (std::size_t t0 = t_begin; t0 < t_end;) {
        const std::size_t t1 = std::min(t_end, (t0 / rows + 1) * rows);
        slabs.emplace_back(t0, t1);
        t0 = t1;
    }
    std::vector<float> buf[2];
    auto read = [&](std::size_t i) {
        return std::async(std::launch::async, [&s, &c, &buf, &slabs, P, i] {
            std::vector<std::size_t> lo(c.shape.size(), 0), count(c.shape);
            lo[0] = slabs[i].first;
            count[0] = slabs[i].second - slabs[i].first;
            buf[i % 2].resize(count[0] * P);
            s.read(lo, count, buf[i % 2].data());
        });
    };
    std::future<void> next = read(0);
    for (std::size_t i = 0; i < slabs.size(); ++i) {
        next.get();
        if (i + 1 < slabs.size()) next = read(i + 1);
        if (!fn(slabs[i].first, slabs[i].second, buf[i % 2].data())) {
            if (next.valid()) next.wait();
            return;
        }
    }
}

std::vector<PointTile> point_tiles(const Capture& c, std::size_t bins, double max_bytes) {
    const bool grid = is_grid_format(c.h_format);
    const PointTile whole = whole_tile(c);
    const std::size_t X = whole.x1, Y = whole.y1;
    if (c.resident()) return {whole};
    const std::vector<std::size_t>& ch = c.stream->chunk();
    const std::size_t cx = ch.empty() ? 1 : ch[ch.size() - (grid ? 2 : 1)], cy = ch.empty() || !grid ? Y : ch.back();
    const std::size_t n = static_cast<std::size_t>(std::max(1.0, max_bytes / (4.0 * std::max<std::size_t>(bins, 1))));
    std::size_t tx, ty;
    if (cy >= Y || cx * Y <= n) {  // whole rows, as many chunk rows as fit
        ty = Y;
        tx = std::min(X, cx * std::max<std::size_t>(1, n / (cx * Y)));
    } else {
        tx = std::min(X, cx);
        ty = std::min(Y, cy * std::max<std::size_t>(1, n / (cx * cy)));
    }
    std::vector<PointTile> tiles;
    for (std::size_t x0 = 0; x0 < X; x0 += tx)
        for (std::size_t y0 = 0; y0 < Y; y0 += ty)
            tiles.push_back({x0, std::min(X, x0 + tx), y0, std::min(Y, y0 + ty), Y});
    return tiles;
}

TileView read_tile(const Capture& c, std::size_t laser, std::size_t t0, std::size_t t1, const PointTile& tile,
                   std::vector<float>& buffer) {
    const std::size_t n = tile.size();
    if (c.resident()) {
        const std::size_t S = c.spatial_size(), offset = laser_offset(c, laser);
        if (tile.y0 == 0 && tile.y1 == tile.ny) return {c.H.data() + t0 * S + offset + tile.point(0), S};
        buffer.resize((t1 - t0) * n);
        for (std::size_t t = t0; t < t1; ++t)
            for (std::size_t i = 0; i < n; ++i) buffer[(t - t0) * n + i] = c.H[t * S + offset + tile.point(i)];
        return {buffer.data(), n};
    }
    std::vector<std::size_t> lo, count;
    tile_box(c, laser, t0, t1, tile, lo, count);
    buffer.resize((t1 - t0) * n);
    c.stream->read(lo, count, buffer.data());
    return {buffer.data(), n};
}

struct TileStream::Ahead {
    std::future<TileView> next;
};

TileStream::TileStream(const Capture& c, std::size_t laser, std::size_t t0, std::size_t t1,
                       std::vector<PointTile> tiles)
    : c_(c), laser_(laser), t0_(t0), t1_(t1), tiles_(std::move(tiles)), ahead_(std::make_unique<Ahead>()) {}

TileStream::~TileStream() {
    if (ahead_->next.valid()) ahead_->next.wait();  // its buffer is ours
}

TileView TileStream::get(std::size_t i) {
    if (c_.resident()) return read_tile(c_, laser_, t0_, t1_, tiles_[i], buf_[i % 2]);
    auto read = [this](std::size_t k) {
        return std::async(std::launch::async,
                          [this, k] { return read_tile(c_, laser_, t0_, t1_, tiles_[k], buf_[k % 2]); });
    };
    if (!ahead_->next.valid()) ahead_->next = read(i);
    TileView v = ahead_->next.get();  // a read's error surfaces here
    if (i + 1 < tiles_.size()) ahead_->next = read(i + 1);
    return v;
}

void read_fourier_row(const Capture& c, std::size_t laser, std::size_t row, std::complex<float>* out) {
    const std::size_t ns = c.sensor_grid.size();
    if (c.resident()) {
        const std::complex<float>* src = &c.Hf[row * c.spatial_size() + laser_offset(c, laser)];
        std::copy(src, src + ns, out);
        return;
    }
    std::vector<std::size_t> lo, count;
    tile_box(c, laser, row, row + 1, whole_tile(c), lo, count);
    c.stream->read(lo, count, out);
}

Capture resident_capture(const Capture& c) {
    Capture r = c;
    if (c.resident()) return r;
    const CaptureStream& s = *c.stream;
    const bool fourier = is_fourier(c.h_format);
    check_fits_in_memory((fourier ? 8.0 : 4.0) * static_cast<double>(c.element_count()), s.path() + ": H", "H");
    std::vector<std::size_t> lo(c.shape.size(), 0);
    if (fourier) {
        r.Hf.resize(c.element_count());
        s.read(lo, c.shape, r.Hf.data());
    } else {
        r.H.resize(c.element_count());
        s.read(lo, c.shape, r.H.data());
    }
    r.stream.reset();
    return r;
}

}  // namespace nlos

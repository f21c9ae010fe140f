#include "core/volume.h"

#include <algorithm>
#include <cmath>

#include "core/fft.h"

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/hdf5_file.h"
#include "core/yaml_json.h"

namespace nlos {

void Volume::allocate() {
    const std::size_t n = nt() * voxels();
    std::vector<float>().swap(data);
    data.reserve(n);  // untouched pages: advised before the fill touches them
    advise_huge_pages(data.data(), n * sizeof(float));
    data.assign(n, 0.0f);
}

std::vector<double> linspace(double lo, double hi, std::size_t n) {
    std::vector<double> a(n);
    for (std::size_t i = 0; i < n; ++i) a[i] = n == 1 ? 0.5 * (lo + hi) : lo + (hi - lo) * i / (n - 1.0);
    return a;
}

std::vector<double> lateral_scale(const Volume& v) {
    if (!v.info.is_object() || !v.info.contains("perspective")) return {};
    const auto& p = v.info["perspective"];
    if (!p.is_object() || !p.contains("scale") || !p["scale"].is_array() || p["scale"].size() != v.nz())
        throw InputError(
            "volume", "info.perspective.scale: expected one lateral scale per plane (" + std::to_string(v.nz()) + ")");
    std::vector<double> s;
    for (const auto& e : p["scale"]) {
        if (!e.is_number() || !(e.get<double>() > 0) || !std::isfinite(e.get<double>()))
            throw InputError("volume", "info.perspective.scale: positive finite numbers expected");
        s.push_back(e.get<double>());
    }
    return s;
}

namespace {

// One lateral axis of the wall frame: samples a[c] + k h (c = n/2, h the axis spacing; a[c + k]
// itself where that exists) for every k
// whose position some plane covers (|k| up to its index offset times the largest scale), cropped
// to [lo - h, hi + h] unless that leaves nothing.
struct WallAxis {
    std::vector<double> pos;
    std::vector<long> k;  // offsets from the centre sample, in samples of spacing h
};

WallAxis wall_axis(const std::vector<double>& a, double smax, double lo, double hi) {
    WallAxis w;
    const std::size_t n = a.size(), c = n / 2;
    if (n < 2) {
        w.pos = a;
        w.k.assign(n, 0);
        return w;
    }
    const double h = (a.back() - a.front()) / double(n - 1);
    const long kmin = -long(std::floor(double(c) * smax + 1e-9)),
               kmax = long(std::floor(double(n - 1 - c) * smax + 1e-9));
    for (int pass = 0; pass < 2 && w.pos.empty(); ++pass)
        for (long k = kmin; k <= kmax; ++k) {
            const long i = long(c) + k;  // on the original axis: its own value
            double x = i >= 0 && i < long(n) ? a[std::size_t(i)] : a[c] + double(k) * h;
            if (pass == 0 && (x < lo - h || x > hi + h)) continue;
            w.pos.push_back(x);
            w.k.push_back(k);
        }
    return w;
}

// Where wall-frame offset k falls in a plane of scale s: index i0 and weight t of i0 + 1 (t = 0
// exactly when the offset lands on a sample); false outside the plane's footprint.
bool plane_index(long k, std::size_t n, double s, std::size_t& i0, double& t) {
    const std::size_t c = n / 2;
    if (n < 2) {
        i0 = 0;
        t = 0;
        return k == 0;
    }
    double u = double(c) + double(k) / s;
    double r = std::round(u);
    if (std::abs(u - r) < 1e-9) u = r;  // on a sample (scale 1: always)
    if (u < 0 || u > double(n - 1)) return false;
    i0 = std::min(static_cast<std::size_t>(u), n - 2);
    t = u - double(i0);
    return true;
}

}  // namespace

Volume wall_frame(const Volume& v, double x_lo, double x_hi, double y_lo, double y_hi) {
    const std::vector<double> scale = lateral_scale(v);
    if (scale.empty() || v.nx() == 0 || v.ny() == 0) return v;
    const double smax = *std::max_element(scale.begin(), scale.end());
    WallAxis ax = wall_axis(v.x, smax, x_lo, x_hi), ay = wall_axis(v.y, smax, y_lo, y_hi);
    Volume w;
    w.x = ax.pos;
    w.y = ay.pos;
    w.z = v.z;
    w.t = v.t;
    w.info = v.info;
    w.info.erase("perspective");
    w.info["wall_frame"] = {
        {"content",
         "perspective planes resampled (bilinear) onto shared wall-frame axes at their true positions "
         "x[nx/2] + (x[i] - x[nx/2]) * scale[iz] (likewise y), 0 outside a plane's footprint"},
        {"scale", scale},
        {"source_axes", {{"x", {v.x.front(), v.x.back(), v.nx()}}, {"y", {v.y.front(), v.y.back(), v.ny()}}}}};
    auto bound = [](double b) { return std::isfinite(b) ? nlohmann::json(b) : nlohmann::json(nullptr); };
    if (std::isfinite(x_lo) || std::isfinite(x_hi) || std::isfinite(y_lo) || std::isfinite(y_hi))
        w.info["wall_frame"]["cropped_to"] = {{"x", {bound(x_lo), bound(x_hi)}}, {"y", {bound(y_lo), bound(y_hi)}}};
    w.allocate();
    const std::size_t nx = v.nx(), ny = v.ny(), nz = v.nz(), nvox = v.voxels(), wx = w.nx(), wy = w.ny(),
                      wvox = w.voxels();
    for (std::size_t iz = 0; iz < nz; ++iz)
        for (std::size_t i = 0; i < wx; ++i) {
            std::size_t i0;
            double tx;
            if (!plane_index(ax.k[i], nx, scale[iz], i0, tx)) continue;
            for (std::size_t j = 0; j < wy; ++j) {
                std::size_t j0;
                double ty;
                if (!plane_index(ay.k[j], ny, scale[iz], j0, ty)) continue;
                // Terms of zero weight are left out, so a sample landing on the grid copies exactly.
                const double wgt[4] = {(1 - tx) * (1 - ty), (1 - tx) * ty, tx * (1 - ty), tx * ty};
                const std::size_t ix[4] = {i0, i0, i0 + 1, i0 + 1}, iy[4] = {j0, j0 + 1, j0, j0 + 1};
                for (std::size_t it = 0; it < v.nt(); ++it) {
                    double s = 0;
                    for (int q = 0; q < 4; ++q)
                        if (wgt[q] != 0) s += wgt[q] * v.data[it * nvox + (ix[q] * ny + iy[q]) * nz + iz];
                    w.data[it * wvox + (i * wy + j) * nz + iz] = static_cast<float>(s);
                }
            }
        }
    return w;
}

void write_volume(const std::string& path, const Volume& v) {
    if (v.data.size() != v.nt() * v.voxels()) throw Error(path + ": volume data size does not match its axes");
    AtomicOutput out(path);
    {
        H5File f(out.temp_path(), H5File::Mode::Truncate);
        std::vector<std::size_t> dims = {v.nx(), v.ny(), v.nz()};
        if (!v.t.empty()) dims.insert(dims.begin(), v.t.size());
        f.write_float("volume", v.data.data(), dims);
        auto axis = [&](const char* name, const std::vector<double>& a) {
            std::vector<float> fa(a.begin(), a.end());
            f.write_float(name, fa.data(), {fa.size()});
        };
        axis("x", v.x);
        axis("y", v.y);
        axis("z", v.z);
        if (!v.t.empty()) axis("t", v.t);
        f.write_string("info", to_yaml_flow(v.info));
    }
    out.commit();
}

Volume read_volume(const std::string& path) {
    H5File f(path, H5File::Mode::Read);
    Volume v;
    auto ax = [&](const char* n) {
        auto a = f.read_double(n);
        return std::vector<double>(a.begin(), a.end());
    };
    v.x = ax("x");
    v.y = ax("y");
    v.z = ax("z");
    if (f.has("t")) v.t = ax("t");
    std::vector<std::size_t> d;
    v.data = f.read_float("volume", &d);
    std::vector<std::size_t> want = {v.nx(), v.ny(), v.nz()};
    if (!v.t.empty()) want.insert(want.begin(), v.t.size());
    if (d != want) throw InputError(path + ": volume", "shape does not match the axes x, y, z");
    if (f.has("info")) parse_yaml_flow(f.read_string("info"), v.info);
    return v;
}

}  // namespace nlos

#include "core/volume.h"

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

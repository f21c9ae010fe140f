#include "recon/baselines/fbp.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace nlos::recon {

namespace {

double spacing(const std::vector<double>& a) { return a.size() > 1 ? (a.back() - a.front()) / (a.size() - 1.0) : 1.0; }

// Gaussian blur along one axis: lines of `n` samples `stride` apart starting at `starts`, kernel
// truncated at 4 sigma (in voxels), normalised to unit sum, edges replicated.
void blur_axis(std::vector<float>& d, std::size_t n, double sigma_vox, const std::vector<std::size_t>& starts,
               std::size_t stride) {
    if (n < 2 || !(sigma_vox > 0)) return;
    long r = static_cast<long>(std::ceil(4 * sigma_vox));
    std::vector<float> k(2 * r + 1);
    double sum = 0;
    for (long i = -r; i <= r; ++i)
        sum += k[i + r] = static_cast<float>(std::exp(-0.5 * i * i / (sigma_vox * sigma_vox)));
    for (auto& x : k) x = static_cast<float>(x / sum);
    tbb::parallel_for(std::size_t(0), starts.size(), [&](std::size_t li) {
        std::vector<float> line(n), out(n);
        std::size_t s0 = starts[li];
        for (std::size_t i = 0; i < n; ++i) line[i] = d[s0 + i * stride];
        for (long i = 0; i < static_cast<long>(n); ++i) {
            double acc = 0;
            for (long j = -r; j <= r; ++j) acc += k[j + r] * line[std::clamp(i + j, 0L, static_cast<long>(n) - 1)];
            out[i] = static_cast<float>(acc);
        }
        for (std::size_t i = 0; i < n; ++i) d[s0 + i * stride] = out[i];
    });
}

}  // namespace

void fbp_filter(Volume& v, const std::string& filter, double sigma, nlohmann::json& info) {
    if (filter != "laplacian" && filter != "log")
        throw InputError("--filter", "unknown filter '" + filter + "' (known: laplacian, log)");
    const std::size_t nx = v.nx(), ny = v.ny(), nz = v.nz();
    const double hx = spacing(v.x), hy = spacing(v.y), hz = spacing(v.z);
    std::vector<float>& d = v.data;
    if (filter == "log") {
        if (!(sigma > 0)) throw InputError("--log-sigma", "must be positive");
        std::vector<std::size_t> starts;
        for (std::size_t i = 0; i < nx; ++i)
            for (std::size_t j = 0; j < ny; ++j) starts.push_back((i * ny + j) * nz);
        blur_axis(d, nz, sigma / hz, starts, 1);
        starts.clear();
        for (std::size_t i = 0; i < nx; ++i)
            for (std::size_t k = 0; k < nz; ++k) starts.push_back(i * ny * nz + k);
        blur_axis(d, ny, sigma / hy, starts, nz);
        starts.clear();
        for (std::size_t j = 0; j < ny; ++j)
            for (std::size_t k = 0; k < nz; ++k) starts.push_back(j * nz + k);
        blur_axis(d, nx, sigma / hx, starts, ny * nz);
        info["log_sigma"] = sigma;
    }
    std::vector<float> out(d.size());
    const double cx = nx > 1 ? 1 / (hx * hx) : 0, cy = ny > 1 ? 1 / (hy * hy) : 0, cz = nz > 1 ? 1 / (hz * hz) : 0;
    auto at = [&](long i, long j, long k) {
        i = std::clamp(i, 0L, long(nx) - 1);
        j = std::clamp(j, 0L, long(ny) - 1);
        k = std::clamp(k, 0L, long(nz) - 1);
        return static_cast<double>(d[(std::size_t(i) * ny + std::size_t(j)) * nz + std::size_t(k)]);
    };
    tbb::parallel_for(std::size_t(0), nx, [&](std::size_t ii) {
        long i = static_cast<long>(ii);
        for (long j = 0; j < long(ny); ++j)
            for (long k = 0; k < long(nz); ++k) {
                double c = at(i, j, k);
                double lap = cx * (at(i - 1, j, k) + at(i + 1, j, k) - 2 * c) +
                             cy * (at(i, j - 1, k) + at(i, j + 1, k) - 2 * c) +
                             cz * (at(i, j, k - 1) + at(i, j, k + 1) - 2 * c);
                out[(ii * ny + std::size_t(j)) * nz + std::size_t(k)] = static_cast<float>(std::max(-lap, 0.0));
            }
    });
    d.swap(out);
    info["filter"] = filter;
    info["filter_form"] = filter == "log" ? "max(0, -laplacian(gaussian(v, sigma))), 3D" : "max(0, -laplacian(v)), 3D";
}

}  // namespace nlos::recon

// The images `nlos recon --png / --exr` write (recon/recon_images.h, core/image.h): the EXR views and
// frames read back equal the projections written out here from the volume, value for value (EXR
// stores float32 losslessly), in the orientation of Python's Volume.views().
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>

#include "core/image.h"
#include "recon/recon_images.h"
#include "test_files.h"

using namespace nlos;

namespace {

Volume test_volume(std::size_t nt) {
    Volume v;
    v.x = {-0.1, 0.0, 0.1};
    v.y = {-0.05, 0.05};
    v.z = {0.5, 0.6, 0.7, 0.8};
    for (std::size_t f = 0; f < nt; ++f) v.t.push_back(0.01 * f);
    if (nt == 1) v.t.clear();
    v.data.resize(nt * 3 * 2 * 4);
    // Distinct magnitudes of both signs; one column far below the depth mask's 0.2 of the maximum.
    for (std::size_t i = 0; i < v.data.size(); ++i)
        v.data[i] = static_cast<float>(((i * 7919) % 23) - 11) * 0.125f + (i % 2 ? 0.01f : -0.02f);
    for (std::size_t f = 0; f < nt; ++f)
        for (std::size_t iz = 0; iz < 4; ++iz) v.data[f * 24 + (2 * 2 + 1) * 4 + iz] = 1e-3f * (iz + 1);
    return v;
}

std::vector<float> read(const std::string& path, std::size_t w, std::size_t h) {
    std::size_t rw = 0, rh = 0;
    std::vector<float> px = read_image(path, rw, rh);
    REQUIRE(rw == w);
    REQUIRE(rh == h);
    return px;
}

}  // namespace

TEST_CASE("EXR views and frames hold the volume's projections as floats", "[recon][images]") {
    test::ScratchDir dir("recon_images");
    for (std::size_t nt : {std::size_t(1), std::size_t(3)}) {
        Volume v = test_volume(nt);
        const std::size_t nx = 3, ny = 2, nz = 4, nvox = nx * ny * nz;
        const std::string prefix = dir.path() + "/v" + std::to_string(nt);
        std::vector<std::string> paths = recon::write_recon_images(v, "", prefix);
        CHECK(paths.size() == 4 + (nt > 1 ? nt : 0));
        // |data| summed over time, in the writer's order (frame by frame, float).
        auto mag = [&](std::size_t ix, std::size_t iy, std::size_t iz) {
            float s = 0;
            for (std::size_t f = 0; f < nt; ++f) s += std::abs(v.data[f * nvox + (ix * ny + iy) * nz + iz]);
            return s;
        };
        std::vector<float> front = read(prefix + "_front.exr", nx, ny), depth = read(prefix + "_depth.exr", nx, ny);
        float gmax = 0;
        for (std::size_t ix = 0; ix < nx; ++ix)
            for (std::size_t iy = 0; iy < ny; ++iy)
                for (std::size_t iz = 0; iz < nz; ++iz) gmax = std::max(gmax, mag(ix, iy, iz));
        std::size_t masked = 0;
        for (std::size_t ix = 0; ix < nx; ++ix)
            for (std::size_t iy = 0; iy < ny; ++iy) {
                float m = -1;
                std::size_t bz = 0;
                for (std::size_t iz = 0; iz < nz; ++iz)
                    if (mag(ix, iy, iz) > m) m = mag(ix, iy, iz), bz = iz;
                const std::size_t px =
                    (ny - 1 - iy) * nx + (nx - 1 - ix);  // seen from the wall: row 0 = largest y, column 0 = largest x
                CHECK(front[px] == m);
                if (m >= 0.2 * gmax) {
                    CHECK(depth[px] == static_cast<float>(v.z[bz]));  // metres
                } else {
                    CHECK(std::isnan(depth[px]));
                    ++masked;
                }
            }
        CHECK(masked == 1);
        std::vector<float> top = read(prefix + "_top.exr", nx, nz), side = read(prefix + "_side.exr", nz, ny);
        for (std::size_t ix = 0; ix < nx; ++ix)
            for (std::size_t iz = 0; iz < nz; ++iz)
                CHECK(top[(nz - 1 - iz) * nx + (nx - 1 - ix)] ==
                      std::max(mag(ix, 0, iz), mag(ix, 1, iz)));  // wall at the bottom
        for (std::size_t iy = 0; iy < ny; ++iy)
            for (std::size_t iz = 0; iz < nz; ++iz)
                CHECK(side[(ny - 1 - iy) * nz + iz] == std::max({mag(0, iy, iz), mag(1, iy, iz), mag(2, iy, iz)}));
        for (std::size_t f = 0; nt > 1 && f < nt; ++f) {  // frame f: its own front projection, unscaled
            char name[32];
            std::snprintf(name, sizeof name, "_frame%04zu.exr", f);
            std::vector<float> frame = read(prefix + name, nx, ny);
            for (std::size_t ix = 0; ix < nx; ++ix)
                for (std::size_t iy = 0; iy < ny; ++iy) {
                    float m = 0;
                    for (std::size_t iz = 0; iz < nz; ++iz)
                        m = std::max(m, std::abs(v.data[f * nvox + (ix * ny + iy) * nz + iz]));
                    CHECK(frame[(ny - 1 - iy) * nx + (nx - 1 - ix)] == m);
                }
        }
    }
}

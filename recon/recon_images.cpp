#include "recon/recon_images.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "core/image.h"

namespace nlos::recon {

namespace {

// Per frame, the front maximum projection of |P| as seen from the wall (ny x nx, top row = largest y,
// left column = largest x: core/image.h); gmax: their maximum.
std::vector<float> frame_projections(const Volume& v, float& gmax) {
    const std::size_t nx = v.nx(), ny = v.ny(), nz = v.nz(), nt = v.t.size(), nvox = v.voxels();
    std::vector<float> frames(nt * nx * ny, 0.0f);
    gmax = 0;
    for (std::size_t f = 0; f < nt; ++f)
        for (std::size_t ix = 0; ix < nx; ++ix)
            for (std::size_t iy = 0; iy < ny; ++iy) {
                float m = 0;
                const float* col = &v.data[f * nvox + (ix * ny + iy) * nz];
                for (std::size_t iz = 0; iz < nz; ++iz) m = std::max(m, std::abs(col[iz]));
                frames[(f * ny + (ny - 1 - iy)) * nx + (nx - 1 - ix)] = m;
                gmax = std::max(gmax, m);
            }
    return frames;
}

}  // namespace

std::vector<std::string> write_transient_frames(const std::string& prefix, const Volume& v) {
    if (v.t.empty()) throw InputError(prefix, "frames need a 4D (transient) volume");
    const std::size_t nx = v.nx(), ny = v.ny(), nt = v.t.size();
    float gmax = 0;
    const std::vector<float> frames = frame_projections(v, gmax);
    std::vector<std::string> paths;
    for (std::size_t f = 0; f < nt; ++f) {
        char name[32];
        std::snprintf(name, sizeof name, "_frame%04zu.exr", f);
        std::vector<float> img(frames.begin() + f * nx * ny, frames.begin() + (f + 1) * nx * ny);
        write_image(prefix + name, img, nx, ny);
        paths.push_back(prefix + name);
    }
    return paths;
}

std::vector<std::string> write_recon_images(const Volume& v, const std::string& png_prefix,
                                            const std::string& exr_prefix) {
    std::vector<std::string> paths;
    if (!png_prefix.empty()) {
        paths = write_volume_views(png_prefix, v);
        if (!v.t.empty()) paths.push_back(write_transient_movie(png_prefix, v));
    }
    if (!exr_prefix.empty()) {
        for (auto& p : write_volume_views(exr_prefix, v, 0.2, ViewFormat::Exr)) paths.push_back(p);
        if (!v.t.empty())
            for (auto& p : write_transient_frames(exr_prefix, v)) paths.push_back(p);
    }
    return paths;
}

std::string write_transient_movie(const std::string& prefix, const Volume& v, double fps) {
    if (v.t.empty()) throw InputError(prefix, "a movie needs a 4D (transient) volume");
    const std::size_t nx = v.nx(), ny = v.ny(), nt = v.t.size();
    float gmax = 0;
    const std::vector<float> frames = frame_projections(v, gmax);
    std::string path = prefix + "_movie.gif";
    write_animation(path, nx, ny, nt, fps, [&](std::size_t f, float* rgb) {
        for (std::size_t i = 0; i < nx * ny; ++i) {
            float a = gmax > 0 ? std::clamp(frames[f * nx * ny + i] / gmax, 0.0f, 1.0f) : 0.0f;
            rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = a;
        }
    });
    return path;
}

}  // namespace nlos::recon

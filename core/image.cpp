#include "core/image.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <utility>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image_plugin.h"
#include "core/plugin.h"

namespace nlos {

void write_image_file(const std::string& path, const std::function<void(const std::string& tmp)>& write) {
    AtomicOutput out(path);
    // OIIO picks the format from the extension: write the temporary under the same extension.
    TempFile tmp_file(out.temp_path() + std::filesystem::path(path).extension().string());
    const std::string tmp = tmp_file.path();
    write(tmp);
    std::error_code ec;
    std::filesystem::rename(tmp, out.temp_path(), ec);
    if (ec) throw Error(path + ": " + ec.message());
    tmp_file.release();
    out.commit();
}

namespace {

// The image plugin (nlos-image.so), opened on the first image written or read.
// `what`: the work that needs it ("writing <path>"), for the error if it cannot be opened.
const NlosImagePlugin& image_plugin(const std::string& path, const char* what = "writing ") {
#ifdef NLOS_IMAGE_PLUGIN_PATH
    const char* built = NLOS_IMAGE_PLUGIN_PATH;
#else
    const char* built = nullptr;
#endif
    auto entry = reinterpret_cast<const NlosImagePlugin* (*)()>(
        plugin_symbol("nlos-image.so", "NLOS_IMAGE_PLUGIN", built, "nlos_image_plugin", what + path));
    const NlosImagePlugin* p = entry();
    if (!p || p->abi != NLOS_IMAGE_PLUGIN_ABI)
        throw Error(path + ": the image plugin nlos-image.so is from another build of nlos");
    return *p;
}

// A plugin call's result as the exception core/image.h's functions throw.
void check(const NlosImagePlugin& p, int code, const std::string& path) {
    if (code == 1) throw InputError(path, p.last_error());
    if (code != 0) throw Error(p.last_error());
}

void write_plugin(const std::string& path, const std::vector<float>& px, std::size_t w, std::size_t h, int ch) {
    const NlosImagePlugin& p = image_plugin(path);
    write_image_file(path, [&](const std::string& tmp) {
        std::string ext = std::filesystem::path(path).extension().string();
        bool is_float = ext == ".exr" || ext == ".hdr" || ext == ".pfm";
        check(p, p.write(path.c_str(), tmp.c_str(), px.data(), w, h, ch, is_float ? 1 : 0), path);
    });
}

}  // namespace

void write_image(const std::string& path, const std::vector<float>& pixels, std::size_t width, std::size_t height,
                 bool normalize) {
    if (pixels.size() != width * height || width == 0 || height == 0) throw Error(path + ": image size mismatch");
    std::vector<float> px = pixels;
    std::string ext = std::filesystem::path(path).extension().string();
    bool is_float = ext == ".exr" || ext == ".hdr" || ext == ".pfm";
    if (normalize && !is_float) {
        float mx = 0;
        for (float v : px)
            if (std::isfinite(v)) mx = std::max(mx, v);
        for (float& v : px) v = (mx > 0 && std::isfinite(v)) ? std::clamp(v / mx, 0.0f, 1.0f) : 0.0f;
    }
    write_plugin(path, px, width, height, 1);
}

void write_image_rgb(const std::string& path, const std::vector<float>& rgb, std::size_t width, std::size_t height) {
    if (rgb.size() != 3 * width * height || width == 0 || height == 0) throw Error(path + ": image size mismatch");
    write_plugin(path, rgb, width, height, 3);
}

void front_projection(const Volume& v, std::vector<float>& maxv, std::vector<float>& depth) {
    std::size_t nx = v.nx(), ny = v.ny(), nz = v.nz(), nt = v.nt(), nvox = v.voxels();
    maxv.assign(nx * ny, 0.0f);
    depth.assign(nx * ny, 0.0f);
    for (std::size_t ix = 0; ix < nx; ++ix)
        for (std::size_t iy = 0; iy < ny; ++iy) {
            float best = -1;
            std::size_t bz = 0;
            for (std::size_t iz = 0; iz < nz; ++iz) {
                float s = 0;
                for (std::size_t it = 0; it < nt; ++it) s += std::abs(v.data[it * nvox + (ix * ny + iy) * nz + iz]);
                if (s > best) {
                    best = s;
                    bz = iz;
                }
            }
            maxv[ix * ny + iy] = best;
            depth[ix * ny + iy] = static_cast<float>(v.z[bz]);
        }
}

std::vector<float> read_image(const std::string& path, std::size_t& width, std::size_t& height) {
    const NlosImagePlugin& p = image_plugin(path, "reading ");
    struct Out {
        std::vector<float> px;
        std::size_t w = 0, h = 0;
    } out;
    auto alloc = [](void* ctx, std::size_t w, std::size_t h) {
        Out& o = *static_cast<Out*>(ctx);
        o.w = w;
        o.h = h;
        o.px.resize(w * h);
        return o.px.data();
    };
    check(p, p.read(path.c_str(), alloc, &out), path);
    width = out.w;
    height = out.h;
    return std::move(out.px);
}

void write_animation(const std::string& path, std::size_t width, std::size_t height, std::size_t frames, double fps,
                     const std::function<void(std::size_t frame, float* rgb)>& frame) {
    const NlosImagePlugin& p = image_plugin(path);
    write_image_file(path, [&](const std::string& tmp) {
        auto fill = [](void* ctx, std::size_t f, float* rgb) {
            (*static_cast<const std::function<void(std::size_t, float*)>*>(ctx))(f, rgb);
        };
        auto* ctx = const_cast<void*>(static_cast<const void*>(&frame));
        check(p,
              p.write_frames(path.c_str(), tmp.c_str(), width, height, frames, static_cast<int>(std::lround(fps)), fill,
                             ctx),
              path);
    });
}

std::vector<std::string> write_volume_views(const std::string& prefix, const Volume& v, double depth_threshold,
                                            ViewFormat format) {
    // A perspective volume's planes have their own lateral axes: view them on shared wall-frame axes.
    if (!lateral_scale(v).empty()) return write_volume_views(prefix, wall_frame(v), depth_threshold, format);
    const bool exr = format == ViewFormat::Exr;
    const std::string ext = exr ? ".exr" : ".png";
    std::size_t nx = v.nx(), ny = v.ny(), nz = v.nz(), nt = v.nt(), nvox = v.voxels();
    auto mag = [&](std::size_t ix, std::size_t iy, std::size_t iz) {
        float s = 0;
        for (std::size_t it = 0; it < nt; ++it) s += std::abs(v.data[it * nvox + (ix * ny + iy) * nz + iz]);
        return s;
    };
    std::vector<std::string> paths;
    // front: seen from the wall (the wall's normal n points at the viewer's back, y up): width = x
    // running right to left (left column = largest x), height = y (top row = largest y)
    std::vector<float> front, depth;
    front_projection(v, front, depth);
    std::vector<float> img(nx * ny), dimg(nx * ny);
    float gmax = *std::max_element(front.begin(), front.end());
    double zmin = v.z.front(), zmax = v.z.back();
    for (std::size_t ix = 0; ix < nx; ++ix)
        for (std::size_t iy = 0; iy < ny; ++iy) {
            const std::size_t row = ny - 1 - iy, col = nx - 1 - ix;
            img[row * nx + col] = front[ix * ny + iy];
            bool on = gmax > 0 && front[ix * ny + iy] >= depth_threshold * gmax;
            if (exr)  // metres, NaN where masked (as Volume.views() in Python)
                dimg[row * nx + col] = on ? depth[ix * ny + iy] : std::numeric_limits<float>::quiet_NaN();
            else  // near = bright, masked = black
                dimg[row * nx + col] =
                    on && zmax > zmin ? static_cast<float>(0.1 + 0.9 * (zmax - depth[ix * ny + iy]) / (zmax - zmin))
                                      : 0.0f;
        }
    write_image(prefix + "_front" + ext, img, nx, ny);
    paths.push_back(prefix + "_front" + ext);
    write_image(prefix + "_depth" + ext, dimg, nx, ny, false);
    paths.push_back(prefix + "_depth" + ext);
    // A maximum projection as a width x height image: pixel (col, row) = max over k of at(col, row, k).
    auto max_view = [&](const std::string& suffix, std::size_t width, std::size_t height, std::size_t depth, auto at) {
        std::vector<float> view(width * height, 0.0f);
        for (std::size_t row = 0; row < height; ++row)
            for (std::size_t col = 0; col < width; ++col) {
                float m = 0;
                for (std::size_t k = 0; k < depth; ++k) m = std::max(m, at(col, row, k));
                view[row * width + col] = m;
            }
        write_image(prefix + suffix, view, width, height);
        paths.push_back(prefix + suffix);
    };
    // top: seen from above, the wall along the bottom edge: width = x as in the front view (right to
    // left), height = z (bottom row = nearest the wall)
    max_view("_top" + ext, nx, nz, ny,
             [&](std::size_t col, std::size_t row, std::size_t iy) { return mag(nx - 1 - col, iy, nz - 1 - row); });
    // side: seen from the viewer's right (from -x, facing +x), the wall along the left edge: width = z
    // (left column = nearest the wall), height = y (top row = largest y)
    max_view("_side" + ext, nz, ny, nx,
             [&](std::size_t iz, std::size_t row, std::size_t ix) { return mag(ix, ny - 1 - row, iz); });
    return paths;
}

}  // namespace nlos

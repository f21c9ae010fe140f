#include "core/image.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "core/atomic_file.h"
#include "core/error.h"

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

static void write_oiio(const std::string& path, const std::vector<float>& px, std::size_t w, std::size_t h, int ch) {
    write_image_file(path, [&](const std::string& tmp) {
        auto img = OIIO::ImageOutput::create(path);
        if (!img) throw InputError(path, "no image writer for this file extension");
        std::string ext = std::filesystem::path(path).extension().string();
        bool is_float = ext == ".exr" || ext == ".hdr" || ext == ".pfm";
        OIIO::ImageSpec spec((int)w, (int)h, ch, is_float ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8);
        if (!img->open(tmp, spec)) throw InputError(path, "cannot write image: " + img->geterror());
        if (!img->write_image(OIIO::TypeDesc::FLOAT, px.data())) throw Error(path + ": cannot write image");
        img->close();
    });
}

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
    write_oiio(path, px, width, height, 1);
}

void write_image_rgb(const std::string& path, const std::vector<float>& rgb, std::size_t width, std::size_t height) {
    if (rgb.size() != 3 * width * height || width == 0 || height == 0) throw Error(path + ": image size mismatch");
    write_oiio(path, rgb, width, height, 3);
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
    auto in = OIIO::ImageInput::open(path);
    if (!in) throw InputError(path, "cannot read image: " + OIIO::geterror());
    const OIIO::ImageSpec& spec = in->spec();
    width = static_cast<std::size_t>(spec.width);
    height = static_cast<std::size_t>(spec.height);
    std::vector<float> px(width * height);
    if (!in->read_image(0, 0, 0, 1, OIIO::TypeDesc::FLOAT, px.data()))  // channel 0 of subimage 0
        throw InputError(path, "cannot read image: " + in->geterror());
    in->close();
    return px;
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

// nlos-image.so: core/image_plugin.h's writers and reader through OpenImageIO. Opened by
// core/image.cpp when an image is first written or read, so that the OpenImageIO chain (codecs,
// OpenCV, ffmpeg, ...) is loaded only by runs that need it.
#include <OpenImageIO/imageio.h>

#include <string>
#include <vector>

#include "core/image_plugin.h"

namespace {

thread_local std::string last;

// OpenImageIO's own thread pool, one thread: these images are small and written whole, and a pool
// of OpenImageIO's threads still alive when the process exits made LeakSanitizer's tracer crash
// ("Tracer caught signal 11") in `nlos recon --png` under scripts/test.sh --sanitize. The bytes
// written do not depend on it.
const bool one_thread = OIIO::attribute("threads", 1);

int fail(int code, const std::string& message) {
    last = message;
    return code;
}

int write(const char* path, const char* tmp, const float* px, std::size_t w, std::size_t h, int ch, int is_float) {
    auto img = OIIO::ImageOutput::create(path);
    if (!img) return fail(1, "no image writer for this file extension");
    OIIO::ImageSpec spec((int)w, (int)h, ch, is_float ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8);
    if (!img->open(tmp, spec)) return fail(1, "cannot write image: " + img->geterror());
    if (!img->write_image(OIIO::TypeDesc::FLOAT, px)) return fail(2, std::string(path) + ": cannot write image");
    img->close();
    return 0;
}

int write_frames(const char* path, const char* tmp, std::size_t nx, std::size_t ny, std::size_t nt, int fps,
                 void (*frame)(void*, std::size_t, float*), void* ctx) {
    const std::string p = path;
    auto img = OIIO::ImageOutput::create(path);
    if (!img) return fail(2, p + ": OpenImageIO has no GIF writer here");
    std::vector<OIIO::ImageSpec> specs(
        nt, OIIO::ImageSpec(static_cast<int>(nx), static_cast<int>(ny), 3, OIIO::TypeDesc::UINT8));
    int rate[2] = {fps, 1};
    for (auto& s : specs) {
        s.attribute("FramesPerSecond", OIIO::TypeRational, rate);
        s.attribute("oiio:LoopCount", 0);
    }
    if (!img->open(tmp, static_cast<int>(nt), specs.data())) return fail(2, p + ": " + img->geterror());
    std::vector<float> rgb(3 * nx * ny);
    for (std::size_t f = 0; f < nt; ++f) {
        if (f > 0 && !img->open(tmp, specs[f], OIIO::ImageOutput::AppendSubimage))
            return fail(2, p + ": " + img->geterror());
        frame(ctx, f, rgb.data());
        if (!img->write_image(OIIO::TypeDesc::FLOAT, rgb.data())) return fail(2, p + ": " + img->geterror());
    }
    img->close();
    return 0;
}

int read(const char* path, float* (*alloc)(void*, std::size_t, std::size_t), void* ctx) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) return fail(1, "cannot read image: " + OIIO::geterror());
    const OIIO::ImageSpec& spec = in->spec();
    float* px = alloc(ctx, static_cast<std::size_t>(spec.width), static_cast<std::size_t>(spec.height));
    if (!in->read_image(0, 0, 0, 1, OIIO::TypeDesc::FLOAT, px))  // channel 0 of subimage 0
        return fail(1, "cannot read image: " + in->geterror());
    in->close();
    return 0;
}

const char* last_error() { return last.c_str(); }

const NlosImagePlugin plugin = {NLOS_IMAGE_PLUGIN_ABI, write, write_frames, read, last_error};

}  // namespace

extern "C" __attribute__((visibility("default"))) const NlosImagePlugin* nlos_image_plugin() { return &plugin; }

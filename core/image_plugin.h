// The interface of the image plugin (nlos-image.so, core/plugins/image_oiio.cpp): the writers and
// the reader of core/image.h, through OpenImageIO, which picks the format from the file name's
// extension. A C interface, so that the plugin needs none of the library's code.
#pragma once
#include <cstddef>

extern "C" {

#define NLOS_IMAGE_PLUGIN_ABI 1

// Every function returns 0 when done; 1 for InputError(path, last_error()); 2 for Error(last_error()).
struct NlosImagePlugin {
    int abi;  // NLOS_IMAGE_PLUGIN_ABI
    // Writes w x h pixels of `channels` interleaved floats at `tmp`, in the format that `path`'s
    // extension names: 32-bit floats if is_float, else 8 bits (values in [0, 1]).
    int (*write)(const char* path, const char* tmp, const float* px, std::size_t w, std::size_t h, int channels,
                 int is_float);
    // Writes an animation of n RGB frames (8 bits) at `fps`, looping, at `tmp` in the format of
    // `path`'s extension (GIF); frame(ctx, f, rgb) fills frame f's 3 w h floats in [0, 1].
    int (*write_frames)(const char* path, const char* tmp, std::size_t w, std::size_t h, std::size_t n, int fps,
                        void (*frame)(void* ctx, std::size_t f, float* rgb), void* ctx);
    // Reads the first channel of `path`'s first subimage as floats into alloc(ctx, w, h) (w h floats).
    int (*read)(const char* path, float* (*alloc)(void* ctx, std::size_t w, std::size_t h), void* ctx);
    // The message of the last failure on this thread.
    const char* (*last_error)();
};

// The plugin's entry point.
const NlosImagePlugin* nlos_image_plugin();
}

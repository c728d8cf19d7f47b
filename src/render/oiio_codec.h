#pragma once
// The image codec's C interface (implemented with OpenImageIO in oiio_codec.cpp). Both
// functions return 0 on success, or non-zero with a message in `error` (always terminated).

#include <cstddef>

extern "C" {

/// Writes `rgb` (width x height x 3 floats, rows top to bottom) to `tmpPath` in the format
/// that `path`'s extension names (8-bit, or half floats for OpenEXR).
int smurf_oiio_write(const char* path, const char* tmpPath, int width, int height, const float* rgb,
                     char* error, std::size_t errorSize);

/// Reads `path`: calls `allocate(context, width, height)` for the caller's width x height x 3
/// float buffer (nullptr refuses the size) and fills it with the first three channels.
typedef float* (*smurf_oiio_allocate)(void* context, int width, int height);
int smurf_oiio_read(const char* path, void* context, smurf_oiio_allocate allocate, char* error,
                    std::size_t errorSize);
}

// Image files through OpenImageIO, behind a C interface (see oiio_codec.h). In the shared
// build this file is its own module, libsmurf_oiio.so, which libsmurf_render loads on the first
// image it reads or writes: OpenImageIO brings about 260 shared libraries with it (OpenCV,
// FFmpeg, DCMTK, GStreamer, ...), and loading them took 0.5 s at the start of every program
// linked with smurf, whether it touched an image or not.

#include "oiio_codec.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

namespace {

int fail(const std::string& message, char* error, std::size_t errorSize) {
  if (errorSize > 0) {
    const std::size_t n = std::min(message.size(), errorSize - 1);
    std::memcpy(error, message.data(), n);
    error[n] = '\0';
  }
  return 1;
}

}  // namespace

extern "C" int smurf_oiio_write(const char* path, const char* tmpPath, int width, int height,
                                const float* rgb, char* error, std::size_t errorSize) {
  try {
    auto out = OIIO::ImageOutput::create(path);
    if (!out) {
      return fail("no image format for the extension '" + std::filesystem::path(path).extension().string() + "' (" +
                      OIIO::geterror() + ")",
                  error, errorSize);
    }
    const bool isFloat = out->format_name() == std::string("openexr");
    OIIO::ImageSpec spec(width, height, 3, isFloat ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::UINT8);
    std::vector<float> pixels(rgb, rgb + std::size_t(width) * std::size_t(height) * 3);
    if (!isFloat) {
      for (float& v : pixels) v = std::clamp(v, 0.0f, 1.0f);
    }
    bool ok = out->open(tmpPath, spec) && out->write_image(OIIO::TypeDesc::FLOAT, pixels.data());
    std::string message = ok ? "" : out->geterror();
    ok = out->close() && ok;
    if (!ok) return fail(message.empty() ? out->geterror() : message, error, errorSize);
    return 0;
  } catch (const std::exception& e) {
    return fail(e.what(), error, errorSize);
  }
}

extern "C" int smurf_oiio_read(const char* path, void* context, smurf_oiio_allocate allocate,
                               char* error, std::size_t errorSize) {
  try {
    auto in = OIIO::ImageInput::open(path);
    if (!in) return fail(OIIO::geterror(), error, errorSize);
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.nchannels < 3) {
      return fail("expected at least 3 channels (RGB), got " + std::to_string(spec.nchannels), error, errorSize);
    }
    std::vector<float> all(std::size_t(spec.width) * spec.height * spec.nchannels);
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, all.data())) {
      return fail(in->geterror(), error, errorSize);
    }
    float* rgb = allocate(context, spec.width, spec.height);
    if (!rgb) return fail("the image size is not accepted", error, errorSize);
    for (std::size_t i = 0, n = std::size_t(spec.width) * spec.height; i < n; ++i) {
      for (int c = 0; c < 3; ++c) rgb[3 * i + c] = all[i * spec.nchannels + c];
    }
    return 0;
  } catch (const std::exception& e) {
    return fail(e.what(), error, errorSize);
  }
}

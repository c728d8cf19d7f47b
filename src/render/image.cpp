#include "smurf/render/image.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <atomic>
#include <system_error>
#include <unistd.h>

#include "../core/atomic_write.h"
#include "../core/large_arrays.h"
#include "../core/module_loader.h"
#include "oiio_codec.h"
#include "png_writer.h"
#include "smurf/core/error.h"

namespace smurf {

Image::Image(int width, int height, const Vec3& fill) : width_(width), height_(height) {
  if (width < 1 || height < 1 || width > 32768 || height > 32768) {
    throw InvalidArgument("Image: size must be between 1x1 and 32768x32768, got " +
                          std::to_string(width) + "x" + std::to_string(height));
  }
  // On huge pages where possible: a 1024^2 picture is 12 MB, whose 4 KiB pages took 30 ms to
  // fault in on this project's test machine, a quarter of a mesh's whole 1-thread render.
  detail::reserveLarge(data_, std::size_t(width) * height * 3);
  data_.resize(std::size_t(width) * height * 3);
  for (std::size_t i = 0; i < data_.size(); i += 3) {
    data_[i] = float(fill.x);
    data_[i + 1] = float(fill.y);
    data_[i + 2] = float(fill.z);
  }
}

Vec3 Image::at(int x, int y) const {
  const std::size_t i = (std::size_t(y) * width_ + x) * 3;
  return Vec3(data_[i], data_[i + 1], data_[i + 2]);
}

void Image::set(int x, int y, const Vec3& rgb) {
  const std::size_t i = (std::size_t(y) * width_ + x) * 3;
  data_[i] = float(rgb.x);
  data_[i + 1] = float(rgb.y);
  data_[i + 2] = float(rgb.z);
}

void Image::paste(const Image& other, int x, int y) {
  for (int j = 0; j < other.height(); ++j) {
    for (int i = 0; i < other.width(); ++i) {
      if (x + i >= 0 && x + i < width_ && y + j >= 0 && y + j < height_) set(x + i, y + j, other.at(i, j));
    }
  }
}

void Image::blend(int x, int y, const Vec3& rgb, double alpha) {
  if (x < 0 || y < 0 || x >= width_ || y >= height_ || !(alpha > 0.0)) return;
  alpha = std::min(alpha, 1.0);
  set(x, y, at(x, y) * (1.0 - alpha) + rgb * alpha);
}

void Image::drawLine(double x0, double y0, double x1, double y1, const Vec3& rgb, double width) {
  const double len = std::hypot(x1 - x0, y1 - y0);
  const int n = std::max(1, int(std::ceil(len * 4.0)));
  const double r = 0.5 * width;
  for (int s = 0; s <= n; ++s) {
    const double f = double(s) / n;
    const double x = x0 + f * (x1 - x0), y = y0 + f * (y1 - y0);
    // Coverage of the pixels around the sample by a disc of radius r (approximated by a tent).
    for (int py = int(std::floor(y - r - 0.5)); py <= int(std::ceil(y + r + 0.5)); ++py) {
      for (int px = int(std::floor(x - r - 0.5)); px <= int(std::ceil(x + r + 0.5)); ++px) {
        const double d = std::hypot(px + 0.5 - x, py + 0.5 - y);
        const double cover = std::clamp(r + 0.5 - d, 0.0, 1.0);
        blend(px, py, rgb, cover * 0.35);
      }
    }
  }
}

namespace {

// The codec's entry points: in the shared build from the module libsmurf_oiio.so next to
// libsmurf_render (loaded on first use; see oiio_codec.cpp for why), in a static build linked in.
struct Codec {
  decltype(&smurf_oiio_write) write = nullptr;
  decltype(&smurf_oiio_read) read = nullptr;
};

const Codec& codec(const std::string& where) {
#ifdef SMURF_IMAGE_MODULE
  static const detail::ModuleEntries module = detail::loadModuleBeside(
      reinterpret_cast<const void*>(&writeImage), SMURF_IMAGE_MODULE, "the image module", {"smurf_oiio_write", "smurf_oiio_read"});
  if (!module.loaded()) throw FileError(where + ": " + module.error);
  static const Codec loaded{reinterpret_cast<decltype(&smurf_oiio_write)>(module.entry[0]),
                            reinterpret_cast<decltype(&smurf_oiio_read)>(module.entry[1])};
  return loaded;
#else
  (void)where;
  static const Codec linked{&smurf_oiio_write, &smurf_oiio_read};
  return linked;
#endif
}

}  // namespace

void writeImage(const Image& image, const std::filesystem::path& path) {
  const std::string where = "writing image '" + path.string() + "'";
  std::string ext = path.extension().string();
  for (char& ch : ext) ch = char(std::tolower(static_cast<unsigned char>(ch)));
  if (ext == ".png") {  // smurf's own writer: no image module to load (png_writer.h)
    detail::writeAtomically(path, where, [&](const std::filesystem::path& tmp, std::string& error) {
      return detail::writePng(tmp, image.width(), image.height(), image.data().data(), error);
    });
    return;
  }
  const Codec& c = codec(where);
  detail::writeAtomically(path, where, [&](const std::filesystem::path& tmp, std::string& error) {
    char message[512];
    if (c.write(path.c_str(), tmp.c_str(), image.width(), image.height(), image.data().data(), message,
                sizeof message) == 0) {
      return true;
    }
    error = message;
    return false;
  });
}

Image readImage(const std::filesystem::path& path) {
  const std::string where = "reading image '" + path.string() + "'";
  const Codec& c = codec(where);
  struct Pixels {
    int width = 0, height = 0;
    std::vector<float> rgb;
  } pixels;
  const auto allocate = [](void* context, int width, int height) -> float* {
    auto* p = static_cast<Pixels*>(context);
    if (width < 1 || height < 1 || width > 32768 || height > 32768) return nullptr;
    p->width = width;
    p->height = height;
    p->rgb.assign(std::size_t(width) * std::size_t(height) * 3, 0.0f);
    return p->rgb.data();
  };
  char message[512];
  if (c.read(path.c_str(), &pixels, allocate, message, sizeof message) != 0) throw FileError(where + ": " + message);
  Image image(pixels.width, pixels.height);
  for (int y = 0; y < pixels.height; ++y) {
    for (int x = 0; x < pixels.width; ++x) {
      const float* p = &pixels.rgb[(std::size_t(y) * pixels.width + x) * 3];
      image.set(x, y, Vec3(p[0], p[1], p[2]));
    }
  }
  return image;
}

}  // namespace smurf

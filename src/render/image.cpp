#include "smurf/render/image.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <atomic>
#include <system_error>
#include <unistd.h>

#include "../core/atomic_write.h"
#include "smurf/core/error.h"

namespace smurf {

Image::Image(int width, int height, const Vec3& fill) : width_(width), height_(height) {
  if (width < 1 || height < 1 || width > 32768 || height > 32768) {
    throw InvalidArgument("Image: size must be between 1x1 and 32768x32768, got " +
                          std::to_string(width) + "x" + std::to_string(height));
  }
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

void writeImage(const Image& image, const std::filesystem::path& path) {
  const std::string where = "writing image '" + path.string() + "'";
  auto out = OIIO::ImageOutput::create(path.string());
  if (!out) {
    throw FileError(where + ": no image format for the extension '" +
                    path.extension().string() + "' (" + OIIO::geterror() + ")");
  }
  const bool isFloat = out->format_name() == std::string("openexr");
  OIIO::ImageSpec spec(image.width(), image.height(), 3,
                       isFloat ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::UINT8);
  std::vector<float> pixels = image.data();
  if (!isFloat) {
    for (float& v : pixels) v = std::clamp(v, 0.0f, 1.0f);
  }
  detail::writeAtomically(path, where, [&](const std::filesystem::path& tmp, std::string& error) {
    bool ok = out->open(tmp.string(), spec) && out->write_image(OIIO::TypeDesc::FLOAT, pixels.data());
    if (!ok) error = out->geterror();
    ok = out->close() && ok;
    out.reset();
    return ok;
  });
}

Image readImage(const std::filesystem::path& path) {
  const std::string where = "reading image '" + path.string() + "'";
  auto in = OIIO::ImageInput::open(path.string());
  if (!in) throw FileError(where + ": " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.nchannels < 3) {
    throw FileError(where + ": expected at least 3 channels (RGB), got " +
                    std::to_string(spec.nchannels));
  }
  Image image(spec.width, spec.height);
  std::vector<float> all(std::size_t(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, all.data())) {
    throw FileError(where + ": " + in->geterror());
  }
  for (int y = 0; y < spec.height; ++y) {
    for (int x = 0; x < spec.width; ++x) {
      const float* p = &all[(std::size_t(y) * spec.width + x) * spec.nchannels];
      image.set(x, y, Vec3(p[0], p[1], p[2]));
    }
  }
  return image;
}

}  // namespace smurf

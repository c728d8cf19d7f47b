#pragma once
// Tone checks on a sphere of radius R at the origin (tests of line art's tone): the ink of a
// rasterised picture, 16 x 16 tile by tile, against a target computed from the closed-form
// normal.

#include <cmath>
#include <functional>

#include "smurf/smurf.h"

namespace smurf::testing {

struct SphereTone {
  double meanError = 0.0;  // mean absolute (ink - target) over tiles
  double bias = 0.0;       // mean signed
  int tiles = 0;           // tiles lying wholly on the sphere
  double highlightInk = 0.0;  // mean ink of the pixels whose darkness is below `highlight`
  int highlightPixels = 0;
};

// Tiles wholly on the sphere (shrunk to 0.97 R^2 so that they stay on a mesh of it); each
// pixel's darkness is 1 - max(0, n . light) of the exact sphere, its target target(darkness).
inline SphereTone sphereTone(const Camera& camera, double R, const Vec3& light, const Image& image,
                             const std::function<double(double)>& target, double highlight = 0.0) {
  SphereTone t;
  for (int ty = 0; ty + 16 <= camera.height(); ty += 16) {
    for (int tx = 0; tx + 16 <= camera.width(); tx += 16) {
      double want = 0.0, ink = 0.0, lightInk = 0.0;
      int lightPixels = 0;
      bool inside = true;
      for (int y = ty; y < ty + 16 && inside; ++y) {
        for (int x = tx; x < tx + 16; ++x) {
          const Ray r = camera.ray(x + 0.5, y + 0.5);
          const double b = glm::dot(r.origin, r.direction), c = glm::dot(r.origin, r.origin) - 0.97 * R * R;
          if (b * b - c <= 0.0) {
            inside = false;
            break;
          }
          const Vec3 n = glm::normalize(r.at(-b - std::sqrt(b * b - c)));
          const double dark = 1.0 - std::max(0.0, glm::dot(n, light));
          want += target(dark);
          ink += 1.0 - image.at(x, y).x;
          if (dark < highlight) {
            lightInk += 1.0 - image.at(x, y).x;
            ++lightPixels;
          }
        }
      }
      if (!inside) continue;
      t.meanError += std::fabs(ink - want) / 256.0;
      t.bias += (ink - want) / 256.0;
      t.highlightInk += lightInk;
      t.highlightPixels += lightPixels;
      ++t.tiles;
    }
  }
  if (t.tiles > 0) {
    t.meanError /= t.tiles;
    t.bias /= t.tiles;
  }
  if (t.highlightPixels > 0) t.highlightInk /= t.highlightPixels;
  return t;
}

}  // namespace smurf::testing

#include "../core/large_arrays.h"
#include "../core/thread_leases.h"
#include "smurf/render/renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "smurf/core/error.h"
#include "smurf/render/colormap.h"
#include "parallel_tiles.h"

namespace smurf {

RenderMode parseRenderMode(const std::string& name) {
  if (name == "contour") return RenderMode::Contour;
  if (name == "shaded") return RenderMode::Shaded;
  if (name == "curvature") return RenderMode::Curvature;
  if (name == "transparent") return RenderMode::Transparent;
  throw InvalidArgument("unknown render mode '" + name +
                        "'; use contour, shaded, curvature or transparent");
}

CurvatureMeasure parseCurvatureMeasure(const std::string& name) {
  if (name == "gaussian") return CurvatureMeasure::Gaussian;
  if (name == "mean") return CurvatureMeasure::Mean;
  throw InvalidArgument("unknown curvature measure '" + name + "'; use gaussian or mean");
}

namespace {

// Diffuse factor in [0, 1] of a surface with normal n seen along ray direction d.
double diffuse(const RenderOptions& o, const Vec3& n, const Vec3& d) {
  if (!isFinite(n)) return 0.0;  // an undefined normal (a singular point) reflects nothing
  if (o.lights.empty()) return std::fabs(glm::dot(d, n));
  double sum = 0.0;
  for (const Light& l : o.lights) sum += l.intensity * std::fabs(glm::dot(glm::normalize(l.direction), n));
  return std::min(1.0, sum);
}

double layerOpacity(const Material& m, const SmurfPoint& p) {
  double a = m.opacity;
  if (m.modulation != OpacityModulation::None) {
    const Curvature k = p.curvature();
    if (m.modulation == OpacityModulation::MaxAbsCurvature) {
      a *= std::min(1.0, std::max(std::fabs(k.k1), std::fabs(k.k2)) / m.curvatureScale);
    } else {
      const double d = k.k1 - k.k2;
      a *= d > 0.0 ? std::fabs(2.0 / 3.14159265358979323846 * std::atan((k.k1 + k.k2) / d)) : 1.0;
    }
  }
  return std::clamp(a, 0.0, 1.0);
}

// Front-to-back compositing of every hit along the ray (the surface's hit list of the ray).
Vec3 composite(const Smurf& surface, const Ray& ray, const HitList& hits, const RenderOptions& o) {
  static const Material fallback{};
  Vec3 color(0.0);
  double alpha = 0.0;
  for (std::size_t i = 0; i < hits.size() && alpha < 0.999; ++i) {
    const SmurfPoint p = surface.point(hits, i);
    const Material& m = o.materials.empty()
                            ? fallback
                            : o.materials[std::min<std::size_t>(hits[i].member, o.materials.size() - 1)];
    const double a = layerOpacity(m, p);
    const double shade = 0.2 + 0.8 * diffuse(o, p.normal(), ray.direction);
    color += (1.0 - alpha) * a * shade * m.color;
    alpha += (1.0 - alpha) * a;
  }
  return color + (1.0 - alpha) * o.background;
}

// shade(x, y, ray, answer) for every pixel of the camera's picture, where the answers are
// cast(lease, rays, answers): a tile's rays as one batch (Smurf::firstHits or hitLists),
// ordered in blocks of 4 x 4 pixels, so that a mesh traverses a block as one coherent packet.
// The answers are the one-ray queries', so the picture is.
template <class Answer, class Cast, class Shade>
void forTiles(const detail::ThreadLeases& leases, const Camera& camera, const Cast& cast, const Shade& shade,
              const ParallelOptions& parallel) {
  detail::parallelForTiles(
      camera.width(), camera.height(),
      [&](int x0, int y0, int x1, int y1) {
        thread_local std::vector<Ray> rays;
        thread_local std::vector<std::array<int, 2>> pixels;
        thread_local std::vector<Answer> answers;
        rays.clear();
        pixels.clear();
        for (int by = y0; by < y1; by += 4) {
          for (int bx = x0; bx < x1; bx += 4) {
            for (int y = by; y < std::min(by + 4, y1); ++y) {
              for (int x = bx; x < std::min(bx + 4, x1); ++x) {
                rays.push_back(camera.ray(x + 0.5, y + 0.5));
                pixels.push_back({x, y});
              }
            }
          }
        }
        answers.resize(rays.size());
        struct Release {  // no reference to the surface outlives the tile, thrown out of or not
          std::vector<Answer>& answers;
          ~Release() { answers.assign(answers.size(), Answer{}); }
        } release{answers};
        cast(leases.local(), rays, answers);
        for (std::size_t i = 0; i < rays.size(); ++i) shade(pixels[i][0], pixels[i][1], rays[i], answers[i]);
      },
      parallel);
}

// forTiles with first hits.
template <class Shade>
void forFirstHits(const detail::ThreadLeases& leases, const Camera& camera, const Shade& shade,
                  const ParallelOptions& parallel) {
  forTiles<std::optional<SmurfPoint>>(
      leases, camera,
      [](const SurfaceLease& lease, const std::vector<Ray>& rays, std::vector<std::optional<SmurfPoint>>& out) {
        lease.firstHits(rays, out);
      },
      shade, parallel);
}

}  // namespace

Image render(const Smurf& surface, const Camera& camera, const RenderOptions& options) {
  const int w = camera.width(), h = camera.height();
  Image image(w, h, options.background);
  for (const Light& l : options.lights) {
    if (!isFinite(l.direction) || glm::length(l.direction) == 0.0 || !(l.intensity >= 0.0)) {
      throw InvalidArgument("render: a light needs a finite non-zero direction and an intensity >= 0");
    }
  }
  for (const Material& m : options.materials) {
    if (!(m.opacity >= 0.0 && m.opacity <= 1.0) || !(m.curvatureScale > 0.0)) {
      throw InvalidArgument("render: a material's opacity must lie in [0, 1] and its "
                            "curvatureScale be positive");
    }
  }
  const detail::ThreadLeases leases(surface);
  if (options.mode == RenderMode::Transparent) {
    forTiles<HitList>(
        leases, camera,
        [](const SurfaceLease& lease, const std::vector<Ray>& rays, std::vector<HitList>& out) { lease.hitLists(rays, out); },
        [&](int x, int y, const Ray& ray, const HitList& hits) {
          image.set(x, y, composite(leases.local().surface(), ray, hits, options));
        },
        options.parallel);
    return image;
  }
  if (options.mode != RenderMode::Curvature) {
    forFirstHits(
        leases, camera, [&](int x, int y, const Ray& ray, const std::optional<SmurfPoint>& p) {
          if (!p) return;
          const double c = std::fabs(glm::dot(ray.direction, p->normal()));
          if (options.mode == RenderMode::Contour) {
            // SMURF Fig. 9: value 1 - (-dir . n) near the silhouette, drawn as ink on paper.
            const double v = c < options.contourThreshold ? 1.0 - c : 0.0;
            image.set(x, y, (options.colorOf ? options.colorOf(*p) : options.background) * (1.0 - v));
          } else {
            const Vec3 color = options.colorOf ? options.colorOf(*p) : options.surfaceColor;
            image.set(x, y, color * (0.15 + 0.85 * diffuse(options, p->normal(), ray.direction)));
          }
        },
        options.parallel);
    return image;
  }

  // Curvature: values first, then the colour scale from their spread.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> value, shade;
  detail::reserveLarge(value, std::size_t(w) * h);
  detail::reserveLarge(shade, std::size_t(w) * h);
  value.assign(std::size_t(w) * h, nan);
  shade.assign(std::size_t(w) * h, 0.0);
  forFirstHits(
      leases, camera, [&](int x, int y, const Ray& ray, const std::optional<SmurfPoint>& p) {
        if (!p) return;
        const Curvature k = p->curvature();
        const std::size_t i = std::size_t(y) * w + x;
        value[i] = options.measure == CurvatureMeasure::Gaussian ? k.gaussian() : k.mean();
        shade[i] = std::fabs(glm::dot(ray.direction, p->normal()));
      },
      options.parallel);
  double limit = options.curvatureLimit;
  if (!(limit > 0.0)) {
    std::vector<double> mags;
    for (double v : value) {
      if (std::isfinite(v)) mags.push_back(std::fabs(v));
    }
    if (!mags.empty()) {
      const std::size_t k = std::min(mags.size() - 1, std::size_t(0.98 * mags.size()));
      std::nth_element(mags.begin(), mags.begin() + k, mags.end());
      limit = mags[k];
    }
    if (!(limit > 0.0)) limit = 1.0;  // a flat or empty view
  }
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t i = std::size_t(y) * w + x;
      if (std::isnan(value[i])) continue;
      image.set(x, y, divergingColor(value[i] / limit) * (0.55 + 0.45 * shade[i]));
    }
  }
  if (options.legend) {
    drawDivergingLegend(image, limit,
                        options.measure == CurvatureMeasure::Gaussian ? "gaussian curvature"
                                                                      : "mean curvature");
  }
  return image;
}

}  // namespace smurf

// Tone matching (see tone.h).

#include "tone.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "../core/random.h"
#include "../core/thread_leases.h"
#include "hatching.h"
#include "ink_raster.h"
#include "polyline.h"
#include "smurf/core/error.h"

namespace smurf::detail {

namespace {

// Every other pixel along each axis, and the last one.
std::vector<int> latticeOf(int n) {
  std::vector<int> c;
  for (int i = 0; i < n; i += 2) c.push_back(i);
  if (c.back() != n - 1) c.push_back(n - 1);
  return c;
}

}  // namespace

ToneTarget toneTarget(const Smurf& surface, const Camera& camera, const LineArtOptions& o, bool twoSided, bool exact) {
  ToneTarget out;
  const int W = out.width = camera.width(), H = out.height = camera.height();
  out.darkness.assign(std::size_t(W) * H, 0.0);
  out.depth.assign(std::size_t(W) * H, std::numeric_limits<double>::infinity());
  out.facing.assign(std::size_t(W) * H, 0.0);
  ParallelOptions po;
  po.threads = o.threads;
  const detail::ThreadLeases leases(surface);
  // The pixel's tone from the surface normal n seen along the pixel's ray.
  auto shade = [&](int x, int y, const Vec3& dir, double t, const Vec3& n) {
    const std::size_t i = std::size_t(y) * W + x;
    out.depth[i] = t;
    const Vec3 toEye = -dir;
    const double facing = twoSided ? std::fabs(glm::dot(n, toEye)) : glm::dot(n, toEye);
    if (facing <= o.seeds.backfaceThreshold) return;
    out.facing[i] = facing;
    out.darkness[i] = darkness(n, toEye, o, facing, twoSided);
  };
  auto cast = [&](int x, int y) {
    const Ray ray = camera.ray(x + 0.5, y + 0.5);
    ToneTarget::Seen s;
    const auto p = leases.local().firstHit(ray);
    if (!p) return s;
    s.hit = true;
    s.t = p->hit().t;
    s.p = p->position();
    s.member = p->hit().member;
    out.depth[std::size_t(y) * W + x] = s.t;
    if (!p->normalDefined()) return s;  // a singular point has no tone
    s.defined = true;
    s.n = p->normal();
    s.facing = std::fabs(glm::dot(s.n, ray.direction));
    shade(x, y, ray.direction, s.t, s.n);
    return s;
  };
  if (exact) {
    parallelForPixels(W, H, [&](int x, int y) { cast(x, y); }, po);
    return out;
  }
  // A ray every other pixel along both axes first (and the last column and row). A pixel
  // between four of them that see one smooth sheet squarely (one member, normals within 11
  // degrees of each other, depths within 1%, each facing the eye within 78 degrees) takes their
  // bilinear depth and normal, shaded along its own ray; a pixel between four misses sees the
  // background (as the outlines' grid, features under two pixels may fall between); any other
  // pixel casts its own ray.
  out.columns = latticeOf(W);
  out.rows = latticeOf(H);
  const std::vector<int>& X = out.columns;
  const std::vector<int>& Y = out.rows;
  const std::size_t nX = X.size();
  std::vector<ToneTarget::Seen>& lattice = out.lattice;
  lattice.resize(nX * Y.size());
  parallelForPixels(int(nX), int(Y.size()), [&](int i, int j) { lattice[std::size_t(j) * nX + i] = cast(X[i], Y[j]); }, po);
  constexpr double kCloseNormals = 0.98, kDepthSpread = 0.01, kSquare = 0.2;
  parallelForPixels(W, H, [&](int x, int y) {
    if ((x % 2 == 0 || x == W - 1) && (y % 2 == 0 || y == H - 1)) return;  // on the lattice
    const int i = std::min(x / 2, int(nX) - 2), j = std::min(y / 2, int(Y.size()) - 2);
    const ToneTarget::Seen* c[4] = {&lattice[std::size_t(j) * nX + i], &lattice[std::size_t(j) * nX + i + 1],
                        &lattice[std::size_t(j + 1) * nX + i], &lattice[std::size_t(j + 1) * nX + i + 1]};
    if (!c[0]->hit && !c[1]->hit && !c[2]->hit && !c[3]->hit) return;  // background
    bool smooth = true;
    double tMin = c[0]->t, tMax = c[0]->t;
    for (int a = 0; a < 4 && smooth; ++a) {
      smooth = c[a]->defined && c[a]->member == c[0]->member && c[a]->facing > kSquare;
      tMin = std::min(tMin, c[a]->t), tMax = std::max(tMax, c[a]->t);
      for (int b = 0; b < a && smooth; ++b) smooth = glm::dot(c[a]->n, c[b]->n) >= kCloseNormals;
    }
    if (!smooth || tMax - tMin > kDepthSpread * tMin) {
      cast(x, y);
      return;
    }
    const double fx = double(x - X[i]) / (X[i + 1] - X[i]), fy = double(y - Y[j]) / (Y[j + 1] - Y[j]);
    const double w[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
    double t = 0.0;
    Vec3 n(0.0);
    for (int a = 0; a < 4; ++a) {
      t += w[a] * c[a]->t;
      n += w[a] * c[a]->n;
    }
    shade(x, y, camera.ray(x + 0.5, y + 0.5).direction, t, glm::normalize(n));
  }, po);
  return out;
}

// Tone matching: the picture's target ink per pixel is the darkness of the surface seen there
// (0 where no surface is seen, or only a culled back face). Hatching candidates are taken in
// a shuffled order and each is drawn only along the runs of points where the ink already on
// the paper, averaged over a small window, is below the target averaged over the same
// window; runs shorter than the shortest stroke kept are dropped. Outlines go first, so
// that the hatching makes up only what they leave.
void matchTone(const Smurf& surface, const Camera& camera, const LineArtOptions& o, bool twoSided,
               double strokeLength, std::vector<Stroke>& strokes) {
  const int W = camera.width(), H = camera.height();
  const std::vector<double> target = toneTarget(surface, camera, o, twoSided).darkness;
  // Window means of the target from its summed-area table.
  std::vector<double> sat(std::size_t(W + 1) * (H + 1), 0.0);
  for (int y = 0; y < H; ++y) {
    for (int x = 0; x < W; ++x) {
      sat[std::size_t(y + 1) * (W + 1) + x + 1] = target[std::size_t(y) * W + x] + sat[std::size_t(y) * (W + 1) + x + 1] +
                                                  sat[std::size_t(y + 1) * (W + 1) + x] - sat[std::size_t(y) * (W + 1) + x];
    }
  }
  const int R = o.tone.window;
  auto meanTarget = [&](double px, double py) {
    const int cx = int(std::floor(px)), cy = int(std::floor(py));
    const int x0 = std::clamp(cx - R, 0, W), x1 = std::clamp(cx + R + 1, 0, W);
    const int y0 = std::clamp(cy - R, 0, H), y1 = std::clamp(cy + R + 1, 0, H);
    if (x1 <= x0 || y1 <= y0) return 0.0;
    const double sum = sat[std::size_t(y1) * (W + 1) + x1] - sat[std::size_t(y0) * (W + 1) + x1] -
                       sat[std::size_t(y1) * (W + 1) + x0] + sat[std::size_t(y0) * (W + 1) + x0];
    return sum / double((x1 - x0) * (y1 - y0));
  };
  detail::InkRaster ink(W, H);
  std::vector<Stroke> out;
  std::vector<std::size_t> hatching;
  for (std::size_t i = 0; i < strokes.size(); ++i) {
    if (strokes[i].kind != StrokeKind::Hatching) {
      ink.draw(strokes[i].points, o.pen.widthPixels * kindWidth(strokes[i].kind));
    } else {
      hatching.push_back(i);
    }
  }
  detail::SplitMix64 rng(o.seeds.randomSeed ^ 0x746f6e65ull);  // "tone"
  for (std::size_t i = hatching.size(); i > 1; --i) {  // Fisher-Yates
    std::swap(hatching[i - 1], hatching[std::size_t(rng.uniform() * double(i))]);
  }
  // The shortest run kept: the paper's truncation, in pixels at the stroke's depth.
  auto pixelLength = [](const Stroke& st) { return detail::polylineLength(st.points); };
  for (std::size_t i : hatching) {
    const Stroke& st = strokes[i];
    const double worldLength = [&] {
      double l = 0.0;
      for (std::size_t k = 1; k < st.world.size(); ++k) l += glm::length(st.world[k] - st.world[k - 1]);
      return l;
    }();
    const double shortest = worldLength > 0.0 ? o.hatching.minFraction * strokeLength * pixelLength(st) / worldLength : 0.0;
    Stroke run{StrokeKind::Hatching, {}, {}, {}};
    auto flush = [&] {
      if (run.points.size() >= 2 && pixelLength(run) >= std::max(1.0, shortest)) {
        ink.draw(run.points, o.pen.widthPixels, run.widths.empty() ? nullptr : &run.widths);
        out.push_back(run);
      }
      run.points.clear();
      run.world.clear();
      run.widths.clear();
    };
    for (std::size_t k = 0; k < st.points.size(); ++k) {
      const auto [x, y] = st.points[k];
      // Drawn where a stroke through the window brings its ink closer to the target: the
      // ink is below it by more than half of what one stroke adds (width / window side).
      if (ink.meanInk(x, y, R) + 0.5 * o.pen.widthPixels / (2 * R + 1) < meanTarget(x, y)) {
        run.points.push_back(st.points[k]);
        run.world.push_back(st.world[k]);
        if (!st.widths.empty()) run.widths.push_back(st.widths[k]);
      } else {
        flush();
      }
    }
    flush();
  }
  for (Stroke& st : strokes) {
    if (st.kind != StrokeKind::Hatching) out.push_back(std::move(st));
  }
  strokes = std::move(out);
}

}  // namespace smurf::detail

namespace smurf {

ToneError toneError(const Smurf& surface, const Camera& camera, const std::vector<Stroke>& strokes,
                    const LineArtOptions& o, int tile) {
  if (tile < 1) throw InvalidArgument("toneError: the tile size must be at least 1 pixel, got " + std::to_string(tile));
  checkLineArtOptions(o);
  // The target as line art shades it: meshes one-sided, every other surface two-sided.
  const detail::ToneTarget target = detail::toneTarget(surface, camera, o, surface.asMesh() == nullptr, true);
  const Image ink = rasterize(strokes, camera.width(), camera.height(), o.pen.widthPixels);
  const bool curve = o.tone.placement == HatchPlacement::EvenTone;
  const int W = camera.width(), H = camera.height();
  ToneError e;
  for (int ty = 0; ty + tile <= H; ty += tile) {
    for (int tx = 0; tx + tile <= W; tx += tile) {
      double want = 0.0, have = 0.0;
      bool whole = true;
      for (int y = ty; y < ty + tile && whole; ++y) {
        for (int x = tx; x < tx + tile; ++x) {
          const std::size_t i = std::size_t(y) * W + x;
          if (!std::isfinite(target.depth[i])) {
            whole = false;
            break;
          }
          want += curve ? toneCurve(target.darkness[i], o.tone.even) : target.darkness[i];
          have += 1.0 - ink.at(x, y).x;
        }
      }
      if (!whole) continue;
      want /= double(tile) * tile;
      have /= double(tile) * tile;
      e.meanAbsolute += std::fabs(have - want);
      e.bias += have - want;
      ++e.tiles;
      const int bin = std::clamp(int(want * 10.0), 0, 9);
      ++e.binTiles[bin];
      e.binInk[bin] += have;
      e.binTarget[bin] += want;
    }
  }
  if (e.tiles > 0) {
    e.meanAbsolute /= e.tiles;
    e.bias /= e.tiles;
  }
  for (int b = 0; b < 10; ++b) {
    if (e.binTiles[b] > 0) {
      e.binInk[b] /= e.binTiles[b];
      e.binTarget[b] /= e.binTiles[b];
    }
  }
  return e;
}

}  // namespace smurf

// Line art's two paths (see line_art.h): seeds, the mesh path and the generic path, strokes
// from precomputed candidates, rasterising. The stages they share live beside this file:
// visibility (visibility.h), hatching placement (hatching.h), tone matching (tone.h), the
// SVG writer (svg_writer.cpp).

#include "smurf/npr/line_art.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <functional>
#include <limits>
#include <optional>

#include "../core/parallel_chunks.h"
#include "../core/random.h"
#include "../core/thread_leases.h"
#include "even_tone.h"
#include "hatching.h"
#include "ink_raster.h"
#include "merge.h"
#include "mesh_contours.h"
#include "outlines.h"
#include "polyline.h"
#include "smurf/core/error.h"
#include "tone.h"
#include "visibility.h"

namespace smurf {

using namespace detail;  // the stages: visibility.h, hatching.h, tone.h

void checkLineArtOptions(const LineArtOptions& o) {
  auto require = [](bool ok, const char* field, const char* range, double value) {
    if (!ok) {
      throw InvalidArgument(std::string("LineArtOptions::") + field + " must be " + range + ", got " + std::to_string(value));
    }
  };
  require(o.hatching.strokeLength >= 0.0, "hatching.strokeLength", ">= 0", o.hatching.strokeLength);
  require(o.outlines.suggestiveThreshold >= 0.0 && std::isfinite(o.outlines.suggestiveThreshold),
          "outlines.suggestiveThreshold", "finite and >= 0", o.outlines.suggestiveThreshold);
  require(o.outlines.joinGap >= 0.0 && o.outlines.joinGap <= 100.0, "outlines.joinGap", "in [0, 100] (pixels)",
          o.outlines.joinGap);
  require(o.outlines.minLength >= 0.0, "outlines.minLength", ">= 0 (pixels)", o.outlines.minLength);
  require(o.outlines.minLoopLength >= 0.0, "outlines.minLoopLength", ">= 0 (pixels)", o.outlines.minLoopLength);
  require(o.tone.silhouetteWeight >= 0.0 && o.tone.silhouetteWeight <= 1.0, "tone.silhouetteWeight", "in [0, 1]", o.tone.silhouetteWeight);
  require(o.hatching.minFraction >= 0.0 && o.hatching.minFraction < 1.0, "hatching.minFraction", "in [0, 1)", o.hatching.minFraction);
  require(isFinite(o.tone.light), "tone.light", "finite", o.tone.light.x + o.tone.light.y + o.tone.light.z);
  require(o.seeds.separation >= 0.0, "seeds.separation", ">= 0", o.seeds.separation);
  require(o.pen.widthPixels > 0.0, "pen.widthPixels", "positive", o.pen.widthPixels);
  require(o.tone.window >= 0 && o.tone.window <= 64, "tone.window", "in [0, 64]", o.tone.window);
  require(o.seeds.curvatureThreshold >= 0.0, "seeds.curvatureThreshold", ">= 0", o.seeds.curvatureThreshold);
  require(o.seeds.curvatureBoost >= 1.0 && o.seeds.curvatureBoost <= 100.0, "seeds.curvatureBoost", "in [1, 100]", o.seeds.curvatureBoost);
  require(o.seeds.distanceFalloff >= 0.0 && o.seeds.distanceFalloff <= 4.0, "seeds.distanceFalloff", "in [0, 4]", o.seeds.distanceFalloff);
  require(o.pen.taper >= 0.0 && o.pen.taper <= 1.0, "pen.taper", "in [0, 1]", o.pen.taper);
  require(o.hatching.minAnisotropy >= 0.0 && o.hatching.minAnisotropy < 1.0, "hatching.minAnisotropy", "in [0, 1)",
          o.hatching.minAnisotropy);
  require(o.hatching.drawSmoothing >= -1 && o.hatching.drawSmoothing <= 1000, "hatching.drawSmoothing",
          "-1 (from the view) or 0 to 1000 passes", o.hatching.drawSmoothing);
  require(o.hatching.maxTurning > 0.0, "hatching.maxTurning", "positive (degrees; infinite: no limit)",
          o.hatching.maxTurning);
  // EvenTone's options when it is asked for (a wide pen without --tone needs no spacing).
  if (o.tone.placement == HatchPlacement::EvenTone) {
    const EvenToneOptions& e = o.tone.even;
    require(e.white >= 0.0 && e.white < 1.0, "tone.even.white", "in [0, 1)", e.white);
    require(e.ceiling > 0.0 && e.ceiling <= 1.0, "tone.even.ceiling", "in (0, 1]", e.ceiling);
    require(e.minSpacing >= o.pen.widthPixels && e.minSpacing <= 1000.0, "tone.even.minSpacing",
            "at least the pen's width and at most 1000 (pixels)", e.minSpacing);
    require(e.maxSpacing >= e.minSpacing && e.maxSpacing <= 1000.0, "tone.even.maxSpacing",
            "at least minSpacing and at most 1000 (pixels)", e.maxSpacing);
    require(e.seedFactor >= e.testFactor && e.seedFactor <= 4.0, "tone.even.seedFactor", "in [testFactor, 4]", e.seedFactor);
    require(e.testFactor > 0.0 && e.testFactor <= 1.0, "tone.even.testFactor", "in (0, 1]", e.testFactor);
    require(e.minFacing >= 0.0 && e.minFacing < 1.0, "tone.even.minFacing", "in [0, 1)", e.minFacing);
    require(e.minPixels >= 0.0 && e.minPixels <= e.maxPixels, "tone.even.minPixels", "in [0, maxPixels]", e.minPixels);
    require(e.maxPixels > 0.0 && e.maxPixels <= 1e5, "tone.even.maxPixels", "in (0, 1e5]", e.maxPixels);
    require(e.stepPixels >= 0.1 && e.stepPixels <= 100.0, "tone.even.stepPixels", "in [0.1, 100]", e.stepPixels);
  }
  require(o.hatching.fieldScale <= 1000.0, "hatching.fieldScale", "at most 1000 (pixels; < 0: automatic)",
          o.hatching.fieldScale);
}

namespace {

// The tolerance of the generic path's Smurf::step calls: a stroke's step of a few pixels ends
// within 1e-5 of its length, far below what a pen draws, at an eighth of the default's cost
// on a CT iso-surface (4 against 30 us for a 2-pixel step on the CT head, B-spline).
constexpr double kStrokeStepTolerance = 1e-5;

// The seeds by area with the curvature-thresholded increase (view-independent).
std::vector<SurfaceSample> surfaceSeeds(const PolySmurf& mesh, const LineArtOptions& o) {
  const auto& m = mesh.mesh();
  std::vector<SurfaceSample> seeds;
  if (o.seeds.curvatureThreshold > 0.0) {
    const MeshCurvature& k = mesh.curvature();
    const double diagonal = mesh.bounds().diagonal();
    std::vector<double> weight(m.triangles.size(), 1.0);
    double area = 0.0, weighted = 0.0;
    for (std::size_t f = 0; f < m.triangles.size(); ++f) {
      double kmax = 0.0;
      for (std::uint32_t v : m.triangles[f]) {
        if (k.defined[v]) kmax = std::max({kmax, std::fabs(k.curvature[v].k1), std::fabs(k.curvature[v].k2)});
      }
      if (kmax * diagonal > o.seeds.curvatureThreshold) weight[f] = o.seeds.curvatureBoost;
      const auto& t = m.triangles[f];
      const double a = glm::length(glm::cross(m.positions[t[1]] - m.positions[t[0]], m.positions[t[2]] - m.positions[t[0]]));
      area += a;
      weighted += a * weight[f];
    }
    // The boost adds seeds: the unboosted triangles keep the density `o.seeds.count` gives them.
    const auto count = std::size_t(std::llround(double(o.seeds.count) * (area > 0.0 ? weighted / area : 1.0)));
    seeds = seedPoints(mesh, count, o.seeds.maxPerFace, o.seeds.randomSeed, weight);
  } else {
    seeds = seedPoints(mesh, o.seeds.count, o.seeds.maxPerFace, o.seeds.randomSeed);
  }
  return seeds;
}

// The distance falloff's decision for each of the seeds at `positions`, in order.
std::vector<char> keptByDistance(const Smurf& surface, const std::vector<Vec3>& positions, const Camera& camera,
                                 const LineArtOptions& o) {
  std::vector<char> keep(positions.size(), 1);
  if (!(o.seeds.distanceFalloff > 0.0)) return keep;
  const double d0 = glm::length(surface.bounds().center() - camera.eye());
  detail::SplitMix64 rng(o.seeds.randomSeed ^ 0x64697374ull);  // "dist"
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const double p = std::pow(d0 / glm::length(positions[i] - camera.eye()), 2.0 * o.seeds.distanceFalloff);
    keep[i] = rng.uniform() < p;
  }
  return keep;
}

}  // namespace

std::vector<SurfaceSample> lineArtSeeds(const PolySmurf& mesh, const Camera& camera, const LineArtOptions& o) {
  checkLineArtOptions(o);
  std::vector<SurfaceSample> seeds = surfaceSeeds(mesh, o);
  std::vector<Vec3> positions;
  for (const SurfaceSample& q : seeds) positions.push_back(q.position);
  const std::vector<char> keep = keptByDistance(mesh, positions, camera, o);
  std::size_t n = 0;
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    if (keep[i]) seeds[n++] = seeds[i];
  }
  seeds.resize(n);
  return seeds;
}

namespace {

// The mesh path's outlines: silhouettes (smooth, or the edges where a front- and a back-facing
// face meet), suggestive contours and boundary edges as their own strokes, their visible runs
// joined where they continue one another and short ones left out (detail::finishOutlines).
std::vector<Stroke> meshOutlines(const PolySmurf& mesh, const MeshCurvature& field, const Camera& camera,
                                 const LineArtOptions& o, const Hatcher& hatcher) {
  const auto& m = mesh.mesh();
  const MeshTopology& topo = mesh.topology();
  std::vector<std::pair<std::uint32_t, std::uint32_t>> silhouette, boundary;
  auto front = [&](std::uint32_t f) {
    const auto& t = m.triangles[f];
    const Vec3 c = (m.positions[t[0]] + m.positions[t[1]] + m.positions[t[2]]) / 3.0;
    return glm::dot(mesh.faceNormal(f), camera.eye() - c) > 0.0;
  };
  const bool edgeSilhouettes = o.outlines.silhouettes && !o.outlines.smoothSilhouettes;
  for (std::uint32_t f = 0; f < m.triangles.size(); ++f) {
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t a = m.triangles[f][e], b = m.triangles[f][(e + 1) % 3];
      const std::uint32_t g = topo.across(f, e);
      if (g == MeshTopology::kNone) {
        if (o.outlines.boundaries && topo.boundary(a) && topo.boundary(b)) boundary.emplace_back(a, b);
      } else if (edgeSilhouettes && f < g && front(f) != front(g)) {
        silhouette.emplace_back(a, b);
      }
    }
  }
  std::vector<std::pair<detail::ContourLine, StrokeKind>> lines;
  for (const auto& [edges, kind] : {std::pair{&silhouette, StrokeKind::Silhouette}, std::pair{&boundary, StrokeKind::Boundary}}) {
    for (const auto& c : detail::chainEdges(*edges)) {
      detail::ContourLine line;
      for (std::uint32_t v : c) line.points.push_back(m.positions[v]);
      lines.emplace_back(std::move(line), kind);
    }
  }
  if (o.outlines.silhouettes && o.outlines.smoothSilhouettes) {
    for (auto& line : detail::smoothSilhouettes(mesh, camera)) lines.emplace_back(std::move(line), StrokeKind::Silhouette);
  }
  if (o.outlines.suggestive) {
    for (auto& line : detail::suggestiveContours(mesh, field, camera, o.outlines.suggestiveThreshold)) {
      lines.emplace_back(std::move(line), StrokeKind::Suggestive);
    }
  }
  std::vector<Stroke> runs;
  for (const auto& [line, kind] : lines) {
    visibleRuns(camera, hatcher.visibility(), line.points, kind, runs, nullptr, line.probes.empty() ? nullptr : &line.probes);
  }
  detail::finishOutlines(runs, o.outlines);
  return runs;
}

// The mesh path's end: the outlines after the hatching, then tone matching when asked.
void finishMesh(const PolySmurf& mesh, const Camera& camera, const LineArtOptions& o, const Hatcher& hatcher,
                std::vector<Stroke>& out, std::vector<Stroke> outlines) {
  out.insert(out.end(), std::make_move_iterator(outlines.begin()), std::make_move_iterator(outlines.end()));
  if (o.tone.placement == HatchPlacement::ToneMatching) matchTone(mesh, camera, o, false, hatcher.strokeLength(), out);
}

// The world length of a pixel at the distance of the bounds' centre.
double worldPerPixel(const Smurf& surface, const Camera& camera) {
  const double d = glm::length(surface.bounds().center() - camera.eye());
  const double cx = 0.5 * camera.width(), cy = 0.5 * camera.height();
  return glm::length(camera.ray(cx + 1.0, cy).at(d) - camera.ray(cx, cy).at(d));
}

// The scale of the drawing in world length: hatching.fieldScale pixels (or its default: twice
// the spacing of seeds.count strokes over the picture, EvenTone's widest spacing)
// back-projected at the distance of the bounds' centre.
double drawingScale(const Smurf& surface, const Camera& camera, const LineArtOptions& o) {
  const double perPixel = worldPerPixel(surface, camera);
  const double spacing = std::sqrt(double(camera.width()) * camera.height() / double(std::max<std::size_t>(o.seeds.count, 1)));
  double pixels = 2.0 * spacing;
  if (o.hatching.fieldScale >= 0.0) {
    pixels = o.hatching.fieldScale;
  } else if (o.tone.placement == HatchPlacement::EvenTone) {
    pixels = o.tone.even.maxSpacing;
  }
  return pixels * perPixel;
}

// The field the mesh path's strokes follow: the mesh's own smoothed at the drawing's scale;
// empty for scale 0 (the mesh's own field itself, not a copy).
std::optional<MeshCurvature> drawingField(const PolySmurf& mesh, const Camera& camera, const LineArtOptions& o) {
  if (o.hatching.fieldScale == 0.0) return std::nullopt;
  return smoothCurvature(mesh.mesh(), mesh.topology(), mesh.curvature(), drawingScale(mesh, camera, o));
}

// The mesh's vertex positions after `passes` of Taubin's smoothing (a step of lambda towards
// the mean of each vertex's neighbours, then one of mu away from it, per pass; lambda 0.5,
// mu -0.53: a low-pass filter that does not shrink the shape); empty for 0 passes. Boundary
// vertices move along with the rest.
std::vector<Vec3> smoothedPositions(const PolySmurf& mesh, int passes) {
  if (passes <= 0) return {};
  const MeshTopology& t = mesh.topology();
  std::vector<Vec3> p = mesh.mesh().positions, next(p.size());
  for (int pass = 0; pass < 2 * passes; ++pass) {
    const double step = pass % 2 == 0 ? 0.5 : -0.53;
    detail::parallelChunks(p.size(), 4096, 0, [&](std::size_t begin, std::size_t end) {
      for (std::size_t v = begin; v < end; ++v) {
        const auto ring = t.ring(std::uint32_t(v));
        if (ring.empty()) {
          next[v] = p[v];
          continue;
        }
        Vec3 mean(0.0);
        for (std::uint32_t w : ring) mean += p[w];
        mean /= double(ring.size());
        next[v] = p[v] + step * (mean - p[v]);
      }
    });
    std::swap(p, next);
  }
  return p;
}

// HatchingOptions::drawSmoothing's passes for this view: as given, or (< 0) as many as carry
// Taubin's filter about kDrawSmoothingPixels across the picture, (that length over the mean
// edge length)^2 (a pass diffuses about one edge), at most 20; none for a mesh whose edges
// are that long in the picture.
constexpr double kDrawSmoothingPixels = 20.0;
int drawPasses(const PolySmurf& mesh, const Camera& camera, const LineArtOptions& o) {
  if (o.hatching.drawSmoothing >= 0) return o.hatching.drawSmoothing;
  const auto& m = mesh.mesh();
  double total = 0.0;
  for (const auto& t : m.triangles) {
    for (int k = 0; k < 3; ++k) total += glm::length(m.positions[t[(k + 1) % 3]] - m.positions[t[k]]);
  }
  const double edge = m.triangles.empty() ? 0.0 : total / (3.0 * double(m.triangles.size()));
  if (!(edge > 0.0)) return 0;
  const double r = kDrawSmoothingPixels * worldPerPixel(mesh, camera) / edge;
  return int(std::min(20.0, r * r));
}

// The points of a line traced on `mesh`, each at its face's barycentric coordinates on the
// copy of the mesh whose vertices are `copy`.
std::vector<Vec3> onCopy(const PolySmurf& mesh, const std::vector<Vec3>& copy, const std::vector<Vec3>& points,
                         const std::vector<std::uint32_t>& faces) {
  const auto& m = mesh.mesh();
  std::vector<Vec3> out(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& tri = m.triangles[faces[i]];
    const Vec3 &a = m.positions[tri[0]], &b = m.positions[tri[1]], &c = m.positions[tri[2]];
    // Barycentric coordinates of the point in its face's plane (least squares).
    const Vec3 e1 = b - a, e2 = c - a, r = points[i] - a;
    const double d11 = glm::dot(e1, e1), d12 = glm::dot(e1, e2), d22 = glm::dot(e2, e2);
    const double r1 = glm::dot(r, e1), r2 = glm::dot(r, e2), det = d11 * d22 - d12 * d12;
    const double u = det > 0.0 ? (d22 * r1 - d12 * r2) / det : 0.0, v = det > 0.0 ? (d11 * r2 - d12 * r1) / det : 0.0;
    out[i] = copy[tri[0]] + u * (copy[tri[1]] - copy[tri[0]]) + v * (copy[tri[2]] - copy[tri[0]]);
  }
  return out;
}

// The mesh path of lineArt: seeds by area on the faces, lines of curvature traced across
// triangles on the mesh's curvature field at the scale of the drawing (Rossl & Kobbelt,
// Sect. 3); tone-driven hatching is traced and drawn on a smoothed copy of the mesh
// (HatchingOptions::drawSmoothing).
std::vector<Stroke> meshLineArt(const PolySmurf& mesh, const Camera& camera, const LineArtOptions& o) {
  checkLineArtOptions(o);
  const auto& m = mesh.mesh();
  // As on the generic path (genericLineArt), the field with the tone target, then the
  // hatching with the outlines.
  std::optional<MeshCurvature> smoothed;
  std::optional<ToneTarget> target;
  detail::parallelInvoke(
      o.threads, [&] { smoothed = drawingField(mesh, camera, o); },
      [&] {
        if (o.tone.placement == HatchPlacement::EvenTone) target = toneTarget(mesh, camera, o, false);
      });
  const MeshCurvature& k = smoothed ? *smoothed : mesh.curvature();
  Hatcher hatcher(mesh, camera, o);
  // The smoothed copy strokes are traced and drawn on (tone-driven hatching), with its own
  // field at the drawing's scale.
  std::shared_ptr<PolySmurf> copy;
  std::optional<MeshCurvature> copyField;
  const int passes = o.tone.placement == HatchPlacement::EvenTone ? drawPasses(mesh, camera, o) : 0;
  if (passes > 0) {
    TriangleMesh tm;
    tm.positions = smoothedPositions(mesh, passes);
    tm.triangles = m.triangles;
    PolyOptions po;
    po.bvhQuality = BvhQuality::Low;
    copy = PolySmurf::fromValidatedMesh(std::move(tm), mesh.report(), mesh.name() + " smoothed", po);
    copyField = drawingField(*copy, camera, o);
  }
  const std::vector<SurfaceSample> seeds = lineArtSeeds(mesh, camera, o);
  // One seed's hatching; `traced`, when given, collects the max-direction lines it drew.
  auto hatchAt = [&](const SurfaceSample& s, std::vector<Stroke>& strokes, std::vector<CurvatureLine>* traced) {
    const Vec3 n = mesh.faceNormal(s.face);
    const Vec3 toEye = glm::normalize(camera.eye() - s.position);
    const double facing = glm::dot(n, toEye);
    if (facing <= o.seeds.backfaceThreshold) return;
    const Curvature& kv = k.curvature[m.triangles[s.face][0]];
    hatcher.hatch(s.position, darkness(n, toEye, o, facing, false), kv.dir1, kv.dir2,
                  [&](const Vec3& heading, CurvatureLineOptions lo) {
                    lo.field = &k;
                    CurvatureLine line = traceCurvatureLine(mesh, s.face, s.position, heading, lo);
                    if (traced && lo.family == LineFamily::Max) traced->push_back(line);
                    return line.points;
                  }, strokes);
  };
  std::vector<Stroke> out, outlines;
  auto drawHatching = [&] {
    if (o.tone.placement == HatchPlacement::EvenTone) {
      out = evenToneHatching(camera, o, *target, hatcher, HalfTracing::OneThread,
                             [&](double x, double y) -> std::optional<ToneSeed> {
        const Ray ray = camera.ray(x, y);
        const auto h = mesh.firstHit(ray);
        if (!h) return std::nullopt;
        const std::uint32_t face = h->hit().primitive;
        if (glm::dot(mesh.faceNormal(face), -ray.direction) <= o.seeds.backfaceThreshold) return std::nullopt;
        if (copy) {  // traced on the copy from the same face and barycentric coordinates
          const MeshCurvature& kc = copyField ? *copyField : copy->curvature();
          const Curvature& kv = kc.curvature[m.triangles[face][0]];
          const Vec3 from = onCopy(mesh, copy->mesh().positions, {h->position()}, {face})[0];
          return ToneSeed{h->position(), {kv.dir1, kv.dir2}, [&mesh, &copy, &kc, face, from](const Vec3& heading, CurvatureLineOptions lo) {
                            lo.field = &kc;
                            CurvatureLine line = traceCurvatureLine(*copy, face, from, heading, lo);
                            std::vector<Vec3> onMesh = onCopy(*copy, mesh.mesh().positions, line.points, line.faces);
                            return TracedHalf{std::move(onMesh), std::move(line.points)};
                          }};
        }
        const Curvature& kv = k.curvature[m.triangles[face][0]];
        const Vec3 at = h->position();
        return ToneSeed{at, {kv.dir1, kv.dir2}, [&mesh, &k, face, at](const Vec3& heading, CurvatureLineOptions lo) {
                          lo.field = &k;
                          return TracedHalf{traceCurvatureLine(mesh, face, at, heading, lo).points, {}};
                        }};
      });
    } else if (o.seeds.separation > 0.0) {
      // Evenly spaced (Jobard & Lefer): new lines start one separation to either side of the
      // lines already drawn, every separation along them (the offset point brought onto the
      // surface by a short ray against the normal); the random seeds only start regions no
      // line has reached yet.
      const double d = o.seeds.separation;
      std::deque<SurfaceSample> offsets;
      std::size_t next = 0;
      detail::ProgressBar progress(o.progress, "smurf lineart", long(seeds.size()));
      bool fresh = false;
      while (const std::optional<SurfaceSample> s = nextSeed(offsets, seeds, next, &fresh)) {
        if (fresh) progress.add(1);
        std::vector<CurvatureLine> traced;
        hatchAt(*s, out, &traced);
        for (const CurvatureLine& line : traced) {
          double since = d;  // arc length since the last offset seed
          for (std::size_t i = 0; i + 1 < line.points.size(); ++i) {
            const Vec3 t = line.points[i + 1] - line.points[i];
            since += glm::length(t);
            if (since < d || !(glm::length(t) > 0.0)) continue;
            since = 0.0;
            const Vec3 nf = mesh.faceNormal(line.faces[i]);
            const Vec3 side = glm::cross(nf, t);
            if (!(glm::length(side) > 0.0)) continue;
            for (double sign : {1.0, -1.0}) {
              const Vec3 q = line.points[i] + sign * d * glm::normalize(side);
              if (const auto h = mesh.firstHit(Ray{q + d * nf, -nf, 0.0, 2.0 * d})) {
                offsets.push_back({h->hit().primitive, h->position()});
              }
            }
          }
        }
      }
    } else {
      out = forEachSeed(seeds.size(), o, [&](std::size_t i, std::vector<Stroke>& strokes) { hatchAt(seeds[i], strokes, nullptr); });
    }
  };
  detail::parallelInvoke(o.threads, drawHatching, [&] { outlines = meshOutlines(mesh, k, camera, o, hatcher); });
  finishMesh(mesh, camera, o, hatcher, out, std::move(outlines));
  return out;
}

// The generic path: hatching from `count` seeds (seedAt(i): the i-th seed point, or none),
// then outlines and tone matching. Work that does not wait on each other runs side by side:
// the curvature field at the drawing's scale with the tone target, then the outlines with the
// hatching (whose strokes follow one another); the strokes are those of one after the other.
std::vector<Stroke> genericLineArt(const Smurf& surface, const Camera& camera, const LineArtOptions& o,
                                   std::size_t count, const std::function<std::optional<SmurfPoint>(std::size_t)>& seedAt) {
  checkLineArtOptions(o);
  Hatcher hatcher(surface, camera, o);
  const double step = hatcher.strokeLength() / 16.0;
  const bool even = o.tone.placement == HatchPlacement::EvenTone;
  // The curvature strokes follow: the surface's at the drawing's scale where it has one.
  CurvatureField field;
  // Tone-driven hatching's target; its lattice of rays is the outlines' search grid too.
  std::optional<ToneTarget> target;
  detail::parallelInvoke(
      o.threads,
      [&] {
        if (o.hatching.fieldScale != 0.0) field = surface.curvatureAtScale(drawingScale(surface, camera, o));
      },
      [&] {
        if (even) target = toneTarget(surface, camera, o, true);
      });
  auto curvatureAt = [&](const SmurfPoint& p) { return field ? field(p) : p.curvature(); };
  std::vector<Stroke> out, outlines;
  auto drawHatching = [&] {
    if (even) {
      const double cx = 0.5 * camera.width(), cy = 0.5 * camera.height();
      const double pixelAngle = glm::length(camera.ray(cx + 1.0, cy).direction - camera.ray(cx, cy).direction);
      // The seed points (and the points each half of a stroke makes from them) count their
      // references on a lease, not on the surface's own block, which the two halves' queries
      // already share (CT head, 2 threads: 1.30-1.40 s against 1.48-1.50 without).
      const detail::ThreadLeases leases(surface);
      out = evenToneHatching(camera, o, *target, hatcher, HalfTracing::TwoThreads,
                             [&](double x, double y) -> std::optional<ToneSeed> {
        const Ray ray = camera.ray(x, y);
        const auto p = leases.local().firstHit(ray);
        if (!p || !p->normalDefined()) return std::nullopt;  // no hatching from a singular point
        if (std::fabs(glm::dot(p->normal(), ray.direction)) <= o.seeds.backfaceThreshold) return std::nullopt;
        const Curvature k = curvatureAt(*p);
        const double h = o.tone.even.stepPixels * pixelAngle * p->hit().t;
        return ToneSeed{p->position(), {k.dir1, k.dir2}, [&surface, &field, at = *p, h](const Vec3& heading, CurvatureLineOptions lo) {
                          lo.throughUmbilics = true;
                          lo.curvature = field;
                          lo.stepTolerance = kStrokeStepTolerance;
                          const SmurfPoint start = at;  // the two halves run on two threads: a copy each
                          return TracedHalf{traceCurvatureLine(surface, start, heading, h, lo).points, {}};
                        }};
      });
    } else {
      out = forEachSeed(count, o, [&](std::size_t i, std::vector<Stroke>& strokes) {
        const auto p = seedAt(i);
        if (!p || !p->normalDefined()) return;  // no hatching from a singular point
        const Vec3 n = p->normal(), toEye = glm::normalize(camera.eye() - p->position());
        const double facing = std::fabs(glm::dot(n, toEye));  // both sides are seen
        if (facing <= o.seeds.backfaceThreshold) return;
        const Curvature k = curvatureAt(*p);
        hatcher.hatch(p->position(), darkness(n, toEye, o, facing, true), k.dir1, k.dir2,
                      [&](const Vec3& heading, const CurvatureLineOptions& lo) {
                        CurvatureLineOptions on = lo;
                        on.throughUmbilics = true;
                        on.curvature = field;
                        on.stepTolerance = kStrokeStepTolerance;
                        return traceCurvatureLine(surface, *p, heading, step, on).points;
                      }, strokes);
      });
    }
  };
  auto drawOutlines = [&] {
    if (o.outlines.silhouettes || o.outlines.boundaries) {
      outlines = detail::outlineStrokes(surface, camera, o.outlines, target ? &*target : nullptr);
    }
    if (o.outlines.suggestive) {
      for (Stroke& s : suggestiveContourStrokes(surface, camera, o.outlines)) outlines.push_back(std::move(s));
    }
  };
  detail::parallelInvoke(o.threads, drawHatching, drawOutlines);
  out.insert(out.end(), std::make_move_iterator(outlines.begin()), std::make_move_iterator(outlines.end()));
  if (o.tone.placement == HatchPlacement::ToneMatching) matchTone(surface, camera, o, true, hatcher.strokeLength(), out);
  return out;
}

}  // namespace

StrokeCandidates traceCandidates(const PolySmurf& mesh, const LineArtOptions& o) {
  checkLineArtOptions(o);
  const auto& m = mesh.mesh();
  const MeshCurvature& k = mesh.curvature();
  StrokeCandidates c;
  c.strokeLength = o.hatching.strokeLength > 0.0 ? o.hatching.strokeLength : 0.04 * mesh.bounds().diagonal();
  const std::vector<SurfaceSample> seeds = surfaceSeeds(mesh, o);
  c.strokes.resize(seeds.size());
  ParallelOptions po;
  po.threads = o.threads;
  po.progress = o.progress;
  po.label = "smurf lineart: candidates";
  parallelFor(seeds.size(), [&](std::size_t i) {
    CandidateStroke& cs = c.strokes[i];
    cs.seed = seeds[i];
    const Curvature& kv = k.curvature[m.triangles[cs.seed.face][0]];
    for (int f = 0; f < (o.hatching.crossHatching ? 2 : 1); ++f) {
      const Vec3 heading = f == 0 ? kv.dir1 : kv.dir2;
      if (heading == Vec3(0.0)) continue;
      CurvatureLineOptions lo;
      lo.family = f == 0 ? LineFamily::Max : LineFamily::Min;
      lo.maxLength = 0.5 * c.strokeLength;
      lo.maxTurning = o.hatching.maxTurning;
      lo.minAnisotropy = o.hatching.minAnisotropy;
      const auto a = traceCurvatureLine(mesh, cs.seed.face, cs.seed.position, -heading, lo).points;
      const auto b = traceCurvatureLine(mesh, cs.seed.face, cs.seed.position, heading, lo).points;
      cs.line[f] = joinHalves(a, b);
      cs.centre[f] = a.size() - 1;
    }
  }, po);
  return c;
}

namespace {

// The part of `line` within arc length `half` of point `centre` on either side (the ends
// interpolated).
std::vector<Vec3> around(const std::vector<Vec3>& line, std::size_t centre, double half) {
  std::vector<Vec3> before, after;
  for (int side = 0; side < 2; ++side) {
    std::vector<Vec3>& part = side == 0 ? before : after;
    double left = half;
    for (std::size_t i = centre;;) {
      const bool more = side == 0 ? i > 0 : i + 1 < line.size();
      if (!more) break;
      const std::size_t j = side == 0 ? i - 1 : i + 1;
      const double l = glm::length(line[j] - line[i]);
      if (l >= left) {
        if (left > 0.0) part.push_back(line[i] + (left / l) * (line[j] - line[i]));
        break;
      }
      left -= l;
      part.push_back(line[j]);
      i = j;
    }
  }
  std::vector<Vec3> out(before.rbegin(), before.rend());
  out.push_back(line[centre]);
  out.insert(out.end(), after.begin(), after.end());
  return out;
}

}  // namespace

std::vector<Stroke> lineArt(const PolySmurf& mesh, const StrokeCandidates& candidates, const Camera& camera,
                            const LineArtOptions& o) {
  checkLineArtOptions(o);
  if (o.seeds.separation > 0.0) {
    throw InvalidArgument("lineArt: evenly spaced placement (seeds.separation > 0) traces per view; use lineArt without candidates");
  }
  if (o.tone.placement == HatchPlacement::EvenTone) {
    throw InvalidArgument("lineArt: tone.placement EvenTone places and traces its strokes per view; use lineArt without candidates");
  }
  const double wanted = o.hatching.strokeLength > 0.0 ? o.hatching.strokeLength : 0.04 * mesh.bounds().diagonal();
  if (std::fabs(wanted - candidates.strokeLength) > 1e-12 * wanted) {
    throw InvalidArgument("lineArt: the candidates were traced for another stroke length");
  }
  Hatcher hatcher(mesh, camera, o);
  std::vector<Vec3> positions;
  for (const CandidateStroke& cs : candidates.strokes) positions.push_back(cs.seed.position);
  const std::vector<char> keep = keptByDistance(mesh, positions, camera, o);
  std::vector<Stroke> out = forEachSeed(candidates.strokes.size(), o, [&](std::size_t i, std::vector<Stroke>& strokes) {
    const CandidateStroke& cs = candidates.strokes[i];
    if (!keep[i]) return;
    const Vec3 n = mesh.faceNormal(cs.seed.face);
    const Vec3 toEye = glm::normalize(camera.eye() - cs.seed.position);
    const double facing = glm::dot(n, toEye);
    if (facing <= o.seeds.backfaceThreshold) return;
    const double dark = darkness(n, toEye, o, facing, false);
    for (int f = 0; f < 2; ++f) {
      const double length = drawnLength(f == 0 ? LineFamily::Max : LineFamily::Min, dark, candidates.strokeLength, o);
      if (length <= 0.0 || cs.line[f].size() < 2) continue;
      hatcher.emit(around(cs.line[f], cs.centre[f], 0.5 * length), strokes);
    }
  });
  // Suggestive contours from the field at the drawing's scale, as the mesh path draws them.
  const std::optional<MeshCurvature> smoothed = o.outlines.suggestive ? drawingField(mesh, camera, o) : std::nullopt;
  finishMesh(mesh, camera, o, hatcher, out, meshOutlines(mesh, smoothed ? *smoothed : mesh.curvature(), camera, o, hatcher));
  return out;
}

std::vector<Stroke> lineArt(const Smurf& surface, const Camera& camera, const LineArtOptions& o) {
  if (const PolySmurf* mesh = surface.asMesh()) return meshLineArt(*mesh, camera, o);
  // Image-space seeds: one per cell of a grid over the picture, jittered.
  const double cell = std::max(1.0, std::sqrt(double(camera.width()) * camera.height() / double(std::max<std::size_t>(o.seeds.count, 1))));
  detail::SplitMix64 rng(o.seeds.randomSeed);
  const std::vector<std::pair<double, double>> pixels = jitteredPixels(camera.width(), camera.height(), cell, rng);
  const detail::ThreadLeases leases(surface);
  return genericLineArt(surface, camera, o, pixels.size(), [&](std::size_t i) {
    return leases.local().firstHit(camera.ray(pixels[i].first, pixels[i].second));
  });
}

std::vector<Stroke> lineArt(const Smurf& surface, const Camera& camera, const std::vector<SmurfPoint>& seeds,
                            const LineArtOptions& o) {
  if (o.tone.placement == HatchPlacement::EvenTone) {
    throw InvalidArgument("lineArt: tone.placement EvenTone places its own seeds; give no seed points");
  }
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    if (!surface.owns(seeds[i].surface())) {
      throw InvalidArgument("lineArt: seed " + std::to_string(i) + " is a point of " + seeds[i].surface().describe() +
                            ", not of " + surface.describe());
    }
  }
  return genericLineArt(surface, camera, o, seeds.size(), [&](std::size_t i) { return std::optional<SmurfPoint>(seeds[i]); });
}

Image rasterize(const std::vector<Stroke>& strokes, int width, int height, double strokeWidthPixels) {
  if (!(strokeWidthPixels > 0.0)) throw InvalidArgument("rasterize: the stroke width must be positive");
  detail::InkRaster raster(width, height);
  for (const Stroke& s : strokes) raster.draw(s.points, strokeWidthPixels * kindWidth(s.kind), s.widths.empty() ? nullptr : &s.widths);
  Image image(width, height, Vec3(1.0));
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) image.set(x, y, Vec3(1.0 - raster.ink(x, y)));
  }
  return image;
}

}  // namespace smurf

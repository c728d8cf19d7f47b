// Tone-driven, evenly spaced hatching (HatchPlacement::EvenTone): spacing in the picture,
// the tone it reaches, white highlights, stroke lengths, option errors, determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "npr/even_tone.h"
#include "npr/polyline.h"
#include "npr/tone.h"
#include "sphere_tone.h"
#include "smurf/smurf.h"

namespace smurf {
namespace {

LineArtOptions evenTone() {
  LineArtOptions o;
  o.tone.placement = HatchPlacement::EvenTone;
  o.tone.silhouetteWeight = 0.0;
  o.outlines.silhouettes = false;
  o.outlines.boundaries = false;
  return o;
}

std::vector<Stroke> hatching(const std::vector<Stroke>& strokes) {
  std::vector<Stroke> out;
  for (const Stroke& s : strokes) {
    if (s.kind == StrokeKind::Hatching) out.push_back(s);
  }
  return out;
}

// The closest two points of different strokes come (pixels), over all pairs of strokes.
double closestApproach(const std::vector<Stroke>& strokes) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t a = 0; a < strokes.size(); ++a) {
    for (std::size_t b = a + 1; b < strokes.size(); ++b) {
      for (const auto& p : strokes[a].points) {
        for (const auto& q : strokes[b].points) best = std::min(best, std::hypot(p.first - q.first, p.second - q.second));
      }
    }
  }
  return best;
}

// One layer (no cross-hatching) on convex surfaces seen whole, so that no stroke is cut by
// visibility: no two strokes come closer than testFactor * minSpacing anywhere. The test
// stops a stroke at its traced points; between them (a mesh's steps across a face, the
// generic path's steps of stepPixels) a polyline may come a little closer, hence 0.9 of it.
TEST(EvenTone, StrokesOfOneLayerKeepTheirSpacing) {
  const Camera camera(Vec3(0, 0, 7), Vec3(0.0), Vec3(0, 1, 0), 40.0, 300, 300);
  LineArtOptions o = evenTone();
  o.hatching.crossHatching = false;
  o.tone.light = glm::normalize(Vec3(-1, 1, 1));
  const auto analytic = AnaSmurf::ellipsoid(1.2, 1.6, 1.0);
  const auto mesh = PolySmurf::fromMesh(reference::ellipsoid(5, Vec3(1.2, 1.6, 1.0)).mesh, "ellipsoid");
  for (LineFamily family : {LineFamily::Min, LineFamily::Max}) {
    o.tone.even.family = family;
    for (const Smurf* s : {static_cast<const Smurf*>(analytic.get()), static_cast<const Smurf*>(mesh.get())}) {
      const std::vector<Stroke> strokes = hatching(lineArt(*s, camera, o));
      const char* along = family == LineFamily::Min ? "min" : "max";
      // Along the long axis (min) the strokes are longer and fewer; 25 still make hundreds of
      // neighbouring pairs.
      ASSERT_GT(strokes.size(), 25u) << s->describe() << ", " << along;
      const double closest = closestApproach(strokes);
      std::printf("%s, along %s: %zu strokes, closest approach %.2f px (bound %.2f)\n", s->describe().c_str(), along,
                  strokes.size(), closest, o.tone.even.testFactor * o.tone.even.minSpacing);
      EXPECT_GE(closest, 0.9 * o.tone.even.testFactor * o.tone.even.minSpacing) << s->describe() << ", " << along;
      for (const Stroke& st : strokes) EXPECT_GE(detail::polylineLength(st.points), o.tone.even.minPixels);
    }
  }
}

// The separation each layer gets from the ink asked for: one layer of a w-pixel pen spaced d
// covers w / d; the second layer starts where the first reaches its closest spacing.
TEST(EvenTone, LayerSpacingFollowsTheInk) {
  EvenToneOptions e;
  e.minSpacing = 3.0;
  e.maxSpacing = 20.0;
  EXPECT_DOUBLE_EQ(detail::layerSpacing(0, 0.1, 1.0, e, true), 10.0);
  EXPECT_DOUBLE_EQ(detail::layerSpacing(0, 0.5, 1.0, e, true), 3.0);
  EXPECT_TRUE(std::isinf(detail::layerSpacing(1, 0.1, 1.0, e, true)));
  // 1 - (1 - 1/3)(1 - 1/4) = 0.5: the crossing layer at 4 pixels.
  EXPECT_NEAR(detail::layerSpacing(1, 0.5, 1.0, e, true), 4.0, 1e-12);
  EXPECT_TRUE(std::isinf(detail::layerSpacing(1, 0.5, 1.0, e, false)));
  EXPECT_TRUE(std::isinf(detail::layerSpacing(0, 0.04, 1.0, e, true)));  // wider than 20 px
  EXPECT_DOUBLE_EQ(detail::layerSpacing(0, 0.04, 1.0, e, true, 2.0), 25.0);  // a running stroke goes on
  EXPECT_TRUE(std::isinf(detail::layerSpacing(0, 0.0, 1.0, e, true, 2.0)));
  EXPECT_DOUBLE_EQ(toneCurve(0.1, e), 0.0);
  EXPECT_NEAR(toneCurve(1.0, e), e.ceiling, 1e-15);
}

// The rasterised ink of 16x16 tiles on a sphere follows the tone curve of the closed-form
// darkness 1 - n . l; highlights stay paper white.
TEST(EvenTone, InkFollowsTheToneCurve) {
  const double R = 1.4;
  const auto ico = PolySmurf::fromMesh(reference::icosphere(5, R).mesh, "icosphere");
  const Camera camera(Vec3(0, 0, 6), Vec3(0.0), Vec3(0, 1, 0), 30.0, 400, 400);
  const Vec3 light = glm::normalize(Vec3(-0.6, 0.8, 1.0));
  LineArtOptions o = evenTone();
  o.tone.light = light;
  const Image image = rasterize(lineArt(*ico, camera, o), 400, 400, 1.0);
  const testing::SphereTone t = testing::sphereTone(
      camera, R, light, image, [&](double dark) { return toneCurve(dark, o.tone.even); }, 0.5 * o.tone.even.white);
  ASSERT_GT(t.tiles, 200);
  ASSERT_GT(t.highlightPixels, 1000);
  std::printf("tiles %d: mean absolute tone error %.3f, bias %+.3f; mean ink in the highlight %.4f (%d px)\n", t.tiles,
              t.meanError, t.bias, t.highlightInk, t.highlightPixels);
  EXPECT_LT(t.meanError, 0.05);
  EXPECT_LT(t.highlightInk, 0.002);
}

// toneError against the closed form of an analytic sphere (two-sided shading, light from the
// upper left, silhouette weight 0.3): with no strokes the ink is 0, so the bias is minus the
// tiles' mean target and the error the mean target; with every pixel row inked by a 1 px line
// the ink is 1. The target is the darkness (the paper's rule) or its tone curve (EvenTone);
// pixels facing the eye by less than the back-face threshold are no tone. The lineArt
// picture's own error lies between.
TEST(ToneError, IsTheTilesInkAgainstTheClosedFormTarget) {
  const double R = 1.3;
  const auto sphere = AnaSmurf::sphere(Vec3(0.0), R);
  const Camera camera(Vec3(0, 0, 6), Vec3(0.0), Vec3(0, 1, 0), 30.0, 160, 128);
  LineArtOptions o;
  o.tone.light = Vec3(-0.6, 0.8, 1.0);
  const Vec3 l = glm::normalize(o.tone.light);
  std::vector<Stroke> rows;
  for (int y = 0; y < camera.height(); ++y) {
    rows.push_back(Stroke{StrokeKind::Hatching, {{-5.0, y + 0.5}, {camera.width() + 5.0, y + 0.5}}, {}, {}});
  }
  for (HatchPlacement placement : {HatchPlacement::LengthRule, HatchPlacement::EvenTone}) {
    o.tone.placement = placement;
    // The closed form: tiles of 16 x 16 px all of whose pixel rays meet the sphere.
    double sum = 0.0;
    int tiles = 0;
    for (int ty = 0; ty + 16 <= camera.height(); ty += 16) {
      for (int tx = 0; tx + 16 <= camera.width(); tx += 16) {
        double want = 0.0;
        bool inside = true;
        for (int y = ty; y < ty + 16 && inside; ++y) {
          for (int x = tx; x < tx + 16; ++x) {
            const Ray r = camera.ray(x + 0.5, y + 0.5);
            const double b = glm::dot(r.origin, r.direction), c = glm::dot(r.origin, r.origin) - R * R;
            if (b * b - c <= 0.0) {
              inside = false;
              break;
            }
            const Vec3 n = glm::normalize(r.at(-b - std::sqrt(b * b - c)));
            const double facing = std::fabs(glm::dot(n, -r.direction));
            const double dark = facing <= o.seeds.backfaceThreshold
                                    ? 0.0
                                    : 0.7 * (1.0 - std::fabs(glm::dot(n, l))) + 0.3 * (1.0 - facing);
            want += placement == HatchPlacement::EvenTone ? toneCurve(dark, o.tone.even) : dark;
          }
        }
        if (!inside) continue;
        sum += want / 256.0;
        ++tiles;
      }
    }
    const double mean = sum / tiles;
    const ToneError none = toneError(*sphere, camera, {}, o);
    EXPECT_EQ(none.tiles, tiles);
    EXPECT_NEAR(none.bias, -mean, 1e-9);
    EXPECT_NEAR(none.meanAbsolute, mean, 1e-9);
    int binned = 0;
    for (int b = 0; b < 10; ++b) {
      binned += none.binTiles[b];
      EXPECT_EQ(none.binInk[b], 0.0);
      if (none.binTiles[b] > 0) {
        EXPECT_GE(none.binTarget[b], 0.1 * b);
        EXPECT_LT(none.binTarget[b], 0.1 * (b + 1));
      }
    }
    EXPECT_EQ(binned, tiles);
    const ToneError full = toneError(*sphere, camera, rows, o);
    EXPECT_NEAR(full.bias, 1.0 - mean, 1e-6);
    EXPECT_NEAR(full.meanAbsolute, 1.0 - mean, 1e-6);
    const ToneError drawn = toneError(*sphere, camera, lineArt(*sphere, camera, o), o);
    std::printf("%s: %d tiles, mean target %.3f; the drawing's error %.3f, bias %+.3f\n",
                placement == HatchPlacement::EvenTone ? "even tone" : "length rule", tiles, mean, drawn.meanAbsolute,
                drawn.bias);
    EXPECT_GT(tiles, 20);
    EXPECT_LT(drawn.meanAbsolute, none.meanAbsolute);
  }
  EXPECT_THROW(toneError(*sphere, camera, {}, o, 0), InvalidArgument);
}

// The first layer follows EvenToneOptions::family, the crossing layer the other. On a torus
// around z the maximum-curvature lines are its meridians (around the tube), the minimum ones
// its parallels (around the hole), on the analytic surface and on a mesh of it.
TEST(EvenTone, EachLayerFollowsItsPrincipalDirection) {
  const Camera camera(Vec3(0, -5, 6), Vec3(0.0), Vec3(0, 0, 1), 40.0, 300, 260);
  const auto analytic = AnaSmurf::torus(2.0, 0.7);
  const auto mesh = PolySmurf::fromMesh(reference::torus(160, 64, 2.0, 0.7).mesh, "torus");
  LineArtOptions o = evenTone();
  o.tone.light = glm::normalize(Vec3(-1, -0.5, 1));
  o.tone.even.ceiling = 0.9;  // dark enough to cross-hatch
  for (const Smurf* s : {static_cast<const Smurf*>(analytic.get()), static_cast<const Smurf*>(mesh.get())}) {
    for (LineFamily family : {LineFamily::Min, LineFamily::Max}) {
      o.tone.even.family = family;
      for (bool cross : {false, true}) {
        o.hatching.crossHatching = cross;
        // |cos| between each stroke segment and the parallel through it, over the strokes'
        // segments: 1 along a parallel, 0 along a meridian.
        std::size_t along = 0, across = 0, all = 0;
        for (const Stroke& st : hatching(lineArt(*s, camera, o))) {
          for (std::size_t i = 0; i + 1 < st.world.size(); ++i) {
            const Vec3 d = st.world[i + 1] - st.world[i];
            const Vec3 m = 0.5 * (st.world[i + 1] + st.world[i]);
            const double c = std::fabs(glm::dot(glm::normalize(d), glm::normalize(Vec3(-m.y, m.x, 0.0))));
            ++all;
            if (c > 0.95) ++along;
            if (c < 0.3) ++across;
          }
        }
        const char* name = family == LineFamily::Min ? "min" : "max";
        std::printf("%s, first layer along %s%s: %zu segments, %.3f along parallels, %.3f along meridians\n",
                    s->describe().c_str(), name, cross ? ", cross-hatched" : "", all, double(along) / all,
                    double(across) / all);
        ASSERT_GT(all, 300u);
        const double first = double(family == LineFamily::Min ? along : across) / all;
        const double other = double(family == LineFamily::Min ? across : along) / all;
        if (!cross) {
          EXPECT_GT(first, 0.95) << s->describe() << ", " << name;
        } else {
          EXPECT_GT(other, 0.05) << s->describe() << ", " << name << ": the crossing layer";
          EXPECT_GT(first, other) << s->describe() << ", " << name << ": the first layer covers more";
          EXPECT_GT(first + other, 0.95) << s->describe() << ", " << name;
        }
      }
    }
  }
}

TEST(EvenTone, SameStrokesOnAnyNumberOfThreads) {
  const auto torus = AnaSmurf::torus(2.0, 0.7);
  const Camera camera(Vec3(0, -6, 5), Vec3(0.0), Vec3(0, 0, 1), 40.0, 240, 200);
  LineArtOptions o = evenTone();
  o.threads = 1;
  const auto one = lineArt(*torus, camera, o);
  o.threads = 2;
  const auto two = lineArt(*torus, camera, o);
  ASSERT_GT(one.size(), 20u);
  ASSERT_EQ(one.size(), two.size());
  for (std::size_t i = 0; i < one.size(); ++i) EXPECT_EQ(one[i].points, two[i].points) << i;
}

TEST(EvenTone, BadOptionsAreRefusedByName) {
  const auto mesh = PolySmurf::fromMesh(reference::icosphere(2).mesh, "icosphere");
  const Camera camera(Vec3(0, 0, 6), Vec3(0.0), Vec3(0, 1, 0), 30.0, 64, 64);
  auto message = [&](const LineArtOptions& o) {
    try {
      lineArt(*mesh, camera, o);
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  LineArtOptions o = evenTone();
  o.tone.even.minSpacing = 0.5;  // closer than the pen is wide
  EXPECT_NE(message(o).find("tone.even.minSpacing"), std::string::npos) << message(o);
  o = evenTone();
  o.tone.even.maxSpacing = 2.0;
  EXPECT_NE(message(o).find("tone.even.maxSpacing"), std::string::npos) << message(o);
  o = evenTone();
  o.tone.even.ceiling = std::nan("");
  EXPECT_NE(message(o).find("tone.even.ceiling"), std::string::npos) << message(o);
  o = evenTone();
  o.tone.even.testFactor = 0.0;
  EXPECT_NE(message(o).find("tone.even.testFactor"), std::string::npos) << message(o);
  // Checked only when asked for: a pen wider than the closest spacing is no error otherwise.
  o = evenTone();
  o.pen.widthPixels = 4.0;
  EXPECT_NE(message(o).find("tone.even.minSpacing"), std::string::npos) << message(o);
  o.tone.placement = HatchPlacement::LengthRule;
  EXPECT_EQ(message(o), "no error");
  // Its strokes depend on the view and on each other: no precomputed candidates, no seeds.
  o = evenTone();
  EXPECT_THROW(lineArt(*mesh, traceCandidates(*mesh), camera, o), InvalidArgument);
  const auto p = mesh->firstHit(camera.ray(32, 32));
  ASSERT_TRUE(p);
  EXPECT_THROW(lineArt(*mesh, camera, std::vector<SmurfPoint>{*p}, o), InvalidArgument);
}

// The tone target casts a ray every other pixel and, between four that see one smooth sheet
// squarely, interpolates depth and normal instead of casting. Against one ray per pixel
// (`exact`) on an implicit torus and the tangle cube (sheets in front of sheets, silhouettes):
// the same pixels see a surface, the tone differs by little, and the interpolation is used
// (a target that cast every pixel would equal the exact one everywhere).
TEST(ToneTarget, InterpolatesOnlyBetweenSamplesOfOneSmoothSheet) {
  LineArtOptions o = evenTone();
  o.tone.light = glm::normalize(Vec3(-1, -0.5, 1));
  o.tone.silhouetteWeight = 0.2;
  struct Case {
    std::shared_ptr<AnaSmurf> surface;
    Camera camera;
  };
  for (const Case& c : {Case{AnaSmurf::torus(2.0, 0.7), Camera(Vec3(0, -5, 6), Vec3(0.0), Vec3(0, 0, 1), 40.0, 301, 260)},
                        Case{AnaSmurf::tangleCube(), Camera(Vec3(-6, -7.8, -4.8), Vec3(0.0), Vec3(0, 0, 1), 40.0, 240, 241)}}) {
    SCOPED_TRACE(c.surface->name());
    const detail::ToneTarget exact = detail::toneTarget(*c.surface, c.camera, o, false, true);
    const detail::ToneTarget fast = detail::toneTarget(*c.surface, c.camera, o, false);
    std::size_t seen = 0, sameHit = 0, interpolated = 0;
    double worst = 0.0, sum = 0.0, worstDepth = 0.0;
    for (std::size_t i = 0; i < exact.depth.size(); ++i) {
      const bool a = std::isfinite(exact.depth[i]), b = std::isfinite(fast.depth[i]);
      if (!a && !b) continue;
      ++seen;
      if (a != b) continue;
      ++sameHit;
      const double d = std::fabs(exact.darkness[i] - fast.darkness[i]);
      worst = std::max(worst, d);
      sum += d;
      worstDepth = std::max(worstDepth, std::fabs(exact.depth[i] - fast.depth[i]) / exact.depth[i]);
      interpolated += exact.darkness[i] != fast.darkness[i] || exact.depth[i] != fast.depth[i];
    }
    ASSERT_GT(seen, 5000u);
    // A pixel whose four lattice neighbours all miss is taken as background: at most a sliver
    // where a silhouette bulges between two of them.
    EXPECT_GE(double(sameHit), 0.995 * double(seen));
    EXPECT_LT(worst, 0.02);
    EXPECT_LT(sum / double(sameHit), 2e-3);
    EXPECT_LT(worstDepth, 1e-3);
    EXPECT_GT(double(interpolated), 0.2 * double(sameHit));  // 30% on the tangle cube, 57% on the torus
  }
}

}  // namespace
}  // namespace smurf

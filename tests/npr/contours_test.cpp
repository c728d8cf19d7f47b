// Mesh contours against closed forms: smooth silhouettes of a sphere and a torus (the zero set
// of n . v over the faces) in the picture, and suggestive contours (DeCarlo et al. 2003): none
// on a sphere, on a torus where its radial curvature's zeros are.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "npr/mesh_contours.h"
#include "npr/polyline.h"
#include "smurf/smurf.h"
#include "support/quartic.h"

namespace smurf {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The outlines of a mesh alone (no hatching), with the silhouettes smooth or from face edges.
std::vector<Stroke> outlines(const PolySmurf& mesh, const Camera& camera, bool smooth, bool suggestive = false,
                             double threshold = 0.0) {
  LineArtOptions o;
  o.seeds.count = 0;
  o.outlines.smoothSilhouettes = smooth;
  o.outlines.suggestive = suggestive;
  o.outlines.suggestiveThreshold = threshold;
  o.outlines.minLength = 0.0;  // every piece, however short
  o.outlines.minLoopLength = 0.0;
  o.hatching.fieldScale = 0.0;  // the estimator's own field (suggestive contours come from it)
  return lineArt(mesh, camera, o);
}

// The angle between two rays' directions.
double angle(const Vec3& a, const Vec3& b) { return std::acos(std::clamp(glm::dot(a, b), -1.0, 1.0)); }

struct PixelErrors {
  double worst = 0.0, mean = 0.0;
  int points = 0, skipped = 0;
};

// Distances in pixels of the silhouette strokes' picture points from the closed form's
// silhouette: `off(ray, depth)` gives how far (world units, across the ray) the ray through a
// picture point passes from being tangent to the surface, near depth.
template <class F, class G>
PixelErrors silhouetteErrors(const std::vector<Stroke>& strokes, const Camera& camera, F off, G nearCusp) {
  PixelErrors e;
  double sum = 0.0;
  for (const Stroke& st : strokes) {
    if (st.kind != StrokeKind::Silhouette) continue;
    for (std::size_t i = 0; i < st.points.size(); ++i) {
      if (nearCusp(st.world[i])) {
        ++e.skipped;
        continue;
      }
      const auto [x, y] = st.points[i];
      const Ray r = camera.ray(x, y);
      const double depth = glm::length(st.world[i] - camera.eye());
      const double pixel = angle(r.direction, camera.ray(x + 1.0, y).direction) * depth;  // world size of a pixel
      const double px = std::fabs(off(r, depth)) / pixel;
      e.worst = std::max(e.worst, px);
      sum += px;
      ++e.points;
    }
  }
  e.mean = e.points ? sum / e.points : 0.0;
  return e;
}

// The torus's radial curvature at the surface point nearest w, seen from `eye`: the normal
// curvature along the view's projection onto the tangent plane (principal curvatures
// cos v / (R + r cos v) along the parallels and 1 / r along the meridians).
double torusRadialCurvature(double u, double v, const Vec3& eye) {
  const double R = 2.0, r = 1.0;
  const Vec3 x((R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u), r * std::sin(v));
  const Vec3 n(std::cos(v) * std::cos(u), std::cos(v) * std::sin(u), std::sin(v));
  const Vec3 eu(-std::sin(u), std::cos(u), 0.0), ev(-std::sin(v) * std::cos(u), -std::sin(v) * std::sin(u), std::cos(v));
  const Vec3 view = eye - x, w = view - glm::dot(view, n) * n;
  const double a = glm::dot(w, eu), b = glm::dot(w, ev);
  return (std::cos(v) / (R + r * std::cos(v)) * a * a + b * b / r) / glm::dot(w, w);
}

// The total absolute turning of the silhouette polylines in the picture (radians).
double silhouetteTurning(const std::vector<Stroke>& strokes) {
  double sum = 0.0;
  for (const Stroke& st : strokes) {
    if (st.kind != StrokeKind::Silhouette) continue;
    for (std::size_t i = 1; i + 1 < st.points.size(); ++i) {
      const double ax = st.points[i].first - st.points[i - 1].first, ay = st.points[i].second - st.points[i - 1].second;
      const double bx = st.points[i + 1].first - st.points[i].first, by = st.points[i + 1].second - st.points[i].second;
      if (std::hypot(ax, ay) == 0.0 || std::hypot(bx, by) == 0.0) continue;
      sum += std::fabs(std::atan2(ax * by - ay * bx, ax * bx + ay * by));
    }
  }
  return sum;
}

TEST(MeshContours, SmoothSilhouettesOfASphereAndATorusLieOnTheClosedForms) {
  // A sphere of radius 1 seen from 4 away: its silhouette is the cone of half-angle asin(1/4)
  // around the direction to the centre; a ray's offset from tangency is D sin(angle) - R.
  const auto sphere = PolySmurf::fromMesh(reference::icosphere(5).mesh, "sphere");
  const Camera sc(Vec3(0.3, 0.4, 3.96), Vec3(0.0), Vec3(0, 1, 0), 35.0, 400, 400);
  auto sphereOff = [&](const Ray& r, double) {
    const Vec3 toCentre = -sc.eye();
    return glm::length(toCentre) * std::sin(angle(r.direction, glm::normalize(toCentre))) - 1.0;
  };
  // A torus R = 2, r = 1 around z from an oblique view: a ray is tangent where its least
  // distance from the core circle (near the stroke's depth) is r.
  const auto torus = PolySmurf::fromMesh(reference::torus(384, 192).mesh, "torus");
  const Camera tc = Camera::framing(torus->bounds(), Vec3(0.3, -1.0, -0.7), Vec3(0, 0, 1), 35.0, 400, 400);
  auto torusOff = [&](const Ray& r, double depth) {
    auto core = [&](double l) {
      const Vec3 q = r.at(l);
      return std::hypot(std::hypot(q.x, q.y) - 2.0, q.z);
    };
    // The least distance within 0.05 of the stroke's depth (a surface in front near a
    // T-junction is farther): the best of 100 samples, then golden section.
    double best = depth;
    for (int i = 0; i <= 100; ++i) {
      const double l = depth - 0.05 + 0.1 * i / 100;
      if (core(l) < core(best)) best = l;
    }
    double a = best - 0.001, b = best + 0.001;
    for (int i = 0; i < 100; ++i) {
      const double m1 = b - 0.618033988749895 * (b - a), m2 = a + 0.618033988749895 * (b - a);
      (core(m1) < core(m2) ? b : a) = core(m1) < core(m2) ? m2 : m1;
    }
    return core(0.5 * (a + b)) - 1.0;
  };
  auto noCusps = [](const Vec3&) { return false; };
  // The torus's image contour ends in cusps where the radial curvature vanishes (the contour
  // generator runs along the view there, and its place in the picture is ill-conditioned):
  // points whose exact radial curvature is under 0.1 are left out.
  auto torusCusp = [&](const Vec3& w) {
    const double u = std::atan2(w.y, w.x), v = std::atan2(w.z, std::hypot(w.x, w.y) - 2.0);
    return std::fabs(torusRadialCurvature(u, v, tc.eye())) < 0.1;
  };
  const auto sphereSmooth = outlines(*sphere, sc, true), sphereEdges = outlines(*sphere, sc, false);
  const auto torusSmooth = outlines(*torus, tc, true), torusEdges = outlines(*torus, tc, false);
  const PixelErrors smoothSphere = silhouetteErrors(sphereSmooth, sc, sphereOff, noCusps);
  const PixelErrors edgeSphere = silhouetteErrors(sphereEdges, sc, sphereOff, noCusps);
  const PixelErrors smoothTorus = silhouetteErrors(torusSmooth, tc, torusOff, torusCusp);
  const PixelErrors edgeTorus = silhouetteErrors(torusEdges, tc, torusOff, torusCusp);
  // A jittered sphere (vertices moved along the surface by up to 0.3 of an edge): its outline
  // is one circle, whose polylines turn by 2 pi in all; the face edges zig-zag.
  const auto jittered = PolySmurf::fromMesh(reference::icosphere(5, 1.0, 0.3).mesh, "jittered sphere");
  const double turnSmooth = silhouetteTurning(outlines(*jittered, sc, true)) / (2 * kPi);
  const double turnEdges = silhouetteTurning(outlines(*jittered, sc, false)) / (2 * kPi);
  // Hidden points drawn, against the exact torus: the ray's first root clearly before the point
  // (a mesh point lies inside the exact torus by up to the chords' sag, so a grazing ray to it
  // enters the exact torus up to sqrt(2 sag r), about 0.02, before it).
  // Also against the mesh itself: its first hit clearly before the point.
  auto hiddenOnTorus = [&](const std::vector<Stroke>& strokes, bool byMesh) {
    int hidden = 0;
    for (const Stroke& st : strokes) {
      for (const Vec3& w : st.world) {
        const Vec3 d = glm::normalize(w - tc.eye()), e = tc.eye();
        double first = 1e300;
        if (byMesh) {
          if (const auto h = torus->firstHit(Ray{e, d})) first = h->hit().t;
        } else {
          for (double t : testing::torusRoots(e.x, e.y, e.z, d.x, d.y, d.z, 2.0, 1.0)) {
            if (t > 0.0) first = std::min(first, t);
          }
        }
        hidden += first < glm::length(w - e) - 0.1;
      }
    }
    return hidden;
  };
  const int hiddenSmooth = hiddenOnTorus(torusSmooth, false), hiddenEdges = hiddenOnTorus(torusEdges, false);
  const int meshHiddenSmooth = hiddenOnTorus(torusSmooth, true);
  std::printf("silhouette distance from the closed form (pixels, worst / mean, points, near cusps left out):\n"
              "  sphere: smooth %.3f / %.4f (%d), face edges %.3f / %.4f (%d)\n"
              "  torus:  smooth %.3f / %.4f (%d, %d), face edges %.3f / %.4f (%d, %d)\n"
              "jittered sphere outline turning / 2 pi: smooth %.2f, face edges %.2f\n"
              "torus points hidden by the exact torus: smooth %d, face edges %d; by the mesh: smooth %d\n",
              smoothSphere.worst, smoothSphere.mean, smoothSphere.points, edgeSphere.worst, edgeSphere.mean, edgeSphere.points,
              smoothTorus.worst, smoothTorus.mean, smoothTorus.points, smoothTorus.skipped, edgeTorus.worst, edgeTorus.mean,
              edgeTorus.points, edgeTorus.skipped, turnSmooth, turnEdges, hiddenSmooth, hiddenEdges,
              meshHiddenSmooth);
  // The whole outline is drawn: the sphere's circle (2 pi 106 px) and the torus's outer and
  // inner contours, at about a point a pixel.
  EXPECT_GT(smoothSphere.points, 600);
  EXPECT_GT(smoothTorus.points, 1000);
  EXPECT_LT(smoothSphere.worst, 0.05);
  EXPECT_LT(smoothTorus.worst, 0.05);
  EXPECT_LT(turnSmooth, 1.05);
  EXPECT_GT(turnEdges, 1.3);  // the face edges' zig-zag
  // Hardly anything hidden is drawn: 12 of 1320 points today, by the mesh and by the exact
  // torus alike, where the inner contour meets the outer one in the picture at a grazing angle
  // and the probe's shift (a few hundredths of a pixel) decides for a few pixels along it. The
  // face edges lie on faces that meet the view at grazing angles and lose much of the outline
  // to their own faces.
  EXPECT_LT(meshHiddenSmooth, smoothTorus.points / 50);
  EXPECT_LT(hiddenSmooth, smoothTorus.points / 50);
  EXPECT_GT(smoothTorus.points, edgeTorus.points * 3 / 2);
}

// The suggestive strokes' points' distances from the exact radial curvature's zero set, to
// first order |kappa_r| / |grad kappa_r| (the gradient on the surface, by central differences
// in u and v; r = 1, so that radians along a meridian are world units), sorted.
std::vector<double> zeroDistances(const std::vector<Stroke>& strokes, const Vec3& eye) {
  std::vector<double> errors;
  for (const Stroke& st : strokes) {
    if (st.kind != StrokeKind::Suggestive) continue;
    for (const Vec3& w : st.world) {
      const double u = std::atan2(w.y, w.x), v = std::atan2(w.z, std::hypot(w.x, w.y) - 2.0), h = 1e-5;
      const double ku = (torusRadialCurvature(u + h, v, eye) - torusRadialCurvature(u - h, v, eye)) / (2 * h * (2 + std::cos(v)));
      const double kv = (torusRadialCurvature(u, v + h, eye) - torusRadialCurvature(u, v - h, eye)) / (2 * h);
      errors.push_back(std::fabs(torusRadialCurvature(u, v, eye)) / std::hypot(ku, kv));
    }
  }
  std::sort(errors.begin(), errors.end());
  return errors;
}

// Coverage: the exact zeros on a grid of parallels, front-facing, clearly growing towards the
// eye and seen (`seen`'s first hit is there), and how many of them have a drawn point within
// 0.03: (covered, exact).
std::pair<int, int> zeroCoverage(const Smurf& seen, const Vec3& eye, const std::vector<Stroke>& drawn) {
  int exact = 0, covered = 0;
  for (int i = 0; i < 720; ++i) {
    const double u = 2 * kPi * i / 720;
    for (int k = 0; k < 2000; ++k) {
      const double v0 = 2 * kPi * k / 2000, v1 = 2 * kPi * (k + 1) / 2000;
      const double k0 = torusRadialCurvature(u, v0, eye), k1 = torusRadialCurvature(u, v1, eye);
      if ((k0 < 0.0) == (k1 < 0.0)) continue;
      const double v = 0.5 * (v0 + v1);
      const Vec3 x((2 + std::cos(v)) * std::cos(u), (2 + std::cos(v)) * std::sin(u), std::sin(v));
      const Vec3 n(std::cos(v) * std::cos(u), std::cos(v) * std::sin(u), std::sin(v));
      const Vec3 view = eye - x;
      if (glm::dot(view, n) < 0.05 * glm::length(view)) continue;  // front-facing, not grazing
      // Growing towards the eye, clearly: the derivative along w on the surface.
      const Vec3 w = glm::normalize(view - glm::dot(view, n) * n);
      const Vec3 eu(-std::sin(u), std::cos(u), 0.0), ev(-std::sin(v) * std::cos(u), -std::sin(v) * std::sin(u), std::cos(v));
      const double h = 1e-4;
      const double du = h * glm::dot(w, eu) / (2 + std::cos(v)), dv = h * glm::dot(w, ev);
      const double derivative = (torusRadialCurvature(u + du, v + dv, eye) - torusRadialCurvature(u - du, v - dv, eye)) / (2 * h);
      if (!(derivative > 0.05)) continue;
      const auto hit = seen.firstHit(Ray{eye, glm::normalize(x - eye)});
      if (!hit || glm::length(hit->position() - x) > 0.02) continue;  // hidden
      ++exact;
      bool near = false;
      for (const Stroke& st : drawn) {
        if (st.kind != StrokeKind::Suggestive) continue;
        for (const Vec3& p : st.world) near = near || glm::length(p - x) < 0.03;
        if (near) break;
      }
      covered += near;
    }
  }
  return {covered, exact};
}

TEST(MeshContours, SuggestiveContoursVanishOnASphereAndFollowTheTorusClosedForm) {
  const auto sphere = PolySmurf::fromMesh(reference::icosphere(4).mesh, "sphere");
  const Camera sc(Vec3(0.3, 0.4, 3.96), Vec3(0.0), Vec3(0, 1, 0), 35.0, 300, 300);
  int onSphere = 0;
  for (const Stroke& st : outlines(*sphere, sc, true, true)) onSphere += st.kind == StrokeKind::Suggestive;
  EXPECT_EQ(onSphere, 0);  // the radial curvature is 1 everywhere

  const auto torus = PolySmurf::fromMesh(reference::torus(256, 128).mesh, "torus");
  const Camera tc = Camera::framing(torus->bounds(), Vec3(0.3, -1.0, -0.7), Vec3(0, 0, 1), 35.0, 300, 300);
  const Vec3 eye = tc.eye();
  // Every drawn point against the closed form, and the exact zeros that are drawn.
  const auto drawn = outlines(*torus, tc, true, true);
  const std::vector<double> errors = zeroDistances(drawn, eye);
  ASSERT_GT(errors.size(), 80u);
  const double median = errors[errors.size() / 2], p95 = errors[errors.size() * 95 / 100];
  const auto [covered, exact] = zeroCoverage(*torus, eye, drawn);
  std::printf("torus suggestive contours: %zu points drawn, distance to the exact zero median %.4f, p95 %.4f, worst %.4f; "
              "%d of %d exact visible zeros covered\n",
              errors.size(), median, p95, errors.back(), covered, exact);
  EXPECT_LT(median, 1e-3);  // r = 1: 1e-4 today
  EXPECT_LT(p95, 5e-3);
  EXPECT_LT(errors.back(), 1e-2);
  ASSERT_GT(exact, 50);
  EXPECT_GT(covered, 0.95 * exact);
}

TEST(Contours, SuggestiveContoursOfAnySurfaceInImageSpace) {
  // The analytic sphere has none; the analytic torus's lie on the exact radial curvature's
  // zeros (the same closed form and view as the mesh test above).
  const auto sphere = AnaSmurf::sphere(Vec3(0.0), 1.0);
  const Camera sc(Vec3(0.3, 0.4, 3.96), Vec3(0.0), Vec3(0, 1, 0), 35.0, 300, 300);
  OutlineOptions o;
  o.suggestiveThreshold = 0.0;
  EXPECT_TRUE(suggestiveContourStrokes(*sphere, sc, o).empty());
  OutlineOptions bad;
  bad.suggestiveThreshold = std::nan("");
  EXPECT_THROW(suggestiveContourStrokes(*sphere, sc, bad), InvalidArgument);
  const auto torus = AnaSmurf::torus(2.0, 1.0);
  const Camera tc = Camera::framing(torus->bounds(), Vec3(0.3, -1.0, -0.7), Vec3(0, 0, 1), 35.0, 300, 300);
  const auto strokes = suggestiveContourStrokes(*torus, tc, o);
  for (const Stroke& st : strokes) EXPECT_EQ(st.kind, StrokeKind::Suggestive);
  const std::vector<double> errors = zeroDistances(strokes, tc.eye());
  ASSERT_GT(errors.size(), 40u);
  const auto [covered, exact] = zeroCoverage(*torus, tc.eye(), strokes);
  std::printf("analytic torus, image-space suggestive contours: %zu strokes, %zu points, distance to the exact zero "
              "median %.2e, worst %.2e; %d of %d exact visible zeros covered\n", strokes.size(), errors.size(),
              errors[errors.size() / 2], errors.back(), covered, exact);
  EXPECT_LT(errors[errors.size() / 2], 1e-3);
  EXPECT_LT(errors.back(), 1e-2);
  ASSERT_GT(exact, 50);
  // 57 of 68 today: the misses lie where the zero set's derivative along the view is small
  // (0.1-0.15, near the torus's top circle, where one principal curvature vanishes) or the
  // view grazes; the picture's finite differences do not clear the threshold there. The mesh
  // path, with its per-face gradients, covers all 68.
  EXPECT_GT(covered, 0.8 * exact);
  // lineArt draws them on request, for this surface through the same search.
  LineArtOptions la;
  la.seeds.count = 0;
  la.outlines.suggestive = true;
  int drawn = 0;
  for (const Stroke& st : lineArt(*torus, tc, la)) drawn += st.kind == StrokeKind::Suggestive;
  EXPECT_GT(drawn, 0);
}

TEST(MeshContours, ZeroSetOfALinearFieldIsItsPlaneSection) {
  // g = z - 0.3 on a sphere: the zero set is the circle of latitude z = 0.3 through the
  // faces, one closed polyline whose points lie on the plane (exactly: linear along edges).
  const TriangleMesh m = reference::icosphere(3).mesh;
  std::vector<double> g;
  for (const Vec3& p : m.positions) g.push_back(p.z - 0.3);
  const auto lines = detail::meshZeroSet(m, g, [](std::uint32_t) { return true; });
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_GT(lines[0].size(), 20u);
  EXPECT_EQ(glm::length(lines[0].front().position - lines[0].back().position), 0.0);  // closed
  for (const auto& p : lines[0]) EXPECT_NEAR(p.position.z, 0.3, 1e-12);
  // An undefined value (NaN) at a vertex on the circle: its faces are left out, no point is NaN.
  std::vector<double> holed = g;
  std::size_t on = 0;
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    if (std::fabs(m.positions[v].z - 0.3) < std::fabs(m.positions[on].z - 0.3)) on = v;
  }
  holed[on] = std::nan("");
  const auto opened = detail::meshZeroSet(m, holed, [](std::uint32_t) { return true; });
  ASSERT_EQ(opened.size(), 1u);
  EXPECT_LT(opened[0].size(), lines[0].size());
  for (const auto& p : opened[0]) EXPECT_TRUE(std::isfinite(p.position.x) && std::isfinite(p.position.z));
  // Leaving out the faces with x < 0 opens it into one arc.
  const auto half = detail::meshZeroSet(m, g, [&](std::uint32_t f) { return m.positions[m.triangles[f][0]].x > 0.0; });
  ASSERT_EQ(half.size(), 1u);
  EXPECT_GT(glm::length(half[0].front().position - half[0].back().position), 0.5);
}

// Small loops: spheres whose silhouettes are loops of about 15, 17.5, 25 and 40 px in the
// picture. The two under OutlineOptions::minLoopLength (20 px) are left out, on the mesh path
// (icospheres, smooth silhouettes) and in image space (analytic spheres); with minLoopLength
// 0 all four are drawn (each is longer than minLength, 12 px). In image space a fifth sphere
// on the picture's top edge shows an open arc of about 15 px, which stays.
TEST(Contours, LoopsShorterThanTheMinimumAreLeftOutOnEveryPath) {
  const Camera camera(Vec3(0, 0, 6), Vec3(0.0), Vec3(0, 1, 0), 40.0, 400, 400);
  // The picture of the silhouette circle of the sphere (c, r): its length in pixels.
  auto perimeter = [&](const Vec3& c, double r) {
    const Vec3 toEye = camera.eye() - c;
    const double D = glm::length(toEye);
    const Vec3 u = toEye / D, e1 = glm::normalize(glm::cross(u, Vec3(0, 1, 0))), e2 = glm::cross(u, e1);
    const Vec3 centre = c + (r * r / D) * u;
    const double rho = r * std::sqrt(1.0 - r * r / (D * D));
    double length = 0.0;
    std::pair<double, double> last{};
    for (int k = 0; k <= 720; ++k) {
      const double t = 2 * kPi * k / 720;
      const auto p = *camera.project(centre + rho * (std::cos(t) * e1 + std::sin(t) * e2));
      if (k > 0) length += std::hypot(p.first - last.first, p.second - last.second);
      last = p;
    }
    return length;
  };
  struct Ball {
    Vec3 centre;
    double radius;
  };
  std::vector<Ball> balls;
  const double targets[] = {15.0, 17.5, 25.0, 40.0}, xs[] = {-1.2, -0.4, 0.4, 1.2};
  for (int k = 0; k < 4; ++k) {
    const Vec3 c(xs[k], 0.0, 0.0);
    balls.push_back({c, 0.05 * targets[k] / perimeter(c, 0.05)});
    EXPECT_NEAR(perimeter(c, balls.back().radius), targets[k], 0.1);
  }
  auto lengths = [](const std::vector<Stroke>& strokes) {
    std::vector<double> l;
    for (const Stroke& st : strokes) l.push_back(detail::polylineLength(st.points));
    std::sort(l.begin(), l.end());
    return l;
  };
  auto print = [](const char* what, const std::vector<double>& l) {
    std::printf("%s:", what);
    for (double x : l) std::printf(" %.1f", x);
    std::printf(" px\n");
  };
  // The mesh path: the four icospheres as one mesh, no hatching.
  TriangleMesh m;
  for (const Ball& b : balls) {
    const TriangleMesh ball = reference::icosphere(3, b.radius).mesh;
    const auto base = std::uint32_t(m.positions.size());
    for (const Vec3& p : ball.positions) m.positions.push_back(b.centre + p);
    for (auto t : ball.triangles) m.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  }
  const auto mesh = PolySmurf::fromMesh(std::move(m), "four small balls");
  LineArtOptions o;
  o.seeds.count = 0;
  const auto meshKept = lengths(lineArt(*mesh, camera, o));
  o.outlines.minLoopLength = 0.0;
  const auto meshAll = lengths(lineArt(*mesh, camera, o));
  print("mesh, kept", meshKept);
  print("mesh, minLoopLength 0", meshAll);
  ASSERT_EQ(meshKept.size(), 2u);
  ASSERT_EQ(meshAll.size(), 4u);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(meshAll[k], targets[k], 0.05 * targets[k]);
  EXPECT_EQ(meshKept[0], meshAll[2]);
  EXPECT_EQ(meshKept[1], meshAll[3]);
  // Image space: the same balls as analytic spheres, and one on the top edge of the picture
  // (its silhouette about 30 px around, half of it inside).
  std::vector<SmurfSet::Member> members;
  for (const Ball& b : balls) members.push_back({AnaSmurf::sphere(b.centre, b.radius), "ball " + std::to_string(members.size())});
  const Ray top = camera.ray(200.0, 0.0);
  const Vec3 edge = top.origin + (6.0 / -top.direction.z) * top.direction;
  members.push_back({AnaSmurf::sphere(edge, 0.05 * 30.0 / perimeter(edge, 0.05)), "edge"});
  const auto set = SmurfSet::create(std::move(members));
  OutlineOptions oo;
  const auto keptStrokes = outlineStrokes(*set, camera, oo);
  const auto kept = lengths(keptStrokes);
  const auto open = std::count_if(keptStrokes.begin(), keptStrokes.end(), [](const Stroke& st) {
    return std::hypot(st.points.back().first - st.points.front().first, st.points.back().second - st.points.front().second) > 3.0;
  });
  oo.minLoopLength = 0.0;
  const auto all = lengths(outlineStrokes(*set, camera, oo));
  print("image space, kept", kept);
  print("image space, minLoopLength 0", all);
  ASSERT_EQ(kept.size(), 3u);
  EXPECT_EQ(open, 1);
  ASSERT_EQ(all.size(), 5u);
  EXPECT_NEAR(kept[0], 15.0, 1.5);  // the open arc
  EXPECT_NEAR(kept[1], 25.0, 1.25);
  EXPECT_NEAR(kept[2], 40.0, 2.0);
}

}  // namespace
}  // namespace smurf

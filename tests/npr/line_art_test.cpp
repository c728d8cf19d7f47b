// Line art: visibility against closed-form occlusion, tone, SVG structure and determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <random>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>

#include "core/parallel_chunks.h"
#include "npr/outlines.h"
#include "npr/tone.h"
#include "smurf/smurf.h"
#include "sphere_tone.h"
#include "support/data_dir.h"
#include "support/sampling.h"
#include "support/temp_dir.h"

namespace smurf {
namespace {

// Two spheres as one mesh: radius 1 at (0, 0, 2) in front of radius 1.5 at the origin, seen
// from (0, 0, 8) down the z axis.
const Vec3 kFront(0, 0, 2), kBack(0, 0, 0);
TriangleMesh twoSpheres() {
  TriangleMesh a = reference::icosphere(4, 1.0).mesh, b = reference::icosphere(4, 1.5).mesh;
  for (Vec3& p : a.positions) p += kFront;
  const auto offset = std::uint32_t(a.positions.size());
  a.positions.insert(a.positions.end(), b.positions.begin(), b.positions.end());
  for (auto t : b.triangles) a.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  return a;
}

// Whether the segment from the eye to w passes through the front sphere (closed form).
bool hiddenByFront(const Vec3& eye, const Vec3& w, double radius) {
  const Vec3 d = w - eye, m = eye - kFront;
  const double a = glm::dot(d, d), b = 2 * glm::dot(m, d), c = glm::dot(m, m) - radius * radius;
  const double disc = b * b - 4 * a * c;
  if (disc <= 0.0) return false;
  const double t0 = (-b - std::sqrt(disc)) / (2 * a);
  return t0 > 0.0 && t0 < 1.0;
}

// The median turning of hatching strokes per 10 pixels along them (degrees), sampled every 2
// pixels: what ../shared/tools/lineart_stats.py reports as turn_per10px_median.
double medianTurningPer10px(const std::vector<Stroke>& strokes) {
  std::vector<double> turns;
  for (const Stroke& st : strokes) {
    if (st.kind != StrokeKind::Hatching) continue;
    std::vector<std::array<double, 2>> dirs;
    double carry = 0.0;
    for (std::size_t i = 0; i + 1 < st.points.size(); ++i) {
      const double dx = st.points[i + 1].first - st.points[i].first, dy = st.points[i + 1].second - st.points[i].second;
      const double len = std::hypot(dx, dy);
      if (len == 0.0) continue;
      double t = carry;
      for (; t < len; t += 2.0) dirs.push_back({dx / len, dy / len});
      carry = t - len;
    }
    for (std::size_t i = 0; i + 5 < dirs.size(); ++i) {
      const double c = dirs[i][0] * dirs[i + 5][0] + dirs[i][1] * dirs[i + 5][1];
      turns.push_back(std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / 3.14159265358979);
    }
  }
  if (turns.empty()) return 0.0;
  std::nth_element(turns.begin(), turns.begin() + std::ptrdiff_t(turns.size() / 2), turns.end());
  return turns[turns.size() / 2];
}

// The ellipsoid (1, 1.5, 2.2) of reference::ellipsoid(5, ..) with its vertices moved along
// their normals by up to `amplitude` mean edges, uniformly at random.
std::shared_ptr<PolySmurf> noisyEllipsoid(double amplitude, unsigned seed) {
  ReferenceMesh r = reference::ellipsoid(5, Vec3(1, 1.5, 2.2), 0.3, 4);
  const double e = meanEdgeLength(r.mesh);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-amplitude, amplitude);
  for (std::size_t v = 0; v < r.mesh.positions.size(); ++v) r.mesh.positions[v] += U(rng) * e * r.normal[v];
  return PolySmurf::fromMesh(r.mesh, "noisy ellipsoid");
}

// Issue #18 item 1: on a mesh with noise (an ellipsoid's vertices moved along their normals
// by up to a tenth of the mean edge, as a scan's are), strokes that follow the estimator's own
// field turn with the noise; the default field scale (the field smoothed at twice the stroke
// spacing) makes them follow the shape again, nearly as on the same mesh without noise.
TEST(LineArt, StrokesOnANoisyMeshFollowTheSmoothedField) {
  const auto s = noisyEllipsoid(0.1, 6);
  const Camera camera = Camera::framing(s->bounds(), Vec3(-0.3, -1, -0.5), Vec3(0, 0, 1), 30.0, 500, 500);
  LineArtOptions o;
  o.seeds.count = 3000;
  o.outlines.silhouettes = o.outlines.boundaries = false;
  const double smoothed = medianTurningPer10px(lineArt(*s, camera, o));
  o.hatching.fieldScale = 0.0;
  const double raw = medianTurningPer10px(lineArt(*s, camera, o));
  const double clean = medianTurningPer10px(lineArt(*PolySmurf::fromMesh(reference::ellipsoid(5, Vec3(1, 1.5, 2.2), 0.3, 4).mesh, "clean"), camera, o));
  std::printf("noisy ellipsoid: stroke turning per 10 px, median %.1f deg on the estimator's field, %.1f smoothed; clean %.1f\n",
              raw, smoothed, clean);
  // The clean ellipsoid's lines of curvature turn by themselves (5.5 degrees); the noise
  // added 7.0 to that (12.5 on the raw field, with the default turning limit), of which the
  // smoothed field keeps less than a third (1.8 today).
  EXPECT_LT(smoothed - clean, 0.3 * (raw - clean));
  EXPECT_GT(raw - clean, 4.0);
  o.hatching.fieldScale = std::nan("");
  EXPECT_THROW(lineArt(*s, camera, o), InvalidArgument);
}

// Issue #18, scans: a bump of the skin along the line of sight bends a stroke in the picture
// even where the field is smooth. Tone-driven strokes on a noisy mesh are traced and drawn on
// a smoothed copy (HatchingOptions::drawSmoothing): they turn less than on the mesh itself,
// and where the mesh is coarse in the picture the default draws them where they are traced.
TEST(LineArt, ToneStrokesOnANoisyMeshAreDrawnOnItsSmoothedCopy) {
  const auto s = noisyEllipsoid(0.25, 9);
  const Camera camera = Camera::framing(s->bounds(), Vec3(-0.3, -1, -0.5), Vec3(0, 0, 1), 30.0, 600, 600);
  LineArtOptions o;
  o.tone.placement = HatchPlacement::EvenTone;
  o.outlines.silhouettes = o.outlines.boundaries = false;
  o.hatching.drawSmoothing = 0;
  const auto traced = lineArt(*s, camera, o);
  o.hatching.drawSmoothing = 10;
  const auto drawn = lineArt(*s, camera, o);
  o.hatching.drawSmoothing = -1;
  const auto automatic = lineArt(*s, camera, o);
  const double a = medianTurningPer10px(traced), b = medianTurningPer10px(drawn), c = medianTurningPer10px(automatic);
  std::printf("noisy ellipsoid, --tone: stroke turning per 10 px, median %.1f deg drawn where traced, %.1f on the copy "
              "smoothed 10 times, %.1f by default\n", a, b, c);
  EXPECT_LT(b, 0.8 * a);
  EXPECT_LT(c, 0.9 * a);
  EXPECT_GT(drawn.size(), 100u);
  // Visibility is tested where each drawn point lies on the mesh. The copy lies partly inside
  // the noisy mesh: tested where they are drawn, those parts of the strokes would count as
  // hidden. Strokes on the copy stop less often (no bumps for the turning limit), so they
  // draw more ink than where they are traced: 1.40x today, and 1.07x when visibility was
  // tested at the drawn points (checked by mutation).
  auto inkLength = [](const std::vector<Stroke>& strokes) {
    double total = 0.0;
    for (const Stroke& st : strokes) {
      for (std::size_t i = 1; i < st.points.size(); ++i) {
        total += std::hypot(st.points[i].first - st.points[i - 1].first, st.points[i].second - st.points[i - 1].second);
      }
    }
    return total;
  };
  std::printf("hatching drawn: %.0f px where traced, %.0f px on the copy\n", inkLength(traced), inkLength(drawn));
  EXPECT_GT(inkLength(drawn), 1.2 * inkLength(traced));
  // Drawn points lie on the copy, near the mesh: within a few noise amplitudes of it.
  for (const Stroke& st : drawn) {
    for (const Vec3& w : st.world) {
      const Vec3 q = w / Vec3(1, 1.5, 2.2);
      ASSERT_NEAR(glm::length(q), 1.0, 0.05) << "a stroke point off the ellipsoid";
    }
  }
  // A coarse mesh (edges of 30 px and more in the picture): no smoothing by default.
  const auto coarse = PolySmurf::fromMesh(reference::ellipsoid(2, Vec3(1, 1.5, 2.2), 0.3, 4).mesh, "coarse ellipsoid");
  o.hatching.drawSmoothing = -1;
  const auto byDefault = lineArt(*coarse, camera, o);
  o.hatching.drawSmoothing = 0;
  const auto asTraced = lineArt(*coarse, camera, o);
  EXPECT_GT(asTraced.size(), 20u);
  ASSERT_EQ(byDefault.size(), asTraced.size());
  for (std::size_t i = 0; i < byDefault.size(); ++i) EXPECT_EQ(byDefault[i].points, asTraced[i].points);
}

// Strokes drawn on the smoothed copy keep their hidden parts removed on the mesh itself.
TEST(LineArt, StrokesDrawnOnTheSmoothedCopyStayHiddenBehindTheFrontSphere) {
  const auto s = PolySmurf::fromMesh(twoSpheres(), "two spheres");
  const Camera camera(Vec3(0, 0, 8), Vec3(0.0), Vec3(0, 1, 0), 30.0, 400, 400);
  LineArtOptions o;
  o.tone.placement = HatchPlacement::EvenTone;
  o.outlines.silhouettes = o.outlines.boundaries = false;
  o.hatching.drawSmoothing = 10;
  int onBack = 0, hidden = 0;
  for (const Stroke& st : lineArt(*s, camera, o)) {
    for (const Vec3& w : st.world) {
      if (std::fabs(glm::length(w - kBack) - 1.5) > 0.05) continue;  // on the front sphere
      ++onBack;
      hidden += hiddenByFront(camera.eye(), w, 0.97);
    }
  }
  EXPECT_GT(onBack, 100);
  EXPECT_EQ(hidden, 0);
}

// The same for an iso-surface: a CT-like density of an ellipsoid with noise per sample.
// Strokes that follow the kernel's own curvature turn with the noise; at the default field
// scale (curvature from the volume blurred at twice the stroke spacing) they follow the shape,
// in both placements.
TEST(LineArt, StrokesOnANoisyVolumeFollowTheFieldAtTheDrawingsScale) {
  Grid g;
  g.size = {49, 65, 89};
  g.spacing = Vec3(0.05);
  g.origin = Vec3(-1.2, -1.6, -2.2);
  auto density = [](const Vec3& x) { return 2.0 - glm::length(x / Vec3(1.0, 1.4, 2.0)); };
  std::vector<float> clean(g.sampleCount()), noisy(g.sampleCount());
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> U(-0.015f, 0.015f);
  for (int k = 0; k < g.size[2]; ++k) {
    for (int j = 0; j < g.size[1]; ++j) {
      for (int i = 0; i < g.size[0]; ++i) {
        const std::size_t n = g.index(i, j, k);
        clean[n] = float(density(g.toWorld(Vec3(i, j, k))));
        noisy[n] = clean[n] + U(rng);
      }
    }
  }
  const IsoOptions cubic{.kernel = Kernel::CatmullRom};
  const auto s = IsoSmurf::create(std::make_shared<SampledScalVolData>(g, noisy, "noisy"), 1.0, cubic);
  const auto c = IsoSmurf::create(std::make_shared<SampledScalVolData>(g, clean, "clean"), 1.0, cubic);
  const Camera camera = Camera::framing(s->bounds(), Vec3(-0.3, -1, -0.5), Vec3(0, 0, 1), 30.0, 400, 400);
  for (HatchPlacement placement : {HatchPlacement::LengthRule, HatchPlacement::EvenTone}) {
    LineArtOptions o;
    o.seeds.count = 2000;
    o.tone.placement = placement;
    o.outlines.silhouettes = o.outlines.boundaries = false;
    const double smoothed = medianTurningPer10px(lineArt(*s, camera, o));
    const double clean = medianTurningPer10px(lineArt(*c, camera, o));
    o.hatching.fieldScale = 0.0;
    const double raw = medianTurningPer10px(lineArt(*s, camera, o));
    std::printf("noisy ellipsoid volume, %s: stroke turning per 10 px, median %.1f deg on the kernel's field, %.1f at "
                "the drawing's scale; clean %.1f\n",
                placement == HatchPlacement::EvenTone ? "even tone" : "length rule", raw, smoothed, clean);
    EXPECT_GT(raw - clean, 4.0);
    EXPECT_LT(smoothed - clean, 0.3 * (raw - clean));
  }
}

TEST(LineArt, HiddenStrokesAreRemovedAgainstTheClosedForm) {
  const auto s = PolySmurf::fromMesh(twoSpheres(), "two spheres");
  const Camera camera(Vec3(0, 0, 8), Vec3(0.0), Vec3(0, 1, 0), 30.0, 400, 400);
  int drawn[2] = {0, 0};
  for (StrokeVisibility mode : {StrokeVisibility::RayCast, StrokeVisibility::DepthBuffer}) {
    LineArtOptions o;
    o.seeds.count = 4000;
    o.visibility = mode;
    const auto strokes = lineArt(*s, camera, o);
    int onBack = 0, hidden = 0, total = 0;
    for (const Stroke& st : strokes) {
      ASSERT_EQ(st.points.size(), st.world.size());
      for (const Vec3& w : st.world) {
        ++total;
        if (std::fabs(glm::length(w - kBack) - 1.5) > 0.02) continue;  // on the front sphere
        ++onBack;
        // Shrunk by the mesh's chord error (~1e-3) and the visibility tolerance: a point
        // clearly behind the front sphere must not be drawn.
        hidden += hiddenByFront(camera.eye(), w, 0.98);
      }
    }
    const bool buffered = mode == StrokeVisibility::DepthBuffer;
    drawn[buffered] = total;
    std::printf("%s: %zu strokes, %d points, %d on the back sphere, %d of them hidden\n",
                buffered ? "depth buffer" : "ray cast", strokes.size(), total, onBack, hidden);
    EXPECT_GT(onBack, 100);  // the back sphere shows around the front one
    EXPECT_EQ(hidden, 0);
  }
  // The paper's depth buffer keeps the points the exact test keeps, up to the pixels along
  // the front sphere's outline, where its farthest-of-four-pixels rule says "seen".
  EXPECT_NEAR(double(drawn[1]) / drawn[0], 1.0, 0.02);
}

TEST(LineArt, ToneDecidesStrokeLength) {
  // A headlight and no silhouette term: the sphere's centre faces the light (darkness 0,
  // no hatching) and hatching grows towards the rim.
  const auto s = PolySmurf::fromMesh(reference::icosphere(4).mesh, "sphere");
  const Camera camera(Vec3(0, 0, 6), Vec3(0.0), Vec3(0, 1, 0), 30.0, 400, 400);
  LineArtOptions o;
  o.tone.silhouetteWeight = 0.0;
  o.outlines.silhouettes = false;
  const auto strokes = lineArt(*s, camera, o);
  int centre = 0, rim = 0;
  for (const Stroke& st : strokes) {
    for (const Vec3& w : st.world) {
      const double facing = glm::dot(glm::normalize(w), glm::normalize(camera.eye() - w));
      centre += facing > 0.95;
      rim += facing < 0.5;
    }
  }
  EXPECT_EQ(centre, 0);  // darkness < 0.05 there: below the truncation of short strokes
  EXPECT_GT(rim, 100);
}

// Nearest distance from each point of a hatching stroke to a point of another stroke.
std::vector<double> neighbourDistances(const std::vector<Stroke>& strokes) {
  std::vector<double> out;
  for (std::size_t i = 0; i < strokes.size(); ++i) {
    if (strokes[i].kind != StrokeKind::Hatching) continue;
    for (const Vec3& p : strokes[i].world) {
      double best = 1e300;
      for (std::size_t j = 0; j < strokes.size(); ++j) {
        if (j == i || strokes[j].kind != StrokeKind::Hatching) continue;
        for (const Vec3& q : strokes[j].world) best = std::min(best, glm::length(p - q));
      }
      if (best < 1e300) out.push_back(best);
    }
  }
  return out;
}

TEST(LineArt, EvenlySpacedStrokesNeitherClumpNorCross) {
  const auto s = PolySmurf::fromMesh(reference::icosphere(5).mesh, "sphere");
  const Camera camera(Vec3(0, 0, 6), Vec3(0.0), Vec3(0, 1, 0), 30.0, 300, 300);
  LineArtOptions o;
  o.seeds.count = 3000;
  o.outlines.silhouettes = false;
  o.hatching.crossHatching = false;
  o.tone.silhouetteWeight = 0.6;  // strokes everywhere but the very centre
  const auto random = neighbourDistances(lineArt(*s, camera, o));
  o.seeds.separation = 0.08;
  const auto evenStrokes = lineArt(*s, camera, o);
  const auto even = neighbourDistances(evenStrokes);
  auto stats = [](const std::vector<double>& d) {
    double mean = 0, var = 0, mn = 1e300;
    for (double x : d) mean += x, mn = std::min(mn, x);
    mean /= double(d.size());
    for (double x : d) var += (x - mean) * (x - mean);
    return std::array<double, 3>{mean, std::sqrt(var / double(d.size())) / mean, mn};
  };
  const auto r = stats(random), e = stats(even);
  std::printf("neighbour distance: random mean %.4f CV %.2f min %.4f; even (separation 0.08) mean %.4f CV %.2f min %.4f\n",
              r[0], r[1], r[2], e[0], e[1], e[2]);
  ASSERT_GT(even.size(), 200u);
  // Stroke points of different strokes keep about half the separation (the stop distance;
  // sampling between the polyline's points makes it a little less).
  EXPECT_GT(e[2], 0.3 * 0.08);
  EXPECT_LT(r[2], e[2]);   // random placement clumps
  EXPECT_LT(e[1], r[1]);   // and its spacing varies more
  // Jobard-Lefer seeding (new lines one separation beside the drawn ones): neighbouring
  // strokes about one separation apart, the spacing even (measured: mean 0.074, CV 0.16).
  EXPECT_NEAR(e[0], 0.08, 0.012);
  EXPECT_LT(e[1], 0.2);
}

class LineArtFiles : public testing::TempDirTest {};

// Polyline lengths (viewBox pixels) of an SVG written by writeSvg, and the number of polylines.
std::vector<double> svgPolylineLengths(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string a((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::regex polyline(R"re(<polyline points="([^"]*)"/>)re");
  std::vector<double> lengths;
  for (auto it = std::sregex_iterator(a.begin(), a.end(), polyline); it != std::sregex_iterator(); ++it) {
    std::istringstream pts((*it)[1].str());
    double x, y, px = 0, py = 0, length = 0;
    char comma;
    bool first = true;
    while (pts >> x >> comma >> y) {
      if (!first) length += std::hypot(x - px, y - py);
      px = x;
      py = y;
      first = false;
    }
    lengths.push_back(length);
  }
  return lengths;
}

// Issue #18 item 5: plotter output holds no polyline under the minimum length (here 2.5 mm,
// 10 pixels at 0.25 mm each); without the minimum there are such polylines to drop.
TEST_F(LineArtFiles, SvgLeavesOutPolylinesUnderTheMinimumLength) {
  const auto s = PolySmurf::fromMesh(reference::torus(64, 32).mesh, "torus");
  const auto camera = Camera::framing(s->bounds(), Vec3(-0.4, -1, -0.8), Vec3(0, 0, 1), 30.0, 320, 240);
  LineArtOptions o;
  o.seeds.count = 1500;
  const auto strokes = lineArt(*s, camera, o);
  writeSvg(strokes, 320, 240, dir_ / "all.svg");
  writeSvg(strokes, 320, 240, dir_ / "long.svg", 0.25, 0.25, 0.05, 2.5);
  const auto all = svgPolylineLengths(dir_ / "all.svg"), kept = svgPolylineLengths(dir_ / "long.svg");
  const auto shortOnes = std::count_if(all.begin(), all.end(), [](double l) { return l < 10.0; });
  EXPECT_GT(shortOnes, 10);
  EXPECT_EQ(kept.size(), all.size() - std::size_t(shortOnes));
  // (0.05 px: the points are written rounded to 0.01 px.)
  for (double l : kept) EXPECT_GE(l, 10.0 - 0.05);
  EXPECT_THROW(writeSvg(strokes, 320, 240, dir_ / "bad.svg", 0.25, 0.25, 0.05, -1.0), InvalidArgument);
  EXPECT_FALSE(std::filesystem::exists(dir_ / "bad.svg"));
}

TEST_F(LineArtFiles, SvgIsWellFormedDeterministicAndWithoutDuplicateSegments) {
  const auto s = PolySmurf::fromMesh(reference::torus(64, 32).mesh, "torus");
  const auto camera = Camera::framing(s->bounds(), Vec3(-0.4, -1, -0.8), Vec3(0, 0, 1), 30.0, 320, 240);
  LineArtOptions o;
  o.seeds.count = 1500;
  writeSvg(lineArt(*s, camera, o), 320, 240, dir_ / "a.svg");
  writeSvg(lineArt(*s, camera, o), 320, 240, dir_ / "b.svg");
  o.seeds.randomSeed = 2;
  writeSvg(lineArt(*s, camera, o), 320, 240, dir_ / "c.svg");
  auto read = [&](const char* n) {
    std::ifstream in(dir_ / n, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  const std::string a = read("a.svg");
  EXPECT_EQ(a, read("b.svg"));  // a fixed seed gives identical output
  EXPECT_NE(a, read("c.svg"));
  // Structure: the XML declaration, one svg element in millimetres, three groups, and
  // polylines whose points are number pairs.
  EXPECT_EQ(a.rfind("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"80mm\" height=\"60mm\"", 0), 0u);
  EXPECT_EQ(a.substr(a.size() - 7), "</svg>\n");
  for (const char* g : {"hatching", "silhouettes", "boundaries"}) EXPECT_NE(a.find("<g id=\"" + std::string(g) + "\""), std::string::npos);
  std::size_t opened = 0, closed = 0;
  for (std::size_t p = a.find("<g "); p != std::string::npos; p = a.find("<g ", p + 1)) ++opened;
  for (std::size_t p = a.find("</g>"); p != std::string::npos; p = a.find("</g>", p + 1)) ++closed;
  EXPECT_EQ(opened, 3u);
  EXPECT_EQ(closed, 3u);
  const std::regex polyline(R"re(<polyline points="([^"]*)"/>)re");
  const std::regex pair(R"(^-?[0-9.e+-]+,-?[0-9.e+-]+$)");
  std::set<std::string> segments;
  int lines = 0, duplicates = 0;
  for (auto it = std::sregex_iterator(a.begin(), a.end(), polyline); it != std::sregex_iterator(); ++it) {
    ++lines;
    std::istringstream pts((*it)[1].str());
    std::string prev, cur;
    while (pts >> cur) {
      ASSERT_TRUE(std::regex_match(cur, pair)) << cur;
      if (!prev.empty()) {
        const std::string seg = std::min(prev, cur) + " " + std::max(prev, cur);
        duplicates += !segments.insert(seg).second;
      }
      prev = cur;
    }
  }
  EXPECT_GT(lines, 200);
  EXPECT_EQ(duplicates, 0);
  // Rendered by librsvg (Debian's librsvg2-bin, which scripts/setup-debian.sh installs; on
  // CI it must be there): the picture has ink where the strokes are.
  const bool rsvg = std::system("command -v rsvg-convert > /dev/null 2>&1") == 0;
  if (std::getenv("CI")) {
    EXPECT_TRUE(rsvg) << "rsvg-convert missing on CI";
  }
  if (rsvg) {
    const std::string cmd = "rsvg-convert -b white -o " + (dir_ / "a.png").string() + " " + (dir_ / "a.svg").string();
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    const Image png = readImage(dir_ / "a.png");
    int ink = 0;
    for (int y = 0; y < png.height(); ++y)
      for (int x = 0; x < png.width(); ++x) ink += png.at(x, y).x < 0.5;
    EXPECT_GT(ink, png.width() * png.height() / 100) << "the rendered SVG is blank";
  }
  EXPECT_THROW(writeSvg({}, 0, 10, dir_ / "x.svg"), InvalidArgument);
}

// Image-space outlines of analytic surfaces against their closed-form projections.
// Camera on the z axis at distance d looking at the origin: a cone of half-angle alpha
// around the axis projects to a circle of radius f tan(alpha) about the picture's centre.
struct AxisView {
  double d = 6.0, fov = 40.0;
  int size = 400;
  Camera camera() const { return Camera(Vec3(0, 0, d), Vec3(0.0), Vec3(0, 1, 0), fov, size, size); }
  double radiusOf(double alpha) const {
    return 0.5 * size / std::tan(0.5 * fov * 3.14159265358979323846 / 180.0) * std::tan(alpha);
  }
  double distance(const std::pair<double, double>& p) const {
    return std::hypot(p.first - 0.5 * size, p.second - 0.5 * size);
  }
};

TEST(Outlines, SphereSilhouetteIsTheProjectedCircle) {
  const AxisView v;
  const auto sphere = AnaSmurf::sphere(Vec3(0.0), 1.0);
  const double expected = v.radiusOf(std::asin(1.0 / v.d));
  const auto strokes = outlineStrokes(*sphere, v.camera());
  ASSERT_EQ(strokes.size(), 1u);
  const Stroke& s = strokes[0];
  EXPECT_EQ(s.kind, StrokeKind::Silhouette);
  EXPECT_EQ(s.points.front(), s.points.back());  // one closed loop
  double worst = 0.0;
  for (const auto& p : s.points) worst = std::max(worst, std::fabs(v.distance(p) - expected));
  std::printf("sphere outline: %zu points, radius %.2f px, max deviation %.4f px\n", s.points.size(), expected, worst);
  EXPECT_GT(s.points.size(), 2.0 * 3.14 * expected / 2.0 * 0.9);  // about one point per grid edge
  EXPECT_LT(worst, 0.05);  // 6 bisections of a 2-pixel grid edge: 1/16 px along it at worst
}

TEST(Outlines, TorusFromItsAxisShowsTwoCircles) {
  AxisView v;
  v.d = 10.0;  // both rims inside the picture
  const double R = 2.0, r = 0.5;
  const auto torus = AnaSmurf::torus(R, r);
  // In a meridian plane the eye sees the tube's circle between the tangents from the eye.
  const double toCentre = std::atan(R / v.d), half = std::asin(r / std::hypot(R, v.d));
  const double outer = v.radiusOf(toCentre + half), inner = v.radiusOf(toCentre - half);
  int onOuter = 0, onInner = 0;
  double worst = 0.0;
  for (const Stroke& s : outlineStrokes(*torus, v.camera())) {
    EXPECT_EQ(s.kind, StrokeKind::Silhouette);
    for (const auto& p : s.points) {
      const double dOuter = std::fabs(v.distance(p) - outer), dInner = std::fabs(v.distance(p) - inner);
      (dOuter < dInner ? onOuter : onInner)++;
      worst = std::max(worst, std::min(dOuter, dInner));
    }
  }
  std::printf("torus outlines: %d points outer, %d inner, max deviation %.4f px\n", onOuter, onInner, worst);
  EXPECT_GT(onInner, 100);  // the hole's rim is found as well as the outer rim
  EXPECT_GT(onOuter, onInner);
  EXPECT_LT(worst, 0.05);
}

// Tone-driven line art hands its tone target's lattice (a ray through the centre of every
// other pixel) to the outlines as their search grid: the same closed forms hold, on a grid
// half a pixel off the outlines' own (so the points differ from those of their own grid).
TEST(Outlines, ToneLatticeAsTheGridFindsTheSameCurves) {
  AxisView v;
  v.size = 401;  // odd: the lattice's last column and row are a pixel from the one before
  const auto sphere = AnaSmurf::sphere(Vec3(0.0), 1.0);
  const LineArtOptions o;
  const detail::ToneTarget target = detail::toneTarget(*sphere, v.camera(), o, true);
  ASSERT_FALSE(target.lattice.empty());
  const auto strokes = detail::outlineStrokes(*sphere, v.camera(), o.outlines, &target);
  ASSERT_EQ(strokes.size(), 1u);
  EXPECT_EQ(strokes[0].points.front(), strokes[0].points.back());
  const double expected = v.radiusOf(std::asin(1.0 / v.d));
  double worst = 0.0;
  for (const auto& p : strokes[0].points) worst = std::max(worst, std::fabs(v.distance(p) - expected));
  EXPECT_LT(worst, 0.05);
  EXPECT_NE(strokes[0].points, outlineStrokes(*sphere, v.camera())[0].points);
  // Two spheres of a set, off the axis: the boundary where they meet lies on both (a lattice
  // read with rows and columns swapped would put it elsewhere).
  const auto set = SmurfSet::create({{AnaSmurf::sphere(Vec3(-0.5, 0, 0), 1.0), "left"},
                                     {AnaSmurf::sphere(Vec3(0.5, 0, 0.3), 0.9), "right"}});
  const detail::ToneTarget setTarget = detail::toneTarget(*set, v.camera(), o, true);
  int boundary = 0;
  for (const Stroke& s : detail::outlineStrokes(*set, v.camera(), o.outlines, &setTarget)) {
    if (s.kind != StrokeKind::Boundary) continue;
    for (const Vec3& w : s.world) {
      ++boundary;
      EXPECT_LT(std::fabs(glm::length(w - Vec3(-0.5, 0, 0)) - 1.0) + std::fabs(glm::length(w - Vec3(0.5, 0, 0.3)) - 0.9), 0.02);
    }
  }
  EXPECT_GT(boundary, 50);
}

TEST(Outlines, WhereMembersOfASetMeetIsABoundaryOnBothSurfaces) {
  const AxisView v;
  const Vec3 c1(-0.5, 0, 0), c2(0.5, 0, 0.3);
  const auto setPtr = SmurfSet::create({{AnaSmurf::sphere(c1, 1.0), "left"}, {AnaSmurf::sphere(c2, 0.9), "right"}});
  const SmurfSet& set = *setPtr;
  int boundary = 0;
  double worst = 0.0;
  for (const Stroke& s : outlineStrokes(set, v.camera())) {
    if (s.kind != StrokeKind::Boundary) continue;
    for (const Vec3& w : s.world) {
      ++boundary;
      // The nearer side's point lies on its own sphere and within a bisection step of the other.
      worst = std::max(worst, std::min(std::fabs(glm::length(w - c1) - 1.0), std::fabs(glm::length(w - c2) - 0.9)));
      EXPECT_LT(std::fabs(glm::length(w - c1) - 1.0) + std::fabs(glm::length(w - c2) - 0.9), 0.02);
    }
  }
  std::printf("set: %d boundary points where the spheres meet, max deviation %.2e\n", boundary, worst);
  EXPECT_GT(boundary, 50);
  OutlineOptions tooFine;
  tooFine.spacing = 0.1;
  EXPECT_THROW(outlineStrokes(set, v.camera(), tooFine), InvalidArgument);
}

// How much of the circle of radius `radius` px about the picture's centre the outline points
// within `tolerance` px of it cover: the fraction of 90 equal angular bins that hold one.
double circleCover(const std::vector<Stroke>& strokes, const AxisView& v, double radius, double tolerance) {
  std::array<bool, 90> bins{};
  for (const Stroke& s : strokes) {
    for (const auto& p : s.points) {
      if (std::fabs(v.distance(p) - radius) > tolerance) continue;
      const double a = std::atan2(p.second - 0.5 * v.size, p.first - 0.5 * v.size);
      bins[std::min(89, int((a + 3.14159265358979323846) / (2 * 3.14159265358979323846) * 90))] = true;
    }
  }
  return double(std::count(bins.begin(), bins.end(), true)) / 90.0;
}

// One surface, two sheets, both grazing where one occludes the other: a sphere in front of a
// larger one whose rim lies just outside it in the picture, so that every sample beyond the
// front sphere's rim lands on the back sphere at a facing of about 0.24. The depth jumps by
// 3.4 units there, far more than either sheet's slope explains: the front rim is an outline
// all around (counting two grazing samples as one sheet lost all of it).
TEST(Outlines, TwoGrazingSheetsOfOneSurfaceStillDiffer) {
  const AxisView v;
  const double back = 4.0, rFront = 1.0;
  const double alpha = std::asin(rFront / v.d);                // the front rim's angular radius
  const double rBack = (v.d + back) * std::sin(alpha / 0.97);  // the back rim 3% outside it
  const auto spheres = AnaSmurf::implicit(
      [=](const auto& p) {
        return (sqr(p.x) + sqr(p.y) + sqr(p.z) - rFront * rFront) * (sqr(p.x) + sqr(p.y) + sqr(p.z + back) - rBack * rBack);
      },
      Bounds{Vec3(-rBack - 0.1, -rBack - 0.1, -back - rBack - 0.1), Vec3(rBack + 0.1, rBack + 0.1, rFront + 0.1)}, {},
      "two spheres");
  const auto strokes = outlineStrokes(*spheres, v.camera());
  const double front = v.radiusOf(alpha), outer = v.radiusOf(std::asin(rBack / (v.d + back)));
  const double frontCover = circleCover(strokes, v, front, 0.05), backCover = circleCover(strokes, v, outer, 0.05);
  std::printf("front rim (%.1f px) covered %.2f, back rim (%.1f px) %.2f\n", front, frontCover, outer, backCover);
  EXPECT_EQ(frontCover, 1.0);
  EXPECT_EQ(backCover, 1.0);
}

// Hysteresis: a flat disc (an oblate ellipsoid facing the eye, half-thickness 0.02) in front
// of a plane, one implicit surface. The full test asks for a jump of about 0.07 from the rim
// to the plane (minJump of the depth, 0.06, plus the plane's slope), the weak one for about
// 0.035. With the plane tilted, 0.05 behind the rim at x = -1 and 0.11 at x = 1, the rim is
// still one outline all around; with the plane 0.05 behind it all around, no rim outline
// (weak crossings never start one).
TEST(Outlines, HysteresisBridgesAFadingJumpButStartsNoOutline) {
  const AxisView v;
  const double c = 0.02;
  auto discOverPlane = [c](double gap, double tilt) {
    return AnaSmurf::implicit(
        [=](const auto& p) { return (sqr(p.x) + sqr(p.y) + sqr(p.z / c) - 1.0) * (p.z + gap + tilt * p.x); },
        Bounds{Vec3(-2, -2, -1), Vec3(2, 2, 0.5)}, {}, "disc over a plane");
  };
  // The ellipsoid's silhouette seen from (0, 0, d) lies at z = c^2 / d.
  const double z = c * c / v.d, rho = std::sqrt(1.0 - sqr(c / v.d)), rim = v.radiusOf(std::atan(rho / (v.d - z)));
  const double cover = circleCover(outlineStrokes(*discOverPlane(0.08, 0.03), v.camera()), v, rim, 0.05);
  const double none = circleCover(outlineStrokes(*discOverPlane(0.05, 0.0), v.camera()), v, rim, 0.5);
  // Weak crossings only bridge: with the plane 0.05 + 0.045 x behind the rim (0.005 at
  // x = -1), the jump passes the full test for x > 0.35 and the weak one for x > -0.33. The
  // outline stops where the full test stops passing; it does not run on along the weak part.
  double least = 1e9;  // the outline's least x on the rim, in disc radii
  for (const Stroke& s : outlineStrokes(*discOverPlane(0.05, 0.045), v.camera())) {
    for (const auto& p : s.points) {
      if (std::fabs(v.distance(p) - rim) < 0.5) least = std::min(least, (p.first - 0.5 * v.size) / rim);
    }
  }
  std::printf("disc rim over a tilted plane covered %.2f; over a close plane %.2f; fading out down to x = %.3f\n",
              cover, none, least);
  EXPECT_EQ(cover, 1.0);
  EXPECT_EQ(none, 0.0);
  EXPECT_GT(least, 0.2);
  EXPECT_LT(least, 0.5);
}

// The generic line-art path draws the outlines it is asked for, and only those.
TEST(Outlines, LineArtOfAnySurfaceIncludesThem) {
  const AxisView v;
  const auto torus = AnaSmurf::torus(2.0, 0.5);
  LineArtOptions o;
  o.seeds.count = 300;
  auto count = [&](StrokeKind kind) {
    int n = 0;
    for (const Stroke& s : lineArt(*torus, v.camera(), o)) n += s.kind == kind;
    return n;
  };
  EXPECT_GE(count(StrokeKind::Silhouette), 2);
  o.outlines.silhouettes = false;
  EXPECT_EQ(count(StrokeKind::Silhouette), 0);
  EXPECT_GT(count(StrokeKind::Hatching), 10);
  // outlineStrokes itself honours the kinds asked for.
  EXPECT_TRUE(outlineStrokes(*torus, v.camera(), o.outlines).empty());
  o.outlines.boundaries = false;
  o.outlines.silhouettes = true;
  EXPECT_GE(outlineStrokes(*torus, v.camera(), o.outlines).size(), 2u);
}

// Line art's two jobs at once (detail::parallelInvoke): both run to the end, their own loops
// included, one after the other in order on one thread, and an exception of either reaches
// the caller.
TEST(Parallel, InvokeRunsBothJobsAndRethrows) {
  for (int threads : {1, 2, 0}) {
    std::vector<int> order;
    std::mutex orderMutex;
    std::atomic<long> sumF{0}, sumG{0};
    auto loop = [&](std::atomic<long>& sum) {
      detail::parallelChunks(10000, 16, threads, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) sum += long(i);
      });
    };
    detail::parallelInvoke(
        threads,
        [&] {
          loop(sumF);
          const std::lock_guard<std::mutex> lock(orderMutex);
          order.push_back(1);
        },
        [&] {
          loop(sumG);
          const std::lock_guard<std::mutex> lock(orderMutex);
          order.push_back(2);
        });
    EXPECT_EQ(sumF.load(), 10000L * 9999 / 2) << threads;
    EXPECT_EQ(sumG.load(), 10000L * 9999 / 2) << threads;
    ASSERT_EQ(order.size(), 2u);
    if (threads == 1) {
      EXPECT_EQ(order, (std::vector<int>{1, 2}));
    }
    EXPECT_THROW(detail::parallelInvoke(threads, [] { throw InvalidArgument("f"); }, [] {}), InvalidArgument);
    EXPECT_THROW(detail::parallelInvoke(threads, [] {}, [] { throw InvalidArgument("g"); }), InvalidArgument);
  }
}

// parallelInvoke runs its first job on the calling thread (where the heap the caller warmed
// serves its allocations), on any thread count; where both jobs throw, the first job's
// exception is the one rethrown.
TEST(Parallel, InvokeRunsTheFirstJobOnTheCallingThread) {
  struct FromF {};
  struct FromG {};
  for (int threads : {1, 2, 0}) {
    const std::thread::id caller = std::this_thread::get_id();
    std::thread::id ranF;
    std::atomic<bool> ranG{false};
    detail::parallelInvoke(threads, [&] { ranF = std::this_thread::get_id(); }, [&] { ranG = true; });
    EXPECT_EQ(ranF, caller) << threads;
    EXPECT_TRUE(ranG) << threads;
    EXPECT_THROW(detail::parallelInvoke(threads, [] { throw FromF{}; }, [] { throw FromG{}; }), FromF) << threads;
  }
}

// reserveFaulted reserves (the storage then used in place) and faults in only the storage past
// the elements: a vector's elements and a string's characters are kept, whatever the size.
TEST(Parallel, ReserveFaultedReservesAndKeepsWhatIsThere) {
  setMaxThreads(2);
  for (std::size_t n : {std::size_t(10), std::size_t(1) << 16, std::size_t(3) << 20}) {
    std::vector<std::uint64_t> v(1000);
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = 0x9e3779b97f4a7c15ull * (i + 1);
    detail::reserveFaulted(v, n + 1000);
    ASSERT_GE(v.capacity(), n + 1000);
    ASSERT_EQ(v.size(), 1000u);
    std::size_t wrong = 0;
    for (std::size_t i = 0; i < v.size(); ++i) wrong += v[i] != 0x9e3779b97f4a7c15ull * (i + 1);
    EXPECT_EQ(wrong, 0u) << n;
    const std::uint64_t* storage = v.data();
    v.resize(n + 1000, 7u);
    EXPECT_EQ(v.data(), storage);
    EXPECT_EQ(v.back(), 7u);
    std::string s(333, 'x');
    detail::reserveFaulted(s, n + 333);
    ASSERT_GE(s.capacity(), n + 333);
    EXPECT_EQ(s, std::string(333, 'x'));
    EXPECT_EQ(s.c_str()[333], '\0');
  }
  std::vector<double> empty;
  detail::reserveFaulted(empty, 0);
  EXPECT_TRUE(empty.empty());
  setMaxThreads(0);
}

// Tracing on the worker threads gives the strokes of the one-thread run, in the same order.
TEST(LineArt, ThreadsDoNotChangeTheStrokes) {
  const auto mesh = PolySmurf::fromMesh(twoSpheres(), "two spheres");
  const auto torus = AnaSmurf::torus(2.0, 0.5);
  const Camera camera(Vec3(0, 3, 8), Vec3(0.0), Vec3(0, 1, 0), 30.0, 300, 300);
  LineArtOptions one, two;
  one.seeds.count = two.seeds.count = 1500;
  one.threads = one.outlines.threads = 1;
  two.threads = two.outlines.threads = 2;
  auto same = [](const std::vector<Stroke>& a, const std::vector<Stroke>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (a[i].kind != b[i].kind || a[i].points != b[i].points || a[i].world != b[i].world) return false;
    }
    return true;
  };
  EXPECT_TRUE(same(lineArt(*mesh, camera, one), lineArt(*mesh, camera, two)));
  EXPECT_TRUE(same(lineArt(*torus, camera, one), lineArt(*torus, camera, two)));
  // Tone-driven line art of an iso-surface: on two threads its curvature field (the volume
  // blurred) is made beside the tone target, and its outlines beside the hatching.
  Grid g;
  g.size = {40, 40, 40};
  g.spacing = Vec3(0.1);
  g.origin = Vec3(-1.95);
  const auto density = testing::sampled(g, [](const Vec3& x) { return 2.0 - glm::length(x / Vec3(1.0, 1.3, 1.6)); });
  const auto iso = IsoSmurf::create(density, 1.0, {.kernel = Kernel::BSpline});
  one.tone.placement = two.tone.placement = HatchPlacement::EvenTone;
  const auto toneOne = lineArt(*iso, camera, one);
  EXPECT_GT(toneOne.size(), 20u);
  EXPECT_TRUE(same(toneOne, lineArt(*iso, camera, two)));
  EXPECT_TRUE(same(lineArt(*torus, camera, one), lineArt(*torus, camera, two)));
  // The mesh's: its field beside the target, a smoothed copy, the hatching beside the outlines.
  const auto toneMesh = lineArt(*mesh, camera, one);
  EXPECT_GT(toneMesh.size(), 20u);
  EXPECT_TRUE(same(toneMesh, lineArt(*mesh, camera, two)));
}

// One entry for every family: a mesh held as a Smurf draws exactly what it draws held as a
// PolySmurf (the mesh path, picked through Smurf::asMesh), and not the generic path's picture.
TEST(LineArt, OneEntryWhateverTheStaticType) {
  const auto mesh = PolySmurf::fromMesh(twoSpheres(), "two spheres");
  const Smurf& asSmurf = *mesh;
  const std::shared_ptr<const Smurf> shared = mesh;
  const Camera camera(Vec3(0, 3, 8), Vec3(0.0), Vec3(0, 1, 0), 30.0, 300, 300);
  LineArtOptions o;
  o.seeds.count = 800;
  const auto direct = lineArt(*mesh, camera, o);
  const auto viaBase = lineArt(asSmurf, camera, o);
  const auto viaShared = lineArt(*shared, camera, o);
  ASSERT_GT(direct.size(), 50u);
  ASSERT_EQ(direct.size(), viaBase.size());
  ASSERT_EQ(direct.size(), viaShared.size());
  for (std::size_t i = 0; i < direct.size(); ++i) {
    EXPECT_EQ(direct[i].points, viaBase[i].points) << i;
    EXPECT_EQ(direct[i].points, viaShared[i].points) << i;
  }
  EXPECT_EQ(mesh->asMesh(), mesh.get());
  EXPECT_EQ(AnaSmurf::torus(2.0, 0.5)->asMesh(), nullptr);
  // The mesh path draws the mesh's silhouette edges as their own strokes.
  EXPECT_TRUE(std::any_of(direct.begin(), direct.end(), [](const Stroke& s) { return s.kind == StrokeKind::Silhouette; }));
}

// Tone matching: the rasterised ink of each 16x16 tile on a sphere follows the target
// darkness 1 - n . l (computed here from the closed-form normal), clearly better than the
// paper's length rule with the same seeds.
TEST(LineArt, ToneMatchingFollowsTheTargetInk) {
  const double R = 1.4;
  const auto ico = PolySmurf::fromMesh(reference::icosphere(4, R).mesh, "icosphere");
  const Camera camera(Vec3(0, 0, 6), Vec3(0.0), Vec3(0, 1, 0), 30.0, 400, 400);
  const Vec3 light = glm::normalize(Vec3(-0.6, 0.8, 1.0));
  auto toneError = [&](bool matching) {
    LineArtOptions o;
    o.seeds.count = 16000;
    o.tone.silhouetteWeight = 0.0;
    o.tone.light = light;
    o.tone.placement = matching ? HatchPlacement::ToneMatching : HatchPlacement::LengthRule;
    const Image image = rasterize(lineArt(*ico, camera, o), 400, 400, 1.0);
    const testing::SphereTone t = testing::sphereTone(camera, R, light, image, [](double dark) { return dark; });
    EXPECT_GT(t.tiles, 200);
    return t.meanError;
  };
  const double paper = toneError(false), matched = toneError(true);
  std::printf("mean absolute tone error over tiles: paper's rule %.3f, tone matching %.3f\n", paper, matched);
  EXPECT_LT(matched, 0.06);
  EXPECT_LT(matched, 0.6 * paper);
}

// The paper's curvature-thresholded density: the more curved of the two spheres gets
// curvatureBoost times the seeds per area, the other keeps its density.
TEST(LineArtSeeds, CurvatureThresholdRaisesTheDensityWhereCurved) {
  const auto s = PolySmurf::fromMesh(twoSpheres(), "two spheres");
  const Camera camera(Vec3(0, 0, 8), Vec3(0.0), Vec3(0, 1, 0), 30.0, 400, 400);
  auto perArea = [&](const LineArtOptions& o) {
    int front = 0, back = 0;
    for (const SurfaceSample& q : lineArtSeeds(*s, camera, o)) {
      (std::fabs(glm::length(q.position - kBack) - 1.5) < 0.01 ? back : front)++;  // they intersect
    }
    const double pi = 3.14159265358979;
    return std::pair{front / (4 * pi * 1.0), back / (4 * pi * 1.5 * 1.5)};
  };
  LineArtOptions o;
  o.seeds.count = 20000;
  o.seeds.maxPerFace = 100;  // no cap in the way
  const auto plain = perArea(o);
  // k * diagonal: front sphere 1 * 6.18, back 0.67 * 6.18; a threshold of 5 boosts the front.
  o.seeds.curvatureThreshold = 5.0;
  o.seeds.curvatureBoost = 3.0;
  const auto boosted = perArea(o);
  std::printf("seeds per area, front/back: plain %.0f/%.0f, boosted %.0f/%.0f\n", plain.first, plain.second,
              boosted.first, boosted.second);
  EXPECT_NEAR(boosted.first / plain.first, 3.0, 0.15);
  EXPECT_NEAR(boosted.second / plain.second, 1.0, 0.05);
}

// Distance falloff 1: the fraction of seeds kept at distance d is (d0 / d)^2 (capped at 1).
TEST(LineArtSeeds, DistanceFalloffThinsFarSeeds) {
  TriangleMesh plane;  // y = 0, x in [-2, 2], z in [-30, 0], 4 x 120 quads
  for (int j = 0; j <= 120; ++j)
    for (int i = 0; i <= 4; ++i) plane.positions.push_back(Vec3(-2.0 + i, 0.0, -0.25 * j));
  for (std::uint32_t j = 0; j < 120; ++j)
    for (std::uint32_t i = 0; i < 4; ++i) {
      const std::uint32_t a = j * 5 + i;
      plane.triangles.push_back({a, a + 1, a + 6});
      plane.triangles.push_back({a, a + 6, a + 5});
    }
  const auto s = PolySmurf::fromMesh(plane, "plane");
  const Camera camera(Vec3(0, 3, 4), Vec3(0, 0, -15), Vec3(0, 1, 0), 60.0, 400, 400);
  const double d0 = glm::length(s->bounds().center() - camera.eye());
  LineArtOptions o;
  o.seeds.count = 60000;
  o.seeds.maxPerFace = 1000;
  const auto all = lineArtSeeds(*s, camera, o);
  o.seeds.distanceFalloff = 1.0;
  const auto kept = lineArtSeeds(*s, camera, o);
  // Per band of z: kept / all against the mean expected fraction in the band.
  for (double z0 : {-3.0, -12.0, -21.0, -28.0}) {
    double expected = 0.0;
    int n = 0, k = 0;
    for (const auto& q : all) {
      if (q.position.z > z0 || q.position.z < z0 - 2.0) continue;
      ++n;
      expected += std::min(1.0, std::pow(d0 / glm::length(q.position - camera.eye()), 2.0));
    }
    for (const auto& q : kept) k += q.position.z <= z0 && q.position.z >= z0 - 2.0;
    ASSERT_GT(n, 500);
    EXPECT_NEAR(double(k) / n, expected / n, 0.05) << "band at z = " << z0;
  }
}

// Every option out of range is an error that names it.
TEST(LineArt, BadOptionsNameTheField) {
  const auto s = PolySmurf::fromMesh(twoSpheres(), "two spheres");
  const Camera camera(Vec3(0, 0, 8), Vec3(0.0), Vec3(0, 1, 0), 30.0, 100, 100);
  const std::vector<std::pair<const char*, std::function<void(LineArtOptions&)>>> bad = {
      {"hatching.strokeLength", [](LineArtOptions& o) { o.hatching.strokeLength = -1; }},
      {"tone.silhouetteWeight", [](LineArtOptions& o) { o.tone.silhouetteWeight = 2; }},
      {"hatching.minFraction", [](LineArtOptions& o) { o.hatching.minFraction = 1; }},
      {"tone.light", [](LineArtOptions& o) { o.tone.light = Vec3(std::nan(""), 0, 0); }},
      {"seeds.separation", [](LineArtOptions& o) { o.seeds.separation = -1; }},
      {"pen.widthPixels", [](LineArtOptions& o) { o.pen.widthPixels = 0; }},
      {"tone.window", [](LineArtOptions& o) { o.tone.window = -1; }},
      {"seeds.curvatureThreshold", [](LineArtOptions& o) { o.seeds.curvatureThreshold = -1; }},
      {"seeds.curvatureBoost", [](LineArtOptions& o) { o.seeds.curvatureBoost = 0.5; }},
      {"seeds.distanceFalloff", [](LineArtOptions& o) { o.seeds.distanceFalloff = 9; }},
      {"pen.taper", [](LineArtOptions& o) { o.pen.taper = 2; }},
  };
  for (const auto& [field, spoil] : bad) {
    LineArtOptions o;
    spoil(o);
    try {
      (void)lineArt(*s, camera, o);
      ADD_FAILURE() << field << ": no error";
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  }
}

// Seeds from a surface's own parameterisation: a stream surface's (s, t) grid. Every seed
// lies on the true surface, hatching is drawn from them, and a seed of another surface is
// refused.
TEST(LineArt, StreamSurfaceSeedsFromItsParameters) {
  StreamSmurfOptions so;
  so.surface.maxTime = 6.283;
  const auto helicoid = StreamSmurf::create(VectVolData::builtin("screw"),
                                            SeedCurve::polyline({Vec3(0.3, 0, 0), Vec3(1.5, 0, 0)}), so);
  const auto seeds = helicoid->parameterGrid(900, 5);
  EXPECT_GT(seeds.size(), 800u);
  for (const SmurfPoint& p : seeds) {
    const auto [s, t] = helicoid->parameters(p);
    const auto x = helicoid->pointAt(s, t);
    ASSERT_TRUE(x);
    EXPECT_LT(glm::length(*x - p.position()), 1e-12);
  }
  const auto camera = Camera::framing(helicoid->bounds(), Vec3(-1, -1.3, -0.9), Vec3(0, 0, 1), 30.0, 300, 300);
  LineArtOptions o;
  o.tone.light = Vec3(-1, -1, 1);
  int hatching = 0;
  for (const Stroke& st : lineArt(*helicoid, camera, seeds, o)) hatching += st.kind == StrokeKind::Hatching;
  EXPECT_GT(hatching, 200);
  const auto sphere = AnaSmurf::sphere(Vec3(0.0), 1.0);
  std::vector<SmurfPoint> foreign{*sphere->firstHit(Ray{Vec3(0, 0, 5), Vec3(0, 0, -1)})};
  EXPECT_THROW(lineArt(*helicoid, camera, foreign, o), InvalidArgument);
}

// Tapered strokes: width factors run from the taper at the ends of a whole stroke to 1 in
// its middle, and the picture carries less ink than with even strokes.
TEST(LineArt, TaperedStrokesVaryInWidth) {
  const auto s = PolySmurf::fromMesh(twoSpheres(), "two spheres");
  const Camera camera(Vec3(0, 0, 8), Vec3(0.0), Vec3(0, 1, 0), 30.0, 300, 300);
  LineArtOptions even, tapered;
  even.seeds.count = tapered.seeds.count = 2000;
  tapered.pen.taper = 0.25;
  const auto a = lineArt(*s, camera, even), b = lineArt(*s, camera, tapered);
  ASSERT_EQ(a.size(), b.size());  // the same strokes, only their widths differ
  double lo = 1.0, hi = 0.0;
  for (std::size_t i = 0; i < b.size(); ++i) {
    ASSERT_EQ(a[i].points, b[i].points);
    if (b[i].kind != StrokeKind::Hatching) continue;
    ASSERT_EQ(b[i].widths.size(), b[i].points.size());
    for (double w : b[i].widths) {
      ASSERT_GE(w, 0.25 - 1e-12);
      ASSERT_LE(w, 1.0 + 1e-12);
      lo = std::min(lo, w);
      hi = std::max(hi, w);
    }
  }
  EXPECT_NEAR(lo, 0.25, 1e-9);
  EXPECT_NEAR(hi, 1.0, 1e-9);
  auto ink = [&](const std::vector<Stroke>& strokes) {
    const Image im = rasterize(strokes, 300, 300, 2.0);
    double sum = 0.0;
    for (int y = 0; y < 300; ++y)
      for (int x = 0; x < 300; ++x) sum += 1.0 - im.at(x, y).x;
    return sum;
  };
  const double ratio = ink(b) / ink(a);
  std::printf("ink of tapered / even strokes: %.3f\n", ratio);
  EXPECT_LT(ratio, 0.95);
  EXPECT_GT(ratio, 0.6);
}

// A parametric surface seeds from its (u, v): the points are x(u, v) of the closed form, and
// an implicit surface, which has no parameterisation, refuses.
TEST(LineArt, ParametricSurfaceSeedsFromItsParameters) {
  const double R = 2.0, r = 0.5;
  const auto torus = AnaSmurf::parametricTorus(R, r);
  const auto seeds = torus->parameterGrid(400, 3);
  ASSERT_EQ(seeds.size(), 400u);
  for (const SmurfPoint& p : seeds) {
    const double u = p.hit().u, v = p.hit().v;
    const Vec3 x((R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u), r * std::sin(v));
    EXPECT_LT(glm::length(p.position() - x), 1e-14);
    EXPECT_NEAR(glm::length(p.normal()), 1.0, 1e-12);
  }
  const Camera camera(Vec3(0, -1, 9), Vec3(0.0), Vec3(0, 1, 0), 35.0, 120, 120);
  LineArtOptions o;
  o.outlines.silhouettes = o.outlines.boundaries = false;
  o.tone.light = Vec3(-1, 1, 1);
  int hatching = 0;
  for (const Stroke& st : lineArt(*torus, camera, torus->parameterGrid(100, 3), o)) hatching += st.kind == StrokeKind::Hatching;
  EXPECT_GT(hatching, 20);
  EXPECT_THROW(AnaSmurf::torus(R, r)->parameterGrid(10), InvalidArgument);
}

// Candidates traced once give each view the strokes the direct path traces for it.
TEST(LineArt, PrecomputedCandidatesShadeLikeTheDirectPath) {
  const auto s = PolySmurf::fromMesh(twoSpheres(), "two spheres");
  LineArtOptions o;
  o.seeds.count = 1500;
  o.hatching.fieldScale = 0.0;  // candidates follow the estimator's own field (they have no view)
  const StrokeCandidates candidates = traceCandidates(*s, o);
  ASSERT_EQ(candidates.strokes.size(), lineArtSeeds(*s, Camera(Vec3(0, 0, 8), Vec3(0.0), Vec3(0, 1, 0), 30.0, 10, 10), o).size());
  for (const Vec3& eye : {Vec3(0, 0, 8), Vec3(5, 3, -4)}) {
    const Camera camera(eye, Vec3(0.0), Vec3(0, 1, 0), 30.0, 300, 300);
    const auto direct = lineArt(*s, camera, o), shaded = lineArt(*s, candidates, camera, o);
    ASSERT_EQ(direct.size(), shaded.size());
    // The same polylines up to where the last step of a line ends (the direct path stops a
    // step exactly there, the candidate is cut on its longer step: the same point, but the
    // pixel sampling of visibility may split that segment differently).
    double worst = 0.0, lengthDiff = 0.0;
    auto length = [](const Stroke& st) {
      double l = 0.0;
      for (std::size_t k = 1; k < st.points.size(); ++k) {
        l += std::hypot(st.points[k].first - st.points[k - 1].first, st.points[k].second - st.points[k - 1].second);
      }
      return l;
    };
    auto gap = [](const std::pair<double, double>& a, const std::pair<double, double>& b) {
      return std::hypot(a.first - b.first, a.second - b.second);
    };
    for (std::size_t i = 0; i < direct.size(); ++i) {
      ASSERT_EQ(direct[i].kind, shaded[i].kind);
      worst = std::max({worst, gap(direct[i].points.front(), shaded[i].points.front()),
                        gap(direct[i].points.back(), shaded[i].points.back())});
      lengthDiff = std::max(lengthDiff, std::fabs(length(direct[i]) - length(shaded[i])));
    }
    EXPECT_LT(worst, 1e-6) << "pixels";
    EXPECT_LT(lengthDiff, 1e-6) << "pixels";
  }
  LineArtOptions even = o;
  even.seeds.separation = 0.1;
  EXPECT_THROW(lineArt(*s, candidates, Camera(Vec3(0, 0, 8), Vec3(0.0), Vec3(0, 1, 0), 30.0, 50, 50), even), InvalidArgument);
}

TEST(LineArt, BunnyDrawsWithStrokesAndReportsItsTime) {
  SMURF_REQUIRE_DATA("meshes");
  const auto s = PolySmurf::load(testing::dataDir() / "meshes" / "bunny.ply");
  (void)s->curvature();  // the curvature is the mesh's, computed once
  const auto camera = Camera::framing(s->bounds(), Vec3(0, 0, -1), Vec3(0, 1, 0), 30.0, 800, 800);
  const auto t0 = std::chrono::steady_clock::now();
  const auto strokes = lineArt(*s, camera);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("bunny: %zu strokes in %.3f s (tracing, shading, visibility)\n", strokes.size(), seconds);
  EXPECT_GT(strokes.size(), 1000u);
  // Not a timing assertion: the run must merely finish; the figure is printed for the notes.
}

}  // namespace
}  // namespace smurf

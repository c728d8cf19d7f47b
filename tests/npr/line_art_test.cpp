// Line art: visibility against closed-form occlusion, tone, SVG structure and determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <array>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "smurf/smurf.h"
#include "support/data_dir.h"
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

TEST(LineArt, HiddenStrokesAreRemovedAgainstTheClosedForm) {
  const auto s = PolySmurf::fromMesh(twoSpheres(), "two spheres");
  const Camera camera(Vec3(0, 0, 8), Vec3(0.0), Vec3(0, 1, 0), 30.0, 400, 400);
  LineArtOptions o;
  o.seeds = 4000;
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
  std::printf("%zu strokes, %d points, %d on the back sphere, %d of them hidden\n", strokes.size(), total, onBack, hidden);
  EXPECT_GT(onBack, 100);  // the back sphere shows around the front one
  EXPECT_EQ(hidden, 0);
}

TEST(LineArt, ToneDecidesStrokeLength) {
  // A headlight and no silhouette term: the sphere's centre faces the light (darkness 0,
  // no hatching) and hatching grows towards the rim.
  const auto s = PolySmurf::fromMesh(reference::icosphere(4).mesh, "sphere");
  const Camera camera(Vec3(0, 0, 6), Vec3(0.0), Vec3(0, 1, 0), 30.0, 400, 400);
  LineArtOptions o;
  o.silhouetteWeight = 0.0;
  o.silhouettes = false;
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
  o.seeds = 3000;
  o.silhouettes = false;
  o.crossHatching = false;
  o.silhouetteWeight = 0.6;  // strokes everywhere but the very centre
  const auto random = neighbourDistances(lineArt(*s, camera, o));
  o.separation = 0.08;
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
}

class LineArtFiles : public testing::TempDirTest {};

TEST_F(LineArtFiles, SvgIsWellFormedDeterministicAndWithoutDuplicateSegments) {
  const auto s = PolySmurf::fromMesh(reference::torus(64, 32).mesh, "torus");
  const auto camera = Camera::framing(s->bounds(), Vec3(-0.4, -1, -0.8), Vec3(0, 0, 1), 30.0, 320, 240);
  LineArtOptions o;
  o.seeds = 1500;
  writeSvg(lineArt(*s, camera, o), 320, 240, dir_ / "a.svg");
  writeSvg(lineArt(*s, camera, o), 320, 240, dir_ / "b.svg");
  o.seed = 2;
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

// Oriented grids (Grid::direction): a rotated and sheared grid of an analytic field gives the
// field's own surface in world space, for scalar and vector data, and NRRD keeps the
// orientation through a write and a read.
#include <gtest/gtest.h>

#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include <cmath>
#include <random>

#include "smurf/smurf.h"
#include "support/temp_dir.h"

namespace smurf {
namespace {

// A rotation by 0.6 about (1, 2, 3) times a shear: an index frame that is neither orthogonal
// nor aligned with the world's.
glm::dmat3 obliqueFrame() {
  const Vec3 u = glm::normalize(Vec3(1.0, 2.0, 3.0));
  const double c = std::cos(0.6), s = std::sin(0.6);
  // Rodrigues: c I + s [u]x + (1 - c) u u^T, written row by row (glm stores columns).
  const double rows[3][3] = {{c + (1 - c) * u.x * u.x, -s * u.z + (1 - c) * u.x * u.y, s * u.y + (1 - c) * u.x * u.z},
                             {s * u.z + (1 - c) * u.y * u.x, c + (1 - c) * u.y * u.y, -s * u.x + (1 - c) * u.y * u.z},
                             {-s * u.y + (1 - c) * u.z * u.x, s * u.x + (1 - c) * u.z * u.y, c + (1 - c) * u.z * u.z}};
  glm::dmat3 r(0.0);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r[j][i] = rows[i][j];
  }
  glm::dmat3 shear(1.0);
  shear[1][0] = 0.3;  // index axis 1 leans towards axis 0
  return r * shear;
}

// A grid of `n`^3 points with the oblique frame, centred on `centre`.
Grid obliqueGrid(int n, const Vec3& spacing, const Vec3& centre) {
  Grid g;
  g.size = {n, n, n};
  g.spacing = spacing;
  g.direction = obliqueFrame();
  g.origin = centre - g.direction * (0.5 * double(n - 1) * spacing);
  return g;
}

TEST(OrientedGrids, IsoSurfaceOfARotatedShearedGridIsTheFieldsSurface) {
  const Vec3 c(0.3, -0.2, 0.5);
  const Grid g = obliqueGrid(48, Vec3(0.11, 0.09, 0.1), c);
  EXPECT_FALSE(g.axisAligned());
  std::vector<float> samples(g.sampleCount());
  for (int k = 0; k < 48; ++k)
    for (int j = 0; j < 48; ++j)
      for (int i = 0; i < 48; ++i) {
        const Vec3 x = g.toWorld(Vec3(i, j, k));
        EXPECT_LT(glm::length(g.toIndex(x) - Vec3(i, j, k)), 1e-12);
        samples[g.index(i, j, k)] = float(glm::dot(x - c, x - c));
      }
  auto volume = std::make_shared<SampledScalVolData>(g, samples, "oblique |x - c|^2");
  IsoOptions o;
  o.kernel = Kernel::CatmullRom;  // reproduces quadratics: exact to the float samples
  o.orientation = IsoOrientation::LevelSet;
  const auto s = IsoSmurf::create(volume, 1.0, o);
  std::mt19937 rng(4);
  std::normal_distribution<double> N;
  int hits = 0;
  double worstPos = 0, worstNormal = 0, worstK = 0;
  for (int n = 0; n < 400; ++n) {
    const Vec3 from = c + 2.0 * glm::normalize(Vec3(N(rng), N(rng), N(rng)));
    const Vec3 to = c + 0.5 * Vec3(N(rng), N(rng), N(rng));
    const auto p = s->firstHit(Ray{from, to - from});
    if (!p) continue;
    ++hits;
    const Vec3 x = p->position();
    worstPos = std::max(worstPos, std::fabs(glm::length(x - c) - 1.0));
    worstNormal = std::max(worstNormal, glm::length(p->normal() - (x - c)));
    worstK = std::max({worstK, std::fabs(p->curvature().k1 - 1.0), std::fabs(p->curvature().k2 - 1.0)});
  }
  std::printf("oblique grid: %d hits, |x - c| - 1 within %.1e, normal within %.1e, k within %.1e\n", hits, worstPos,
              worstNormal, worstK);
  EXPECT_GT(hits, 250);
  EXPECT_LT(worstPos, 1e-6);  // measured 2.6e-8 (float samples of |x - c|^2)
  EXPECT_LT(worstNormal, 1e-5);  // 6.3e-7
  EXPECT_LT(worstK, 1e-4);  // 2.2e-5
  // The world box holds the grid's eight corners.
  const Bounds b = g.bounds();
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 x = g.toWorld(Vec3(corner & 1 ? 47 : 0, corner & 2 ? 47 : 0, corner & 4 ? 47 : 0));
    for (int a = 0; a < 3; ++a) {
      EXPECT_GE(x[a], b.lo[a] - 1e-12);
      EXPECT_LE(x[a], b.hi[a] + 1e-12);
    }
  }
}

TEST(OrientedGrids, LinearVectorFieldIsExactOnAnObliqueGrid) {
  const Grid g = obliqueGrid(6, Vec3(0.4, 0.5, 0.45), Vec3(0.0));
  glm::dmat3 A(0.0);  // v(x) = A x + b (glm: A[c] is column c)
  A[0] = Vec3(0.2, -1.0, 0.1);
  A[1] = Vec3(1.0, 0.3, 0.0);
  A[2] = Vec3(0.0, 0.5, -0.4);
  const Vec3 b(0.1, 0.2, 0.3);
  std::vector<float> samples;
  for (int k = 0; k < 6; ++k)
    for (int j = 0; j < 6; ++j)
      for (int i = 0; i < 6; ++i) {
        const Vec3 v = A * g.toWorld(Vec3(i, j, k)) + b;
        samples.insert(samples.end(), {float(v.x), float(v.y), float(v.z)});
      }
  const SampledVectVolData f(g, std::move(samples), "oblique linear");
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(0.0, 5.0);
  for (int n = 0; n < 200; ++n) {
    const Vec3 x = g.toWorld(Vec3(U(rng), U(rng), U(rng)));
    const auto s = f.sample(x);
    ASSERT_TRUE(s) << n;
    EXPECT_LT(glm::length(s->value - (A * x + b)), 1e-5) << n;
    for (int i = 0; i < 3; ++i) {
      // Row i of the Jacobian: the gradient of component i, (A[0][i], A[1][i], A[2][i]).
      EXPECT_LT(glm::length(s->jacobian[i] - Vec3(A[0][i], A[1][i], A[2][i])), 1e-5) << n << " row " << i;
    }
  }
  // Inside the world box but outside the oblique grid: no value.
  const Bounds box = g.bounds();
  EXPECT_FALSE(f.sample(box.lo + 1e-3 * (box.hi - box.lo)));
}

TEST(OrientedGrids, InvalidDirectionsAreRefused) {
  Grid g;
  g.size = {4, 4, 4};
  g.direction[1] = g.direction[0];  // two index axes along one world direction
  EXPECT_THROW(g.validate("test grid"), InvalidArgument);
  g.direction[1] = Vec3(std::nan(""), 0.0, 1.0);
  EXPECT_THROW(g.validate("test grid"), InvalidArgument);
}

class OrientedNrrd : public testing::TempDirTest {};

TEST_F(OrientedNrrd, WriteAndReadKeepTheOrientation) {
  const Grid g = obliqueGrid(8, Vec3(0.5, 0.25, 0.75), Vec3(1.0, 2.0, 3.0));
  std::vector<float> samples(g.sampleCount());
  for (std::size_t i = 0; i < samples.size(); ++i) samples[i] = float(i % 17);
  const SampledScalVolData v(g, samples, "v");
  writeNrrd(v, dir_ / "v.nrrd");
  const auto back = readNrrd(dir_ / "v.nrrd");
  // The same index-to-world map (the reader keeps each axis's step as a unit direction
  // times its length, the spacing).
  const Grid& h = back->grid();
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 index(corner & 1 ? 7 : 0, corner & 2 ? 7 : 0, corner & 4 ? 7 : 0);
    EXPECT_LT(glm::length(h.toWorld(index) - g.toWorld(index)), 1e-14) << corner;
  }
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(glm::length(h.direction[a]), 1.0, 1e-15);
  EXPECT_EQ(back->samples(), samples);
  // A mirrored axis ("space directions" with a negative step) is a mirror, not an error.
  const auto mirrored = readNrrd(file("m.nrrd", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nspace dimension: 3\n"
                                                "space directions: (-1,0,0) (0,1,0) (0,0,2)\nencoding: raw\n\n" +
                                                std::string(8, 'a')));
  EXPECT_FALSE(mirrored->grid().axisAligned());
  EXPECT_EQ(mirrored->grid().toWorld(Vec3(1, 1, 1)), Vec3(-1.0, 1.0, 2.0));
  // Axis steps along the world axes stay exactly axis-aligned.
  const auto aligned = readNrrd(file("a.nrrd", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nspace dimension: 3\n"
                                               "space directions: (0.5,0,0) (0,1,0) (0,0,2)\nencoding: raw\n\n" +
                                               std::string(8, 'a')));
  EXPECT_TRUE(aligned->grid().axisAligned());
  EXPECT_EQ(aligned->grid().spacing, Vec3(0.5, 1.0, 2.0));
}

}  // namespace
}  // namespace smurf

// Curvilinear vector fields: point location against the forward map, interpolation, the
// PLOT3D and VTK STRUCTURED_GRID readers.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "smurf/smurf.h"
#include "support/data_dir.h"
#include "support/temp_dir.h"

namespace smurf {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Half a cylindrical shell: radius 1..2, angle 0..pi, height 0..1, on ni x nj x nk points,
// with the field `v` sampled at the points.
template <class V>
std::shared_ptr<SampledVectVolData> shell(int ni, int nj, int nk, V v) {
  std::vector<Vec3> nodes;
  std::vector<float> samples;
  for (int k = 0; k < nk; ++k)
    for (int j = 0; j < nj; ++j)
      for (int i = 0; i < ni; ++i) {
        const double r = 1.0 + double(i) / (ni - 1), a = kPi * j / (nj - 1), z = double(k) / (nk - 1);
        nodes.emplace_back(r * std::cos(a), r * std::sin(a), z);
        const Vec3 w = v(nodes.back());
        samples.insert(samples.end(), {float(w.x), float(w.y), float(w.z)});
      }
  return std::make_shared<SampledVectVolData>(std::array<int, 3>{ni, nj, nk}, std::move(nodes), std::move(samples), "shell");
}

TEST(Curvilinear, LocationRoundTripsTheForwardMap) {
  const auto f = shell(9, 33, 5, [](const Vec3& x) { return Vec3(-x.y, x.x, 0.0); });
  EXPECT_TRUE(f->isCurvilinear());
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  double worst = 0.0;
  for (int n = 0; n < 5000; ++n) {
    const Vec3 index(U(rng) * 8, U(rng) * 32, U(rng) * 4);
    const auto back = f->locate(f->toWorld(index));
    ASSERT_TRUE(back) << n;
    worst = std::max(worst, glm::length(*back - index));
  }
  EXPECT_LT(worst, 1e-10);
  // Inside the bounding box but in the shell's hole, or beyond its ends: outside.
  EXPECT_FALSE(f->locate(Vec3(0.0, 0.5, 0.5)));
  EXPECT_FALSE(f->value(Vec3(0.0, 0.5, 0.5)));
  EXPECT_FALSE(f->value(Vec3(1.5, 0.5, 1.2)));
  // A particle of the sampled rotation keeps its radius to the interpolation's accuracy.
  const FlowEnd e = advect(*f, Vec3(1.5, 0.01, 0.5), 2.5);
  EXPECT_EQ(e.stop, StopReason::Time);
  EXPECT_NEAR(std::hypot(e.position.x, e.position.y), 1.5, 2e-3);
}

// Degenerate grids (a flattened layer; every node in one point: cells of zero volume, a box
// of zero size) give no index to interpolate at: sampling answers a finite value or nothing,
// with no undefined conversion of a NaN to int (the fuzzing of issue #19 found one;
// scripts/sanitize.sh runs this with -fsanitize=float-cast-overflow, which catches it).
TEST(Curvilinear, DegenerateGridsAnswerFinitelyOrNothing) {
  for (const bool onePoint : {false, true}) {
    std::vector<Vec3> nodes;
    std::vector<float> samples;
    for (int k = 0; k < 2; ++k)
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) {
          nodes.push_back(onePoint ? Vec3(0.5) : Vec3(double(i), double(j), 0.0));  // both layers at z = 0
          samples.insert(samples.end(), {1.0f, 0.0f, 0.0f});
        }
    const SampledVectVolData f({2, 2, 2}, std::move(nodes), std::move(samples), "flat");
    for (const Vec3& x : {Vec3(0.5, 0.5, 0.0), Vec3(0.25, 0.75, 0.0), Vec3(0.5)}) {
      const auto s = f.sample(x);
      if (s) {
        EXPECT_TRUE(isFinite(s->value)) << x.x;
      }
    }
    EXPECT_FALSE(f.sample(Vec3(0.5, 0.5, 1.0)));
  }
}

TEST(Curvilinear, AffineGridsInterpolateLinearFieldsExactly) {
  // A sheared, scaled grid: the trilinear map is affine, so a field linear in space is
  // reproduced with its Jacobian (through the chain rule of the cell map).
  const Vec3 A[3] = {Vec3(0.5, -1, 0.25), Vec3(1, 0.125, 0), Vec3(-0.5, 0.75, 0.5)};
  auto lin = [&](const Vec3& x) { return Vec3(glm::dot(A[0], x), glm::dot(A[1], x), glm::dot(A[2], x)); };
  std::vector<Vec3> nodes;
  std::vector<float> samples;
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 6; ++i) {
        nodes.emplace_back(0.5 * i + 0.25 * j, 0.3 * j + 0.1 * k, 0.4 * k - 0.05 * i);
        const Vec3 w = lin(nodes.back());
        samples.insert(samples.end(), {float(w.x), float(w.y), float(w.z)});
      }
  std::vector<Vec3> copy = nodes;
  const SampledVectVolData f({6, 5, 4}, std::move(nodes), samples, "sheared");
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(0.05, 0.95);
  for (int n = 0; n < 300; ++n) {
    const Vec3 x = f.toWorld(Vec3(U(rng) * 5, U(rng) * 4, U(rng) * 3));
    const auto s = f.sample(x);
    ASSERT_TRUE(s);
    // The samples are floats: agreement to float rounding of values of order 1.
    EXPECT_LT(glm::length(s->value - lin(x)), 1e-6);
    for (int i = 0; i < 3; ++i) EXPECT_LT(glm::length(s->jacobian[i] - A[i]), 1e-5);
  }
  copy[3] = Vec3(std::nan(""), 0, 0);
  EXPECT_THROW(SampledVectVolData({6, 5, 4}, copy, samples, "nan"), InvalidArgument);
  EXPECT_THROW(SampledVectVolData({6, 5, 3}, copy, samples, "count"), InvalidArgument);
}

class CurvilinearFiles : public testing::TempDirTest {
 protected:
  static void putBE(std::string& out, std::uint32_t u) {
    for (int s = 24; s >= 0; s -= 8) out += char((u >> s) & 0xff);
  }
  static void putF(std::string& out, float f) { putBE(out, std::bit_cast<std::uint32_t>(f)); }
};

TEST_F(CurvilinearFiles, Plot3dAndStructuredGrid) {
  // A 2 x 2 x 2 PLOT3D pair: the unit cube, density 2, momentum (2, 4, 6) -> velocity (1, 2, 3).
  std::string xyz, q;
  for (int i = 0; i < 3; ++i) putBE(xyz, 2);
  for (int a = 0; a < 3; ++a)
    for (int p = 0; p < 8; ++p) putF(xyz, float((p >> a) & 1));
  for (int i = 0; i < 3; ++i) putBE(q, 2);
  for (float h : {0.5f, 0.0f, 1e6f, 0.0f}) putF(q, h);
  for (float value : {2.0f, 2.0f, 4.0f, 6.0f, 1.0f})
    for (int p = 0; p < 8; ++p) putF(q, value);
  const auto f = readPlot3d(file("g.xyz", xyz), file("g.q", q + std::string(16, '\0')));  // zero padding is fine
  EXPECT_EQ(f->grid().size, (std::array<int, 3>{2, 2, 2}));
  EXPECT_LT(glm::length(f->value(Vec3(0.3, 0.6, 0.2)).value() - Vec3(1, 2, 3)), 1e-12);
  auto message = [&](const std::string& a, const std::string& b) {
    try {
      readPlot3d(file("a.xyz", a), file("a.q", b));
    } catch (const FileError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(xyz.substr(0, xyz.size() - 4), q).find("a.xyz': header: the dimensions do not match"), std::string::npos);
  EXPECT_NE(message(xyz, q + "junk").find("not all zero padding"), std::string::npos);
  std::string q3 = q;
  q3[11] = 3;  // nk = 3 (and a file too short for it)
  EXPECT_NE(message(xyz, q3).find("a.q': header"), std::string::npos);
  std::string q0 = q;
  std::string zero;
  putF(zero, 0.0f);
  q0.replace(12 + 16, 4, zero);  // density 0 at point 0
  EXPECT_NE(message(xyz, q0).find("density: point 0"), std::string::npos);
  // VTK STRUCTURED_GRID, ASCII.
  std::string vtk = "# vtk DataFile Version 3.0\ng\nASCII\nDATASET STRUCTURED_GRID\nDIMENSIONS 2 2 2\nPOINTS 8 float\n";
  for (int p = 0; p < 8; ++p) vtk += std::to_string(2 * (p & 1)) + " " + std::to_string((p >> 1) & 1) + " " + std::to_string((p >> 2) & 1) + "\n";
  vtk += "POINT_DATA 8\nVECTORS v float\n";
  for (int p = 0; p < 8; ++p) vtk += "1 0 " + std::to_string(p & 1) + "\n";
  const auto g = readVtkVectors(file("g.vtk", vtk));
  EXPECT_TRUE(g->isCurvilinear());
  EXPECT_LT(glm::length(g->value(Vec3(1.0, 0.5, 0.5)).value() - Vec3(1, 0, 0.5)), 1e-12);
  std::string early = vtk;
  early.replace(early.find("POINTS 8"), 8, "POINTS 9");
  EXPECT_THROW(readVtkVectors(file("h.vtk", early)), FileError);
}

TEST(Curvilinear, RealFlowFiles) {
  SMURF_REQUIRE_DATA("vectors");
  const auto dir = testing::dataDir() / "vectors";
  struct Case {
    std::shared_ptr<SampledVectVolData> f;
    std::array<int, 3> dims;
  };
  const Case cases[] = {{readPlot3d(dir / "bluntfinxyz.bin", dir / "bluntfinq.bin"), {40, 32, 32}},
                        {readPlot3d(dir / "combxyz.bin", dir / "combq.bin"), {57, 33, 25}},
                        {readVtkVectors(dir / "office.binary.vtk"), {21, 20, 20}}};
  for (const Case& c : cases) {
    EXPECT_TRUE(c.f->isCurvilinear()) << c.f->name();
    EXPECT_EQ(c.f->grid().size, c.dims) << c.f->name();
    EXPECT_GT(c.f->maxSpeed(), 0.0);
    // Every cell centre is found again in its own cell.
    int found = 0, cells = 0;
    for (int k = 0; k + 1 < c.dims[2]; k += 3)
      for (int j = 0; j + 1 < c.dims[1]; j += 3)
        for (int i = 0; i + 1 < c.dims[0]; i += 3) {
          const Vec3 index(i + 0.5, j + 0.5, k + 0.5);
          const auto l = c.f->locate(c.f->toWorld(index));
          ++cells;
          found += l && glm::length(*l - index) < 1e-9;
        }
    EXPECT_EQ(found, cells) << c.f->name();
    std::printf("%s: %d of %d cell centres located, max speed %.4g\n", c.f->name().c_str(), found, cells, c.f->maxSpeed());
  }
  // A streamline of the combustor that reaches the grid's face k = 0, which the flow leaves
  // by: it stops there. (Steps too short to move the point were accepted on and on: 300,000
  // points in 8 s, until the step limit.)
  const auto& comb = cases[1].f;
  const Streamline line = traceStreamline(*comb, comb->toWorld(Vec3(25.37, 29.41, 1.29)), 0.0047);
  EXPECT_EQ(line.stop, StopReason::LeftDomain);
  EXPECT_LT(line.points.size(), 1000u);
  EXPECT_LT(comb->locate(line.points.back())->z, 1e-6);
}

}  // namespace
}  // namespace smurf

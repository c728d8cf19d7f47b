// VectVolData and the streamline integrators against closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "smurf/smurf.h"
#include "support/sampled_flows.h"
#include "support/data_dir.h"
#include "support/temp_dir.h"

namespace smurf {
namespace {

// v = (-y, x, c): rotation about z with a drift along it (its flow map is a screw motion).
auto screw(double c) {
  return [c](const auto& p) {
    using T = std::decay_t<decltype(p.x)>;
    return Vec3T<T>{-p.y, p.x, T(c)};
  };
}
Vec3 screwFlow(const Vec3& x0, double t, double c) {
  return Vec3(x0.x * std::cos(t) - x0.y * std::sin(t), x0.x * std::sin(t) + x0.y * std::cos(t), x0.z + c * t);
}

const Bounds kBox{Vec3(-4, -4, -4), Vec3(4, 4, 40)};

TEST(VectVolData, AnalyticValuesJacobiansAndDomain) {
  const auto v = VectVolData::analytic(screw(0.5), kBox, "screw");
  EXPECT_TRUE(v->asAnalytic() && !v->asSampled());
  const auto s = v->sample(Vec3(1, 2, 3));
  ASSERT_TRUE(s);
  EXPECT_EQ(s->value, Vec3(-2, 1, 0.5));
  EXPECT_EQ(s->jacobian[0], Vec3(0, -1, 0));  // exact, by automatic differentiation
  EXPECT_EQ(s->jacobian[1], Vec3(1, 0, 0));
  EXPECT_EQ(s->jacobian[2], Vec3(0, 0, 0));
  EXPECT_FALSE(v->value(Vec3(5, 0, 0)));  // outside the domain
  EXPECT_FALSE(v->sample(Vec3(0, 0, -4.5)));
  // An opaque callable: central differences.
  const auto o = VectVolData::fromOpaque([](const Vec3& p) { return Vec3(p.x * p.y, std::sin(p.z), 0.0); }, kBox, "opaque");
  const auto so = o->sample(Vec3(0.5, 2.0, 1.0));
  ASSERT_TRUE(so);
  EXPECT_NEAR(so->jacobian[0].x, 2.0, 1e-6);
  EXPECT_NEAR(so->jacobian[0].y, 0.5, 1e-6);
  EXPECT_NEAR(so->jacobian[1].z, std::cos(1.0), 1e-6);
  EXPECT_THROW(VectVolData::analytic(screw(0.5), Bounds{}, "empty"), InvalidArgument);
}

TEST(VectVolData, TrilinearReproducesLinearFields) {
  Grid g;
  g.size = {5, 6, 7};
  g.spacing = Vec3(0.5, 0.25, 1.0);
  g.origin = Vec3(-1, 0, 2);
  const Vec3 A[3] = {Vec3(0.5, -1, 0.25), Vec3(1, 0.125, 0), Vec3(-0.5, 0.75, 0.5)};
  const Vec3 b(0.25, -0.5, 1);
  auto f = [&](const Vec3& x) { return Vec3(glm::dot(A[0], x), glm::dot(A[1], x), glm::dot(A[2], x)) + b; };
  std::vector<float> samples;
  for (int k = 0; k < 7; ++k)
    for (int j = 0; j < 6; ++j)
      for (int i = 0; i < 5; ++i) {
        const Vec3 v = f(g.toWorld(Vec3(i, j, k)));
        samples.insert(samples.end(), {float(v.x), float(v.y), float(v.z)});
      }
  const SampledVectVolData v(g, samples, "linear");
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> U(0, 1);
  for (int n = 0; n < 200; ++n) {
    const Vec3 x = g.bounds().lo + Vec3(U(rng), U(rng), U(rng)) * (g.bounds().hi - g.bounds().lo);
    const auto s = v.sample(x);
    ASSERT_TRUE(s);
    // The samples are floats (exact here: multiples of 1/64); the rest is double rounding.
    EXPECT_LT(glm::length(s->value - f(x)), 1e-12);
    for (int i = 0; i < 3; ++i) EXPECT_LT(glm::length(s->jacobian[i] - A[i]), 1e-12);
  }
  EXPECT_FALSE(v.value(Vec3(-1.01, 0.5, 3)));
  EXPECT_THROW(SampledVectVolData(g, std::vector<float>(10), "short"), InvalidArgument);
  samples[7] = std::nanf("");
  EXPECT_THROW(SampledVectVolData(g, samples, "nan"), InvalidArgument);
}

class VectorFiles : public testing::TempDirTest {};

TEST_F(VectorFiles, VtkRoundTripAndBadInput) {
  Grid g;
  g.size = {3, 4, 2};
  g.spacing = Vec3(1, 2, 0.5);
  g.origin = Vec3(10, 20, 30);
  std::vector<float> samples;
  for (std::size_t i = 0; i < 3 * g.sampleCount(); ++i) samples.push_back(float(i) * 0.25f - 3.0f);
  const SampledVectVolData v(g, samples, "v");
  writeVtkVectors(v, dir_ / "v.vtk");
  const auto back = readVtkVectors(dir_ / "v.vtk");
  EXPECT_EQ(back->grid().size, g.size);
  EXPECT_EQ(back->grid().spacing, g.spacing);
  EXPECT_EQ(back->grid().origin, g.origin);
  EXPECT_EQ(back->samples(), samples);
  // An ASCII file with a SCALARS array before the VECTORS one.
  const std::string head = "# vtk DataFile Version 3.0\nt\nASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS 2 2 2\n"
                           "SPACING 1 1 1\nORIGIN 0 0 0\nPOINT_DATA 8\nSCALARS s float\nLOOKUP_TABLE default\n"
                           "0 1 2 3 4 5 6 7\nVECTORS flow float\n";
  std::string vecs;
  for (int i = 0; i < 8; ++i) vecs += std::to_string(i) + " 0 1\n";
  const auto a = readVtkVectors(file("a.vtk", head + vecs), "flow");
  EXPECT_EQ(a->sample(Vec3(1, 1, 1))->value, Vec3(7, 0, 1));
  auto message = [&](const std::string& name, const std::string& content, const std::string& field = "") {
    try {
      readVtkVectors(file(name, content), field);
    } catch (const FileError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("b.vtk", head + vecs, "wind").find("no vector array named 'wind'"), std::string::npos);
  EXPECT_NE(message("c.vtk", head + "0 0 1\n").find("file ends early"), std::string::npos);
  std::ifstream in(dir_ / "v.vtk", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(message("d.vtk", bytes.substr(0, bytes.size() - 40)).find("data truncated"), std::string::npos);
  std::string scalarsOnly = head + "\n";
  EXPECT_NE(message("e.vtk", scalarsOnly.substr(0, scalarsOnly.find("VECTORS"))).find("no vector point data"), std::string::npos);
  // Analytic data has no grid to write (writeVtkVectors takes SampledVectVolData only); a
  // curvilinear grid is not STRUCTURED_POINTS and is refused.
  std::vector<Vec3> nodes;
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) nodes.push_back(Vec3(i + 0.1 * j, j, k));
  const SampledVectVolData curved({2, 2, 2}, nodes, std::vector<float>(24, 1.0f), "curved");
  EXPECT_THROW(writeVtkVectors(curved, dir_ / "x.vtk"), InvalidArgument);
  EXPECT_FALSE(std::filesystem::exists(dir_ / "x.vtk"));
}

TEST(VectVolData, RealCarotidFlow) {
  SMURF_REQUIRE_DATA("vectors");
  const auto v = readVtkVectors(testing::dataDir() / "vectors" / "carotid.vtk");
  EXPECT_EQ(v->grid().size, (std::array<int, 3>{76, 49, 45}));
  EXPECT_EQ(v->grid().origin, Vec3(100, 80, 1));
  EXPECT_GT(v->maxSpeed(), 0.0);
  std::printf("carotid: max speed %.4g\n", v->maxSpeed());
  // Blood flows: most of the vessel's points move, the walls' points (no slip) do not.
  std::size_t moving = 0;
  for (std::size_t i = 0; i < v->samples().size(); i += 3) {
    moving += glm::length(Vec3(v->samples()[i], v->samples()[i + 1], v->samples()[i + 2])) > 1e-3 * v->maxSpeed();
  }
  EXPECT_GT(moving, v->grid().sampleCount() / 20);
  EXPECT_LT(v->maxSpeed(), 1e3);  // a misread (byte-shifted) file gives absurd magnitudes
}

TEST(Streamline, RK4IsFourthOrderAndDormandPrinceMeetsItsTolerance) {
  const auto v = VectVolData::analytic(screw(0.25), kBox, "screw");
  const Vec3 x0(1.5, 0.5, 0.0);
  const double T = 3.0;
  const Vec3 exact = screwFlow(x0, T, 0.25);
  IntegrationOptions rk;
  rk.method = Integrator::RK4;
  double previous = 0.0;
  for (double h : {0.1, 0.05, 0.025}) {
    rk.step = h;
    const FlowEnd e = advect(*v, x0, T, rk);
    ASSERT_EQ(e.stop, StopReason::Time);
    EXPECT_DOUBLE_EQ(e.time, T);
    const double err = glm::length(e.position - exact);
    if (previous > 0.0) {
      const double order = std::log2(previous / err);
      EXPECT_GT(order, 3.8) << h;
      EXPECT_LT(order, 4.2) << h;
    }
    previous = err;
  }
  IntegrationOptions dp;
  dp.tolerance = 1e-12;  // of the domain diagonal (~44): 4.4e-11 per step
  const Streamline line = traceStreamline(*v, x0, T, dp);
  ASSERT_EQ(line.stop, StopReason::Time);
  EXPECT_LT(glm::length(line.points.back() - exact), 1e-8);
  EXPECT_DOUBLE_EQ(line.times.back(), T);
  for (std::size_t i = 0; i < line.points.size(); ++i) {
    EXPECT_LT(glm::length(line.points[i] - screwFlow(x0, line.times[i], 0.25)), 1e-8);
  }
  // Arc length of a helix, t sqrt(r^2 + c^2) (|v| is constant along it: the quadrature is exact).
  EXPECT_NEAR(line.length, T * std::sqrt(glm::dot(Vec3(x0.x, x0.y, 0), Vec3(x0.x, x0.y, 0)) + 0.0625), 1e-9);
  // Backwards in time.
  const FlowEnd back = advect(*v, x0, -T, dp);
  EXPECT_LT(glm::length(back.position - screwFlow(x0, -T, 0.25)), 1e-8);
  EXPECT_DOUBLE_EQ(back.time, -T);
}

TEST(Streamline, LinearSaddleFlowMap) {
  // v = (x, -y, 0.3): exp(tA) x0 = (x0 e^t, y0 e^-t, z0 + 0.3 t).
  const auto v = VectVolData::analytic([](const auto& p) {
    using T = std::decay_t<decltype(p.x)>;
    return Vec3T<T>{p.x, -p.y, T(0.3)};
  }, Bounds{Vec3(-10, -10, -10), Vec3(10, 10, 10)}, "saddle");
  const Vec3 x0(0.1, 2.0, -1.0);
  const FlowEnd e = advect(*v, x0, 2.0);
  EXPECT_LT(glm::length(e.position - Vec3(0.1 * std::exp(2.0), 2.0 * std::exp(-2.0), -0.4)), 1e-7);
}

// The flow map's derivative from the variational equation, against closed forms: the saddle's
// exp(tA) w (stretched e^t along x, squeezed e^-t along y) and the screw motion's rotation of w.
// The position is advect's to the bit (the same steps), also on a sampled field and where the
// integration stops early, and the derivative agrees with a central difference of advect.
TEST(Streamline, FlowMapDerivativeAlongADirection) {
  const auto saddle = VectVolData::analytic([](const auto& p) {
    using T = std::decay_t<decltype(p.x)>;
    return Vec3T<T>{p.x, -p.y, T(0.3)};
  }, Bounds{Vec3(-10, -10, -10), Vec3(10, 10, 10)}, "saddle");
  const Vec3 x0(0.1, 2.0, -1.0), w0(0.6, -0.8, 0.5);
  const FlowEndDerivative d = advectWithDerivative(*saddle, x0, w0, 2.0);
  ASSERT_EQ(d.end.stop, StopReason::Time);
  const Vec3 exact(0.6 * std::exp(2.0), -0.8 * std::exp(-2.0), 0.5);
  // The derivative's error is not controlled; it stays as small, relative, as the position's
  // (1.3e-9 against 1.2e-9 here, at the default tolerance).
  const Vec3 x2(0.1 * std::exp(2.0), 2.0 * std::exp(-2.0), -0.4);
  const double positionError = glm::length(d.end.position - x2) / glm::length(x2);
  const double derivativeError = glm::length(d.derivative - exact) / glm::length(exact);
  EXPECT_LT(derivativeError, 1e-8);
  EXPECT_LT(derivativeError, 2.0 * positionError) << derivativeError << " against " << positionError;
  const FlowEnd e = advect(*saddle, x0, 2.0);
  EXPECT_EQ(d.end.position, e.position);
  EXPECT_EQ(d.end.time, e.time);
  EXPECT_EQ(d.end.length, e.length);

  const auto screwField = VectVolData::analytic(screw(0.25), kBox, "screw");
  const double T = 5.0;
  const FlowEndDerivative r = advectWithDerivative(*screwField, Vec3(1.5, 0.5, 0.0), Vec3(0.0, 1.0, 0.0), T);
  ASSERT_EQ(r.end.stop, StopReason::Time);
  const Vec3 xT = screwFlow(Vec3(1.5, 0.5, 0.0), T, 0.25);
  EXPECT_LT(glm::length(r.derivative - Vec3(-std::sin(T), std::cos(T), 0.0)),
            2.0 * glm::length(r.end.position - xT) / glm::length(xT));
  // Backwards in time: the inverse rotation.
  const FlowEndDerivative b = advectWithDerivative(*screwField, Vec3(1.5, 0.5, 0.0), Vec3(1.0, 0.0, 0.0), -T);
  EXPECT_LT(glm::length(b.derivative - Vec3(std::cos(T), -std::sin(T), 0.0)), 1e-8);

  // A sampled field (trilinear, so its Jacobian jumps between cells): the position is still
  // advect's. The reference is a central difference of advect's end points at a tolerance of
  // 1e-13 (h = 1e-3: its own error, h^2 / 6 times the third derivative, is what the agreement
  // below is made of). The steps end at the cells' faces, so the derivative agrees with it to
  // 7e-9 at the default tolerance and at 1e-13 (with steps across the faces, 1.6e-4 and 5e-6).
  const auto sampledField = testing::curlField();
  const SampledVectVolData& sampled = *sampledField;
  const Vec3 y0(1.0, 0.2, -0.5), u0(0.3, 0.2, -0.1);
  const FlowEndDerivative g = advectWithDerivative(sampled, y0, u0, 2.0);
  ASSERT_EQ(g.end.stop, StopReason::Time);
  EXPECT_EQ(g.end.position, advect(sampled, y0, 2.0).position);
  IntegrationOptions fine;
  fine.tolerance = 1e-13;
  const double h = 1e-3;
  const Vec3 central =
      (advect(sampled, y0 + h * u0, 2.0, fine).position - advect(sampled, y0 - h * u0, 2.0, fine).position) / (2 * h);
  const Vec3 gFine = advectWithDerivative(sampled, y0, u0, 2.0, fine).derivative;
  EXPECT_LT(glm::length(gFine - central), 5e-8 * glm::length(central)) << glm::length(gFine - central);
  EXPECT_LT(glm::length(g.derivative - central), 5e-8 * glm::length(central)) << glm::length(g.derivative - central);

  // Stopping early (the domain's edge): the same stop and point as advect.
  const FlowEndDerivative out = advectWithDerivative(*saddle, Vec3(1.0, 0.0, 0.0), Vec3(1.0, 0.0, 0.0), 10.0);
  EXPECT_EQ(out.end.stop, StopReason::LeftDomain);
  EXPECT_EQ(out.end.position, advect(*saddle, Vec3(1.0, 0.0, 0.0), 10.0).position);
  EXPECT_DOUBLE_EQ(out.derivative.x, out.end.position.x);  // w = e^t along x, as x itself (the same steps)
  EXPECT_THROW(advectWithDerivative(*saddle, x0, Vec3(std::nan(""), 0, 0), 1.0), InvalidArgument);
}

// A sampled field's trilinear reconstruction is smooth inside each cell only: Dormand-Prince
// steps end at the faces where the Jacobian's jump would spoil them, and every stage of a step
// evaluates one cell's reconstruction (SampledVectVolData::sampleInCell). On the curl field of
// 33^3 samples, on a regular grid and on a curvilinear one, 20 streamlines with their
// derivatives at the default tolerance against the same at 1e-14: the ends within the
// tolerance (1e-10 of the diagonal, 6.9e-10 and 7.1e-10) and the derivatives to 1e-8. With
// steps across the faces they were 3.1e-7 and 2.6e-4 off on the regular grid, 3.6e-7 and
// 4.1e-4 on the curvilinear one; the 18th streamline there grazes a face (it leaves its cell by
// 7e-4 of a cell for 0.025 of its time and comes back within one step), which left it 1.9e-8
// and 2.4e-4 off while only the steps' ends were looked at. Then 400 more streamlines from a
// longer segment: while a face could be run past where its jump of J times the time left, times
// the step's length, was under a tenth of the tolerance, three of them on the curvilinear grid
// had derivatives 1.2e-8 to 8.2e-8 off (2.1e-9 now).
void expectStepsEndAtTheFaces(const SampledVectVolData& field) {
  SCOPED_TRACE(field.name());
  IntegrationOptions fine;
  fine.tolerance = 1e-14;
  const double tolerance = IntegrationOptions{}.tolerance * field.bounds().diagonal();
  double position = 0.0, derivative = 0.0;
  int compared = 0;
  for (int i = 0; i < 420; ++i) {
    const Vec3 y0 = i < 20 ? Vec3(0.3 + 0.05 * i, 0.2 - 0.02 * i, -1.0 + 0.03 * i)
                           : Vec3(-1.0 + 0.005 * (i - 20), 0.2 - 0.002 * (i - 20), -1.0 + 0.003 * (i - 20));
    const Vec3 u0(0.3, 0.2, -0.1);
    const FlowEndDerivative d = advectWithDerivative(field, y0, u0, 3.0);
    const FlowEndDerivative r = advectWithDerivative(field, y0, u0, 3.0, fine);
    if (d.end.stop != StopReason::Time) continue;
    ++compared;
    EXPECT_EQ(r.end.stop, StopReason::Time) << i;
    EXPECT_EQ(d.end.position, advect(field, y0, 3.0).position);
    position = std::max(position, glm::length(d.end.position - r.end.position));
    derivative = std::max(derivative, glm::length(d.derivative - r.derivative) / glm::length(r.derivative));
  }
  EXPECT_GE(compared, 400);
  EXPECT_LT(position, tolerance) << position;
  EXPECT_LT(derivative, 1e-8) << derivative;
}

TEST(Streamline, SampledFieldsStepsEndAtTheCellsFaces) {
  const auto fieldPtr = testing::curlField();
  const SampledVectVolData& field = *fieldPtr;
  // The cells: sample()'s, the far faces in the last cell; analytic fields have none.
  EXPECT_EQ(field.cellOf(Vec3(0.3, -0.2, 1.9)), (std::array<int, 3>{18, 14, 31}));
  EXPECT_EQ(field.cellOf(Vec3(2.0, 2.0, 2.0)), (std::array<int, 3>{31, 31, 31}));
  EXPECT_FALSE(field.cellOf(Vec3(2.5, 0.0, 0.0)));
  EXPECT_FALSE(VectVolData::builtin("abc")->cellOf(Vec3(1.0)));
  // One cell's reconstruction: sample() inside it, continuous across a face, its own beyond.
  const std::array<int, 3> cell{18, 14, 31};
  const Vec3 inside(0.3, -0.2, 1.9), across(0.3, -0.2 - 0.125 * 0.5, 1.9), face(0.3, -0.25, 1.9);
  EXPECT_EQ(field.sampleInCell(inside, cell)->value, field.sample(inside)->value);
  EXPECT_LT(glm::length(field.sampleInCell(face, cell)->value - field.sampleInCell(face, {18, 13, 31})->value), 1e-12);
  EXPECT_GT(glm::length(field.sampleInCell(across, cell)->jacobian[2] - field.sample(across)->jacobian[2]), 1e-4);
  EXPECT_FALSE(field.sampleInCell(Vec3(2.5, 0.0, 0.0), cell));
  EXPECT_FALSE(field.sampleInCell(inside, {32, 0, 0}));
  expectStepsEndAtTheFaces(field);
}

// The same on a curvilinear grid, whose cells' faces are curved: a cell's reconstruction is
// its trilinear map inverted at the point (extended beyond the cell), and a point near a face
// belongs to the cell on its side whichever cell was looked at last (with a tolerance of 1e-9
// of a cell there, a streamline at 1e-14 stopped at a face after a million steps of no length).
TEST(Streamline, CurvilinearFieldsStepsEndAtTheCellsFaces) {
  const auto fieldPtr = testing::curvedCurlField();
  const SampledVectVolData& field = *fieldPtr;
  const std::array<int, 3> cell{18, 14, 20};
  const Vec3 inside = field.toWorld(Vec3(18.3, 14.6, 20.2)), face = field.toWorld(Vec3(18.4, 14.0, 20.7));
  EXPECT_EQ(field.cellOf(inside), cell);
  EXPECT_EQ(field.cellOf(field.bounds().hi + Vec3(1.0)), std::nullopt);
  EXPECT_LT(glm::length(field.sampleInCell(inside, cell)->value - field.sample(inside)->value), 1e-12);
  EXPECT_LT(glm::length(field.sampleInCell(face, cell)->value - field.sampleInCell(face, {18, 13, 20})->value), 1e-12);
  const Vec3 across = field.toWorld(Vec3(18.4, 13.5, 20.7));  // (the y^2 term's derivative jumps there)
  EXPECT_GT(glm::length(field.sampleInCell(across, cell)->jacobian[2] - field.sample(across)->jacobian[2]), 1e-4);
  EXPECT_FALSE(field.sampleInCell(field.toWorld(Vec3(0.5, 3.5, 4.5)) - Vec3(0.2, 0.0, 0.0), {0, 3, 4}));  // beyond x = 0
  EXPECT_FALSE(field.sampleInCell(inside, {32, 0, 0}));
  for (const double side : {-1.0, 1.0}) {  // 1e-10 of a cell across the face from the last cell looked at
    const std::array<int, 3> last{side < 0 ? 18 : 17, 14, 20}, there{side < 0 ? 17 : 18, 14, 20};
    ASSERT_EQ(field.cellOf(field.toWorld(Vec3(last[0] + 0.5, 14.5, 20.5))), last);
    EXPECT_EQ(field.cellOf(field.toWorld(Vec3(18.0 + side * 1e-10, 14.5, 20.5))), there) << side;
  }
  expectStepsEndAtTheFaces(field);
}

// An O-grid (an annulus around the z axis whose first and last rows of nodes coincide, as in
// CFD grids around a body): a streamline circling the axis crosses that seam, where the grid's
// cells meet across a face of the grid's boundary. The field (-y, x, 0.1 + 0.1 x^2): its x and
// y parts are affine, which a trilinear reconstruction reproduces on any grid (up to the float
// samples' rounding), so two turns end on the exact circle; the rest against the same
// integration at 1e-14: within 3x the tolerance (the tolerance is each step's; two turns take
// about 390 steps) and the derivatives to 1e-8. With steps across the faces (session 27) the
// ends were 1.0e-6 to 2.5e-6 off and the derivatives 3e-4 to 2.5e-3.
// The last seed lies on the seam and on the grid's cylinder r = 1, so its streamline runs along
// the faces between two rows of cells, touching their edges at every node (the chords between
// the nodes lie inside the circle): there the cell a step starts in is a matter of rounding,
// and its end is 2.2e-8 off (1.5e-6 with steps across the faces). Its derivative in a
// direction across those faces has no one value (the flow map has two one-sided derivatives
// there, and each integration takes the side its rounding gives): 9e-6 apart. The looser
// bounds for it say so.
TEST(Streamline, CurvilinearGridsSeamsAreCrossed) {
  constexpr double kPi = 3.14159265358979323846;
  const int ni = 65, nj = 5, nk = 9;  // i around (node 64 = node 0), j radial, k along z
  std::vector<Vec3> nodes;
  std::vector<float> samples;
  for (int k = 0; k < nk; ++k)
    for (int j = 0; j < nj; ++j)
      for (int i = 0; i < ni; ++i) {
        const double a = 2.0 * kPi * (i % (ni - 1)) / (ni - 1), r = 0.5 + 0.25 * j;
        const Vec3 p(r * std::cos(a), r * std::sin(a), 0.5 * k);
        nodes.push_back(p);
        samples.insert(samples.end(), {float(-p.y), float(p.x), float(0.1 + 0.1 * p.x * p.x)});
      }
  const SampledVectVolData field({ni, nj, nk}, nodes, samples, "annulus");
  IntegrationOptions fine;
  fine.tolerance = 1e-14;
  const double tolerance = IntegrationOptions{}.tolerance * field.bounds().diagonal();
  const Vec3 seeds[] = {Vec3(1.1, 0.0, 0.2), Vec3(0.0, -0.9, 0.3), Vec3(1.2 * std::cos(0.01), -1.2 * std::sin(0.01), 0.7),
                        Vec3(1.0, 0.0, 0.2)};
  for (const Vec3& seed : seeds) {
    SCOPED_TRACE(::testing::Message() << "seed " << seed.x << " " << seed.y << " " << seed.z);
    const bool alongFaces = &seed == &seeds[3];
    const double r = std::hypot(seed.x, seed.y), a0 = std::atan2(seed.y, seed.x), t = 4.0 * kPi;
    const FlowEndDerivative d = advectWithDerivative(field, seed, Vec3(0.3, 0.1, 0.2), t);
    ASSERT_EQ(d.end.stop, StopReason::Time) << "at t = " << d.end.time;
    EXPECT_LT(std::hypot(d.end.position.x - r * std::cos(a0 + t), d.end.position.y - r * std::sin(a0 + t)), 1e-6);
    const FlowEndDerivative e = advectWithDerivative(field, seed, Vec3(0.3, 0.1, 0.2), t, fine);
    EXPECT_LT(glm::length(d.end.position - e.end.position), alongFaces ? 1e-7 : 3.0 * tolerance);
    EXPECT_LT(glm::length(d.derivative - e.derivative) / glm::length(e.derivative), alongFaces ? 1e-4 : 1e-8);
  }
}

TEST(Streamline, StopsAtTheDomainCriticalPointsAndLength) {
  const Bounds unit{Vec3(0.0), Vec3(1.0)};
  const auto east = VectVolData::analytic([](const auto& p) {
    using T = std::decay_t<decltype(p.x)>;
    return Vec3T<T>{T(1.0), T(0.0), T(0.0)};
  }, unit, "east");
  const FlowEnd out = advect(*east, Vec3(0.5), 2.0);
  EXPECT_EQ(out.stop, StopReason::LeftDomain);
  EXPECT_GT(out.position.x, 1.0 - 1e-9);  // at the boundary, still inside
  EXPECT_LE(out.position.x, 1.0);
  EXPECT_NEAR(out.time, 0.5, 1e-9);
  IntegrationOptions shortLine;
  shortLine.maxLength = 0.25;
  const FlowEnd len = advect(*east, Vec3(0.5), 2.0, shortLine);
  EXPECT_EQ(len.stop, StopReason::Length);
  EXPECT_NEAR(len.position.x, 0.75, 1e-12);
  EXPECT_NEAR(len.time, 0.25, 1e-12);
  // On a curved streamline the stop lies on the streamline, at the arc length asked for.
  const auto screwField = VectVolData::analytic(screw(0.25), kBox, "screw");
  IntegrationOptions arc;
  arc.maxLength = 1.3;
  const FlowEnd helix = advect(*screwField, Vec3(1.5, 0.5, 0.0), 10.0, arc);
  ASSERT_EQ(helix.stop, StopReason::Length);
  const double speed = std::sqrt(2.5 + 0.0625);
  EXPECT_NEAR(helix.time, 1.3 / speed, 1e-9);
  EXPECT_LT(glm::length(helix.position - screwFlow(Vec3(1.5, 0.5, 0.0), helix.time, 0.25)), 1e-8);
  EXPECT_EQ(advect(*east, Vec3(2.0), 1.0).stop, StopReason::LeftDomain);  // seed outside
  // A sink v = -x: |x| = e^-t reaches minSpeed 1e-6 at t = ln 1e6.
  const auto sink = VectVolData::analytic([](const auto& p) {
    using T = std::decay_t<decltype(p.x)>;
    return Vec3T<T>{-p.x, -p.y, -p.z};
  }, Bounds{Vec3(-2.0), Vec3(2.0)}, "sink");
  IntegrationOptions crit;
  crit.minSpeed = 1e-6;
  const FlowEnd c = advect(*sink, Vec3(1, 0, 0), 100.0, crit);
  EXPECT_EQ(c.stop, StopReason::CriticalPoint);
  EXPECT_NEAR(c.time, std::log(1e6), 0.5);
  EXPECT_LT(glm::length(c.position), 1e-6);
  EXPECT_THROW(advect(*sink, Vec3(std::nan(""), 0, 0), 1.0), InvalidArgument);
  IntegrationOptions bad;
  bad.tolerance = 0.0;
  EXPECT_THROW(advect(*sink, Vec3(1, 0, 0), 1.0, bad), InvalidArgument);
}

}  // namespace
}  // namespace smurf

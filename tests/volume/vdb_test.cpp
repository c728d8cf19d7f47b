// OpenVDB grids as sparse volumes: readVdb on files OpenVDB itself wrote (a level set of a
// sphere on an oblique, sheared lattice, beside other grids), the iso-surface against the
// sphere's closed form, the same samples dense and sparse giving the same hits, a grid far too
// large to be made dense, the writer's round trip and hostile files.

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <glm/matrix.hpp>
#include <nlohmann/json.hpp>

#include "smurf/smurf.h"
#include "support/files.h"
#include "support/temp_dir.h"

#ifdef SMURF_HAVE_OPENVDB
#include <openvdb/io/File.h>
#include <openvdb/math/Maps.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/SignedFloodFill.h>
#endif

namespace smurf {
namespace {

namespace fs = std::filesystem;

class Vdb : public testing::TempDirTest {
 protected:
  void SetUp() override {
    testing::TempDirTest::SetUp();
    if (!vdbSupported()) {
      EXPECT_NE(testing::fileErrorOf([&] { readVdb(dir_ / "x.vdb"); }).find("built without OpenVDB"), std::string::npos);
      GTEST_SKIP() << "built without OpenVDB";
    }
  }
};

// An oblique, sheared lattice: index axis a steps by column a of kAxes (world units).
const glm::dmat3 kAxes = glm::dmat3(0.21, 0.05, -0.03, -0.04, 0.19, 0.06, 0.02, 0.03, 0.23);
const Vec3 kOrigin(0.7, -1.3, 2.1);
const Vec3 kCentre(1.0, 0.5, 3.0);
constexpr double kRadius = 2.0;

// Where a ray meets the sphere (kCentre, kRadius), nearest first.
std::vector<double> sphereHits(const Ray& r) {
  const Vec3 oc = r.origin - kCentre;
  const double a = glm::dot(r.direction, r.direction), b = glm::dot(oc, r.direction);
  const double disc = b * b - a * (glm::dot(oc, oc) - kRadius * kRadius);
  if (disc <= 0.0) return {};
  const double s = std::sqrt(disc);
  return {(-b - s) / a, (-b + s) / a};
}

// Rays from a shell around the sphere towards points near its centre.
std::vector<Ray> raysAtTheSphere(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Ray> rays;
  for (int i = 0; i < n; ++i) {
    const Vec3 from = kCentre + 4.0 * glm::normalize(Vec3(g(rng), g(rng), g(rng)));
    const Vec3 to = kCentre + 1.5 * Vec3(g(rng), g(rng), g(rng)) / 2.0;
    rays.push_back(Ray{from, glm::normalize(to - from)});
  }
  return rays;
}

#ifdef SMURF_HAVE_OPENVDB

openvdb::math::Transform::Ptr obliqueTransform() {
  openvdb::math::Mat4d m = openvdb::math::Mat4d::identity();
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) m(a, b) = kAxes[a][b];  // OpenVDB: row a is index axis a's world step
    m(3, a) = kOrigin[a];
  }
  return openvdb::math::Transform::createLinearTransform(m);
}

// The signed distance to the sphere, |p - c| - r, on the oblique lattice within `band` (world
// units) of its surface, the inside flood-filled negative: a narrow-band level set built with
// OpenVDB's own API.
openvdb::FloatGrid::Ptr sphereLevelSet(double band) {
  auto grid = openvdb::FloatGrid::create(float(band));
  grid->setTransform(obliqueTransform());
  const glm::dmat3 toIndex = glm::inverse(kAxes);
  Vec3 lo(1e30), hi(-1e30);
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 w = kCentre + (kRadius + band) * Vec3(corner & 1 ? 1 : -1, corner & 2 ? 1 : -1, corner & 4 ? 1 : -1);
    const Vec3 idx = toIndex * (w - kOrigin);
    lo = glm::min(lo, idx);
    hi = glm::max(hi, idx);
  }
  openvdb::FloatGrid::Accessor acc = grid->getAccessor();
  for (int k = int(std::floor(lo.z)); k <= int(std::ceil(hi.z)); ++k) {
    for (int j = int(std::floor(lo.y)); j <= int(std::ceil(hi.y)); ++j) {
      for (int i = int(std::floor(lo.x)); i <= int(std::ceil(hi.x)); ++i) {
        const double d = glm::length(kOrigin + kAxes * Vec3(i, j, k) - kCentre) - kRadius;
        if (std::fabs(d) < band) acc.setValue(openvdb::Coord(i, j, k), float(d));
      }
    }
  }
  openvdb::tools::signedFloodFill(grid->tree());
  grid->setGridClass(openvdb::GRID_LEVEL_SET);
  grid->setName("sdf");
  return grid;
}

// A file with a vector grid first, then the level set, then a second float grid.
fs::path writeSphereFile(const fs::path& path) {
  openvdb::initialize();
  auto velocity = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
  velocity->tree().setValue(openvdb::Coord(1, 2, 3), openvdb::Vec3s(1, 0, 0));
  velocity->setName("velocity");
  auto density = openvdb::FloatGrid::create(0.0f);
  density->tree().setValue(openvdb::Coord(0, 0, 0), 2.5f);
  density->setName("density");
  openvdb::io::File(path.string()).write({velocity, sphereLevelSet(0.6), density});
  return path;
}

TEST_F(Vdb, ReadsWhatOpenVdbWrote) {
  const fs::path path = writeSphereFile(dir_ / "sphere.vdb");
  // Two scalar grids: a name is needed.
  EXPECT_NE(testing::fileErrorOf([&] { readVdb(path); })
                .find("grid: the file holds 2 scalar grids among 'density' (float), 'sdf' (float), 'velocity' (vec3s); name "
                      "the one to read"),
            std::string::npos)
      << testing::fileErrorOf([&] { readVdb(path); });
  const auto v = readVdb(path, "sdf");
  EXPECT_EQ(v->gridName(), "sdf");
  EXPECT_TRUE(v->levelSet());
  EXPECT_FLOAT_EQ(v->background(), 0.6f);
  // Against OpenVDB reading the same file.
  openvdb::io::File file(path.string());
  file.open();
  const auto theirs = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("sdf"));
  EXPECT_EQ(v->leafCount(), std::size_t(theirs->tree().leafCount()));
  EXPECT_EQ(v->activeVoxelCount(), std::size_t(theirs->tree().activeVoxelCount()));
  EXPECT_LT(glm::length(v->origin() - kOrigin), 1e-15);
  for (int a = 0; a < 3; ++a) EXPECT_LT(glm::length(v->axes()[a] - kAxes[a]), 1e-15) << a;
  const auto acc = theirs->getConstAccessor();
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> pick(-30, 60);
  int inBand = 0;
  for (int n = 0; n < 20000; ++n) {
    const openvdb::Coord c(pick(rng), pick(rng), pick(rng));
    ASSERT_EQ(v->voxel(c.x(), c.y(), c.z()), acc.getValue(c)) << c;
    // The reconstruction interpolates: at a voxel's world position, its value.
    const openvdb::Vec3d w = theirs->transform().indexToWorld(c);
    const Vec3 world(w.x(), w.y(), w.z());
    EXPECT_NEAR(v->value(world), acc.getValue(c), 1e-6) << c;
    inBand += acc.isValueOn(c);
  }
  EXPECT_GT(inBand, 100);
  EXPECT_EQ(readVdb(path, "density")->voxel(0, 0, 0), 2.5f);
  EXPECT_FALSE(readVdb(path, "density")->levelSet());
  EXPECT_NE(testing::fileErrorOf([&] { readVdb(path, "velocity"); }).find("grid 'velocity': holds vec3s values; smurf reads float and double grids"),
            std::string::npos);
  EXPECT_NE(testing::fileErrorOf([&] { readVdb(path, "pressure"); })
                .find("grid 'pressure': not in the file, which holds 'density' (float), 'sdf' (float), 'velocity' (vec3s)"),
            std::string::npos)
      << testing::fileErrorOf([&] { readVdb(path, "pressure"); });
  openvdb::io::File(path.string()).write({theirs});  // the level set alone
  EXPECT_TRUE(readScalarField(path)->asSparse());
}

TEST_F(Vdb, IsoSurfaceOfALevelSetMeetsTheSphere) {
  const auto v = readVdb(writeSphereFile(dir_ / "sphere.vdb"), "sdf");
  const double h = std::cbrt(glm::determinant(kAxes));  // the lattice's typical step
  IsoOptions o;
  o.orientation = naturalOrientation(*v);
  EXPECT_EQ(o.orientation, IsoOrientation::LevelSet);
  for (Kernel kernel : {Kernel::Trilinear, Kernel::CatmullRom}) {
    o.kernel = kernel;
    const auto s = IsoSmurf::create(v, 0.0, o);
    double worst = 0, worstNormal = 0, worstMean = 0;
    int n = 0;
    for (const Ray& r : raysAtTheSphere(2000, 7)) {
      const auto exact = sphereHits(r);
      const HitList hits = s->hitList(r);
      ASSERT_EQ(hits.size(), exact.size()) << kernelName(kernel);
      for (std::size_t q = 0; q < hits.size(); ++q) {
        const SmurfPoint p = s->point(hits, q);
        EXPECT_TRUE(s->bounds().padded(1e-9).contains(p.position()));  // the active blocks' box holds every hit
        worst = std::max(worst, std::fabs(glm::length(p.position() - kCentre) - kRadius));  // off the sphere
        worstNormal = std::max(worstNormal, std::acos(std::min(1.0, glm::dot(p.normal(), glm::normalize(p.position() - kCentre)))));
        if (kernel == Kernel::CatmullRom) worstMean = std::max(worstMean, std::fabs(p.curvature().mean() - 1.0 / kRadius));
        ++n;
      }
    }
    for (int a = 0; a < 3; ++a) {  // within the volume's box, and around the whole sphere
      EXPECT_GE(s->bounds().lo[a], v->bounds().lo[a]);
      EXPECT_LE(s->bounds().hi[a], v->bounds().hi[a]);
      EXPECT_LT(s->bounds().lo[a], kCentre[a] - kRadius);
      EXPECT_GT(s->bounds().hi[a], kCentre[a] + kRadius);
    }
    std::printf("%s on the oblique level set: %d hits, within %.2e of the sphere (%.4f of a step), normals within %.2e "
                "rad, mean curvature within %.3f of %.3f\n",
                kernelName(kernel), n, worst, worst / h, worstNormal, worstMean, 1.0 / kRadius);
    EXPECT_GT(n, 3000);
    // A distance field reconstructed from float samples, about 10 steps in radius: trilinear
    // is off by up to h^2 / (8 r) per axis (3 h^2 / (8 r) = 0.043 h here) and its gradient is
    // piecewise constant; Catmull-Rom reproduces quadratics. A wrong transform (a transposed
    // axis matrix, a missing shear) is off by whole steps.
    const bool cubic = kernel == Kernel::CatmullRom;
    EXPECT_LT(worst, (cubic ? 0.005 : 3.0 * h / (8.0 * kRadius)) * h) << kernelName(kernel);
    EXPECT_LT(worstNormal, cubic ? 0.01 : 0.15) << kernelName(kernel);
    if (cubic) {
      EXPECT_LT(worstMean, 0.15 / kRadius);
    }
  }
  EXPECT_THROW(IsoSmurf::create(v, 0.0, IsoOptions{.kernel = Kernel::BSplineInterpolating}), InvalidArgument);
}

// Two spheres 2^22 voxels apart: dense, the grid would hold 10^19 samples.
TEST_F(Vdb, FarApartLevelSetsStaySparse) {
  openvdb::initialize();
  auto grid = openvdb::FloatGrid::create(3.0f);
  openvdb::FloatGrid::Accessor acc = grid->getAccessor();
  const int far = 1 << 22;
  for (int centre : {0, far}) {
    for (int k = -12; k <= 12; ++k) {
      for (int j = -12; j <= 12; ++j) {
        for (int i = -12; i <= 12; ++i) {
          const double d = std::sqrt(double(i * i + j * j + k * k)) - 8.0;
          if (std::fabs(d) < 3.0) acc.setValue(openvdb::Coord(centre + i, j + centre / 2, k - centre / 3), float(d));
        }
      }
    }
  }
  openvdb::tools::signedFloodFill(grid->tree());
  grid->setGridClass(openvdb::GRID_LEVEL_SET);
  grid->setName("two");
  openvdb::io::File((dir_ / "two.vdb").string()).write({grid});
  const auto start = std::chrono::steady_clock::now();
  const auto v = readVdb(dir_ / "two.vdb");
  const auto s = IsoSmurf::create(v, 0.0, IsoOptions{.orientation = IsoOrientation::LevelSet});
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(v->memoryBytes(), std::size_t(16) << 20);
  EXPECT_GT(v->bounds().extent().x, 0.9 * far);
  // A ray from far outside through both centres (unit voxels, identity transform).
  const Vec3 a(0, 0, 0), b(far, far / 2, -far / 3);
  const Ray r{a - 100.0 * glm::normalize(b - a), glm::normalize(b - a)};
  const HitList hits = s->hitList(r);
  ASSERT_EQ(hits.size(), 4u);
  const double length = glm::length(b - a);
  const double expected[4] = {92.0, 108.0, 100.0 + length - 8.0, 100.0 + length + 8.0};
  for (std::size_t q = 0; q < 4; ++q) EXPECT_NEAR(hits[q].t, expected[q], 0.05) << q;
  std::printf("two spheres %d voxels apart: read and built in %.3f s, %zu leaves, %.1f MiB\n", far, seconds, v->leafCount(),
              v->memoryBytes() / 1048576.0);
}

// Tiles (a 128^3 one and an 8^3 one) in an empty background, no leaf anywhere: the surfaces
// are the tiles' boundaries, where the trilinear ramp between a tile's last voxel and the
// background's first passes the iso-value.
TEST_F(Vdb, TileBoundariesAreSurfacesToo) {
  openvdb::initialize();
  auto grid = openvdb::FloatGrid::create(0.0f);
  grid->tree().addTile(2, openvdb::Coord(0, 0, 0), 1.0f, true);    // voxels 0..127
  grid->tree().addTile(1, openvdb::Coord(200, 0, 0), 1.0f, false);  // voxels 200..207, inactive
  grid->setName("tiles");
  openvdb::io::File((dir_ / "tiles.vdb").string()).write({grid});
  const auto v = readVdb(dir_ / "tiles.vdb");
  EXPECT_EQ(v->leafCount(), 0u);
  for (Kernel kernel : {Kernel::Trilinear, Kernel::CatmullRom}) {
    const auto s = IsoSmurf::create(v, 0.5, IsoOptions{.kernel = kernel});
    const HitList hits = s->hitList(Ray{Vec3(-50.0, 3.3, 4.6), Vec3(1, 0, 0)});
    ASSERT_EQ(hits.size(), 4u) << kernelName(kernel);
    const double expected[4] = {49.5, 177.5, 249.5, 257.5};  // x = -0.5, 127.5, 199.5, 207.5
    for (std::size_t q = 0; q < 4; ++q) {
      EXPECT_NEAR(hits[q].t, expected[q], 1e-9) << kernelName(kernel) << " " << q;
      EXPECT_TRUE(s->bounds().padded(1e-9).contains(s->point(hits, q).position())) << kernelName(kernel) << " " << q;
    }
    // Density orientation: inside the tiles (above 0.5), the normal points out of them.
    EXPECT_LT(glm::length(s->point(hits, 1).normal() - Vec3(1, 0, 0)), 1e-9);
  }
  EXPECT_EQ(v->value(Vec3(1e300, 0, 0)), 0.0);  // far beyond any voxel: the background
  EXPECT_EQ(v->value(Vec3(64, 64, 64)), 1.0);
}

#endif  // SMURF_HAVE_OPENVDB

// Files pyopenvdb wrote (tests/volume/make_format_fixtures.py) against pyopenvdb's own reading
// of them (expected_vdb.json): the map to 1e-12, every voxel of the active box exactly.
TEST_F(Vdb, ReadsWhatPyopenvdbWrote) {
  const fs::path formats = testing::formatFixtures();
  std::ifstream in(formats / "expected_vdb.json");
  ASSERT_TRUE(in);
  const auto expected = nlohmann::json::parse(in);
  ASSERT_EQ(expected.size(), 2u);
  for (const auto& [name, e] : expected.items()) {
    SCOPED_TRACE(name);
    const auto v = readVdb(formats / name);
    EXPECT_EQ(v->gridName(), e["grid"].get<std::string>());
    EXPECT_EQ(v->levelSet(), e["level_set"].get<bool>());
    EXPECT_EQ(v->background(), e["background"].get<float>());
    const auto m = e["index_to_world"].get<std::vector<std::vector<double>>>();
    for (int r = 0; r < 3; ++r) {
      EXPECT_NEAR(v->origin()[r], m[r][3], 1e-12);
      for (int a = 0; a < 3; ++a) EXPECT_NEAR(v->axes()[a][r], m[r][a], 1e-12) << r << " " << a;
    }
    const auto box = e["box"].get<std::vector<std::vector<int>>>();
    const auto values = e["values_x_fastest"].get<std::vector<double>>();
    std::size_t q = 0;
    for (int k = box[0][2]; k <= box[1][2]; ++k) {
      for (int j = box[0][1]; j <= box[1][1]; ++j) {
        for (int i = box[0][0]; i <= box[1][0]; ++i) ASSERT_EQ(v->voxel(i, j, k), float(values[q++])) << i << " " << j << " " << k;
      }
    }
    EXPECT_EQ(q, values.size());
  }
  // OpenVDB's level set of a sphere (radius 1.25 about (0.5, -0.25, 1), voxels of 0.25).
  const auto sphere = readVdb(formats / "vdb_sphere_levelset.vdb");
  const auto s = IsoSmurf::create(sphere, 0.0, IsoOptions{.orientation = naturalOrientation(*sphere), .kernel = Kernel::CatmullRom});
  const auto p = s->firstHit(Ray{Vec3(0.5, -0.25, 6.0), Vec3(0, 0, -1)});
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->position().z, 2.25, 0.01);
  EXPECT_GT(p->normal().z, 0.999);
}

// A density ball on an oblique grid, zero at the border (the background of the sparse copy).
std::shared_ptr<SampledScalVolData> denseBall() {
  Grid g;
  g.size = {40, 44, 38};
  g.spacing = Vec3(0.21, 0.2, 0.24);
  g.origin = kCentre - Vec3(4.3, 4.1, 4.4);
  const double c = std::cos(0.4), s = std::sin(0.4);
  g.direction = glm::dmat3(c, s, 0, -s, c, 0, 0, 0, 1);
  std::vector<float> samples(g.sampleCount());
  for (int k = 0; k < g.size[2]; ++k) {
    for (int j = 0; j < g.size[1]; ++j) {
      for (int i = 0; i < g.size[0]; ++i) {
        const Vec3 p = g.toWorld(Vec3(i, j, k));
        const double q = glm::dot(p - kCentre, p - kCentre) / (kRadius * kRadius);
        samples[g.index(i, j, k)] = q < 1.0 ? float(100.0 * (1.0 - q) * (1.0 + 0.3 * std::sin(3.0 * p.x))) : 0.0f;
      }
    }
  }
  return std::make_shared<SampledScalVolData>(g, std::move(samples), "ball");
}

TEST_F(Vdb, SameSamplesDenseAndSparseGiveTheSameHits) {
  const auto dense = denseBall();
  writeVdb(*dense, dir_ / "ball.vdb");
  const auto sparse = readVdb(dir_ / "ball.vdb");
  EXPECT_EQ(sparse->gridName(), "density");
  EXPECT_FALSE(sparse->levelSet());
  EXPECT_EQ(naturalOrientation(*sparse), IsoOrientation::Density);
  const Grid& g = dense->grid();
  for (int k = 0; k < g.size[2]; ++k) {
    for (int j = 0; j < g.size[1]; ++j) {
      for (int i = 0; i < g.size[0]; ++i) ASSERT_EQ(sparse->voxel(i, j, k), dense->sample(i, j, k));
    }
  }
  EXPECT_EQ(sparse->voxel(-1, 0, 0), 0.0f);  // the background past the samples
  EXPECT_LT(sparse->leafCount(), std::size_t(6 * 6 * 5));  // the ball's leaves, not the grid's
  for (Kernel kernel : {Kernel::Trilinear, Kernel::CatmullRom, Kernel::BSpline}) {
    for (bool skipping : {true, false}) {
      IsoOptions o;
      o.kernel = kernel;
      o.emptySpaceSkipping = skipping;
      const auto d = IsoSmurf::create(dense, 40.0, o), s = IsoSmurf::create(sparse, 40.0, o);
      if (skipping) {
        EXPECT_LT(s->activeBlockFraction(), 1.0);
      }
      std::size_t hits = 0;
      double worstT = 0, worstNormal = 0;
      for (const Ray& r : raysAtTheSphere(1500, 11)) {
        const HitList hd = d->hitList(r), hs = s->hitList(r);
        ASSERT_EQ(hd.size(), hs.size()) << kernelName(kernel);
        for (std::size_t q = 0; q < hd.size(); ++q) {
          worstT = std::max(worstT, std::fabs(hd[q].t - hs[q].t));
          const SmurfPoint pd = d->point(hd, q), ps = s->point(hs, q);
          worstNormal = std::max(worstNormal, glm::length(pd.normal() - ps.normal()));
          EXPECT_NEAR(pd.curvature().mean(), ps.curvature().mean(), 1e-9 * (1 + std::fabs(pd.curvature().mean())));
        }
        hits += hd.size();
      }
      EXPECT_GT(hits, 1500u);
      // Same samples, same arithmetic; the traversals enter the cells from different clip
      // boxes (the grid's and the leaves'), so t differs in the last bits.
      EXPECT_LT(worstT, 1e-12) << kernelName(kernel);
      EXPECT_LT(worstNormal, 1e-12) << kernelName(kernel);
    }
  }
}

TEST_F(Vdb, WriterRoundTripKeepsTheMapAndBackground) {
  const auto dense = denseBall();
  writeVdb(*dense, dir_ / "level.vdb", VdbWriteOptions{.gridName = "phi", .background = 7.0f, .levelSet = true});
  const auto back = readVdb(dir_ / "level.vdb");
  EXPECT_EQ(back->gridName(), "phi");
  EXPECT_TRUE(back->levelSet());
  EXPECT_EQ(back->background(), 7.0f);
  EXPECT_EQ(back->voxel(1000, 0, 0), 7.0f);
  const Grid& g = dense->grid();
  EXPECT_LT(glm::length(back->origin() - g.origin), 1e-15);
  for (int a = 0; a < 3; ++a) EXPECT_LT(glm::length(back->axes()[a] - g.direction[a] * g.spacing[a]), 1e-15);
  EXPECT_EQ(back->voxel(20, 22, 19), dense->sample(20, 22, 19));
  EXPECT_EQ(back->voxel(0, 0, 0), 0.0f);  // a sample that is not the background is kept
  // Nothing is written when the path cannot be.
  EXPECT_THROW(writeVdb(*dense, dir_ / "no" / "such" / "x.vdb"), FileError);
  EXPECT_FALSE(fs::exists(dir_ / "no"));
}

TEST_F(Vdb, HostileFilesAreErrorsNamingTheFileAndGrid) {
  const auto dense = denseBall();
  writeVdb(*dense, dir_ / "good.vdb");
  std::string good;
  {
    std::ifstream in(dir_ / "good.vdb", std::ios::binary);
    good.assign(std::istreambuf_iterator<char>(in), {});
  }
  struct Case {
    std::string name, bytes, message;
  };
  std::vector<Case> cases = {
      {"empty.vdb", "", "OpenVDB cannot read it"},
      {"text.vdb", "not a grid at all\n", "OpenVDB cannot read it"},
  };
  // Cut short anywhere: a FileError, never a crash or a partial volume.
  for (std::size_t cut : {std::size_t(8), std::size_t(100), good.size() / 3, good.size() / 2, good.size() - 20, good.size() - 1}) {
    cases.push_back({"cut" + std::to_string(cut) + ".vdb", good.substr(0, cut), "truncated"});
  }
  for (const Case& c : cases) {
    const fs::path p = file(c.name, c.bytes);
    const std::string error = testing::fileErrorOf([&] { readVdb(p); });
    EXPECT_NE(error.find(p.string()), std::string::npos) << c.name << ": " << error;
    EXPECT_NE(error.find(c.message), std::string::npos) << c.name << ": " << error;
  }
  EXPECT_NE(testing::fileErrorOf([&] { readVdb(dir_ / "missing.vdb"); }).find("cannot open for reading"), std::string::npos);
  EXPECT_NE(testing::fileErrorOf([&] { readVdb(dir_); }).find("not a regular file"), std::string::npos);
  EXPECT_NE(testing::fileErrorOf([&] { readVolume(dir_ / "good.vdb"); }).find("read it with readScalarField or readVdb"),
            std::string::npos);
#ifdef SMURF_HAVE_OPENVDB
  openvdb::initialize();
  auto write = [&](const std::string& name, openvdb::GridBase::Ptr grid) {
    openvdb::io::File((dir_ / name).string()).write({grid});
    return dir_ / name;
  };
  {  // non-finite values, a frustum transform, only integer grids, a voxel too far out
    auto nan = openvdb::FloatGrid::create(0.0f);
    nan->tree().setValue(openvdb::Coord(3, 4, 5), std::nanf(""));
    nan->setName("nan");
    EXPECT_NE(testing::fileErrorOf([&] { readVdb(write("nan.vdb", nan)); }).find("grid 'nan': the value at voxel (3, 4, 5) is not finite"),
              std::string::npos);
    auto inf = openvdb::FloatGrid::create(INFINITY);
    inf->setName("inf");
    EXPECT_NE(testing::fileErrorOf([&] { readVdb(write("inf.vdb", inf)); }).find("grid 'inf' background: is not finite"), std::string::npos);
    auto frustum = openvdb::FloatGrid::create(0.0f);
    frustum->tree().setValue(openvdb::Coord(1, 1, 1), 1.0f);
    frustum->setTransform(openvdb::math::Transform::createFrustumTransform(
        openvdb::BBoxd(openvdb::Vec3d(0), openvdb::Vec3d(10)), 0.5, 2.0, 1.0));
    frustum->setName("frustum");
    EXPECT_NE(testing::fileErrorOf([&] { readVdb(write("frustum.vdb", frustum)); }).find("grid 'frustum' transform: 'NonlinearFrustumMap' is not a linear map"),
              std::string::npos)
        << testing::fileErrorOf([&] { readVdb(write("frustum.vdb", frustum)); });
    auto ints = openvdb::Int32Grid::create(0);
    ints->setName("labels");
    EXPECT_NE(testing::fileErrorOf([&] { readVdb(write("ints.vdb", ints)); }).find("no float or double grid among 'labels' (int32)"),
              std::string::npos);
    auto far = openvdb::FloatGrid::create(0.0f);
    far->tree().setValue(openvdb::Coord(1 << 24, 0, 0), 1.0f);
    far->setName("far");
    EXPECT_NE(testing::fileErrorOf([&] { readVdb(write("far.vdb", far)); }).find("grid 'far': a leaf node at (16777216, 0, 0) lies beyond"),
              std::string::npos);
    // A file metadata string whose length lies (OpenVDB allocates what it says: found by
    // fuzzing), a grid metadata value whose size runs past the grid.
    auto noted = openvdb::FloatGrid::create(0.0f);
    noted->setName("noted");
    noted->insertMeta("remark", openvdb::StringMetadata("grid note"));
    openvdb::MetaMap fileMeta;
    fileMeta.insertMeta("comment", openvdb::StringMetadata("file note"));
    openvdb::io::File((dir_ / "noted.vdb").string()).write({noted}, fileMeta);
    std::string bytes;
    {
      std::ifstream in(dir_ / "noted.vdb", std::ios::binary);
      bytes.assign(std::istreambuf_iterator<char>(in), {});
    }
    for (const auto& [note, message] : {std::pair{std::string("file note"), "metadata: 2147483647 bytes at byte "},
                                        std::pair{std::string("grid note"), "grid 'noted': 2147483647 bytes at byte "}}) {
      std::string lying = bytes;
      const auto at = lying.find(note);
      ASSERT_NE(at, std::string::npos) << note;
      lying.replace(at - 4, 4, std::string("\xff\xff\xff\x7f", 4));  // the value's size, before it
      const fs::path p = file("lying.vdb", lying);
      const std::string error = testing::fileErrorOf([&] { readVdb(p); });
      EXPECT_NE(error.find(message), std::string::npos) << error;
    }
    // A double grid is read as float.
    auto doubles = openvdb::DoubleGrid::create(0.0);
    doubles->tree().setValue(openvdb::Coord(2, 2, 2), 0.1);
    doubles->setName("doubles");
    EXPECT_EQ(readVdb(write("doubles.vdb", doubles))->voxel(2, 2, 2), 0.1f);
  }
#endif
}

}  // namespace
}  // namespace smurf

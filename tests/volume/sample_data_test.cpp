// The sample datasets that ship in data/ (data/README.md, made by scripts/make_sample_data.py):
// each reads with the shape its README row states, and every sample as nibabel and VTK read it
// (a sum and an index-weighted sum of all samples, computed with those libraries when the files
// were made, so a wrong voxel, axis order or byte order changes them). No file is missing from
// the README's table, and none is larger than the 2 MiB the project allows per file.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "smurf/smurf.h"
#include "support/files.h"

namespace smurf {
namespace {

namespace fs = std::filesystem;

const fs::path kSamples = fs::path(SMURF_SOURCE_DIR) / "data";

struct Sums {
  double sum = 0, weighted = 0;  // weighted: sum of v(i, j, k) * (i + 7 j + 13 k)
};

Sums sumsOf(const SampledScalVolData& v) {
  const Grid& g = v.grid();
  Sums s;
  for (int k = 0; k < g.size[2]; ++k)
    for (int j = 0; j < g.size[1]; ++j)
      for (int i = 0; i < g.size[0]; ++i) {
        const double x = v.samples()[g.index(i, j, k)];
        s.sum += x;
        s.weighted += x * (i + 7.0 * j + 13.0 * k);
      }
  return s;
}

TEST(SampleData, VolumesReadAsNibabelAndVtkReadThem) {
  struct Expect {
    const char* file;
    std::array<int, 3> size;
    Vec3 spacing, origin;
    double min, max, sum, weighted;  // from nibabel (NIfTI) and VTK (.vti)
  };
  for (const Expect& e :
       {Expect{"volumes/skull_64.nii.gz", {64, 64, 64}, Vec3(3.94304991, 3.94304991, 3.65078998), Vec3(0.0),
               2.17145515e-13, 5.42880249, 156293.70635930778, 112599006.04048315},
        Expect{"volumes/colin27_brain.nii.gz", {181, 217, 181}, Vec3(1.0), Vec3(-90, -125, -71), 0, 133, 158526435,
               298620372667},
        Expect{"volumes/heart.vti", {32, 32, 12}, Vec3(1, 1, 4), Vec3(0.0), 0, 255, 832283, 177501829}}) {
    SCOPED_TRACE(e.file);
    const auto v = readVolume(kSamples / e.file);
    const Grid& g = v->grid();
    EXPECT_EQ(g.size, e.size);
    EXPECT_TRUE(g.axisAligned());
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(g.spacing[a], e.spacing[a], 1e-7);
      EXPECT_NEAR(g.origin[a], e.origin[a], 1e-9);
    }
    EXPECT_NEAR(v->minValue(), e.min, 1e-6 * std::abs(e.max));
    EXPECT_NEAR(v->maxValue(), e.max, 1e-6 * std::abs(e.max));
    const Sums s = sumsOf(*v);
    // float32 samples summed in double: the two sums agree to rounding of the order only.
    EXPECT_NEAR(s.sum, e.sum, 1e-9 * std::abs(e.sum));
    EXPECT_NEAR(s.weighted, e.weighted, 1e-9 * std::abs(e.weighted));
  }
}

TEST(SampleData, FlowHasTheReactorsVelocity) {
  const auto flow = readVectorField(kSamples / "vectors/disk_out_ref.vti");
  ASSERT_FALSE(flow->isCurvilinear());
  const Grid& g = flow->grid();
  EXPECT_EQ(g.size, (std::array<int, 3>{47, 47, 41}));
  EXPECT_EQ(g.spacing, Vec3(0.25));
  EXPECT_EQ(g.origin, Vec3(-5.75, -5.75, 0.0));
  Vec3 sum(0.0);
  double largest = 0;
  std::size_t moving = 0;
  const auto& f = flow->samples();
  for (std::size_t p = 0; p < g.sampleCount(); ++p) {
    const Vec3 v(f[3 * p], f[3 * p + 1], f[3 * p + 2]);
    sum += v;
    largest = std::max({largest, std::abs(v.x), std::abs(v.y), std::abs(v.z)});
    moving += v != Vec3(0.0);
  }
  // From VTK's reading: the swirl's x and y cancel, the flow down the walls outweighs the
  // flow up the axis; a quarter of the points lie outside the reactor (V = 0).
  EXPECT_NEAR(sum.x, -6.3386816155917066e-06, 1e-9);
  EXPECT_NEAR(sum.y, 0.00080067017171023291, 1e-9);
  EXPECT_NEAR(sum.z, -377725.51867879543, 1e-6);
  EXPECT_FLOAT_EQ(largest, 20.080680847167969);
  EXPECT_EQ(moving, 67773u);
  // Inside the reactor the field answers; below the disk (outside the grid) it does not.
  EXPECT_TRUE(flow->value(Vec3(0, 0, 5)).has_value());
  EXPECT_FALSE(flow->value(Vec3(0, 0, -1)).has_value());
}

TEST(SampleData, MeshesReadWithTheirCounts) {
  // The bunny at the scan's third resolution is the zipper's raw output: it repeats 83 faces
  // and has 103 edges with more than two faces (counted independently with a few lines of
  // Python over the file when it was added); the reader removes the repeats and reports both.
  struct Expect {
    const char* file;
    std::size_t vertices, triangles, duplicates, nonManifoldEdges, boundaryLoops;
  };
  for (const Expect& e : {Expect{"meshes/armadillo.off", 26002, 52000, 0, 0, 0},
                          Expect{"meshes/bunny_res3.ply", 1889, 3768, 83, 103, 54},
                          Expect{"meshes/elephant.off", 2775, 5558, 0, 0, 0},
                          Expect{"meshes/ellipsoid.off", 162, 320, 0, 0, 0}}) {
    SCOPED_TRACE(e.file);
    MeshReport report;
    const TriangleMesh mesh = readMesh(kSamples / e.file, report);
    EXPECT_EQ(report.vertices, e.vertices);
    EXPECT_EQ(mesh.triangles.size(), e.triangles);
    EXPECT_EQ(report.duplicateFaces, e.duplicates);
    EXPECT_EQ(report.nonManifoldEdges, e.nonManifoldEdges);
    EXPECT_EQ(report.boundaryLoops, e.boundaryLoops);
  }
}

TEST(SampleData, EveryFileIsInTheReadmeAndSmall) {
  std::ifstream in(kSamples / "README.md");
  ASSERT_TRUE(in);
  std::stringstream readme;
  readme << in.rdbuf();
  int files = 0;
  for (const char* folder : {"volumes", "meshes", "vectors"}) {
    for (const auto& entry : fs::directory_iterator(kSamples / folder)) {
      const std::string name = std::string(folder) + "/" + entry.path().filename().string();
      SCOPED_TRACE(name);
      ++files;
      EXPECT_NE(readme.str().find(entry.path().filename().string()), std::string::npos)
          << name << " is not described in data/README.md";
      EXPECT_LE(fs::file_size(entry.path()), 2u << 20) << name << " is larger than 2 MiB";
    }
  }
  EXPECT_EQ(files, 8);
}

}  // namespace
}  // namespace smurf

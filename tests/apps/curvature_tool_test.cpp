// `smurf curvature MESH -o OUT.csv`: runs the tool on meshes with known curvature and reads
// its CSV back.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "smurf/smurf.h"
#include "support/temp_dir.h"

namespace smurf {
namespace {

class CurvatureTool : public testing::TempDirTest {
 protected:
  // Writes an OFF file of `m` (optionally with the faces reversed and an isolated vertex).
  std::filesystem::path off(const std::string& name, const TriangleMesh& m, bool reversed = false,
                            bool isolated = false) {
    std::ostringstream s;
    s.precision(17);
    s << "OFF\n" << m.positions.size() + (isolated ? 1 : 0) << ' ' << m.triangles.size() << " 0\n";
    for (const Vec3& p : m.positions) s << p.x << ' ' << p.y << ' ' << p.z << '\n';
    if (isolated) s << "9 9 9\n";
    for (const auto& t : m.triangles) {
      s << "3 " << t[0] << ' ' << (reversed ? t[2] : t[1]) << ' ' << (reversed ? t[1] : t[2]) << '\n';
    }
    return file(name, s.str());
  }
  // Runs the tool (after the environment assignments `env`); returns its exit code, stderr in `err`.
  int run(const std::string& args, std::string& err, const std::string& env = "") {
    const auto errFile = dir_ / "stderr.txt";
    const std::string cmd = env + std::string(SMURF_TOOL) + " curvature " + args + " 2> " + errFile.string();
    const int rc = std::system(cmd.c_str());
    std::ifstream in(errFile);
    err.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  }
  struct Row {
    double k[8];
    int boundary;
  };
  std::vector<Row> readCsv(const std::filesystem::path& path, std::string& header) {
    std::ifstream in(path);
    std::getline(in, header);
    std::vector<Row> rows;
    for (std::string line; std::getline(in, line);) {
      Row r{};
      std::istringstream s(line);
      std::string cell;
      for (double& x : r.k) {
        std::getline(s, cell, ',');
        x = cell == "nan" ? std::nan("") : std::stod(cell);
      }
      std::getline(s, cell);
      r.boundary = std::stoi(cell);
      rows.push_back(r);
    }
    return rows;
  }
};

TEST_F(CurvatureTool, SphereRowsInFileOrderWithEveryMethod) {
  const ReferenceMesh ref = reference::icosphere(3, 2.0, 0.3);
  // Written inward-wound: the tool turns it outward, so the sphere still has +1/r.
  const auto mesh = off("sphere.off", ref.mesh, true);
  // Per-vertex bounds from the measured worst errors at level 3 with jitter (jet 5.1e-3,
  // Rusinkiewicz 0.19 of max |k|); Rossl-Kobbelt is exact on spheres up to rounding.
  for (const auto& [method, tol] : {std::pair<std::string, double>{"jet", 7e-3}, {"rk", 1e-10}, {"rusinkiewicz", 0.25}}) {
    std::string err, header;
    const auto out = dir_ / ("k-" + method + ".csv");
    ASSERT_EQ(run(mesh.string() + " --method " + method + " --timing -o " + out.string(), err), 0) << err;
    const auto rows = readCsv(out, header);
    EXPECT_EQ(header, "k1,k2,d1x,d1y,d1z,d2x,d2y,d2z,boundary");
    ASSERT_EQ(rows.size(), ref.mesh.positions.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
      EXPECT_NEAR(rows[i].k[0], 0.5, 0.5 * tol) << method << " row " << i;
      EXPECT_NEAR(rows[i].k[1], 0.5, 0.5 * tol) << method << " row " << i;
      const Vec3 d1(rows[i].k[2], rows[i].k[3], rows[i].k[4]), d2(rows[i].k[5], rows[i].k[6], rows[i].k[7]);
      EXPECT_NEAR(glm::length(d1), 1.0, 1e-12);
      EXPECT_NEAR(glm::dot(d1, d2), 0.0, 1e-12);
      // Tangent at this row's vertex: rows are in file order.
      EXPECT_NEAR(glm::dot(d1, glm::normalize(ref.mesh.positions[i])), 0.0, 0.05) << method << " row " << i;
      EXPECT_EQ(rows[i].boundary, 0);
    }
    EXPECT_NE(err.find("faces reversed to point outward"), std::string::npos) << err;
    EXPECT_NE(err.find("seconds: mesh "), std::string::npos) << err;
    EXPECT_NE(err.find(", curvature "), std::string::npos) << err;
  }
}

TEST_F(CurvatureTool, BoundaryIsolatedVerticesAndErrors) {
  const ReferenceMesh ref = reference::saddle(9);
  const auto mesh = off("saddle.off", ref.mesh, false, true);
  std::string err, header;
  const auto out = dir_ / "saddle.csv";
  ASSERT_EQ(run(mesh.string() + " -o " + out.string(), err), 0) << err;
  const auto rows = readCsv(out, header);
  ASSERT_EQ(rows.size(), ref.mesh.positions.size() + 1);
  EXPECT_EQ(rows[0].boundary, 1);   // a corner
  EXPECT_EQ(rows[40].boundary, 0);  // the centre
  EXPECT_NEAR(rows[40].k[0], 1.0, 0.02);
  EXPECT_NEAR(rows[40].k[1], -1.0, 0.02);
  EXPECT_TRUE(std::isnan(rows.back().k[0]));
  EXPECT_NE(err.find("1 isolated vertices have no curvature"), std::string::npos) << err;
  EXPECT_EQ(err.find("reversed"), std::string::npos) << "an open sheet is not flipped: " << err;
  // Bad input: a clear message, exit code 1 (2 for a bad option), no output file.
  const auto none = dir_ / "none.csv";
  EXPECT_EQ(run(mesh.string() + " --method cubic -o " + none.string(), err), 2);
  EXPECT_NE(err.find("unknown curvature method 'cubic'"), std::string::npos) << err;
  EXPECT_EQ(run(file("bad.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n").string() + " -o " + none.string(), err), 1);
  EXPECT_NE(err.find("bad.off"), std::string::npos) << err;
  EXPECT_EQ(run((dir_ / "missing.ply").string() + " -o " + none.string(), err), 1);
  EXPECT_NE(err.find("missing.ply"), std::string::npos) << err;
  EXPECT_EQ(run(mesh.string() + " -j -2 -o " + none.string(), err), 2);
  EXPECT_NE(err.find("--threads"), std::string::npos) << err;
  EXPECT_FALSE(std::filesystem::exists(none));
  // An output folder that does not exist: an error naming the file, nothing left behind.
  EXPECT_EQ(run(mesh.string() + " -o " + (dir_ / "no" / "k.csv").string(), err), 1);
  EXPECT_NE(err.find("k.csv"), std::string::npos) << err;
}

// The fits have a baseline x86-64 build and an AVX2 one picked at run time; both sum in the
// same order without FMA, so SMURF_BASELINE_CPU=1 (the baseline build forced) must give the
// same bytes. (On a processor without AVX2 both runs take the baseline build.)
TEST_F(CurvatureTool, BaselineAndAvx2BuildsWriteTheSameBytes) {
  const ReferenceMesh ref = reference::torus(48, 24, 2.0, 1.0, 0.3, 11);
  const auto mesh = off("torus.off", ref.mesh);
  for (const char* method : {"jet", "rk"}) {
    std::string err;
    const auto a = dir_ / (std::string(method) + "_native.csv"), b = dir_ / (std::string(method) + "_baseline.csv");
    ASSERT_EQ(run(mesh.string() + " --method " + method + " -o " + a.string(), err), 0) << err;
    ASSERT_EQ(run(mesh.string() + " --method " + method + " -o " + b.string(), err, "SMURF_BASELINE_CPU=1 "), 0) << err;
    std::ifstream fa(a, std::ios::binary), fb(b, std::ios::binary);
    const std::string ca((std::istreambuf_iterator<char>(fa)), {}), cb((std::istreambuf_iterator<char>(fb)), {});
    EXPECT_GT(ca.size(), 1000u);
    EXPECT_TRUE(ca == cb) << method << ": the two builds disagree";
  }
}

}  // namespace
}  // namespace smurf

// PolyData out and in: VTK's own .vtp files read as VTK reads them (data/formats/, see
// tests/volume/make_format_fixtures.py), writeVtp / readVtp round trips in every data mode,
// PLY with named properties read back by the mesh reader and by its bytes, the exports of
// mesh curvature, strokes, curvature lines and stream surfaces, and hostile .vtp files.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "smurf/smurf.h"
#include "support/files.h"
#include "support/temp_dir.h"

namespace smurf {
namespace {

namespace fs = std::filesystem;

class PolyDataFiles : public testing::TempDirTest {};

const fs::path kFixtures = testing::formatFixtures();

// A small mesh with two polylines and arrays of 1, 2 and 3 components.
PolyData sample() {
  PolyData d;
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 5; ++i) d.points.emplace_back(0.1 * i + 1e-9 * k, std::sin(0.3 * j) * 7.0, k / 3.0);
  for (std::uint32_t i = 0; i + 6 < 20; ++i) d.triangles.push_back({i, i + 1, i + 5});
  d.lines = {{20, 21, 22, 27}, {40, 59}};
  std::vector<double> a, b, c;
  for (std::size_t p = 0; p < d.points.size(); ++p) {
    a.push_back(std::exp(double(p)) * 1e-10);
    b.insert(b.end(), {double(p), -double(p) / 3.0});
    c.insert(c.end(), {std::cos(double(p)), std::nan(""), 1e300});
  }
  d.addArray("a", 1, a);
  d.addArray("pair", 2, b);
  d.addArray("Normals", 3, c);
  return d;
}

void expectEqual(const PolyData& x, const PolyData& y) {
  ASSERT_EQ(x.points, y.points);
  ASSERT_EQ(x.triangles, y.triangles);
  ASSERT_EQ(x.lines, y.lines);
  ASSERT_EQ(x.pointData.size(), y.pointData.size());
  for (std::size_t i = 0; i < x.pointData.size(); ++i) {
    const auto &p = x.pointData[i], &q = y.pointData[i];
    EXPECT_EQ(p.name, q.name);
    EXPECT_EQ(p.components, q.components);
    ASSERT_EQ(p.values.size(), q.values.size()) << p.name;
    for (std::size_t k = 0; k < p.values.size(); ++k) {
      ASSERT_TRUE(p.values[k] == q.values[k] || (std::isnan(p.values[k]) && std::isnan(q.values[k]))) << p.name << " " << k;
    }
  }
}

TEST(PolyDataFixtures, VtkFilesReadAsVtkReadsThem) {
  std::ifstream in(kFixtures / "expected_polydata.json");
  ASSERT_TRUE(in);
  const auto expected = nlohmann::json::parse(in);
  ASSERT_GE(expected.size(), 2u);
  for (const auto& [name, e] : expected.items()) {
    SCOPED_TRACE(name);
    const PolyData d = readVtp(kFixtures / name);
    const auto points = e["points"].get<std::vector<double>>();
    ASSERT_EQ(d.points.size() * 3, points.size());
    for (std::size_t i = 0; i < d.points.size(); ++i) {
      for (int a = 0; a < 3; ++a) ASSERT_EQ(d.points[i][a], points[3 * i + std::size_t(a)]);
    }
    const auto polys = e["polys"].get<std::vector<std::vector<std::uint32_t>>>();
    ASSERT_EQ(d.triangles.size(), polys.size());  // the sphere source's polygons are triangles
    for (std::size_t t = 0; t < polys.size(); ++t) {
      ASSERT_EQ(std::vector<std::uint32_t>(d.triangles[t].begin(), d.triangles[t].end()), polys[t]);
    }
    EXPECT_EQ(d.lines, (e["lines"].get<std::vector<std::vector<std::uint32_t>>>()));
    for (const char* array : {"height", "Normals"}) {
      ASSERT_TRUE(d.array(array)) << array;
      EXPECT_EQ(d.array(array)->values, e[array].get<std::vector<double>>()) << array;
    }
    // And as a mesh.
    MeshReport report;
    EXPECT_EQ(readMesh(kFixtures / name, report).triangles.size(), polys.size());
  }
}

TEST_F(PolyDataFiles, VtpRoundTripsInEveryDataMode) {
  const PolyData d = sample();
  int n = 0;
  for (const VtkXmlFormat format : {VtkXmlFormat::Ascii, VtkXmlFormat::Binary, VtkXmlFormat::Appended}) {
    for (const bool compress : {false, true}) {
      SCOPED_TRACE(n);
      const fs::path path = dir_ / ("d" + std::to_string(n++) + ".vtp");
      writeVtp(d, path, format, compress);
      expectEqual(readVtp(path), d);
    }
  }
}

TEST_F(PolyDataFiles, PlyWithNamedPropertiesReadsBack) {
  const PolyData d = sample();
  for (const bool binary : {true, false}) {
    const fs::path path = dir_ / (binary ? "b.ply" : "a.ply");
    writePly(d, path, binary);
    MeshReport report;
    const TriangleMesh mesh = readMesh(path, report);
    EXPECT_EQ(mesh.positions, d.points);
    EXPECT_EQ(mesh.triangles, d.triangles);
    std::ifstream in(path, std::ios::binary);
    std::string header, line;
    while (std::getline(in, line) && line != "end_header") header += line + "\n";
    EXPECT_NE(header.find("property double a\nproperty double pair_0\nproperty double pair_1\nproperty double Normals_x\n"
                          "property double Normals_y\nproperty double Normals_z\nelement face 14\n"),
              std::string::npos)
        << header;
    EXPECT_NE(header.find("element edge 4\nproperty int vertex1\nproperty int vertex2\n"), std::string::npos) << header;
    // Vertex 7's record: x y z a pair_0 pair_1 Normals_x/y/z.
    double record[9];
    if (binary) {
      in.seekg(std::streamoff(7 * sizeof record), std::ios::cur);
      in.read(reinterpret_cast<char*>(record), sizeof record);
    } else {
      for (int v = 0; v <= 7; ++v) std::getline(in, line);
      std::istringstream s(line);
      std::string t;
      for (double& x : record) {
        s >> t;
        x = std::strtod(t.c_str(), nullptr);
      }
    }
    EXPECT_EQ(record[0], d.points[7].x);
    EXPECT_EQ(record[3], d.array("a")->values[7]);
    EXPECT_EQ(record[5], d.array("pair")->values[15]);
    EXPECT_EQ(record[6], d.array("Normals")->values[21]);
    EXPECT_TRUE(std::isnan(record[7]));
  }
  EXPECT_THROW(writePolyData(d, dir_ / "x.obj"), InvalidArgument);
}

TEST_F(PolyDataFiles, ExportsOfCurvatureStrokesLinesAndStreamSurfaces) {
  // A mesh's curvature: every array, the sphere's 1/r.
  const auto sphere = PolySmurf::fromMesh(reference::icosphere(3, 2.0).mesh, "sphere");
  const PolyData c = curvaturePolyData(sphere->mesh(), sphere->curvature());
  std::vector<std::string> names;
  for (const auto& a : c.pointData) names.push_back(a.name);
  EXPECT_EQ(names, (std::vector<std::string>{"Normals", "k1", "k2", "mean", "gaussian", "d1", "d2", "defined", "boundary"}));
  for (std::size_t v = 0; v < c.points.size(); ++v) {
    EXPECT_NEAR(c.array("k1")->values[v], 0.5, 0.02);
    EXPECT_NEAR(c.array("gaussian")->values[v], 0.25, 0.02);
    EXPECT_EQ(c.array("defined")->values[v], 1.0);
    const Vec3 n(c.array("Normals")->values[3 * v], c.array("Normals")->values[3 * v + 1], c.array("Normals")->values[3 * v + 2]);
    EXPECT_GT(glm::dot(n, glm::normalize(c.points[v])), 0.99);
  }
  writeVtp(c, dir_ / "sphere.vtp");
  expectEqual(readVtp(dir_ / "sphere.vtp"), c);
  // Strokes: world points, or picture points at z = 0 when a stroke has none.
  Stroke hatch;
  hatch.points = {{1, 2}, {3, 4}, {5, 6}};
  hatch.world = {Vec3(0.1), Vec3(0.2), Vec3(0.3)};
  hatch.widths = {0.5, 1.0, 0.5};
  Stroke outline;
  outline.kind = StrokeKind::Silhouette;
  outline.points = {{7, 8}, {9, 10}};
  Stroke dot;
  dot.points = {{1, 1}};
  const PolyData s = strokePolyData({hatch, dot, outline});
  ASSERT_EQ(s.lines.size(), 2u);
  EXPECT_EQ(s.points[2], Vec3(0.3));
  EXPECT_EQ(s.points[4], Vec3(9, 10, 0));
  EXPECT_EQ(s.array("kind")->values, (std::vector<double>{0, 0, 0, 1, 1}));
  EXPECT_EQ(s.array("width")->values, (std::vector<double>{0.5, 1.0, 0.5, 1, 1}));
  EXPECT_EQ(s.array("stroke")->values, (std::vector<double>{0, 0, 0, 2, 2}));
  EXPECT_EQ(s.array("image")->values[7], 8.0);
  // Curvature lines: arc length along each.
  CurvatureLine line;
  line.points = {Vec3(0), Vec3(3, 4, 0), Vec3(3, 4, 12)};
  const PolyData l = curvatureLinePolyData({line});
  EXPECT_EQ(l.array("arc_length")->values, (std::vector<double>{0, 5, 17}));
  // A stream surface: s and t per vertex.
  const SeedCurve seed = SeedCurve::line(Vec3(0.2, 0, 0), Vec3(1.5, 0, 0));
  StreamSurfaceOptions o;
  o.maxTime = 1.0;
  const StreamSurface surface = buildStreamSurface(*VectVolData::builtin("screw"), seed, o);
  const PolyData st = streamSurfacePolyData(surface);
  EXPECT_EQ(st.array("t")->values, surface.t);
  EXPECT_EQ(st.array("s")->values, surface.s);
  EXPECT_EQ(st.triangles, surface.mesh.triangles);
}

TEST_F(PolyDataFiles, BadArraysAndHostileVtpFiles) {
  PolyData d;
  d.points = {Vec3(0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  EXPECT_THROW(d.addArray("k 1", 1, {1, 2, 3}), InvalidArgument);
  EXPECT_THROW(d.addArray("k", 1, {1, 2}), InvalidArgument);
  d.addArray("k", 1, {1, 2, 3});
  EXPECT_THROW(d.addArray("k", 1, {1, 2, 3}), InvalidArgument);
  d.lines = {{0}};
  EXPECT_THROW(writeVtp(d, dir_ / "bad.vtp"), InvalidArgument);
  d.lines = {{0, 3}};
  EXPECT_THROW(writePly(d, dir_ / "bad.ply"), InvalidArgument);
  EXPECT_FALSE(fs::exists(dir_ / "bad.vtp"));

  auto vtp = [](const std::string& piece, const std::string& body) {
    return "<VTKFile type=\"PolyData\" byte_order=\"LittleEndian\"><PolyData><Piece " + piece + ">" + body +
           "</Piece></PolyData></VTKFile>";
  };
  const std::string points = "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">0 0 0 1 0 0 0 1 0</DataArray></Points>";
  auto polys = [](const std::string& connectivity, const std::string& offsets) {
    return "<Polys><DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">" + connectivity +
           "</DataArray><DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">" + offsets + "</DataArray></Polys>";
  };
  ASSERT_EQ(readVtp(file("ok.vtp", vtp("NumberOfPoints=\"3\" NumberOfPolys=\"1\"", points + polys("0 1 2", "3")))).triangles.size(), 1u);
  struct Case {
    std::string name, content, message;
  };
  const std::vector<Case> cases = {
      {"type.vtp", "<VTKFile type=\"ImageData\"><ImageData/></VTKFile>", "VTKFile type: 'ImageData'; expected PolyData"},
      {"verts.vtp", vtp("NumberOfPoints=\"3\" NumberOfVerts=\"1\"", points), "vertices and triangle strips are not supported"},
      {"nopoints.vtp", vtp("NumberOfPoints=\"3\"", ""), "Points: missing"},
      {"count.vtp", vtp("NumberOfPoints=\"4\"", points), "Points: the text holds fewer than the extent's 12 numbers"},
      {"huge.vtp", vtp("NumberOfPoints=\"1e12\"", points), "Piece NumberOfPoints: 1e+12 is not an integer"},
      {"nopolys.vtp", vtp("NumberOfPoints=\"3\" NumberOfPolys=\"1\"", points), "Polys: missing"},
      {"names.vtp", vtp("NumberOfPoints=\"3\" NumberOfPolys=\"1\"", points + "<Polys><DataArray type=\"Int64\" format=\"ascii\">0 1 2</DataArray></Polys>"),
       "Polys: needs DataArrays named connectivity and offsets"},
      {"index.vtp", vtp("NumberOfPoints=\"3\" NumberOfPolys=\"1\"", points + polys("0 1 3", "3")), "index 3 of cell 0 is not a point of the piece's 3"},
      {"fraction.vtp", vtp("NumberOfPoints=\"3\" NumberOfPolys=\"1\"", points + polys("0 1 1.5", "3")), "index 1.5 of cell 0"},
      {"offsets.vtp", vtp("NumberOfPoints=\"3\" NumberOfPolys=\"2\"", points + polys("0 1 2", "3 2")), "offset 1 (2) is not an increasing integer"},
      {"bigoffset.vtp", vtp("NumberOfPoints=\"3\" NumberOfPolys=\"1\"", points + polys("0 1 2", "4000000000")), "Polys connectivity: the text holds fewer"},
      {"two.vtp", vtp("NumberOfPoints=\"3\" NumberOfPolys=\"1\"", points + polys("0 1", "2")), "Polys: a polygon of 2 points"},
      {"nan.vtp", vtp("NumberOfPoints=\"3\"", "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">0 0 0 1 0 0 0 1 1e999</DataArray></Points>"),
       "Points: point 2 is not finite"},
  };
  for (const Case& c : cases) {
    const fs::path p = file(c.name, c.content);
    const std::string m = testing::fileErrorOf([&] { readVtp(p); });
    EXPECT_NE(m.find(c.message), std::string::npos) << c.name << ": " << m;
    EXPECT_NE(m.find(c.name), std::string::npos) << c.name << ": " << m;
  }
}

}  // namespace
}  // namespace smurf

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>

#include "smurf/smurf.h"
#include "support/temp_dir.h"
#include "support/data_dir.h"

namespace smurf {
namespace {

namespace fs = std::filesystem;

class MeshFiles : public testing::TempDirTest {
 protected:
  std::string error(const std::string& name, const std::string& content) {
    MeshReport r;
    try {
      readMesh(file(name, content), r);
    } catch (const FileError& e) {
      return e.what();
    }
    return "";
  }
};

// A unit cube with quads, counter-clockwise from outside.
const char* kCubeOff =
    "OFF\n8 6 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
    "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 2 3 7 6\n4 1 2 6 5\n4 0 4 7 3\n";

// Coordinates come out in the order written, in every format (a reader that evaluated the
// three coordinates of a vertex as one call's arguments swapped x and z under GCC).
TEST_F(MeshFiles, EveryFormatKeepsCoordinateOrder) {
  const std::vector<Vec3> want = {{1, 2, 3}, {4, 5, 6.5}, {7, 9, 10}};
  auto check = [&](const std::string& name, const std::string& content) {
    MeshReport r;
    const TriangleMesh m = readMesh(file(name, content), r);
    ASSERT_EQ(m.triangles.size(), 1u) << name;
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(m.positions[m.triangles[0][k]], want[k]) << name << " corner " << k;
    }
  };
  check("t.off", "OFF\n3 1 0\n1 2 3\n4 5 6.5\n7 9 10\n3 0 1 2\n");
  check("t.obj", "v 1 2 3\nv 4 5 6.5\nv 7 9 10\nf 1 2 3\n");
  check("t.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                 "element face 1\nproperty list uchar int vertex_indices\nend_header\n1 2 3\n4 5 6.5\n7 9 10\n3 0 1 2\n");
  check("t.stl", "solid t\nfacet normal 0 0 1\nouter loop\nvertex 1 2 3\nvertex 4 5 6.5\nvertex 7 9 10\n"
                 "endloop\nendfacet\nendsolid t\n");
  std::string bin(80, ' ');
  auto put = [&](const void* p, int n) { bin.append(static_cast<const char*>(p), std::size_t(n)); };
  const std::uint32_t one = 1;
  put(&one, 4);
  for (int k = 0; k < 12; ++k) {
    const float f = k < 3 ? 0.0f : float(want[(k - 3) / 3][(k - 3) % 3]);
    put(&f, 4);
  }
  bin += std::string(2, '\0');
  check("b.stl", bin);
}

TEST_F(MeshFiles, EveryFormatReadsTheCube) {
  MeshReport r;
  const TriangleMesh off = readMesh(file("c.off", kCubeOff), r);
  EXPECT_EQ(off.triangles.size(), 12u);
  EXPECT_EQ(r.polygonsTriangulated, 6u);
  EXPECT_EQ(r.boundaryLoops, 0u);
  // OBJ with 1-based and negative indices and v/t/n forms.
  std::string obj = "# cube\n";
  for (const Vec3& p : off.positions) obj += "v " + std::to_string(p.x) + " " + std::to_string(p.y) + " " + std::to_string(p.z) + "\n";
  obj += "f 1/1 4/1 3/1 2/1\nf 5//1 6//1 7//1 8//1\nf 1 2 6 5\nf 3 4 8 7\nf 2 3 7 6\nf -8 -4 -1 -5\n";
  MeshReport ro;
  EXPECT_EQ(readMesh(file("c.obj", obj), ro).triangles.size(), 12u);
  // PLY ASCII with an extra vertex property, and both binary byte orders.
  std::string head = "ply\nformat FORMAT 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n"
                     "property uchar red\nelement face 6\nproperty list uchar int vertex_indices\nend_header\n";
  auto with = [&](const std::string& fmt) {
    std::string h = head;
    h.replace(h.find("FORMAT"), 6, fmt);
    return h;
  };
  std::string ascii = with("ascii");
  for (const Vec3& p : off.positions) ascii += std::to_string(p.x) + " " + std::to_string(p.y) + " " + std::to_string(p.z) + " 7\n";
  const int quads[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {2, 3, 7, 6}, {1, 2, 6, 5}, {0, 4, 7, 3}};
  for (const auto& q : quads) ascii += "4 " + std::to_string(q[0]) + " " + std::to_string(q[1]) + " " + std::to_string(q[2]) + " " + std::to_string(q[3]) + "\n";
  MeshReport ra;
  EXPECT_EQ(readMesh(file("a.ply", ascii), ra).triangles.size(), 12u);
  for (bool big : {false, true}) {
    std::string bin = with(big ? "binary_big_endian" : "binary_little_endian");
    auto put = [&](const void* p, int n) {
      const char* c = static_cast<const char*>(p);
      for (int i = 0; i < n; ++i) bin += big ? c[n - 1 - i] : c[i];
    };
    for (const Vec3& p : off.positions) {
      for (int a = 0; a < 3; ++a) {
        const float f = float(p[a]);
        put(&f, 4);
      }
      bin += char(7);
    }
    for (const auto& q : quads) {
      bin += char(4);
      for (int k = 0; k < 4; ++k) put(&q[k], 4);
    }
    MeshReport rb;
    const TriangleMesh m = readMesh(file(big ? "be.ply" : "le.ply", bin), rb);
    EXPECT_EQ(m.triangles.size(), 12u);
    EXPECT_EQ(m.positions[6], Vec3(1, 1, 1));
    EXPECT_NE(error(big ? "be_trunc.ply" : "le_trunc.ply", bin.substr(0, bin.size() - 3)).find("truncated"), std::string::npos);
  }
  // STL, ASCII and binary: corners welded into 8 vertices.
  std::string stl = "solid cube\n", bstl(80, ' ');
  const std::uint32_t n = 12;
  bstl.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : off.triangles) {
    stl += "facet normal 0 0 0\nouter loop\n";
    bstl.append(12, '\0');
    for (auto v : t) {
      const Vec3& p = off.positions[v];
      stl += "vertex " + std::to_string(p.x) + " " + std::to_string(p.y) + " " + std::to_string(p.z) + "\n";
      for (int a = 0; a < 3; ++a) {
        const float f = float(p[a]);
        bstl.append(reinterpret_cast<const char*>(&f), 4);
      }
    }
    stl += "endloop\nendfacet\n";
    bstl.append(2, '\0');
  }
  stl += "endsolid cube\n";
  for (const auto& [name, content] : {std::pair{"a.stl", stl}, std::pair{"b.stl", bstl}}) {
    MeshReport rs;
    const TriangleMesh m = readMesh(file(name, content), rs);
    EXPECT_EQ(m.positions.size(), 8u) << name;
    EXPECT_EQ(rs.weldedVertices, 28u) << name;
    EXPECT_EQ(rs.boundaryLoops, 0u) << name;
  }
}

// Binary PLY elements whose records all have one size are read on every thread (vertices, and
// faces whose lists all hold 3 indices); any other element, or one with a record the fast
// path cannot take, is read value by value. Both must give what the ASCII file gives, and the
// same errors, on one thread and on two. The sheet has 2 x 199 x 149 = 59,204 triangles (four
// chunks of 16,384), a scalar before the face list and one after the vertices' coordinates.
TEST_F(MeshFiles, BinaryPlyRecordsReadOnEveryThreadAsTheAsciiFile) {
  const int nx = 200, ny = 150;
  std::vector<Vec3> points;
  std::vector<std::array<std::uint32_t, 3>> tris;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) points.push_back(Vec3(i + 0.125 * std::sin(j), j, 0.01 * i * j + 1.0 / 3.0));
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      const std::uint32_t a = std::uint32_t(j * nx + i), b = a + 1, c = a + std::uint32_t(nx), d = c + 1;
      tris.push_back({a, b, d});
      tris.push_back({a, d, c});
    }
  // The file: `last` replaces the last face's list (its count first), `indexType` names the
  // list's entries ("int", "uint" or "float").
  auto ply = [&](const std::string& format, const std::vector<double>& last = {}, const std::string& indexType = "int") {
    const bool big = format == "binary_big_endian", ascii = format == "ascii";
    std::string f = "ply\nformat " + format + " 1.0\nelement vertex " + std::to_string(points.size()) +
                    "\nproperty double x\nproperty double y\nproperty double z\nproperty uchar red\nelement face " +
                    std::to_string(tris.size()) + "\nproperty uchar flags\nproperty list uchar " + indexType +
                    " vertex_indices\nend_header\n";
    auto put = [&](const auto& value) {
      const char* c = reinterpret_cast<const char*>(&value);
      const int n = int(sizeof value);
      for (int i = 0; i < n; ++i) f += big ? c[n - 1 - i] : c[i];
    };
    char buf[96];  // three numbers of up to 24 characters and a flag
    for (const Vec3& q : points) {
      if (ascii) {
        std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g 9\n", q.x, q.y, q.z);
        f += buf;
      } else {
        for (int a = 0; a < 3; ++a) put(q[a]);
        put(std::uint8_t(9));
      }
    }
    for (std::size_t t = 0; t < tris.size(); ++t) {
      std::vector<double> list = {3.0, double(tris[t][0]), double(tris[t][1]), double(tris[t][2])};
      if (t + 1 == tris.size() && !last.empty()) list = last;
      if (ascii) {
        f += "1";
        for (double v : list) f += " " + std::to_string(v);
        f += "\n";
        continue;
      }
      put(std::uint8_t(1));
      put(std::uint8_t(list[0]));
      for (std::size_t k = 1; k < list.size(); ++k) {
        if (indexType == "float") put(float(list[k]));
        else if (indexType == "uint") put(std::uint32_t(list[k]));
        else put(std::int32_t(list[k]));
      }
    }
    return f;
  };
  MeshReport report;
  const TriangleMesh want = readMesh(file("sheet.ply", ply("ascii")), report);
  ASSERT_EQ(want.triangles.size(), tris.size());
  const std::uint32_t n0 = tris.back()[0], n1 = tris.back()[1], n2 = tris.back()[2];
  for (int threads : {1, 2}) {
    setMaxThreads(threads);
    for (const std::string format : {"binary_little_endian", "binary_big_endian"}) {
      SCOPED_TRACE(format + " on " + std::to_string(threads) + " threads");
      for (const std::string type : {"int", "uint", "float"}) {
        const TriangleMesh m = readMesh(file("sheet_" + type + ".ply", ply(format, {}, type)), report);
        EXPECT_EQ(m.positions, want.positions) << type;
        EXPECT_EQ(m.triangles, want.triangles) << type;
      }
      // A quad at the end: the faces are read value by value, the quad cut in two.
      MeshReport quad;
      const TriangleMesh q = readMesh(file("sheet_quad.ply", ply(format, {4.0, double(n0), double(n1), double(n2), 0.0})), quad);
      EXPECT_EQ(q.triangles.size(), tris.size() + 1);
      EXPECT_EQ(quad.polygonsTriangulated, 1u);
      EXPECT_TRUE(std::equal(want.triangles.begin(), want.triangles.end() - 1, q.triangles.begin()));
      // Errors in the last face name it, as the value-by-value reader does.
      const std::string last = std::to_string(tris.size() - 1);
      EXPECT_NE(error("sheet_range.ply", ply(format, {3.0, double(n0), double(n1), double(points.size())}))
                    .find("face " + last + ": vertex index " + std::to_string(points.size()) + " is out of range"),
                std::string::npos);
      EXPECT_NE(error("sheet_frac.ply", ply(format, {3.0, double(n0), double(n1), 2.5}, "float")).find("is not an integer"),
                std::string::npos);
      EXPECT_NE(error("sheet_two.ply", ply(format, {2.0, double(n0), double(n1)})).find("need at least 3"), std::string::npos);
      const std::string whole = ply(format);
      EXPECT_NE(error("sheet_cut.ply", whole.substr(0, whole.size() - 5)).find("truncated"), std::string::npos);
    }
  }
  setMaxThreads(0);
}

TEST_F(MeshFiles, DefectsAreCountedOrRejected) {
  // Unusable: named errors.
  EXPECT_NE(error("nan.off", "OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n").find("vertex 1 has a non-finite"), std::string::npos);
  EXPECT_NE(error("range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n").find("face 0: vertex index 7 is out of range"), std::string::npos);
  EXPECT_NE(error("short.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").find("ends early"), std::string::npos);
  EXPECT_NE(error("two.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n").find("need at least 3"), std::string::npos);
  EXPECT_NE(error("huge.off", "OFF\n2000000000 1 0\n").find("more vertices and faces than the file"), std::string::npos);
  EXPECT_NE(error("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n").find("line 4 (face 0): vertex index 9"), std::string::npos);
  EXPECT_NE(error("x.ply", "ply\nformat binary_middle_endian 1.0\nend_header\n").find("unknown format"), std::string::npos);
  // A header that claims far more entries than the rest of the file holds is refused before
  // anything is allocated for them (50M vertices of 12 bytes in 1 MB: 1.2 GB was allocated).
  const std::string claims = "ply\nformat binary_little_endian 1.0\nelement vertex 50000000\nproperty float x\n"
                             "property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                             "end_header\n" + std::string(1 << 20, '\x01');
  EXPECT_NE(error("claims.ply", claims).find("element 'vertex' claims 50000000 entries, more than the rest of the file holds"),
            std::string::npos);
  const std::string asciiClaims = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                  "property float z\nelement face 100\nproperty list uchar int vertex_indices\nend_header\n"
                                  "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  EXPECT_NE(error("claims2.ply", asciiClaims).find("element 'face' claims 100 entries"), std::string::npos);
  EXPECT_NE(error("x.xyz", "").find("unknown mesh format"), std::string::npos);
  EXPECT_NE(error("deg.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n2 0 0\n3 0 1 2\n").find("no usable triangles"), std::string::npos);
  // Repairable: counted.
  MeshReport r;
  const TriangleMesh m = readMesh(file("defects.off",
                                       "OFF\n8 6 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 0 -1\n2 0 0\n5 5 5\n0.5 0 0\n"
                                       "3 0 1 2\n3 0 1 3\n3 0 1 4\n3 2 0 1\n3 0 1 5\n3 0 7 1\n"),
                                  r);
  EXPECT_EQ(r.duplicateFaces, 1u);    // 2 0 1 is 0 1 2 again
  EXPECT_EQ(r.degenerateFaces, 2u);   // 0 1 5 and 0 7 1 are collinear
  EXPECT_EQ(r.nonManifoldEdges, 1u);  // edge 0-1 has three triangles
  EXPECT_EQ(r.isolatedVertices, 3u);  // 5, 6, 7
  EXPECT_EQ(m.triangles.size(), 3u);
  EXPECT_NE(r.summary().find("1 duplicate faces removed"), std::string::npos);
  // Two tetrahedra sharing one vertex: a non-manifold vertex. An open box: one boundary loop.
  MeshReport bow;
  readMesh(file("bowtie.off", "OFF\n5 2 0\n0 0 0\n1 0 0\n0 1 0\n-1 0 0\n0 -1 0\n3 0 1 2\n3 0 3 4\n"), bow);
  EXPECT_EQ(bow.nonManifoldVertices, 1u);
  EXPECT_EQ(bow.boundaryLoops, 1u);  // the two triangles' boundaries meet at vertex 0
  MeshReport box;
  std::string open = kCubeOff;
  open.replace(open.find("8 6 0"), 5, "8 5 0");
  open = open.substr(0, open.rfind("4 0 4 7 3"));
  readMesh(file("open.off", open), box);
  EXPECT_EQ(box.boundaryLoops, 1u);
  // The cube without its top and bottom: a tube with two boundary loops.
  MeshReport tube;
  readMesh(file("tube.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
                            "f 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n"), tube);
  EXPECT_EQ(tube.boundaryLoops, 2u);
  EXPECT_EQ(tube.nonManifoldEdges + tube.nonManifoldVertices + tube.isolatedVertices, 0u);
}

// A mesh large enough that its vertices are checked in several chunks on several threads:
// loops and non-manifold features that cross the chunks are counted once.
TEST(MeshReports, CountsOnALargeSheetWithHolesAndFins) {
  const std::uint32_t n = 300;  // 90,000 vertices
  std::vector<Vec3> positions;
  for (std::uint32_t j = 0; j < n; ++j) {
    for (std::uint32_t i = 0; i < n; ++i) positions.emplace_back(i, j, 0.0);
  }
  auto at = [n](std::uint32_t i, std::uint32_t j) { return j * n + i; };
  std::vector<std::array<std::uint32_t, 3>> triangles;
  int holes = 0;
  for (std::uint32_t j = 0; j + 1 < n; ++j) {
    for (std::uint32_t i = 0; i + 1 < n; ++i) {
      // Square holes of 3 x 3 cells, every 37 cells in both directions: 64 holes.
      if (i % 37 >= 10 && i % 37 < 13 && j % 37 >= 10 && j % 37 < 13 && i < 296 && j < 296) {
        if (i % 37 == 10 && j % 37 == 10) ++holes;
        continue;
      }
      triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  }
  // Fins on 5 interior diagonals (a third triangle on the edge): 5 non-manifold edges.
  for (std::uint32_t k = 0; k < 5; ++k) {
    const std::uint32_t i = 20 + 50 * k, j = 150;
    positions.emplace_back(i + 0.5, j + 0.5, 1.0);
    triangles.push_back({at(i, j), at(i + 1, j + 1), std::uint32_t(positions.size() - 1)});
  }
  MeshReport r;
  const TriangleMesh m = validateMesh(positions, triangles, "sheet", r);
  EXPECT_EQ(holes, 64);
  // The outer boundary, the holes, and each fin's two free edges (one loop through its
  // apex and the edge's ends).
  EXPECT_EQ(r.boundaryLoops, 1u + 64u + 5u);
  EXPECT_EQ(r.nonManifoldEdges, 5u);
  EXPECT_EQ(r.nonManifoldVertices, 0u);
  EXPECT_EQ(r.isolatedVertices, 64u * 4u);  // the 2 x 2 vertices inside each hole
  EXPECT_EQ(m.triangles.size(), triangles.size());
}

TEST_F(MeshFiles, NumbersAreReadAsCppSpellsThem) {
  // Full double precision, a leading '+', exponents, OBJ's i/t/n index forms, CRLF lines.
  MeshReport r;
  const TriangleMesh m = readMesh(file("digits.obj", "v +0.12345678901234567 0 0\r\nv 1e0 0 0\r\n"
                                                     "v 0 1.0E+0 -0\r\nvt 0 0\r\nf 1/1 2//1 3/1/1\r\n"),
                                  r);
  ASSERT_EQ(m.positions.size(), 3u);
  EXPECT_EQ(m.positions[0].x, 0.12345678901234567);
  EXPECT_EQ(m.positions[2], Vec3(0, 1, 0));
  EXPECT_EQ(m.triangles.size(), 1u);
  // Not numbers, and numbers beyond a double: named errors.
  EXPECT_NE(error("comma.off", "OFF\n3 1 0\n0,5 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").find("vertex 0: '0,5' is not a number"),
            std::string::npos);
  EXPECT_NE(error("big.off", "OFF\n3 1 0\n1e999 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").find("vertex 0 has a non-finite"),
            std::string::npos);
  EXPECT_NE(error("sign.off", "OFF\n3 1 0\n+-1 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").find("vertex 0: '+-1' is not a number"),
            std::string::npos);
  MeshReport tiny;  // below the smallest subnormal: zero, as strtod gives
  EXPECT_EQ(readMesh(file("tiny.off", "OFF\n3 1 0\n-1e-999 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"), tiny).positions[0].x, 0.0);
  EXPECT_NE(error("short.obj", "v 0 0\n").find("line 1: 'v' needs three numbers"), std::string::npos);
  EXPECT_NE(error("nan.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 nan 0\nvertex 0 1 0\n"
                             "endloop\nendfacet\nendsolid x\n").find("triangle 0, corner 1 has a non-finite coordinate"),
            std::string::npos);
  EXPECT_NE(error("idx.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x3\n").find("line 4: 'x3' is not a vertex index"),
            std::string::npos);
  EXPECT_NE(error("ascii.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                               "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                               "0 0 0\n1 0 zero\n0 1 0\n3 0 1 2\n").find("vertex 1: 'zero' is not a number"),
            std::string::npos);
}

// An icosphere, counter-clockwise from outside.
TriangleMesh icosphere(int levels) { return reference::icosphere(levels).mesh; }

// x, then y, then z: the order of Vec3(N(rng), N(rng), N(rng))'s arguments is up to the
// compiler (GCC and Clang differ), and with it which rays a test casts.
Vec3 gaussian3(std::normal_distribution<double>& N, std::mt19937& rng) {
  const double x = N(rng), y = N(rng);
  return Vec3(x, y, N(rng));
}

// The mesh in one of the two traversal modes (PolyOptions::robust), and the mode's name for
// SCOPED_TRACE.
std::shared_ptr<PolySmurf> meshInMode(const TriangleMesh& m, const std::string& name, bool robust,
                                      bool orientOutward = true, BvhQuality quality = BvhQuality::Medium) {
  PolyOptions po;
  po.robust = robust;
  po.orientOutward = orientOutward;
  po.bvhQuality = quality;
  return PolySmurf::fromMesh(m, name, po);
}
const char* traversalName(bool robust) { return robust ? "robust traversal" : "Embree's default traversal"; }

// Brute force in double: every triangle crossed by the ray in (tMin, tMax).
std::vector<double> bruteForce(const TriangleMesh& m, const Ray& ray) {
  std::vector<double> ts;
  for (const auto& f : m.triangles) {
    const Vec3 &a = m.positions[f[0]], &b = m.positions[f[1]], &c = m.positions[f[2]];
    const Vec3 e1 = b - a, e2 = c - a, p = glm::cross(ray.direction, e2);
    const double det = glm::dot(e1, p);
    if (std::fabs(det) < 1e-300) continue;
    const Vec3 s = ray.origin - a;
    const double u = glm::dot(s, p) / det;
    const Vec3 q = glm::cross(s, e1);
    const double v = glm::dot(ray.direction, q) / det, t = glm::dot(e2, q) / det;
    const double eps = 1e-12;
    if (u >= -eps && v >= -eps && u + v <= 1 + eps && t > ray.tMin && t < ray.tMax) ts.push_back(t);
  }
  std::sort(ts.begin(), ts.end());
  std::vector<double> unique;
  for (double t : ts) {
    if (unique.empty() || t - unique.back() > 1e-9) unique.push_back(t);  // edge/vertex hits
  }
  return unique;
}

// Both traversal modes (PolyOptions::robust), and the robust one on Embree's fast-built BVH
// (BvhQuality::Low): on a closed mesh the consistency checks find what the single-precision
// traversal loses, so none may miss a crossing.
// PolySmurf's topology is made from the vertex-face rows that validation made: they must be
// the final mesh's, after duplicate and degenerate faces are dropped and an inward mesh is
// flipped, on one thread and on several (validation files rows in blocks of faces there).
TEST(PolySmurf, TopologyFromValidationsRowsIsTheMeshsOwn) {
  TriangleMesh m = icosphere(5);  // 20,480 faces: two blocks of rows on two threads
  for (auto& t : m.triangles) std::swap(t[1], t[2]);  // inward: flipped by the constructor
  const std::size_t nv = m.positions.size();
  m.positions.push_back(Vec3(5, 5, 5));  // an isolated vertex
  m.triangles.insert(m.triangles.begin() + 7, m.triangles[100]);  // a duplicate, early on
  m.triangles.push_back({0, 1, 1});                                // a degenerate face
  for (int threads : {1, 2}) {
    setMaxThreads(threads);
    const auto s = PolySmurf::fromMesh(m, "icosphere");
    EXPECT_TRUE(s->report().orientationFlipped);
    EXPECT_EQ(s->report().duplicateFaces, 1u);
    EXPECT_EQ(s->report().degenerateFaces, 1u);
    const MeshTopology fresh(s->mesh());
    const MeshTopology& kept = s->topology();
    ASSERT_EQ(kept.vertexCount(), nv + 1);
    ASSERT_EQ(kept.faceCount(), s->mesh().triangles.size());
    for (std::uint32_t v = 0; v <= nv; ++v) {
      ASSERT_TRUE(std::ranges::equal(kept.faces(v), fresh.faces(v))) << "vertex " << v;
      ASSERT_TRUE(std::ranges::equal(kept.ring(v), fresh.ring(v))) << "vertex " << v;
      ASSERT_EQ(kept.boundary(v), fresh.boundary(v)) << "vertex " << v;
    }
    for (std::uint32_t f = 0; f < kept.faceCount(); ++f) {
      for (int e = 0; e < 3; ++e) ASSERT_EQ(kept.across(f, e), fresh.across(f, e)) << "face " << f;
    }
  }
  setMaxThreads(0);
}

TEST(PolySmurf, HitListsAgainstBruteForceIncludingEdgesAndVertices) {
  const TriangleMesh m = icosphere(3);
  for (const auto& [robust, quality] : {std::pair{true, BvhQuality::Medium}, std::pair{false, BvhQuality::Medium},
                                        std::pair{true, BvhQuality::Low}}) {
    SCOPED_TRACE(std::string(traversalName(robust)) + (quality == BvhQuality::Low ? ", BvhQuality::Low" : ""));
    auto s = meshInMode(m, "icosphere", robust, true, quality);
    std::mt19937 rng(1);
    std::normal_distribution<double> N;
    std::uniform_int_distribution<std::size_t> V(0, m.positions.size() - 1), F(0, m.triangles.size() - 1);
    long missed = 0, missedAtVertex = 0, extra = 0, off = 0, touching = 0;
    for (int i = 0; i < 10000; ++i) {
      // A third of the rays aim at vertices, a third at edge midpoints, the rest anywhere.
      Vec3 target;
      if (i % 3 == 0) {
        target = m.positions[V(rng)];
      } else if (i % 3 == 1) {
        const auto& f = m.triangles[F(rng)];
        target = 0.5 * (m.positions[f[0]] + m.positions[f[1]]);
      } else {
        target = 0.9 * gaussian3(N, rng) * 0.5;
      }
      const Vec3 o = 3.0 * glm::normalize(gaussian3(N, rng));
      const Ray ray{o, glm::normalize(target - o)};
      const auto ref = bruteForce(m, ray);
      const HitList h = s->hitList(ray);
      // The mesh is closed and the origin outside: crossings come in pairs. An odd reference
      // count is a ray that only touches the mesh at a silhouette vertex or edge; whether
      // Embree's single-precision traversal reports such a touch is not defined, so these
      // rays are counted apart rather than compared.
      if (ref.size() % 2 == 1) {
        ++touching;
        continue;
      }
      if (h.size() < ref.size()) ++(i % 3 == 0 ? missedAtVertex : missed);
      if (h.size() > ref.size()) ++extra;
      if (h.size() == ref.size()) {
        for (std::size_t k = 0; k < ref.size(); ++k) off += std::fabs(h[k].t - ref[k]) > 1e-12;
      }
      if (!ref.empty()) {
        const auto p = s->firstHit(ray);
        if (h.size() == ref.size()) {
          ASSERT_TRUE(p) << "ray " << i;
          EXPECT_NEAR(p->hit().t, ref[0], 1e-12);
        }
      }
    }
    std::printf("%s%s, 1e4 rays: %ld missed, %ld missed at a vertex, %ld extra, %ld off, %ld touching\n",
                robust ? "robust" : "default", quality == BvhQuality::Low ? " (low-quality BVH)" : "", missed, missedAtVertex, extra, off, touching);
    EXPECT_EQ(missed, 0);  // rays through edges and anywhere else: nothing missed
    EXPECT_EQ(missedAtVertex, 0);  // see RaysExactlyThroughVerticesLoseNoCrossing
    EXPECT_EQ(extra, 0);
    EXPECT_EQ(off, 0);
    // Not a tolerance: how many rays were left out because they only touch the mesh (about
    // one in ten of the rays aimed at a vertex of this coarse sphere).
    EXPECT_LT(touching, 500) << "rays that only touch the mesh";
  }
}

// An open sheet, where no consistency check can tell a lost crossing: the height field
// z = 0.15 sin(3x) cos(2y) on [-1, 1]^2 (jittered 40 x 40 grid), and 10^4 steep rays from
// above exactly through its vertices and edge midpoints, each of which crosses the sheet
// exactly once (the ray falls faster than the sheet can rise). What each mode loses is
// printed; measured: robust traversal 1 ray (through a vertex: Embree's robust test is
// watertight along edges but a float-rounded ray can still pass between the faces of a
// vertex), Embree's default traversal 583 (at edges and vertices alike). Every hit that either
// mode reports must be the exact crossing.
TEST(PolySmurf, HitListsAgainstBruteForceOnAnOpenSheet) {
  TriangleMesh m;
  const int n = 40;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> J(-0.3, 0.3), U(0.0, 1.0);
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) {
      const bool rim = i == 0 || j == 0 || i == n || j == n;
      const double x = -1.0 + 2.0 * (i + (rim ? 0.0 : J(rng))) / n, y = -1.0 + 2.0 * (j + (rim ? 0.0 : J(rng))) / n;
      m.positions.emplace_back(x, y, 0.15 * std::sin(3 * x) * std::cos(2 * y));
    }
  }
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const std::uint32_t a = std::uint32_t(j * (n + 1) + i), b = a + 1, c = a + n + 1, d = c + 1;
      m.triangles.push_back({a, b, d});
      m.triangles.push_back({a, d, c});
    }
  }
  std::uniform_int_distribution<std::size_t> F(0, m.triangles.size() - 1);
  long lostBy[2] = {0, 0};  // robust, default
  for (bool robust : {true, false}) {
    SCOPED_TRACE(traversalName(robust));
    auto s = meshInMode(m, "sheet", robust, false);
    long lost = 0, wrong = 0, firstLost = 0;
    for (int k = 0; k < 10000; ++k) {
      // Inner vertices and edge midpoints (corner, or the middle of a triangle's first edge).
      const auto& f = m.triangles[F(rng)];
      const Vec3 target = k % 2 == 0 ? m.positions[f[0]] : 0.5 * (m.positions[f[0]] + m.positions[f[1]]);
      if (std::fabs(target.x) > 0.95 || std::fabs(target.y) > 0.95) continue;
      // Tilted up to 0.2 from the vertical: the sheet's slope is at most 0.45.
      const double a = 2 * 3.14159265358979 * U(rng), r = 0.2 * U(rng);
      const Vec3 d = glm::normalize(Vec3(r * std::cos(a), r * std::sin(a), -1.0));
      const Ray ray{target - 2.0 * d, d};
      const auto ref = bruteForce(m, ray);
      ASSERT_EQ(ref.size(), 1u) << "ray " << k << " should cross the sheet once";
      const HitList h = s->hitList(ray);
      lost += h.empty();
      for (std::size_t i = 0; i < h.size(); ++i) wrong += std::fabs(h[i].t - ref[0]) > 1e-12;
      const auto p = s->firstHit(ray);
      firstLost += !p;
      if (p) wrong += std::fabs(p->hit().t - ref[0]) > 1e-12;
    }
    std::printf("%s traversal, open sheet, 1e4 rays through vertices and edges: %ld hit lists and %ld first hits "
                "lost, %ld wrong\n", robust ? "robust" : "default", lost, firstLost, wrong);
    EXPECT_EQ(wrong, 0);
    EXPECT_EQ(firstLost, lost);  // the first hit is the hit list's only one
    lostBy[robust ? 0 : 1] = lost;
  }
  // Robust traversal loses at most the vertex rays measured above (2 allows one more such
  // ray should Embree's float rounding of these rays change, not the hundreds of the default
  // traversal); the default traversal really is the other mode.
  EXPECT_LE(lostBy[0], 2);
  EXPECT_GT(lostBy[1], 50 * std::max(lostBy[0], 1L));
}

// Embree's robust intersector is not watertight at vertices in single precision: a ray
// exactly through a vertex, far from its origin, can slip between all of the vertex's faces
// in every pass (without the rescue path: 10 of these 10,000 rays, and the first hit was
// then the exit). On a closed mesh PolySmurf notices (crossings that do not alternate, or a
// first crossing that leaves while the ray starts outside) and tests the faces around the
// candidates in double precision.
TEST(PolySmurf, RaysExactlyThroughVerticesLoseNoCrossing) {
  const TriangleMesh m = icosphere(3);
  for (bool robust : {true, false}) {  // either traversal: the rescue does not depend on it
    SCOPED_TRACE(traversalName(robust));
    auto s = meshInMode(m, "icosphere", robust);
    std::mt19937 rng(11);
    std::normal_distribution<double> N;
    std::uniform_int_distribution<std::size_t> V(0, m.positions.size() - 1);
    long compared = 0, lost = 0, extra = 0, firstWrong = 0;
    for (int i = 0; i < 10000; ++i) {
      const Vec3 o = 3.0 * glm::normalize(gaussian3(N, rng));
      const Ray ray{o, glm::normalize(m.positions[V(rng)] - o)};
      const auto ref = bruteForce(m, ray);
      if (ref.size() % 2 == 1) continue;  // only touches the sphere (see above)
      ++compared;
      const HitList h = s->hitList(ray);
      lost += h.size() < ref.size();
      extra += h.size() > ref.size();
      const auto p = s->firstHit(ray);
      firstWrong += !ref.empty() && (!p || std::fabs(p->hit().t - ref[0]) > 1e-12);
    }
    EXPECT_GT(compared, 9000);
    EXPECT_EQ(lost, 0);
    EXPECT_EQ(extra, 0);
    EXPECT_EQ(firstWrong, 0);
  }
}

// The batch API answers exactly what firstHit and hitList answer, ray by ray, on a closed and an open
// mesh (rays at vertices, edges and anywhere, misses included), and refuses mismatched spans.
TEST(PolySmurf, BatchesAreFirstHitAndHitListBitForBit) {
  TriangleMesh open = icosphere(3);
  open.triangles.resize(open.triangles.size() - 40);  // a hole
  for (const TriangleMesh& m : {icosphere(3), open}) {
    auto s = PolySmurf::fromMesh(m, "icosphere");
    std::mt19937 rng(3);
    std::normal_distribution<double> N;
    std::uniform_int_distribution<std::size_t> V(0, m.positions.size() - 1);
    std::vector<Ray> rays;
    for (int i = 0; i < 3008; ++i) {  // 94 x 32: the runs below start on a batch group's boundary
      const Vec3 o = 3.0 * glm::normalize(gaussian3(N, rng));
      const Vec3 target = i % 3 == 0 ? m.positions[V(rng)] : 1.2 * gaussian3(N, rng);
      rays.push_back(Ray{o, glm::normalize(target - o)});
    }
    // Coherent runs (one origin 20 radii away, so that 16 rays span a narrow cone, and not so far
    // that the batch goes ray by ray, framed, as rays from beyond 16 box radii do), which go through
    // Embree's packet traversal (PolySmurf takes packets of 16 or 8 lanes within its groups of
    // 32 rays, so the runs must start at a multiple of 32): each run aims its rays at vertices,
    // edge midpoints or anywhere near one point of the sphere, where the packet and the ray alone
    // could end on different faces around an edge or a vertex.
    std::uniform_int_distribution<std::size_t> F(0, m.triangles.size() - 1);
    for (int run = 0; run < 200; ++run) {
      const Vec3 o = 20.0 * glm::normalize(gaussian3(N, rng));  // near enough for the batch path
      const auto& t = m.triangles[F(rng)];
      for (int k = 0; k < 16; ++k) {
        const Vec3 a = m.positions[t[k % 3]], b = m.positions[t[(k + 1) % 3]];
        const Vec3 target = k % 4 == 0 ? a : k % 4 == 1 ? 0.5 * (a + b) : a + 0.05 * gaussian3(N, rng);
        rays.push_back(Ray{o, glm::normalize(target - o)});
      }
    }
    std::vector<std::optional<SmurfPoint>> batch(rays.size());
    s->firstHits(rays, batch);
    long hits = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
      const auto one = s->firstHit(rays[i]);
      ASSERT_EQ(bool(one), bool(batch[i])) << "ray " << i;
      if (!one) continue;
      ++hits;
      ASSERT_EQ(one->hit().t, batch[i]->hit().t) << "ray " << i;
      ASSERT_EQ(one->hit().primitive, batch[i]->hit().primitive) << "ray " << i;
      ASSERT_EQ(one->normal(), batch[i]->normal()) << "ray " << i;
    }
    EXPECT_GT(hits, 3000);
    EXPECT_LT(hits, 5900);  // some rays miss
    std::vector<HitList> lists(rays.size());
    s->hitLists(rays, lists);
    for (std::size_t i = 0; i < rays.size(); ++i) {
      const HitList one = s->hitList(rays[i]);
      ASSERT_EQ(one.size(), lists[i].size()) << "ray " << i;
      for (std::size_t k = 0; k < one.size(); ++k) {
        ASSERT_EQ(one[k].t, lists[i][k].t) << "ray " << i;
        ASSERT_EQ(one[k].primitive, lists[i][k].primitive) << "ray " << i;
      }
    }
  }
  auto s = PolySmurf::fromMesh(icosphere(1), "icosphere");
  std::vector<Ray> two(2, Ray{Vec3(0, 0, -3), Vec3(0, 0, 1)});
  std::vector<std::optional<SmurfPoint>> one(1);
  EXPECT_THROW(s->firstHits(two, one), InvalidArgument);
  std::vector<HitList> three(3);
  EXPECT_THROW(s->hitLists(two, three), InvalidArgument);
}

// Rays Embree's single precision cannot take as they are (issue #19): far origins (beyond
// about 1.8e18 Embree's validity check aborted the process), direction scales from 1e-300 to
// 1e300, and rays that start at -infinity or far behind. Each meets the faces the plain ray
// meets, at the t that scale implies. From about 1e15 mesh sizes away, o + t d in double
// cannot place the ray's entry near the mesh at all: a clear InvalidArgument.
TEST(PolySmurf, FarOriginsDirectionScalesAndOpenStarts) {
  auto s = PolySmurf::fromMesh(icosphere(3), "icosphere");
  const Vec3 d(1.0, 0.02, 0.01);
  const Ray plain{Vec3(-3, 0.1, 0.05), d};
  const HitList ref = s->hitList(plain);
  ASSERT_EQ(ref.size(), 2u);
  auto sameFaces = [&](const HitList& l, const std::string& what) {
    ASSERT_EQ(l.size(), ref.size()) << what;
    for (std::size_t k = 0; k < l.size(); ++k) EXPECT_EQ(l[k].primitive, ref[k].primitive) << what;
  };
  for (double far : {1e3, 1e6, 1e9, 1e12}) {
    const Ray r{plain.origin - far * d, d};
    sameFaces(s->hitList(r), "origin " + std::to_string(far) + " away");
    ASSERT_TRUE(s->firstHit(r)) << far;
    EXPECT_EQ(s->firstHit(r)->hit().primitive, ref[0].primitive) << far;
  }
  for (double far : {1e18, 2e18, 1e30, 1e100, 1e300}) {  // a clear error, never an abort
    const Ray r{plain.origin - far * d, d};
    std::vector<std::optional<SmurfPoint>> batch(4);
    EXPECT_THROW(s->hitList(r), InvalidArgument) << far;
    EXPECT_THROW(s->firstHit(r), InvalidArgument) << far;
    EXPECT_THROW(s->firstHits(std::vector<Ray>(4, r), batch), InvalidArgument) << far;
  }
  for (double scale : {1e-300, 1e-30, 1e-8, 1e8, 1e30, 1e300}) {
    const Ray r{plain.origin, scale * d};
    const HitList l = s->hitList(r);
    sameFaces(l, "direction scaled by " + std::to_string(scale));
    for (std::size_t k = 0; k < l.size(); ++k) EXPECT_NEAR(l[k].t * scale, ref[k].t, 1e-12 * ref[k].t) << scale;
  }
  // Open and far-behind starts: a ray from beyond the mesh that points away meets it behind.
  for (double tMin : {-std::numeric_limits<double>::infinity(), -1e18, -10.0}) {
    const Ray back{plain.origin + 10.0 * d, d, tMin};
    const HitList l = s->hitList(back);
    sameFaces(l, "tMin " + std::to_string(tMin));
    for (std::size_t k = 0; k < l.size(); ++k) EXPECT_NEAR(l[k].t, ref[k].t - 10.0, 1e-12) << tMin;
    ASSERT_TRUE(s->firstHit(back)) << tMin;
    EXPECT_NEAR(s->firstHit(back)->hit().t, ref[0].t - 10.0, 1e-12) << tMin;
  }
  // A ray that misses the box has no hits (and is not traversed).
  EXPECT_TRUE(s->hitList(Ray{Vec3(-3, 5, 0), d}).empty());
  EXPECT_FALSE(s->firstHit(Ray{Vec3(-3, 5, 0), d}));
}

TEST(PolySmurf, PositionsAndNormalsInDoublePrecision) {
  const TriangleMesh m = icosphere(4);
  auto s = PolySmurf::fromMesh(m, "icosphere");
  EXPECT_EQ(s->report().boundaryLoops, 0u);
  std::mt19937 rng(2);
  std::normal_distribution<double> N;
  double worstNormal = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vec3 d = glm::normalize(gaussian3(N, rng));
    const auto p = s->firstHit(Ray{3.0 * d, -d});
    ASSERT_TRUE(p);
    // On the triangle's plane to double precision.
    const auto& f = m.triangles[p->hit().primitive];
    const Vec3 n = s->faceNormal(p->hit().primitive);
    EXPECT_LT(std::fabs(glm::dot(p->position() - m.positions[f[0]], n)), 1e-14);
    EXPECT_GT(glm::dot(n, d), 0.0);  // outward
    worstNormal = std::max(worstNormal, glm::length(p->normal() - glm::normalize(p->position())));
  }
  // Phong normals of an icosphere level 4 (edge ~0.08) are within O(h^2) of the sphere's.
  EXPECT_LT(worstNormal, 5e-3);
}

// A torus grid (R, r) with nu x nv vertices (u around z, v around the tube), counter-
// clockwise from outside.
TriangleMesh torusMesh(double R, double r, int nu, int nv) { return reference::torus(nu, nv, R, r).mesh; }

TEST(MeshCurvature, RusinkiewiczOnSphereAndTorus) {
  // Icosphere level 4 (edge ~0.08): k1 = k2 = 1 to a few parts in a thousand.
  PolyOptions rusinkiewicz;
  rusinkiewicz.curvature = CurvatureMethod::Rusinkiewicz;
  auto sphere = PolySmurf::fromMesh(icosphere(4), "icosphere", rusinkiewicz);
  double worst = 0, sphereSe = 0;
  for (const Curvature& k : sphere->vertexCurvatures()) {
    worst = std::max({worst, std::fabs(k.k1 - 1), std::fabs(k.k2 - 1)});
    sphereSe += (k.k1 - 1) * (k.k1 - 1) + (k.k2 - 1) * (k.k2 - 1);
  }
  const double sphereRms = std::sqrt(sphereSe / (2.0 * sphere->vertexCurvatures().size()));
  std::printf("icosphere level 4: k RMS error %.2e, worst %.4f\n", sphereRms, worst);
  // Measured: RMS and worst printed above (the worst at the 12 valence-5 vertices); bounds
  // about 1.4x the measured values.
  EXPECT_LT(worst, 0.04);
  EXPECT_LT(sphereRms, 0.013);
  // Torus R = 2, r = 1 on a 128 x 64 grid: k1 = 1 / r on the meridians, k2 = cos v / (R + r cos v).
  const int nu = 128, nv = 64;
  auto torus = PolySmurf::fromMesh(torusMesh(2.0, 1.0, nu, nv), "torus", rusinkiewicz);
  const auto& ks = torus->vertexCurvatures();
  double se = 0, maxDir = 0;
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      const double v = 2 * 3.14159265358979323846 * j / nv, u = 2 * 3.14159265358979323846 * i / nu;
      const Curvature& k = ks[std::size_t(i * nv + j)];
      const double e1 = k.k1 - 1.0, e2 = k.k2 - std::cos(v) / (2.0 + std::cos(v));
      se += e1 * e1 + e2 * e2;
      const Vec3 meridian(-std::sin(v) * std::cos(u), -std::sin(v) * std::sin(u), std::cos(v));
      maxDir = std::max(maxDir, std::acos(std::min(1.0, std::fabs(glm::dot(k.dir1, meridian)))));
    }
  }
  const double rms = std::sqrt(se / (2.0 * nu * nv));
  std::printf("torus 128x64: k RMS error %.2e, worst dir1 angle %.3f deg\n", rms, maxDir * 180 / 3.14159265358979323846);
  EXPECT_LT(rms, 1.6e-3);  // measured 1.1e-3
  EXPECT_LT(maxDir * 180 / 3.14159265358979323846, 0.1);  // measured 0.044 deg
  EXPECT_FALSE(std::any_of(torus->boundaryVertices().begin(), torus->boundaryVertices().end(), [](bool b) { return b; }));
  // Inside a face: the blend of the vertex tensors, still close to the exact values.
  const auto p = torus->firstHit(Ray{Vec3(5.0, 0.3, 0.2), Vec3(-1, 0, 0)});  // outer equator
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->curvature().k1, 1.0, 5e-3);
  EXPECT_NEAR(p->curvature().k2, 1.0 / 3.0, 5e-3);
}

// A roof: two planes z = -slope |x| meeting at the ridge x = 0, over [-1, 1] x [-1, 1],
// triangulated irregularly (jittered grid), so the step walks across many edges.
TriangleMesh roof(int n, double slope) {
  TriangleMesh m = reference::saddle(n, 1.0, 0.3).mesh;
  for (Vec3& p : m.positions) {
    // Keep the ridge exactly on grid column x = 0 so that no face straddles it.
    if (std::fabs(p.x) < 0.5 / (n - 1)) p.x = 0.0;
    p.z = -slope * std::fabs(p.x);
  }
  return m;
}

TEST(PolySmurf, StepWalksTheMeshAndMeasuresLength) {
  const double slope = 0.5;
  auto s = PolySmurf::fromMesh(roof(21, slope), "roof");
  EXPECT_FALSE(s->report().orientationFlipped);  // an open sheet is left as wound
  // Start on the left slope, walk across the ridge towards +x: the plane through the start
  // spanned by the (exact, flat-part) normal and +x cuts the roof in a bent line.
  const auto p = s->firstHit(Ray{Vec3(-0.6, 0.1, 2.0), Vec3(0, 0, -1)});
  ASSERT_TRUE(p);
  const Vec3 n = glm::normalize(Vec3(-slope, 0, 1));  // z = slope x on the left
  ASSERT_NEAR(glm::dot(p->normal(), n), 1.0, 1e-12);  // a flat part: Phong normal exact
  const double toRidge = 0.6 * std::sqrt(1 + slope * slope);
  for (double d : {0.3, toRidge, 1.0, 1.2}) {
    const auto q = s->step(*p, Vec3(1, 0, 0), d);
    ASSERT_TRUE(q) << d;
    // Arc length along the roof: up the left slope to the ridge, then down the right one.
    const double along = d <= toRidge ? d : d - toRidge;
    const double x = d <= toRidge ? -0.6 + along / std::sqrt(1 + slope * slope) : along / std::sqrt(1 + slope * slope);
    EXPECT_NEAR(q->position().x, x, 1e-12) << d;
    EXPECT_NEAR(q->position().y, 0.1, 1e-12) << d;
    EXPECT_NEAR(q->position().z, -slope * std::fabs(x), 1e-12) << d;
    // On the face the point names.
    const auto& f = s->mesh().triangles[q->hit().primitive];
    EXPECT_NEAR(glm::dot(q->position() - s->mesh().positions[f[0]], s->faceNormal(q->hit().primitive)), 0.0, 1e-13);
  }
  // Past the edge of the sheet (1.6 along x from -0.6 is beyond x = 1): the curve ends.
  EXPECT_FALSE(s->step(*p, Vec3(1, 0, 0), 2.0));
  EXPECT_FALSE(s->step(*p, Vec3(-1, 0, 0), 0.5));  // 0.45 to the left edge
  EXPECT_TRUE(s->step(*p, Vec3(-1, 0, 0), 0.4));
  // Zero distance: the point itself.
  EXPECT_NEAR(glm::length(s->step(*p, Vec3(0, 1, 0), 0.0)->position() - p->position()), 0.0, 1e-15);
}

TEST(PolySmurf, StepOnAClosedMeshStaysOnItAndWrapsAround) {
  const ReferenceMesh ref = reference::torus(64, 32, 2, 1, 0.3);
  auto s = PolySmurf::fromMesh(ref.mesh, ref.name);
  std::mt19937 rng(3);
  std::normal_distribution<double> N;
  for (int i = 0; i < 300; ++i) {
    const Vec3 target(2 * std::cos(i * 0.1), 2 * std::sin(i * 0.1), 0.0);
    const Vec3 o = target + 4.0 * glm::normalize(gaussian3(N, rng));
    const auto p = s->firstHit(Ray{o, glm::normalize(target - o)});
    if (!p) continue;
    const Vec3 dir = glm::normalize(gaussian3(N, rng));
    const double d = 0.05 + 3.0 * std::fabs(N(rng));
    const auto q = s->step(*p, dir, d);
    ASSERT_TRUE(q);  // no boundary: every walk arrives
    const auto& f = s->mesh().triangles[q->hit().primitive];
    EXPECT_NEAR(glm::dot(q->position() - s->mesh().positions[f[0]], s->faceNormal(q->hit().primitive)), 0.0, 1e-12);
    // In the cutting plane, and no farther than the curve length (chord <= arc).
    const Vec3 t = glm::normalize(dir - glm::dot(dir, p->normal()) * p->normal());
    const Vec3 m = glm::normalize(glm::cross(p->normal(), t));
    EXPECT_NEAR(glm::dot(q->position() - p->position(), m), 0.0, 1e-12);
    EXPECT_LE(glm::length(q->position() - p->position()), d + 1e-12);
  }
  // A meridian is a closed curve of length ~2 pi r: walking 1e6 of it ends on the mesh
  // (the distance is taken modulo the loop) instead of running around for ever.
  const auto p = s->firstHit(Ray{Vec3(5, 0.01, 0.02), Vec3(-1, 0, 0)});
  ASSERT_TRUE(p);
  const auto far = s->step(*p, Vec3(0, 0, 1), 1e6);  // without the modulo: 5e6 crossings, refused
  ASSERT_TRUE(far);
  const double rho = std::hypot(far->position().x, far->position().y);
  EXPECT_NEAR(std::hypot(rho - 2.0, far->position().z), 1.0, 5e-3);  // on the torus, to the mesh's chord error
}

TEST(PolySmurf, InwardWoundMeshesAreTurnedOutward) {
  TriangleMesh m = icosphere(2);
  for (auto& t : m.triangles) std::swap(t[1], t[2]);  // clockwise from outside
  auto flipped = PolySmurf::fromMesh(m, "inward");
  EXPECT_TRUE(flipped->report().orientationFlipped);
  EXPECT_GT(flipped->vertexCurvatures()[0].k1, 0.9);
  PolyOptions asWound;
  asWound.orientOutward = false;
  auto kept = PolySmurf::fromMesh(m, "inward", asWound);
  EXPECT_FALSE(kept->report().orientationFlipped);
  EXPECT_LT(kept->vertexCurvatures()[0].k1, -0.9);  // the winding decides: seen from inside
}

TEST(PolySmurf, BackfaceCulling) {
  PolyOptions o;
  o.backfaceCulling = true;
  auto s = PolySmurf::fromMesh(icosphere(2), "culled", o);
  const HitList h = s->hitList(Ray{Vec3(3, 0.1, 0.05), Vec3(-1, 0, 0)});
  ASSERT_EQ(h.size(), 1u);  // the far side faces away
  EXPECT_LT(h[0].t, 3.0);
  EXPECT_FALSE(s->firstHit(Ray{Vec3(0.0), Vec3(1, 0, 0)}));  // from inside every face faces away
}

// A sphere of radius 1 cut flat at height -0.6 along `axis`: a base of radius 0.8, whose
// disc covers half of the 2 x 2 footprint and holds the centroid.
TriangleMesh sphereOnABase(int axis, double cut = -0.6) {
  TriangleMesh m = icosphere(4);
  for (Vec3& p : m.positions) p[axis] = std::max(p[axis], cut);
  return m;
}

TEST(MeshGeometry, StandingUpIsTheAxisAModelStandsOn) {
  EXPECT_EQ(standingUp(sphereOnABase(2)), Vec3(0, 0, 1));
  EXPECT_EQ(standingUp(sphereOnABase(1)), Vec3(0, 1, 0));
  EXPECT_FALSE(standingUp(icosphere(4)));  // no base: it stands along neither
  EXPECT_FALSE(standingUp(sphereOnABase(0)));  // it stands on x: neither y nor z
  EXPECT_FALSE(standingUp(sphereOnABase(2, -0.999)));  // a base too small to stand on
  // Cut flat on top (upside down) it still has no feet along +z.
  TriangleMesh top = icosphere(4);
  for (Vec3& p : top.positions) p.z = std::min(p.z, 0.6);
  EXPECT_FALSE(standingUp(top));
  // A base broad enough, but the mass leans out over its edge: it would topple.
  TriangleMesh leaning = sphereOnABase(2);
  for (Vec3& p : leaning.positions) {
    if (p.z > -0.55) p.x += 3.0 * (p.z + 0.55);  // the centroid moves 1.6 along x, the base's radius is 0.8
  }
  EXPECT_FALSE(standingUp(leaning));
  EXPECT_FALSE(standingUp(TriangleMesh{}));
}

// Vertex normals are computed vertex by vertex on every core; each must be the sum over its
// faces in face order, bit for bit what one loop over the faces adds up (the textbook
// definition below), on one thread or two, with or without a topology made beforehand.
TEST(MeshGeometry, VertexNormalsAreTheFaceOrderSumOnAnyThreadCount) {
  TriangleMesh m = reference::icosphere(5, 1.0, 0.3).mesh;  // 10242 vertices: several chunks
  m.positions.push_back(Vec3(5, 5, 5));                     // an isolated vertex: zero
  m.triangles.push_back({0, 0, 1});                         // a face using a vertex twice
  m.triangles.push_back({2, 3, 3});
  auto byFaces = [&](NormalWeighting w) {
    std::vector<Vec3> n(m.positions.size(), Vec3(0.0));
    for (const auto& t : m.triangles) {
      const Vec3 c = glm::cross(m.positions[t[1]] - m.positions[t[0]], m.positions[t[2]] - m.positions[t[0]]);
      const double len = glm::length(c);
      if (!(len > 0.0)) continue;
      for (int k = 0; k < 3; ++k) {
        if (w == NormalWeighting::Area) {
          n[t[k]] += 0.5 * c;
          continue;
        }
        const Vec3 e1 = glm::normalize(m.positions[t[(k + 1) % 3]] - m.positions[t[k]]);
        const Vec3 e2 = glm::normalize(m.positions[t[(k + 2) % 3]] - m.positions[t[k]]);
        n[t[k]] += std::acos(std::clamp(glm::dot(e1, e2), -1.0, 1.0)) * (c / len);
      }
    }
    for (Vec3& x : n) {
      if (glm::length(x) > 0.0) x /= glm::length(x);
    }
    return n;
  };
  auto sameBits = [](const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
  };
  const MeshTopology topology(m);
  for (NormalWeighting w : {NormalWeighting::Angle, NormalWeighting::Area}) {
    const std::vector<Vec3> want = byFaces(w);
    for (int threads : {1, 2}) {
      setMaxThreads(threads);
      EXPECT_TRUE(sameBits(vertexNormals(m, w), want)) << threads << " threads";
      EXPECT_TRUE(sameBits(vertexNormals(m, topology, w), want)) << threads << " threads, with the topology";
    }
    setMaxThreads(0);
    EXPECT_EQ(want.back(), Vec3(0.0));
    // And the sums are normals: near the sphere's radial direction, to first order in the edge
    // length (about 0.04) on this irregular mesh (measured: 0.010 weighted by angle, 0.022 by area).
    double worst = 0.0;
    for (std::size_t v = 0; v + 1 < m.positions.size(); ++v) {
      worst = std::max(worst, glm::length(want[v] - glm::normalize(m.positions[v])));
    }
    EXPECT_LT(worst, w == NormalWeighting::Angle ? 0.014 : 0.03);
  }
  const MeshTopology other(icosphere(2));
  EXPECT_THROW(vertexNormals(m, other), InvalidArgument);
}

TEST(RealMeshes, LoadWithTheRightCounts) {
  SMURF_REQUIRE_DATA("meshes");
  const auto dir = testing::dataDir() / "meshes";
  struct Expect {
    const char* file;
    std::size_t faces;
  };
  for (const Expect e : {Expect{"bunny.ply", 69451}, Expect{"lucy.ply", 99970}, Expect{"horse.ply", 96966},
                         Expect{"elephant.off", 5558}, Expect{"ellipsoid.off", 320}}) {
    auto s = PolySmurf::load(dir / e.file);
    EXPECT_EQ(s->report().faces, e.faces) << e.file;
    EXPECT_GT(s->mesh().triangles.size(), e.faces * 99 / 100) << e.file << ": " << s->report().summary();
    // Every estimator gives finite curvature at every vertex that has faces.
    for (CurvatureMethod m : {CurvatureMethod::Jet, CurvatureMethod::RosslKobbelt, CurvatureMethod::Rusinkiewicz}) {
      const MeshCurvature c = estimateCurvature(s->mesh(), s->topology(), s->vertexNormals(), m);
      std::size_t bad = 0;
      for (std::size_t v = 0; v < c.curvature.size(); ++v) {
        const Curvature& k = c.curvature[v];
        if (c.defined[v] && !(std::isfinite(k.k1) && std::isfinite(k.k2) && isFinite(k.dir1) && isFinite(k.dir2))) ++bad;
      }
      EXPECT_EQ(bad, 0u) << e.file << " " << curvatureMethodName(m);
    }
    // A ray at the centre of the bounds from outside hits it.
    const Bounds b = s->bounds();
    const auto p = s->firstHit(Ray{b.center() + Vec3(0, 0, 2 * b.diagonal()), Vec3(0, 0, -1)});
    if (p) {
      EXPECT_NEAR(glm::length(p->normal()), 1.0, 1e-12) << e.file;
    }
  }
  // The statue and the horse stand on z, the bunny on y (so `smurf lineart` shows their side).
  EXPECT_EQ(standingUp(PolySmurf::load(dir / "lucy.ply")->mesh()), Vec3(0, 0, 1));
  EXPECT_EQ(standingUp(PolySmurf::load(dir / "horse.ply")->mesh()), Vec3(0, 0, 1));
  EXPECT_FALSE(standingUp(PolySmurf::load(dir / "ellipsoid.off")->mesh()));
  auto bunny = PolySmurf::load(dir / "bunny.ply");
  EXPECT_EQ(standingUp(bunny->mesh()), Vec3(0, 1, 0));
  EXPECT_GE(bunny->report().boundaryLoops, 1u);  // holes at the bottom
  // The file is wound clockwise; PolySmurf turns it outward, so the mean curvature of the
  // (mostly convex) bunny is positive on average and a ray from outside meets a front face.
  EXPECT_TRUE(bunny->report().orientationFlipped);
  double mean = 0;
  std::size_t undefined = 0;
  for (const Curvature& k : bunny->vertexCurvatures()) {
    if (k.defined) mean += k.mean();
    else ++undefined;  // isolated vertices: NaN, never a flat zero
  }
  EXPECT_GT(mean, 0.0);
  EXPECT_EQ(undefined, bunny->report().isolatedVertices);
  const auto q = bunny->firstHit(Ray{bunny->bounds().center() + Vec3(0, 0, 1), Vec3(0, 0, -1)});
  ASSERT_TRUE(q);
  EXPECT_LT(glm::dot(q->normal(), Vec3(0, 0, -1)), 0.0);
}

}  // namespace
}  // namespace smurf

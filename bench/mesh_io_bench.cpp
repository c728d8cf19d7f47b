// Mesh loading: smurf's own readers against OpenMesh 9's (what a user would otherwise call:
// OpenMesh::IO::read_mesh into a TriMesh), one thread, in the same run. Per file: seconds,
// the faces each kept, and how far OpenMesh's points are from smurf's. Then what the
// difference costs: a torus written with 17 significant digits (OBJ and double-precision
// PLY), read both ways, and the jet estimator's curvature error on each.
//
//   mesh_io_bench [data-dir]   (default ../shared/data)

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <smurf/mesh/openmesh_adapter.h>
#include <smurf/mesh/reference_meshes.h>
#include <smurf/smurf.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "curvature_errors.h"

namespace {

using namespace smurf;
using OMesh = OpenMesh::TriMesh_ArrayKernelT<>;

OMesh readWithOpenMesh(const std::filesystem::path& file) {
  OMesh m;
  if (!OpenMesh::IO::read_mesh(m, file.string())) throw FileError("'" + file.string() + "': OpenMesh could not read it");
  return m;
}

double maxPointDifference(const TriangleMesh& ours, const OMesh& om) {
  if (ours.positions.size() != om.n_vertices()) return -1.0;
  double d = 0.0;
  for (std::size_t v = 0; v < ours.positions.size(); ++v) {
    const auto& p = om.point(OMesh::VertexHandle(int(v)));
    d = std::max(d, glm::length(ours.positions[v] - Vec3(p[0], p[1], p[2])));
  }
  return d;
}

void compareFile(const std::filesystem::path& file) {
  MeshReport report;
  TriangleMesh ours;
  const double ts = bench::bestSeconds([&] { ours = readMesh(file, report); }, 3);
  OMesh om;
  const double to = bench::bestSeconds([&] { om = readWithOpenMesh(file); }, 3);
  Bounds box{ours.positions.at(0), ours.positions.at(0)};
  for (const Vec3& p : ours.positions) box = box.merged(Bounds{p, p});
  const double diag = box.diagonal();
  std::printf("%-14s %9zu %9zu %9zu %9.3f %9.3f %7.2f %12.2e\n", file.filename().c_str(), report.faces,
              ours.triangles.size(), om.n_faces(), ts, to, to / ts, maxPointDifference(ours, om) / diag);
}

void writeObj(const TriangleMesh& m, const std::filesystem::path& path) {
  std::ofstream out(path);
  out.precision(17);
  for (const Vec3& p : m.positions) out << "v " << p.x << ' ' << p.y << ' ' << p.z << '\n';
  for (const auto& t : m.triangles) out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
}

void writeDoublePly(const TriangleMesh& m, const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::binary);
  out << "ply\nformat binary_little_endian 1.0\nelement vertex " << m.positions.size()
      << "\nproperty double x\nproperty double y\nproperty double z\nelement face " << m.triangles.size()
      << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const Vec3& p : m.positions) out.write(reinterpret_cast<const char*>(&p.x), 3 * sizeof(double));
  for (const auto& t : m.triangles) {
    const unsigned char three = 3;
    out.write(reinterpret_cast<const char*>(&three), 1);
    const std::int32_t idx[3] = {std::int32_t(t[0]), std::int32_t(t[1]), std::int32_t(t[2])};
    out.write(reinterpret_cast<const char*>(idx), sizeof idx);
  }
}

// The jet estimator's RMS curvature error (of max |k|) on a mesh read from `file`.
double jetError(const ReferenceMesh& ref, const TriangleMesh& read) {
  PolyOptions o;
  o.orientOutward = false;
  const auto s = PolySmurf::fromMesh(read, ref.name, o);
  return bench::compare(ref, s->vertexCurvatures(), 1.0).rms;
}

}  // namespace

int main(int argc, char** argv) try {
  const std::filesystem::path data = argc > 1 ? argv[1] : "../shared/data";
  omlog().disable();  // OpenMesh's chatter
  const ReferenceMesh ref = reference::torus(256, 128, 2.0, 1.0, 0.3);
  const auto dir = std::filesystem::temp_directory_path() / "smurf_mesh_io_bench";
  std::filesystem::create_directories(dir);
  writeObj(ref.mesh, dir / "torus.obj");
  writeDoublePly(ref.mesh, dir / "torus.ply");

  std::printf("Loading, one thread, best of 3 (OpenMesh: read_mesh into TriMesh_ArrayKernelT<>)\n");
  std::printf("%-14s %9s %9s %9s %9s %9s %7s %12s\n", "file", "faces", "smurf", "OpenMesh", "smurf s",
              "OpenMesh s", "ratio", "max |dp|/diag");
  for (const char* f : {"bunny.ply", "horse.ply", "lucy.ply", "elephant.off", "ellipsoid.off"}) {
    const auto path = data / "meshes" / f;
    if (std::filesystem::exists(path)) compareFile(path);
    else std::printf("(%s not found)\n", path.c_str());
  }
  compareFile(dir / "torus.obj");
  compareFile(dir / "torus.ply");
  std::printf("(faces: in the file / triangles smurf keeps / faces OpenMesh keeps; ratio = OpenMesh s / smurf s;\n"
              " torus.obj/.ply: the %s below, 17 digits / binary doubles)\n", ref.name.c_str());

  std::printf("\n%s written with 17 digits, read back; jet RMS curvature error of max |k|\n", ref.name.c_str());
  std::printf("%-22s %14s %14s %14s\n", "file", "in memory", "smurf reader", "OpenMesh");
  const double exact = jetError(ref, ref.mesh);
  for (const char* f : {"torus.obj", "torus.ply"}) {
    MeshReport report;
    const TriangleMesh ours = readMesh(dir / f, report);
    MeshReport omReport;
    const TriangleMesh viaOm = fromOpenMesh(readWithOpenMesh(dir / f), f, omReport);
    std::printf("%-22s %14.3e %14.3e %14.3e\n", f, exact, jetError(ref, ours), jetError(ref, viaOm));
  }
  std::filesystem::remove_all(dir);
  return 0;
} catch (const smurf::Error& e) {
  std::fprintf(stderr, "mesh_io_bench: %s\n", e.what());
  return 1;
}

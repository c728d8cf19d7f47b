// Vertex normals and orientation (see mesh_geometry.h).

#include "smurf/mesh/mesh_geometry.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <span>
#include <string>

#include "../core/parallel_chunks.h"
#include "smurf/core/bounds.h"
#include "smurf/core/error.h"
#include "vertex_faces.h"

namespace smurf {

namespace {

// What face t, with c = (v1 - v0) x (v2 - v0) of length len > 0, adds to the normal of its
// corner k.
inline Vec3 cornerPart(const TriangleMesh& mesh, const std::array<std::uint32_t, 3>& t, int k, const Vec3& c,
                       double len, NormalWeighting weighting) {
  if (weighting == NormalWeighting::Area) return 0.5 * c;
  const auto& p = mesh.positions;
  const Vec3 e1 = glm::normalize(p[t[(k + 1) % 3]] - p[t[k]]);
  const Vec3 e2 = glm::normalize(p[t[(k + 2) % 3]] - p[t[k]]);
  return std::acos(std::clamp(glm::dot(e1, e2), -1.0, 1.0)) * (c / len);
}

// The face's c, and whether it has an area (a face that uses a vertex twice has none).
inline bool faceCross(const TriangleMesh& mesh, const std::array<std::uint32_t, 3>& t, Vec3& c, double& len) {
  const auto& p = mesh.positions;
  c = glm::cross(p[t[1]] - p[t[0]], p[t[2]] - p[t[0]]);
  len = glm::length(c);
  return len > 0.0;
}

Vec3 unit(const Vec3& sum) {
  const double l = glm::length(sum);
  return l > 0.0 ? sum / l : sum;
}

// The normals on more than one thread: vertex by vertex, each vertex's faces given in face
// order by facesOf(v), so that each sum adds the same parts in the same order as one loop
// over the faces does (normalsByFace), bit for bit.
template <class FacesOf>
std::vector<Vec3> normalsByVertex(const TriangleMesh& mesh, NormalWeighting weighting, const FacesOf& facesOf) {
  std::vector<Vec3> normals;
  detail::reserveFaulted(normals, mesh.positions.size());
  normals.resize(mesh.positions.size());
  detail::parallelChunks(normals.size(), 4096, 0, [&](std::size_t begin, std::size_t end) {
    for (std::size_t v = begin; v < end; ++v) {
      Vec3 sum(0.0), c;
      double len = 0.0;
      for (std::uint32_t f : facesOf(std::uint32_t(v))) {
        const auto& t = mesh.triangles[f];
        if (!faceCross(mesh, t, c, len)) continue;
        sum += cornerPart(mesh, t, t[0] == v ? 0 : t[1] == v ? 1 : 2, c, len, weighting);
      }
      normals[v] = unit(sum);
    }
  });
  return normals;
}

// On one thread, one loop over the faces (each face's cross product once, where the vertex
// loop takes it once per corner).
std::vector<Vec3> normalsByFace(const TriangleMesh& mesh, NormalWeighting weighting) {
  std::vector<Vec3> normals(mesh.positions.size(), Vec3(0.0));
  Vec3 c;
  double len = 0.0;
  for (const auto& t : mesh.triangles) {
    if (!faceCross(mesh, t, c, len)) continue;
    for (int k = 0; k < 3; ++k) normals[t[k]] += cornerPart(mesh, t, k, c, len, weighting);
  }
  for (Vec3& n : normals) n = unit(n);
  return normals;
}

bool oneThread() { return detail::workerCount(0) <= 1; }

}  // namespace

std::vector<Vec3> vertexNormals(const TriangleMesh& mesh, NormalWeighting weighting) {
  if (oneThread()) return normalsByFace(mesh, weighting);
  std::vector<std::uint32_t> start, list;
  detail::vertexFaceRows(mesh.triangles, mesh.positions.size(), start, list);
  return normalsByVertex(mesh, weighting, [&](std::uint32_t v) {
    return std::span<const std::uint32_t>(list.data() + start[v], start[v + 1] - start[v]);
  });
}

std::vector<Vec3> vertexNormals(const TriangleMesh& mesh, const MeshTopology& topology, NormalWeighting weighting) {
  if (topology.vertexCount() != mesh.positions.size() || topology.faceCount() != mesh.triangles.size()) {
    throw InvalidArgument("vertexNormals: a topology of " + std::to_string(topology.vertexCount()) + " vertices and " +
                          std::to_string(topology.faceCount()) + " faces for a mesh of " +
                          std::to_string(mesh.positions.size()) + " and " + std::to_string(mesh.triangles.size()));
  }
  if (oneThread()) return normalsByFace(mesh, weighting);
  return normalsByVertex(mesh, weighting, [&](std::uint32_t v) { return topology.faces(v); });
}

namespace {

Bounds positionBounds(const TriangleMesh& mesh) {
  Bounds bounds;
  for (const Vec3& p : mesh.positions) bounds = bounds.merged(Bounds{p, p});
  return bounds;
}

}  // namespace

bool isInwardWound(const TriangleMesh& mesh) {
  const Bounds bounds = positionBounds(mesh);
  if (bounds.empty()) return false;
  const Vec3 c = bounds.center();
  double v0 = 0.0;
  Vec3 flux(0.0);
  for (const auto& t : mesh.triangles) {
    const Vec3 a = mesh.positions[t[0]] - c, b = mesh.positions[t[1]] - c, d = mesh.positions[t[2]] - c;
    v0 += glm::dot(a, glm::cross(b, d));
    flux += glm::cross(a, b) + glm::cross(b, d) + glm::cross(d, a);
  }
  if (!(v0 < 0.0)) return false;
  const Vec3 half = 0.5 * (bounds.hi - bounds.lo);
  for (int k = 0; k < 8; ++k) {
    const Vec3 corner((k & 1 ? 1 : -1) * half.x, (k & 2 ? 1 : -1) * half.y, (k & 4 ? 1 : -1) * half.z);
    const double v = v0 - glm::dot(corner, flux);
    if (!(v < 0.0) || std::fabs(v - v0) > 0.5 * std::fabs(v0)) return false;
  }
  return true;
}

bool orientOutward(TriangleMesh& mesh) {
  if (!isInwardWound(mesh)) return false;
  for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
  return true;
}

namespace {

using Point2 = std::array<double, 2>;

double cross2(const Point2& o, const Point2& a, const Point2& b) {
  return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}

// The convex hull, counter-clockwise (Andrew's monotone chain); `points` is sorted in place.
std::vector<Point2> convexHull(std::vector<Point2>& points) {
  std::sort(points.begin(), points.end());
  points.erase(std::unique(points.begin(), points.end()), points.end());
  if (points.size() < 3) return points;
  std::vector<Point2> hull(2 * points.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {  // lower chain
    while (k >= 2 && cross2(hull[k - 2], hull[k - 1], points[i]) <= 0.0) --k;
    hull[k++] = points[i];
  }
  for (std::size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {  // upper chain
    while (k >= lower && cross2(hull[k - 2], hull[k - 1], points[i]) <= 0.0) --k;
    hull[k++] = points[i];
  }
  hull.resize(k - 1);
  return hull;
}

// Whether the model, with its faces' area-weighted centroid at `centroid`, stands along axis
// `up` (1: y, 2: z), as standingUp says.
bool standsAlong(const TriangleMesh& mesh, const Bounds& bounds, const Vec3& centroid, int up) {
  const int a = up == 1 ? 2 : 0, b = up == 1 ? 0 : 1;  // the ground plane's axes
  const double height = bounds.hi[up] - bounds.lo[up];
  const double footprint = (bounds.hi[a] - bounds.lo[a]) * (bounds.hi[b] - bounds.lo[b]);
  if (!(height > 0.0) || !(footprint > 0.0)) return false;
  const double feet = bounds.lo[up] + 0.01 * height;
  std::vector<Point2> low;
  for (const auto& t : mesh.triangles) {
    for (std::uint32_t v : t) {
      const Vec3& p = mesh.positions[v];
      if (p[up] <= feet) low.push_back({p[a], p[b]});
    }
  }
  const std::vector<Point2> hull = convexHull(low);
  if (hull.size() < 3) return false;
  const Point2 centre{centroid[a], centroid[b]};
  double hullArea = 0.0;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Point2& next = hull[(i + 1) % hull.size()];
    if (cross2(hull[i], next, centre) < 0.0) return false;  // the centroid is outside: it topples
    hullArea += 0.5 * (hull[i][0] * next[1] - next[0] * hull[i][1]);
  }
  return hullArea >= 0.1 * footprint;
}

}  // namespace

std::optional<Vec3> standingUp(const TriangleMesh& mesh) {
  const Bounds bounds = positionBounds(mesh);
  if (bounds.empty()) return std::nullopt;
  Vec3 weighted(0.0);
  double area = 0.0;
  for (const auto& t : mesh.triangles) {
    const Vec3 &p = mesh.positions[t[0]], &q = mesh.positions[t[1]], &r = mesh.positions[t[2]];
    const double w = glm::length(glm::cross(q - p, r - p));
    weighted += w * (p + q + r);
    area += 3.0 * w;
  }
  if (!(area > 0.0)) return std::nullopt;
  const Vec3 centroid = weighted / area;
  const bool y = standsAlong(mesh, bounds, centroid, 1), z = standsAlong(mesh, bounds, centroid, 2);
  if (y == z) return std::nullopt;
  return y ? Vec3(0.0, 1.0, 0.0) : Vec3(0.0, 0.0, 1.0);
}

}  // namespace smurf

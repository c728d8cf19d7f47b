// Vertex normals and orientation (see mesh_geometry.h).

#include "smurf/mesh/mesh_geometry.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "smurf/core/bounds.h"

namespace smurf {

std::vector<Vec3> vertexNormals(const TriangleMesh& mesh, NormalWeighting weighting) {
  std::vector<Vec3> normals(mesh.positions.size(), Vec3(0.0));
  for (const auto& t : mesh.triangles) {
    const Vec3 c = glm::cross(mesh.positions[t[1]] - mesh.positions[t[0]],
                              mesh.positions[t[2]] - mesh.positions[t[0]]);
    const double len = glm::length(c);
    if (!(len > 0.0)) continue;
    const Vec3 n = c / len;
    for (int k = 0; k < 3; ++k) {
      if (weighting == NormalWeighting::Area) {
        normals[t[k]] += 0.5 * c;
      } else {
        const Vec3 e1 = glm::normalize(mesh.positions[t[(k + 1) % 3]] - mesh.positions[t[k]]);
        const Vec3 e2 = glm::normalize(mesh.positions[t[(k + 2) % 3]] - mesh.positions[t[k]]);
        normals[t[k]] += std::acos(std::clamp(glm::dot(e1, e2), -1.0, 1.0)) * n;
      }
    }
  }
  for (Vec3& n : normals) {
    const double l = glm::length(n);
    if (l > 0.0) n /= l;
  }
  return normals;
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

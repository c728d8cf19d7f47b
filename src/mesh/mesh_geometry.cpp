// Vertex normals and orientation (see mesh_geometry.h).

#include "smurf/mesh/mesh_geometry.h"

#include <algorithm>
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

bool isInwardWound(const TriangleMesh& mesh) {
  Bounds bounds;
  for (const Vec3& p : mesh.positions) bounds = bounds.merged(Bounds{p, p});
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

}  // namespace smurf

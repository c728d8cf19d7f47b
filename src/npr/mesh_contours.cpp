// Contours of a mesh as zero sets of per-vertex scalars (see mesh_contours.h).

#include "mesh_contours.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "../mesh/chord_gap.h"
#include "polyline.h"

namespace smurf::detail {

std::vector<std::vector<EdgePoint>> meshZeroSet(const TriangleMesh& m, const std::vector<double>& g,
                                                const std::function<bool(std::uint32_t)>& use) {
  // One point per crossed edge, keyed by its two vertices (smaller first).
  std::unordered_map<std::uint64_t, std::uint32_t> edgePoint;
  std::vector<EdgePoint> points;
  auto pointOn = [&](std::uint32_t a, std::uint32_t b) {
    if (a > b) std::swap(a, b);
    const std::uint64_t key = std::uint64_t(a) << 32 | b;
    const auto [it, fresh] = edgePoint.try_emplace(key, std::uint32_t(points.size()));
    if (fresh) {
      const double f = g[a] / (g[a] - g[b]);  // ends of opposite signs: the denominator is not 0
      points.push_back({m.positions[a] + f * (m.positions[b] - m.positions[a]), a, b, f});
    }
    return it->second;
  };
  std::vector<std::pair<std::uint32_t, std::uint32_t>> segments;
  for (std::uint32_t f = 0; f < m.triangles.size(); ++f) {
    const auto& t = m.triangles[f];
    if (std::isnan(g[t[0]]) || std::isnan(g[t[1]]) || std::isnan(g[t[2]])) continue;  // undefined there
    const bool s0 = g[t[0]] < 0.0, s1 = g[t[1]] < 0.0, s2 = g[t[2]] < 0.0;
    if ((s0 == s1 && s1 == s2) || !use(f)) continue;
    std::uint32_t ends[2];
    int n = 0;
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t a = t[e], b = t[(e + 1) % 3];
      if ((g[a] < 0.0) != (g[b] < 0.0)) ends[n++] = pointOn(a, b);
    }
    segments.emplace_back(ends[0], ends[1]);
  }
  std::vector<std::vector<EdgePoint>> out;
  for (const auto& chain : chainEdges(segments)) {
    std::vector<EdgePoint> line;
    line.reserve(chain.size());
    for (std::uint32_t p : chain) line.push_back(points[p]);
    out.push_back(std::move(line));
  }
  return out;
}

std::vector<ContourLine> smoothSilhouettes(const PolySmurf& mesh, const Camera& camera) {
  const auto& P = mesh.mesh().positions;
  const auto& N = mesh.vertexNormals();
  std::vector<double> g(P.size());
  for (std::size_t v = 0; v < P.size(); ++v) g[v] = glm::dot(N[v], camera.eye() - P[v]);
  std::vector<ContourLine> out;
  for (const auto& zero : meshZeroSet(mesh.mesh(), g, [](std::uint32_t) { return true; })) {
    ContourLine line;
    for (const EdgePoint& e : zero) {
      const Vec3 n = (1.0 - e.f) * N[e.a] + e.f * N[e.b];
      const double ln = glm::length(n);
      const double reach = 4.0 * chordGap(P[e.a], P[e.b], N[e.a], N[e.b]);
      line.points.push_back(e.position);
      line.probes.push_back(ln > 0.0 ? reach / ln * n : Vec3(0.0));
    }
    out.push_back(std::move(line));
  }
  return out;
}

std::vector<double> radialCurvature(const PolySmurf& mesh, const MeshCurvature& field, const Camera& camera) {
  const auto& P = mesh.mesh().positions;
  const auto& N = mesh.vertexNormals();
  std::vector<double> kr(P.size());
  for (std::size_t v = 0; v < P.size(); ++v) {
    const Curvature& c = field.curvature[v];
    if (!field.defined[v]) {
      kr[v] = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    const Vec3 view = camera.eye() - P[v];
    const Vec3 w = view - glm::dot(view, N[v]) * N[v];
    const double ww = glm::dot(w, w);
    if (!(ww > 1e-24 * glm::dot(view, view))) {
      kr[v] = 0.5 * (c.k1 + c.k2);
      continue;
    }
    const double a = glm::dot(w, c.dir1), b = glm::dot(w, c.dir2);
    kr[v] = (c.k1 * a * a + c.k2 * b * b) / ww;
  }
  return kr;
}

std::vector<ContourLine> suggestiveContours(const PolySmurf& mesh, const MeshCurvature& field, const Camera& camera,
                                            double minDerivative) {
  const TriangleMesh& m = mesh.mesh();
  const auto& N = mesh.vertexNormals();
  const std::vector<double> kr = radialCurvature(mesh, field, camera);
  const double D = mesh.bounds().diagonal();
  const double threshold = minDerivative / (D * D);
  auto use = [&](std::uint32_t f) {
    const auto& t = m.triangles[f];
    const Vec3 &a = m.positions[t[0]], &b = m.positions[t[1]], &c = m.positions[t[2]];
    const Vec3 centre = (a + b + c) / 3.0;
    for (std::uint32_t v : t) {
      if (!(glm::dot(N[v], camera.eye() - m.positions[v]) > 0.0)) return false;  // front-facing only
    }
    // The gradient of the linear interpolant on the face: sum of kr_i (n x e_i) / (2 area),
    // e_i the edge opposite vertex i, counter-clockwise.
    const Vec3 n2 = glm::cross(b - a, c - a);  // 2 area times the unit normal
    const double nn = glm::dot(n2, n2);
    if (!(nn > 0.0)) return false;
    const Vec3 grad = (kr[t[0]] * glm::cross(n2, c - b) + kr[t[1]] * glm::cross(n2, a - c) +
                       kr[t[2]] * glm::cross(n2, b - a)) / nn;
    const Vec3 unit = n2 / std::sqrt(nn), view = camera.eye() - centre;
    const Vec3 w = view - glm::dot(view, unit) * unit;
    const double lw = glm::length(w);
    return lw > 0.0 && glm::dot(grad, w) / lw > threshold;
  };
  std::vector<ContourLine> out;
  for (const auto& zero : meshZeroSet(m, kr, use)) {
    ContourLine line;
    for (const EdgePoint& e : zero) line.points.push_back(e.position);
    out.push_back(std::move(line));
  }
  return out;
}

}  // namespace smurf::detail

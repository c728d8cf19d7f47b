// Lines of curvature on meshes and seed points (see curvature_lines.h).

#include "smurf/npr/curvature_lines.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "../core/random.h"
#include "smurf/core/error.h"

namespace smurf {

namespace {

// The heading's turning about the surface normal, summed with its sign along a line: true
// once its magnitude passes the limit (degrees).
struct Turning {
  double total = 0.0;
  bool passes(const Vec3& before, const Vec3& after, const Vec3& normal, double limitDegrees) {
    if (!std::isfinite(limitDegrees)) return false;
    const Vec3 b = before - glm::dot(before, normal) * normal;
    if (!(glm::length(b) > 0.0)) return false;
    total += std::atan2(glm::dot(glm::cross(b, after), normal), glm::dot(b, after));
    return std::fabs(total) * (180.0 / 3.14159265358979323846) > limitDegrees;
  }
};

// Barycentric coordinates of p with respect to triangle (a, b, c), in the triangle's plane.
std::array<double, 3> barycentric(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& p) {
  const Vec3 n = glm::cross(b - a, c - a);
  const double nn = glm::dot(n, n);
  const double u = glm::dot(glm::cross(p - a, c - a), n) / nn, v = glm::dot(glm::cross(b - a, p - a), n) / nn;
  return {1.0 - u - v, u, v};
}

// Is interior vertex v a singular point of the direction field (an umbilic or a point of
// half-integer index, where lines of curvature end)? Going once round its ordered ring, each
// neighbour's direction oriented like the previous one, the last comes back flipped against
// the first.
bool singularVertex(const MeshCurvature& k, const MeshTopology& topo, std::uint32_t v, LineFamily family) {
  if (topo.boundary(v) || !topo.ringOrdered(v)) return false;
  const auto ring = topo.ring(v);
  if (ring.size() < 3) return false;
  auto direction = [&](std::uint32_t w) { return family == LineFamily::Max ? k.curvature[w].dir1 : k.curvature[w].dir2; };
  for (std::uint32_t w : ring) {
    if (!k.defined[w]) return false;
  }
  Vec3 d = direction(ring[0]);
  for (std::size_t i = 1; i <= ring.size(); ++i) {
    Vec3 e = direction(ring[i % ring.size()]);
    if (glm::dot(e, d) < 0.0) e = -e;
    d = e;
  }
  return glm::dot(d, direction(ring[0])) < 0.0;
}

}  // namespace

namespace {

// How far inside face g (its smallest barycentric coordinate) a probe lands that goes from x
// (on g's boundary) that far along `dir` projected into g's plane; -infinity where the
// projection vanishes. Positive where the direction leads into g.
double probeInside(const PolySmurf& mesh, std::uint32_t g, const Vec3& x, const Vec3& dir, double probe) {
  const auto& m = mesh.mesh();
  const auto& t = m.triangles[g];
  const Vec3 n = mesh.faceNormal(g);
  const Vec3 d = dir - glm::dot(dir, n) * n;
  if (!(glm::length(d) > 0.0)) return -std::numeric_limits<double>::infinity();
  const auto b = barycentric(m.positions[t[0]], m.positions[t[1]], m.positions[t[2]], x + probe * glm::normalize(d));
  return std::min({b[0], b[1], b[2]});
}

}  // namespace

CurvatureLine traceCurvatureLine(const PolySmurf& mesh, std::uint32_t face, const Vec3& start, const Vec3& heading,
                                 const CurvatureLineOptions& o) {
  const auto& m = mesh.mesh();
  if (face >= m.triangles.size()) throw InvalidArgument("traceCurvatureLine: face " + std::to_string(face) + " out of range");
  if (!(o.maxLength > 0.0) || !(o.stepScale > 0.0) || !isFinite(start) || !isFinite(heading) || !(o.maxTurning > 0.0) ||
      !(o.minAnisotropy >= 0.0 && o.minAnisotropy < 1.0)) {
    throw InvalidArgument("traceCurvatureLine: maxLength, stepScale and maxTurning must be positive, start and heading "
                          "finite, minAnisotropy in [0, 1)");
  }
  const MeshCurvature& k = o.field ? *o.field : mesh.curvature();
  if (k.tensor.size() != m.positions.size()) {
    throw InvalidArgument("traceCurvatureLine: the field has " + std::to_string(k.tensor.size()) +
                          " vertices, the mesh " + std::to_string(m.positions.size()));
  }
  const MeshTopology& topo = mesh.topology();
  CurvatureLine line;
  std::uint32_t f = face;
  {
    const auto& t = m.triangles[f];
    const auto b = barycentric(m.positions[t[0]], m.positions[t[1]], m.positions[t[2]], start);
    const auto bc = std::array<double, 3>{std::max(b[0], 0.0), std::max(b[1], 0.0), std::max(b[2], 0.0)};
    const double sum = bc[0] + bc[1] + bc[2];
    line.points.push_back((bc[0] * m.positions[t[0]] + bc[1] * m.positions[t[1]] + bc[2] * m.positions[t[2]]) / sum);
    line.faces.push_back(f);
  }
  Vec3 x = line.points.back(), current = heading;
  std::size_t stalls = 0;
  int handovers = 0;  // moves to the next face without a step, since the last step
  Turning turning;
  for (std::size_t step = 0;; ++step) {
    // Done within rounding of the length: the remainder of a sum of steps can be an ulp
    // short of maxLength, and a step that long would repeat the last point.
    if (line.length >= o.maxLength * (1.0 - 1e-12)) {
      line.stop = LineStop::Length;
      break;
    }
    if (step >= o.maxSteps) {
      line.stop = LineStop::Steps;
      break;
    }
    const auto& t = m.triangles[f];
    const Vec3 p[3] = {m.positions[t[0]], m.positions[t[1]], m.positions[t[2]]};
    // The vertices' directions, oriented along the current direction of travel (boundary
    // and undefined vertices left out).
    Vec3 d[3];
    bool use[3];
    int used = 0;
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t v = t[i];
      use[i] = k.defined[v] && !k.boundary[v];
      if (!use[i]) continue;
      d[i] = o.family == LineFamily::Max ? k.curvature[v].dir1 : k.curvature[v].dir2;
      if (glm::dot(d[i], current) < 0.0) d[i] = -d[i];
      ++used;
    }
    if (used == 0) {
      line.stop = LineStop::Undefined;
      break;
    }
    auto b = barycentric(p[0], p[1], p[2], x);
    if (o.minAnisotropy > 0.0) {
      double spread = 0.0, size = 0.0;
      for (int i = 0; i < 3; ++i) {
        if (!use[i]) continue;
        const Curvature& c = k.curvature[t[i]];
        const double w = std::max(b[i], 0.0);
        spread += w * std::fabs(c.k1 - c.k2);
        size += w * (std::fabs(c.k1) + std::fabs(c.k2));
      }
      if (spread < o.minAnisotropy * size) {
        line.stop = LineStop::Isotropic;
        break;
      }
    }
    Vec3 dir(0.0);
    for (int i = 0; i < 3; ++i) {
      if (use[i]) dir += std::max(b[i], 0.0) * d[i];
    }
    if (glm::length(dir) == 0.0) {
      for (int i = 0; i < 3; ++i) {
        if (use[i]) dir += d[i];
      }
    }
    const Vec3 nf = glm::normalize(glm::cross(p[1] - p[0], p[2] - p[0]));
    dir -= glm::dot(dir, nf) * nf;  // projected into the triangle's plane
    const double len = glm::length(dir);
    if (!(len > 1e-12)) {
      line.stop = LineStop::Undefined;
      break;
    }
    dir /= len;
    // The paper's step (Eq. 15): the triangle's circumference over 2 (1 + the sum of the
    // angles between its oriented directions)^2 — short where the field turns.
    double spread = 0.0;
    for (int i = 0; i < 3; ++i) {
      for (int j = i + 1; j < 3; ++j) {
        if (use[i] && use[j]) spread += std::acos(std::clamp(glm::dot(d[i], d[j]), -1.0, 1.0));
      }
    }
    const double circumference = glm::length(p[1] - p[0]) + glm::length(p[2] - p[1]) + glm::length(p[0] - p[2]);
    const double h = std::min(o.maxLength - line.length,
                              o.stepScale * circumference / (2.0 * (1.0 + spread) * (1.0 + spread)));
    const Vec3 y = x + h * dir;
    const auto by = barycentric(p[0], p[1], p[2], y);
    if (line.points.size() > 1 && turning.passes(current, dir, nf, o.maxTurning)) {
      line.stop = LineStop::Turned;
      break;
    }
    current = dir;
    // Inside (up to rounding: a line running along an edge has a coordinate of +-1e-17 there).
    constexpr double kInside = -1e-10;
    if (o.blocked && o.blocked(y)) {
      line.stop = LineStop::Blocked;
      break;
    }
    if (by[0] >= kInside && by[1] >= kInside && by[2] >= kInside) {
      line.points.push_back(y);
      line.faces.push_back(f);
      line.length += h;
      x = y;
      stalls = 0;
      handovers = 0;
      continue;
    }
    // Leaving the triangle: the crossing nearest the start among the edges whose opposite
    // coordinate turns negative (two at once near a vertex: the nearer decides).
    double tau = 2.0;
    int exitVertex = -1;
    for (int i = 0; i < 3; ++i) {
      if (by[i] >= kInside) continue;
      const double bi = std::max(b[i], 0.0);
      const double ti = bi / (bi - by[i]);
      if (ti < tau) {
        tau = ti;
        exitVertex = i;
      }
    }
    const Vec3 q = x + tau * (y - x);
    const double advanced = tau * h;
    if (advanced <= 1e-9 * circumference) {
      // The field leads out through the edge the point is on. Where it leads into the face
      // across that edge (a line that starts on an edge, as a ray's hit on an edge does), the
      // line goes on in that face, from the same point; twice in a row without a step is the
      // two faces handing it back and forth.
      const std::uint32_t across = topo.across(f, (exitVertex + 1) % 3);
      if (across != MeshTopology::kNone && handovers < 2 &&
          probeInside(mesh, across, q, dir, 1e-6 * circumference) > 0.0) {
        f = across;
        x = q;
        ++handovers;
        continue;
      }
      // A line running along an edge, the two faces handing it back and forth: slide along
      // that edge instead, which lies in both faces, up to its end vertex.
      const Vec3 A = p[(exitVertex + 1) % 3], B = p[(exitVertex + 2) % 3];
      Vec3 e = glm::normalize(B - A);
      if (glm::dot(e, dir) < 0.0) e = -e;
      const Vec3 end = glm::dot(B - A, e) > 0.0 ? B : A;
      const double room = glm::length(end - q);
      if (room > 1e-9 * circumference) {
        const double slide = std::min(h, room);
        x = slide < room ? q + slide * e : end;
        line.points.push_back(x);
        line.faces.push_back(f);
        line.length += slide;
        stalls = 0;
        handovers = 0;
        continue;
      }
      // At the vertex: go on in the face around it that the direction points into.
      const std::uint32_t vertex = t[glm::dot(B - A, e) > 0.0 ? (exitVertex + 2) % 3 : (exitVertex + 1) % 3];
      std::uint32_t next = MeshTopology::kNone;
      double best = -1.0;
      for (std::uint32_t g : topo.faces(vertex)) {
        if (g == f) continue;
        const double inside = probeInside(mesh, g, end, dir, 1e-6 * circumference);
        if (inside > best) {
          best = inside;
          next = g;
        }
      }
      // No neighbour lies ahead (the field turns back at this vertex): the line goes on into
      // the one nearest ahead and the field decides there; handed round the vertex more than
      // 8 times, it ends — at a singular point of the field, where lines of curvature end, or
      // (elsewhere) as stalled.
      if (next == MeshTopology::kNone || ++stalls > 8) {
        line.stop = singularVertex(k, topo, vertex, o.family) ? LineStop::Singular : LineStop::Stalled;
        break;
      }
      if (stalls > 2 && singularVertex(k, topo, vertex, o.family)) {
        line.stop = LineStop::Singular;
        break;
      }
      if (stalls > 2 && k.defined[vertex] && !k.boundary[vertex]) {
        // Handed round the vertex without getting out: the vertex's direction falls between
        // its faces' planes (a strongly curved fan). Leave along the edge nearest to it, half
        // way (at most a step), which lies in both faces of that edge.
        Vec3 dv = o.family == LineFamily::Max ? k.curvature[vertex].dir1 : k.curvature[vertex].dir2;
        if (glm::dot(dv, dir) < 0.0) dv = -dv;
        const Vec3 V = m.positions[vertex];
        std::uint32_t toward = MeshTopology::kNone;
        // The vertex's direction, or where it points out of the fan altogether (a fold: the
        // fit's tangent plane is not the faces'), the direction of travel.
        for (const Vec3& aim : {dv, dir}) {
          double along = 0.0;
          for (std::uint32_t w : topo.ring(vertex)) {
            const double c = glm::dot(glm::normalize(m.positions[w] - V), aim);
            if (c > along) along = c, toward = w;
          }
          if (toward != MeshTopology::kNone) break;
        }
        if (toward != MeshTopology::kNone) {
          for (std::uint32_t g : topo.faces(vertex)) {
            const auto& tg = m.triangles[g];
            if (tg[0] != toward && tg[1] != toward && tg[2] != toward) continue;
            const Vec3 edge = m.positions[toward] - V;
            const double go = std::min(h, 0.5 * glm::length(edge));
            x = V + go * glm::normalize(edge);
            f = g;
            line.points.push_back(x);
            line.faces.push_back(f);
            line.length += go;
            stalls = 0;
            break;
          }
          if (stalls == 0) continue;
        } else {
          // Neither the vertex's direction nor the travel has a component along any edge of
          // the fan: the field points out of the surface here (a spike or fold of the mesh).
          line.stop = LineStop::Undefined;
          break;
        }
      }
      x = end;
      f = next;
      continue;
    }
    stalls = 0;
    handovers = 0;
    // The edge opposite exitVertex runs from corner exitVertex + 1 to exitVertex + 2.
    const std::uint32_t g = topo.across(f, (exitVertex + 1) % 3);
    line.points.push_back(q);
    line.faces.push_back(f);
    line.length += advanced;
    if (g == MeshTopology::kNone) {
      line.stop = LineStop::Boundary;
      break;
    }
    f = g;
    x = q;
  }
  return line;
}

SurfaceCurvatureLine traceCurvatureLine(const Smurf& surface, const SmurfPoint& start, const Vec3& heading,
                                        double step, const CurvatureLineOptions& o) {
  if (!(step > 0.0) || !(o.maxLength > 0.0) || !isFinite(heading) || !(o.maxTurning > 0.0) ||
      !(o.minAnisotropy >= 0.0 && o.minAnisotropy < 1.0)) {
    throw InvalidArgument("traceCurvatureLine: step, maxLength and maxTurning must be positive, heading finite, "
                          "minAnisotropy in [0, 1)");
  }
  SurfaceCurvatureLine line;
  line.points.push_back(start.position());
  std::optional<SmurfPoint> p = start;
  Vec3 current = heading;
  Turning turning;
  for (std::size_t n = 0;; ++n) {
    if (line.length >= o.maxLength) {
      line.stop = LineStop::Length;
      break;
    }
    if (n >= o.maxSteps) {
      line.stop = LineStop::Steps;
      break;
    }
    const Curvature k = o.curvature ? o.curvature(*p) : p->curvature();
    if (!k.defined) {  // a singular point: no tangent plane to follow
      line.stop = LineStop::Undefined;
      break;
    }
    // Wider than Curvature::umbilic: near an umbilic the directions turn too fast to follow;
    // minAnisotropy widens it further.
    const double isotropic = std::max(1e-6, o.minAnisotropy);
    auto umbilic = [&](const Curvature& c) { return std::fabs(c.k1 - c.k2) <= isotropic * (std::fabs(c.k1) + std::fabs(c.k2)); };
    Vec3 d = o.family == LineFamily::Max ? k.dir1 : k.dir2;
    if (umbilic(k)) {
      const Vec3 n = p->normal();
      const Vec3 t = current - glm::dot(current, n) * n;
      if (!o.throughUmbilics || !(glm::length(t) > 0.0)) {
        line.stop = std::fabs(k.k1 - k.k2) <= 1e-6 * (std::fabs(k.k1) + std::fabs(k.k2)) ? LineStop::Undefined : LineStop::Isotropic;
        break;
      }
      d = glm::normalize(t);  // straight on
    }
    if (glm::dot(d, current) < 0.0) d = -d;
    const double h = std::min(step, o.maxLength - line.length);
    if (o.blocked && o.blocked(p->position() + h * d)) {
      line.stop = LineStop::Blocked;
      break;
    }
    // Midpoint rule: the direction half a step on, brought back into this tangent plane,
    // steers the full step (second order; plain Euler steps drift off a line of curvature
    // that is not a normal section, e.g. a torus's parallels, by O(step)).
    if (const auto mid = surface.step(*p, d, 0.5 * h, o.stepTolerance)) {
      const Curvature km = o.curvature ? o.curvature(*mid) : mid->curvature();
      if (km.defined && !umbilic(km)) {
        Vec3 dm = o.family == LineFamily::Max ? km.dir1 : km.dir2;
        if (glm::dot(dm, d) < 0.0) dm = -dm;
        const Vec3 n = p->normal();
        const Vec3 t = dm - glm::dot(dm, n) * n;
        if (glm::length(t) > 0.0) d = glm::normalize(t);
      }
    }
    if (n > 0 && turning.passes(current, d, p->normal(), o.maxTurning)) {
      line.stop = LineStop::Turned;
      break;
    }
    auto q = surface.step(*p, d, h, o.stepTolerance);
    if (!q) {
      line.stop = LineStop::Boundary;
      break;
    }
    current = d;
    line.length += h;
    line.points.push_back(q->position());
    p.emplace(std::move(*q));
  }
  return line;
}

std::vector<SurfaceSample> seedPoints(const PolySmurf& mesh, std::size_t count, std::size_t maxPerFace,
                                      std::uint64_t seed) {
  return seedPoints(mesh, count, maxPerFace, seed, std::vector<double>(mesh.mesh().triangles.size(), 1.0));
}

std::vector<SurfaceSample> seedPoints(const PolySmurf& mesh, std::size_t count, std::size_t maxPerFace,
                                      std::uint64_t seed, const std::vector<double>& faceWeights) {
  const auto& m = mesh.mesh();
  if (maxPerFace == 0) throw InvalidArgument("seedPoints: maxPerFace must be at least 1");
  if (faceWeights.size() != m.triangles.size()) {
    throw InvalidArgument("seedPoints: " + std::to_string(faceWeights.size()) + " face weights for " +
                          std::to_string(m.triangles.size()) + " triangles");
  }
  std::vector<double> area(m.triangles.size());
  for (std::size_t f = 0; f < m.triangles.size(); ++f) {
    if (!(faceWeights[f] >= 0.0) || !std::isfinite(faceWeights[f])) {
      throw InvalidArgument("seedPoints: the weight of face " + std::to_string(f) + " must be finite and >= 0");
    }
    const auto& t = m.triangles[f];
    area[f] = faceWeights[f] * 0.5 *
              glm::length(glm::cross(m.positions[t[1]] - m.positions[t[0]], m.positions[t[2]] - m.positions[t[0]]));
  }
  const double total = std::accumulate(area.begin(), area.end(), 0.0);
  std::vector<SurfaceSample> out;
  if (!(total > 0.0) || count == 0) return out;
  detail::SplitMix64 rng(seed);  // the same numbers everywhere
  auto uniform = [&rng] { return rng.uniform(); };
  // Expected count per face = count * area / total, rounded stochastically, capped.
  for (std::size_t f = 0; f < m.triangles.size(); ++f) {
    const double expected = double(count) * area[f] / total;
    std::size_t n = std::size_t(expected);
    if (uniform() < expected - double(n)) ++n;
    n = std::min(n, maxPerFace);
    const auto& t = m.triangles[f];
    for (std::size_t i = 0; i < n; ++i) {
      double r1 = uniform(), r2 = uniform();
      if (r1 + r2 > 1.0) {
        r1 = 1.0 - r1;
        r2 = 1.0 - r2;
      }
      out.push_back({std::uint32_t(f), m.positions[t[0]] + r1 * (m.positions[t[1]] - m.positions[t[0]]) +
                                           r2 * (m.positions[t[2]] - m.positions[t[0]])});
    }
  }
  return out;
}

}  // namespace smurf

// Mesh curvature estimators (see mesh_curvature.h).

#include "smurf/mesh/mesh_curvature.h"


#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <numbers>
#include <optional>
#include <span>

#include "../core/large_arrays.h"
#include "../core/parallel_chunks.h"
#include "../math/least_squares.h"
#include "height_fit.h"
#include "smurf/core/error.h"

namespace smurf {

std::string_view curvatureMethodName(CurvatureMethod method) {
  switch (method) {
    case CurvatureMethod::RosslKobbelt: return "rk";
    case CurvatureMethod::Rusinkiewicz: return "rusinkiewicz";
    case CurvatureMethod::Jet: return "jet";
  }
  return "?";
}

CurvatureMethod parseCurvatureMethod(std::string_view name) {
  if (name == "rk" || name == "rossl-kobbelt") return CurvatureMethod::RosslKobbelt;
  if (name == "rusinkiewicz") return CurvatureMethod::Rusinkiewicz;
  if (name == "jet") return CurvatureMethod::Jet;
  throw InvalidArgument("unknown curvature method '" + std::string(name) +
                        "' (known: rk, rusinkiewicz, jet)");
}

namespace {

using detail::fitColumns;
using detail::heightFit;
using detail::JetLanes;
using detail::jetGramLane;
using detail::jetSolveLanes;
using detail::kJetColumns;
using detail::kLanes;
using detail::Neighbours;

constexpr double kPi = std::numbers::pi;

// Rusinkiewicz 2004: rotates the frame (u, v) (normal u x v) rigidly so that its normal
// becomes `n` (the smallest rotation), as his rotate_coord_sys.
void rotateFrame(Vec3& u, Vec3& v, const Vec3& n) {
  const Vec3 old = glm::cross(u, v);
  const double d = glm::dot(old, n);
  if (d <= -1.0) {
    u = -u;
    v = -v;
    return;
  }
  const Vec3 perp = n - d * old;
  const Vec3 dperp = (old + n) / (1.0 + d);
  u -= dperp * glm::dot(u, perp);
  v -= dperp * glm::dot(v, perp);
}

// How frame (u, v), rotated onto the plane of (up, vp), lies in it: (u1, v1, u2, v2) =
// (up . u, up . v, vp . u, vp . v).
using FrameMap = std::array<double, 4>;
FrameMap frameMap(Vec3 u, Vec3 v, const Vec3& up, const Vec3& vp) {
  rotateFrame(u, v, glm::cross(up, vp));
  return {glm::dot(up, u), glm::dot(up, v), glm::dot(vp, u), glm::dot(vp, v)};
}

// A tensor (s00, s01, s11) in a frame re-expressed through its frameMap.
std::array<double, 3> mapTensor(const std::array<double, 3>& k, const FrameMap& m) {
  const double u1 = m[0], v1 = m[1], u2 = m[2], v2 = m[3];
  return {k[0] * u1 * u1 + k[1] * (2.0 * u1 * v1) + k[2] * v1 * v1,
          k[0] * u1 * u2 + k[1] * (u1 * v2 + u2 * v1) + k[2] * v1 * v2,
          k[0] * u2 * u2 + k[1] * (2.0 * u2 * v2) + k[2] * v2 * v2};
}

// A tensor (s00, s01, s11) in frame (u, v) re-expressed in the frame (up, vp).
std::array<double, 3> projectTensor(const Vec3& u, const Vec3& v, const std::array<double, 3>& k,
                                    const Vec3& up, const Vec3& vp) {
  return mapTensor(k, frameMap(u, v, up, vp));
}

// The smallest singular value ratio the fits accept (of the column-scaled matrix).
constexpr double kRcond = detail::kFitRcond;

// Per-thread scratch of the fitting estimators.
struct Workspace {
  detail::LeastSquares ls;
  std::vector<double> A, B, X, angles, columns;
  std::vector<std::uint32_t> ring, mark;
  std::vector<Vec3> q;  // the neighbourhood relative to the vertex
  std::uint32_t stamp = 0;
  std::size_t fallbacks = 0;
};

// The shape operator, in an orthonormal frame (u, n x u) with u along fu, of a patch with
// tangents fu, fv, unit normal n and classical second fundamental form (L, M, N) =
// (f_uu . n, f_uv . n, f_vv . n): a tangent t has parameter coordinates I^-1 (t.fu, t.fv),
// and smurf's tensor is minus II on those (a sphere under an outward normal gives +1/r).
struct FrameTensor {
  Vec3 frameU;
  std::array<double, 3> tensor;
};
FrameTensor shapeOperator(const Vec3& fu, const Vec3& fv, const Vec3& n, double L, double M, double N) {
  FrameTensor out;
  out.frameU = glm::normalize(fu - glm::dot(fu, n) * n);
  const Vec3 frameV = glm::cross(n, out.frameU);
  const double E = glm::dot(fu, fu), F = glm::dot(fu, fv), G = glm::dot(fv, fv), det = E * G - F * F;
  auto param = [&](const Vec3& t) {
    const double p = glm::dot(t, fu), r = glm::dot(t, fv);
    return std::array<double, 2>{(G * p - F * r) / det, (E * r - F * p) / det};
  };
  const auto a = param(out.frameU), b = param(frameV);
  auto form = [&](const std::array<double, 2>& s, const std::array<double, 2>& t) {
    return -(L * s[0] * t[0] + M * (s[0] * t[1] + s[1] * t[0]) + N * s[1] * t[1]);
  };
  out.tensor = {form(a, a), form(a, b), form(b, b)};
  return out;
}

// Fits heights z over the tangent plane (e1, e2, n) of the points q (relative to the
// vertex) with the monomials x^i y^j, 1 <= i + j <= degree, through the origin; returns
// the shape operator of the fitted graph at the origin in an orthonormal frame of its own
// tangent plane. Lengths are scaled by `h` for conditioning.
struct GraphFit {
  Vec3 normal, frameU;
  std::array<double, 3> tensor;
};

// The fitted graph from a height fit's coefficients X (x^2, xy, y^2, x, y, in units of h).
GraphFit graphOf(const double* X, double h, const Vec3& e1, const Vec3& e2, const Vec3& n) {
  const double hx = X[3], hy = X[4];
  const double hxx = 2.0 * X[0] / h, hxy = X[1] / h, hyy = 2.0 * X[2] / h;
  const double len = std::sqrt(1.0 + hx * hx + hy * hy);
  GraphFit g;
  g.normal = glm::normalize(n - hx * e1 - hy * e2);
  const FrameTensor t = shapeOperator(e1 + hx * n, e2 + hy * n, g.normal, hxx / len, hxy / len, hyy / len);
  g.frameU = t.frameU;
  g.tensor = t.tensor;
  return g;
}

// The degree is a template parameter so that the fit's loops have constant bounds.
template <int degree>
std::optional<GraphFit> fitGraphOf(Workspace& w, const Neighbours& q, int count, const Vec3& e1,
                                   const Vec3& e2, const Vec3& n) {
  if (count < fitColumns(degree)) return std::nullopt;
  double X[5], h;  // x^2, xy, y^2, x, y; the length unit
  if (!heightFit(degree, q, count, e1, e2, n, w.columns, X, h)) return std::nullopt;
  return graphOf(X, h, e1, e2, n);
}

std::optional<GraphFit> fitGraph(Workspace& w, const Neighbours& q, int count, const Vec3& e1,
                                 const Vec3& e2, const Vec3& n, int degree) {
  switch (degree) {
    case 2: return fitGraphOf<2>(w, q, count, e1, e2, n);
    case 3: return fitGraphOf<3>(w, q, count, e1, e2, n);
    case 4: return fitGraphOf<4>(w, q, count, e1, e2, n);
  }
  throw InvalidArgument("fitGraph: degree must be 2, 3 or 4");
}

// The vertices of `ring` relative to vertex v.
void relative(const TriangleMesh& mesh, std::uint32_t v, std::span<const std::uint32_t> ring,
              std::vector<Vec3>& q) {
  q.clear();
  for (std::uint32_t w : ring) {
    if (w != v) q.push_back(mesh.positions[w] - mesh.positions[v]);
  }
}

// The length unit of a fit: the root mean square of the neighbours' distances (one square
// root, where their mean length took one per neighbour, in a chain; the fits only need a
// typical length for their conditioning).
double typicalLength(const std::vector<Vec3>& q) {
  double s = 0.0;
  for (const Vec3& d : q) s += glm::dot(d, d);
  return q.empty() || !(s > 0.0) ? 1.0 : std::sqrt(s / double(q.size()));
}

void finish(MeshCurvature& out, std::uint32_t v, const Vec3& n, const Vec3& u,
            const std::array<double, 3>& s) {
  out.normal[v] = n;
  out.frameU[v] = u;
  out.tensor[v] = s;
  out.curvature[v] = curvatureFromShapeOperator(u, glm::cross(n, u), s[0], s[1], s[2]);
}

// The height-field fallback with degree 2 (also RK's fallback): false when even that fails.
bool quadricFallback(MeshCurvature& out, Workspace& w, std::uint32_t v, const std::vector<Vec3>& q,
                     const Vec3& n0) {
  const Vec3 e1 = anyPerpendicular(n0), e2 = glm::cross(n0, e1);
  if (auto g = fitGraph(w, Neighbours{q.data()}, int(q.size()), e1, e2, n0, 2)) {
    finish(out, v, g->normal, g->frameU, g->tensor);
    return true;
  }
  // Fewer than 5 usable neighbours: heights with u^2, uv, v^2 only, the plane fixed.
  const int rows = int(q.size());
  if (rows >= 1) {
    const double h = typicalLength(q);
    w.A.assign(std::size_t(rows) * 3, 0.0);
    w.B.resize(rows);
    for (int r = 0; r < rows; ++r) {
      const double x = glm::dot(q[r], e1) / h, y = glm::dot(q[r], e2) / h;
      w.A[r] = 0.5 * x * x;
      w.A[std::size_t(rows) + r] = x * y;
      w.A[2 * std::size_t(rows) + r] = 0.5 * y * y;
      w.B[r] = glm::dot(q[r], n0) / h;
    }
    if (w.ls.solve(w.A, rows, 3, w.B, 1, w.X, kRcond)) {
      finish(out, v, n0, e1, {-w.X[0] / h, -w.X[1] / h, -w.X[2] / h});
      return true;
    }
  }
  finish(out, v, n0, e1, {0.0, 0.0, 0.0});
  return false;
}

// Rossl-Kobbelt's fallback (after Welch & Witkin: another basis): the height field over the
// vertex normal's tangent plane, on the 1-ring, or the 2-ring when the 1-ring has fewer than
// 5 vertices (boundary corners).
void ringFallback(MeshCurvature& out, Workspace& w, const TriangleMesh& mesh, const MeshTopology& topo,
                  std::uint32_t v, const Vec3& n0, std::vector<Vec3>& q) {
  ++w.fallbacks;
  topo.kRing(v, topo.ring(v).size() < 5 ? 2 : 1, w.ring, w.mark, ++w.stamp);
  relative(mesh, v, w.ring, q);
  quadricFallback(out, w, v, q, n0);
}

void jetVertex(MeshCurvature& out, Workspace& w, const TriangleMesh& mesh, const MeshTopology& topo,
               std::uint32_t v, const Vec3& n0, std::vector<Vec3>& q) {
  const Vec3 e1 = anyPerpendicular(n0), e2 = glm::cross(n0, e1);
  // Degree 4 wants the 3-ring (36 neighbours on a regular mesh for 14 unknowns). A sparser
  // neighbourhood (a boundary, a corner, a small mesh) first grows by up to two rings, then
  // the degree drops. The fits read the ring's positions directly (kRing puts v first).
  for (int degree = 4; degree >= 2; --degree) {
    const int cols = fitColumns(degree);
    for (int rings = degree - 1; rings <= degree + 1; ++rings) {
      topo.kRing(v, rings, w.ring, w.mark, ++w.stamp);
      const int count = int(w.ring.size()) - 1;
      if (count < 2 * cols) continue;
      const Neighbours around{nullptr, mesh.positions.data(), w.ring.data() + 1, mesh.positions[v]};
      if (auto g = fitGraph(w, around, count, e1, e2, n0, degree)) {
        if (degree < 4) ++w.fallbacks;
        finish(out, v, g->normal, g->frameU, g->tensor);
        return;
      }
      break;  // ill-conditioned: more rings will not help, a lower degree may
    }
  }
  ringFallback(out, w, mesh, topo, v, n0, q);
}

// The jet over vertices [begin, end), four fits at a time where it can: a vertex whose
// 3-ring holds enough neighbours for degree 4 (jetVertex's first try) has its normal
// equations put into a lane, and every four are solved together; a vertex with too few
// neighbours, or whose lane fails (ill-conditioned), takes jetVertex, which then makes the
// same first try and goes on to its fallbacks. Results are jetVertex's, bit for bit.
void jetVertices(MeshCurvature& out, Workspace& w, const TriangleMesh& mesh, const MeshTopology& topo,
                 const std::vector<Vec3>& normals, std::size_t begin, std::size_t end) {
  struct Pending {
    std::uint32_t v;
    Vec3 e1, e2;
    double h;
  };
  std::array<Pending, kLanes> pending;
  JetLanes lanes;
  int used = 0;
  auto solve = [&] {
    if (used == 0) return;
    for (int l = used; l < kLanes; ++l) {  // empty lanes: the identity, solved trivially
      for (int i = 0; i < kJetColumns; ++i) {
        lanes.R[i][l] = 0.0;
        for (int j = i; j < kJetColumns; ++j) lanes.G[i * kJetColumns + j][l] = i == j ? 1.0 : 0.0;
      }
    }
    jetSolveLanes(lanes);
    for (int l = 0; l < used; ++l) {
      const Pending& p = pending[std::size_t(l)];
      const Vec3& n0 = normals[p.v];
      if (!lanes.ok[l]) {
        jetVertex(out, w, mesh, topo, p.v, n0, w.q);
        continue;
      }
      double X[5];
      for (int i = 0; i < 5; ++i) X[i] = lanes.R[kJetColumns - 5 + i][l];
      const GraphFit g = graphOf(X, p.h, p.e1, p.e2, n0);
      finish(out, p.v, g.normal, g.frameU, g.tensor);
    }
    used = 0;
  };
  for (std::size_t i = begin; i != end; ++i) {
    const auto v = std::uint32_t(i);
    if (!out.defined[v]) continue;
    const Vec3& n0 = normals[v];
    topo.kRing(v, 3, w.ring, w.mark, ++w.stamp);
    const int count = int(w.ring.size()) - 1;
    if (count < 2 * kJetColumns) {
      jetVertex(out, w, mesh, topo, v, n0, w.q);
      continue;
    }
    Pending& p = pending[std::size_t(used)];
    p.v = v;
    p.e1 = anyPerpendicular(n0);
    p.e2 = glm::cross(n0, p.e1);
    const Neighbours around{nullptr, mesh.positions.data(), w.ring.data() + 1, mesh.positions[v]};
    jetGramLane(around, count, p.e1, p.e2, n0, w.columns, lanes, used, p.h);
    if (++used == kLanes) solve();
  }
  solve();
}

void rosslKobbeltVertex(MeshCurvature& out, Workspace& w, const TriangleMesh& mesh,
                        const MeshTopology& topo, std::uint32_t v, const Vec3& n0,
                        std::vector<Vec3>& q) {
  const auto ring = topo.ring(v);
  relative(mesh, v, ring, q);
  const bool open = topo.boundary(v);
  const std::size_t n = q.size();
  if (!topo.ringOrdered(v) || n < 5) return ringFallback(out, w, mesh, topo, v, n0, q);
  // Discrete exponential map: the angles between consecutive edges scaled to sum to 2 pi
  // (pi for the half-disc at a boundary vertex), the edge lengths kept.
  const std::size_t gaps = open ? n - 1 : n;
  w.angles.resize(gaps);
  double total = 0.0;
  for (std::size_t j = 0; j < gaps; ++j) {
    const Vec3 &a = q[j], &b = q[(j + 1) % n];
    w.angles[j] = std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
    total += w.angles[j];
  }
  if (!(total > 0.0)) {
    return ringFallback(out, w, mesh, topo, v, n0, q);
  }
  const double scale = (open ? kPi : 2.0 * kPi) / total;
  const double h = typicalLength(q);
  // Normal equations of the 5-column fit, three right-hand sides (the neighbours' x, y, z).
  double G[25] = {}, R[15] = {};
  double phi = 0.0;
  for (std::size_t r = 0; r < n; ++r) {
    if (r > 0) phi += scale * w.angles[r - 1];
    const double len = glm::length(q[r]) / h;
    const double x = len * std::cos(phi), y = len * std::sin(phi);
    const double row[5] = {x, y, 0.5 * x * x, x * y, 0.5 * y * y};
    for (int i = 0; i < 5; ++i) {
      for (int j = i; j < 5; ++j) G[i * 5 + j] += row[i] * row[j];
      for (int a = 0; a < 3; ++a) R[i * 3 + a] += row[i] * q[r][a] / h;
    }
  }
  if (!detail::solveNormalEquations<5, 3>(G, R, kRcond)) return ringFallback(out, w, mesh, topo, v, n0, q);
  // Row c of the solution holds f_u, f_v, f_uu, f_uv, f_vv (one column per coordinate).
  auto coef = [&](int c) { return Vec3(R[c * 3], R[c * 3 + 1], R[c * 3 + 2]); };
  const Vec3 fu = coef(0), fv = coef(1);
  Vec3 nn = glm::cross(fu, fv);
  const double l = glm::length(nn);
  if (!(l > 0.0)) return ringFallback(out, w, mesh, topo, v, n0, q);
  nn /= l;
  if (glm::dot(nn, n0) < 0.0) nn = -nn;  // a ring ordered against the winding
  const double L = glm::dot(coef(2), nn) / h, M = glm::dot(coef(3), nn) / h, N = glm::dot(coef(4), nn) / h;
  // First fundamental form the identity (the paper): II in the (u, v) basis is the tensor
  // in the orthonormal frame (fu / |fu|, n x that); smurf's sign is minus the classical.
  // (The fitted first fundamental form instead, through shapeOperator(), was measured: no
  // better on irregular meshes, and it loses the exactness on spheres.)
  const Vec3 u = glm::normalize(fu - glm::dot(fu, nn) * nn);
  const double flip = glm::dot(glm::cross(nn, u), fv) < 0.0 ? -1.0 : 1.0;  // v along n x u
  finish(out, v, nn, u, {-L, -flip * M, -N});
}

// Rusinkiewicz 2004 (serial over faces: each face adds to three vertices).
void rusinkiewicz(MeshCurvature& out, const TriangleMesh& mesh, const std::vector<Vec3>& vn) {
  const std::size_t nv = mesh.positions.size();
  std::vector<double> weight(nv, 0.0);
  for (std::size_t i = 0; i < nv; ++i) {
    out.normal[i] = vn[i];
    out.frameU[i] = vn[i] == Vec3(0.0) ? Vec3(1, 0, 0) : anyPerpendicular(vn[i]);
  }
  for (const auto& t : mesh.triangles) {
    const Vec3 p[3] = {mesh.positions[t[0]], mesh.positions[t[1]], mesh.positions[t[2]]};
    const Vec3 n[3] = {vn[t[0]], vn[t[1]], vn[t[2]]};
    const Vec3 e[3] = {p[2] - p[1], p[0] - p[2], p[1] - p[0]};  // e[i] opposite vertex i
    const Vec3 c = glm::cross(e[2], -e[1]);
    const double twiceArea = glm::length(c);
    if (!(twiceArea > 0.0)) continue;
    const Vec3 nf = c / twiceArea;
    const Vec3 uf = glm::normalize(e[0]), vf = glm::cross(nf, uf);
    // Least squares for II = [[a, b], [b, c]]: II (e.u, e.v) = (dn.u, dn.v) on each edge.
    double m[3][3] = {}, r[3] = {};
    for (int i = 0; i < 3; ++i) {
      const Vec3 dn = n[(i + 2) % 3] - n[(i + 1) % 3];  // along e[i]: from vertex i+1 to i+2
      const double eu = glm::dot(e[i], uf), ev = glm::dot(e[i], vf);
      const double rows[2][3] = {{eu, ev, 0.0}, {0.0, eu, ev}};
      const double rhs[2] = {glm::dot(dn, uf), glm::dot(dn, vf)};
      for (int q = 0; q < 2; ++q) {
        for (int a = 0; a < 3; ++a) {
          for (int b = 0; b < 3; ++b) m[a][b] += rows[q][a] * rows[q][b];
          r[a] += rows[q][a] * rhs[q];
        }
      }
    }
    auto det3 = [](const double (&A)[3][3]) {
      return A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) -
             A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
             A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
    };
    const double D = det3(m);
    if (!(std::fabs(D) > 0.0)) continue;
    std::array<double, 3> k{};
    for (int col = 0; col < 3; ++col) {
      double A[3][3];
      for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b) A[a][b] = b == col ? r[a] : m[a][b];
      }
      k[col] = det3(A) / D;
    }
    // Mixed Voronoi areas of the corners (Meyer et al. 2003).
    const double area = 0.5 * twiceArea;
    const double l2[3] = {glm::dot(e[0], e[0]), glm::dot(e[1], e[1]), glm::dot(e[2], e[2])};
    double w[3];
    int obtuse = -1;
    for (int i = 0; i < 3; ++i) {
      if (l2[i] > l2[(i + 1) % 3] + l2[(i + 2) % 3]) obtuse = i;  // the angle at i is obtuse
    }
    for (int i = 0; i < 3; ++i) {
      const int j = (i + 1) % 3, l = (i + 2) % 3;
      if (obtuse >= 0) {
        w[i] = i == obtuse ? 0.5 * area : 0.25 * area;
      } else {
        const double cotJ = glm::dot(-e[l], e[i]) / (2.0 * area);  // the angle at vertex j
        const double cotL = glm::dot(-e[i], e[j]) / (2.0 * area);  // the angle at vertex l
        w[i] = (l2[l] * cotL + l2[j] * cotJ) / 8.0;
      }
    }
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t v = t[i];
      const auto kv = projectTensor(uf, vf, k, out.frameU[v], glm::cross(vn[v], out.frameU[v]));
      for (int col = 0; col < 3; ++col) out.tensor[v][col] += w[i] * kv[col];
      weight[v] += w[i];
    }
  }
  for (std::size_t v = 0; v < nv; ++v) {
    if (weight[v] > 0.0) {
      for (double& c : out.tensor[v]) c /= weight[v];
    }
    if (out.defined[v]) finish(out, std::uint32_t(v), out.normal[v], out.frameU[v], out.tensor[v]);
  }
}

}  // namespace

Curvature MeshCurvature::interpolate(const TriangleMesh& mesh, std::uint32_t face, double u,
                                     double v, const Vec3& n) const {
  const auto& t = mesh.triangles[face];
  const Vec3 up = anyPerpendicular(n), vp = glm::cross(n, up);
  const double b[3] = {1.0 - u - v, u, v};
  std::array<double, 3> k{0.0, 0.0, 0.0};
  for (int i = 0; i < 3; ++i) {
    const std::uint32_t w = t[i];
    const auto kw = projectTensor(frameU[w], glm::cross(normal[w], frameU[w]), tensor[w], up, vp);
    for (int c = 0; c < 3; ++c) k[c] += b[i] * kw[c];
  }
  return curvatureFromShapeOperator(up, vp, k[0], k[1], k[2]);
}

double meanEdgeLength(const TriangleMesh& mesh) {
  double sum = 0.0;
  std::size_t n = 0;
  for (const auto& t : mesh.triangles) {
    for (int i = 0; i < 3; ++i) sum += glm::length(mesh.positions[t[(i + 1) % 3]] - mesh.positions[t[i]]);
    n += 3;
  }
  return n ? sum / double(n) : 0.0;
}

namespace {

int smoothingPasses(const TriangleMesh& mesh, double scale) {
  if (!(scale >= 0.0) || !std::isfinite(scale)) {
    throw InvalidArgument("smoothCurvature: the scale must be finite and >= 0, got " + std::to_string(scale));
  }
  const double e = meanEdgeLength(mesh);
  if (!(e > 0.0)) return 0;
  // One pass of one-ring averaging spreads a tensor like a Gaussian of variance about
  // 0.43 e^2 (six neighbours one mean edge e away, the vertex itself weighted like each).
  const double passes = scale * scale / (0.43 * e * e);
  // At most 200 passes, and at most about 2e8 neighbour visits in all (a mesh of 10M
  // vertices gets 2 passes): the cost stays within a few seconds on any mesh.
  const double budget = 2e8 / (7.0 * double(std::max<std::size_t>(mesh.positions.size(), 1)));
  return int(std::min({200.0, std::floor(budget), std::round(passes)}));
}

// A copy of `field` (every member of MeshCurvature) whose arrays are faulted in on every thread
// (detail::reserveFaulted).
MeshCurvature copyOf(const MeshCurvature& field) {
  auto copy = [](const auto& from, auto& to) {
    detail::reserveFaulted(to, from.size());
    to.assign(from.begin(), from.end());
  };
  MeshCurvature out;
  out.method = field.method;
  copy(field.normal, out.normal);
  copy(field.frameU, out.frameU);
  copy(field.tensor, out.tensor);
  copy(field.curvature, out.curvature);
  out.boundary = field.boundary;
  out.defined = field.defined;
  out.fallbacks = field.fallbacks;
  return out;
}

}  // namespace

MeshCurvature smoothCurvature(const TriangleMesh& mesh, const MeshTopology& topology, const MeshCurvature& field,
                              double scale) {
  const std::size_t nv = mesh.positions.size();
  if (field.tensor.size() != nv || topology.vertexCount() != nv) {
    throw InvalidArgument("smoothCurvature: " + std::to_string(nv) + " vertices but a field of " +
                          std::to_string(field.tensor.size()) + " and a topology of " +
                          std::to_string(topology.vertexCount()));
  }
  const int passes = smoothingPasses(mesh, scale);
  MeshCurvature out = copyOf(field);
  if (passes == 0) return out;
  // The neighbours a vertex averages over, and how their frames map into its own: the same in
  // every pass (only the tensors change), so with several passes they are found once (where
  // that takes at most 512 MiB: 36 bytes a neighbour), else in each pass.
  auto accepted = [&](std::uint32_t v, std::uint32_t q) {
    // Neighbours whose normal faces away (a fold, the two sides of a thin sheet) are no part
    // of this side's field.
    return out.defined[q] && glm::dot(out.normal[q], out.normal[v]) > 0.0;
  };
  auto mapOf = [&](std::uint32_t v, std::uint32_t q) {
    return frameMap(out.frameU[q], glm::cross(out.normal[q], out.frameU[q]), out.frameU[v],
                    glm::cross(out.normal[v], out.frameU[v]));
  };
  std::vector<std::size_t> first;
  std::vector<std::uint32_t> who;
  std::vector<FrameMap> maps;
  std::size_t ringSum = 0;
  for (std::size_t v = 0; v < nv; ++v) ringSum += topology.ring(std::uint32_t(v)).size();
  if (passes >= 3 && ringSum * (sizeof(std::uint32_t) + sizeof(FrameMap)) <= (std::size_t(512) << 20)) {
    // Each vertex's count of accepted neighbours on every thread, then their running sums.
    first.assign(nv + 1, 0);
    detail::parallelChunks(nv, 4096, 0, [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i != end; ++i) {
        const auto v = std::uint32_t(i);
        if (!out.defined[v]) continue;
        std::size_t n = 0;
        for (std::uint32_t q : topology.ring(v)) n += accepted(v, q);
        first[i + 1] = n;
      }
    });
    for (std::size_t i = 0; i < nv; ++i) first[i + 1] += first[i];
    detail::reserveFaulted(who, first[nv]);
    detail::reserveFaulted(maps, first[nv]);
    who.resize(first[nv]);
    maps.resize(first[nv]);
    detail::parallelChunks(nv, 2048, 0, [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i != end; ++i) {
        const auto v = std::uint32_t(i);
        if (!out.defined[v]) continue;
        std::size_t k = first[i];
        for (std::uint32_t q : topology.ring(v)) {
          if (!accepted(v, q)) continue;
          who[k] = q;
          maps[k++] = mapOf(v, q);
        }
      }
    });
  }
  std::vector<std::array<double, 3>> next;
  detail::reserveFaulted(next, nv);
  next.resize(nv);
  for (int pass = 0; pass < passes; ++pass) {
    detail::parallelChunks(nv, 2048, 0, [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i != end; ++i) {
        const auto v = std::uint32_t(i);
        next[v] = out.tensor[v];
        if (!out.defined[v]) continue;
        std::array<double, 3> sum = out.tensor[v];
        int count = 1;
        auto add = [&](const std::array<double, 3>& t) {
          for (int c = 0; c < 3; ++c) sum[c] += t[c];
          ++count;
        };
        if (!first.empty()) {
          for (std::size_t k = first[i]; k != first[i + 1]; ++k) add(mapTensor(out.tensor[who[k]], maps[k]));
        } else {
          for (std::uint32_t q : topology.ring(v)) {
            if (accepted(v, q)) add(mapTensor(out.tensor[q], mapOf(v, q)));
          }
        }
        for (int c = 0; c < 3; ++c) next[v][c] = sum[c] / count;
      }
    });
    out.tensor.swap(next);
  }
  for (std::size_t v = 0; v < nv; ++v) {
    if (out.defined[v]) finish(out, std::uint32_t(v), out.normal[v], out.frameU[v], out.tensor[v]);
  }
  return out;
}

MeshCurvature estimateCurvature(const TriangleMesh& mesh, const MeshTopology& topology,
                                const std::vector<Vec3>& vertexNormals, CurvatureMethod method) {
  const std::size_t nv = mesh.positions.size();
  if (vertexNormals.size() != nv || topology.vertexCount() != nv) {
    throw InvalidArgument("estimateCurvature: " + std::to_string(nv) + " vertices but " +
                          std::to_string(vertexNormals.size()) + " normals and a topology of " +
                          std::to_string(topology.vertexCount()));
  }
  MeshCurvature out;
  out.method = method;
  // 136 bytes a vertex, faulted in on every thread (and on huge pages where possible: faulting
  // in 4 KiB pages cost 0.1-0.2 s of a 1M-triangle estimate on a virtual machine,
  // docs/benchmarks.md).
  detail::reserveFaulted(out.normal, nv);
  detail::reserveFaulted(out.frameU, nv);
  detail::reserveFaulted(out.tensor, nv);
  detail::reserveFaulted(out.curvature, nv);
  out.normal.assign(nv, Vec3(0.0));
  out.frameU.assign(nv, Vec3(1, 0, 0));
  out.tensor.assign(nv, {0.0, 0.0, 0.0});
  out.curvature.assign(nv, Curvature{});
  out.boundary = topology.boundaryVertices();
  out.defined.assign(nv, false);
  for (std::size_t v = 0; v < nv; ++v) {
    out.defined[v] = !topology.faces(std::uint32_t(v)).empty();
    if (!out.defined[v]) out.curvature[v] = Curvature::undefinedValue();  // no estimator writes it
  }
  if (method == CurvatureMethod::Rusinkiewicz) {
    rusinkiewicz(out, mesh, vertexNormals);
    return out;
  }
  tbb::enumerable_thread_specific<Workspace> workspaces;
  detail::parallelChunks(nv, 1024, 0, [&](std::size_t begin, std::size_t end) {
    Workspace& w = workspaces.local();
    if (w.mark.size() != nv) w.mark.assign(nv, 0);
    if (method == CurvatureMethod::Jet) return jetVertices(out, w, mesh, topology, vertexNormals, begin, end);
    for (std::size_t i = begin; i != end; ++i) {
      const auto v = std::uint32_t(i);
      if (out.defined[v]) rosslKobbeltVertex(out, w, mesh, topology, v, vertexNormals[v], w.q);
    }
  });
  for (const Workspace& w : workspaces) out.fallbacks += w.fallbacks;
  return out;
}

}  // namespace smurf

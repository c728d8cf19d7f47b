// Reference meshes with exact curvature (see reference_meshes.h).

#include "smurf/mesh/reference_meshes.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <numbers>
#include <utility>

#include "../core/random.h"
#include "smurf/core/error.h"

namespace smurf {

TriangleMesh subdivide(const TriangleMesh& mesh, const std::function<Vec3(const Vec3&)>& project) {
  TriangleMesh m;
  m.positions = mesh.positions;
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
  auto middle = [&](std::uint32_t a, std::uint32_t b) {
    const auto key = std::minmax(a, b);
    const auto it = mid.find(key);
    if (it != mid.end()) return it->second;
    const Vec3 p = 0.5 * (m.positions[a] + m.positions[b]);
    m.positions.push_back(project ? project(p) : p);
    return mid[key] = std::uint32_t(m.positions.size() - 1);
  };
  m.triangles.reserve(4 * mesh.triangles.size());
  for (const auto& f : mesh.triangles) {
    const auto a = middle(f[0], f[1]), b = middle(f[1], f[2]), c = middle(f[2], f[0]);
    m.triangles.push_back({f[0], a, c});
    m.triangles.push_back({f[1], b, a});
    m.triangles.push_back({f[2], c, b});
    m.triangles.push_back({a, b, c});
  }
  return m;
}

}  // namespace smurf

namespace smurf::reference {

namespace {

constexpr double kPi = std::numbers::pi;

// Repeatable jitter: uniform numbers and points uniformly distributed in the unit disc.
class Random {
 public:
  explicit Random(std::uint64_t seed) : rng_(seed) {}
  double uniform() { return rng_.uniform(); }
  std::pair<double, double> disc() {
    const double r = std::sqrt(uniform()), a = 2.0 * kPi * uniform();
    return {r * std::cos(a), r * std::sin(a)};
  }

 private:
  detail::SplitMix64 rng_;
};

// Exact normal and curvature at each vertex from an implicit function's gradient and Hessian
// (f smaller inside), through the same level-set formula the iso-surfaces use.
using Derivatives = std::function<void(const Vec3&, Vec3&, Vec3 (&)[3])>;
void fillExact(ReferenceMesh& m, const Derivatives& d) {
  m.normal.resize(m.mesh.positions.size());
  m.curvature.resize(m.mesh.positions.size());
  m.maxAbsCurvature = 0.0;
  for (std::size_t i = 0; i < m.mesh.positions.size(); ++i) {
    Vec3 g, H[3];
    d(m.mesh.positions[i], g, H);
    const LevelSetGeometry geo = levelSetGeometry(g, H);
    m.normal[i] = geo.normal;
    m.curvature[i] = geo.curvature;
    m.maxAbsCurvature = std::max({m.maxAbsCurvature, std::fabs(geo.curvature.k1), std::fabs(geo.curvature.k2)});
  }
}

std::string describe(std::string base, double jitter) {
  if (jitter > 0.0) {
    char buf[32];
    std::snprintf(buf, sizeof buf, " jitter %.2g", jitter);
    base += buf;
  }
  return base;
}

void checkJitter(double jitter, const char* what) {
  if (!(jitter >= 0.0 && jitter < 0.5)) {
    throw InvalidArgument(std::string(what) + ": jitter must lie in [0, 0.5) of the spacing");
  }
}

// The unit icosphere, counter-clockwise from outside.
TriangleMesh unitIcosphere(int level) {
  const double t = (1 + std::sqrt(5.0)) / 2;
  TriangleMesh m;
  m.positions = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                 {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (Vec3& p : m.positions) p = glm::normalize(p);
  m.triangles = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                 {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
                 {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  for (int l = 0; l < level; ++l) m = subdivide(m, [](const Vec3& p) { return glm::normalize(p); });
  return m;
}

// The unit icosphere with its vertices moved tangentially on the sphere.
TriangleMesh jitteredSphere(int level, double jitter, std::uint64_t seed) {
  if (level < 0 || level > 8) throw InvalidArgument("icosphere: level must lie in [0, 8]");
  TriangleMesh m = unitIcosphere(level);
  if (jitter > 0.0) {
    // The spacing: the mean edge length (edges shrink by about half per level).
    double sum = 0.0;
    for (const auto& t : m.triangles) sum += glm::length(m.positions[t[1]] - m.positions[t[0]]);
    const double step = jitter * sum / double(m.triangles.size());
    Random rng(seed);
    for (Vec3& p : m.positions) {
      const Vec3 e1 = anyPerpendicular(p), e2 = glm::cross(p, e1);
      const auto [a, b] = rng.disc();
      p = glm::normalize(p + step * (a * e1 + b * e2));
    }
  }
  return m;
}

// A grid of nu x nv vertices over parameters, two triangles per cell; `wrapU`/`wrapV` close
// it (the torus), otherwise it is an open sheet.
std::vector<std::array<std::uint32_t, 3>> gridTriangles(int nu, int nv, bool wrapU, bool wrapV) {
  std::vector<std::array<std::uint32_t, 3>> tris;
  auto id = [&](int i, int j) { return std::uint32_t(((i + nu) % nu) * nv + (j + nv) % nv); };
  for (int i = 0; i < (wrapU ? nu : nu - 1); ++i) {
    for (int j = 0; j < (wrapV ? nv : nv - 1); ++j) {
      tris.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      tris.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  return tris;
}

}  // namespace

ReferenceMesh icosphere(int level, double radius, double jitter, std::uint64_t seed) {
  checkJitter(jitter, "icosphere");
  if (!(radius > 0.0)) throw InvalidArgument("icosphere: radius must be positive");
  ReferenceMesh m;
  m.name = describe("icosphere L" + std::to_string(level), jitter);
  m.mesh = jitteredSphere(level, jitter, seed);
  for (Vec3& p : m.mesh.positions) p *= radius;
  fillExact(m, [](const Vec3& p, Vec3& g, Vec3 (&H)[3]) {
    g = 2.0 * p;
    H[0] = Vec3(2, 0, 0);
    H[1] = Vec3(0, 2, 0);
    H[2] = Vec3(0, 0, 2);
  });
  return m;
}

ReferenceMesh ellipsoid(int level, const Vec3& radii, double jitter, std::uint64_t seed) {
  checkJitter(jitter, "ellipsoid");
  if (!(radii.x > 0.0 && radii.y > 0.0 && radii.z > 0.0)) {
    throw InvalidArgument("ellipsoid: radii must be positive");
  }
  ReferenceMesh m;
  m.name = describe("ellipsoid L" + std::to_string(level), jitter);
  m.mesh = jitteredSphere(level, jitter, seed);
  for (Vec3& p : m.mesh.positions) p *= radii;
  const Vec3 inv2 = 1.0 / (radii * radii);
  fillExact(m, [inv2](const Vec3& p, Vec3& g, Vec3 (&H)[3]) {
    g = 2.0 * p * inv2;
    H[0] = Vec3(2 * inv2.x, 0, 0);
    H[1] = Vec3(0, 2 * inv2.y, 0);
    H[2] = Vec3(0, 0, 2 * inv2.z);
  });
  return m;
}

ReferenceMesh torus(int nu, int nv, double R, double r, double jitter, std::uint64_t seed) {
  checkJitter(jitter, "torus");
  if (nu < 3 || nv < 3) throw InvalidArgument("torus: the grid needs at least 3 x 3 vertices");
  if (!(r > 0.0 && R > r)) throw InvalidArgument("torus: radii must satisfy R > r > 0");
  ReferenceMesh m;
  m.name = describe("torus " + std::to_string(nu) + "x" + std::to_string(nv), jitter);
  Random rng(seed);
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      double u = 2 * kPi * i / nu, v = 2 * kPi * j / nv;
      if (jitter > 0.0) {
        // Tangential: a step in the angles of up to jitter times the local edge lengths.
        const auto [a, b] = rng.disc();
        const double du = 2 * kPi / nu, dv = 2 * kPi / nv;
        u += jitter * a * du;
        v += jitter * b * dv;
      }
      m.mesh.positions.emplace_back((R + r * std::cos(v)) * std::cos(u),
                                    (R + r * std::cos(v)) * std::sin(u), r * std::sin(v));
    }
  }
  m.mesh.triangles = gridTriangles(nu, nv, true, true);
  fillExact(m, [R, r](const Vec3& p, Vec3& g, Vec3 (&H)[3]) {
    // f = (|p|^2 + R^2 - r^2)^2 - 4 R^2 (x^2 + y^2)
    const double s = glm::dot(p, p) + R * R - r * r;
    g = 4.0 * s * p - 8.0 * R * R * Vec3(p.x, p.y, 0.0);
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) {
        H[a][b] = 8.0 * p[a] * p[b] + (a == b ? 4.0 * s - (a < 2 ? 8.0 * R * R : 0.0) : 0.0);
      }
    }
  });
  return m;
}

ReferenceMesh saddle(int n, double halfWidth, double jitter, std::uint64_t seed) {
  checkJitter(jitter, "saddle");
  if (n < 2) throw InvalidArgument("saddle: the grid needs at least 2 x 2 vertices");
  if (!(halfWidth > 0.0)) throw InvalidArgument("saddle: halfWidth must be positive");
  ReferenceMesh m;
  m.name = describe("saddle " + std::to_string(n) + "x" + std::to_string(n), jitter);
  Random rng(seed);
  const double h = 2.0 * halfWidth / (n - 1);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      double x = -halfWidth + i * h, y = -halfWidth + j * h;
      if (jitter > 0.0) {
        const auto [a, b] = rng.disc();
        x = std::clamp(x + jitter * h * a, -halfWidth, halfWidth);
        y = std::clamp(y + jitter * h * b, -halfWidth, halfWidth);
      }
      m.mesh.positions.emplace_back(x, y, 0.5 * (x * x - y * y));
    }
  }
  m.mesh.triangles = gridTriangles(n, n, false, false);
  fillExact(m, [](const Vec3& p, Vec3& g, Vec3 (&H)[3]) {
    // f = z - (x^2 - y^2) / 2: below is inside, the normal points up.
    g = Vec3(-p.x, p.y, 1.0);
    H[0] = Vec3(-1, 0, 0);
    H[1] = Vec3(0, 1, 0);
    H[2] = Vec3(0, 0, 0);
  });
  return m;
}

}  // namespace smurf::reference

// The vectorised queries of the Python module: first hits and hit lists of N rays, with the
// GIL released and the rays spread over the library's worker threads (one SurfaceLease per
// chunk of rays, so that the threads do not contend for the surface's reference count), and
// a mesh's vertex curvature.

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <span>

#include <pybind11/stl.h>

#include "bindings.h"

namespace smurf::python {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::size_t kChunk = 256;  // rays per task: one lease, one batch query

struct Wanted {
  bool position = false, normal = false, curvature = false;
};

// quantities: one name or a sequence of "position", "normal", "curvature" (curvature
// brings the normal, the normal the position).
Wanted parseQuantities(py::handle q) {
  std::vector<std::string> names;
  if (py::isinstance<py::str>(q)) {
    names.push_back(q.cast<std::string>());
  } else {
    try {
      names = q.cast<std::vector<std::string>>();
    } catch (const py::cast_error&) {
      throw py::type_error("quantities: expected a name or a sequence of names (position, normal, curvature)");
    }
  }
  Wanted w;
  for (const std::string& n : names) {
    if (n == "position") w.position = true;
    else if (n == "normal") w.normal = true;
    else if (n == "curvature") w.curvature = true;
    else throw py::value_error("quantities: unknown '" + n + "' (known: position, normal, curvature)");
  }
  // As in C++: curvature needs the normal, the normal the position.
  w.normal = w.normal || w.curvature;
  w.position = w.position || w.normal;
  return w;
}

// The N rays of origins and directions ((N, 3) each, or one (3,) row shared by all).
std::vector<Ray> makeRays(py::handle origins, py::handle directions, double tMin, double tMax) {
  const std::vector<Vec3> o = rows3(origins, "origins"), d = rows3(directions, "directions");
  if (o.size() != d.size() && o.size() != 1 && d.size() != 1) {
    throw py::value_error("origins and directions: " + std::to_string(o.size()) + " and " +
                          std::to_string(d.size()) + " rows (expected the same number, or one of them a single row)");
  }
  if (std::isnan(tMin) || std::isnan(tMax) || !(tMin < tMax)) {
    throw py::value_error("t_min and t_max: expected t_min < t_max, got " + std::to_string(tMin) + " and " +
                          std::to_string(tMax));
  }
  const std::size_t n = std::max(o.size(), d.size());
  std::vector<Ray> rays(n);
  for (std::size_t i = 0; i < n; ++i) {
    rays[i] = Ray{o[o.size() == 1 ? 0 : i], d[d.size() == 1 ? 0 : i], tMin, tMax};
    if (glm::dot(rays[i].direction, rays[i].direction) == 0.0) {
      throw py::value_error("directions[" + std::to_string(i) + "] is zero");
    }
  }
  return rays;
}

// The per-point output arrays asked for, with raw pointers for the threads to fill.
struct PointArrays {
  py::dict arrays;
  double *position = nullptr, *normal = nullptr, *k1 = nullptr, *k2 = nullptr, *dir1 = nullptr, *dir2 = nullptr;
  bool* umbilic = nullptr;

  PointArrays(const Wanted& w, std::size_t n) {
    const auto N = py::ssize_t(n);
    auto rows = [&](const char* key, double*& p) {
      auto a = filled({N, 3}, kNaN);
      p = a.mutable_data();
      arrays[key] = a;
    };
    auto column = [&](const char* key, double*& p) {
      auto a = filled({N}, kNaN);
      p = a.mutable_data();
      arrays[key] = a;
    };
    if (w.position) rows("position", position);
    if (w.normal) rows("normal", normal);
    if (w.curvature) {
      column("k1", k1);
      column("k2", k2);
      rows("dir1", dir1);
      rows("dir2", dir2);
      py::array_t<bool> u(N);
      std::fill(u.mutable_data(), u.mutable_data() + n, false);
      umbilic = u.mutable_data();
      arrays["umbilic"] = u;
    }
  }

  // Row i from point p (NaN stays where a normal or curvature is undefined).
  void fill(std::size_t i, const SmurfPoint& p) const {
    auto put = [i](double* a, const Vec3& v) {
      a[3 * i] = v.x;
      a[3 * i + 1] = v.y;
      a[3 * i + 2] = v.z;
    };
    if (position) put(position, p.position());
    if (normal && p.normalDefined()) put(normal, p.normal());
    if (k1) {
      const Curvature c = p.curvature();
      if (!c.defined) return;
      k1[i] = c.k1;
      k2[i] = c.k2;
      put(dir1, c.dir1);
      put(dir2, c.dir2);
      umbilic[i] = c.umbilic;
    }
  }
};

// Calls chunk(begin, count) for the rays [begin, begin + count) of n, kChunk at a time, on
// the library's worker threads with the GIL released.
template <class Chunk>
void forChunks(std::size_t n, const Chunk& chunk) {
  py::gil_scoped_release release;
  ParallelOptions po;
  po.label = "smurf";
  parallelFor((n + kChunk - 1) / kChunk, [&](std::size_t c) {
    const std::size_t begin = c * kChunk;
    chunk(begin, std::min(kChunk, n - begin));
  }, po);
}

}  // namespace

py::dict firstHits(const Smurf& surface, py::handle origins, py::handle directions, py::handle quantities,
                   double tMin, double tMax) {
  const Wanted w = parseQuantities(quantities);
  const std::vector<Ray> rays = makeRays(origins, directions, tMin, tMax);
  const std::size_t n = rays.size();
  auto hit = py::array_t<bool>(py::ssize_t(n));
  py::array_t<double> t = filled({py::ssize_t(n)}, kInf);
  auto member = py::array_t<std::int64_t>(py::ssize_t(n));
  PointArrays points(w, n);
  bool* hitP = hit.mutable_data();
  double* tP = t.mutable_data();
  std::int64_t* memberP = member.mutable_data();
  forChunks(n, [&](std::size_t begin, std::size_t count) {
    const SurfaceLease lease(surface);
    std::vector<std::optional<SmurfPoint>> found(count);
    lease.firstHits(std::span<const Ray>(rays).subspan(begin, count), found);
    for (std::size_t k = 0; k < count; ++k) {
      const std::size_t i = begin + k;
      hitP[i] = bool(found[k]);
      memberP[i] = found[k] ? std::int64_t(found[k]->hit().member) : -1;
      if (!found[k]) continue;
      tP[i] = found[k]->hit().t;
      points.fill(i, *found[k]);
    }
  });
  py::dict out = points.arrays;
  out["hit"] = hit;
  out["t"] = t;
  out["member"] = member;
  return out;
}

py::dict hitLists(const Smurf& surface, py::handle origins, py::handle directions, py::handle quantities,
                  double tMin, double tMax) {
  const Wanted w = parseQuantities(quantities);
  const std::vector<Ray> rays = makeRays(origins, directions, tMin, tMax);
  const std::size_t n = rays.size();
  std::vector<HitList> lists(n);
  forChunks(n, [&](std::size_t begin, std::size_t count) {
    const SurfaceLease lease(surface);
    lease.hitLists(std::span<const Ray>(rays).subspan(begin, count), std::span<HitList>(lists).subspan(begin, count));
  });
  auto offsets = py::array_t<std::int64_t>(py::ssize_t(n + 1));
  std::int64_t* off = offsets.mutable_data();
  off[0] = 0;
  for (std::size_t i = 0; i < n; ++i) off[i + 1] = off[i] + std::int64_t(lists[i].size());
  const auto total = std::size_t(off[n]);
  auto t = py::array_t<double>(py::ssize_t(total));
  auto member = py::array_t<std::int64_t>(py::ssize_t(total));
  PointArrays points(w, total);
  double* tP = t.mutable_data();
  std::int64_t* memberP = member.mutable_data();
  const bool evaluate = w.position || w.normal || w.curvature;
  forChunks(n, [&](std::size_t begin, std::size_t count) {
    for (std::size_t i = begin; i < begin + count; ++i) {
      for (std::size_t k = 0; k < lists[i].size(); ++k) {
        const std::size_t j = std::size_t(off[i]) + k;
        tP[j] = lists[i][k].t;
        memberP[j] = lists[i][k].member;
        if (evaluate) points.fill(j, surface.point(lists[i], k));
      }
    }
  });
  py::dict out = points.arrays;
  out["offsets"] = offsets;
  out["t"] = t;
  out["member"] = member;
  return out;
}

py::dict vertexCurvature(const PolySmurf& mesh, const std::string& method) {
  const CurvatureMethod m = parseCurvatureMethod(method);
  MeshCurvature own;
  const MeshCurvature* k = nullptr;
  {
    py::gil_scoped_release release;
    if (m == mesh.options().curvature) {
      k = &mesh.curvature();  // the surface's own, estimated once
    } else {
      own = estimateCurvature(mesh.mesh(), mesh.topology(), mesh.vertexNormals(), m);
      k = &own;
    }
  }
  const std::size_t n = k->curvature.size();
  const auto N = py::ssize_t(n);
  auto k1 = filled({N}, kNaN), k2 = filled({N}, kNaN);
  auto dir1 = filled({N, 3}, kNaN), dir2 = filled({N, 3}, kNaN), normal = filled({N, 3}, kNaN);
  auto defined = py::array_t<bool>(N), boundary = py::array_t<bool>(N), umbilic = py::array_t<bool>(N);
  for (std::size_t v = 0; v < n; ++v) {
    const Curvature& c = k->curvature[v];
    defined.mutable_data()[v] = k->defined[v] && c.defined;
    boundary.mutable_data()[v] = k->boundary[v];
    umbilic.mutable_data()[v] = c.umbilic;
    if (!k->defined[v]) continue;
    for (int a = 0; a < 3; ++a) normal.mutable_data()[3 * v + a] = k->normal[v][a];
    if (!c.defined) continue;
    k1.mutable_data()[v] = c.k1;
    k2.mutable_data()[v] = c.k2;
    for (int a = 0; a < 3; ++a) {
      dir1.mutable_data()[3 * v + a] = c.dir1[a];
      dir2.mutable_data()[3 * v + a] = c.dir2[a];
    }
  }
  py::dict out;
  out["method"] = std::string(curvatureMethodName(m));
  out["k1"] = k1;
  out["k2"] = k2;
  out["dir1"] = dir1;
  out["dir2"] = dir2;
  out["normal"] = normal;
  out["defined"] = defined;
  out["boundary"] = boundary;
  out["umbilic"] = umbilic;
  return out;
}

}  // namespace smurf::python

// Stream surfaces as Smurfs (see stream_smurf.h).

#include "smurf/stream/stream_smurf.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "../core/random.h"
#include "smurf/core/error.h"

namespace smurf {

std::shared_ptr<StreamSmurf> StreamSmurf::create(std::shared_ptr<const VectVolData> field, SeedCurve seed,
                                                 const StreamSmurfOptions& options) {
  return std::make_shared<StreamSmurf>(Key{}, std::move(field), std::move(seed), options);
}

StreamSmurf::StreamSmurf(Key, std::shared_ptr<const VectVolData> field, SeedCurve seed, const StreamSmurfOptions& options)
    : field_(std::move(field)), seed_(std::move(seed)), options_(options) {
  if (!field_) throw InvalidArgument("StreamSmurf: no field");
  surface_ = buildStreamSurface(*field_, seed_, options_.surface);
  if (surface_.mesh.triangles.empty()) {
    throw InvalidArgument("StreamSmurf on '" + field_->name() + "': the stream surface has no triangles "
                          "(the seed curve's streamlines stop at once)");
  }
  PolyOptions po;
  po.orientOutward = false;  // an open surface: the winding (v x dx/ds) decides
  po.curvature = options_.curvature;
  mesh_ = PolySmurf::fromMesh(surface_.mesh, "stream surface of '" + field_->name() + "'", po);
  // Validation may drop degenerate triangles but never reorders vertices: (s, t) stay valid.
  if (mesh_->mesh().positions.size() != surface_.s.size()) {
    throw Error("StreamSmurf: the mesh's vertices changed in validation");
  }
}

Bounds StreamSmurf::bounds() const { return mesh_->bounds(); }

std::optional<Vec3> StreamSmurf::pointAt(double s, double t) const {
  const Vec3 x0 = seed_.at(std::clamp(s, 0.0, 1.0));
  if (!field_->contains(x0)) return std::nullopt;
  const FlowEnd e = advect(*field_, x0, t, options_.surface.integration);
  if (e.stop != StopReason::Time) return std::nullopt;
  return e.position;
}

std::optional<Vec3> StreamSmurf::tangentS(double s, double t) const {
  const double h = 1e-5;
  const double a = std::max(0.0, s - h), b = std::min(1.0, s + h);
  const auto xa = pointAt(a, t), xb = pointAt(b, t);
  if (!xa || !xb || !(b > a)) return std::nullopt;
  return (*xb - *xa) / (b - a);
}

// The mesh hit with (s, t) interpolated on its face, then (optionally) Newton's method on
// x(s, t) - ray(lambda) = 0 with the Jacobian (dx/ds, v, -d).
Hit StreamSmurf::interpolated(const Hit& mh) const {
  const auto& tri = mesh_->mesh().triangles[mh.primitive];
  const double b[3] = {1.0 - mh.u - mh.v, mh.u, mh.v};
  Hit h = mh;
  h.u = h.v = 0.0;
  for (int k = 0; k < 3; ++k) {
    h.u += b[k] * surface_.s[tri[k]];
    h.v += b[k] * surface_.t[tri[k]];
  }
  return h;
}

// Newton's method on x(s, t) - ray(lambda) = 0 with the Jacobian (dx/ds, v, -d), from the
// guess (s, t, lambda); the solution, or empty when it leaves the surface's parameter range
// or the ray's interval, or does not converge.
std::optional<std::array<double, 3>> StreamSmurf::solveOnSurface(const Ray& ray, double s, double t,
                                                                 double lambda) const {
  const double scale = field_->bounds().diagonal();
  for (int iter = 0; iter < 12; ++iter) {
    const auto x = pointAt(s, t);
    if (!x) return std::nullopt;
    const Vec3 f = *x - ray.at(lambda);
    if (glm::length(f) < 1e-11 * scale) {
      if (!(lambda > ray.tMin && lambda < ray.tMax)) return std::nullopt;
      return std::array<double, 3>{s, t, lambda};
    }
    // dx/ds (two more integrations) only when another step is needed.
    const auto xs = tangentS(s, t);
    const auto v = field_->value(*x);
    if (!xs || !v) return std::nullopt;
    // Solve [xs v -d] (ds, dt, dl) = -f by Cramer's rule.
    const Vec3 c0 = *xs, c1 = *v, c2 = -ray.direction;
    const double det = glm::dot(c0, glm::cross(c1, c2));
    if (!(std::fabs(det) > 0.0)) return std::nullopt;
    const Vec3 r = -f;
    s += glm::dot(r, glm::cross(c1, c2)) / det;
    t += glm::dot(c0, glm::cross(r, c2)) / det;
    lambda += glm::dot(c0, glm::cross(c1, r)) / det;
    if (s < 0.0 || s > 1.0 || t < 0.0 || t > options_.surface.maxTime) return std::nullopt;  // off the surface
  }
  return std::nullopt;
}

Hit StreamSmurf::fromMesh(const Ray& ray, const Hit& mh) const {
  Hit h = interpolated(mh);
  if (!options_.refineHits) return h;
  const auto r = solveOnSurface(ray, h.u, h.v, mh.t);
  // Accept only a point near the mesh hit (Newton may run off to another sheet).
  if (!r || glm::length(ray.at((*r)[2]) - ray.at(mh.t)) > 0.05 * field_->bounds().diagonal()) return h;
  h.u = (*r)[0];
  h.v = (*r)[1];
  h.t = (*r)[2];
  return h;
}

void StreamSmurf::intersectAll(const Ray& ray, std::vector<Hit>& out) const {
  std::vector<Hit> mesh;
  intersectAllOn(*mesh_, ray, mesh);
  for (const Hit& m : mesh) out.push_back(fromMesh(ray, m));
}

std::optional<Hit> StreamSmurf::intersectFirst(const Ray& ray) const {
  const auto m = intersectFirstOn(*mesh_, ray);
  if (!m) return std::nullopt;
  return fromMesh(ray, *m);
}

void StreamSmurf::evaluate(const SmurfPoint& p, Quantities wanted) const {
  const Hit& h = p.hit();
  if (wanted.contains(Quantity::Position)) setPosition(p, rayPoint(p));
  // Barycentrics of the point on its mesh face (for the mesh's normal and curvature).
  auto bary = [&] {
    const auto& tri = mesh_->mesh().triangles[h.primitive];
    const Vec3 &a = mesh_->mesh().positions[tri[0]], &b = mesh_->mesh().positions[tri[1]],
               &c = mesh_->mesh().positions[tri[2]];
    const Vec3 n = glm::cross(b - a, c - a), x = p.position();
    const double nn = glm::dot(n, n);
    return std::pair<double, double>{glm::dot(glm::cross(x - a, c - a), n) / nn, glm::dot(glm::cross(b - a, x - a), n) / nn};
  };
  if (wanted.contains(Quantity::Normal)) {
    std::optional<Vec3> n;
    if (options_.refineHits) {
      const auto v = field_->value(p.position());
      const auto xs = tangentS(h.u, h.v);
      if (v && xs) {
        const Vec3 c = glm::cross(*v, *xs);
        if (glm::length(c) > 0.0) n = glm::normalize(c);
      }
    }
    if (!n) {
      const auto [u, w] = bary();
      const auto& tri = mesh_->mesh().triangles[h.primitive];
      const auto& vn = mesh_->vertexNormals();
      const Vec3 m = (1.0 - u - w) * vn[tri[0]] + u * vn[tri[1]] + w * vn[tri[2]];
      n = glm::length(m) > 0.0 ? glm::normalize(m) : mesh_->faceNormal(h.primitive);
    }
    setNormal(p, *n);
  }
  if (wanted.contains(Quantity::Curvature)) {
    const auto [u, w] = bary();
    setCurvature(p, mesh_->curvature().interpolate(mesh_->mesh(), h.primitive, u, w, p.normal()));
  }
}

std::optional<SmurfPoint> StreamSmurf::stepAlong(const SmurfPoint& from, const Vec3& tangent, double distance) const {
  const auto q = stepAlongOn(*mesh_, from, tangent, distance);
  if (!q) return std::nullopt;
  Hit h = interpolated(q->hit());  // (s, t) on the mesh face the walk ended in
  h.t = 0.0;
  return makePoint(from, q->position(), h);
}

std::optional<SmurfPoint> StreamSmurf::pointAtParameters(double s, double t) const {
  if (!(s >= 0.0 && s <= 1.0 && t >= 0.0 && t <= options_.surface.maxTime)) return std::nullopt;
  const auto x = pointAt(s, t);
  if (!x) return std::nullopt;
  return pointOnSurface(*x, s, t);
}

std::vector<SmurfPoint> StreamSmurf::parameterGrid(std::size_t count, std::uint64_t seed) const {
  std::vector<SmurfPoint> out;
  for (const auto& [a, b] : detail::jitteredGrid(count, seed)) {
    if (auto p = pointAtParameters(a, b * options_.surface.maxTime)) out.push_back(std::move(*p));
  }
  return out;
}

// A point of the true surface at x with parameters (s, t): its mesh face is the one a short
// ray along the normal (v x dx/ds) through x meets (for the mesh's normal and curvature).
std::optional<SmurfPoint> StreamSmurf::pointOnSurface(const Vec3& x, double s, double t, const SmurfPoint* source) const {
  const auto v = field_->value(x);
  const auto xs = tangentS(s, t);
  if (!v || !xs) return std::nullopt;
  const Vec3 c = glm::cross(*v, *xs);
  if (!(glm::length(c) > 0.0)) return std::nullopt;
  const Vec3 n = glm::normalize(c);
  const double reach = 0.02 * mesh_->bounds().diagonal();
  const auto hit = intersectFirstOn(*mesh_, Ray{x + reach * n, -n, 0.0, 2.0 * reach});
  if (!hit) return std::nullopt;  // the mesh does not cover this part (a tear)
  const Hit h{0.0, s, t, hit->primitive, 0};
  return source ? makePoint(*source, x, h) : makePoint(x, h);
}

std::optional<SmurfPoint> StreamSmurf::stepAlongFlow(const SmurfPoint& from, double length) const {
  if (!std::isfinite(length)) throw InvalidArgument("StreamSmurf::stepAlongFlow: length must be finite");
  const auto [s, t] = parameters(from);
  if (length == 0.0) return from;
  IntegrationOptions o = options_.surface.integration;
  o.maxLength = std::fabs(length);
  const double room = length > 0.0 ? options_.surface.maxTime - t : -t;  // time left on the surface
  const FlowEnd e = advect(*field_, from.position(), room, o);
  if (e.stop != StopReason::Length) return std::nullopt;
  return pointOnSurface(e.position, s, t + e.time, &from);
}

std::optional<SmurfPoint> StreamSmurf::stepAlongTimeLine(const SmurfPoint& from, double length) const {
  if (!std::isfinite(length)) throw InvalidArgument("StreamSmurf::stepAlongTimeLine: length must be finite");
  const auto [s, t] = parameters(from);
  if (length == 0.0) return from;
  const Vec3 x0 = from.position();
  const double target = std::fabs(length), dir = length > 0.0 ? 1.0 : -1.0;
  // Bracket: widen the step in s until the point is far enough (or the curve ends).
  double lo = 0.0, hi = 0.0;
  for (double ds = 1e-4;; ds *= 2.0) {
    const double s1 = s + dir * ds;
    if (s1 < 0.0 || s1 > 1.0) return std::nullopt;
    const auto x = pointAt(s1, t);
    if (!x) return std::nullopt;
    if (glm::length(*x - x0) >= target) {
      hi = ds;
      break;
    }
    lo = ds;
  }
  for (int i = 0; i < 60 && hi - lo > 1e-15; ++i) {
    const double mid = 0.5 * (lo + hi);
    const auto x = pointAt(s + dir * mid, t);
    if (!x) return std::nullopt;
    (glm::length(*x - x0) < target ? lo : hi) = mid;
  }
  const double s1 = s + dir * 0.5 * (lo + hi);
  const auto x = pointAt(s1, t);
  if (!x) return std::nullopt;
  return pointOnSurface(*x, s1, t, &from);
}

// The SMURF paper's lazy alternative for a single ray (its Fig. 3): the ray's points are
// traced backwards in time, sweeping the ray's back-stream-surface, and where a traced point
// comes to the seed curve within maxTime the ray meets the stream surface. The ray is
// sampled inside the field's domain; each sample's backward streamline is measured against
// a polyline of the seed curve, and the local minima of that distance along the ray start
// Newton's method on x(s, t) = ray(lambda).
std::optional<SmurfPoint> StreamSmurf::lazyFirstHit(const Ray& ray, int samples) const {
  validateRay(ray);
  if (samples < 2) throw InvalidArgument("StreamSmurf::lazyFirstHit: samples must be at least 2");
  const auto span = field_->bounds().clip(ray);
  if (!span) return std::nullopt;
  constexpr int kSeed = 256;
  std::vector<Vec3> seed(kSeed + 1);
  for (int i = 0; i <= kSeed; ++i) seed[i] = seed_.at(double(i) / kSeed);
  // Closest point of the seed polyline: distance and s.
  auto closest = [&](const Vec3& x) {
    double best = std::numeric_limits<double>::infinity(), bestS = 0.0;
    for (int i = 0; i < kSeed; ++i) {
      const Vec3 e = seed[i + 1] - seed[i];
      const double ee = glm::dot(e, e);
      const double f = ee > 0.0 ? std::clamp(glm::dot(x - seed[i], e) / ee, 0.0, 1.0) : 0.0;
      const double d = glm::length(x - (seed[i] + f * e));
      if (d < best) {
        best = d;
        bestS = (i + f) / kSeed;
      }
    }
    return std::pair<double, double>{best, bestS};
  };
  struct Sample {
    double lambda, distance, s, t;
  };
  std::vector<Sample> line;
  const double l0 = std::max(span->first, ray.tMin), l1 = std::min(span->second, ray.tMax);
  for (int k = 0; k < samples; ++k) {
    const double lambda = l0 + (l1 - l0) * (k + 0.5) / samples;
    const Streamline back = traceStreamline(*field_, ray.at(lambda), -options_.surface.maxTime, options_.surface.integration);
    Sample best{lambda, std::numeric_limits<double>::infinity(), 0.0, 0.0};
    for (std::size_t i = 0; i < back.points.size(); ++i) {
      const auto [d, s] = closest(back.points[i]);
      if (d < best.distance) best = {lambda, d, s, -back.times[i]};
    }
    line.push_back(best);
  }
  std::optional<std::array<double, 3>> first;
  for (std::size_t k = 0; k < line.size(); ++k) {
    const bool minimum = (k == 0 || line[k].distance <= line[k - 1].distance) &&
                         (k + 1 == line.size() || line[k].distance <= line[k + 1].distance);
    if (!minimum || !std::isfinite(line[k].distance)) continue;
    const auto r = solveOnSurface(ray, line[k].s, line[k].t, line[k].lambda);
    if (r && (!first || (*r)[2] < (*first)[2])) first = r;
  }
  if (!first) return std::nullopt;
  const Vec3 x = ray.at((*first)[2]);
  auto p = pointOnSurface(x, (*first)[0], (*first)[1]);
  if (!p) return std::nullopt;  // on the true surface where the mesh has a tear
  Hit h = p->hit();
  h.t = (*first)[2];
  return makePoint(ray, h);
}

}  // namespace smurf

#include "smurf/core/smurf.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "ray_frame.h"
#include "smurf/core/error.h"

namespace smurf {

// --- SmurfPoint ------------------------------------------------------------------------

SmurfPoint::SmurfPoint(std::shared_ptr<const Smurf> surface, const Vec3& position, const Hit& hit)
    : surface_(std::move(surface)), origin_(position), direction_(0.0), hit_(hit),
      ready_(Quantity::Position), position_(position) {}

void SmurfPoint::ensure(Quantities wanted) const {
  // Dependencies: curvature needs the normal, the normal needs the position.
  if (wanted.contains(Quantity::Curvature)) wanted |= Quantity::Normal;
  if (wanted.contains(Quantity::Normal)) wanted |= Quantity::Position;
  const Quantities missing = wanted.without(ready_);
  if (!missing.empty()) surface_->evaluate(*this, missing);
}

bool SmurfPoint::normalDefined() const {
  ensure(Quantity::Normal);
  return normalDefined_;
}

Curvature SmurfPoint::curvature() const {
  ensure(Quantity::Curvature);
  return curvature_;
}

void SmurfPoint::prefetch(Quantities wanted) const { ensure(wanted); }

// --- Smurf -----------------------------------------------------------------------------

Smurf::~Smurf() = default;

namespace {

// By t; equal t (a ray through two members of a set at one point) by member, so that the
// order is deterministic.
void sortHits(std::vector<Hit>& hits) {
  std::sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) {
    return a.t < b.t || (a.t == b.t && a.member < b.member);
  });
}

void checkSpans(std::size_t rays, std::size_t out, const char* what) {
  if (rays != out) {
    throw InvalidArgument(std::string("Smurf::") + what + ": " + std::to_string(rays) + " rays but " +
                          std::to_string(out) + " results");
  }
}

// Validates every ray of a batch; true when all are ordinary for the box.
bool validateRays(std::span<const Ray> rays, const detail::RayBox& box) {
  bool ordinary = true;
  for (const Ray& ray : rays) {
    detail::checkRay(ray);
    ordinary = ordinary && detail::ordinaryRay(ray, box);
  }
  return ordinary;
}

}  // namespace

HitList Smurf::hitList(const Ray& ray) const { return hitListOwnedBy(ray, nullptr); }

void Smurf::RayBoxDeleter::operator()(const detail::RayBox* box) const { delete box; }

const detail::RayBox& Smurf::makeRayBox() const {
  std::call_once(rayBoxOnce_, [this] {
    rayBox_.reset(new detail::RayBox(bounds()));
    rayBoxReady_.store(rayBox_.get(), std::memory_order_release);
  });
  return *rayBox_;
}

HitList Smurf::framedHitList(const Ray& ray, const std::shared_ptr<const Smurf>* owner) const {
  const auto frame = detail::frameRay(ray, rayBox(), *this);
  if (!frame) return HitList(nullptr, ray, {});
  std::vector<Hit> hits;
  intersectAll(frame->local, hits);
  sortHits(hits);
  std::vector<double> local;
  local.reserve(hits.size());
  std::size_t kept = 0;
  for (Hit h : hits) {
    const double t = frame->userT(h.t);
    if (!std::isfinite(t) && ray.tMax == std::numeric_limits<double>::infinity()) {
      throw InvalidArgument(describe() + ": a hit lies beyond the largest ray parameter double can hold "
                            "(the ray's direction is too short for its distance); lengthen the direction");
    }
    if (!(t > ray.tMin && t < ray.tMax)) continue;  // rounded onto or past an end of the range
    local.push_back(h.t);
    h.t = t;
    hits[kept++] = h;
  }
  hits.resize(kept);
  if (hits.empty()) return HitList(nullptr, ray, {});
  HitList list(ownerOrSelf(owner), ray, std::move(hits));
  list.frame_ = frame->local;
  list.frameT_ = std::move(local);
  return list;
}

std::optional<SmurfPoint> Smurf::framedFirstHit(const Ray& ray, const std::shared_ptr<const Smurf>* owner) const {
  const auto frame = detail::frameRay(ray, rayBox(), *this);
  if (!frame) return std::nullopt;
  const auto hit = intersectFirst(frame->local);
  if (!hit) return std::nullopt;
  Hit h = *hit;
  h.t = frame->userT(hit->t);
  if (h.t > ray.tMin && h.t < ray.tMax) return SmurfPoint(ownerOrSelf(owner), frame->local, hit->t, h);
  // Rounded onto an end of the range (or beyond double's range): the whole list decides.
  const HitList all = framedHitList(ray, owner);
  if (all.empty()) return std::nullopt;
  return point(all, 0);
}

HitList Smurf::hitListOwnedBy(const Ray& ray, const std::shared_ptr<const Smurf>* owner) const {
  detail::checkRay(ray);
  if (!detail::ordinaryRay(ray, rayBox())) return framedHitList(ray, owner);
  std::vector<Hit> hits;
  intersectAll(ray, hits);
  sortHits(hits);
  if (hits.empty()) return HitList(nullptr, ray, {});  // nothing to keep alive: no reference taken
  return HitList(ownerOrSelf(owner), ray, std::move(hits));
}

void Smurf::hitLists(std::span<const Ray> rays, std::span<HitList> out) const { hitListsOwnedBy(rays, out, nullptr); }

void Smurf::hitListsOwnedBy(std::span<const Ray> rays, std::span<HitList> out,
                            const std::shared_ptr<const Smurf>* owner) const {
  checkSpans(rays.size(), out.size(), "hitLists");
  if (!validateRays(rays, rayBox())) {  // rare: one ray at a time, each framed as it needs
    for (std::size_t i = 0; i < rays.size(); ++i) out[i] = hitListOwnedBy(rays[i], owner);
    return;
  }
  std::vector<std::vector<Hit>> hits(rays.size());
  intersectAllMany(rays, hits);
  std::shared_ptr<const Smurf> me;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    sortHits(hits[i]);
    if (hits[i].empty()) {
      out[i] = HitList(nullptr, rays[i], {});
      continue;
    }
    if (!me) me = ownerOrSelf(owner);
    out[i] = HitList(me, rays[i], std::move(hits[i]));
  }
}

void Smurf::intersectAllMany(std::span<const Ray> rays, std::span<std::vector<Hit>> out) const {
  for (std::size_t i = 0; i < rays.size(); ++i) intersectAll(rays[i], out[i]);
}

std::optional<SmurfPoint> Smurf::firstHit(const Ray& ray) const { return firstHitOwnedBy(ray, nullptr); }

std::optional<SmurfPoint> Smurf::firstHitOwnedBy(const Ray& ray, const std::shared_ptr<const Smurf>* owner) const {
  detail::checkRay(ray);
  if (!detail::ordinaryRay(ray, rayBox())) return framedFirstHit(ray, owner);
  const auto hit = intersectFirst(ray);
  if (!hit) return std::nullopt;
  return std::optional<SmurfPoint>(std::in_place, SmurfPoint::Key{}, ownerOrSelf(owner), ray, *hit);
}

SurfaceLease::SurfaceLease(const Smurf& surface) {
  auto holder = std::make_shared<const std::shared_ptr<const Smurf>>(surface.self());
  share_ = std::shared_ptr<const Smurf>(holder, holder->get());
}

void Smurf::firstHits(std::span<const Ray> rays, std::span<std::optional<SmurfPoint>> out) const {
  firstHitsOwnedBy(rays, out, nullptr);
}

void Smurf::firstHitsOwnedBy(std::span<const Ray> rays, std::span<std::optional<SmurfPoint>> out,
                             const std::shared_ptr<const Smurf>* owner) const {
  checkSpans(rays.size(), out.size(), "firstHits");
  if (!validateRays(rays, rayBox())) {  // rare: one ray at a time, each framed as it needs
    for (std::size_t i = 0; i < rays.size(); ++i) out[i] = firstHitOwnedBy(rays[i], owner);
    return;
  }
  std::vector<std::optional<Hit>> hits(rays.size());
  intersectFirstMany(rays, hits);
  const std::shared_ptr<const Smurf> me = ownerOrSelf(owner);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    if (hits[i]) out[i].emplace(SmurfPoint::Key{}, me, rays[i], *hits[i]);
    else out[i].reset();
  }
}

void Smurf::intersectFirstMany(std::span<const Ray> rays, std::span<std::optional<Hit>> hits) const {
  for (std::size_t i = 0; i < rays.size(); ++i) hits[i] = intersectFirst(rays[i]);
}

std::optional<Hit> Smurf::intersectFirst(const Ray& ray) const {
  std::vector<Hit> hits;
  intersectAll(ray, hits);
  if (hits.empty()) return std::nullopt;
  return *std::min_element(hits.begin(), hits.end(),
                           [](const Hit& a, const Hit& b) { return a.t < b.t; });
}

SmurfPoint Smurf::point(const HitList& hits, std::size_t i) const {
  const Hit& hit = hits.at(i);
  if (hits.surface() != this) {
    if (hits.surface() && owns(*hits.surface())) return hits.surface()->point(hits, i);
    throw InvalidArgument("Smurf::point: the hit list was made by " +
                          (hits.surface() ? hits.surface()->describe() : std::string("no surface")) +
                          ", not by " + describe());
  }
  if (!hits.frameT_.empty()) return SmurfPoint(hits.surface_, hits.frame_, hits.frameT_[i], hit);
  return SmurfPoint(hits.surface_, hits.ray(), hit);
}

std::vector<SmurfPoint> Smurf::parameterGrid(std::size_t, std::uint64_t) const {
  throw InvalidArgument(describe() + " has no parameterisation of its own to take points from");
}

CurvatureField Smurf::curvatureAtScale(double scale) const {
  if (!(scale >= 0.0) || !std::isfinite(scale)) {
    throw InvalidArgument("Smurf::curvatureAtScale: the scale of " + describe() + " must be finite and >= 0, got " +
                          std::to_string(scale));
  }
  return scale > 0.0 ? scaledCurvature(scale) : CurvatureField{};
}

CurvatureField Smurf::scaledCurvature(double) const { return {}; }

std::optional<std::array<double, 2>> Smurf::parametersOf(const SmurfPoint& p) const {
  if (&p.surface() != this) {
    throw InvalidArgument("Smurf::parametersOf: a point of " + p.surface().describe() + ", not of " + describe());
  }
  if (!hasParameterisation()) return std::nullopt;
  return std::array<double, 2>{p.hit().u, p.hit().v};
}

std::shared_ptr<const Smurf> Smurf::self() const {
  // shared_from_this takes one atomic step; weak_from_this().lock() would take three (it
  // copies the weak pointer first).
  try {
    return shared_from_this();
  } catch (const std::bad_weak_ptr&) {
    throw InvalidArgument(describe() + " is not owned by a std::shared_ptr: make surfaces with "
                          "their factories (or std::make_shared for a Smurf of your own)");
  }
}

std::optional<SmurfPoint> Smurf::pointAt(const Vec3& position) const {
  const Bounds box = bounds();
  if (box.empty()) {  // no surface at all (an empty set): nothing is near any position
    if (!isFinite(position)) throw InvalidArgument("Smurf::pointAt: the position must be finite");
    return std::nullopt;
  }
  const double tolerance = 1e-6 * box.diagonal();  // 0 for a surface of one point
  return pointAt(position, tolerance > 0.0 ? tolerance : std::numeric_limits<double>::min());
}

std::optional<SmurfPoint> Smurf::pointAt(const Vec3& position, double tolerance) const {
  if (!isFinite(position)) throw InvalidArgument("Smurf::pointAt: the position must be finite");
  if (!(tolerance > 0.0) || !std::isfinite(tolerance)) {
    throw InvalidArgument("Smurf::pointAt: the tolerance must be finite and > 0, got " +
                          std::to_string(tolerance));
  }
  return nearestPoint(position, tolerance);
}

std::optional<SmurfPoint> Smurf::nearestPoint(const Vec3& x, double tolerance) const {
  // A surface point within `tolerance` of x lies within sqrt(3) tolerance of x along one of
  // the axes when the surface is flat at that scale (its normal has a component >= 1/sqrt 3
  // along some axis): each ray spans x +- reach along its axis.
  const double reach = std::sqrt(3.0) * tolerance;
  std::optional<SmurfPoint> best;
  double bestDistance = std::numeric_limits<double>::infinity();
  auto consider = [&](const Vec3& along) {
    const Ray ray{x - reach * along, along, 0.0, 2.0 * reach};
    const HitList hits = hitList(ray);
    for (std::size_t i = 0; i < hits.size(); ++i) {
      SmurfPoint p = point(hits, i);
      const double d = glm::length(p.position() - x);
      if (d < bestDistance) {
        bestDistance = d;
        best = std::move(p);
      }
    }
  };
  for (int axis = 0; axis < 3; ++axis) {
    Vec3 e(0.0);
    e[axis] = 1.0;
    consider(e);
  }
  // Towards the foot point: along the normal of the nearest point found so far.
  for (int iteration = 0; best && iteration < 4; ++iteration) {
    const double before = bestDistance;
    if (!best->normalDefined()) break;
    consider(best->normal());
    if (!(bestDistance < before)) break;
  }
  if (!best || !(bestDistance <= tolerance)) return std::nullopt;
  return best;
}

std::optional<SmurfPoint> Smurf::step(const SmurfPoint& from, const Vec3& direction, double distance,
                                      double tolerance) const {
  if (!owns(from.surface())) {
    throw InvalidArgument("Smurf::step: the point belongs to " + from.surface().describe() +
                          ", not to " + describe());
  }
  if (!isFinite(direction) || direction == Vec3(0.0)) {
    throw InvalidArgument("Smurf::step: direction must be finite and non-zero");
  }
  if (!(distance >= 0.0) || !std::isfinite(distance)) {
    throw InvalidArgument("Smurf::step: distance must be finite and >= 0, got " +
                          std::to_string(distance));
  }
  if (!(tolerance > 0.0) || !std::isfinite(tolerance)) {
    throw InvalidArgument("Smurf::step: tolerance must be finite and > 0, got " + std::to_string(tolerance));
  }
  if (distance == 0.0) return from;
  if (!from.normalDefined()) return std::nullopt;  // no tangent plane: no surface curve
  const Vec3 n = from.normal();
  const Vec3 tangent = direction - glm::dot(direction, n) * n;
  const double len = glm::length(tangent);
  if (!(len > 1e-12 * glm::length(direction))) return std::nullopt;  // along the normal
  return stepAlong(from, tangent / len, distance, tolerance);
}

void Smurf::setNormal(const SmurfPoint& p, const Vec3& n) {
  p.normal_ = n;
  p.normalDefined_ = isFinite(n);
  p.ready_ |= Quantity::Normal;
}

void Smurf::setUndefinedNormal(const SmurfPoint& p) {
  setNormal(p, Vec3(std::numeric_limits<double>::quiet_NaN()));
}

void Smurf::setCurvature(const SmurfPoint& p, const Curvature& c) {
  p.curvature_ = c;
  p.ready_ |= Quantity::Curvature;
}

}  // namespace smurf

#include "smurf/core/smurf.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "smurf/core/error.h"

namespace smurf {

// --- SmurfPoint ------------------------------------------------------------------------

SmurfPoint::SmurfPoint(const Smurf& surface, const Ray& ray, const Hit& hit)
    : surface_(&surface), ray_(ray), hit_(hit) {}

SmurfPoint::SmurfPoint(const Smurf& surface, const Vec3& position, const Hit& hit)
    : surface_(&surface), ray_{position, Vec3(0.0, 0.0, 1.0), 0.0, 0.0}, hit_(hit),
      ready_(bit(Quantity::Position)), position_(position) {}

void SmurfPoint::ensure(Quantities wanted) const {
  // Dependencies: curvature needs the normal, the normal needs the position.
  if (wanted & bit(Quantity::Curvature)) wanted |= bit(Quantity::Normal);
  if (wanted & bit(Quantity::Normal)) wanted |= bit(Quantity::Position);
  const Quantities missing = static_cast<Quantities>(wanted & ~ready_);
  if (missing) surface_->evaluate(*this, missing);
}

Vec3 SmurfPoint::position() const {
  ensure(bit(Quantity::Position));
  return position_;
}

Vec3 SmurfPoint::normal() const {
  ensure(bit(Quantity::Normal));
  return normal_;
}

Curvature SmurfPoint::curvature() const {
  ensure(bit(Quantity::Curvature));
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

}  // namespace

HitList Smurf::hitList(const Ray& ray) const {
  validateRay(ray);
  std::vector<Hit> hits;
  intersectAll(ray, hits);
  sortHits(hits);
  return HitList(ray, std::move(hits));
}

void Smurf::hitLists(std::span<const Ray> rays, std::span<HitList> out) const {
  checkSpans(rays.size(), out.size(), "hitLists");
  for (const Ray& ray : rays) validateRay(ray);
  std::vector<std::vector<Hit>> hits(rays.size());
  intersectAllMany(rays, hits);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    sortHits(hits[i]);
    out[i] = HitList(rays[i], std::move(hits[i]));
  }
}

void Smurf::intersectAllMany(std::span<const Ray> rays, std::span<std::vector<Hit>> out) const {
  for (std::size_t i = 0; i < rays.size(); ++i) intersectAll(rays[i], out[i]);
}

std::optional<SmurfPoint> Smurf::firstHit(const Ray& ray) const {
  validateRay(ray);
  if (auto hit = intersectFirst(ray)) return SmurfPoint(*this, ray, *hit);
  return std::nullopt;
}

void Smurf::firstHits(std::span<const Ray> rays, std::span<std::optional<SmurfPoint>> out) const {
  checkSpans(rays.size(), out.size(), "firstHits");
  for (const Ray& ray : rays) validateRay(ray);
  std::vector<std::optional<Hit>> hits(rays.size());
  intersectFirstMany(rays, hits);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    if (hits[i]) out[i].emplace(*this, rays[i], *hits[i]);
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
  return SmurfPoint(*this, hits.ray(), hits.at(i));
}

std::optional<SmurfPoint> Smurf::step(const SmurfPoint& from, const Vec3& direction,
                                      double distance) const {
  if (!owns(from.surface())) {
    throw InvalidArgument("Smurf::step: the point belongs to a different surface");
  }
  if (!isFinite(direction) || direction == Vec3(0.0)) {
    throw InvalidArgument("Smurf::step: direction must be finite and non-zero");
  }
  if (!(distance >= 0.0) || !std::isfinite(distance)) {
    throw InvalidArgument("Smurf::step: distance must be finite and >= 0, got " +
                          std::to_string(distance));
  }
  if (distance == 0.0) return from;
  const Vec3 n = from.normal();
  const Vec3 tangent = direction - glm::dot(direction, n) * n;
  const double len = glm::length(tangent);
  if (!(len > 1e-12 * glm::length(direction))) return std::nullopt;  // along the normal
  return stepAlong(from, tangent / len, distance);
}

void Smurf::setPosition(const SmurfPoint& p, const Vec3& x) {
  p.position_ = x;
  p.ready_ |= bit(Quantity::Position);
}
void Smurf::setNormal(const SmurfPoint& p, const Vec3& n) {
  p.normal_ = n;
  p.ready_ |= bit(Quantity::Normal);
}
void Smurf::setCurvature(const SmurfPoint& p, const Curvature& c) {
  p.curvature_ = c;
  p.ready_ |= bit(Quantity::Curvature);
}
void Smurf::markReady(const SmurfPoint& p, Quantity q) { p.ready_ |= bit(q); }

}  // namespace smurf

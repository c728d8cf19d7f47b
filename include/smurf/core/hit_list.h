#pragma once
/// @file
/// Every hit of one ray, sorted by t.

#include <cstddef>
#include <memory>
#include <vector>

#include "smurf/core/hit.h"
#include "smurf/core/ray.h"

namespace smurf {

class Smurf;

/// All hits of `ray()` with one surface in (tMin, tMax), sorted by increasing t.
/// Turn an entry into a full point with Smurf::point(hits, i) on the surface that made the
/// list (surface()); another surface refuses it. A list with hits holds shared ownership of
/// that surface (taken once per list), so it stays valid on its own; an empty list (a miss,
/// or default-constructed) has nothing to turn into points and holds no reference.
class HitList {
 public:
  HitList() = default;

  const Ray& ray() const { return ray_; }
  std::size_t size() const { return hits_.size(); }
  bool empty() const { return hits_.empty(); }
  const Hit& operator[](std::size_t i) const { return hits_[i]; }
  /// Bounds-checked access; throws InvalidArgument naming the index and the size.
  const Hit& at(std::size_t i) const;
  std::vector<Hit>::const_iterator begin() const { return hits_.begin(); }
  std::vector<Hit>::const_iterator end() const { return hits_.end(); }
  const std::vector<Hit>& hits() const { return hits_; }
  /// The surface that made the list (null for an empty list).
  const Smurf* surface() const { return surface_.get(); }

 private:
  friend class Smurf;  // only surfaces make hit lists
  HitList(std::shared_ptr<const Smurf> surface, const Ray& ray, std::vector<Hit> hits)
      : surface_(std::move(surface)), ray_(ray), hits_(std::move(hits)) {}

  std::shared_ptr<const Smurf> surface_;
  Ray ray_;
  std::vector<Hit> hits_;
  // For a ray with extreme numbers, the ray near the surface that the hits were found on and
  // their parameters along it (empty otherwise): points are placed from these.
  Ray frame_;
  std::vector<double> frameT_;
};

}  // namespace smurf

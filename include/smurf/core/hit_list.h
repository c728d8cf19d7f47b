#pragma once
/// @file
/// Every hit of one ray, sorted by t.

#include <cstddef>
#include <vector>

#include "smurf/core/hit.h"
#include "smurf/core/ray.h"

namespace smurf {

/// All hits of `ray()` with one surface in (tMin, tMax), sorted by increasing t.
/// Turn an entry into a full point with Smurf::point(hits, i).
class HitList {
 public:
  HitList() = default;
  HitList(const Ray& ray, std::vector<Hit> hits) : ray_(ray), hits_(std::move(hits)) {}

  const Ray& ray() const { return ray_; }
  std::size_t size() const { return hits_.size(); }
  bool empty() const { return hits_.empty(); }
  const Hit& operator[](std::size_t i) const { return hits_[i]; }
  /// Bounds-checked access; throws InvalidArgument naming the index and the size.
  const Hit& at(std::size_t i) const;
  std::vector<Hit>::const_iterator begin() const { return hits_.begin(); }
  std::vector<Hit>::const_iterator end() const { return hits_.end(); }
  const std::vector<Hit>& hits() const { return hits_; }

 private:
  Ray ray_;
  std::vector<Hit> hits_;
};

}  // namespace smurf

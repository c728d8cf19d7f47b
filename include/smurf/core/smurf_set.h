#pragma once
/// @file
/// SmurfSet: several surfaces of any kind as one (the SMURF paper's future work, Sect. 6).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "smurf/core/smurf.h"

namespace smurf {

/// Several surfaces, each with an id, queried as one surface: a ray's hits with all of them
/// come back in one list sorted by t, each saying which member it came from (Hit::member,
/// the member's index; SmurfSet::id gives its id).
///
/// hitList merges the members' sorted hit lists by a k-way merge (members whose bounds the
/// ray misses are not asked at all); firstHit asks the members in the order in which the ray
/// enters their bounds and stops as soon as no member further along can be nearer. Ties in t
/// are broken by member index, so results are deterministic. Points, normals, curvature and step work through the
/// set unchanged: they are answered by the member that was hit.
///
/// Members are shared (several sets, or stacked iso-surfaces of one volume, share their
/// data). Immutable after construction; safe for concurrent queries. The set holds no
/// counters or caches of its own: a query costs what its members' queries cost.
///
/// Sets do not nest: a hit names its member in the one Hit::member field, which a set inside
/// a set would overwrite. Add the inner set's members instead (create() says so).
///
/// A set's point(hits, i) also takes a member's own hit list (and answers with the member's
/// point); step() takes its members' points.
class SmurfSet : public Smurf {
 public:
  struct Member {
    std::shared_ptr<const Smurf> surface;
    std::string id;
  };

  /// Throws InvalidArgument for a null member, a repeated id, or a member that is itself a
  /// SmurfSet (add its members instead).
  static std::shared_ptr<SmurfSet> create(std::vector<Member> members);
  /// Use create(); the Key keeps every SmurfSet in a shared_ptr.
  SmurfSet(Key, std::vector<Member> members);
  std::string describe() const override { return "SmurfSet of " + std::to_string(members_.size()) + " surfaces"; }

  std::size_t size() const { return members_.size(); }
  const Smurf& member(std::size_t i) const { return *members_.at(i).surface; }
  const std::string& id(std::size_t i) const { return members_.at(i).id; }
  /// The member index of a point of this set (or of one of its members).
  std::size_t memberOf(const SmurfPoint& p) const;

  Bounds bounds() const override { return bounds_; }
  bool owns(const Smurf& surface) const override;

 protected:
  void intersectAll(const Ray& ray, std::vector<Hit>& out) const override;
  std::optional<Hit> intersectFirst(const Ray& ray) const override;
  void evaluate(const SmurfPoint& p, Quantities wanted) const override;
  std::optional<SmurfPoint> stepAlong(const SmurfPoint& from, const Vec3& tangent,
                                      double distance, double tolerance) const override;
  /// Each member's field at the scale (its own curvature where a member has none); empty when
  /// no member has one.
  CurvatureField scaledCurvature(double scale) const override;

 private:
  std::vector<Member> members_;
  std::vector<Bounds> memberBounds_;
  Bounds bounds_;
};

}  // namespace smurf

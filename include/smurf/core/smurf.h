#pragma once
/// @file
/// The abstract surface: one interface to every kind of surface.

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "smurf/core/bounds.h"
#include "smurf/core/hit_list.h"
#include "smurf/core/smurf_point.h"

namespace smurf {

/// A surface that answers ray casts, surface-curve traversal, normals and curvature.
///
/// Queries work in two phases (as in pbrt, Mitsuba and Embree): hitList / firstHit find
/// small Hit records; point() turns one into a SmurfPoint that computes position, normal
/// and curvature only when asked.
///
/// Conventions (DESIGN.md): normals point outward, each surface type documents which side
/// is inside; curvature is positive where the surface bends away from its normal; lengths
/// are in world units.
///
/// A Smurf is immutable after construction; every const member function is safe to call
/// from many threads at once. Copying is disabled (surfaces are shared through
/// std::shared_ptr).
class Smurf {
 public:
  Smurf() = default;
  Smurf(const Smurf&) = delete;
  Smurf& operator=(const Smurf&) = delete;
  virtual ~Smurf();

  /// Every hit of the ray with the surface in (tMin, tMax), sorted by t.
  /// Throws InvalidArgument for a ray that cannot be cast (see validateRay).
  HitList hitList(const Ray& ray) const;

  /// The nearest hit in (tMin, tMax) only, or nothing on a miss. May stop searching as soon
  /// as the nearest hit is certain.
  std::optional<SmurfPoint> firstHit(const Ray& ray) const;

  /// firstHit for many rays at once: out[i] becomes firstHit(rays[i]), the same answer bit
  /// for bit. A surface may overlap the work of several rays: PolySmurf hides the memory
  /// latency of its double-precision refinement this way (docs/benchmarks.md). Throws
  /// InvalidArgument when the spans differ in size or a ray cannot be cast (then `out` is
  /// left unspecified).
  void firstHits(std::span<const Ray> rays, std::span<std::optional<SmurfPoint>> out) const;

  /// hitList for many rays at once: out[i] becomes hitList(rays[i]), the same answer bit for
  /// bit (PolySmurf overlaps the rays' memory accesses as in firstHits). Throws as firstHits.
  void hitLists(std::span<const Ray> rays, std::span<HitList> out) const;

  /// The full point for entry i of a hit list made by this surface.
  /// Throws InvalidArgument when i is out of range.
  SmurfPoint point(const HitList& hits, std::size_t i) const;

  /// Surface-curve traversal (SMURF paper, Sect. 3.1). The plane through `from` spanned by
  /// its normal and `direction` cuts the surface in a curve; the result is the point on
  /// that curve at curve length `distance` from `from`, on the side most aligned with
  /// `direction`. Empty when the curve ends first (the surface's domain or box ends, a
  /// mesh boundary) or `direction` is parallel to the normal. distance >= 0.
  std::optional<SmurfPoint> step(const SmurfPoint& from, const Vec3& direction,
                                 double distance) const;

  /// A box holding the whole surface (finite).
  virtual Bounds bounds() const = 0;

 protected:
  /// Appends every hit in (ray.tMin, ray.tMax) to `out`, in any order. The ray is valid.
  virtual void intersectAll(const Ray& ray, std::vector<Hit>& out) const = 0;
  /// The nearest hit; the default sorts intersectAll. Families override it to stop early.
  virtual std::optional<Hit> intersectFirst(const Ray& ray) const;
  /// intersectAll for each of the rays (all valid) into out[i] (empty on entry); the default
  /// calls it ray by ray.
  virtual void intersectAllMany(std::span<const Ray> rays, std::span<std::vector<Hit>> out) const;
  /// intersectFirst for each of the rays (all valid), hits[i] for rays[i]; the default calls
  /// it ray by ray.
  virtual void intersectFirstMany(std::span<const Ray> rays, std::span<std::optional<Hit>> hits) const;
  /// Fills the quantities in `wanted` (and what they depend on) into the point.
  virtual void evaluate(const SmurfPoint& p, Quantities wanted) const = 0;
  /// step() with validated arguments: `tangent` is the unit projection of the direction
  /// onto the tangent plane at `from`, distance > 0.
  virtual std::optional<SmurfPoint> stepAlong(const SmurfPoint& from, const Vec3& tangent,
                                              double distance) const = 0;

  /// True when points of `surface` may be passed to this surface's step() (itself; a
  /// SmurfSet also owns its members' points).
  virtual bool owns(const Smurf& surface) const { return &surface == this; }

  // Forwarding for composite surfaces (SmurfSet): the protected hooks of another surface.
  static void evaluateOn(const Smurf& s, const SmurfPoint& p, Quantities wanted) {
    s.evaluate(p, wanted);
  }
  static std::optional<SmurfPoint> stepAlongOn(const Smurf& s, const SmurfPoint& from,
                                               const Vec3& tangent, double distance) {
    return s.stepAlong(from, tangent, distance);
  }
  static void intersectAllOn(const Smurf& s, const Ray& ray, std::vector<Hit>& out) {
    s.intersectAll(ray, out);
  }
  static std::optional<Hit> intersectFirstOn(const Smurf& s, const Ray& ray) {
    return s.intersectFirst(ray);
  }

  // Accessors through which families fill a point's caches.
  static SmurfPoint::Memory& memory(const SmurfPoint& p) { return p.memory_; }
  static void setPosition(const SmurfPoint& p, const Vec3& x);
  static void setNormal(const SmurfPoint& p, const Vec3& n);
  static void setCurvature(const SmurfPoint& p, const Curvature& c);
  static void markReady(const SmurfPoint& p, Quantity q);

 private:
  friend class SmurfPoint;
};

}  // namespace smurf

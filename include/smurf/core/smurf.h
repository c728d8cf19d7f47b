#pragma once
/// @file
/// The abstract surface: one interface to every kind of surface.

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <new>
#include <optional>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "smurf/core/bounds.h"
#include "smurf/core/hit_list.h"
#include "smurf/core/smurf_point.h"

namespace smurf {

class PolySmurf;
class SurfaceLease;
namespace detail {
struct RayBox;
}

/// A curvature field over a surface's points (Smurf::curvatureAtScale).
using CurvatureField = std::function<Curvature(const SmurfPoint&)>;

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
/// Ownership: a surface always lives in a std::shared_ptr (every family makes its surfaces
/// through factories that return one; a surface of your own, derived from Smurf, must be made
/// with std::make_shared, or its queries throw InvalidArgument). Every HitList and SmurfPoint
/// it hands out holds shared ownership of it, so none of them can outlive it.
///
/// Threads: a Smurf is immutable after construction; every const member function is safe to
/// call from many threads at once. Surface-wide caches (a mesh's vertex curvature) are filled
/// once under std::call_once on first use and documented where they are. Copying is disabled.
class Smurf : public std::enable_shared_from_this<Smurf> {
 public:
  Smurf() = default;
  Smurf(const Smurf&) = delete;
  Smurf& operator=(const Smurf&) = delete;
  virtual ~Smurf();

  /// A short description for messages: the family and its name ("PolySmurf 'bunny.ply'").
  virtual std::string describe() const { return "surface"; }

  /// Every hit of the ray with the surface in (tMin, tMax), sorted by t.
  /// Throws InvalidArgument for a ray that cannot be cast (see validateRay).
  HitList hitList(const Ray& ray) const;

  /// The nearest hit in (tMin, tMax) only, or nothing on a miss. May stop searching as soon
  /// as the nearest hit is certain.
  std::optional<SmurfPoint> firstHit(const Ray& ray) const;

  /// firstHit for many rays at once: out[i] becomes firstHit(rays[i]), the same answer bit
  /// for bit. A surface may overlap the work of several rays: PolySmurf hides the memory
  /// latency of its double-precision refinement this way, and with robust traversal casts
  /// runs of 16 (or 8) neighbouring rays, such as a camera's 4 x 4 pixels, as one Embree
  /// packet (docs/benchmarks.md); the renderer hands each tile's rays over so. Throws
  /// InvalidArgument when the spans differ in size or a ray cannot be cast (then `out` is
  /// left unspecified).
  void firstHits(std::span<const Ray> rays, std::span<std::optional<SmurfPoint>> out) const;

  /// hitList for many rays at once: out[i] becomes hitList(rays[i]), the same answer bit for
  /// bit (PolySmurf overlaps the rays' memory accesses as in firstHits). Throws as firstHits.
  void hitLists(std::span<const Ray> rays, std::span<HitList> out) const;

  /// The full point for entry i of a hit list made by this surface (a SmurfSet also takes
  /// its members' lists and answers with the member's point). Throws InvalidArgument when i
  /// is out of range or the list was made by another surface (naming both).
  SmurfPoint point(const HitList& hits, std::size_t i) const;

  /// The point of this surface at `position`, found another way than by this surface's ray
  /// casts (a vertex of your own mesh of it, a point from another algorithm): the surface
  /// point nearest to `position` near it, with normal and curvature as for a hit. Empty when
  /// no surface point lies within `tolerance` (world units) of `position`. The default
  /// tolerance is 1e-6 of the bounds' diagonal. Throws InvalidArgument for a non-finite
  /// position or a tolerance that is not finite and > 0.
  std::optional<SmurfPoint> pointAt(const Vec3& position) const;
  std::optional<SmurfPoint> pointAt(const Vec3& position, double tolerance) const;

  /// Surface-curve traversal (SMURF paper, Sect. 3.1). The plane through `from` spanned by
  /// its normal and `direction` cuts the surface in a curve; the result is the point on
  /// that curve at curve length `distance` from `from`, on the side most aligned with
  /// `direction`. Empty when the curve ends first (the surface's domain or box ends, a
  /// mesh boundary), `direction` is parallel to the normal, or the normal at `from` is
  /// undefined. distance >= 0.
  ///
  /// `tolerance` is the error accepted per unit of curve length where the family integrates
  /// the curve (implicit and parametric AnaSmurfs, IsoSmurfs: adaptive RK4 with step
  /// doubling, the local error of each step at most tolerance times its length), so the end
  /// lies within about tolerance * distance of the exact point, plus rounding; every point
  /// of the integration is brought back onto the surface either way. Meshes and stream
  /// surfaces walk their faces exactly and ignore it. Line art's strokes step at 1e-5,
  /// eight times faster on a CT iso-surface than at the default.
  ///
  /// Throws InvalidArgument for a point this surface does not own (naming both surfaces), a
  /// non-finite or zero direction, a bad distance, or a tolerance that is not finite and > 0.
  static constexpr double kStepTolerance = 1e-9;
  std::optional<SmurfPoint> step(const SmurfPoint& from, const Vec3& direction, double distance,
                                 double tolerance = kStepTolerance) const;

  /// A box holding the whole surface (finite).
  virtual Bounds bounds() const = 0;

  /// True when points made by `surface` may be passed to this surface's step() and its
  /// lists to point(): itself, and for a SmurfSet also its members.
  virtual bool owns(const Smurf& surface) const { return &surface == this; }

  // --- capabilities that algorithms on any surface ask for ------------------------------
  /// True for a surface with a parameterisation of its own: a parametric AnaSmurf (u, v), a
  /// StreamSmurf (seed parameter s, time t).
  virtual bool hasParameterisation() const { return false; }
  /// About `count` points from the surface's own parameterisation, one per cell of a
  /// jittered sqrt(count) x sqrt(count) grid over its parameter domain (fewer where it has
  /// holes); the same `seed` gives the same points. Throws InvalidArgument for a surface
  /// without one (hasParameterisation() false).
  virtual std::vector<SmurfPoint> parameterGrid(std::size_t count, std::uint64_t seed = 1) const;
  /// The parameters of a point of this surface in its own parameterisation; empty for a
  /// surface without one. Throws InvalidArgument for a point of another surface.
  std::optional<std::array<double, 2>> parametersOf(const SmurfPoint& p) const;
  /// The triangle mesh behind this surface when it is one (lineArt takes its mesh path
  /// then), else null.
  virtual const PolySmurf* asMesh() const { return nullptr; }
  /// The curvature of this surface at a coarser scale, as a function of its points: at each
  /// point, the principal curvatures and directions of the surface smoothed by a Gaussian of
  /// standard deviation `scale` (world length), the directions brought into the point's own
  /// tangent plane. For algorithms that follow the shape rather than its detail (line art
  /// draws along it). IsoSmurf on sampled data takes it from the derivatives of its volume
  /// blurred by that Gaussian (Kindlmann et al. 2003), blurred once here; the points stay
  /// where the surface's own reconstruction puts them. Empty where a family has nothing
  /// coarser than its own curvature (analytic surfaces, stream surfaces, sparse volumes; a
  /// mesh smooths its vertex field with smoothCurvature; a SmurfSet has its members'), and
  /// for scale 0. The field may be called from any number of threads and keeps what it needs
  /// alive. Throws InvalidArgument for a negative or non-finite scale.
  CurvatureField curvatureAtScale(double scale) const;

 protected:
  /// The first argument of the families' constructors: only their factories (and surfaces
  /// of your own, derived from Smurf) can make one, so every surface lives in a shared_ptr.
  struct Key {
    explicit Key() = default;
  };
  /// Shared ownership of this surface; throws InvalidArgument when it is not owned by a
  /// std::shared_ptr (a surface of one's own made on the stack).
  std::shared_ptr<const Smurf> self() const;
  /// A point of this surface found by `ray` (its position ray.at(hit.t) unless the family
  /// refines it).
  SmurfPoint makePoint(const Ray& ray, const Hit& hit) const { return SmurfPoint(self(), ray, hit); }
  /// A point of this surface at a known position (the result of a projection).
  SmurfPoint makePoint(const Vec3& position, const Hit& hit) const {
    return SmurfPoint(self(), position, hit);
  }
  /// A point of this surface derived from `source` (a step from it): it shares the source's
  /// ownership (its SurfaceLease, or a SmurfSet's), so a worker thread's walk never counts
  /// on the surface's own control block.
  SmurfPoint makePoint(const SmurfPoint& source, const Vec3& position, const Hit& hit) const {
    return SmurfPoint(std::shared_ptr<const Smurf>(source.surface_, this), position, hit);
  }

  /// pointAt with a validated position and tolerance. The default works through the
  /// surface's own hit lists: short rays through `position` along the three axes find
  /// surface points nearby, then rays along the nearest one's normal walk to the foot point
  /// (exact for a plane, to rounding for a surface smooth at the scale of the tolerance).
  virtual std::optional<SmurfPoint> nearestPoint(const Vec3& position, double tolerance) const;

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
  /// curvatureAtScale for a scale > 0; the default has nothing coarser (empty).
  virtual CurvatureField scaledCurvature(double scale) const;
  /// step() with validated arguments: `tangent` is the unit projection of the direction
  /// onto the tangent plane at `from`, distance > 0, tolerance finite and > 0.
  virtual std::optional<SmurfPoint> stepAlong(const SmurfPoint& from, const Vec3& tangent,
                                              double distance, double tolerance) const = 0;

  // Forwarding for composite surfaces (SmurfSet): the protected hooks of another surface.
  static void evaluateOn(const Smurf& s, const SmurfPoint& p, Quantities wanted) {
    s.evaluate(p, wanted);
  }
  static std::optional<SmurfPoint> stepAlongOn(const Smurf& s, const SmurfPoint& from,
                                               const Vec3& tangent, double distance, double tolerance) {
    return s.stepAlong(from, tangent, distance, tolerance);
  }
  static void intersectAllOn(const Smurf& s, const Ray& ray, std::vector<Hit>& out) {
    s.intersectAll(ray, out);
  }
  static std::optional<Hit> intersectFirstOn(const Smurf& s, const Ray& ray) {
    return s.intersectFirst(ray);
  }

  // Accessors through which families fill a point's caches.
  /// The family's own per-point record `Data` (a trivially copyable struct of at most 128
  /// bytes, zero-initialised when the point is made). Only the surface that made the point
  /// reads it, so the type is always the family's.
  template <class Data>
  static Data& pointData(const SmurfPoint& p) {
    static_assert(std::is_trivially_copyable_v<Data> && std::is_trivially_default_constructible_v<Data>,
                  "per-point records are plain data");
    static_assert(sizeof(Data) <= SmurfPoint::kDataBytes && alignof(Data) <= 8,
                  "per-point record too large for SmurfPoint");
    return *std::launder(reinterpret_cast<Data*>(p.data_));
  }
  /// The ray that found the point at its parameter t (the position of a ray-cast point).
  static Vec3 rayPoint(const SmurfPoint& p) { return p.origin_ + p.rayT_ * p.direction_; }
  static void setPosition(const SmurfPoint& p, const Vec3& x) {
    p.position_ = x;
    p.ready_ |= Quantity::Position;
  }
  /// A unit normal, or NaNs for an undefined one (normalDefined() false).
  static void setNormal(const SmurfPoint& p, const Vec3& n);
  static void setUndefinedNormal(const SmurfPoint& p);
  static void setCurvature(const SmurfPoint& p, const Curvature& c);

 private:
  friend class SmurfPoint;
  friend class SurfaceLease;
  // The queries, with the ownership their results share: `owner`, or the surface's own when
  // null (taken only when there is something to own).
  // The reference a new point or hit list holds: the lease's `owner`, or self() without one.
  std::shared_ptr<const Smurf> ownerOrSelf(const std::shared_ptr<const Smurf>* owner) const {
    if (owner) return *owner;
    return self();
  }
  HitList hitListOwnedBy(const Ray& ray, const std::shared_ptr<const Smurf>* owner) const;
  std::optional<SmurfPoint> firstHitOwnedBy(const Ray& ray, const std::shared_ptr<const Smurf>* owner) const;
  void firstHitsOwnedBy(std::span<const Ray> rays, std::span<std::optional<SmurfPoint>> out,
                        const std::shared_ptr<const Smurf>* owner) const;
  void hitListsOwnedBy(std::span<const Ray> rays, std::span<HitList> out,
                       const std::shared_ptr<const Smurf>* owner) const;
  // A ray whose numbers are not ordinary for the surface's box (a far origin, a tiny or huge
  // direction, an open start: detail::ordinaryRay) is cast on a copy near the box, and its
  // hits are reported on the caller's ray.
  HitList framedHitList(const Ray& ray, const std::shared_ptr<const Smurf>* owner) const;
  std::optional<SmurfPoint> framedFirstHit(const Ray& ray, const std::shared_ptr<const Smurf>* owner) const;
  // bounds() as the queries frame rays against it, taken on first use (every query asks: after
  // the first, one atomic load, not std::call_once's slower path).
  const detail::RayBox& rayBox() const {
    if (const detail::RayBox* box = rayBoxReady_.load(std::memory_order_acquire)) return *box;
    return makeRayBox();
  }
  const detail::RayBox& makeRayBox() const;  // the first call: bounds() once
  mutable std::atomic<const detail::RayBox*> rayBoxReady_{nullptr};
  mutable std::once_flag rayBoxOnce_;
  struct RayBoxDeleter {  // out of line: RayBox is internal
    void operator()(const detail::RayBox* box) const;
  };
  mutable std::unique_ptr<const detail::RayBox, RayBoxDeleter> rayBox_;
};

/// A share of a surface for one worker thread's loop of queries. Its points and hit lists keep
/// the surface alive, as those of the surface's own queries do, but they count their
/// references on the lease's own control block instead of the surface's: threads that each
/// hold their own lease never contend for one cache line. (Two threads making points of one
/// surface directly cost 159 ns a point each instead of 11 on this project's 2-core host:
/// docs/benchmarks.md.) The library's parallel loops (render, lineArt, outlineStrokes) use
/// one lease per thread; make one per thread or task in your own, not one per query.
///
/// A lease is as safe as the surface: it keeps the surface alive itself, and its queries
/// answer exactly as the surface's do. Copies share the lease's count; use one per thread.
class SurfaceLease {
 public:
  /// Throws InvalidArgument when the surface is not owned by a std::shared_ptr.
  explicit SurfaceLease(const Smurf& surface);
  const Smurf& surface() const { return *share_; }
  /// Smurf::hitList through the lease.
  HitList hitList(const Ray& ray) const { return share_->hitListOwnedBy(ray, &share_); }
  /// Smurf::firstHit through the lease.
  std::optional<SmurfPoint> firstHit(const Ray& ray) const { return share_->firstHitOwnedBy(ray, &share_); }
  /// Smurf::firstHits through the lease.
  void firstHits(std::span<const Ray> rays, std::span<std::optional<SmurfPoint>> out) const {
    share_->firstHitsOwnedBy(rays, out, &share_);
  }
  /// Smurf::hitLists through the lease.
  void hitLists(std::span<const Ray> rays, std::span<HitList> out) const { share_->hitListsOwnedBy(rays, out, &share_); }

 private:
  std::shared_ptr<const Smurf> share_;  // aliases a private holder of the surface's shared_ptr
};

}  // namespace smurf

#pragma once
/// @file
/// StreamSmurf: the stream surface of a seed curve in a flow (SMURF cases 3 and 4).

#include <array>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <utility>
#include <vector>

#include "smurf/core/smurf.h"
#include "smurf/mesh/poly_smurf.h"
#include "smurf/stream/stream_surface.h"

namespace smurf {

namespace detail {
class FlowPatches;
}

struct StreamSmurfOptions {
  StreamSurfaceOptions surface;
  /// Refine every hit from the pre-integrated mesh onto the true surface: Newton's method on
  /// x(s, t) = ray(lambda). On an analytic field x(s, t) and dx/ds come from strips of
  /// streamlines integrated once (Dormand-Prince, kept step by step): the polynomial in s
  /// through 3, 5 or 9 streamlines at Chebyshev points, each interpolated in t between its
  /// steps (quintic Hermite), checked against two more streamlines and halved where they
  /// disagree by more than the integration's tolerance; built lazily, the same on any number of
  /// threads. A normal takes dx/ds from a strip only where the checks held it to 2e-9 relative.
  /// Where no strip answers, and on sampled fields (smooth only inside their cells), x(s, t) is
  /// integrated from the seed curve for each point, with dx/ds by one-sided differences in s,
  /// and the normal v x dx/ds and the search for the ray's distance to the surface take dx/ds
  /// from the flow map's derivative (advectWithDerivative). Where
  /// Newton does not converge near the mesh hit, and
  /// around every hit of a grazing ray (within about 6 degrees of the tangent plane), the
  /// ray's signed distance to the surface is searched for sign changes and for dips that cross
  /// (two crossings closer than the samples) over a few face diameters: a mesh hit may become
  /// two true crossings, or none where only the mesh's chords cross. Crossings where the ray
  /// meets no face (the surface bulges out of the flat faces between the vertices) are found
  /// through a shell around the mesh, its vertices moved out and in along the normals by twice
  /// the estimated gap (edge length times the normals' angle over 8), built on the first
  /// refined query. StreamSmurf::isRefined tells the rare hit that could not be placed (kept
  /// as the mesh hit). Off: hits, normals and (s, t) are the mesh's.
  bool refineHits = true;
  /// Mesh curvature estimator of the pre-integrated surface (curvature is the mesh's).
  CurvatureMethod curvature = CurvatureMethod::Jet;
};

/// A stream surface: pre-integrated into a watertight mesh (buildStreamSurface) that is ray
/// cast with Embree (PolySmurf), each hit optionally refined onto the surface the flow
/// really sweeps. Inside/outside has no meaning for an open surface: the normal is
/// v x dx/ds (the flow direction crossed with the time-line tangent), and the mesh is wound
/// to match. With refineHits, dx/ds comes from the strips (analytic fields, where checked) or the
/// flow map's derivative, whose error the integration does not control but which stays about
/// the position's: at the default tolerance the sine of the normals' angle to the exact ones
/// stays under 1e-8 on the analytic ABC flow and under 5e-8 on the same flow sampled at 64^3
/// (stream_surface_bench).
///
/// Hit.primitive is the mesh face the ray met, (Hit.u, Hit.v) = (s, t) are the seed
/// parameter and the time of the point (refined, or interpolated on the face).
/// Curvature: the mesh estimator's, interpolated at the point. step(): along the
/// pre-integrated mesh (PolySmurf's walk).
class StreamSmurf : public Smurf {
 public:
  static std::shared_ptr<StreamSmurf> create(std::shared_ptr<const VectVolData> field, SeedCurve seed,
                                             const StreamSmurfOptions& options = {});
  /// Use create(); the Key keeps every StreamSmurf in a shared_ptr.
  StreamSmurf(Key, std::shared_ptr<const VectVolData> field, SeedCurve seed, const StreamSmurfOptions& options);
  ~StreamSmurf() override;
  std::string describe() const override { return "StreamSmurf"; }

  Bounds bounds() const override;
  const VectVolData& field() const { return *field_; }
  const StreamSurface& surface() const { return surface_; }
  /// The pre-integrated mesh as a surface of its own.
  const PolySmurf& mesh() const { return *mesh_; }
  /// The true surface point of seed parameter s at time t: the seed curve's point at s
  /// integrated for t (empty where that streamline stops earlier).
  std::optional<Vec3> pointAt(double s, double t) const;
  /// The full point (normal, curvature, step) of seed parameter s at time t: pointAt(s, t)
  /// tied to the pre-integrated mesh's face there; empty where that streamline stops
  /// earlier or the mesh does not cover the point (a tear).
  std::optional<SmurfPoint> pointAtParameters(double s, double t) const;
  /// About `count` points of the surface from its own parameterisation: a jittered grid of
  /// sqrt(count) x sqrt(count) cells over s in [0, 1] and t in [0, maxTime], one point per
  /// cell (fewer where pointAtParameters is empty); the same `seed` gives the same points.
  std::vector<SmurfPoint> parameterGrid(std::size_t count, std::uint64_t seed = 1) const override;
  bool hasParameterisation() const override { return true; }
  /// Whether a point lies on the true surface at its (s, t) (to 1e-8 of the field's
  /// diagonal): every hit is, with refineHits on, except a mesh hit that Newton's method and
  /// the search along the ray could not place (a streamline that stops on the way).
  bool isRefined(const SmurfPoint& p) const;
  /// (s, t) of a point of this surface.
  std::pair<double, double> parameters(const SmurfPoint& p) const { return {p.hit().u, p.hit().v}; }

  /// The point `length` further along the flow (negative: against it) on the true surface:
  /// the streamline through `from`, integrated by arc length. Empty where the streamline
  /// stops first or leaves the surface's time range [0, maxTime].
  std::optional<SmurfPoint> stepAlongFlow(const SmurfPoint& from, double length) const;
  /// The point on the same time line (same t) whose seed parameter is found by bisection on
  /// s so that its distance from `from` is |length| (towards larger s for length > 0): the
  /// arc length along the time line for steps short against its radius of curvature. Empty
  /// past the seed curve's ends or where a streamline stops before t.
  std::optional<SmurfPoint> stepAlongTimeLine(const SmurfPoint& from, double length) const;

  /// The SMURF paper's lazy single-ray query (its Fig. 3), without the pre-integrated mesh's
  /// help in finding the hit: `samples` points of the ray inside the domain are integrated
  /// backwards for maxTime (the ray's back-stream-surface), the places where they come
  /// closest to the seed curve start Newton's method on x(s, t) = ray(lambda), and the
  /// nearest solution is the hit. Costs `samples` streamlines per ray; a hit between samples
  /// whose distance minimum is not resolved can be missed.
  std::optional<SmurfPoint> lazyFirstHit(const Ray& ray, int samples = 256) const;

 protected:
  void intersectAll(const Ray& ray, std::vector<Hit>& out) const override;
  std::optional<Hit> intersectFirst(const Ray& ray) const override;
  void evaluate(const SmurfPoint& p, Quantities wanted) const override;
  std::optional<SmurfPoint> stepAlong(const SmurfPoint& from, const Vec3& tangent,
                                      double distance, double tolerance) const override;

 private:
  Hit interpolated(const Hit& meshHit) const;  // (s, t) blended on the face
  // `source`: the point this one is a step from (its ownership is shared), or null.
  std::optional<SmurfPoint> pointOnSurface(const Vec3& x, const Vec3& dxds, double s, double t,
                                           const SmurfPoint* source = nullptr) const;
  std::optional<Vec3> trueNormal(const Vec3& x, const Vec3& dxds) const;
  std::optional<std::array<double, 3>> solveOnSurface(const Ray& ray, double s, double t, double lambda) const;
  std::optional<std::array<double, 3>> project(const Vec3& y, double s, double t) const;
  std::optional<Hit> crossingBetween(const Ray& ray, const Hit& meshHit, double a, std::array<double, 3> pa, double b,
                                     std::array<double, 3> pb) const;
  using Windows = std::vector<std::pair<double, double>>;  // parts of a ray already searched
  bool crossingsNear(const Ray& ray, const Hit& guess, double reach, Windows& searched, std::vector<Hit>& out) const;
  double searchReach(const Hit& near) const;
  struct RaySample {
    double lambda;                // ray parameter
    std::array<double, 3> p;      // project(): s, t, signed distance
  };
  void crossingsInDip(const Ray& ray, const Hit& meshHit, RaySample a, RaySample b, RaySample c,
                      std::vector<Hit>& out) const;
  // The shell around the mesh (built on first use) and the crossings of rays that pass
  // through it where no mesh hit is near (see nearMisses in the .cpp).
  const PolySmurf& shell() const;
  void nearMisses(const Ray& ray, Windows& searched, std::vector<Hit>& out) const;
  double faceDiameter(std::uint32_t face) const;
  void fromMesh(const Ray& ray, const Hit& meshHit, Windows& searched, std::vector<Hit>& out) const;
  void dropDuplicates(const Ray& ray, std::vector<Hit>& hits, std::size_t from) const;
  struct PointTangent {
    Vec3 x, dxds;
  };
  std::optional<PointTangent> pointAndTangent(double s, double t) const;  // x(s, t), dx/ds
  std::optional<PointTangent> patchPoint(double s, double t) const;       // the same, for refining

  std::shared_ptr<const VectVolData> field_;
  SeedCurve seed_;
  StreamSmurfOptions options_;
  StreamSurface surface_;
  std::shared_ptr<PolySmurf> mesh_;
  mutable std::once_flag shellOnce_;
  mutable std::shared_ptr<PolySmurf> shell_;
  mutable std::vector<std::uint32_t> shellFace_;  // the mesh face each shell face lies over
  mutable std::vector<double> shellGap_;          // the shell's offset at each mesh vertex
  mutable double maxFaceDiameter_ = 0.0;
  // x(s, t) and dx/ds from strips of pre-integrated streamlines (analytic fields, refineHits).
  std::unique_ptr<detail::FlowPatches> patches_;
};

/// A surface with a mesh as PolyData with its per-vertex curvature (curvaturePolyData: Normals,
/// k1, k2, mean, gaussian, d1, d2, defined, boundary): a PolySmurf, or a StreamSmurf's
/// pre-integrated mesh with its s and t as well. What `smurf export` writes. InvalidArgument
/// for surfaces without a mesh (analytic and iso-surfaces, sets).
PolyData surfacePolyData(const Smurf& surface);

}  // namespace smurf

// Stream surfaces as Smurfs (see stream_smurf.h).

#include "smurf/stream/stream_smurf.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "../core/random.h"
#include "../mesh/chord_gap.h"
#include "flow_patches.h"
#include "smurf/core/error.h"

namespace smurf {

namespace {
// The step in s of the differences that give dx/ds.
constexpr double kTangentStep = 1e-5;
}  // namespace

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
  // A refined hit costs more than a hundred traversals: the BVH that builds fastest.
  if (options_.refineHits) po.bvhQuality = BvhQuality::Low;
  mesh_ = PolySmurf::fromMesh(surface_.mesh, "stream surface of '" + field_->name() + "'", po);
  // Validation may drop degenerate triangles but never reorders vertices: (s, t) stay valid.
  if (mesh_->mesh().positions.size() != surface_.s.size()) {
    throw Error("StreamSmurf: the mesh's vertices changed in validation");
  }
  // Sampled fields are smooth only inside their cells: x(s, t) has kinks in s that no
  // polynomial strip follows to the tolerance.
  if (options_.refineHits && !field_->asSampled()) {
    patches_ = std::make_unique<detail::FlowPatches>(*field_, seed_.at, options_.surface.maxTime,
                                                     options_.surface.integration);
  }
}

StreamSmurf::~StreamSmurf() = default;

Bounds StreamSmurf::bounds() const { return mesh_->bounds(); }

std::optional<Vec3> StreamSmurf::pointAt(double s, double t) const {
  const Vec3 x0 = seed_.at(std::clamp(s, 0.0, 1.0));
  if (!field_->contains(x0)) return std::nullopt;
  const FlowEnd e = advect(*field_, x0, t, options_.surface.integration);
  if (e.stop != StopReason::Time) return std::nullopt;
  return e.position;
}

// x(s, t) and dx/ds from one integration: the seed curve's tangent (a central difference of the
// curve; at its ends a one-sided one of second order) carried along by the flow map's
// derivative. x is pointAt's to the bit. On analytic fields dx/ds is about as accurate,
// relative, as the position, and costs 2.1-2.6 streamlines (stream_surface_bench). A central
// difference of two streamlines costs 2 but is of first order at the seed curve's ends, and on
// sampled fields its end points' errors do not cancel (the adaptive steps straddle the cells'
// kinks differently): the bench's normal table had it 5x worse there, and slower.
std::optional<StreamSmurf::PointTangent> StreamSmurf::pointAndTangent(double s, double t) const {
  s = std::clamp(s, 0.0, 1.0);
  const Vec3 x0 = seed_.at(s);
  if (!field_->contains(x0)) return std::nullopt;
  const double h = kTangentStep;
  const Vec3 w0 = s < h         ? (4.0 * seed_.at(s + h) - 3.0 * seed_.at(s) - seed_.at(s + 2 * h)) / (2 * h)
                  : s > 1.0 - h ? (3.0 * seed_.at(s) - 4.0 * seed_.at(s - h) + seed_.at(s - 2 * h)) / (2 * h)
                                : (seed_.at(s + h) - seed_.at(s - h)) / (2 * h);
  const FlowEndDerivative e = advectWithDerivative(*field_, x0, w0, t, options_.surface.integration);
  if (e.end.stop != StopReason::Time) return std::nullopt;
  return PointTangent{e.end.position, e.derivative};
}

// x(s, t) and dx/ds for refining hits: from the patches where they answer (to the integration's
// tolerance, FlowPatches::kValueTolerance, without integrating), else pointAndTangent's.
std::optional<StreamSmurf::PointTangent> StreamSmurf::patchPoint(double s, double t) const {
  if (patches_) {
    if (const auto p = patches_->at(std::clamp(s, 0.0, 1.0), t)) return PointTangent{p->x, p->dxds};
    // No strip answers mostly where the streamline stops before t: a plain integration (half
    // the cost) finds that out first.
    if (!pointAt(s, t)) return std::nullopt;
  }
  return pointAndTangent(s, t);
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
// or the ray's interval, or does not converge. x(s, t) and dx/ds come from the patches where
// they answer. Elsewhere x(s, t) is a streamline integrated from the seed, the whole cost: dx/ds
// is then a one-sided difference from x (one more integration), kept while the residual falls
// at least tenfold a step (the first step from a mesh hit moves s by about a thousandth, so the
// kept dx/ds costs a factor of about 1e-3 a step). The answer is the residual's, whatever dx/ds
// was.
std::optional<std::array<double, 3>> StreamSmurf::solveOnSurface(const Ray& ray, double s, double t,
                                                                 double lambda) const {
  const double scale = field_->bounds().diagonal();
  std::optional<Vec3> xs;
  double lastResidual = std::numeric_limits<double>::infinity();
  for (int iter = 0; iter < 12; ++iter) {
    const auto patch = patches_ ? patches_->at(s, t) : std::nullopt;
    const auto x = patch ? std::optional<Vec3>(patch->x) : pointAt(s, t);
    if (!x) return std::nullopt;
    const Vec3 f = *x - ray.at(lambda);
    const double residual = glm::length(f);
    if (residual < 1e-11 * scale) {
      if (!(lambda > ray.tMin && lambda < ray.tMax)) return std::nullopt;
      return std::array<double, 3>{s, t, lambda};
    }
    if (patch) {
      xs = patch->dxds;
    } else if (!xs || !(residual < 0.1 * lastResidual)) {
      const double h = s + kTangentStep <= 1.0 ? kTangentStep : -kTangentStep;
      const auto xh = pointAt(s + h, t);
      if (!xh) return std::nullopt;
      xs = (*xh - *x) / h;
    }
    lastResidual = residual;
    const auto v = field_->value(*x);
    if (!v) return std::nullopt;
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

// The surface point nearest y, by Gauss-Newton on (s, t) from a guess, kept inside the
// parameter range: (s, t, signed distance of y along the normal v x dx/ds). Empty where a
// streamline stops, or where the nearest point of the patch lies on its edge with y off to the
// side (beyond the surface's edge there is no signed distance to cross).
std::optional<std::array<double, 3>> StreamSmurf::project(const Vec3& y, double s, double t) const {
  const double scale = field_->bounds().diagonal();
  const double tMax = options_.surface.maxTime;
  for (int iter = 0; iter < 16; ++iter) {
    const auto p = patchPoint(s, t);
    if (!p) return std::nullopt;
    const Vec3 &x = p->x, &xs = p->dxds;
    const auto flow = field_->value(x);
    if (!flow) return std::nullopt;
    const Vec3& v = *flow;
    const Vec3 r = y - x;
    const double a = glm::dot(xs, xs), b = glm::dot(xs, v), c = glm::dot(v, v);
    const double e = glm::dot(xs, r), f = glm::dot(v, r), det = a * c - b * b;
    if (!(det > 0.0)) return std::nullopt;
    const double ds = (c * e - b * f) / det, dt = (a * f - b * e) / det;
    const double s1 = std::clamp(s + ds, 0.0, 1.0), t1 = std::clamp(t + dt, 0.0, tMax);
    const double moved = glm::length((s1 - s) * xs + (t1 - t) * v);
    s = s1;
    t = t1;
    // Converged when the step is under 1e-10 of the diagonal. The distance along the normal
    // is off by the square of the foot point's error (times the curvature), so a tighter stop
    // buys nothing for the signs and distances the searches use (1e-12 took 10% more time on
    // grazing rays, for the same crossings); it stays ten times below the edge test's 1e-9, which
    // a converged step's tangential residual (about the step) must pass.
    if (moved < 1e-10 * scale) {
      const Vec3 n = glm::cross(v, xs);
      if (!(glm::length(n) > 0.0)) return std::nullopt;
      const Vec3 nn = glm::normalize(n);
      const double d = glm::dot(r, nn);
      // On the patch's edge, y must still lie along the normal (no tangential residual).
      if (glm::length(r - d * nn) > 1e-9 * scale) return std::nullopt;
      return std::array<double, 3>{s, t, d};
    }
  }
  return std::nullopt;
}

// The crossing of the ray with the surface between ray parameters a and b where the signed
// distance (project) changes sign: false position (Illinois) on the distance, each projection
// started from the last, then Newton's method on x(s, t) = ray(lambda) to polish.
std::optional<Hit> StreamSmurf::crossingBetween(const Ray& ray, const Hit& mh, double a, std::array<double, 3> pa,
                                                double b, std::array<double, 3> pb) const {
  const double scale = field_->bounds().diagonal();
  int side = 0;
  for (int iter = 0; iter < 60; ++iter) {
    double m = (a * pb[2] - b * pa[2]) / (pb[2] - pa[2]);
    if (!(m > a && m < b)) m = 0.5 * (a + b);
    const auto pm = project(ray.at(m), pa[0], pa[1]);
    if (!pm) return std::nullopt;
    if (std::fabs((*pm)[2]) < 1e-11 * scale || b - a < 1e-14 * std::max(1.0, std::fabs(m))) {
      Hit h = mh;
      const auto r = solveOnSurface(ray, (*pm)[0], (*pm)[1], m);
      const bool polished = r && std::fabs((*r)[2] - m) <= b - a;
      // A sign change that is a jump of the distance (the projection moved to another sheet)
      // is no crossing.
      if (!polished && !(std::fabs((*pm)[2]) < 1e-9 * scale)) return std::nullopt;
      h.u = polished ? (*r)[0] : (*pm)[0];
      h.v = polished ? (*r)[1] : (*pm)[1];
      h.t = polished ? (*r)[2] : m;
      return h;
    }
    if (((*pm)[2] < 0.0) == (pa[2] < 0.0)) {
      a = m;
      pa = *pm;
      if (side == -1) pb[2] *= 0.5;
      side = -1;
    } else {
      b = m;
      pb = *pm;
      if (side == 1) pa[2] *= 0.5;
      side = 1;
    }
  }
  return std::nullopt;
}

// The crossings of the true surface with the ray near a hit: a mesh hit where Newton's method
// does not converge (grazing rays: the mesh's chords put the hit far along the ray from the
// true one, or the mesh crosses where the surface does not), a refined grazing hit (a second
// crossing nearby), a pass through the shell. The signed distance of ray points to the surface
// is sampled at half a face diameter from the hit outwards, four diameters either way, or
// until the distance exceeds `reach` (farther crossings are not near this hit: the mesh or the
// shell sees them). Each sign change gives a crossing; so does a dip of the distance towards
// zero between samples of one sign that turns out to cross (two crossings closer than the
// samples). The part of the ray searched goes to `searched`. False when no ray point could be
// placed at all.
bool StreamSmurf::crossingsNear(const Ray& ray, const Hit& guess, double reach, Windows& searched,
                                std::vector<Hit>& out) const {
  const double L = faceDiameter(guess.primitive) / glm::length(ray.direction);
  const double lo = std::max(ray.tMin, guess.t - 4.0 * L), hi = std::min(ray.tMax, guess.t + 4.0 * L);
  const double centre = std::clamp(guess.t, lo, hi), step = 0.5 * L;
  struct Sample {
    double lambda;
    std::optional<std::array<double, 3>> p;
  };
  bool placed = false;
  // Outwards from the centre at half steps (no sample falls on the crossing at the centre, a
  // refined hit's, whose sign would be noise), ending at the window's end.
  auto walk = [&](double dir) {
    std::vector<Sample> w;
    // Eight half-diameter steps reach the window's end; the bound keeps a step too small to
    // move lambda (rounding) from looping for ever.
    for (int k = 0; k < 16; ++k) {
      const double lambda = std::clamp(centre + dir * (k + 0.5) * step, lo, hi);
      const auto& prev = w.empty() ? std::nullopt : w.back().p;
      auto cur = project(ray.at(lambda), prev ? (*prev)[0] : guess.u, prev ? (*prev)[1] : guess.v);
      if (!cur) cur = project(ray.at(lambda), guess.u, guess.v);
      placed = placed || cur;
      w.push_back({lambda, cur});
      if (lambda == lo || lambda == hi || (cur && std::fabs((*cur)[2]) > reach)) return w;
    }
    return w;
  };
  std::vector<Sample> line = walk(-1.0);
  std::reverse(line.begin(), line.end());
  for (const Sample& x : walk(1.0)) line.push_back(x);
  searched.emplace_back(line.front().lambda, line.back().lambda);
  // Where the ray leaves the part of space that projects onto the surface (past its edge), the
  // last point that does, by bisection: a crossing near the edge lies before it.
  for (std::size_t k = 1; k < line.size(); ++k) {
    if (bool(line[k - 1].p) == bool(line[k].p)) continue;
    Sample in = line[k - 1].p ? line[k - 1] : line[k];
    double outside = line[k - 1].p ? line[k].lambda : line[k - 1].lambda;
    for (int i = 0; i < 12; ++i) {
      const double mid = 0.5 * (in.lambda + outside);
      if (const auto q = project(ray.at(mid), (*in.p)[0], (*in.p)[1])) in = {mid, q};
      else outside = mid;
    }
    line.insert(line.begin() + std::ptrdiff_t(k), in);
    ++k;
  }
  auto sign = [](const std::array<double, 3>& p) { return p[2] < 0.0; };
  for (std::size_t k = 1; k < line.size(); ++k) {
    const auto &a = line[k - 1], &b = line[k];
    if (a.p && b.p && sign(*a.p) != sign(*b.p)) {
      if (const auto h = crossingBetween(ray, guess, a.lambda, *a.p, b.lambda, *b.p)) out.push_back(*h);
    }
  }
  for (std::size_t k = 1; k + 1 < line.size(); ++k) {
    const auto &a = line[k - 1], &b = line[k], &c = line[k + 1];
    if (!a.p || !b.p || !c.p || sign(*a.p) != sign(*b.p) || sign(*b.p) != sign(*c.p)) continue;
    if (std::fabs((*b.p)[2]) <= std::fabs((*a.p)[2]) && std::fabs((*b.p)[2]) <= std::fabs((*c.p)[2])) {
      crossingsInDip(ray, guess, {a.lambda, *a.p}, {b.lambda, *b.p}, {c.lambda, *c.p}, out);
    }
  }
  return placed;
}

// Between three ray points whose signed distances have one sign and dip in the middle: the
// least distance by successive parabolas through the three (the bracket kept around the
// least); where a point of the other sign turns up, the two crossings on either side of it.
void StreamSmurf::crossingsInDip(const Ray& ray, const Hit& mh, RaySample a, RaySample b, RaySample c,
                                 std::vector<Hit>& out) const {
  const double scale = field_->bounds().diagonal();
  const bool side = b.p[2] < 0.0;
  for (int iter = 0; iter < 24 && c.lambda - a.lambda > 1e-12 * std::max(1.0, std::fabs(b.lambda)); ++iter) {
    const double fa = std::fabs(a.p[2]), fb = std::fabs(b.p[2]), fc = std::fabs(c.p[2]);
    if (fb < 1e-11 * scale) return;  // touches the surface: a tangent ray, no crossing
    // The vertex of the parabola through (a, fa), (b, fb), (c, fc); the middle of the larger
    // half where it is not strictly inside.
    const double p = (b.lambda - a.lambda) * (fb - fc), q = (b.lambda - c.lambda) * (fb - fa);
    const double den = 2.0 * (p - q);
    double x = den != 0.0 ? b.lambda - ((b.lambda - a.lambda) * p - (b.lambda - c.lambda) * q) / den : b.lambda;
    if (!(x > a.lambda && x < c.lambda) || x == b.lambda) {
      x = b.lambda - a.lambda > c.lambda - b.lambda ? 0.5 * (a.lambda + b.lambda) : 0.5 * (b.lambda + c.lambda);
    }
    const auto px = project(ray.at(x), b.p[0], b.p[1]);
    if (!px) return;
    const RaySample m{x, *px};
    if (((*px)[2] < 0.0) != side) {  // the dip crosses: a crossing on either side of m
      if (const auto h = crossingBetween(ray, mh, a.lambda, a.p, m.lambda, m.p)) out.push_back(*h);
      if (const auto h = crossingBetween(ray, mh, m.lambda, m.p, c.lambda, c.p)) out.push_back(*h);
      return;
    }
    const double fm = std::fabs((*px)[2]);
    if (fm < fb) {  // m is the new least: the bracket closes around it
      if (x < b.lambda) c = b;
      else a = b;
      b = m;
    } else {  // b stays the least: m becomes a bracket end
      if (x < b.lambda) a = m;
      else c = m;
    }
  }
}

double StreamSmurf::faceDiameter(std::uint32_t face) const {
  const auto& tri = mesh_->mesh().triangles[face];
  const auto& P = mesh_->mesh().positions;
  return std::max({glm::length(P[tri[0]] - P[tri[1]]), glm::length(P[tri[1]] - P[tri[2]]),
                   glm::length(P[tri[2]] - P[tri[0]])});
}

// The refined hits of one mesh hit: Newton's method from the mesh hit, or, where that does not
// converge near it, the crossings along the ray nearby (none where the true surface has none:
// the mesh crossed where the surface does not). Without refinement, or where no point of the
// ray nearby could be placed on the surface, the mesh hit (isRefined tells).
void StreamSmurf::fromMesh(const Ray& ray, const Hit& mh, Windows& searched, std::vector<Hit>& out) const {
  Hit h = interpolated(mh);
  if (!options_.refineHits) {
    out.push_back(h);
    return;
  }
  const auto r = solveOnSurface(ray, h.u, h.v, mh.t);
  // Accept only a point near the mesh hit (Newton may run off to another sheet).
  if (r && glm::length(ray.at((*r)[2]) - ray.at(mh.t)) <= 0.05 * field_->bounds().diagonal()) {
    h.u = (*r)[0];
    h.v = (*r)[1];
    h.t = (*r)[2];
    out.push_back(h);
    // A grazing ray (within about 6 degrees of the tangent plane) may cross the curved surface
    // again nearby where the mesh's chords cross once. A steeper one passes the shell within
    // a fraction of a face of the crossing.
    const Vec3 n = mesh_->faceNormal(mh.primitive);
    if (std::fabs(glm::dot(n, ray.direction)) < 0.1 * glm::length(ray.direction)) {
      crossingsNear(ray, h, searchReach(h), searched, out);
    } else {
      const double half = 0.5 * faceDiameter(h.primitive) / glm::length(ray.direction);
      searched.emplace_back(std::min(h.t, mh.t) - half, std::max(h.t, mh.t) + half);
    }
    return;
  }
  if (!crossingsNear(ray, h, std::numeric_limits<double>::infinity(), searched, out)) out.push_back(h);
}

// Refined hits of neighbouring mesh hits may find the same crossing: one of each. The same
// crossing has the same (s, t); its ray parameter is less certain on a grazing ray (an error
// of the distance divided by the sine of the angle), so the check along the ray is loose.
void StreamSmurf::dropDuplicates(const Ray& ray, std::vector<Hit>& hits, std::size_t from) const {
  std::sort(hits.begin() + std::ptrdiff_t(from), hits.end(), [](const Hit& a, const Hit& b) { return a.t < b.t; });
  const double tol = 1e-6 * field_->bounds().diagonal() / glm::length(ray.direction);
  std::size_t keep = from;
  for (std::size_t i = from; i < hits.size(); ++i) {
    if (keep > from && std::fabs(hits[i].t - hits[keep - 1].t) <= tol && std::fabs(hits[i].u - hits[keep - 1].u) <= 1e-7 &&
        std::fabs(hits[i].v - hits[keep - 1].v) <= 1e-7) {
      continue;
    }
    hits[keep++] = hits[i];
  }
  hits.resize(keep);
}

// The true surface bulges out of the mesh's flat faces between their vertices (which lie on
// it), by about h theta / 8 over an edge of length h whose vertex normals differ by theta
// (chordGap). A ray that passes through that gap crosses or grazes the surface
// without meeting the mesh. The shell is the mesh moved out and in along the vertex normals by
// twice the largest such gap of the faces around each vertex; a ray that enters it where no
// mesh hit is near is searched there as a mesh hit whose Newton's method failed is
// (crossingsNear). Built on the first refined query: create() does not pay for it.
const PolySmurf& StreamSmurf::shell() const {
  std::call_once(shellOnce_, [this] {
    const TriangleMesh& m = mesh_->mesh();
    const auto& n = mesh_->vertexNormals();
    const std::size_t nv = m.positions.size();
    std::vector<double>& gap = shellGap_;
    gap.assign(nv, 0.0);
    for (const auto& tri : m.triangles) {
      double g = 0.0;
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = tri[k], b = tri[(k + 1) % 3];
        g = std::max(g, detail::chordGap(m.positions[a], m.positions[b], n[a], n[b]));
      }
      for (std::uint32_t v : tri) gap[v] = std::max(gap[v], 2.0 * g);
    }
    // Three sheets: out, in, and the mesh itself (for passes beyond the ray's ends).
    TriangleMesh s;
    s.positions.reserve(3 * nv);
    for (double side : {1.0, -1.0, 0.0}) {
      for (std::size_t v = 0; v < nv; ++v) s.positions.push_back(m.positions[v] + side * gap[v] * n[v]);
    }
    const auto nt = m.triangles.size();
    for (std::uint32_t sheet = 0; sheet < 3; ++sheet) {
      const auto shift = static_cast<std::uint32_t>(sheet * nv);
      for (const auto& tri : m.triangles) s.triangles.push_back({tri[0] + shift, tri[1] + shift, tri[2] + shift});
    }
    PolyOptions po;
    po.orientOutward = false;
    po.bvhQuality = BvhQuality::Medium;  // only refined queries use the shell
    shell_ = PolySmurf::fromMesh(std::move(s), "shell of the stream surface of '" + field_->name() + "'", po);
    // Validation may drop faces (one squashed flat by the offsets) but keeps their order: walk
    // both lists together to tie each shell face to its mesh face.
    const auto& kept = shell_->mesh().triangles;
    shellFace_.resize(kept.size());
    std::size_t next = 0;
    for (std::size_t f = 0; f < kept.size(); ++f) {
      auto same = [&](std::size_t i) {
        const auto off = static_cast<std::uint32_t>(i / nt * nv);
        const auto& b = m.triangles[i % nt];
        return kept[f][0] == b[0] + off && kept[f][1] == b[1] + off && kept[f][2] == b[2] + off;
      };
      while (next < 3 * nt && !same(next)) ++next;
      if (next == 3 * nt) throw Error("StreamSmurf: the shell's faces changed in validation");
      shellFace_[f] = static_cast<std::uint32_t>(next++ % nt);
    }
    for (std::uint32_t f = 0; f < nt; ++f) maxFaceDiameter_ = std::max(maxFaceDiameter_, faceDiameter(f));
  });
  return *shell_;
}

// How far from the surface a crossing near the hit's face can lie and not be seen by the mesh
// or the shell: twice the shell's gap at the face's vertices.
double StreamSmurf::searchReach(const Hit& near) const {
  shell();
  const auto& tri = mesh_->mesh().triangles[near.primitive];
  return 2.0 * std::max({shellGap_[tri[0]], shellGap_[tri[1]], shellGap_[tri[2]]});
}

// Crossings of the ray where it passes through the shell away from the parts of the ray already
// searched. The shell is cast on the parts of the ray between those (most of its passes lie
// near the mesh hits, inside them: a cast over the whole ray refined and sorted them all), and
// on the ray lengthened by four face diameters either way where its ends are not searched, so
// that a ray that starts or ends inside the shell is searched too (within its own interval).
void StreamSmurf::nearMisses(const Ray& ray, Windows& searched, std::vector<Hit>& out) const {
  const PolySmurf& sh = shell();
  const double margin = 4.0 * maxFaceDiameter_ / glm::length(ray.direction);
  Windows windows = searched;
  std::sort(windows.begin(), windows.end());
  Windows gaps;  // the parts of [tMin, tMax] outside every window
  double from = ray.tMin;
  for (const auto& [a, b] : windows) {
    if (a > from) gaps.emplace_back(from, std::min(a, ray.tMax));
    from = std::max(from, b);
    if (from >= ray.tMax) break;
  }
  if (from < ray.tMax) gaps.emplace_back(from, ray.tMax);
  std::vector<Hit> passes;
  for (const auto& [a, b] : gaps) {
    Ray part = ray;
    part.tMin = a == ray.tMin ? a - margin : a;
    part.tMax = b == ray.tMax ? b + margin : b;
    passes.clear();
    intersectAllOn(sh, part, passes);
    for (Hit h : passes) {
      const double t = std::clamp(h.t, ray.tMin, ray.tMax);
      if (std::any_of(searched.begin(), searched.end(), [&](const auto& w) { return t >= w.first && t <= w.second; })) {
        continue;
      }
      h.primitive = shellFace_[h.primitive];  // same vertex order: the barycentrics carry over
      Hit near = interpolated(h);
      near.t = t;
      crossingsNear(ray, near, searchReach(near), searched, out);
    }
  }
}

void StreamSmurf::intersectAll(const Ray& ray, std::vector<Hit>& out) const {
  std::vector<Hit> mesh;
  intersectAllOn(*mesh_, ray, mesh);
  const std::size_t from = out.size();
  Windows searched;
  for (const Hit& m : mesh) fromMesh(ray, m, searched, out);
  if (!options_.refineHits) return;
  nearMisses(ray, searched, out);
  dropDuplicates(ray, out, from);
}

std::optional<Hit> StreamSmurf::intersectFirst(const Ray& ray) const {
  if (!options_.refineHits) {
    const auto m = intersectFirstOn(*mesh_, ray);
    if (!m) return std::nullopt;
    return interpolated(*m);
  }
  // The first mesh hit may refine to nothing (a crossing of the mesh's chords alone): the hits
  // in order until one refines. A crossing without a mesh hit (nearMisses) may come before it.
  std::vector<Hit> refined;
  Windows searched;
  if (const auto first = intersectFirstOn(*mesh_, ray)) {
    fromMesh(ray, *first, searched, refined);
    if (refined.empty()) {
      std::vector<Hit> mesh;
      intersectAllOn(*mesh_, ray, mesh);
      for (const Hit& m : mesh) {
        if (m.primitive == first->primitive && m.t == first->t) continue;  // tried above
        fromMesh(ray, m, searched, refined);
        if (!refined.empty()) break;
      }
    }
  }
  Ray before = ray;
  for (const Hit& h : refined) before.tMax = std::min(before.tMax, h.t);
  nearMisses(before, searched, refined);
  if (refined.empty()) return std::nullopt;
  return *std::min_element(refined.begin(), refined.end(), [](const Hit& a, const Hit& b) { return a.t < b.t; });
}

bool StreamSmurf::isRefined(const SmurfPoint& p) const {
  const auto x = pointAt(p.hit().u, p.hit().v);
  return x && glm::length(*x - p.position()) <= 1e-8 * field_->bounds().diagonal();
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
      // dx/ds from the patches where their checks held it to kTangentTolerance, else integrated.
      const auto patch = patches_ ? patches_->at(std::clamp(h.u, 0.0, 1.0), h.v) : std::nullopt;
      const auto at = patch && patch->tangentChecked ? PointTangent{patch->x, patch->dxds} : pointAndTangent(h.u, h.v);
      if (at) n = trueNormal(p.position(), at->dxds);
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

std::optional<SmurfPoint> StreamSmurf::stepAlong(const SmurfPoint& from, const Vec3& tangent, double distance,
                                                 double tolerance) const {
  const auto q = stepAlongOn(*mesh_, from, tangent, distance, tolerance);
  if (!q) return std::nullopt;
  Hit h = interpolated(q->hit());  // (s, t) on the mesh face the walk ended in
  h.t = 0.0;
  return makePoint(from, q->position(), h);
}

std::optional<SmurfPoint> StreamSmurf::pointAtParameters(double s, double t) const {
  if (!(s >= 0.0 && s <= 1.0 && t >= 0.0 && t <= options_.surface.maxTime)) return std::nullopt;
  const auto at = pointAndTangent(s, t);
  if (!at) return std::nullopt;
  return pointOnSurface(at->x, at->dxds, s, t);
}

std::vector<SmurfPoint> StreamSmurf::parameterGrid(std::size_t count, std::uint64_t seed) const {
  std::vector<SmurfPoint> out;
  for (const auto& [a, b] : detail::jitteredGrid(count, seed)) {
    if (auto p = pointAtParameters(a, b * options_.surface.maxTime)) out.push_back(std::move(*p));
  }
  return out;
}

// The true surface's unit normal v x dx/ds at x, or empty (outside the field, or v parallel to
// dx/ds).
std::optional<Vec3> StreamSmurf::trueNormal(const Vec3& x, const Vec3& dxds) const {
  const auto v = field_->value(x);
  if (!v) return std::nullopt;
  const Vec3 c = glm::cross(*v, dxds);
  if (!(glm::length(c) > 0.0)) return std::nullopt;
  return glm::normalize(c);
}

// A point of the true surface at x with parameters (s, t) and dx/ds there: its mesh face is the
// one a short ray along the normal through x meets (for the mesh's curvature). Within 1e-3 of
// the parameters' rim (s = 0 or 1, t = 0 or maxTime), where the rim bends towards the surface
// the chords between its vertices pass inside it, by a face's length squared times the bend
// over 8 (2e-5 of the diagonal on the test's curved seed): the ray may then miss, and looks
// again from x moved into the surface by 1e-4 and 1e-3 of the diagonal. With refineHits the
// normal is set here (evaluate would integrate again for it); off, it is the mesh's.
std::optional<SmurfPoint> StreamSmurf::pointOnSurface(const Vec3& x, const Vec3& dxds, double s, double t,
                                                      const SmurfPoint* source) const {
  const auto n = trueNormal(x, dxds);
  if (!n) return std::nullopt;
  const double diagonal = mesh_->bounds().diagonal(), reach = 0.02 * diagonal;
  auto faceUnder = [&](const Vec3& y) { return intersectFirstOn(*mesh_, Ray{y + reach * *n, -*n, 0.0, 2.0 * reach}); };
  auto hit = faceUnder(x);
  if (!hit) {
    constexpr double kRim = 1e-3;
    const double T = options_.surface.maxTime;
    const double inS = s < kRim ? 1.0 : s > 1.0 - kRim ? -1.0 : 0.0;
    const double inT = t < kRim * T ? 1.0 : t > (1.0 - kRim) * T ? -1.0 : 0.0;
    const Vec3 inward = inS * glm::normalize(dxds) + inT * glm::normalize(glm::cross(dxds, *n));
    for (double step : {1e-4, 1e-3}) {
      if (hit || !(glm::length(inward) > 0.0)) break;
      hit = faceUnder(x + step * diagonal * glm::normalize(inward));
    }
  }
  if (!hit) return std::nullopt;  // the mesh does not cover this part (a tear)
  const Hit h{0.0, s, t, hit->primitive, 0};
  SmurfPoint p = source ? makePoint(*source, x, h) : makePoint(x, h);
  if (options_.refineHits) setNormal(p, *n);
  return p;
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
  const auto at = pointAndTangent(s, t + e.time);
  if (!at) return std::nullopt;
  return pointOnSurface(e.position, at->dxds, s, t + e.time, &from);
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
  const auto at = pointAndTangent(s1, t);
  if (!at) return std::nullopt;
  return pointOnSurface(at->x, at->dxds, s1, t, &from);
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
  const auto at = pointAndTangent((*first)[0], (*first)[1]);
  if (!at) return std::nullopt;
  auto p = pointOnSurface(ray.at((*first)[2]), at->dxds, (*first)[0], (*first)[1]);
  if (!p) return std::nullopt;  // on the true surface where the mesh has a tear
  Hit h = p->hit();
  h.t = (*first)[2];
  SmurfPoint q = makePoint(ray, h);
  if (options_.refineHits) setNormal(q, p->normal());
  return q;
}

PolyData surfacePolyData(const Smurf& surface) {
  const auto* stream = dynamic_cast<const StreamSmurf*>(&surface);
  const PolySmurf* mesh = stream ? &stream->mesh() : surface.asMesh();
  if (!mesh) {
    throw InvalidArgument("surfacePolyData: the " + surface.describe() +
                          " has no mesh (only meshes and stream surfaces are exported; analytic and iso-surfaces are not meshed)");
  }
  PolyData data = curvaturePolyData(mesh->mesh(), mesh->curvature());
  if (stream) {
    data.addArray("s", 1, stream->surface().s);
    data.addArray("t", 1, stream->surface().t);
  }
  return data;
}

}  // namespace smurf

// Case 5: parametric surfaces x(u, v) (see ana_smurf.h for the method and its guarantees).

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <queue>
#include <sstream>

#include "../core/plane_curve.h"
#include "../core/random.h"
#include "smurf/analytic/ana_smurf.h"
#include "smurf/core/error.h"

namespace smurf {
namespace {

using J2 = Jet<2>;
using J2I = Jet<2, Interval, 1>;  // value and gradient enclosures (no Hessian)

struct Param {
  double u, v;
};

// Position and first/second partials at (u, v).
struct Local {
  Vec3 x, xu, xv, xuu, xuv, xvv;
};

class ParametricSmurf final : public AnaSmurf {
 public:
  ParametricSmurf(ParametricFunction f, const ParamDomain& dom, const ParametricOptions& o,
                  std::string name)
      : AnaSmurf(Kind::Parametric, std::move(name)), f_(std::move(f)), dom_(dom), options_(o) {
    const std::string who = "parametric surface '" + this->name() + "'";
    if (!f_.value || !f_.jet || !f_.rangeJet) throw InvalidArgument(who + ": no function given");
    if (!std::isfinite(dom.u0) || !std::isfinite(dom.u1) || !std::isfinite(dom.v0) ||
        !std::isfinite(dom.v1) || !(dom.u0 < dom.u1) || !(dom.v0 < dom.v1)) {
      std::ostringstream s;
      s << who << ": the parameter domain must be finite with u0 < u1 and v0 < v1, got u in ["
        << dom.u0 << ", " << dom.u1 << "], v in [" << dom.v0 << ", " << dom.v1 << "]";
      throw InvalidArgument(s.str());
    }
    // Interval enclosures of a kSplit x kSplit split of the domain: their union is the
    // bounds, and each ray starts its subdivision from the patches whose box it meets (slab
    // tests down a hierarchy of their boxes instead of the first levels of interval
    // subdivision, which cost an enclosure each).
    for (int i = 0; i < kSplit; ++i) {
      for (int j = 0; j < kSplit; ++j) {
        Patch patch{u(i / double(kSplit)), u((i + 1) / double(kSplit)), v(j / double(kSplit)),
                    v((j + 1) / double(kSplit)), {}, {}, {}};
        patch.X = enclose(patch.u0, patch.u1, patch.v0, patch.v1);
        const Vec3T<J2I> c = enclose(0.5 * (patch.u0 + patch.u1), 0.5 * (patch.u0 + patch.u1),
                                     0.5 * (patch.v0 + patch.v1), 0.5 * (patch.v0 + patch.v1));
        patch.centre = {c.x.v, c.y.v, c.z.v};
        const auto& r = patch.X;
        patch.box = Bounds{Vec3(r.x.v.lo, r.y.v.lo, r.z.v.lo), Vec3(r.x.v.hi, r.y.v.hi, r.z.v.hi)};
        if (!isFinite(patch.box.lo) || !isFinite(patch.box.hi)) {
          throw InvalidArgument(who + ": x(u, v) is not finite on the whole domain");
        }
        bounds_ = bounds_.merged(patch.box);
        patches_.push_back(patch);
      }
    }
    scale_ = std::max(bounds_.diagonal(), std::numeric_limits<double>::min());
    // The boxes rays are clipped against (padded once here), and a bounding volume hierarchy
    // of them in space: each node the union of its two children's boxes, the patches split
    // at the median of their centres along the longest side of the node's box, down to one
    // patch a leaf.
    for (Patch& patch : patches_) patch.box = patch.box.padded(1e-12 * scale_);
    std::vector<std::uint32_t> order(patches_.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = std::uint32_t(k);
    nodes_.reserve(2 * patches_.size());
    build(order, 0, order.size());
  }

  Bounds bounds() const override { return bounds_; }

 private:
  // The node over patches order[begin, end): its index in nodes_.
  std::uint32_t build(std::vector<std::uint32_t>& order, std::size_t begin, std::size_t end) {
    const std::uint32_t at = std::uint32_t(nodes_.size());
    nodes_.push_back({});
    Bounds box;
    for (std::size_t k = begin; k < end; ++k) box = box.merged(patches_[order[k]].box);
    nodes_[at].box = box;
    if (end - begin == 1) {
      nodes_[at].patch = order[begin];
      return at;
    }
    const Vec3 size = box.hi - box.lo;
    const int axis = size.x >= size.y && size.x >= size.z ? 0 : size.y >= size.z ? 1 : 2;
    const std::size_t mid = begin + (end - begin) / 2;
    std::nth_element(order.begin() + std::ptrdiff_t(begin), order.begin() + std::ptrdiff_t(mid), order.begin() + std::ptrdiff_t(end),
                     [&](std::uint32_t a, std::uint32_t b) {
                       const Bounds &x = patches_[a].box, &y = patches_[b].box;
                       return x.lo[axis] + x.hi[axis] < y.lo[axis] + y.hi[axis] || (x.lo[axis] + x.hi[axis] == y.lo[axis] + y.hi[axis] && a < b);
                     });
    build(order, begin, mid);  // the first child follows its parent
    nodes_[at].second = build(order, mid, end);
    return at;
  }

 public:

  std::vector<SmurfPoint> parameterGrid(std::size_t count, std::uint64_t seed) const override {
    std::vector<SmurfPoint> out;
    for (const auto& [a, b] : detail::jitteredGrid(count, seed)) {
      const double pu = u(a), pv = v(b);
      const auto x = f_.value(pu, pv);
      out.push_back(makePoint(Vec3(x.x, x.y, x.z), Hit{0.0, pu, pv, 0, 0}));
    }
    return out;
  }

 protected:
  void intersectAll(const Ray& ray, std::vector<Hit>& out) const override {
    solve(ray, false, out);
  }
  std::optional<Hit> intersectFirst(const Ray& ray) const override {
    std::vector<Hit> hits;
    solve(ray, true, hits);
    if (hits.empty()) return std::nullopt;
    return *std::min_element(hits.begin(), hits.end(),
                             [](const Hit& a, const Hit& b) { return a.t < b.t; });
  }

  // Per-point record: the partial derivatives of x at the point's (u, v).
  struct PointData {
    Vec3 xu, xv, xuu, xuv, xvv;
    bool hasDerivatives;
  };

  void evaluate(const SmurfPoint& p, Quantities wanted) const override {
    auto& d = pointData<PointData>(p);
    const bool needDerivs = wanted.contains(Quantity::Normal) || wanted.contains(Quantity::Curvature);
    if (needDerivs && !d.hasDerivatives) {
      const Local l = local({p.hit().u, p.hit().v});
      d = PointData{l.xu, l.xv, l.xuu, l.xuv, l.xvv, true};
      if (!p.has(Quantity::Position)) setPosition(p, l.x);
    }
    if (wanted.contains(Quantity::Position) && !p.has(Quantity::Position)) {
      const auto x = f_.value(p.hit().u, p.hit().v);
      setPosition(p, Vec3(x.x, x.y, x.z));
    }
    if (!needDerivs) return;
    const Vec3 &xu = d.xu, &xv = d.xv;
    const Vec3 c = glm::cross(xu, xv);
    const double cl = glm::length(c);
    const bool regular = cl > 0.0 && std::isfinite(cl);
    const Vec3 n = regular ? c / cl : Vec3(0.0);
    if (wanted.contains(Quantity::Normal)) {
      if (regular) setNormal(p, n);
      else setUndefinedNormal(p);  // a pole or another singular parameterisation point
    }
    if (wanted.contains(Quantity::Curvature)) {
      if (!regular) {
        setCurvature(p, Curvature::undefinedValue());
        return;
      }
      // Shape operator S = -A^-T B A^-1 in the orthonormal tangent basis (e1, e2), where
      // A = E^T [xu xv] and B the second fundamental form (L M; M N).
      const Vec3 e1 = glm::normalize(xu);
      const Vec3 e2 = glm::cross(n, e1);
      const double a00 = glm::dot(e1, xu), a01 = glm::dot(e1, xv);
      const double a10 = glm::dot(e2, xu), a11 = glm::dot(e2, xv);
      const double det = a00 * a11 - a01 * a10;
      const double i00 = a11 / det, i01 = -a01 / det, i10 = -a10 / det, i11 = a00 / det;
      const double L = glm::dot(d.xuu, n), M = glm::dot(d.xuv, n),
                   N = glm::dot(d.xvv, n);
      // C = B A^-1, then S = -(A^-T C).
      const double c00 = L * i00 + M * i10, c01 = L * i01 + M * i11;
      const double c10 = M * i00 + N * i10, c11 = M * i01 + N * i11;
      const double s00 = -(i00 * c00 + i10 * c10);
      const double s01 = -(i00 * c01 + i10 * c11);
      const double s11 = -(i01 * c01 + i11 * c11);
      setCurvature(p, curvatureFromShapeOperator(e1, e2, s00, s01, s11));
    }
  }

  std::optional<SmurfPoint> stepAlong(const SmurfPoint& from, const Vec3& tangent, double distance,
                                      double tolerance) const override {
    const Vec3 m = glm::normalize(glm::cross(from.normal(), tangent));
    struct Curve {
      const ParametricSmurf& s;
      Vec3 m, origin;
      using State = Param;
      std::optional<Param> rate(const Param& q) const {
        const Local l = s.local(q);
        const Vec3 n = glm::cross(l.xu, l.xv);
        Vec3 t = glm::cross(m, n);
        const double tl = glm::length(t);
        if (!(tl > 0.0)) return std::nullopt;
        t /= tl;
        // (du, dv) with du xu + dv xv = t (t lies in the tangent plane): normal equations.
        const double g11 = glm::dot(l.xu, l.xu), g12 = glm::dot(l.xu, l.xv),
                     g22 = glm::dot(l.xv, l.xv);
        const double b1 = glm::dot(l.xu, t), b2 = glm::dot(l.xv, t);
        const double det = g11 * g22 - g12 * g12;
        if (!(det > 0.0)) return std::nullopt;
        return Param{(g22 * b1 - g12 * b2) / det, (g11 * b2 - g12 * b1) / det};
      }
      Vec3 position(const Param& q) const {
        const auto x = s.f_.value(q.u, q.v);
        return Vec3(x.x, x.y, x.z);
      }
      Param add(const Param& q, const Param& r, double h) const {
        return {q.u + h * r.u, q.v + h * r.v};
      }
      std::optional<Param> project(Param q) const {
        // Newton on G(u, v) = m . (x(u, v) - origin) = 0 along grad G (minimal change).
        for (int i = 0; i < 50; ++i) {
          if (!s.wrap(q)) return std::nullopt;
          const Local l = s.local(q);
          const double G = glm::dot(m, l.x - origin);
          const double gu = glm::dot(m, l.xu), gv = glm::dot(m, l.xv);
          const double gg = gu * gu + gv * gv;
          if (!(gg > 0.0)) return std::nullopt;
          q.u -= G * gu / gg;
          q.v -= G * gv / gg;
          if (std::fabs(G) <= 1e-15 * s.scale_) break;
        }
        if (!s.wrap(q)) return std::nullopt;
        return q;
      }
    };
    const Curve curve{*this, m, from.position()};
    auto end = detail::traceCurve(curve, Param{from.hit().u, from.hit().v}, distance, 0.05 * scale_, tolerance);
    if (!end) return std::nullopt;
    Hit h;
    h.u = end->u;
    h.v = end->v;
    const auto x = f_.value(h.u, h.v);
    return makePoint(from, Vec3(x.x, x.y, x.z), h);
  }

 private:
  double u(double s) const { return dom_.u0 + s * (dom_.u1 - dom_.u0); }
  double v(double s) const { return dom_.v0 + s * (dom_.v1 - dom_.v0); }

  // Wraps periodic parameters into the domain; false when a non-periodic one left it.
  bool wrap(Param& q) const {
    auto one = [](double& x, double lo, double hi, bool periodic) {
      if (!std::isfinite(x)) return false;
      if (x >= lo && x <= hi) return true;
      if (!periodic) return false;
      x = lo + std::fmod(std::fmod(x - lo, hi - lo) + (hi - lo), hi - lo);
      return true;
    };
    return one(q.u, dom_.u0, dom_.u1, dom_.periodicU) && one(q.v, dom_.v0, dom_.v1, dom_.periodicV);
  }

  // x and its first partials at q (the second ones left zero), by the first-order evaluator
  // where there is one.
  Local firstOrder(const Param& q) const {
    if (!f_.gradient) return local(q);
    using J1 = Jet<2, double, 1>;
    const auto r = f_.gradient(J1::variable(0, q.u), J1::variable(1, q.v));
    Local l{};
    l.x = {r.x.v, r.y.v, r.z.v};
    l.xu = {r.x.g[0], r.y.g[0], r.z.g[0]};
    l.xv = {r.x.g[1], r.y.g[1], r.z.g[1]};
    if (!isFinite(l.x) || !isFinite(l.xu) || !isFinite(l.xv)) notFinite(q);
    return l;
  }

  [[noreturn]] void notFinite(const Param& q) const {
    std::ostringstream s;
    s << "parametric surface '" << name() << "': x(u, v) is not finite at (u, v) = (" << q.u << ", " << q.v << ")";
    throw NumericalError(s.str());
  }

  Local local(const Param& q) const {
    const auto r = f_.jet(J2::variable(0, q.u), J2::variable(1, q.v));
    Local l;
    l.x = {r.x.v, r.y.v, r.z.v};
    l.xu = {r.x.g[0], r.y.g[0], r.z.g[0]};
    l.xv = {r.x.g[1], r.y.g[1], r.z.g[1]};
    l.xuu = {r.x.hessian(0, 0), r.y.hessian(0, 0), r.z.hessian(0, 0)};
    l.xuv = {r.x.hessian(0, 1), r.y.hessian(0, 1), r.z.hessian(0, 1)};
    l.xvv = {r.x.hessian(1, 1), r.y.hessian(1, 1), r.z.hessian(1, 1)};
    if (!isFinite(l.x) || !isFinite(l.xu) || !isFinite(l.xv)) notFinite(q);
    return l;
  }

  // Enclosures of x and its first partials over a box of the domain: the same intervals
  // whichever evaluator gives them (a jet's value and gradient do not depend on its Hessian).
  Vec3T<J2I> enclose(double u0, double u1, double v0, double v1) const {
    const Interval U(u0, u1), V(v0, v1);
    if (f_.rangeGradient) return f_.rangeGradient(J2I::variable(0, U), J2I::variable(1, V));
    using Full = Jet<2, Interval>;
    const Vec3T<Full> r = f_.rangeJet(Full::variable(0, U), Full::variable(1, V));
    auto first = [](const Full& c) {
      J2I j;
      j.v = c.v;
      j.g = c.g;
      return j;
    };
    return {first(r.x), first(r.y), first(r.z)};
  }

  struct Box {
    double u0, u1, v0, v1;
    double tLo;  // lower bound of t over the box, for nearest-first order
    const Vec3T<J2I>* X = nullptr;  // its enclosure when kept (a patch's), else computed
    const Vec3T<Interval>* centre = nullptr;  // x at its centre when kept (a patch's)
    std::int32_t patch = -1;                  // its index when it is a whole patch
  };

  // A ray's slab tests against many boxes, its reciprocal directions taken once: the same
  // arithmetic, and so the same answers, as Bounds::clip.
  struct Slabs {
    Vec3 o, inv;
    bool flat[3];  // direction component 0: inside the slab or not at all
    double tMin, tMax;
    explicit Slabs(const Ray& ray) : o(ray.origin), tMin(ray.tMin), tMax(ray.tMax) {
      for (int a = 0; a < 3; ++a) {
        flat[a] = ray.direction[a] == 0.0;
        inv[a] = flat[a] ? 0.0 : 1.0 / ray.direction[a];
      }
    }
    std::optional<std::pair<double, double>> clip(const Bounds& b) const {
      if (b.empty()) return std::nullopt;
      double t0 = tMin, t1 = tMax;
      for (int a = 0; a < 3; ++a) {
        if (flat[a]) {
          if (o[a] < b.lo[a] || o[a] > b.hi[a]) return std::nullopt;
          continue;
        }
        double tn = (b.lo[a] - o[a]) * inv[a], tf = (b.hi[a] - o[a]) * inv[a];
        if (tn > tf) std::swap(tn, tf);
        t0 = std::max(t0, tn);
        t1 = std::min(t1, tf);
        if (t0 > t1) return std::nullopt;
      }
      return std::make_pair(t0, t1);
    }
  };

  // Interval subdivision of the domain for G(u, v) = (n1 . (x - o), n2 . (x - o)) = 0, the
  // two planes whose intersection is the ray (SMURF paper Sect. 3.1).
  void solve(const Ray& ray, bool firstOnly, std::vector<Hit>& out) const {
    if (!bounds_.clip(ray)) return;
    const Vec3 dn = glm::normalize(ray.direction);
    const Vec3 n1 = anyPerpendicular(dn);
    const Vec3 n2 = glm::cross(dn, n1);
    const Vec3& o = ray.origin;
    const double dd = glm::dot(ray.direction, ray.direction);
    const double minU = options_.minBoxFraction * (dom_.u1 - dom_.u0);
    const double minV = options_.minBoxFraction * (dom_.v1 - dom_.v0);

    auto cmp = [](const Box& a, const Box& b) { return a.tLo > b.tLo; };
    std::priority_queue<Box, std::vector<Box>, decltype(cmp)> queue(cmp);
    {  // down the hierarchy to the patches whose boxes the ray meets
      thread_local std::vector<std::uint32_t> stack;
      stack.assign(1, 0);
      const Slabs slabs(ray);
      while (!stack.empty()) {
        const Node& nd = nodes_[stack.back()];
        const std::uint32_t index = stack.back();
        stack.pop_back();
        const auto r = slabs.clip(nd.box);
        if (!r) continue;
        if (nd.patch != kNoPatch) {
          const Patch& p = patches_[nd.patch];
          queue.push({p.u0, p.u1, p.v0, p.v1, r->first, &p.X, &p.centre, std::int32_t(nd.patch)});
          continue;
        }
        stack.push_back(nd.second);
        stack.push_back(index + 1);
      }
    }
    std::vector<Hit> found;
    double best = std::numeric_limits<double>::infinity();
    std::size_t count = 0;
    while (!queue.empty()) {
      const Box b = queue.top();
      queue.pop();
      if (firstOnly && b.tLo > best) break;  // nothing nearer can remain
      if (++count > 4'000'000) {
        throw NumericalError("parametric surface '" + name() +
                             "': parameter subdivision did not finish on one ray");
      }
      const Vec3T<J2I> X = b.X ? *b.X : enclose(b.u0, b.u1, b.v0, b.v1);
      // n . (X - o) over the box, and its partials n . X_u, n . X_v (the ray's point
      // numbers as exact constants of the interval sums).
      auto plane = [&](const Vec3& n) {
        return n.x * (X.x.v - o.x) + n.y * (X.y.v - o.y) + n.z * (X.z.v - o.z);
      };
      const Interval g1 = plane(n1), g2 = plane(n2);
      if (!g1.containsZero() || !g2.containsZero()) continue;
      const Interval t = plane(ray.direction) / dd;
      if (t.hi <= ray.tMin || t.lo >= ray.tMax) continue;
      const Interval J[2][2] = {{slope(n1, X, 0), slope(n1, X, 1)}, {slope(n2, X, 0), slope(n2, X, 1)}};  // of G = (g1, g2)
      const Interval det = J[0][0] * J[1][1] - J[0][1] * J[1][0];
      const bool unique = !det.containsZero();
      // Tiny in the domain, or tiny in space (a box at a pole, where a whole edge of the
      // domain maps to one point and the Jacobian is singular).
      const double extent = std::hypot(X.x.v.width(), X.y.v.width(), X.z.v.width());
      const bool tiny = ((b.u1 - b.u0) <= minU && (b.v1 - b.v0) <= minV) ||
                        extent <= options_.duplicateTolerance * scale_;
      if (unique || tiny) {
        // A patch's Krawczyk test costs no evaluation of x (its centre is kept): it goes
        // first, and most patches the ray's line passes near are proven empty without Newton.
        Param start{0.5 * (b.u0 + b.u1), 0.5 * (b.v0 + b.v1)};
        if (unique && !tiny && b.centre && krawczykExcludes(ray.origin, n1, n2, b, J, &start)) continue;
        if (auto hit = newton(ray, n1, n2, b, tiny, start)) {
          found.push_back(*hit);
          best = std::min(best, hit->t);
          continue;
        }
        // Newton left the box. The Krawczyk operator of G over it, from the enclosures of
        // its Jacobian, proves most such boxes empty without splitting them.
        if (unique && !tiny && !b.centre && krawczykExcludes(ray.origin, n1, n2, b, J)) continue;
        if (unique && !tiny && b.patch >= 0 && rootNextDoorExcludes(ray.origin, n1, n2, b)) continue;
        if (tiny) {
          // Newton cannot move at a singular point; a box this small that the ray meets
          // (both plane intervals hold 0) is a hit at its centre.
          if (extent <= options_.duplicateTolerance * scale_ && t.lo > ray.tMin && t.hi < ray.tMax) {
            Hit h;
            h.t = t.mid();
            h.u = 0.5 * (b.u0 + b.u1);
            h.v = 0.5 * (b.v0 + b.v1);
            found.push_back(h);
            best = std::min(best, h.t);
          }
          continue;
        }
      }
      // Split the side that spans more of the surface (|x_u| du against |x_v| dv), both
      // when they are similar. Measuring in space, not in the domain, keeps boxes at a pole
      // (where x_v vanishes) from multiplying along the degenerate edge.
      auto mag = [](const J2I& c, int k) { return std::max(std::fabs(c.g[k].lo), std::fabs(c.g[k].hi)); };
      const double ru = std::hypot(mag(X.x, 0), mag(X.y, 0), mag(X.z, 0)) * (b.u1 - b.u0);
      const double rv = std::hypot(mag(X.x, 1), mag(X.y, 1), mag(X.z, 1)) * (b.v1 - b.v0);
      const double um = 0.5 * (b.u0 + b.u1), vm = 0.5 * (b.v0 + b.v1);
      const double tLo = std::max(t.lo, b.tLo);
      if (ru >= 0.5 * rv) {
        if (rv >= 0.5 * ru) {
          queue.push({b.u0, um, b.v0, vm, tLo});
          queue.push({um, b.u1, b.v0, vm, tLo});
          queue.push({b.u0, um, vm, b.v1, tLo});
          queue.push({um, b.u1, vm, b.v1, tLo});
        } else {
          queue.push({b.u0, um, b.v0, b.v1, tLo});
          queue.push({um, b.u1, b.v0, b.v1, tLo});
        }
      } else {
        queue.push({b.u0, b.u1, b.v0, vm, tLo});
        queue.push({b.u0, b.u1, vm, b.v1, tLo});
      }
    }
    // The same surface point can be found in neighbouring boxes, across a periodic seam or
    // at a pole: keep one hit per point.
    std::sort(found.begin(), found.end(), [](const Hit& a, const Hit& b) { return a.t < b.t; });
    const double tTol = options_.duplicateTolerance * scale_ / std::sqrt(dd);
    for (const Hit& h : found) {
      if (!out.empty() && h.t - out.back().t <= tTol) continue;
      out.push_back(h);
      if (firstOnly) return;
    }
  }

  // n . X_k over a box whose x and partials X encloses: an entry of G's Jacobian (row n, column k).
  static Interval slope(const Vec3& n, const Vec3T<J2I>& X, int k) {
    return n.x * X.x.g[k] + n.y * X.y.g[k] + n.z * X.z.g[k];
  }

  // The Krawczyk operator K = c - Y G(c) + (I - Y J(B)) (B - c) of G = (n1 . (x - o),
  // n2 . (x - o)) over a box B = c + d of the domain holding the point c, its rows in K: J
  // encloses G's Jacobian over B (rows n1 and n2 dotted with X_u and X_v), C encloses x(c),
  // and Y is the inverse of J's midpoint (any Y will do; this one makes K small). Every zero
  // of G in B lies in K; when K lies inside B, B holds exactly one. False where J's midpoint
  // is singular or K is not finite.
  static bool krawczyk(const Vec3& o, const Vec3& n1, const Vec3& n2, const double (&c)[2], const Vec3T<Interval>& C,
                       const Interval (&J)[2][2], const Interval (&d)[2], Interval (&K)[2]) {
    const double m00 = J[0][0].mid(), m01 = J[0][1].mid(), m10 = J[1][0].mid(), m11 = J[1][1].mid();
    const double det = m00 * m11 - m01 * m10;
    if (!(std::fabs(det) > 0.0) || !std::isfinite(det)) return false;
    const double Y[2][2] = {{m11 / det, -m01 / det}, {-m10 / det, m00 / det}};
    auto g = [&](const Vec3& n) { return n.x * (C.x - o.x) + n.y * (C.y - o.y) + n.z * (C.z - o.z); };
    const Interval G[2] = {g(n1), g(n2)};
    for (int r = 0; r < 2; ++r) {
      // Row r of I - Y J, then K_r.
      const Interval a0 = (r == 0 ? 1.0 : 0.0) - (Y[r][0] * J[0][0] + Y[r][1] * J[1][0]);
      const Interval a1 = (r == 1 ? 1.0 : 0.0) - (Y[r][0] * J[0][1] + Y[r][1] * J[1][1]);
      K[r] = Interval(c[r]) - (Y[r][0] * G[0] + Y[r][1] * G[1]) + a0 * d[0] + a1 * d[1];
      if (K[r].isNaN()) return false;
    }
    return true;
  }

  // x at the point (u, v) of the domain, rounding enclosed.
  Vec3T<Interval> pointEnclosure(double u, double v) const {
    const Vec3T<J2I> c = enclose(u, u, v, v);
    return {c.x.v, c.y.v, c.z.v};
  }

  // True when the Krawczyk operator of G over box b, at b's centre, misses b in u or in v: b
  // holds no zero of G. Otherwise, with `newtonStart`, the operator's midpoint goes there: a
  // step from the centre like Newton's (with J's midpoint over b for the Jacobian at the
  // centre), which costs no evaluation of x.
  bool krawczykExcludes(const Vec3& o, const Vec3& n1, const Vec3& n2, const Box& b, const Interval (&J)[2][2],
                        Param* newtonStart = nullptr) const {
    const double c[2] = {0.5 * (b.u0 + b.u1), 0.5 * (b.v0 + b.v1)};
    const Vec3T<Interval> C = b.centre ? *b.centre : pointEnclosure(c[0], c[1]);
    const Interval d[2] = {Interval(b.u0, b.u1) - Interval(c[0]), Interval(b.v0, b.v1) - Interval(c[1])};  // b - c
    Interval K[2];
    if (!krawczyk(o, n1, n2, c, C, J, d, K)) return false;
    if (K[0].hi < b.u0 || K[0].lo > b.u1 || K[1].hi < b.v0 || K[1].lo > b.v1) return true;
    if (newtonStart) *newtonStart = {K[0].mid(), K[1].mid()};
    return false;
  }

  // One step of Newton's method on G from q (moved by the step (su, sv)); false where G's
  // Jacobian is singular at q.
  bool newtonStep(const Vec3& o, const Vec3& n1, const Vec3& n2, Param& q, double& su, double& sv) const {
    const Local l = firstOrder(q);
    const Vec3 r = l.x - o;
    const double g1 = glm::dot(n1, r), g2 = glm::dot(n2, r);
    const double a = glm::dot(n1, l.xu), b = glm::dot(n1, l.xv);
    const double c = glm::dot(n2, l.xu), d = glm::dot(n2, l.xv);
    const double det = a * d - b * c;
    if (!(std::fabs(det) > 0.0)) return false;
    su = (d * g1 - b * g2) / det;
    sv = (a * g2 - c * g1) / det;
    q.u -= su;
    q.v -= sv;
    return true;
  }
  // Whether the step just taken was the last one needed.
  static bool stepDone(const Param& q, double su, double sv) {
    return std::fabs(su) <= 1e-15 * std::max(1.0, std::fabs(q.u)) && std::fabs(sv) <= 1e-15 * std::max(1.0, std::fabs(q.v));
  }

  // A patch b whose zero of G Newton's method left for, and that the Krawczyk test could not
  // clear: most often the ray meets the surface just across an edge or corner of it. Newton's
  // method, free to leave b, converges to r; R is the block of at most 2 x 2 patches holding b
  // and r (a rectangle of the domain, periodic seams not crossed). When G's Jacobian, enclosed
  // over R as the hull of its patches' enclosures, is regular throughout, G is one-to-one on
  // R (G(p) - G(q) is a mean of Jacobians in that hull times p - q). A tiny box Z around r,
  // inside R and clear of b, whose Krawczyk operator over Z (with R's Jacobian) lies inside Z
  // holds a zero of G. Then that is R's only zero, and b holds none: true, and b is done
  // without splitting it (the patch holding r finds the hit).
  bool rootNextDoorExcludes(const Vec3& o, const Vec3& n1, const Vec3& n2, const Box& b) const {
    Param q{0.5 * (b.u0 + b.u1), 0.5 * (b.v0 + b.v1)};
    bool converged = false;
    for (int i = 0; i < 20 && !converged; ++i) {
      double su = 0.0, sv = 0.0;
      if (!newtonStep(o, n1, n2, q, su, sv)) return false;
      if (!(q.u >= dom_.u0 && q.u <= dom_.u1 && q.v >= dom_.v0 && q.v <= dom_.v1)) return false;
      converged = stepDone(q, su, sv);
    }
    if (!converged) return false;
    // The patches of R: b's and r's rows and columns.
    const int ib = b.patch / kSplit, jb = b.patch % kSplit;
    const int ir = std::clamp(int((q.u - dom_.u0) / (dom_.u1 - dom_.u0) * kSplit), 0, kSplit - 1);
    const int jr = std::clamp(int((q.v - dom_.v0) / (dom_.v1 - dom_.v0) * kSplit), 0, kSplit - 1);
    if (std::abs(ir - ib) > 1 || std::abs(jr - jb) > 1 || (ir == ib && jr == jb)) return false;
    Interval J[2][2];
    double R[4] = {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                   std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
    bool first = true;
    for (int i = std::min(ib, ir); i <= std::max(ib, ir); ++i) {
      for (int j = std::min(jb, jr); j <= std::max(jb, jr); ++j) {
        const Patch& p = patches_[std::size_t(i) * kSplit + std::size_t(j)];
        R[0] = std::min(R[0], p.u0);
        R[1] = std::max(R[1], p.u1);
        R[2] = std::min(R[2], p.v0);
        R[3] = std::max(R[3], p.v1);
        for (int row = 0; row < 2; ++row) {
          for (int k = 0; k < 2; ++k) {
            const Interval s = slope(row == 0 ? n1 : n2, p.X, k);
            J[row][k] = first ? s : Interval(std::min(J[row][k].lo, s.lo), std::max(J[row][k].hi, s.hi));
          }
        }
        first = false;
      }
    }
    if ((J[0][0] * J[1][1] - J[0][1] * J[1][0]).containsZero()) return false;
    // Z: r widened by a billionth of a patch, inside R and clear of b.
    const double ru = 1e-9 * (b.u1 - b.u0), rv = 1e-9 * (b.v1 - b.v0);
    const double Z[4] = {q.u - ru, q.u + ru, q.v - rv, q.v + rv};
    if (!(Z[0] > R[0] && Z[1] < R[1] && Z[2] > R[2] && Z[3] < R[3])) return false;
    if (!(Z[1] < b.u0 || Z[0] > b.u1 || Z[3] < b.v0 || Z[2] > b.v1)) return false;
    const double c[2] = {q.u, q.v};
    const Interval d[2] = {Interval(Z[0], Z[1]) - Interval(q.u), Interval(Z[2], Z[3]) - Interval(q.v)};
    Interval K[2];
    if (!krawczyk(o, n1, n2, c, pointEnclosure(q.u, q.v), J, d, K)) return false;
    return K[0].lo > Z[0] && K[0].hi < Z[1] && K[1].lo > Z[2] && K[1].hi < Z[3];
  }

  // Newton's method on G from q (box b's centre, or a first step from it). With `loose`, the
  // root may lie slightly outside the box (a tiny box that straddles it); otherwise it must
  // lie inside.
  std::optional<Hit> newton(const Ray& ray, const Vec3& n1, const Vec3& n2, const Box& b, bool loose,
                            Param q) const {
    const double du = b.u1 - b.u0, dv = b.v1 - b.v0;
    const double slack = loose ? 2.0 : 1e-9;
    auto inside = [&] {
      return !(q.u < b.u0 - slack * du || q.u > b.u1 + slack * du || q.v < b.v0 - slack * dv ||
               q.v > b.v1 + slack * dv);
    };
    if (!inside()) return std::nullopt;
    for (int i = 0; i < 40; ++i) {
      double su = 0.0, sv = 0.0;
      if (!newtonStep(ray.origin, n1, n2, q, su, sv)) return std::nullopt;
      if (!inside()) return std::nullopt;
      if (stepDone(q, su, sv)) break;
    }
    Param w = q;
    if (!wrap(w)) return std::nullopt;
    const Local l = firstOrder(w);
    const Vec3 r = l.x - ray.origin;
    const double miss = glm::length(r - glm::dot(r, glm::normalize(ray.direction)) *
                                            glm::normalize(ray.direction));
    if (miss > 1e-9 * scale_) return std::nullopt;
    const double t = glm::dot(r, ray.direction) / glm::dot(ray.direction, ray.direction);
    if (!(t > ray.tMin && t < ray.tMax)) return std::nullopt;
    Hit h;
    h.t = t;
    h.u = w.u;
    h.v = w.v;
    return h;
  }

  // 128 x 128 patches (16384 enclosures, 3.7 MB, built in a few ms).
  static constexpr int kSplit = 128;
  static constexpr std::uint32_t kNoPatch = ~std::uint32_t(0);
  struct Node {
    Bounds box;
    std::uint32_t patch = kNoPatch;  // a leaf's patch; an inner node's first child is next to it
    std::uint32_t second = 0;        // an inner node's second child
  };
  struct Patch {
    double u0, u1, v0, v1;
    Bounds box;      // interval enclosure of x over the patch, padded by 1e-12 of the bounds
    Vec3T<J2I> X;    // the enclosure of x and its partials, which every ray through it needs
    Vec3T<Interval> centre;  // x at the patch's centre (rounding enclosed), for the Krawczyk test
  };

  ParametricFunction f_;
  ParamDomain dom_;
  std::vector<Patch> patches_;
  std::vector<Node> nodes_;  // the hierarchy of the padded patch boxes, its root first
  ParametricOptions options_;
  Bounds bounds_;
  double scale_ = 1.0;
};

}  // namespace

std::shared_ptr<AnaSmurf> AnaSmurf::fromParametricFunction(ParametricFunction x,
                                                           const ParamDomain& domain,
                                                           ParametricOptions options,
                                                           std::string name) {
  return std::make_shared<ParametricSmurf>(std::move(x), domain, options, std::move(name));
}

}  // namespace smurf

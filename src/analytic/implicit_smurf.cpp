// Case 6: implicit surfaces f(x) = 0 (see ana_smurf.h for the method and its guarantees).

#include "../core/plane_curve.h"
#include "../math/implicit_solver.h"
#include "smurf/analytic/ana_smurf.h"
#include "smurf/core/error.h"

namespace smurf {
namespace {

class ImplicitSmurf final : public AnaSmurf {
 public:
  ImplicitSmurf(ScalarFunction f, const Bounds& box, const ImplicitOptions& options,
                std::string name)
      : AnaSmurf(Kind::Implicit, std::move(name)),
        solver_(std::move(f), box, options, "implicit surface '" + this->name() + "'") {}

  Bounds bounds() const override { return solver_.box(); }

 protected:
  void intersectAll(const Ray& ray, std::vector<Hit>& out) const override {
    solver_.isolate(ray, false, out);
  }

  std::optional<Hit> intersectFirst(const Ray& ray) const override {
    thread_local std::vector<Hit> hits;  // reused: no allocation per ray
    hits.clear();
    solver_.isolate(ray, true, hits);
    if (hits.empty()) return std::nullopt;
    return hits.front();
  }

  // Per-point record: f's gradient and Hessian rows at the point.
  struct PointData {
    Vec3 gradient;
    Vec3 hessian[3];
    bool hasGradient, hasHessian;
  };

  void evaluate(const SmurfPoint& p, Quantities wanted) const override {
    if (wanted.contains(Quantity::Position)) setPosition(p, rayPoint(p));
    const Vec3 x = p.position();
    auto& d = pointData<PointData>(p);
    const bool needSecond = wanted.contains(Quantity::Curvature);
    const bool needFirst = needSecond || wanted.contains(Quantity::Normal);
    if (needFirst && !d.hasGradient) {
      if (solver_.exactDerivatives()) {  // one AD pass gives both orders
        solver_.derivativesAD(x, d.gradient, &d.hessian[0]);
        d.hasHessian = true;
      } else {
        d.gradient = solver_.gradientFD(x);
      }
      d.hasGradient = true;
    }
    if (needSecond && !d.hasHessian) {
      solver_.hessianFD(x, &d.hessian[0]);
      d.hasHessian = true;
    }
    if (wanted.contains(Quantity::Normal)) setNormal(p, levelSetNormal(d.gradient));
    if (wanted.contains(Quantity::Curvature)) {  // the eigen-decomposition only when asked for
      setCurvature(p, levelSetGeometry(d.gradient, d.hessian).curvature);
    }
  }

  std::optional<SmurfPoint> stepAlong(const SmurfPoint& from, const Vec3& tangent, double distance,
                                      double tolerance) const override {
    const auto end = detail::stepOnLevelSet(solver_, from.position(), from.normal(), tangent,
                                            distance, solver_.scale(), tolerance);
    if (!end) return std::nullopt;
    return makePoint(from, *end, Hit{});
  }

 private:
  detail::ImplicitSolver solver_;
};

}  // namespace

std::shared_ptr<AnaSmurf> AnaSmurf::fromImplicitFunction(ScalarFunction f, const Bounds& box,
                                                         ImplicitOptions options,
                                                         std::string name) {
  return std::make_shared<ImplicitSmurf>(std::move(f), box, options, std::move(name));
}

std::shared_ptr<AnaSmurf> AnaSmurf::implicitOpaque(std::function<double(const Vec3&)> f,
                                                   const Bounds& box, ImplicitOptions options,
                                                   std::string name) {
  if (!f) throw InvalidArgument("implicit surface '" + name + "': no function given");
  return fromImplicitFunction(ScalarFunction::fromOpaque(std::move(f)), box, options,
                              std::move(name));
}

}  // namespace smurf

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

  void evaluate(const SmurfPoint& p, Quantities wanted) const override {
    if (wanted & bit(Quantity::Position)) setPosition(p, p.ray().at(p.hit().t));
    const Vec3 x = p.position();
    auto& mem = memory(p);
    const bool needSecond = wanted & (bit(Quantity::Curvature) | bit(Quantity::Derivatives2));
    const bool needFirst = needSecond || (wanted & (bit(Quantity::Normal) | bit(Quantity::Derivatives1)));
    if (needFirst && !p.has(Quantity::Derivatives1)) {
      if (solver_.exactDerivatives()) {  // one AD pass gives both orders
        solver_.derivativesAD(x, mem.vec[0], &mem.vec[1]);
        markReady(p, Quantity::Derivatives2);
      } else {
        mem.vec[0] = solver_.gradientFD(x);
      }
      markReady(p, Quantity::Derivatives1);
    }
    if (needSecond && !p.has(Quantity::Derivatives2)) {
      solver_.hessianFD(x, &mem.vec[1]);
      markReady(p, Quantity::Derivatives2);
    }
    if (wanted & bit(Quantity::Normal)) {
      const double l = glm::length(mem.vec[0]);
      setNormal(p, l > 0.0 ? mem.vec[0] / l : Vec3(0.0));
    }
    if (wanted & bit(Quantity::Curvature)) {  // the eigen-decomposition only when asked for
      const Vec3 H[3] = {mem.vec[1], mem.vec[2], mem.vec[3]};
      setCurvature(p, levelSetGeometry(mem.vec[0], H).curvature);
    }
  }

  std::optional<SmurfPoint> stepAlong(const SmurfPoint& from, const Vec3& tangent,
                                      double distance) const override {
    const auto end = detail::stepOnLevelSet(solver_, from.position(), from.normal(), tangent,
                                            distance, solver_.scale());
    if (!end) return std::nullopt;
    return SmurfPoint(*this, *end, Hit{});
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

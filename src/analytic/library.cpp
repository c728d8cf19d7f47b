// The ready-made analytic surfaces. Their template callables are instantiated here, once,
// so that users of the library do not pay for them at compile time.

#include <numbers>
#include <sstream>

#include "smurf/analytic/ana_smurf.h"
#include "smurf/core/error.h"

namespace smurf {
namespace {

constexpr double kPi = std::numbers::pi;

void requirePositive(const char* surface, const char* what, double x) {
  if (!(x > 0.0) || !std::isfinite(x)) {
    std::ostringstream s;
    s << surface << ": " << what << " must be positive and finite, got " << x;
    throw InvalidArgument(s.str());
  }
}

Bounds cube(const Vec3& c, double h) { return Bounds{c - Vec3(h), c + Vec3(h)}; }

}  // namespace

std::shared_ptr<AnaSmurf> AnaSmurf::sphere(Vec3 center, double radius) {
  requirePositive("sphere", "radius", radius);
  if (!isFinite(center)) throw InvalidArgument("sphere: center must be finite");
  const double r2 = radius * radius;
  return implicit(
      [center, r2](const auto& p) {
        return sqr(p.x - center.x) + sqr(p.y - center.y) + sqr(p.z - center.z) - r2;
      },
      cube(center, 1.0625 * radius), {}, "sphere");
}

std::shared_ptr<AnaSmurf> AnaSmurf::ellipsoid(double a, double b, double c) {
  requirePositive("ellipsoid", "semi-axis a", a);
  requirePositive("ellipsoid", "semi-axis b", b);
  requirePositive("ellipsoid", "semi-axis c", c);
  const double ia = 1.0 / (a * a), ib = 1.0 / (b * b), ic = 1.0 / (c * c);
  return implicit(
      [ia, ib, ic](const auto& p) { return ia * sqr(p.x) + ib * sqr(p.y) + ic * sqr(p.z) - 1.0; },
      Bounds{Vec3(-a, -b, -c) * 1.0625, Vec3(a, b, c) * 1.0625}, {}, "ellipsoid");
}

std::shared_ptr<AnaSmurf> AnaSmurf::torus(double R, double r) {
  requirePositive("torus", "tube radius r", r);
  if (!(R > r) || !std::isfinite(R)) {
    std::ostringstream s;
    s << "torus: R must be finite and larger than r (a ring torus), got R = " << R
      << ", r = " << r;
    throw InvalidArgument(s.str());
  }
  const double k = R * R - r * r, fourR2 = 4.0 * R * R;
  // Scaled by 1 / (4 R^2) so that |grad f| is about r on the surface.
  const double scale = 1.0 / fourR2;
  const double e = 1.0625 * (R + r);
  return implicit(
      [k, fourR2, scale](const auto& p) {
        const auto rho2 = sqr(p.x) + sqr(p.y);
        return scale * (sqr(rho2 + sqr(p.z) + k) - fourR2 * rho2);
      },
      Bounds{Vec3(-e, -e, -1.0625 * r), Vec3(e, e, 1.0625 * r)}, {}, "torus");
}

std::shared_ptr<AnaSmurf> AnaSmurf::cylinder(double radius, double halfLength) {
  requirePositive("cylinder", "radius", radius);
  requirePositive("cylinder", "halfLength", halfLength);
  const double r2 = radius * radius, e = 1.0625 * radius;
  return implicit([r2](const auto& p) { return sqr(p.x) + sqr(p.y) - r2; },
                  Bounds{Vec3(-e, -e, -halfLength), Vec3(e, e, halfLength)}, {}, "cylinder");
}

std::shared_ptr<AnaSmurf> AnaSmurf::plane(double halfSize) {
  requirePositive("plane", "halfSize", halfSize);
  return implicit([](const auto& p) { return p.z + 0.0 * p.x; },
                  Bounds{Vec3(-halfSize, -halfSize, -halfSize), Vec3(halfSize)}, {}, "plane");
}

std::shared_ptr<AnaSmurf> AnaSmurf::saddle(double halfSize) {
  requirePositive("saddle", "halfSize", halfSize);
  const double zMax = 0.5 * halfSize * halfSize * 1.0625;
  return implicit([](const auto& p) { return 0.5 * (sqr(p.x) - sqr(p.y)) - p.z; },
                  Bounds{Vec3(-halfSize, -halfSize, -zMax), Vec3(halfSize, halfSize, zMax)}, {},
                  "saddle");
}

std::shared_ptr<AnaSmurf> AnaSmurf::tangleCube() {
  return implicit(
      [](const auto& p) {
        return pow(p.x, 4) - 5.0 * sqr(p.x) + pow(p.y, 4) - 5.0 * sqr(p.y) + pow(p.z, 4) -
               5.0 * sqr(p.z) + 11.8;
      },
      cube(Vec3(0.0), 3.0), {}, "tanglecube");
}

std::shared_ptr<AnaSmurf> AnaSmurf::parametricSphere(Vec3 center, double radius) {
  requirePositive("parametric sphere", "radius", radius);
  return parametric(
      [center, radius](const auto& u, const auto& v) {
        using T = std::decay_t<decltype(u)>;
        const T su = sin(u);
        return Vec3T<T>{center.x + radius * (su * cos(v)), center.y + radius * (su * sin(v)),
                        center.z + radius * cos(u)};
      },
      ParamDomain{0.0, kPi, 0.0, 2.0 * kPi, false, true}, {}, "parametric sphere");
}

std::shared_ptr<AnaSmurf> AnaSmurf::parametricTorus(double R, double r) {
  requirePositive("parametric torus", "tube radius r", r);
  if (!(R > r)) throw InvalidArgument("parametric torus: R must be larger than r");
  return parametric(
      [R, r](const auto& u, const auto& v) {
        using T = std::decay_t<decltype(u)>;
        const T w = R + r * cos(v);
        return Vec3T<T>{w * cos(u), w * sin(u), r * sin(v)};
      },
      ParamDomain{0.0, 2.0 * kPi, 0.0, 2.0 * kPi, true, true}, {}, "parametric torus");
}

std::shared_ptr<AnaSmurf> AnaSmurf::enneper(double extent) {
  requirePositive("enneper", "extent", extent);
  return parametric(
      [](const auto& u, const auto& v) {
        using T = std::decay_t<decltype(u)>;
        return Vec3T<T>{u - pow(u, 3) / 3.0 + u * sqr(v), v - pow(v, 3) / 3.0 + v * sqr(u),
                        sqr(u) - sqr(v)};
      },
      ParamDomain{-extent, extent, -extent, extent, false, false}, {}, "enneper");
}

std::vector<std::string> AnaSmurf::builtinNames() {
  return {"sphere",     "ellipsoid",        "torus",           "cylinder", "plane", "saddle",
          "tanglecube", "parametric-sphere", "parametric-torus", "enneper"};
}

std::shared_ptr<AnaSmurf> AnaSmurf::builtin(const std::string& name) {
  if (name == "sphere") return sphere(Vec3(0.0), 1.0);
  if (name == "ellipsoid") return ellipsoid(1.0, 2.0, 3.0);
  if (name == "torus") return torus(1.0, 0.4);
  if (name == "cylinder") return cylinder(1.0, 2.0);
  if (name == "plane") return plane(2.0);
  if (name == "saddle") return saddle(1.5);
  if (name == "tanglecube") return tangleCube();
  if (name == "parametric-sphere") return parametricSphere(Vec3(0.0), 1.0);
  if (name == "parametric-torus") return parametricTorus(1.0, 0.4);
  if (name == "enneper") return enneper(1.5);
  std::string known;
  for (const auto& n : builtinNames()) known += (known.empty() ? "" : ", ") + n;
  throw InvalidArgument("unknown surface '" + name + "'; known surfaces: " + known);
}

}  // namespace smurf

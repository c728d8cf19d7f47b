#pragma once
// A closed-form real-root solver for quartics (Ferrari's method through the resolvent cubic,
// Cardano / trigonometric cubic), each root polished by Newton's method on the original
// polynomial. Used as the reference in tests (with long double) and as the peer in the
// hit-list benchmark (with double). Not part of the library.

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

namespace smurf::testing {

// Largest real root of m^3 + a m^2 + b m + c.
template <class F>
F largestCubicRoot(F a, F b, F c) {
  const F P = b - a * a / 3;
  const F Q = 2 * a * a * a / 27 - a * b / 3 + c;
  const F disc = Q * Q / 4 + P * P * P / 27;
  F z;
  if (disc > 0) {
    const F s = std::sqrt(disc);
    z = std::cbrt(-Q / 2 + s) + std::cbrt(-Q / 2 - s);
  } else if (P < 0) {
    const F arg = std::clamp<F>((3 * Q / (2 * P)) * std::sqrt(-3 / P), -1, 1);
    z = 2 * std::sqrt(-P / 3) * std::cos(std::acos(arg) / 3);
  } else {
    z = std::cbrt(-Q);
  }
  F m = z - a / 3;
  for (int i = 0; i < 3; ++i) {
    const F f = ((m + a) * m + b) * m + c;
    const F d = (3 * m + 2 * a) * m + b;
    if (d == 0) break;
    m -= f / d;
  }
  return m;
}

// Real roots of c4 t^4 + c3 t^3 + c2 t^2 + c1 t + c0 (c4 != 0), sorted.
template <class F>
std::vector<F> solveQuartic(F c4, F c3, F c2, F c1, F c0) {
  const F b = c3 / c4, c = c2 / c4, d = c1 / c4, e = c0 / c4;
  const F p = c - 3 * b * b / 8;
  const F q = d - b * c / 2 + b * b * b / 8;
  const F r = e - b * d / 4 + b * b * c / 16 - 3 * b * b * b * b / 256;
  std::vector<F> ys;
  auto quadratic = [&ys](F B, F C) {  // y^2 + B y + C
    const F disc = B * B - 4 * C;
    if (disc < 0) return;
    const F s = std::sqrt(disc);
    const F q0 = -(B + std::copysign(s, B)) / 2;
    if (q0 != 0) {
      ys.push_back(q0);
      ys.push_back(C / q0);
    } else {
      ys.push_back(0);
      ys.push_back(0);
    }
  };
  const F m = largestCubicRoot<F>(p, p * p / 4 - r, -q * q / 8);
  if (m > 0) {
    const F s = std::sqrt(2 * m);
    quadratic(-s, p / 2 + m + q / (2 * s));
    quadratic(s, p / 2 + m - q / (2 * s));
  } else {  // q == 0: biquadratic in y
    const F disc = p * p - 4 * r;
    if (disc >= 0) {
      for (F y2 : {(-p + std::sqrt(disc)) / 2, (-p - std::sqrt(disc)) / 2}) {
        if (y2 >= 0) {
          ys.push_back(std::sqrt(y2));
          ys.push_back(-std::sqrt(y2));
        }
      }
    }
  }
  std::vector<F> roots;
  for (F y : ys) {
    F t = y - b / 4;
    for (int i = 0; i < 4; ++i) {  // polish on the original polynomial
      const F f = (((c4 * t + c3) * t + c2) * t + c1) * t + c0;
      const F df = ((4 * c4 * t + 3 * c3) * t + 2 * c2) * t + c1;
      if (df == 0) break;
      const F nt = t - f / df;
      if (!std::isfinite(nt)) break;
      t = nt;
    }
    roots.push_back(t);
  }
  std::sort(roots.begin(), roots.end());
  return roots;
}

// Ray parameters where origin + t dir meets the torus (|x|^2 + R^2 - r^2)^2 = 4 R^2 (x^2 + y^2).
// The quartic f(o + t d) of the torus around z with radii R, r: coefficients of t^0 .. t^4.
template <class F>
std::array<F, 5> torusQuartic(F ox, F oy, F oz, F dx, F dy, F dz, F R, F r) {
  const F A = dx * dx + dy * dy + dz * dz;
  const F B = 2 * (ox * dx + oy * dy + oz * dz);
  const F C = ox * ox + oy * oy + oz * oz + R * R - r * r;
  const F D = dx * dx + dy * dy, E = 2 * (ox * dx + oy * dy), G = ox * ox + oy * oy;
  const F k = 4 * R * R;
  return {C * C - k * G, 2 * B * C - k * E, B * B + 2 * A * C - k * D, 2 * A * B, A * A};
}

// Real roots along the ray o + t d of the torus, sorted.
template <class F>
std::vector<F> torusRoots(F ox, F oy, F oz, F dx, F dy, F dz, F R, F r) {
  const std::array<F, 5> c = torusQuartic(ox, oy, oz, dx, dy, dz, R, r);
  return solveQuartic<F>(c[4], c[3], c[2], c[1], c[0]);
}

}  // namespace smurf::testing

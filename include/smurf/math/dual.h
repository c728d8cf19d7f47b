#pragma once
/// @file
/// Forward-mode automatic differentiation in one variable: a value and its derivative.
/// Used along a ray, F(t) = f(origin + t * direction), with T = double for Newton
/// refinement and T = Interval for the derivative bound that proves a root unique.

#include "smurf/math/functions.h"
#include "smurf/math/interval.h"

namespace smurf {

template <class T>
struct Dual {
  T v{};  ///< value
  T d{};  ///< derivative

  constexpr Dual() = default;
  constexpr Dual(double c) : v(c), d(0.0) {}  // NOLINT(google-explicit-constructor)
  constexpr Dual(const T& value, const T& deriv) : v(value), d(deriv) {}

  friend Dual operator+(const Dual& a) { return a; }
  friend Dual operator-(const Dual& a) { return {-a.v, -a.d}; }
  friend Dual operator+(const Dual& a, const Dual& b) { return {a.v + b.v, a.d + b.d}; }
  friend Dual operator-(const Dual& a, const Dual& b) { return {a.v - b.v, a.d - b.d}; }
  friend Dual operator*(const Dual& a, const Dual& b) { return {a.v * b.v, a.v * b.d + a.d * b.v}; }
  friend Dual operator/(const Dual& a, const Dual& b) {
    const T q = a.v / b.v;
    return {q, (a.d - q * b.d) / b.v};
  }
  friend Dual operator+(const Dual& a, double c) { return {a.v + c, a.d}; }
  friend Dual operator+(double c, const Dual& a) { return {c + a.v, a.d}; }
  friend Dual operator-(const Dual& a, double c) { return {a.v - c, a.d}; }
  friend Dual operator-(double c, const Dual& a) { return {c - a.v, -a.d}; }
  friend Dual operator*(const Dual& a, double c) { return {a.v * c, a.d * c}; }
  friend Dual operator*(double c, const Dual& a) { return {c * a.v, c * a.d}; }
  friend Dual operator/(const Dual& a, double c) { return {a.v / c, a.d / c}; }
  friend Dual operator/(double c, const Dual& a) { return Dual(c) / a; }
  Dual& operator+=(const Dual& b) { return *this = *this + b; }
  Dual& operator-=(const Dual& b) { return *this = *this - b; }
  Dual& operator*=(const Dual& b) { return *this = *this * b; }
  Dual& operator/=(const Dual& b) { return *this = *this / b; }
};

template <class T>
Dual<T> sqr(const Dual<T>& a) {
  return {sqr(a.v), T(2.0) * a.v * a.d};
}
template <class T>
Dual<T> sqrt(const Dual<T>& a) {
  const T s = sqrt(a.v);
  return {s, a.d / (T(2.0) * s)};
}
template <class T>
Dual<T> exp(const Dual<T>& a) {
  const T e = exp(a.v);
  return {e, e * a.d};
}
template <class T>
Dual<T> log(const Dual<T>& a) {
  return {log(a.v), a.d / a.v};
}
template <class T>
Dual<T> sin(const Dual<T>& a) {
  return {sin(a.v), cos(a.v) * a.d};
}
template <class T>
Dual<T> cos(const Dual<T>& a) {
  return {cos(a.v), -(sin(a.v) * a.d)};
}
template <class T>
Dual<T> pow(const Dual<T>& a, int n) {
  if (n == 0) return Dual<T>(1.0);
  return {pow(a.v, n), T(static_cast<double>(n)) * pow(a.v, n - 1) * a.d};
}
/// |x| (its derivative at 0 is taken as the whole [-1, 1] for intervals, 0 for doubles).
inline Dual<double> abs(const Dual<double>& a) { return a.v < 0.0 ? -a : a; }
inline Dual<Interval> abs(const Dual<Interval>& a) {
  if (a.v.lo >= 0.0) return a;
  if (a.v.hi <= 0.0) return -a;
  return {abs(a.v), Interval(-1.0, 1.0) * a.d};
}
inline Dual<double> min(const Dual<double>& a, const Dual<double>& b) { return a.v < b.v ? a : b; }
inline Dual<double> max(const Dual<double>& a, const Dual<double>& b) { return a.v < b.v ? b : a; }
inline Dual<Interval> min(const Dual<Interval>& a, const Dual<Interval>& b) {
  if (a.v.hi <= b.v.lo) return a;
  if (b.v.hi <= a.v.lo) return b;
  return {min(a.v, b.v), Interval(std::fmin(a.d.lo, b.d.lo), std::fmax(a.d.hi, b.d.hi))};
}
inline Dual<Interval> max(const Dual<Interval>& a, const Dual<Interval>& b) {
  if (a.v.hi <= b.v.lo) return b;
  if (b.v.hi <= a.v.lo) return a;
  return {max(a.v, b.v), Interval(std::fmin(a.d.lo, b.d.lo), std::fmax(a.d.hi, b.d.hi))};
}

}  // namespace smurf

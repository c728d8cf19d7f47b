#pragma once
/// @file
/// Interval arithmetic with outward rounding, for guaranteed root isolation of template
/// callables (Knoll et al. 2009, "Fast ray tracing of arbitrary implicit surfaces with
/// interval and affine arithmetic").
///
/// Every operation returns an interval that contains the exact result for every choice of
/// arguments inside the operand intervals. Rounding is handled by widening each computed
/// bound by at least one unit in the last place (two for libm functions), which is valid
/// under round-to-nearest because the error of one operation is at most half an ulp.
/// Functions that are undefined on part of an argument interval (sqrt and log of negative
/// numbers) are evaluated on the defined part; an interval that is undefined everywhere
/// gives NaN bounds, which the ray caster reports as a NumericalError.

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace smurf {

/// A closed interval [lo, hi] of real numbers.
struct Interval {
  double lo = 0.0;
  double hi = 0.0;

  constexpr Interval() = default;
  /// The degenerate interval [x, x] (implicit, so that double constants mix in).
  constexpr Interval(double x) : lo(x), hi(x) {}  // NOLINT(google-explicit-constructor)
  constexpr Interval(double l, double h) : lo(l), hi(h) {}

  static constexpr Interval whole() {
    return {-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  }
  bool contains(double x) const { return lo <= x && x <= hi; }
  bool containsZero() const { return lo <= 0.0 && 0.0 <= hi; }
  bool isNaN() const { return std::isnan(lo) || std::isnan(hi); }
  double width() const { return hi - lo; }
  double mid() const { return 0.5 * (lo + hi); }
};

namespace interval_detail {
// One ulp (or more) below / above x; infinities stay as they are.
inline double down(double x) {
  return std::isinf(x) ? x : x - (std::fabs(x) * 0x1p-52 + 0x1p-1074);
}
inline double up(double x) { return std::isinf(x) ? x : x + (std::fabs(x) * 0x1p-52 + 0x1p-1074); }
inline Interval widen(double lo, double hi) { return {down(lo), up(hi)}; }
inline Interval widen2(double lo, double hi) { return {down(down(lo)), up(up(hi))}; }
inline Interval hull4(double a, double b, double c, double d) {
  // NaN only arises as 0 * inf (or inf / inf); it then stands for "any value".
  if (std::isnan(a) || std::isnan(b) || std::isnan(c) || std::isnan(d)) return Interval::whole();
  // std::min / std::max compile to single instructions (std::fmin would be a libm call).
  const double lo = std::min(std::min(a, b), std::min(c, d));
  const double hi = std::max(std::max(a, b), std::max(c, d));
  return widen(lo, hi);
}
}  // namespace interval_detail

inline Interval operator+(const Interval& a) { return a; }
inline Interval operator-(const Interval& a) { return {-a.hi, -a.lo}; }
inline Interval operator+(const Interval& a, const Interval& b) {
  return interval_detail::widen(a.lo + b.lo, a.hi + b.hi);
}
inline Interval operator-(const Interval& a, const Interval& b) {
  return interval_detail::widen(a.lo - b.hi, a.hi - b.lo);
}
inline Interval operator*(const Interval& a, const Interval& b) {
  return interval_detail::hull4(a.lo * b.lo, a.lo * b.hi, a.hi * b.lo, a.hi * b.hi);
}
inline Interval operator/(const Interval& a, const Interval& b) {
  if (b.containsZero()) {
    if (a.lo == 0.0 && a.hi == 0.0 && !(b.lo == 0.0 && b.hi == 0.0)) return Interval(0.0);
    return Interval::whole();
  }
  return interval_detail::hull4(a.lo / b.lo, a.lo / b.hi, a.hi / b.lo, a.hi / b.hi);
}
// Mixed with exact double constants: cheaper than converting the constant to an interval.
inline Interval operator+(const Interval& a, double c) { return interval_detail::widen(a.lo + c, a.hi + c); }
inline Interval operator+(double c, const Interval& a) { return a + c; }
inline Interval operator-(const Interval& a, double c) { return interval_detail::widen(a.lo - c, a.hi - c); }
inline Interval operator-(double c, const Interval& a) { return interval_detail::widen(c - a.hi, c - a.lo); }
inline Interval operator*(const Interval& a, double c) {
  if (std::isnan(c)) return Interval::whole();
  if (c >= 0.0) {
    const double lo = a.lo * c, hi = a.hi * c;
    if (std::isnan(lo) || std::isnan(hi)) return Interval::whole();  // 0 * inf
    return interval_detail::widen(lo, hi);
  }
  return interval_detail::widen(a.hi * c, a.lo * c);
}
inline Interval operator*(double c, const Interval& a) { return a * c; }
inline Interval operator/(const Interval& a, double c) { return a / Interval(c); }
inline Interval& operator+=(Interval& a, const Interval& b) { return a = a + b; }
inline Interval& operator-=(Interval& a, const Interval& b) { return a = a - b; }
inline Interval& operator*=(Interval& a, const Interval& b) { return a = a * b; }
inline Interval& operator/=(Interval& a, const Interval& b) { return a = a / b; }

/// x squared (tighter than x * x when x contains 0).
inline Interval sqr(const Interval& a) {
  if (a.lo >= 0.0) return interval_detail::widen(a.lo * a.lo, a.hi * a.hi);
  if (a.hi <= 0.0) return interval_detail::widen(a.hi * a.hi, a.lo * a.lo);
  const double m = std::max(-a.lo, a.hi);
  return {0.0, interval_detail::up(m * m)};
}
inline Interval abs(const Interval& a) {
  if (a.lo >= 0.0) return a;
  if (a.hi <= 0.0) return -a;
  return {0.0, std::max(-a.lo, a.hi)};
}
inline Interval min(const Interval& a, const Interval& b) {
  return {std::min(a.lo, b.lo), std::min(a.hi, b.hi)};
}
inline Interval max(const Interval& a, const Interval& b) {
  return {std::max(a.lo, b.lo), std::max(a.hi, b.hi)};
}
inline Interval sqrt(const Interval& a) {
  if (a.hi < 0.0) return {std::numeric_limits<double>::quiet_NaN(),
                          std::numeric_limits<double>::quiet_NaN()};
  return {std::max(0.0, interval_detail::down(std::sqrt(std::max(a.lo, 0.0)))),
          interval_detail::up(std::sqrt(a.hi))};
}
inline Interval exp(const Interval& a) {
  return {std::max(0.0, interval_detail::down(interval_detail::down(std::exp(a.lo)))),
          interval_detail::up(interval_detail::up(std::exp(a.hi)))};
}
inline Interval log(const Interval& a) {
  if (a.hi < 0.0) return {std::numeric_limits<double>::quiet_NaN(),
                          std::numeric_limits<double>::quiet_NaN()};
  return interval_detail::widen2(a.lo <= 0.0 ? -std::numeric_limits<double>::infinity()
                                             : std::log(a.lo),
                                 std::log(a.hi));
}
/// x to a non-negative integer power.
inline Interval pow(const Interval& a, int n) {
  if (n <= 0) return Interval(1.0);
  if (n % 2 == 0) return sqr(pow(a, n / 2));
  return n == 1 ? a : a * pow(a, n - 1);
}
inline Interval cos(const Interval& a) {
  constexpr double pi = std::numbers::pi;
  if (!(a.width() < 2.0 * pi)) return {-1.0, 1.0};
  // Extremes of cos inside [lo, hi]: maxima at 2k pi, minima at (2k+1) pi. The search
  // uses the interval widened by a few ulps, which can only make the answer wider.
  const double lo = interval_detail::down(a.lo), hi = interval_detail::up(a.hi);
  const double kMax = std::ceil(lo / (2.0 * pi));
  const double kMin = std::ceil((lo - pi) / (2.0 * pi));
  const double cl = std::cos(a.lo), ch = std::cos(a.hi);
  double rlo = std::min(cl, ch), rhi = std::max(cl, ch);
  Interval r = interval_detail::widen2(rlo, rhi);
  if (2.0 * pi * kMax <= hi) r.hi = 1.0;
  if (2.0 * pi * kMin + pi <= hi) r.lo = -1.0;
  r.lo = std::max(r.lo, -1.0);
  r.hi = std::min(r.hi, 1.0);
  return r;
}
inline Interval sin(const Interval& a) {
  // sin x = cos(x - pi/2); the shift is done in interval arithmetic so it stays enclosing.
  return cos(a - Interval(interval_detail::down(std::numbers::pi / 2),
                          interval_detail::up(std::numbers::pi / 2)));
}

}  // namespace smurf

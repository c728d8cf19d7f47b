#pragma once
/// @file
/// Polynomials in one variable with interval coefficients, as a number type for template
/// callables. Evaluated on the ray's points X(s) = X0 + s D (each coordinate a polynomial of
/// degree 1 in s), a polynomial f(x) gives its restriction F(s) = f(X(s)) exactly: every
/// coefficient interval contains the true coefficient. Ray casting then isolates the roots
/// of F in Bernstein form, which needs one evaluation of f per ray instead of one per
/// subinterval.
///
/// Operations that do not keep a polynomial a polynomial (sqrt, exp, log, sin, cos, abs,
/// min, max, division by a non-constant) and products beyond kMaxDegree give a value whose
/// `polynomial` flag is false; the coefficients of such a value mean nothing. Template
/// callables are branch-free, so one evaluation tells whether a function is a polynomial.

#include <array>

#include "smurf/math/interval.h"

namespace smurf {

struct IntervalPolynomial {
  static constexpr int kMaxDegree = 8;

  /// c[k] encloses the coefficient of s^k, for k <= degree (the rest are zero).
  std::array<Interval, kMaxDegree + 1> c{};
  /// The structural degree: the highest power an exact computation can give.
  int degree = 0;
  /// False once an operation left the polynomials of degree <= kMaxDegree.
  bool polynomial = true;

  constexpr IntervalPolynomial() = default;
  /// The constant x (implicit, so that double constants mix in).
  constexpr IntervalPolynomial(double x) { c[0] = Interval(x); }  // NOLINT(google-explicit-constructor)
  /// The constant x.
  static IntervalPolynomial constant(const Interval& x) {
    IntervalPolynomial r;
    r.c[0] = x;
    return r;
  }
  /// c0 + c1 s.
  static IntervalPolynomial linear(const Interval& c0, const Interval& c1) {
    IntervalPolynomial r;
    r.c[0] = c0;
    r.c[1] = c1;
    r.degree = 1;
    return r;
  }
  /// The value marking "not a polynomial".
  static IntervalPolynomial notPolynomial() {
    IntervalPolynomial r;
    r.polynomial = false;
    return r;
  }
  bool isConstant() const { return polynomial && degree == 0; }

  using P = IntervalPolynomial;
  friend P operator+(const P& a) { return a; }
  friend P operator-(const P& a) {
    P r = a;
    for (int k = 0; k <= a.degree; ++k) r.c[k] = -a.c[k];
    return r;
  }
  friend P operator+(const P& a, const P& b) {
    if (!a.polynomial || !b.polynomial) return notPolynomial();
    P r;
    r.degree = a.degree > b.degree ? a.degree : b.degree;
    for (int k = 0; k <= r.degree; ++k) {
      // A coefficient beyond one operand's degree is that operand's exact zero.
      r.c[k] = k > a.degree ? b.c[k] : (k > b.degree ? a.c[k] : a.c[k] + b.c[k]);
    }
    return r;
  }
  friend P operator-(const P& a, const P& b) { return a + (-b); }
  friend P operator*(const P& a, const P& b) {
    if (!a.polynomial || !b.polynomial || a.degree + b.degree > kMaxDegree) {
      return notPolynomial();
    }
    P r;
    r.degree = a.degree + b.degree;
    for (int k = 0; k <= r.degree; ++k) {
      const int lo = k > b.degree ? k - b.degree : 0, hi = k < a.degree ? k : a.degree;
      Interval sum = a.c[lo] * b.c[k - lo];
      for (int i = lo + 1; i <= hi; ++i) sum = sum + a.c[i] * b.c[k - i];
      r.c[k] = sum;
    }
    return r;
  }
  /// Division by a constant only; anything else is not a polynomial.
  friend P operator/(const P& a, const P& b) {
    if (!a.polynomial || !b.isConstant()) return notPolynomial();
    P r = a;
    for (int k = 0; k <= a.degree; ++k) r.c[k] = a.c[k] / b.c[0];
    return r;
  }
  friend P operator+(const P& a, double b) {
    P r = a;
    r.c[0] = a.c[0] + b;
    return r;
  }
  friend P operator+(double a, const P& b) { return b + a; }
  friend P operator-(const P& a, double b) { return a + (-b); }
  friend P operator-(double a, const P& b) { return (-b) + a; }
  friend P operator*(const P& a, double b) {
    P r = a;
    for (int k = 0; k <= a.degree; ++k) r.c[k] = a.c[k] * b;
    return r;
  }
  friend P operator*(double a, const P& b) { return b * a; }
  friend P operator/(const P& a, double b) { return a / constant(Interval(b)); }
  friend P operator/(double a, const P& b) { return constant(Interval(a)) / b; }
  friend P& operator+=(P& a, const P& b) { return a = a + b; }
  friend P& operator-=(P& a, const P& b) { return a = a - b; }
  friend P& operator*=(P& a, const P& b) { return a = a * b; }
  friend P& operator/=(P& a, const P& b) { return a = a / b; }
};

inline IntervalPolynomial sqr(const IntervalPolynomial& a) {
  constexpr int kMax = IntervalPolynomial::kMaxDegree;
  if (!a.polynomial || 2 * a.degree > kMax) return IntervalPolynomial::notPolynomial();
  IntervalPolynomial r;
  r.degree = 2 * a.degree;
  for (int k = 0; k <= r.degree; ++k) {
    // c_k = sum of a_i a_(k-i): the pairs i < k - i twice, the middle term squared (tighter
    // than a_i * a_i around 0).
    const int lo = k > a.degree ? k - a.degree : 0;
    Interval sum = k % 2 == 0 ? sqr(a.c[k / 2]) : Interval(0.0);
    bool first = k % 2 != 0;
    for (int i = lo; 2 * i < k; ++i) {
      const Interval p = a.c[i] * a.c[k - i];
      const Interval term(2.0 * p.lo, 2.0 * p.hi);  // doubling is exact
      sum = first ? term : sum + term;
      first = false;
    }
    r.c[k] = sum;
  }
  return r;
}
/// a to a non-negative integer power.
inline IntervalPolynomial pow(const IntervalPolynomial& a, int n) {
  if (n <= 0) return IntervalPolynomial(1.0);
  if (n % 2 == 0) return sqr(pow(a, n / 2));
  return n == 1 ? a : a * pow(a, n - 1);
}

namespace interval_polynomial_detail {
// A function of one argument: a polynomial only on a constant.
template <class G>
IntervalPolynomial ofConstant(const IntervalPolynomial& a, G g) {
  return a.isConstant() ? IntervalPolynomial::constant(g(a.c[0]))
                        : IntervalPolynomial::notPolynomial();
}
}  // namespace interval_polynomial_detail

// Not polynomial unless the argument is a constant.
inline IntervalPolynomial sqrt(const IntervalPolynomial& a) {
  return interval_polynomial_detail::ofConstant(a, [](const Interval& x) { return sqrt(x); });
}
inline IntervalPolynomial exp(const IntervalPolynomial& a) {
  return interval_polynomial_detail::ofConstant(a, [](const Interval& x) { return exp(x); });
}
inline IntervalPolynomial log(const IntervalPolynomial& a) {
  return interval_polynomial_detail::ofConstant(a, [](const Interval& x) { return log(x); });
}
inline IntervalPolynomial sin(const IntervalPolynomial& a) {
  return interval_polynomial_detail::ofConstant(a, [](const Interval& x) { return sin(x); });
}
inline IntervalPolynomial cos(const IntervalPolynomial& a) {
  return interval_polynomial_detail::ofConstant(a, [](const Interval& x) { return cos(x); });
}
inline IntervalPolynomial abs(const IntervalPolynomial& a) {
  return interval_polynomial_detail::ofConstant(a, [](const Interval& x) { return abs(x); });
}
inline IntervalPolynomial min(const IntervalPolynomial& a, const IntervalPolynomial& b) {
  return a.isConstant() && b.isConstant() ? IntervalPolynomial::constant(min(a.c[0], b.c[0]))
                                          : IntervalPolynomial::notPolynomial();
}
inline IntervalPolynomial max(const IntervalPolynomial& a, const IntervalPolynomial& b) {
  return a.isConstant() && b.isConstant() ? IntervalPolynomial::constant(max(a.c[0], b.c[0]))
                                          : IntervalPolynomial::notPolynomial();
}

}  // namespace smurf

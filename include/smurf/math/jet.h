#pragma once
/// @file
/// Forward-mode automatic differentiation to second order in N variables: value, gradient
/// and (symmetric) Hessian, exact to rounding. Used for normals and curvature of template
/// callables: N = 3 for implicit f(x, y, z), N = 2 for parametric x(u, v). Order 1 keeps the
/// value and gradient only (the same numbers, without the Hessian's work).

#include <array>

#include "smurf/math/functions.h"
#include "smurf/math/interval.h"

namespace smurf {

template <int N, class T = double, int Order = 2>
struct Jet {
  static_assert(Order == 1 || Order == 2, "Jet: order 1 or 2");
  static constexpr bool kSecond = Order == 2;
  static constexpr int kH = kSecond ? N * (N + 1) / 2 : 0;  // packed upper triangle, row by row
  T v{};
  std::array<T, N> g{};
  std::array<T, kH> h{};

  constexpr Jet() = default;
  constexpr Jet(double c) : v(c) {}  // NOLINT(google-explicit-constructor)

  /// The independent variable number i with value x.
  static Jet variable(int i, const T& x) {
    Jet j;
    j.v = x;
    j.g[i] = T(1.0);
    return j;
  }
  /// Index of H(i, j) in the packed Hessian.
  static constexpr int index(int i, int j) {
    if (i > j) std::swap(i, j);
    return i * N - i * (i - 1) / 2 + (j - i);
  }
  const T& hessian(int i, int j) const
    requires kSecond
  {
    return h[index(i, j)];
  }

  friend Jet operator+(const Jet& a) { return a; }
  friend Jet operator-(const Jet& a) {
    Jet r;
    r.v = -a.v;
    for (int i = 0; i < N; ++i) r.g[i] = -a.g[i];
    for (int i = 0; i < kH; ++i) r.h[i] = -a.h[i];
    return r;
  }
  friend Jet operator+(const Jet& a, const Jet& b) {
    Jet r;
    r.v = a.v + b.v;
    for (int i = 0; i < N; ++i) r.g[i] = a.g[i] + b.g[i];
    for (int i = 0; i < kH; ++i) r.h[i] = a.h[i] + b.h[i];
    return r;
  }
  friend Jet operator-(const Jet& a, const Jet& b) { return a + (-b); }
  friend Jet operator*(const Jet& a, const Jet& b) {
    Jet r;
    r.v = a.v * b.v;
    for (int i = 0; i < N; ++i) r.g[i] = a.v * b.g[i] + a.g[i] * b.v;
    if constexpr (kSecond) {
      for (int i = 0, k = 0; i < N; ++i) {
        for (int j = i; j < N; ++j, ++k) {
          r.h[k] = a.v * b.h[k] + a.h[k] * b.v + a.g[i] * b.g[j] + a.g[j] * b.g[i];
        }
      }
    }
    return r;
  }
  friend Jet operator/(const Jet& a, const Jet& b) { return a * reciprocal(b); }
  friend Jet operator+(const Jet& a, double c) {
    Jet r = a;
    r.v = a.v + T(c);
    return r;
  }
  friend Jet operator+(double c, const Jet& a) { return a + c; }
  friend Jet operator-(const Jet& a, double c) { return a + (-c); }
  friend Jet operator-(double c, const Jet& a) { return (-a) + c; }
  friend Jet operator*(const Jet& a, double c) {
    Jet r;
    r.v = a.v * T(c);
    for (int i = 0; i < N; ++i) r.g[i] = a.g[i] * T(c);
    for (int i = 0; i < kH; ++i) r.h[i] = a.h[i] * T(c);
    return r;
  }
  friend Jet operator*(double c, const Jet& a) { return a * c; }
  friend Jet operator/(const Jet& a, double c) { return a * (1.0 / c); }
  friend Jet operator/(double c, const Jet& a) { return reciprocal(a) * c; }
  Jet& operator+=(const Jet& b) { return *this = *this + b; }
  Jet& operator-=(const Jet& b) { return *this = *this - b; }
  Jet& operator*=(const Jet& b) { return *this = *this * b; }
  Jet& operator/=(const Jet& b) { return *this = *this / b; }

  /// g(a) by the chain rule, given g, g' and g'' at a.v (g'' unused at order 1).
  static Jet chain(const Jet& a, const T& f0, const T& f1, const T& f2) {
    Jet r;
    r.v = f0;
    for (int i = 0; i < N; ++i) r.g[i] = f1 * a.g[i];
    if constexpr (kSecond) {
      for (int i = 0, k = 0; i < N; ++i) {
        for (int j = i; j < N; ++j, ++k) r.h[k] = f1 * a.h[k] + f2 * a.g[i] * a.g[j];
      }
    } else {
      (void)f2;
    }
    return r;
  }
  static Jet reciprocal(const Jet& a) {
    const T inv = T(1.0) / a.v;
    return chain(a, inv, -(inv * inv), kSecond ? T(2.0) * inv * inv * inv : T{});
  }
};

// Each function passes its second derivative only to jets that keep one (order 2).
template <int N, class T, int O>
Jet<N, T, O> sqr(const Jet<N, T, O>& a) {
  return Jet<N, T, O>::chain(a, a.v * a.v, T(2.0) * a.v, T(2.0));
}
template <int N, class T, int O>
Jet<N, T, O> sqrt(const Jet<N, T, O>& a) {
  const T s = sqrt(a.v);
  const T d1 = T(0.5) / s;
  return Jet<N, T, O>::chain(a, s, d1, O == 2 ? -(d1 / (T(2.0) * a.v)) : T{});
}
template <int N, class T, int O>
Jet<N, T, O> exp(const Jet<N, T, O>& a) {
  const T e = exp(a.v);
  return Jet<N, T, O>::chain(a, e, e, e);
}
template <int N, class T, int O>
Jet<N, T, O> log(const Jet<N, T, O>& a) {
  const T inv = T(1.0) / a.v;
  return Jet<N, T, O>::chain(a, log(a.v), inv, O == 2 ? -(inv * inv) : T{});
}
template <int N, class T, int O>
Jet<N, T, O> sin(const Jet<N, T, O>& a) {
  const T s = sin(a.v);
  return Jet<N, T, O>::chain(a, s, cos(a.v), -s);
}
template <int N, class T, int O>
Jet<N, T, O> cos(const Jet<N, T, O>& a) {
  const T c = cos(a.v);
  return Jet<N, T, O>::chain(a, c, -sin(a.v), -c);
}
template <int N, class T, int O>
Jet<N, T, O> pow(const Jet<N, T, O>& a, int n) {
  if (n == 0) return Jet<N, T, O>(1.0);
  if (n == 1) return a;
  const double dn = n;
  return Jet<N, T, O>::chain(a, pow(a.v, n), T(dn) * pow(a.v, n - 1),
                             O == 2 ? T(dn * (dn - 1.0)) * pow(a.v, n - 2) : T{});
}
template <int N, int O>
Jet<N, double, O> abs(const Jet<N, double, O>& a) {
  return a.v < 0.0 ? -a : a;
}
template <int N, int O>
Jet<N, double, O> min(const Jet<N, double, O>& a, const Jet<N, double, O>& b) {
  return a.v < b.v ? a : b;
}
template <int N, int O>
Jet<N, double, O> max(const Jet<N, double, O>& a, const Jet<N, double, O>& b) {
  return a.v < b.v ? b : a;
}

}  // namespace smurf

#pragma once
// Plain double-precision real-root isolation of a polynomial by its Sturm sequence, as a
// textbook (or a user who writes it once) does it: the chain p, p', -rem(...), sign
// variations counted at the ends of an interval, bisection until each piece holds one root,
// then Newton's method safeguarded by bisection on the polynomial. No rounding control: a
// remainder coefficient below a relative 1e-12 counts as zero. The peer of the hit-list
// benchmark; not part of the library.

#include <array>
#include <cmath>
#include <vector>

namespace smurf::testing {

template <int Max>
class SturmIsolator {
 public:
  /// The polynomial c[0] + c[1] t + ... + c[n] t^n (c[n] != 0, n <= Max).
  SturmIsolator(const double* c, int n) {
    Poly p;
    p.n = n;
    for (int k = 0; k <= n; ++k) p.c[k] = c[k];
    chain_[0] = p;
    Poly dp;
    dp.n = n - 1;
    for (int k = 1; k <= n; ++k) dp.c[k - 1] = k * c[k];
    chain_[1] = dp;
    size_ = 2;
    while (size_ <= Max && chain_[size_ - 1].n > 0) {
      Poly r = remainder(chain_[size_ - 2], chain_[size_ - 1]);
      if (r.n < 0) break;  // the zero polynomial: a multiple root
      for (int k = 0; k <= r.n; ++k) r.c[k] = -r.c[k];
      chain_[size_++] = r;
    }
  }

  /// The distinct real roots in (a, b], sorted, each to full double precision.
  void roots(double a, double b, std::vector<double>& out) const {
    isolate(a, b, variations(a), variations(b), out, 0);
  }

 private:
  struct Poly {
    int n = -1;  // degree; -1 is the zero polynomial
    std::array<double, Max + 1> c{};
  };

  static double eval(const Poly& p, double x) {
    double r = p.c[p.n];
    for (int k = p.n - 1; k >= 0; --k) r = r * x + p.c[k];
    return r;
  }

  static Poly remainder(Poly a, const Poly& b) {
    double scale = 0.0;
    for (int k = 0; k <= a.n; ++k) scale = std::fmax(scale, std::fabs(a.c[k]));
    while (a.n >= b.n) {
      const double q = a.c[a.n] / b.c[b.n];
      const int shift = a.n - b.n;
      for (int k = 0; k <= b.n; ++k) a.c[k + shift] -= q * b.c[k];
      --a.n;
    }
    while (a.n >= 0 && std::fabs(a.c[a.n]) <= 1e-12 * scale) --a.n;
    return a;
  }

  int variations(double x) const {
    int v = 0;
    double last = 0.0;
    for (int i = 0; i < size_; ++i) {
      const double y = eval(chain_[i], x);
      if (y == 0.0) continue;
      if (last != 0.0 && (y < 0.0) != (last < 0.0)) ++v;
      last = y;
    }
    return v;
  }

  void isolate(double a, double b, int va, int vb, std::vector<double>& out, int depth) const {
    const int count = va - vb;
    if (count <= 0) return;
    if (count == 1) {
      out.push_back(refine(a, b));
      return;
    }
    const double m = 0.5 * (a + b);
    if (depth > 60 || m <= a || m >= b) {  // a cluster narrower than the doubles
      out.push_back(m);
      return;
    }
    const int vm = variations(m);
    isolate(a, m, va, vm, out, depth + 1);
    isolate(m, b, vm, vb, out, depth + 1);
  }

  double refine(double a, double b) const {
    const Poly& p = chain_[0];
    const Poly& dp = chain_[1];
    double fa = eval(p, a);
    double x = 0.5 * (a + b);
    for (int i = 0; i < 100; ++i) {
      const double f = eval(p, x);
      if (f == 0.0) return x;
      if ((f < 0.0) == (fa < 0.0)) {
        a = x;
        fa = f;
      } else {
        b = x;
      }
      double next = x - f / eval(dp, x);
      if (!(next > a && next < b)) next = 0.5 * (a + b);
      if (std::fabs(next - x) <= 4e-16 * std::fabs(x) || b - a <= 4e-16 * std::fabs(x)) return next;
      x = next;
    }
    return x;
  }

  std::array<Poly, Max + 2> chain_{};
  int size_ = 0;
};

}  // namespace smurf::testing

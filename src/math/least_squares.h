#pragma once
// Small dense least squares by Householder QR (internal): the fits of the mesh curvature
// estimators, tens of rows and up to 15 columns, solved once per vertex.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace smurf::detail {

// Solves A x = B in the least-squares sense when A has at least as many rows as columns,
// and for the least-norm solution otherwise (Rossl & Kobbelt's Eq. 5, both cases). A is
// rows x cols, column-major; B is rows x rhs, column-major; X receives cols x rhs.
// Over-determined systems have their columns scaled to unit length first, so `rcond` bounds
// the ratio of the smallest to the largest diagonal entry of R of the scaled matrix: below
// it the system counts as ill-conditioned and false is returned. The workspace is reused.
class LeastSquares {
 public:
  bool solve(const std::vector<double>& A, int rows, int cols, const std::vector<double>& B,
             int rhs, std::vector<double>& X, double rcond) {
    if (rows <= 0 || cols <= 0) return false;
    X.assign(std::size_t(cols) * rhs, 0.0);
    scale_.assign(cols, 0.0);
    for (int j = 0; j < cols; ++j) {
      double s = 0.0;
      for (int i = 0; i < rows; ++i) s += A[idx(i, j, rows)] * A[idx(i, j, rows)];
      if (!(s > 0.0)) return false;  // a basis function that vanishes on every point
      scale_[j] = 1.0 / std::sqrt(s);
    }
    if (rows >= cols) {
      // QR of the scaled A; R x' = Q^T B; x = scale x'.
      m_ = rows;
      n_ = cols;
      q_.resize(std::size_t(rows) * cols);
      for (int j = 0; j < cols; ++j) {
        for (int i = 0; i < rows; ++i) q_[idx(i, j, rows)] = A[idx(i, j, rows)] * scale_[j];
      }
      if (!factor(rcond)) return false;
      b_ = B;
      for (int c = 0; c < rhs; ++c) {
        applyQt(&b_[std::size_t(c) * rows]);
        for (int k = cols - 1; k >= 0; --k) {
          double s = b_[std::size_t(c) * rows + k];
          for (int j = k + 1; j < cols; ++j) s -= q_[idx(k, j, rows)] * X[std::size_t(c) * cols + j];
          X[std::size_t(c) * cols + k] = s / diag_[k];
        }
        for (int j = 0; j < cols; ++j) X[std::size_t(c) * cols + j] *= scale_[j];
      }
      return true;
    }
    // Under-determined: no column scaling (it would change which solution has least norm):
    // QR of A^T = Q R, so A = R^T Q^T and the least-norm solution of A x = B is Q R^-T B.
    std::fill(scale_.begin(), scale_.end(), 1.0);
    m_ = cols;
    n_ = rows;
    q_.resize(std::size_t(cols) * rows);
    for (int i = 0; i < rows; ++i) {
      for (int j = 0; j < cols; ++j) q_[idx(j, i, cols)] = A[idx(i, j, rows)] * scale_[j];
    }
    if (!factor(rcond)) return false;
    y_.resize(cols);
    for (int c = 0; c < rhs; ++c) {
      std::fill(y_.begin(), y_.end(), 0.0);
      for (int k = 0; k < rows; ++k) {
        double s = B[std::size_t(c) * rows + k];
        for (int j = 0; j < k; ++j) s -= q_[idx(j, k, cols)] * y_[j];
        y_[k] = s / diag_[k];
      }
      applyQ(y_.data());
      for (int j = 0; j < cols; ++j) X[std::size_t(c) * cols + j] = y_[j] * scale_[j];
    }
    return true;
  }

 private:
  static std::size_t idx(int i, int j, int ld) { return std::size_t(j) * ld + i; }

  // Householder QR of q_ (m_ x n_, m_ >= n_) in place: R above the diagonal (diagonal in
  // diag_), reflectors below it (with their leading entries in head_).
  bool factor(double rcond) {
    diag_.assign(n_, 0.0);
    head_.assign(n_, 0.0);
    double largest = 0.0;
    for (int k = 0; k < n_; ++k) {
      double norm = 0.0;
      for (int i = k; i < m_; ++i) norm += q_[idx(i, k, m_)] * q_[idx(i, k, m_)];
      norm = std::sqrt(norm);
      const double akk = q_[idx(k, k, m_)];
      const double alpha = akk > 0.0 ? -norm : norm;
      diag_[k] = alpha;
      largest = std::max(largest, std::fabs(alpha));
      if (!(std::fabs(alpha) > rcond * largest) || largest == 0.0) return false;
      head_[k] = akk - alpha;  // reflector v = (akk - alpha, a_{k+1,k}, ...)
      const double vv = head_[k] * head_[k] + (norm * norm - akk * akk);
      for (int j = k + 1; j < n_; ++j) {
        double d = head_[k] * q_[idx(k, j, m_)];
        for (int i = k + 1; i < m_; ++i) d += q_[idx(i, k, m_)] * q_[idx(i, j, m_)];
        const double f = 2.0 * d / vv;
        q_[idx(k, j, m_)] -= f * head_[k];
        for (int i = k + 1; i < m_; ++i) q_[idx(i, j, m_)] -= f * q_[idx(i, k, m_)];
      }
      vnorm_.resize(n_);
      vnorm_[k] = vv;
    }
    return true;
  }
  // x <- H_k x for one reflector.
  void reflect(int k, double* x) const {
    double d = head_[k] * x[k];
    for (int i = k + 1; i < m_; ++i) d += q_[idx(i, k, m_)] * x[i];
    const double f = 2.0 * d / vnorm_[k];
    x[k] -= f * head_[k];
    for (int i = k + 1; i < m_; ++i) x[i] -= f * q_[idx(i, k, m_)];
  }
  void applyQt(double* x) const {
    for (int k = 0; k < n_; ++k) reflect(k, x);
  }
  void applyQ(double* x) const {
    for (int k = n_ - 1; k >= 0; --k) reflect(k, x);
  }

  int m_ = 0, n_ = 0;
  std::vector<double> q_, diag_, head_, vnorm_, scale_, b_, y_;
};

// Four doubles as one value (a GCC vector), for fits that run four at once in its lanes, and
// a comparison's result on them (each lane all ones or zero).
constexpr int kLanes = 4;
typedef double Lanes __attribute__((vector_size(kLanes * sizeof(double))));
typedef long LaneMask __attribute__((vector_size(kLanes * sizeof(long))));

// Whether solveNormalEquations' systems are still solvable: a bool for one system, a
// LaneMask for four in lanes.
template <class T> struct SolveResult {
  using type = bool;
  static void setAll(bool& ok) { ok = true; }
};
template <> struct SolveResult<Lanes> {
  using type = LaneMask;
  static void setAll(LaneMask& ok) { ok = ~LaneMask{}; }
};
inline bool noneOk(bool ok) { return !ok; }
inline bool noneOk(const LaneMask& ok) {
  for (int i = 0; i < kLanes; ++i) {
    if (ok[i]) return false;
  }
  return true;
}

// Solves the normal equations G X = R of a least-squares fit in place (G symmetric positive
// definite, n x n row-major, only its upper triangle read; R n x rhs row-major, overwritten
// by X) by an LDL^T factorisation. Only the last `wanted` unknowns are solved for; the rows
// of R before them are left holding intermediate values. False when a pivot falls below
// rcond^2 times its diagonal entry of G, i.e. below rcond^2 for G scaled to unit diagonal
// (whose pivots are those of G divided by the diagonal): the fit's columns are nearly
// dependent (G and R are clobbered then). Cheaper than QR by about a factor three for the
// tall fits of the estimators. The sizes are compile-time and the loops unrolled (with
// rolled loops the row updates are dominated by their bounds); LDL^T rather than Cholesky
// because the pivots form a chain, and a square root on it doubles the chain's latency.
//
// With T = Lanes, four independent systems in the lanes of each entry: each lane computes
// exactly what the double version computes for its system (the same operations in the same
// order); the answer is whether any lane succeeded, and `lanesOk` (when given) receives the
// lanes' mask of success (a failed lane's X is garbage). The pivot chain, which bounds one
// system's time, is then shared by four.
template <int n, int rhs = 1, class T = double>
[[gnu::always_inline]] inline bool solveNormalEquations(T* G, T* r, double rcond, int wanted = n,
                                                        typename SolveResult<T>::type* lanesOk = nullptr) {
  static_assert(n >= 1 && rhs >= 1);
  typename SolveResult<T>::type ok;  // every lane (or the one system) still solvable
  SolveResult<T>::setAll(ok);
  auto answer = [&] {
    if (lanesOk) *lanesOk = ok;
    return !noneOk(ok);
  };
  T diagonal[n], inverse[n];
  for (int i = 0; i < n; ++i) {
    diagonal[i] = G[i * n + i];
    ok &= diagonal[i] > 0.0;
    if (noneOk(ok)) return answer();
  }
  // G = U^T D U with U unit upper triangular, and U^T z = r alongside, row by row: each
  // pivot row updates the rows below it at once (independent, contiguous inner loops, where
  // a dot-product formulation would chain every step on the previous one). Row k of G ends
  // as D_kk, U_k,k+1 ... U_k,n-1; row k of r as z_k.
  const double minPivot = rcond * rcond;
#pragma GCC unroll 32
  for (int k = 0; k < n; ++k) {
    T* gk = G + k * n;
    const T* zk = r + k * rhs;
    ok &= gk[k] > minPivot * diagonal[k];
    if (noneOk(ok)) return answer();
    inverse[k] = 1.0 / gk[k];
#pragma GCC unroll 32
    for (int i = k + 1; i < n; ++i) {
      T* gi = G + i * n;
      const T f = gk[i] * inverse[k];  // U_ki
#pragma GCC unroll 32
      for (int j = i; j < n; ++j) gi[j] -= f * gk[j];
      for (int c = 0; c < rhs; ++c) r[i * rhs + c] -= f * zk[c];
    }
#pragma GCC unroll 32
    for (int j = k + 1; j < n; ++j) gk[j] *= inverse[k];
  }
  // D y = z, then U x = y from the last unknown back, column by column.
  const int first = wanted < 0 || wanted > n ? 0 : n - wanted;
  for (int i = first; i < n; ++i) {
    for (int c = 0; c < rhs; ++c) r[i * rhs + c] *= inverse[i];
  }
  for (int i = n - 1; i > first; --i) {
    const T* xi = r + i * rhs;
    for (int j = first; j < i; ++j) {
      const T u = G[j * n + i];
      for (int c = 0; c < rhs; ++c) r[j * rhs + c] -= u * xi[c];
    }
  }
  return answer();
}

}  // namespace smurf::detail

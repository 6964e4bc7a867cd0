#include "solvers/planning/kkt/block_tridiagonal_ldlt.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>

#include <Eigen/Core>

extern "C" {
// LAPACK (Fortran ABI; the trailing size_t is the hidden length of the character argument).
// Bounded Bunch-Kaufman in the "rook-kernel" storage (D's off-diagonal in e, L in plain
// triangular form): its solve, dsytrs_3, works with BLAS-3 triangular solves.
void dsytrf_rk_(const char* uplo, const int* n, double* a, const int* lda, double* e, int* ipiv,
                double* work, const int* lwork, int* info, std::size_t uplo_len);
void dsytrs_3_(const char* uplo, const int* n, const int* nrhs, const double* a, const int* lda,
               const double* e, const int* ipiv, double* b, const int* ldb, int* info,
               std::size_t uplo_len);
}

namespace landkit::solvers::kkt {
namespace {

using MatMap = Eigen::Map<Eigen::MatrixXd>;
using ConstMatMap = Eigen::Map<const Eigen::MatrixXd>;
using VecMap = Eigen::Map<Eigen::VectorXd>;
using ConstVecMap = Eigen::Map<const Eigen::VectorXd>;

}  // namespace

void BunchKaufmanLower(int n, double* a, double* e, int* ipiv) {
  // LAPACK dsytf2's pivot choice (Bunch-Kaufman, alpha = (1 + sqrt(17)) / 8 bounds the
  // element growth), stored as dsytrf_rk stores its factors: every interchange is also
  // applied to the rows of the columns of L already computed, D's off-diagonal goes to e and
  // L is exactly the strictly lower triangle of a.
  const double alpha = (1.0 + std::sqrt(17.0)) / 8.0;
  auto at = [a, n](int i, int j) -> double& { return a[i + static_cast<size_t>(j) * n]; };
  std::fill(e, e + n, 0.0);
  int k = 0;
  while (k < n) {
    int kstep = 1, kp = k;
    const double absakk = std::abs(at(k, k));
    int imax = k;
    double colmax = 0.0;
    if (k + 1 < n) {
      Eigen::Index idx = 0;
      colmax = ConstVecMap(&at(k + 1, k), n - k - 1).cwiseAbs().maxCoeff(&idx);
      imax = k + 1 + static_cast<int>(idx);
    }
    if (!(std::max(absakk, colmax) > 0.0)) {
      // Zero (or NaN) column: a zero 1x1 pivot, no elimination; the caller reports it.
      ipiv[k] = k + 1;
      k += 1;
      continue;
    }
    if (absakk < alpha * colmax) {
      // Largest off-diagonal magnitude in row / column imax of the trailing matrix.
      double rowmax = 0.0;
      for (int j = k; j < imax; ++j) rowmax = std::max(rowmax, std::abs(at(imax, j)));
      if (imax + 1 < n) {
        rowmax = std::max(rowmax, ConstVecMap(&at(imax + 1, imax), n - imax - 1).cwiseAbs().maxCoeff());
      }
      if (absakk >= alpha * colmax * (colmax / rowmax)) {
        kp = k;
      } else if (std::abs(at(imax, imax)) >= alpha * rowmax) {
        kp = imax;
      } else {
        kp = imax;
        kstep = 2;
      }
    }
    const int kk = k + kstep - 1;
    if (kp != kk) {
      // Symmetric interchange of kk and kp in the trailing matrix (lower triangle) ...
      for (int i = kp + 1; i < n; ++i) std::swap(at(i, kk), at(i, kp));
      for (int j = kk + 1; j < kp; ++j) std::swap(at(j, kk), at(kp, j));
      std::swap(at(kk, kk), at(kp, kp));
      if (kstep == 2) std::swap(at(k + 1, k), at(kp, k));
      // ... and of the rows of the finished columns of L.
      for (int j = 0; j < k; ++j) std::swap(at(kk, j), at(kp, j));
    }
    if (kstep == 1) {
      const double d = at(k, k);
      const int m = n - k - 1;
      if (m > 0) {
        double* x = &at(k + 1, k);
        const double r = 1.0 / d;
        for (int j = 0; j < m; ++j) {  // A22 -= x x^T / d, lower triangle, column by column
          const double c = r * x[j];
          VecMap(&at(k + 1 + j, k + 1 + j), m - j).noalias() -= c * ConstVecMap(x + j, m - j);
        }
        VecMap(x, m) *= r;
      }
      ipiv[k] = kp + 1;
    } else {
      // 2x2 pivot D = [d11 d21; d21 d22] (dsytf2's scaled inverse).
      double d21 = at(k + 1, k);
      const double d11 = at(k + 1, k + 1) / d21;
      const double d22 = at(k, k) / d21;
      const double t = 1.0 / (d11 * d22 - 1.0);
      d21 = t / d21;
      const int m = n - k - 2;
      if (m > 0) {
        double* w0 = &at(k + 2, k);
        double* w1 = &at(k + 2, k + 1);
        for (int j = 0; j < m; ++j) {  // A22 -= W D^{-1} W^T, W = [w0 w1]
          const double wk = d21 * (d11 * w0[j] - w1[j]);
          const double wkp1 = d21 * (d22 * w1[j] - w0[j]);
          VecMap(&at(k + 2 + j, k + 2 + j), m - j).noalias() -=
              wk * ConstVecMap(w0 + j, m - j) + wkp1 * ConstVecMap(w1 + j, m - j);
        }
        for (int j = 0; j < m; ++j) {  // L = W D^{-1}
          const double wk = d21 * (d11 * w0[j] - w1[j]);
          const double wkp1 = d21 * (d22 * w1[j] - w0[j]);
          w0[j] = wk;
          w1[j] = wkp1;
        }
      }
      e[k] = at(k + 1, k);
      at(k + 1, k) = 0.0;
      ipiv[k] = -(k + 1);
      ipiv[k + 1] = -(kp + 1);
    }
    k += kstep;
  }
}

void BlockTridiagonalLdlt::Setup(const std::vector<int>& sizes,
                                 const std::vector<std::vector<int>>& coupling_rows,
                                 const std::vector<std::vector<int>>& coupling_cols) {
  const size_t num = sizes.size();
  if (num == 0 || coupling_rows.size() + 1 < num || coupling_cols.size() + 1 < num) {
    throw std::invalid_argument("BlockTridiagonalLdlt::Setup: inconsistent stage lists");
  }
  sizes_ = sizes;
  rows_.assign(coupling_rows.begin(), coupling_rows.begin() + (num - 1));
  cols_.assign(coupling_cols.begin(), coupling_cols.begin() + (num - 1));
  a_off_.assign(num, 0);
  b_off_.assign(num, 0);
  x_off_.assign(num, 0);
  ipiv_off_.assign(num, 0);
  size_t a_total = 0, b_total = 0, ipiv_total = 0;
  dim_ = 0;
  max_n_ = 0;
  for (size_t s = 0; s < num; ++s) {
    const int n = sizes_[s];
    if (n <= 0) throw std::invalid_argument("BlockTridiagonalLdlt::Setup: empty stage");
    a_off_[s] = a_total;
    a_total += static_cast<size_t>(n) * n;
    ipiv_off_[s] = ipiv_total;
    ipiv_total += n;
    x_off_[s] = dim_;
    dim_ += n;
    max_n_ = std::max(max_n_, n);
    if (s + 1 < num) {
      b_off_[s] = b_total;
      b_total += rows_[s].size() * cols_[s].size();
      for (int r : rows_[s]) {
        if (r < 0 || r >= sizes_[s + 1]) throw std::invalid_argument("coupling row out of range");
      }
      for (int c : cols_[s]) {
        if (c < 0 || c >= n) throw std::invalid_argument("coupling column out of range");
      }
    }
  }
  a_.assign(a_total, 0.0);
  b_.assign(b_total, 0.0);
  ipiv_.assign(ipiv_total, 0);
  e_.assign(ipiv_total, 0.0);
  work_.assign(static_cast<size_t>(max_n_) * 2, 0.0);
  work2_.assign(static_cast<size_t>(max_n_) * std::max<size_t>(1, max_n_), 0.0);
  lwork_.assign(static_cast<size_t>(max_n_) * 64, 0.0);
  work3_.assign(static_cast<size_t>(max_n_) * max_n_, 0.0);
  work4_.assign(static_cast<size_t>(max_n_) * max_n_, 0.0);
}

void BlockTridiagonalLdlt::Zero() {
  std::fill(a_.begin(), a_.end(), 0.0);
  std::fill(b_.begin(), b_.end(), 0.0);
}

BlockTridiagonalLdlt::Status BlockTridiagonalLdlt::Factor(double pivot_tol) {
  num_pos_ = num_neg_ = num_zero_ = 0;
  min_rel_pivot_ = std::numeric_limits<double>::infinity();
  Status status = Status::kOk;
  const int num = NumStages();
  const char uplo = 'L';
  const int lwork = static_cast<int>(lwork_.size());
  for (int s = 0; s < num; ++s) {
    const int n = sizes_[s];
    double* a = a_.data() + a_off_[s];
    int* ipiv = ipiv_.data() + ipiv_off_[s];
    double max_abs = 0.0;
    for (int j = 0; j < n; ++j) {
      for (int i = j; i < n; ++i) max_abs = std::max(max_abs, std::abs(a[i + j * n]));
    }
    double* e = e_.data() + ipiv_off_[s];
    if (kernel_ == BlockKernel::kLapack) {
      int info = 0;
      dsytrf_rk_(&uplo, &n, a, &n, e, ipiv, lwork_.data(), &lwork, &info, 1);
      if (info < 0) throw std::logic_error("dsytrf_rk: invalid argument");
    } else {
      BunchKaufmanLower(n, a, e, ipiv);
    }
    const double scale = max_abs > 0.0 ? max_abs : 1.0;
    // Inertia of the block diagonal D: 1x1 pivots by sign, 2x2 pivots by their eigenvalues.
    for (int k = 0; k < n;) {
      if (ipiv[k] > 0) {
        const double d = a[k + k * n];
        const double rel = std::abs(d) / scale;
        min_rel_pivot_ = std::min(min_rel_pivot_, rel);
        if (d > 0.0) {
          ++num_pos_;
        } else if (d < 0.0) {
          ++num_neg_;
        } else {
          ++num_zero_;
        }
        if (!(rel > pivot_tol)) status = Status::kTinyPivot;
        k += 1;
      } else {
        const double p = a[k + k * n], q = e[k], r = a[(k + 1) + (k + 1) * n];
        const double mean = 0.5 * (p + r);
        const double radius = std::hypot(0.5 * (p - r), q);
        const double l1 = mean + radius, l2 = mean - radius;
        // Smallest |eigenvalue| without cancellation: |det| / |largest eigenvalue|.
        const double det = p * r - q * q;
        const double big = std::max(std::abs(l1), std::abs(l2));
        const double small = big > 0.0 ? std::abs(det) / big : 0.0;
        const double rel = small / scale;
        min_rel_pivot_ = std::min(min_rel_pivot_, rel);
        if (det < 0.0) {
          ++num_pos_;
          ++num_neg_;
        } else if (det > 0.0) {
          if (mean > 0.0) {
            num_pos_ += 2;
          } else {
            num_neg_ += 2;
          }
        } else {
          ++num_zero_;
          if (mean > 0.0) ++num_pos_; else ++num_neg_;
        }
        if (!(rel > pivot_tol)) status = Status::kTinyPivot;
        k += 2;
      }
    }
    if (status != Status::kOk) return status;  // the Schur complements would be garbage
    if (s + 1 == num) break;
    const std::vector<int>& rows = rows_[s];
    const std::vector<int>& cols = cols_[s];
    const int nr = static_cast<int>(rows.size()), nc = static_cast<int>(cols.size());
    if (nr == 0 || nc == 0) continue;
    // U = B_s S_s^{-1} B_s^T = V^T D^{-1} V with V = L^{-1} P^T E_J B_s^T (S_s = P L D L^T
    // P^T): one unit-lower triangular solve with |R| right-hand sides, no inverse columns.
    ConstMatMap bs(b_.data() + b_off_[s], nr, nc);
    MatMap v(work3_.data(), n, nr);
    v.setZero();
    for (int j = 0; j < nc; ++j) v.row(cols[j]) = bs.col(j).transpose();
    for (int k = 0; k < n; ++k) {  // P^T, in the order dsytrf_rk applied the interchanges
      const int kp = std::abs(ipiv[k]) - 1;
      if (kp != k) v.row(k).swap(v.row(kp));
    }
    ConstMatMap l(a, n, n);
    l.triangularView<Eigen::UnitLower>().solveInPlace(v);
    MatMap y(work4_.data(), n, nr);  // D^{-1} V
    for (int k = 0; k < n;) {
      if (ipiv[k] > 0) {
        y.row(k) = v.row(k) / a[k + k * n];
        k += 1;
      } else {
        const double p = a[k + k * n], q = e[k], r = a[(k + 1) + (k + 1) * n];
        const double det = p * r - q * q;
        y.row(k) = (r * v.row(k) - q * v.row(k + 1)) / det;
        y.row(k + 1) = (p * v.row(k + 1) - q * v.row(k)) / det;
        k += 2;
      }
    }
    MatMap u(work2_.data(), nr, nr);
    u.noalias() = v.transpose() * y;
    const int n1 = sizes_[s + 1];
    double* a1 = a_.data() + a_off_[s + 1];
    for (int jb = 0; jb < nr; ++jb) {
      for (int ia = jb; ia < nr; ++ia) {
        a1[rows[ia] + static_cast<size_t>(rows[jb]) * n1] -= u(ia, jb);
      }
    }
  }
  return status;
}

void BlockTridiagonalLdlt::SolveBlock(int s, double* x) const {
  const int n = sizes_[s];
  const double* a = a_.data() + a_off_[s];
  if (kernel_ == BlockKernel::kLapack) {
    const char uplo = 'L';
    const int one = 1;
    int info = 0;
    dsytrs_3_(&uplo, &n, &one, a, &n, e_.data() + ipiv_off_[s], ipiv_.data() + ipiv_off_[s], x,
              &n, &info, 1);
    return;
  }
  // dsytrs_3's steps: P^T, L^{-1}, D^{-1}, L^{-T}, P.
  const int* ipiv = ipiv_.data() + ipiv_off_[s];
  const double* e = e_.data() + ipiv_off_[s];
  for (int k = 0; k < n; ++k) {
    const int kp = std::abs(ipiv[k]) - 1;
    if (kp != k) std::swap(x[k], x[kp]);
  }
  ConstMatMap l(a, n, n);
  VecMap v(x, n);
  l.triangularView<Eigen::UnitLower>().solveInPlace(v);
  for (int k = 0; k < n;) {
    if (ipiv[k] > 0) {
      x[k] /= a[k + k * n];
      k += 1;
    } else {
      const double p = a[k + k * n], q = e[k], r = a[(k + 1) + (k + 1) * n];
      const double det = p * r - q * q;
      const double x0 = x[k], x1 = x[k + 1];
      x[k] = (r * x0 - q * x1) / det;
      x[k + 1] = (p * x1 - q * x0) / det;
      k += 2;
    }
  }
  l.transpose().triangularView<Eigen::UnitUpper>().solveInPlace(v);
  for (int k = n - 1; k >= 0; --k) {
    const int kp = std::abs(ipiv[k]) - 1;
    if (kp != k) std::swap(x[k], x[kp]);
  }
}

void BlockTridiagonalLdlt::Solve(double* x) const {
  const int num = NumStages();
  // Forward: u_s = S_s^{-1} (b_s - B_{s-1} u_{s-1}).
  for (int s = 0; s < num; ++s) {
    double* xs = x + x_off_[s];
    SolveBlock(s, xs);
    if (s + 1 == num) break;
    const std::vector<int>& rows = rows_[s];
    const std::vector<int>& cols = cols_[s];
    const int nr = static_cast<int>(rows.size()), nc = static_cast<int>(cols.size());
    const double* bs = b_.data() + b_off_[s];
    double* next = x + x_off_[s + 1];
    for (int j = 0; j < nc; ++j) {
      const double uj = xs[cols[j]];
      if (uj == 0.0) continue;
      const double* col = bs + static_cast<size_t>(j) * nr;
      for (int i = 0; i < nr; ++i) next[rows[i]] -= col[i] * uj;
    }
  }
  // Backward: x_s = u_s - S_s^{-1} B_s^T x_{s+1}.
  for (int s = num - 2; s >= 0; --s) {
    const int n = sizes_[s];
    const std::vector<int>& rows = rows_[s];
    const std::vector<int>& cols = cols_[s];
    const int nr = static_cast<int>(rows.size()), nc = static_cast<int>(cols.size());
    if (nr == 0 || nc == 0) continue;
    const double* bs = b_.data() + b_off_[s];
    const double* next = x + x_off_[s + 1];
    double* v = work_.data();
    std::fill(v, v + n, 0.0);
    for (int j = 0; j < nc; ++j) {
      const double* col = bs + static_cast<size_t>(j) * nr;
      double t = 0.0;
      for (int i = 0; i < nr; ++i) t += col[i] * next[rows[i]];
      v[cols[j]] = t;
    }
    SolveBlock(s, v);
    double* xs = x + x_off_[s];
    for (int i = 0; i < n; ++i) xs[i] -= v[i];
  }
}

}  // namespace landkit::solvers::kkt

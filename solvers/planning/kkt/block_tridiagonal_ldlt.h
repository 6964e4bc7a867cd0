// Dense block-tridiagonal LDL^T of a symmetric (indefinite) matrix
//
//   M = [ A_0  B_0^T               ]
//       [ B_0  A_1   B_1^T         ]
//       [      B_1   A_2   ...     ]
//
// factored stage by stage: S_0 = A_0, S_{s+1} = A_{s+1} - B_s S_s^{-1} B_s^T, each S_s by
// LAPACK's bounded Bunch-Kaufman LDL^T (dsytrf_rk, symmetric pivoting with 1x1 and 2x2
// pivots; its solve dsytrs_3 uses BLAS-3). No inverse is formed: with S_s = P L D L^T P^T
// the update is V^T D^{-1} V, V = L^{-1} P^T B_s^T, one unit-lower triangular solve with
// |R_s| right-hand sides (only the rows J_s of P^T B_s^T start nonzero). The
// inertia of M is the sum of the inertias of the block pivots (Sylvester's law of inertia
// applied to the block LDL^T). Coupling blocks are stored compactly: B_s only on the rows
// R_s of stage s+1 and the columns J_s of stage s that the sparsity pattern can touch.
//
// Usage: Setup() once per pattern, then per matrix: Zero(), fill the LOWER triangle of each
// A_s (column-major, leading dimension n_s) and every compact B_s (|R_s| x |J_s|,
// column-major), Factor(), then Solve() any number of right-hand sides.
// No allocation after Setup().
#pragma once

#include <cstddef>
#include <vector>

namespace landkit::solvers::kkt {

// Bunch-Kaufman LDL^T of one dense symmetric n x n block, in place (lower triangle,
// column-major, leading dimension n), with LAPACK dsytf2's pivot choice and dsytrf_rk's
// output format (so dsytrs_3 solves with it): P^T A P = L D L^T, L unit lower in the strict
// lower triangle of a, D's diagonal on a's diagonal, D's 2x2 off-diagonals in e[k] (e[k+1]
// = 0), ipiv 1-based (> 0: 1x1 pivot, rows k and ipiv[k]-1 interchanged; a 2x2 pivot at k,
// k+1 has ipiv[k] = -(k+1), ipiv[k+1] = -(p+1): rows k+1 and p interchanged). A zero
// column gives a zero 1x1 pivot. Written for the small blocks here (12..60): level-2
// updates vectorized by Eigen, no LAPACK call overhead.
void BunchKaufmanLower(int n, double* a, double* e, int* ipiv);

class BlockTridiagonalLdlt {
 public:
  // Kernel of the block pivots: landkit's own Bunch-Kaufman (default) or LAPACK's
  // dsytrf_rk (bounded Bunch-Kaufman; kept for comparison in tests and benchmarks).
  enum class BlockKernel { kEigen, kLapack };
  void SetBlockKernel(BlockKernel k) { kernel_ = k; }

  enum class Status {
    kOk,
    kTinyPivot,  // a block pivot is zero or below pivot_tol relative to its block: the
                 // stage-wise factorization is not trustworthy (the whole matrix may still
                 // be regular); callers fall back to a globally pivoted factorization
  };

  // sizes[s] = n_s > 0; coupling_rows[s] / coupling_cols[s] for s < S-1: sorted local
  // indices R_s in stage s+1 and J_s in stage s.
  void Setup(const std::vector<int>& sizes, const std::vector<std::vector<int>>& coupling_rows,
             const std::vector<std::vector<int>>& coupling_cols);

  int NumStages() const { return static_cast<int>(sizes_.size()); }
  int Size(int s) const { return sizes_[s]; }
  int Dimension() const { return dim_; }
  const std::vector<int>& CouplingRows(int s) const { return rows_[s]; }
  const std::vector<int>& CouplingCols(int s) const { return cols_[s]; }

  void Zero();
  double* Diagonal(int s) { return a_.data() + a_off_[s]; }
  double* Coupling(int s) { return b_.data() + b_off_[s]; }

  // pivot_tol: a pivot block whose smallest |eigenvalue| is below pivot_tol * max|S_s| is
  // reported as kTinyPivot.
  Status Factor(double pivot_tol);
  int NumPositive() const { return num_pos_; }
  int NumNegative() const { return num_neg_; }
  int NumZero() const { return num_zero_; }
  // Smallest relative pivot seen in the last Factor() (diagnostic).
  double MinRelativePivot() const { return min_rel_pivot_; }

  // x (Dimension(), stage-major) holds the right-hand side on entry, the solution on exit.
  void Solve(double* x) const;

 private:
  void SolveBlock(int s, double* x) const;  // x = S_s^{-1} x with the factors of block s

  std::vector<int> sizes_;
  std::vector<std::vector<int>> rows_, cols_;
  std::vector<std::size_t> a_off_, b_off_, x_off_;
  std::vector<double> a_, b_;       // A_s (then S_s factored), compact B_s
  std::vector<int> ipiv_;
  std::vector<double> e_;           // off-diagonal of the 2x2 pivots (dsytrf_rk storage)
  std::vector<double> work3_, work4_;  // V = L^{-1} P^T E_J B_s^T and D^{-1} V (n_s x |R_s|)
  std::vector<std::size_t> ipiv_off_;
  mutable std::vector<double> work_, work2_;
  std::vector<double> lwork_;
  BlockKernel kernel_ = BlockKernel::kEigen;
  int dim_ = 0;
  int max_n_ = 0;
  int num_pos_ = 0, num_neg_ = 0, num_zero_ = 0;
  double min_rel_pivot_ = 0.0;
};

}  // namespace landkit::solvers::kkt

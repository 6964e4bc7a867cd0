// Dense convex QP solver: the Goldfarb–Idnani dual active-set method on Eigen.
//
// Problem (z ∈ Rⁿ):
//
//   minimize    ½ zᵀ G z + gᵀ z
//   subject to  A_eq z  = b_eq     (m_eq rows)
//               A_in z ≥ b_in      (m_in rows)
//
// Constraints are given row-wise (one constraint per row of A_eq / A_in), which is how the
// whole-body controller assembles them (friction pyramid and force bounds as ≥ rows). A
// two-sided bound l ≤ c z ≤ u is written as two rows, c z ≥ l and −c z ≥ −u.
//
// Method (Goldfarb & Idnani, Math. Programming 27, 1983): start from the unconstrained
// minimizer −G⁻¹g, then add violated constraints one at a time while keeping the active set's
// multipliers dual feasible. G = L Lᵀ is factored once per solve; the active-set bookkeeping
// is J = L⁻ᵀ Q and R with L⁻¹ N_A = Q [R; 0] (N_A the active constraint normals), updated by
// Givens rotations when a constraint enters or leaves (a diagonal G, the WBC's case, is
// recognized and factored and inverted directly: the same numbers without the O(n³) loops).
// Equalities are added first and never leave. Why this method: the WBC QP is small
// (≈ 18 variables, 6 equalities, 24 inequalities), strictly convex, and solved at 500 Hz–1 kHz;
// a dual active-set method needs no feasible starting point, finishes in a handful of cheap
// rank-one updates and gives exact multipliers, where ALGLIB's dense interior point takes
// ≈ 0.5 ms (measured on the same QPs).
//
// Multipliers: at an optimum, G z + g = A_eqᵀ λ_eq + A_inᵀ λ_in with λ_in ≥ 0 and
// λ_in,i (A_in,i z − b_in,i) = 0, i.e. the Lagrangian is
// ½ zᵀGz + gᵀz − λ_eqᵀ(A_eq z − b_eq) − λ_inᵀ(A_in z − b_in).
//
// Guarantees:
// - No heap allocation inside SolveQp once the workspace is built and the result's vectors
//   already have this problem's sizes (Eigen's resize to the current size is a no-op). A
//   result reused for problems of the same size therefore never allocates; a change of
//   (n, m_eq, m_in) reallocates only the result's three vectors. The workspace itself never
//   allocates after construction for any size within its maxima. Inputs are bound through
//   Eigen::Ref: pass column-major Eigen::MatrixXd / VectorXd or blocks of them; any other
//   expression (row-major, a product, a fixed-size row vector as a matrix) makes Eigen copy
//   it into a temporary, which allocates.
// - No exceptions from SolveQp; failures are statuses.
// - The returned z, multipliers and objective are always finite (never NaN/Inf), whatever
//   the status; see QpStatus for what z is on each failure.
// - Only the lower triangle of G is read (G is assumed symmetric).
#pragma once

#include <Eigen/Core>
#include <string_view>
#include <vector>

#include "toolkit/common/enum_names.h"

namespace landkit::solvers {

enum class QpStatus {
  // KKT conditions hold to the tolerances in QpOptions; z is the (unique) minimizer.
  kOptimal,
  // The constraints admit no point: either the equalities are linearly dependent and
  // inconsistent, or an inequality cannot be satisfied together with the active set (the GI
  // primal and dual steps are both unbounded — a Farkas certificate). z is the last iterate:
  // finite, but not feasible.
  kInfeasible,
  // The Cholesky factorization of G failed (G not numerically positive definite: a pivot
  // ≤ QpOptions::pd_tolerance · max_i |G_ii|, or ≤ 0). z is zero, multipliers zero.
  kNotPositiveDefinite,
  // QpOptions::max_iterations add/drop steps were taken without reaching the optimum.
  // z is the last iterate (finite; satisfies the active constraints, possibly not the rest).
  kMaxIterations,
  // NaN/Inf in G, g, A_eq, b_eq, A_in or b_in, inconsistent dimensions, or dimensions above
  // the workspace's maxima. z is zero (of size g.size()), multipliers zero.
  kInvalidInput,
  // An iterate or multiplier became non-finite (only conceivable for data scaled so badly
  // that a step overflows; never observed in the tests). z is zero, multipliers zero.
  kNumericalError,
};

// Short stable names, e.g. for CSV columns and logs.
inline constexpr common::EnumSpelling<QpStatus> kQpStatusNames[] = {
    {QpStatus::kOptimal, "optimal"},
    {QpStatus::kInfeasible, "infeasible"},
    {QpStatus::kNotPositiveDefinite, "not_positive_definite"},
    {QpStatus::kMaxIterations, "max_iterations"},
    {QpStatus::kInvalidInput, "invalid_input"},
    {QpStatus::kNumericalError, "numerical_error"},
};
std::string_view QpStatusName(QpStatus status);

struct QpOptions {
  // Upper bound on active-set changes (each constraint addition or removal counts one).
  int max_iterations = 1000;
  // An inequality counts as violated when its residual normalized by the row norm,
  // (a_iᵀz − b_i)/‖a_i‖, is below −feasibility_tolerance·(1 + |b_i|/‖a_i‖ + ‖z‖∞); the same
  // test decides whether a linearly dependent equality is consistent (redundant) or not.
  double feasibility_tolerance = 1e-10;
  // A constraint normal is treated as linearly dependent on the active set when the part of
  // L⁻¹a outside the active span is below dependency_tolerance·‖L⁻¹a‖.
  double dependency_tolerance = 1e-10;
  // Cholesky pivots (squared diagonal of L) below pd_tolerance · max_i |G_ii| mean "G is not
  // positive definite".
  double pd_tolerance = 1e-14;
  // Rows with ‖a_i‖ below this are zero rows: always satisfied if b_i ≤ 0 (ignored), else
  // the problem is infeasible. Equalities likewise with |b_i| against the tolerance.
  double zero_row_tolerance = 1e-14;
};

struct QpResult {
  QpStatus status = QpStatus::kInvalidInput;
  // Static human-readable explanation of the status (never null, never allocated).
  const char* message = "";
  // Active-set changes taken (additions + removals, equalities included).
  int iterations = 0;
  // ½ zᵀGz + gᵀz at the returned z (0 when z is zero because of a failure).
  double objective = 0.0;
  Eigen::VectorXd z;          // n
  Eigen::VectorXd lambda_eq;  // m_eq, sign free; 0 for a dropped redundant equality
  Eigen::VectorXd lambda_in;  // m_in, ≥ 0, 0 for inactive rows
  // Active inequality rows at the returned z (entries < num_active_inequalities valid).
  int num_active_inequalities = 0;
  // Equalities found linearly dependent on earlier ones and consistent, hence skipped.
  int num_redundant_equalities = 0;
};

// Scratch space for SolveQp, sized once for maximum dimensions; allocates only in the
// constructor (O(max_variables² + (max_variables + max_equalities + max_inequalities))
// doubles). One workspace per concurrent caller; not thread-safe.
class QpWorkspace {
 public:
  // Throws common::InternalError if any maximum is negative or max_variables is 0.
  QpWorkspace(int max_variables, int max_equalities, int max_inequalities);

  int max_variables() const { return max_variables_; }
  int max_equalities() const { return max_equalities_; }
  int max_inequalities() const { return max_inequalities_; }

 private:
  friend class GoldfarbIdnani;
  int max_variables_;
  int max_equalities_;
  int max_inequalities_;
  Eigen::MatrixXd L_;       // Cholesky factor of G (lower triangle)
  Eigen::MatrixXd J_;       // L⁻ᵀ Q, n × n
  Eigen::MatrixXd R_;       // upper triangular, q × q in the top-left block
  Eigen::VectorXd d_;       // Jᵀ a_p
  Eigen::VectorXd z_dir_;   // primal step direction
  Eigen::VectorXd r_;       // dual step direction (active set)
  Eigen::VectorXd u_;       // multipliers of the active set, in active order
  Eigen::VectorXd z_;       // current iterate
  Eigen::VectorXd a_;       // the entering constraint's normal, contiguous copy
  Eigen::VectorXd s_in_;    // A_in z − b_in
  Eigen::VectorXd row_norm_in_;  // ‖A_in,i‖
  std::vector<int> active_;      // active constraints in order: eq index, or m_eq + in index
  std::vector<char> in_active_;  // per inequality: currently active
};

// Solves the QP above. G: n × n (lower triangle read), g: n, A_eq: m_eq × n, b_eq: m_eq,
// A_in: m_in × n, b_in: m_in (pass 0-row matrices for absent constraint sets). Writes every
// field of *result (resizing its vectors to n, m_eq, m_in) and returns result->status.
// Never throws; allocation as described at the top of this file.
QpStatus SolveQp(const Eigen::Ref<const Eigen::MatrixXd>& G,
                 const Eigen::Ref<const Eigen::VectorXd>& g,
                 const Eigen::Ref<const Eigen::MatrixXd>& A_eq,
                 const Eigen::Ref<const Eigen::VectorXd>& b_eq,
                 const Eigen::Ref<const Eigen::MatrixXd>& A_in,
                 const Eigen::Ref<const Eigen::VectorXd>& b_in, const QpOptions& options,
                 QpWorkspace& workspace, QpResult* result);

}  // namespace landkit::solvers

// Goldfarb–Idnani dual active-set QP solver. See qp_solver.h for the problem, the
// guarantees and the multiplier convention.
//
// Notation (Goldfarb & Idnani 1983): G = L Lᵀ; N the n × q matrix of active constraint
// normals; L⁻¹ N = Q [R; 0] with Q orthogonal and R upper triangular; J = L⁻ᵀ Q = [J1 J2]
// (J1: the first q columns). For an entering normal a: d = Jᵀ a, primal direction
// z_dir = J2 d2 (= the change of the minimizer per unit multiplier of a, restricted to the
// active constraints), dual direction r = R⁻¹ d1 (the change of the active multipliers, with
// the sign convention u_A ← u_A − t r). Full step t2 = −s_a / (aᵀ z_dir) = −s_a / ‖d2‖²
// makes a active; partial step t1 = min over active inequalities with r_j > 0 of u_j / r_j
// drops the blocking one.
//
// All loops below run on top-left blocks of the workspace's max-size storage, so no size
// change of any Eigen object happens during a solve (hence no allocation). Products use
// noalias() so Eigen never materializes a temporary.
#include "solvers/control/qp_solver.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "toolkit/common/error.h"

namespace landkit::solvers {

std::string_view QpStatusName(QpStatus status) { return common::EnumName(kQpStatusNames, status); }

QpWorkspace::QpWorkspace(int max_variables, int max_equalities, int max_inequalities)
    : max_variables_(max_variables),
      max_equalities_(max_equalities),
      max_inequalities_(max_inequalities) {
  if (max_variables < 1 || max_equalities < 0 || max_inequalities < 0) {
    throw common::InternalError(
        "QpWorkspace", "need max_variables >= 1 and max_equalities, max_inequalities >= 0");
  }
  const int n = max_variables;
  L_.setZero(n, n);
  J_.setZero(n, n);
  R_.setZero(n, n);
  d_.setZero(n);
  z_dir_.setZero(n);
  r_.setZero(n);
  u_.setZero(n);
  z_.setZero(n);
  a_.setZero(n);
  s_in_.setZero(std::max(max_inequalities, 1));
  row_norm_in_.setZero(std::max(max_inequalities, 1));
  // The active set never exceeds n (its normals stay linearly independent).
  active_.assign(static_cast<size_t>(n), 0);
  in_active_.assign(static_cast<size_t>(std::max(max_inequalities, 1)), 0);
}

// One solve. Holds references to the inputs and the workspace; all state lives in the
// workspace so that constructing this object costs nothing.
class GoldfarbIdnani {
 public:
  GoldfarbIdnani(const Eigen::Ref<const Eigen::MatrixXd>& G,
                 const Eigen::Ref<const Eigen::VectorXd>& g,
                 const Eigen::Ref<const Eigen::MatrixXd>& A_eq,
                 const Eigen::Ref<const Eigen::VectorXd>& b_eq,
                 const Eigen::Ref<const Eigen::MatrixXd>& A_in,
                 const Eigen::Ref<const Eigen::VectorXd>& b_in, const QpOptions& options,
                 QpWorkspace& ws, QpResult* result)
      : G_(G),
        g_(g),
        A_eq_(A_eq),
        b_eq_(b_eq),
        A_in_(A_in),
        b_in_(b_in),
        opt_(options),
        ws_(ws),
        res_(*result),
        n_(static_cast<int>(g.size())),
        m_eq_(static_cast<int>(A_eq.rows())),
        m_in_(static_cast<int>(A_in.rows())) {}

  QpStatus Run() {
    res_.z.resize(n_);
    res_.lambda_eq.resize(m_eq_);
    res_.lambda_in.resize(m_in_);
    res_.iterations = 0;
    res_.num_active_inequalities = 0;
    res_.num_redundant_equalities = 0;

    if (!InputValid()) {
      return Fail(QpStatus::kInvalidInput,
                  "non-finite data, inconsistent dimensions or dimensions above the workspace");
    }
    if (!Factor()) {
      return Fail(QpStatus::kNotPositiveDefinite,
                  "Cholesky factorization of G failed: G is not positive definite");
    }
    InitUnconstrained();

    // Equalities first; they never leave the active set.
    for (int i = 0; i < m_eq_; ++i) {
      const char* message = nullptr;
      const QpStatus status = AddEquality(i, &message);
      if (status != QpStatus::kOptimal) return Finish(status, message);
      if (res_.iterations > opt_.max_iterations) {
        return Finish(QpStatus::kMaxIterations, "iteration limit reached adding equalities");
      }
    }
    q_eq_ = q_;

    // Row norms and zero-row screening of the inequalities.
    for (int i = 0; i < m_in_; ++i) {
      const double norm = A_in_.row(i).norm();
      ws_.row_norm_in_(i) = norm;
      ws_.in_active_[static_cast<size_t>(i)] = 0;
      if (norm < opt_.zero_row_tolerance && b_in_(i) > opt_.feasibility_tolerance) {
        return Finish(QpStatus::kInfeasible, "an inequality row is zero with b_in > 0");
      }
    }

    for (;;) {
      const int p = MostViolated();
      if (p < 0) return Finish(QpStatus::kOptimal, "optimal");
      const char* message = nullptr;
      const QpStatus status = AddInequality(p, &message);
      if (status != QpStatus::kOptimal) return Finish(status, message);
    }
  }

 private:
  bool InputValid() const {
    if (n_ < 1 || G_.rows() != n_ || G_.cols() != n_) return false;
    if (b_eq_.size() != m_eq_ || b_in_.size() != m_in_) return false;
    if (m_eq_ > 0 && A_eq_.cols() != n_) return false;
    if (m_in_ > 0 && A_in_.cols() != n_) return false;
    if (n_ > ws_.max_variables_ || m_eq_ > ws_.max_equalities_ ||
        m_in_ > ws_.max_inequalities_) {
      return false;
    }
    return G_.allFinite() && g_.allFinite() && A_eq_.allFinite() && b_eq_.allFinite() &&
           A_in_.allFinite() && b_in_.allFinite();
  }

  // Cholesky G = L Lᵀ from the lower triangle of G; false if a pivot is not safely positive.
  bool Factor() {
    Eigen::MatrixXd& L = ws_.L_;
    double max_diag = 0.0;
    for (int i = 0; i < n_; ++i) max_diag = std::max(max_diag, std::abs(G_(i, i)));
    const double min_pivot = opt_.pd_tolerance * max_diag;
    // A diagonal G (the WBC's weights) gives L = diag(√G_jj): the loops below would only
    // subtract exact zeros, so skipping them produces the same bits.
    diagonal_ = true;
    for (int j = 0; j < n_ && diagonal_; ++j) {
      for (int i = j + 1; i < n_; ++i) {
        if (G_(i, j) != 0.0) {
          diagonal_ = false;
          break;
        }
      }
    }
    if (diagonal_) {
      for (int j = 0; j < n_; ++j) {
        const double pivot = G_(j, j);
        if (!(pivot > min_pivot) || !(pivot > 0.0)) return false;
        L(j, j) = std::sqrt(pivot);
        for (int i = j + 1; i < n_; ++i) L(i, j) = 0.0;
      }
      return true;
    }
    for (int j = 0; j < n_; ++j) {
      double pivot = G_(j, j);
      for (int k = 0; k < j; ++k) pivot -= L(j, k) * L(j, k);
      if (!(pivot > min_pivot) || !(pivot > 0.0)) return false;
      const double l_jj = std::sqrt(pivot);
      L(j, j) = l_jj;
      for (int i = j + 1; i < n_; ++i) {
        double v = G_(i, j);
        for (int k = 0; k < j; ++k) v -= L(i, k) * L(j, k);
        L(i, j) = v / l_jj;
      }
    }
    return true;
  }

  // J = L⁻ᵀ (upper triangular), z = −G⁻¹ g = −J Jᵀ g, empty active set.
  void InitUnconstrained() {
    const Eigen::MatrixXd& L = ws_.L_;
    Eigen::MatrixXd& J = ws_.J_;
    // Row c of J is column c of L⁻¹, found by forward substitution on L x = e_c (for a
    // diagonal L the substitution adds only exact zeros: J = diag(1 / L_cc)).
    for (int c = 0; c < n_ && diagonal_; ++c) {
      for (int i = 0; i < n_; ++i) J(c, i) = 0.0;
      J(c, c) = 1.0 / L(c, c);
    }
    for (int c = 0; c < n_ && !diagonal_; ++c) {
      for (int i = 0; i < c; ++i) J(c, i) = 0.0;
      J(c, c) = 1.0 / L(c, c);
      for (int i = c + 1; i < n_; ++i) {
        double v = 0.0;
        for (int k = c; k < i; ++k) v -= L(i, k) * J(c, k);
        J(c, i) = v / L(i, i);
      }
    }
    auto Jn = J.topLeftCorner(n_, n_);
    auto d = ws_.d_.head(n_);
    auto z = ws_.z_.head(n_);
    d.noalias() = Jn.transpose() * g_;
    z.setZero();
    z.noalias() -= Jn * d;  // −(Jn d) written this way: negating a product makes a temporary
    q_ = 0;
  }

  // d = Jᵀa, z_dir = J2 d2, r = R⁻¹ d1 for the normal in ws_.a_. Returns ‖d2‖² and sets
  // *dependent when a lies (numerically) in the span of the active normals.
  double ComputeDirections(bool* dependent) {
    auto Jn = ws_.J_.topLeftCorner(n_, n_);
    auto d = ws_.d_.head(n_);
    d.noalias() = Jn.transpose() * ws_.a_.head(n_);
    const int free = n_ - q_;
    const double d2_sq = d.tail(free).squaredNorm();
    const double d_sq = d.squaredNorm();
    *dependent = free == 0 || d2_sq <= opt_.dependency_tolerance * opt_.dependency_tolerance * d_sq;
    if (*dependent) {
      ws_.z_dir_.head(n_).setZero();
    } else {
      ws_.z_dir_.head(n_).noalias() = Jn.rightCols(free) * d.tail(free);
    }
    // Back substitution R r = d1.
    const Eigen::MatrixXd& R = ws_.R_;
    for (int k = q_ - 1; k >= 0; --k) {
      double v = d(k);
      for (int j = k + 1; j < q_; ++j) v -= R(k, j) * ws_.r_(j);
      ws_.r_(k) = v / R(k, k);
    }
    return d2_sq;
  }

  // Appends the constraint whose direction data is in d_ (from ComputeDirections) to the
  // active set with multiplier u_new: Givens rotations zero d(q+1..n−1), rotating the
  // matching columns of J, and d(0..q) becomes R's new column.
  void AppendActive(int constraint_id, double u_new) {
    Eigen::MatrixXd& J = ws_.J_;
    Eigen::VectorXd& d = ws_.d_;
    for (int j = n_ - 1; j > q_; --j) {
      const double a = d(j - 1);
      const double b = d(j);
      if (b == 0.0) continue;
      const double h = std::sqrt(a * a + b * b);
      const double c = a / h;
      const double s = b / h;
      d(j - 1) = h;
      d(j) = 0.0;
      for (int row = 0; row < n_; ++row) {
        const double x = J(row, j - 1);
        const double y = J(row, j);
        J(row, j - 1) = c * x + s * y;
        J(row, j) = -s * x + c * y;
      }
    }
    for (int k = 0; k <= q_; ++k) ws_.R_(k, q_) = d(k);
    ws_.active_[static_cast<size_t>(q_)] = constraint_id;
    ws_.u_(q_) = u_new;
    ++q_;
  }

  // Removes the active constraint at position pos (an inequality, pos ≥ q_eq_): deletes
  // R's column pos and restores the triangle with Givens rotations on rows (j, j+1),
  // applied to columns (j, j+1) of J.
  void RemoveActive(int pos) {
    Eigen::MatrixXd& R = ws_.R_;
    Eigen::MatrixXd& J = ws_.J_;
    const int id = ws_.active_[static_cast<size_t>(pos)];
    ws_.in_active_[static_cast<size_t>(id - m_eq_)] = 0;
    for (int col = pos; col < q_ - 1; ++col) {
      for (int row = 0; row <= col + 1; ++row) R(row, col) = R(row, col + 1);
      ws_.active_[static_cast<size_t>(col)] = ws_.active_[static_cast<size_t>(col + 1)];
      ws_.u_(col) = ws_.u_(col + 1);
    }
    for (int j = pos; j < q_ - 1; ++j) {
      const double a = R(j, j);
      const double b = R(j + 1, j);
      if (b == 0.0) continue;
      const double h = std::sqrt(a * a + b * b);
      const double c = a / h;
      const double s = b / h;
      R(j, j) = h;
      R(j + 1, j) = 0.0;
      for (int col = j + 1; col < q_ - 1; ++col) {
        const double x = R(j, col);
        const double y = R(j + 1, col);
        R(j, col) = c * x + s * y;
        R(j + 1, col) = -s * x + c * y;
      }
      for (int row = 0; row < n_; ++row) {
        const double x = J(row, j);
        const double y = J(row, j + 1);
        J(row, j) = c * x + s * y;
        J(row, j + 1) = -s * x + c * y;
      }
    }
    --q_;
  }

  // Tolerance on a normalized residual for a row with norm `norm` and right side b.
  double Threshold(double norm, double b) const {
    return opt_.feasibility_tolerance * (1.0 + std::abs(b) / norm + z_inf_);
  }

  QpStatus AddEquality(int i, const char** message) {
    const double norm = A_eq_.row(i).norm();
    auto z = ws_.z_.head(n_);
    z_inf_ = z.lpNorm<Eigen::Infinity>();
    if (norm < opt_.zero_row_tolerance) {
      if (std::abs(b_eq_(i)) <= opt_.feasibility_tolerance) {
        ++res_.num_redundant_equalities;
        return QpStatus::kOptimal;
      }
      *message = "an equality row is zero with b_eq != 0";
      return QpStatus::kInfeasible;
    }
    ws_.a_.head(n_) = A_eq_.row(i).transpose();
    bool dependent = false;
    const double d2_sq = ComputeDirections(&dependent);
    const double s = ws_.a_.head(n_).dot(z) - b_eq_(i);
    if (dependent) {
      if (std::abs(s) / norm <= Threshold(norm, b_eq_(i))) {
        ++res_.num_redundant_equalities;
        return QpStatus::kOptimal;
      }
      *message = "equality constraints are linearly dependent and inconsistent";
      return QpStatus::kInfeasible;
    }
    const double t = -s / d2_sq;
    z.noalias() += t * ws_.z_dir_.head(n_);
    ws_.u_.head(q_).noalias() -= t * ws_.r_.head(q_);
    AppendActive(i, t);
    ++res_.iterations;
    return QpStatus::kOptimal;
  }

  // Index of the most violated inactive inequality (normalized residual), or −1.
  int MostViolated() {
    auto z = ws_.z_.head(n_);
    z_inf_ = z.lpNorm<Eigen::Infinity>();
    if (m_in_ == 0) return -1;
    auto s = ws_.s_in_.head(m_in_);
    s.noalias() = A_in_ * z;
    s -= b_in_;
    int best = -1;
    double best_value = 0.0;
    for (int i = 0; i < m_in_; ++i) {
      if (ws_.in_active_[static_cast<size_t>(i)]) continue;
      const double norm = ws_.row_norm_in_(i);
      if (norm < opt_.zero_row_tolerance) continue;  // b_i ≤ 0 checked: always satisfied
      const double v = s(i) / norm;
      if (v < -Threshold(norm, b_in_(i)) && v < best_value) {
        best_value = v;
        best = i;
      }
    }
    return best;
  }

  // Makes inequality p active (primal–dual steps, dropping blocking constraints on the way).
  QpStatus AddInequality(int p, const char** message) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    auto z = ws_.z_.head(n_);
    ws_.a_.head(n_) = A_in_.row(p).transpose();
    double u_new = 0.0;
    for (;;) {
      if (res_.iterations >= opt_.max_iterations) {
        *message = "iteration limit reached";
        return QpStatus::kMaxIterations;
      }
      bool dependent = false;
      const double d2_sq = ComputeDirections(&dependent);
      const double s_p = ws_.a_.head(n_).dot(z) - b_in_(p);

      // Partial step: the first active inequality whose multiplier reaches zero.
      double t1 = kInf;
      int block = -1;
      for (int k = q_eq_; k < q_; ++k) {
        const double r_k = ws_.r_(k);
        if (r_k > 0.0) {
          const double ratio = std::max(ws_.u_(k), 0.0) / r_k;
          if (ratio < t1) {
            t1 = ratio;
            block = k;
          }
        }
      }
      const double t2 = dependent ? kInf : std::max(-s_p, 0.0) / d2_sq;

      if (block < 0 && dependent) {
        *message = "inequality constraints are inconsistent (no feasible point)";
        return QpStatus::kInfeasible;
      }
      const double t = std::min(t1, t2);
      if (!dependent) z.noalias() += t * ws_.z_dir_.head(n_);
      ws_.u_.head(q_).noalias() -= t * ws_.r_.head(q_);
      u_new += t;
      ++res_.iterations;
      if (t2 <= t1) {
        ws_.in_active_[static_cast<size_t>(p)] = 1;
        AppendActive(m_eq_ + p, u_new);
        return QpStatus::kOptimal;
      }
      ws_.u_(block) = 0.0;
      RemoveActive(block);
    }
  }

  // Writes z, multipliers and objective from the workspace. The status may be downgraded to
  // kNumericalError if anything turned out non-finite.
  QpStatus Finish(QpStatus status, const char* message) {
    auto z = ws_.z_.head(n_);
    res_.z = z;
    res_.lambda_eq.setZero();
    res_.lambda_in.setZero();
    res_.num_active_inequalities = 0;
    for (int k = 0; k < q_; ++k) {
      const int id = ws_.active_[static_cast<size_t>(k)];
      if (id < m_eq_) {
        res_.lambda_eq(id) = ws_.u_(k);
      } else {
        res_.lambda_in(id - m_eq_) = std::max(ws_.u_(k), 0.0);
        ++res_.num_active_inequalities;
      }
    }
    // ½ zᵀGz + gᵀz from the lower triangle of G.
    double quad = 0.0;
    for (int j = 0; j < n_; ++j) {
      double col = 0.5 * G_(j, j) * z(j);
      for (int i = j + 1; i < n_; ++i) col += G_(i, j) * z(i);
      quad += z(j) * col;
    }
    res_.objective = quad + g_.dot(z);
    if (!res_.z.allFinite() || !res_.lambda_eq.allFinite() || !res_.lambda_in.allFinite() ||
        !std::isfinite(res_.objective)) {
      return Fail(QpStatus::kNumericalError, "non-finite iterate or multiplier");
    }
    res_.status = status;
    res_.message = message;
    return status;
  }

  QpStatus Fail(QpStatus status, const char* message) {
    res_.z.setZero();
    res_.lambda_eq.setZero();
    res_.lambda_in.setZero();
    res_.objective = 0.0;
    res_.num_active_inequalities = 0;
    res_.status = status;
    res_.message = message;
    return status;
  }

  const Eigen::Ref<const Eigen::MatrixXd>& G_;
  const Eigen::Ref<const Eigen::VectorXd>& g_;
  const Eigen::Ref<const Eigen::MatrixXd>& A_eq_;
  const Eigen::Ref<const Eigen::VectorXd>& b_eq_;
  const Eigen::Ref<const Eigen::MatrixXd>& A_in_;
  const Eigen::Ref<const Eigen::VectorXd>& b_in_;
  const QpOptions& opt_;
  QpWorkspace& ws_;
  QpResult& res_;
  const int n_;
  const int m_eq_;
  const int m_in_;
  int q_ = 0;        // active set size
  int q_eq_ = 0;     // active equalities (positions 0..q_eq_−1), fixed after the eq phase
  bool diagonal_ = false;  // G has no non-zero below its diagonal (Factor)
  double z_inf_ = 0.0;
};

QpStatus SolveQp(const Eigen::Ref<const Eigen::MatrixXd>& G,
                 const Eigen::Ref<const Eigen::VectorXd>& g,
                 const Eigen::Ref<const Eigen::MatrixXd>& A_eq,
                 const Eigen::Ref<const Eigen::VectorXd>& b_eq,
                 const Eigen::Ref<const Eigen::MatrixXd>& A_in,
                 const Eigen::Ref<const Eigen::VectorXd>& b_in, const QpOptions& options,
                 QpWorkspace& workspace, QpResult* result) {
  GoldfarbIdnani solver(G, g, A_eq, b_eq, A_in, b_in, options, workspace, result);
  return solver.Run();
}

}  // namespace landkit::solvers

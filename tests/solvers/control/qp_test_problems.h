// Seeded QP generators and an independent KKT checker, shared by the QP tests and the QP
// benchmark. Everything here may allocate (setup code, not the solve).
//
// Problem form as in solvers/control/qp_solver.h: min ½zᵀGz + gᵀz, A_eq z = b_eq, A_in z ≥ b_in.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>

#include "solvers/control/qp_solver.h"

namespace landkit::solvers::testing {

struct QpProblem {
  Eigen::MatrixXd G;
  Eigen::VectorXd g;
  Eigen::MatrixXd A_eq;
  Eigen::VectorXd b_eq;
  Eigen::MatrixXd A_in;
  Eigen::VectorXd b_in;
  Eigen::VectorXd z_feasible;  // a point satisfying all constraints (when constructed feasible)

  int n() const { return static_cast<int>(g.size()); }
  int m_eq() const { return static_cast<int>(b_eq.size()); }
  int m_in() const { return static_cast<int>(b_in.size()); }
};

inline Eigen::MatrixXd RandomGaussian(std::mt19937_64& rng, int rows, int cols,
                                      double sigma = 1.0) {
  std::normal_distribution<double> normal(0.0, sigma);
  Eigen::MatrixXd m(rows, cols);
  for (int j = 0; j < cols; ++j) {
    for (int i = 0; i < rows; ++i) m(i, j) = normal(rng);
  }
  return m;
}

// Random SPD matrix Q diag(λ) Qᵀ, Q Haar-like orthogonal (QR of a Gaussian matrix),
// eigenvalues log-uniform in [1/sqrt(condition), sqrt(condition)].
inline Eigen::MatrixXd RandomSpd(std::mt19937_64& rng, int n, double condition) {
  const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(RandomGaussian(rng, n, n))
                                .householderQ();
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::VectorXd lambda(n);
  const double log_c = std::log(condition);
  for (int i = 0; i < n; ++i) lambda(i) = std::exp((unit(rng) - 0.5) * log_c);
  Eigen::MatrixXd G = Q * lambda.asDiagonal() * Q.transpose();
  return 0.5 * (G + G.transpose());
}

// Generic dense QP with a known feasible point: random SPD G, Gaussian g (scaled so that
// the unconstrained minimizer violates many constraints), Gaussian constraint rows, b built
// from a random z0 so that z0 is feasible; a fraction `tight_fraction` of the inequalities
// pass exactly through z0 (degenerate-ish vertices are then likely at the optimum).
inline QpProblem MakeRandomFeasibleQp(std::mt19937_64& rng, int n, int m_eq, int m_in,
                                      double condition = 1e3, double tight_fraction = 0.3) {
  QpProblem p;
  p.G = RandomSpd(rng, n, condition);
  p.g = RandomGaussian(rng, n, 1, 10.0);
  p.A_eq = RandomGaussian(rng, m_eq, n);
  p.A_in = RandomGaussian(rng, m_in, n);
  p.z_feasible = RandomGaussian(rng, n, 1);
  p.b_eq = p.A_eq * p.z_feasible;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  p.b_in = p.A_in * p.z_feasible;
  for (int i = 0; i < m_in; ++i) {
    if (unit(rng) >= tight_fraction) p.b_in(i) -= unit(rng);
  }
  return p;
}

// The whole-body controller's QP shape (wbc.h): z = [δ_fb (6), δ_f (3 per stance
// foot)], cost diag(0.1 × 6, 1 × 3k), g = 0; equality: the floating-base rows
// A_fb δ_fb − Σ J_iᵀ δ_f,i = rhs (J_iᵀ = [I; [p_i]×], p_i the foot position relative to the
// base); inequalities per foot on f = f_plan + δ_f: f_z ≥ 0, f_z ≤ f_max, μ f_z ± f_x ≥ 0,
// μ f_z ± f_y ≥ 0 (6 rows per foot). Plans are drawn partly outside the pyramid so that the
// correction has to hit its faces.
inline QpProblem MakeWbcLikeQp(std::mt19937_64& rng, int num_feet, double mu = 0.5,
                               double f_max = 1500.0) {
  const int n = 6 + 3 * num_feet;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  QpProblem p;
  p.G = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < 6; ++i) p.G(i, i) = 0.1;
  for (int i = 6; i < n; ++i) p.G(i, i) = 1.0;
  p.g = Eigen::VectorXd::Zero(n);

  // Floating-base block of a mass matrix: mass ≈ 9 kg, inertia ≈ diag(0.07, 0.26, 0.24),
  // COM offset a few cm, plus a random SPD perturbation (leg contributions).
  const double mass = 9.0 + unit(rng);
  Eigen::Vector3d c(0.02 * normal(rng), 0.02 * normal(rng), 0.02 * normal(rng));
  Eigen::Matrix3d c_hat;
  c_hat << 0, -c.z(), c.y(), c.z(), 0, -c.x(), -c.y(), c.x(), 0;
  Eigen::MatrixXd A_fb(6, 6);
  A_fb.topLeftCorner<3, 3>() = mass * Eigen::Matrix3d::Identity();
  A_fb.topRightCorner<3, 3>() = -mass * c_hat;
  A_fb.bottomLeftCorner<3, 3>() = mass * c_hat;
  A_fb.bottomRightCorner<3, 3>() =
      Eigen::Vector3d(0.07, 0.26, 0.24).asDiagonal().toDenseMatrix() - mass * c_hat * c_hat;
  A_fb += 0.05 * RandomSpd(rng, 6, 10.0);

  Eigen::MatrixXd Jt(6, 3 * num_feet);  // Σ J_iᵀ stacked side by side
  const double hip_x[4] = {0.19, 0.19, -0.19, -0.19};
  const double hip_y[4] = {-0.1, 0.1, -0.1, 0.1};
  for (int k = 0; k < num_feet; ++k) {
    const Eigen::Vector3d pf(hip_x[k % 4] + 0.05 * normal(rng), hip_y[k % 4] + 0.03 * normal(rng),
                             -0.25 + 0.05 * normal(rng));
    Eigen::Matrix3d pf_hat;
    pf_hat << 0, -pf.z(), pf.y(), pf.z(), 0, -pf.x(), -pf.y(), pf.x(), 0;
    Jt.block(0, 3 * k, 3, 3) = Eigen::Matrix3d::Identity();
    Jt.block(3, 3 * k, 3, 3) = pf_hat;
  }
  p.A_eq.resize(6, n);
  p.A_eq.leftCols(6) = A_fb;
  p.A_eq.rightCols(3 * num_feet) = -Jt;

  // A feasible force set f0 inside the pyramid (some on its faces), a correction δ_f0 and a
  // base correction δ_fb0; the plan is f0 − δ_f0, the equality's right side follows.
  Eigen::VectorXd delta_f0(3 * num_feet), f_plan(3 * num_feet);
  for (int k = 0; k < num_feet; ++k) {
    const double fz = 20.0 + 200.0 * unit(rng);
    const double on_face = unit(rng) < 0.3 ? 1.0 : unit(rng);
    const double angle = 2.0 * M_PI * unit(rng);
    Eigen::Vector3d f0(mu * fz * on_face * std::cos(angle), mu * fz * on_face * std::sin(angle),
                       fz);
    // Keep f0 inside the pyramid |f_x|, |f_y| ≤ μ f_z (the circle above may poke out).
    f0.x() = std::clamp(f0.x(), -mu * fz, mu * fz);
    f0.y() = std::clamp(f0.y(), -mu * fz, mu * fz);
    const Eigen::Vector3d d0(30.0 * normal(rng), 30.0 * normal(rng), 40.0 * normal(rng));
    delta_f0.segment<3>(3 * k) = d0;
    f_plan.segment<3>(3 * k) = f0 - d0;
  }
  Eigen::VectorXd delta_fb0(6);
  for (int i = 0; i < 6; ++i) delta_fb0(i) = 2.0 * normal(rng);
  p.z_feasible.resize(n);
  p.z_feasible << delta_fb0, delta_f0;
  p.b_eq = p.A_eq * p.z_feasible;

  const int m_in = 6 * num_feet;
  p.A_in = Eigen::MatrixXd::Zero(m_in, n);
  p.b_in.resize(m_in);
  for (int k = 0; k < num_feet; ++k) {
    const int col = 6 + 3 * k;
    const double fx = f_plan(3 * k), fy = f_plan(3 * k + 1), fz = f_plan(3 * k + 2);
    const int r = 6 * k;
    p.A_in(r + 0, col + 2) = 1.0;  // f_z ≥ 0
    p.b_in(r + 0) = -fz;
    p.A_in(r + 1, col + 2) = -1.0;  // f_z ≤ f_max
    p.b_in(r + 1) = -(f_max - fz);
    p.A_in(r + 2, col + 2) = mu;  // μ f_z − f_x ≥ 0
    p.A_in(r + 2, col + 0) = -1.0;
    p.b_in(r + 2) = -(mu * fz - fx);
    p.A_in(r + 3, col + 2) = mu;  // μ f_z + f_x ≥ 0
    p.A_in(r + 3, col + 0) = 1.0;
    p.b_in(r + 3) = -(mu * fz + fx);
    p.A_in(r + 4, col + 2) = mu;  // μ f_z − f_y ≥ 0
    p.A_in(r + 4, col + 1) = -1.0;
    p.b_in(r + 4) = -(mu * fz - fy);
    p.A_in(r + 5, col + 2) = mu;  // μ f_z + f_y ≥ 0
    p.A_in(r + 5, col + 1) = 1.0;
    p.b_in(r + 5) = -(mu * fz + fy);
  }
  return p;
}

// KKT residuals of (z, λ_eq, λ_in) computed from the problem data alone (no solver
// internals), each scaled so that 1e-8-ish means "holds to round-off":
//   stationarity  ‖Gz + g − A_eqᵀλ_eq − A_inᵀλ_in‖∞ / (1 + ‖Gz‖∞ + ‖g‖∞)
//   primal_eq     max |A_eq z − b_eq| / (1 + ‖A_eq‖∞‖z‖∞ + ‖b_eq‖∞)
//   primal_in     max(0, −min(A_in z − b_in)) / (same scale with A_in, b_in)
//   dual          max(0, −min λ_in)
//   complementarity  max |λ_in,i (A_in,i z − b_in,i)| / (1 + ‖λ_in‖∞ (‖A_in‖∞‖z‖∞ + ‖b_in‖∞))
struct KktResiduals {
  double stationarity = 0.0;
  double primal_eq = 0.0;
  double primal_in = 0.0;
  double dual = 0.0;
  double complementarity = 0.0;
  double Max() const {
    return std::max({stationarity, primal_eq, primal_in, dual, complementarity});
  }
};

inline KktResiduals ComputeKkt(const QpProblem& p, const Eigen::VectorXd& z,
                               const Eigen::VectorXd& lambda_eq,
                               const Eigen::VectorXd& lambda_in) {
  KktResiduals k;
  const Eigen::VectorXd Gz = p.G * z;
  Eigen::VectorXd grad = Gz + p.g;
  if (p.m_eq() > 0) grad -= p.A_eq.transpose() * lambda_eq;
  if (p.m_in() > 0) grad -= p.A_in.transpose() * lambda_in;
  k.stationarity = grad.lpNorm<Eigen::Infinity>() /
                   (1.0 + Gz.lpNorm<Eigen::Infinity>() + p.g.lpNorm<Eigen::Infinity>());
  const double z_inf = z.lpNorm<Eigen::Infinity>();
  if (p.m_eq() > 0) {
    const double scale = 1.0 + p.A_eq.cwiseAbs().rowwise().sum().maxCoeff() * z_inf +
                         p.b_eq.lpNorm<Eigen::Infinity>();
    k.primal_eq = (p.A_eq * z - p.b_eq).lpNorm<Eigen::Infinity>() / scale;
  }
  if (p.m_in() > 0) {
    const double a_norm = p.A_in.cwiseAbs().rowwise().sum().maxCoeff();
    const double scale = 1.0 + a_norm * z_inf + p.b_in.lpNorm<Eigen::Infinity>();
    const Eigen::VectorXd s = p.A_in * z - p.b_in;
    k.primal_in = std::max(0.0, -s.minCoeff()) / scale;
    k.dual = std::max(0.0, -lambda_in.minCoeff());
    k.complementarity = (lambda_in.array() * s.array()).abs().maxCoeff() /
                        (1.0 + lambda_in.lpNorm<Eigen::Infinity>() *
                                   (a_norm * z_inf + p.b_in.lpNorm<Eigen::Infinity>()));
  }
  return k;
}

inline double Objective(const QpProblem& p, const Eigen::VectorXd& z) {
  return 0.5 * z.dot(p.G * z) + p.g.dot(z);
}

}  // namespace landkit::solvers::testing

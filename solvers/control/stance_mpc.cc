#include "solvers/control/stance_mpc.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "plant/rotation.h"
#include "toolkit/common/error.h"

namespace landkit::solvers {
namespace {

using plant::kNumLegs;
constexpr int kX = StanceMpc::kStateSize;

void Require(bool ok, const char* key, const std::string& what) {
  if (!ok) throw common::ConfigError("StanceMpcOptions", key, what);
}

// Rotation vector of R (world frame), angle in [0, π].
Eigen::Vector3d LogRotation(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

bool Finite(const StanceMpcState& s) {
  return s.R_WB.allFinite() && s.p_W.allFinite() && s.omega_W.allFinite() && s.v_W.allFinite();
}

}  // namespace

void StanceMpcOptions::Validate() const {
  Require(horizon_steps >= 1 && horizon_steps <= StanceMpc::kMaxSteps, "horizon_steps",
          "must be in [1, " + std::to_string(StanceMpc::kMaxSteps) + "]");
  Require(std::isfinite(dt) && dt > 0.0, "dt", "must be finite and > 0");
  Require(first_steps >= 0 && first_steps <= horizon_steps, "first_steps",
          "must be in [0, horizon_steps]");
  Require(first_steps == 0 || (std::isfinite(first_dt) && first_dt > 0.0), "first_dt",
          "must be finite and > 0");
  Require(blocks >= 1 && blocks <= std::min(horizon_steps, StanceMpc::kMaxBlocks), "blocks",
          "must be in [1, min(horizon_steps, " + std::to_string(StanceMpc::kMaxBlocks) + ")]");
  for (double w : weights) Require(std::isfinite(w) && w >= 0.0, "weights", "must be finite and >= 0");
  Require(std::isfinite(force_weight) && force_weight > 0.0, "force_weight",
          "must be finite and > 0");
  Require(std::isfinite(mu) && mu > 0.0, "mu", "must be finite and > 0");
  Require(std::isfinite(fz_min) && fz_min >= 0.0, "fz_min", "must be finite and >= 0");
  Require(std::isfinite(fz_max) && fz_max > fz_min, "fz_max", "must be finite and > fz_min");
}

StanceMpc::StanceMpc(double mass, const Eigen::Matrix3d& inertia_B, double gravity,
                     const StanceMpcOptions& options)
    : options_(options),
      mass_(mass),
      gravity_(gravity),
      inertia_B_(inertia_B),
      workspace_(3 * kNumLegs * kMaxBlocks, 0, 6 * kNumLegs * kMaxBlocks) {
  options_.Validate();
  if (!(std::isfinite(mass) && mass > 0.0)) {
    throw common::ConfigError("StanceMpc", "mass", "must be finite and > 0");
  }
  if (!(std::isfinite(gravity) && gravity > 0.0)) {
    throw common::ConfigError("StanceMpc", "gravity", "must be finite and > 0");
  }
  if (!inertia_B.allFinite() || inertia_B.determinant() <= 0.0) {
    throw common::ConfigError("StanceMpc", "inertia", "must be finite and positive definite");
  }
  const int n = options_.horizon_steps, nb = options_.blocks;
  // Block 0: the first step; blocks 1..nb-1 share the remaining n - 1 steps, the last one
  // taking the remainder.
  block_start_[0] = 0;
  if (nb > 1) {
    const int rest = n - 1, each = rest / (nb - 1);
    for (int b = 1; b < nb; ++b) block_start_[b] = 1 + (b - 1) * each;
  }
  block_start_[nb] = n;
  for (int b = 0; b < nb; ++b)
    for (int k = block_start_[b]; k < block_start_[b + 1]; ++k) block_of_step_[k] = b;
  double t = 0.0;
  for (int k = 0; k < n; ++k) {
    step_dt_[k] = k < options_.first_steps ? options_.first_dt : options_.dt;
    t += step_dt_[k];
    step_end_[k] = t;
  }
  const int max_u = 3 * kNumLegs * nb, max_in = 6 * kNumLegs * nb;
  gamma_.setZero(kX, max_u);
  qgamma_.setZero(kX, max_u);
  G_.setZero(max_u, max_u);
  g_.setZero(max_u);
  A_in_.setZero(max_in, max_u);
  b_in_.setZero(max_in);
  A_eq_.setZero(0, max_u);
  b_eq_.setZero(0);
  for (int nc = 1; nc <= kNumLegs; ++nc) {
    results_[nc].z.setZero(3 * nc * nb);
    results_[nc].lambda_eq.setZero(0);
    results_[nc].lambda_in.setZero(6 * nc * nb);
  }
  for (auto& block : block_forces_)
    for (auto& f : block) f.setZero();
}

StanceMpcStatus StanceMpc::Solve(const StanceMpcState& x0,
                                 const std::array<Eigen::Vector3d, kNumLegs>& feet_W,
                                 const StanceMask& contact, const StanceMpcState* reference,
                                 const std::array<Eigen::Vector3d, kNumLegs>* f_ref,
                                 std::array<Eigen::Vector3d, kNumLegs>* forces) noexcept {
  for (auto& f : *forces) f.setZero();
  for (auto& block : block_forces_)
    for (auto& f : block) f.setZero();
  qp_status_ = QpStatus::kInvalidInput;
  qp_iterations_ = 0;
  const int n = options_.horizon_steps, nb = options_.blocks;
  int legs[kNumLegs];
  int nc = 0;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    if (!contact[leg]) continue;
    if (!feet_W[leg].allFinite()) return StanceMpcStatus::kInvalidInput;
    legs[nc++] = leg;
  }
  if (!Finite(x0)) return StanceMpcStatus::kInvalidInput;
  for (int k = 0; k < n; ++k) {
    if (!Finite(reference[k])) return StanceMpcStatus::kInvalidInput;
    for (int i = 0; i < nc; ++i)
      if (!f_ref[k][legs[i]].allFinite()) return StanceMpcStatus::kInvalidInput;
  }
  if (nc == 0) return StanceMpcStatus::kNoContact;

  const int nu_block = 3 * nc, nu = nu_block * nb, n_in = 6 * nc * nb;
  const Eigen::Matrix3d I_W = x0.R_WB * inertia_B_ * x0.R_WB.transpose();
  const Eigen::Matrix3d I_W_inv = I_W.inverse();
  // Per-step input matrix of the contact feet (12 × 3 nc) and constant term c, for the two step
  // lengths (index 0: dt, 1: first_dt):
  // B = [dt²/2 I_W⁻¹[r]×; dt²/2 /m; dt I_W⁻¹[r]×; dt /m].
  const Eigen::Vector3d alpha0 = -I_W_inv * x0.omega_W.cross(I_W * x0.omega_W);
  const Eigen::Vector3d a0(0.0, 0.0, -gravity_);
  const int lengths = options_.first_steps > 0 ? 2 : 1;
  std::array<Eigen::Matrix<double, kX, 3 * kNumLegs>, 2> B;
  std::array<Eigen::Matrix<double, kX, 1>, 2> c;
  for (int l = 0; l < lengths; ++l) B[l].setZero();
  for (int i = 0; i < nc; ++i) {
    const Eigen::Matrix3d ang = I_W_inv * plant::Skew<double>(feet_W[legs[i]] - x0.p_W);
    for (int l = 0; l < lengths; ++l) {
      const double dt = l == 0 ? options_.dt : options_.first_dt, h = 0.5 * dt * dt;
      B[l].block<3, 3>(0, 3 * i) = h * ang;
      B[l].block<3, 3>(3, 3 * i) = (h / mass_) * Eigen::Matrix3d::Identity();
      B[l].block<3, 3>(6, 3 * i) = dt * ang;
      B[l].block<3, 3>(9, 3 * i) = (dt / mass_) * Eigen::Matrix3d::Identity();
    }
  }
  for (int l = 0; l < lengths; ++l) {
    const double dt = l == 0 ? options_.dt : options_.first_dt, h = 0.5 * dt * dt;
    c[l] << h * alpha0, h * a0, dt * alpha0, dt * a0;
  }

  // Condensation: x_k = x_free,k + Γ_k U, Γ_{k+1} = A Γ_k + B S_{block(k)}, with A Γ adding
  // dt × the rate rows to the pose rows.
  auto gamma = gamma_.topLeftCorner(kX, nu);
  auto qgamma = qgamma_.topLeftCorner(kX, nu);
  auto G = G_.topLeftCorner(nu, nu);
  auto g = g_.head(nu);
  gamma.setZero();
  G.setZero();
  g.setZero();
  Eigen::Matrix<double, kX, 1> x_free;
  x_free << Eigen::Vector3d::Zero(), x0.p_W, x0.omega_W, x0.v_W;
  Eigen::Matrix<double, kX, 1> q;
  for (int j = 0; j < kX; ++j) q(j) = options_.weights[j];
  const double alpha = options_.force_weight;
  for (int k = 0; k < n; ++k) {
    // Step k → k + 1 (length dt).
    const int l = k < options_.first_steps ? 1 : 0;
    const double dt = step_dt_[k], w = dt / options_.dt;
    gamma.topRows<3>() += dt * gamma.middleRows<3>(6);
    gamma.middleRows<3>(3) += dt * gamma.bottomRows<3>();
    x_free.head<3>() += dt * x_free.segment<3>(6);
    x_free.segment<3>(3) += dt * x_free.tail<3>();
    const int b = block_of_step_[k];
    gamma.middleCols(b * nu_block, nu_block) += B[l].leftCols(nu_block);
    x_free += c[l];
    // Cost of x_{k+1} against reference[k], weighted by the step's length.
    const StanceMpcState& r = reference[k];
    Eigen::Matrix<double, kX, 1> e;
    e << x_free.head<3>() - LogRotation(r.R_WB * x0.R_WB.transpose()),
        x_free.segment<3>(3) - r.p_W, x_free.segment<3>(6) - r.omega_W, x_free.tail<3>() - r.v_W;
    qgamma.noalias() = (w * q).asDiagonal() * gamma;
    G.noalias() += gamma.transpose() * qgamma;
    g.noalias() += qgamma.transpose() * e;
    // Force regularization of step k (its block's variables).
    for (int i = 0; i < nc; ++i) {
      const int col = b * nu_block + 3 * i;
      G.diagonal().segment<3>(col).array() += w * alpha;
      g.segment<3>(col) -= w * alpha * f_ref[k][legs[i]];
    }
  }
  // Friction pyramid and normal-force bounds per contact foot and block.
  auto A_in = A_in_.topLeftCorner(n_in, nu);
  auto b_in = b_in_.head(n_in);
  A_in.setZero();
  const double mu = options_.mu;
  int row = 0;
  for (int blk = 0; blk < nb; ++blk) {
    for (int i = 0; i < nc; ++i) {
      const int col = blk * nu_block + 3 * i;
      A_in(row, col + 2) = 1.0;
      b_in(row++) = options_.fz_min;
      A_in(row, col + 2) = -1.0;
      b_in(row++) = -options_.fz_max;
      for (int axis = 0; axis < 2; ++axis) {
        A_in(row, col + axis) = -1.0;
        A_in(row, col + 2) = mu;
        b_in(row++) = 0.0;
        A_in(row, col + axis) = 1.0;
        A_in(row, col + 2) = mu;
        b_in(row++) = 0.0;
      }
    }
  }
  QpResult& res = results_[nc];
  QpOptions qp_options;
  qp_status_ = SolveQp(G, g, A_eq_.topLeftCorner(0, nu), b_eq_.head(0), A_in, b_in, qp_options,
                       workspace_, &res);
  qp_iterations_ = res.iterations;
  if (qp_status_ != QpStatus::kOptimal) return StanceMpcStatus::kQpFailed;
  for (int blk = 0; blk < nb; ++blk)
    for (int i = 0; i < nc; ++i)
      block_forces_[blk][legs[i]] = res.z.segment<3>(blk * nu_block + 3 * i);
  *forces = block_forces_[0];
  return StanceMpcStatus::kOk;
}

}  // namespace landkit::solvers

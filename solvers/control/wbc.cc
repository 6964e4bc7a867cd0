#include "solvers/control/wbc.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include "plant/rotation.h"
#include "toolkit/common/error.h"

namespace landkit::solvers {
namespace {

using plant::kNumJoints;
using plant::kNumLegs;
using plant::kNv;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

template <typename Derived>
bool Finite(const Eigen::MatrixBase<Derived>& m) {
  return m.allFinite();
}

void RequireFinitePositive(const char* key, double value, bool allow_zero) {
  if (!std::isfinite(value) || value < 0.0 || (!allow_zero && value == 0.0)) {
    throw common::ConfigError("WbcOptions", key,
                              std::string(allow_zero ? "must be finite and >= 0"
                                                     : "must be finite and > 0") +
                                  ", got " + std::to_string(value));
  }
}

}  // namespace

void WbcOptions::Validate() const {
  RequireFinitePositive("body_position.kp", body_position.kp, true);
  RequireFinitePositive("body_position.kd", body_position.kd, true);
  RequireFinitePositive("body_orientation.kp", body_orientation.kp, true);
  RequireFinitePositive("body_orientation.kd", body_orientation.kd, true);
  RequireFinitePositive("swing_foot.kp", swing_foot.kp, true);
  RequireFinitePositive("swing_foot.kd", swing_foot.kd, true);
  RequireFinitePositive("weight_floating_base", weight_floating_base, false);
  RequireFinitePositive("weight_force", weight_force, false);
  RequireFinitePositive("mu", mu, false);
  RequireFinitePositive("fz_max", fz_max, false);
  RequireFinitePositive("pinv_threshold", pinv_threshold, false);
  for (int j = 0; j < plant::kJointsPerLeg; ++j) {
    RequireFinitePositive("joint_kp", joint_kp[j], true);
    RequireFinitePositive("joint_kd", joint_kd[j], true);
  }
  if (qp.max_iterations <= 0) {
    throw common::ConfigError("WbcOptions", "qp.max_iterations", "must be > 0");
  }
}

void WbcCommand::SetOrientationRpy(const Eigen::Vector3d& rpy) {
  R_WB = plant::RotationFromEulerZYX<double>(rpy);
}

const char* WbcStatusName(WbcStatus status) { return common::EnumName(kWbcStatusNames, status); }

plant::JointCommand WbcOutput::ToJointCommand() const {
  plant::JointCommand cmd;
  cmd.tau_ff = tau;
  cmd.q_des = q_cmd;
  cmd.qd_des = qd_cmd;
  cmd.kp = kp;
  cmd.kd = kd;
  return cmd;
}

namespace {
// The measured orientation as a unit quaternion; false (q = identity) if it is not usable.
bool UnitQuaternionOf(const Eigen::Matrix3d& R, Eigen::Quaterniond* q) noexcept {
  *q = Eigen::Quaterniond::Identity();
  if (!R.allFinite()) return false;
  Eigen::Quaterniond m(R);
  const double n = m.norm();
  if (!std::isfinite(n) || !(n > 1e-9) || !m.coeffs().allFinite()) return false;
  m.coeffs() /= n;
  if ((m.toRotationMatrix() - R).cwiseAbs().maxCoeff() > kOrientationTolerance) return false;
  *q = m;
  return true;
}
}  // namespace

bool OrientationUsable(const Eigen::Matrix3d& R_WB) noexcept {
  Eigen::Quaterniond q;
  return UnitQuaternionOf(R_WB, &q);
}

bool MultibodyStateFromInput(const plant::ControllerInput& in, plant::MultibodyState* s) noexcept {
  const bool ok = UnitQuaternionOf(in.body.R_WB, &s->quat_WB);
  s->p_W = in.body.p_W;
  s->q = in.q;
  s->v.head<3>() = s->quat_WB.toRotationMatrix().transpose() * in.body.v_W;
  s->v.segment<3>(3) = in.body.omega_B;
  s->v.tail<kNumJoints>() = in.qd;
  return ok;
}

bool DistributeWrench(const Eigen::Vector3d& point_W,
                      const std::array<Eigen::Vector3d, kNumLegs>& p_foot_W,
                      const std::array<bool, kNumLegs>& stance, const Eigen::Vector3d& force_W,
                      const Eigen::Vector3d& moment_W, std::array<Eigen::Vector3d, kNumLegs>* f,
                      double moment_arm, double regularization, bool clamp_normal) noexcept {
  for (auto& fi : *f) fi.setZero();
  int legs[kNumLegs];
  int n = 0;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    if (!stance[leg]) continue;
    if (!p_foot_W[leg].allFinite()) return false;
    legs[n++] = leg;
  }
  if (n == 0 || !point_W.allFinite() || !force_W.allFinite() || !moment_W.allFinite() ||
      !(moment_arm > 0.0) || !(regularization > 0.0)) {
    return false;
  }
  using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, 12, 12>;
  using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, 12, 1>;
  using Wrench = Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::ColMajor, 6, 12>;
  const int m = 3 * n;
  Wrench A(6, m);
  const double s = 1.0 / moment_arm;  // moment rows scaled to force units
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d r = p_foot_W[legs[i]] - point_W;
    A.block<3, 3>(0, 3 * i).setIdentity();
    Eigen::Matrix3d rx;
    rx << 0.0, -r.z(), r.y(), r.z(), 0.0, -r.x(), -r.y(), r.x(), 0.0;
    A.block<3, 3>(3, 3 * i) = s * rx;
  }
  Eigen::Matrix<double, 6, 1> w;
  w.head<3>() = force_W;
  w.tail<3>() = s * moment_W;
  Vec f_even(m);
  for (int i = 0; i < n; ++i) f_even.segment<3>(3 * i) = force_W / n;
  // (AᵀA + λI) f = Aᵀw + λ f_even.
  Mat H(m, m);
  H.noalias() = A.transpose() * A;
  H.diagonal().array() += regularization;
  Vec rhs(m);
  rhs.noalias() = A.transpose() * w;
  rhs += regularization * f_even;
  const Eigen::LDLT<Mat> ldlt(H);
  const Vec sol = ldlt.solve(rhs);
  if (!sol.allFinite()) return false;
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d fi = sol.segment<3>(3 * i);
    if (clamp_normal) fi.z() = std::max(fi.z(), 0.0);
    (*f)[legs[i]] = fi;
  }
  return true;
}

WholeBodyController::WholeBodyController(const plant::RobotModel& model, const WbcOptions& options)
    : model_(model),
      options_(options),
      mu_pyramid_(options.mu / std::sqrt(2.0)),
      data_(model),
      qp_workspace_(kMaxQpVariables, kQpEqualities, kMaxQpInequalities) {
  options_.Validate();
  for (int j = 0; j < kNumJoints; ++j) {
    joint_kp_(j) = options_.joint_kp[j % 3];
    joint_kd_(j) = options_.joint_kd[j % 3];
    tau_limit_(j) = model_.Joint(j).torque_limit;
    if (!(tau_limit_(j) > 0.0) || !std::isfinite(tau_limit_(j))) {
      throw common::ConfigError(model_.actuator_path, "torque_limit",
                                "joint torque limits must be finite and > 0 for the WBC");
    }
  }
  qp_G_.setZero(kMaxQpVariables, kMaxQpVariables);
  qp_g_.setZero(kMaxQpVariables);
  qp_A_eq_.setZero(kQpEqualities, kMaxQpVariables);
  qp_b_eq_.setZero(kQpEqualities);
  qp_A_in_.setZero(kMaxQpInequalities, kMaxQpVariables);
  qp_b_in_.setZero(kMaxQpInequalities);
  // Pre-size one result per stance count so that SolveQp never resizes (allocates) them.
  for (int n = 0; n <= kNumLegs; ++n) {
    qp_results_[n].z.setZero(6 + 3 * n);
    qp_results_[n].lambda_eq.setZero(kQpEqualities);
    qp_results_[n].lambda_in.setZero(kInequalitiesPerFoot * n);
  }
  // Touch the eigen solver once at the largest size so its storage is in use (fixed maxima
  // anyway: this only documents that compute() is exercised at setup).
  jjt_.setIdentity(kMaxTaskRows, kMaxTaskRows);
  eigen_.compute(jjt_);
}

void WholeBodyController::ThresholdedPinv(const TaskJacobian& J, TaskPinv* out) {
  const int r = static_cast<int>(J.rows());
  jjt_.resize(r, r);
  jjt_.noalias() = J * J.transpose();
  eigen_.compute(jjt_);
  // J = U Σ Vᵀ ⇒ J Jᵀ = U Σ² Uᵀ and Jᵀ U Σ⁻² Uᵀ = V Σ⁻¹ Uᵀ = J⁺ on the kept singular values.
  const double lambda_min = options_.pinv_threshold * options_.pinv_threshold;
  jjt_inv_.setZero(r, r);
  const auto& u = eigen_.eigenvectors();
  const auto& lambda = eigen_.eigenvalues();
  for (int i = 0; i < r; ++i) {
    if (lambda(i) > lambda_min) {
      jjt_inv_.noalias() += (1.0 / lambda(i)) * u.col(i) * u.col(i).transpose();
    }
  }
  out->resize(kNv, r);
  out->noalias() = J.transpose() * jjt_inv_;
}

template <int R>
bool WholeBodyController::FullRankInverse(const Eigen::Matrix<double, R, R>& a,
                                          Eigen::Matrix<double, R, R>* a_inv) const {
  using Square = Eigen::Matrix<double, R, R>;
  const Eigen::LLT<Square> llt(a);
  if (llt.info() != Eigen::Success) return false;
  // (J Jᵀ)⁻¹ = L⁻ᵀ L⁻¹ with L⁻¹ by forward substitution (small fixed loops; Eigen's
  // triangular solve with a matrix right-hand side goes through its blocked GEMM kernels).
  const Square& l = llt.matrixLLT();  // lower triangle = L
  Square l_inv = Square::Zero();
  for (int c = 0; c < R; ++c) {
    l_inv(c, c) = 1.0 / l(c, c);
    for (int i = c + 1; i < R; ++i) {
      double v = 0.0;
      for (int k = c; k < i; ++k) v -= l(i, k) * l_inv(k, c);
      l_inv(i, c) = v / l(i, i);
    }
  }
  a_inv->noalias() = l_inv.transpose().lazyProduct(l_inv);
  // λ_min(J Jᵀ) = 1 / λ_max((J Jᵀ)⁻¹) ≥ 1 / ‖(J Jᵀ)⁻¹‖∞ (every induced norm bounds the
  // spectral radius). Taking this path only when that bound exceeds kFullRankMargin times the
  // threshold λ_min = pinv_threshold² keeps the thresholding semantics: the eigen path would
  // drop nothing, so J⁺ = Jᵀ (J Jᵀ)⁻¹ exactly (the margin covers the rounding of both paths).
  // NaN fails the comparison and goes to the eigen path as well.
  const double inv_norm = a_inv->cwiseAbs().rowwise().sum().maxCoeff();
  const double lambda_min = options_.pinv_threshold * options_.pinv_threshold;
  return inv_norm * kFullRankMargin * lambda_min < 1.0;
}

template <int R>
bool WholeBodyController::FullRankPinv(const Eigen::Matrix<double, R, kNv>& J,
                                       Eigen::Matrix<double, kNv, R>* out) const {
  using Square = Eigen::Matrix<double, R, R>;
  const Square a = J.lazyProduct(J.transpose());
  Square a_inv;
  if (!FullRankInverse<R>(a, &a_inv)) return false;
  out->noalias() = J.transpose().lazyProduct(a_inv);
  return true;
}

template <int R>
void WholeBodyController::ProjectedStep(const Eigen::Matrix<double, R, kNv>& J_pre,
                                        const Eigen::Matrix<double, R, 1>& e_dx,
                                        const Eigen::Matrix<double, R, 1>& e_xd,
                                        const Eigen::Matrix<double, R, 1>& e_xdd, bool last,
                                        bool try_full_rank) {
  Eigen::Matrix<double, kNv, R> pinv;
  if (!try_full_rank || !FullRankPinv<R>(J_pre, &pinv)) {
    ++pinv_fallbacks_;
    task_j_pre_ = J_pre;
    ThresholdedPinv(task_j_pre_, &task_pinv_);
    pinv = task_pinv_;
  }
  delta_q_.noalias() += pinv * e_dx;
  qd_task_.noalias() += pinv * e_xd;
  vdot_task_.noalias() += pinv * e_xdd;
  if (last) return;  // no later task reads the null space
  // N ← N (I − J_pre⁺ J_pre), evaluated as N − (N J_pre⁺) J_pre (18 × R × 18 twice instead
  // of an 18 × 18 × 18 product; the same matrix up to rounding).
  if (null_space_is_identity_) {
    null_space_.noalias() = -pinv.lazyProduct(J_pre);
    null_space_.diagonal().array() += 1.0;
  } else {
    const Eigen::Matrix<double, kNv, R> n_pinv = null_space_.lazyProduct(pinv);
    null_space_.noalias() -= n_pinv.lazyProduct(J_pre);
  }
  null_space_is_identity_ = false;
}

template <int R>
bool WholeBodyController::FirstLegTaskStep(const int* legs, const TaskVector& dx,
                                           const TaskVector& xd, const TaskVector& xdd,
                                           bool last) {
  // N = I, Δq = q̇ = v̇ = 0: J_pre = J = [A | B] with A the base columns and B block diagonal
  // (leg i's 3×3 block B_i in its own columns). J Jᵀ = A Aᵀ + diag(B_i B_iᵀ),
  // J⁺ = [Aᵀ; B_iᵀ rows] (J Jᵀ)⁻¹ (zero rows for the other legs' joints), J⁺ J has columns
  // J⁺ A and J⁺_{:,leg i} B_i. The same numbers as the dense products, which only add zeros.
  using Square = Eigen::Matrix<double, R, R>;
  const Eigen::Matrix<double, R, 6> A = task_j_.topLeftCorner<R, 6>();
  Square a;
  a.noalias() = A.lazyProduct(A.transpose());
  for (int i = 0; i < R / 3; ++i) {
    const auto B = task_j_.block<3, 3>(3 * i, 6 + 3 * legs[i]);
    a.template block<3, 3>(3 * i, 3 * i).noalias() += B.lazyProduct(B.transpose());
  }
  Square a_inv;
  if (!FullRankInverse<R>(a, &a_inv)) return false;
  Eigen::Matrix<double, kNv, R> pinv = Eigen::Matrix<double, kNv, R>::Zero();
  pinv.template topRows<6>().noalias() = A.transpose().lazyProduct(a_inv);
  for (int i = 0; i < R / 3; ++i) {
    const auto B = task_j_.block<3, 3>(3 * i, 6 + 3 * legs[i]);
    pinv.template middleRows<3>(6 + 3 * legs[i]).noalias() =
        B.transpose().lazyProduct(a_inv.template middleRows<3>(3 * i));
  }
  const Eigen::Matrix<double, R, 1> e_dx = dx.head<R>(), e_xd = xd.head<R>(), e_xdd = xdd.head<R>();
  delta_q_.noalias() += pinv * e_dx;
  qd_task_.noalias() += pinv * e_xd;
  vdot_task_.noalias() += pinv * e_xdd;
  if (last) return true;
  null_space_.setZero();
  null_space_.leftCols<6>().noalias() = -pinv.lazyProduct(A);
  for (int i = 0; i < R / 3; ++i) {
    const auto B = task_j_.block<3, 3>(3 * i, 6 + 3 * legs[i]);
    null_space_.middleCols<3>(6 + 3 * legs[i]).noalias() =
        -pinv.template middleCols<3>(3 * i).lazyProduct(B);
  }
  null_space_.diagonal().array() += 1.0;
  null_space_is_identity_ = false;
  return true;
}

template <int R>
void WholeBodyController::LegTaskStep(const int* legs, const TaskVector& dx, const TaskVector& xd,
                                      const TaskVector& xdd, bool last) {
  // A failed FirstLegTaskStep already showed that the Cholesky path does not apply.
  const bool first = null_space_is_identity_;
  if (first && FirstLegTaskStep<R>(legs, dx, xd, xdd, last)) return;
  // Rows 3i..3i+2 belong to leg legs[i]: non-zero only in the 6 base columns and that leg's 3
  // joint columns (ContactJacobian), so J x and J N take 9 columns per row block.
  Eigen::Matrix<double, R, kNv> j_pre;
  Eigen::Matrix<double, R, 1> e_dx, e_xd, e_xdd;
  for (int i = 0; i < R / 3; ++i) {
    const int col = 6 + 3 * legs[i];
    const auto j_base = task_j_.block<3, 6>(3 * i, 0);
    const auto j_leg = task_j_.block<3, 3>(3 * i, col);
    if (null_space_is_identity_) {
      j_pre.template middleRows<3>(3 * i) = task_j_.middleRows<3>(3 * i);
    } else {
      j_pre.template middleRows<3>(3 * i).noalias() =
          j_base.lazyProduct(null_space_.topRows<6>()) +
          j_leg.lazyProduct(null_space_.middleRows<3>(col));
    }
    e_dx.template segment<3>(3 * i) = dx.segment<3>(3 * i) - j_base * delta_q_.head<6>() -
                                      j_leg * delta_q_.segment<3>(col);
    e_xd.template segment<3>(3 * i) = xd.segment<3>(3 * i) - j_base * qd_task_.head<6>() -
                                      j_leg * qd_task_.segment<3>(col);
    e_xdd.template segment<3>(3 * i) = xdd.segment<3>(3 * i) - j_base * vdot_task_.head<6>() -
                                       j_leg * vdot_task_.segment<3>(col);
  }
  ProjectedStep<R>(j_pre, e_dx, e_xd, e_xdd, last, !first);
}

void WholeBodyController::LegTask(const int* legs, int n, const TaskVector& dx,
                                  const TaskVector& xd, const TaskVector& xdd, bool last) {
  switch (n) {
    case 1: LegTaskStep<3>(legs, dx, xd, xdd, last); break;
    case 2: LegTaskStep<6>(legs, dx, xd, xdd, last); break;
    case 3: LegTaskStep<9>(legs, dx, xd, xdd, last); break;
    case 4: LegTaskStep<12>(legs, dx, xd, xdd, last); break;
    default: break;
  }
}

void WholeBodyController::BodyTask(const Eigen::Matrix3d& R, int col, const Eigen::Vector3d& dx,
                                   const Eigen::Vector3d& xd, const Eigen::Vector3d& xdd,
                                   bool last) {
  // J = R in columns col..col+2 and zero elsewhere: J N = R N[col:col+3, :], J x = R x[col:].
  Eigen::Matrix<double, 3, kNv> j_pre;
  if (null_space_is_identity_) {
    j_pre.setZero();
    j_pre.block<3, 3>(0, col) = R;
  } else {
    j_pre.noalias() = R * null_space_.middleRows<3>(col);
  }
  const Eigen::Vector3d e_dx = dx - R * delta_q_.segment<3>(col);
  const Eigen::Vector3d e_xd = xd - R * qd_task_.segment<3>(col);
  const Eigen::Vector3d e_xdd = xdd - R * vdot_task_.segment<3>(col);
  ProjectedStep<3>(j_pre, e_dx, e_xd, e_xdd, last, true);
}

namespace {
template <typename Derived>
bool SameBits(const Eigen::DenseBase<Derived>& a, const Eigen::DenseBase<Derived>& b) {
  return std::memcmp(a.derived().data(), b.derived().data(), sizeof(double) * a.size()) == 0;
}
}  // namespace

const plant::RobotData& WholeBodyController::Dynamics(const plant::MultibodyState& state) noexcept {
  const bool same = dynamics_valid_ && SameBits(state.p_W, dynamics_state_.p_W) &&
                    SameBits(state.quat_WB.coeffs(), dynamics_state_.quat_WB.coeffs()) &&
                    SameBits(state.q, dynamics_state_.q) && SameBits(state.v, dynamics_state_.v);
  if (!same) {
    plant::ForwardKinematics(model_, data_, state);
    plant::MassMatrix(model_, data_);
    plant::BiasForces(model_, data_);
    dynamics_state_ = state;
    dynamics_valid_ = true;
  }
  return data_;
}

bool WholeBodyController::InputsFinite(const plant::MultibodyState& state,
                                       const WbcCommand& c) const {
  if (!Finite(state.p_W) || !Finite(state.quat_WB.coeffs()) || !Finite(state.q) ||
      !Finite(state.v)) {
    return false;
  }
  if (!Finite(c.p_W) || !Finite(c.v_W) || !Finite(c.a_W) || !Finite(c.R_WB) ||
      !Finite(c.omega_W) || !Finite(c.omegadot_W)) {
    return false;
  }
  for (int leg = 0; leg < kNumLegs; ++leg) {
    if (!Finite(c.p_W_foot[leg]) || !Finite(c.v_W_foot[leg]) || !Finite(c.a_W_foot[leg]) ||
        !Finite(c.f_plan_W[leg])) {
      return false;
    }
  }
  return true;
}

void WholeBodyController::SafeOutput(const plant::MultibodyState& state, WbcStatus status,
                                     const char* message, WbcOutput* out) const {
  const StanceMask stance = out->stance;
  *out = WbcOutput();
  out->stance = stance;
  out->status = status;
  out->message = message;
  out->q_cmd = state.q.allFinite() ? state.q : model_.nominal_q;
  out->kp = joint_kp_;
  out->kd = joint_kd_;
}

WbcOutput WholeBodyController::Compute(const plant::MultibodyState& state, const StanceMask& stance,
                                       const WbcCommand& command) noexcept {
  const Clock::time_point t0 = Clock::now();
  WbcOutput out;
  out.stance = stance;
  out.kp = joint_kp_;
  out.kd = joint_kd_;
  if (!InputsFinite(state, command) || state.quat_WB.norm() < 0.5) {
    SafeOutput(state, WbcStatus::kInvalidInput, "non-finite state or command", &out);
    return out;
  }
  if (!((command.R_WB.transpose() * command.R_WB - Eigen::Matrix3d::Identity())
            .cwiseAbs()
            .maxCoeff() < 1e-6) ||
      !(command.R_WB.determinant() > 0.0)) {
    SafeOutput(state, WbcStatus::kInvalidInput, "command R_WB is not a rotation", &out);
    return out;
  }

  // ---- Dynamics terms and kinematics at the measured state.
  Dynamics(state);
  const plant::MassMatrixType& M = data_.mass_matrix;
  const plant::VelocityVector& b = data_.bias;
  const Eigen::Matrix3d R = plant::RotationWB(state);
  const Eigen::Vector3d v_B = state.v.head<3>();
  const Eigen::Vector3d omega_B = state.v.segment<3>(3);

  int stance_legs[kNumLegs];
  int swing_legs[kNumLegs];
  int n_stance = 0, n_swing = 0;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    if (stance[leg]) {
      stance_legs[n_stance++] = leg;
    } else {
      swing_legs[n_swing++] = leg;
    }
  }

  null_space_is_identity_ = true;  // N = I: the first task uses J itself (null_space_ unread)
  delta_q_.setZero();
  qd_task_.setZero();
  vdot_task_.setZero();

  // Task 1: stance feet stay put (zero velocity and acceleration, no position error).
  if (n_stance > 0) {
    const int r = 3 * n_stance;
    task_j_.resize(r, kNv);
    task_dx_.setZero(r);
    task_xd_.setZero(r);
    task_xdd_.resize(r);
    for (int i = 0; i < n_stance; ++i) {
      const int c = plant::ContactIndex(stance_legs[i], plant::ContactKind::kFoot);
      const plant::ContactJacobianType jc = plant::ContactJacobian(model_, data_, c);
      contact_j_.middleRows<3>(3 * i) = jc;
      task_j_.middleRows<3>(3 * i) = jc;
      task_xdd_.segment<3>(3 * i) = -plant::ContactJdotV(data_, c);
    }
    LegTask(stance_legs, n_stance, task_dx_, task_xd_, task_xdd_, false);
  }

  // Task 2: body orientation. ω_W = R ω_B, so J = [0 R 0] and ω̇_W = R ω̇_B (J̇v = 0).
  {
    const Eigen::AngleAxisd err(command.R_WB * R.transpose());
    const Eigen::Vector3d e_R = err.angle() * err.axis();
    const Eigen::Vector3d omega_W = R * omega_B;
    const Eigen::Vector3d xdd = command.omegadot_W + options_.body_orientation.kp * e_R +
                                options_.body_orientation.kd * (command.omega_W - omega_W);
    BodyTask(R, 3, e_R, command.omega_W, xdd, false);
  }

  // Task 3: body position. ṗ_W = R v_B: J = [R 0 0], p̈_W = R v̇_B + R (ω_B × v_B).
  {
    const Eigen::Vector3d e_p = command.p_W - state.p_W;
    const Eigen::Vector3d v_W = R * v_B;
    const Eigen::Vector3d xdd = command.a_W + options_.body_position.kp * e_p +
                                options_.body_position.kd * (command.v_W - v_W) -
                                R * omega_B.cross(v_B);
    BodyTask(R, 0, e_p, command.v_W, xdd, n_swing == 0);
  }

  // Task 4: swing feet, stacked.
  if (n_swing > 0) {
    const int r = 3 * n_swing;
    task_j_.resize(r, kNv);
    task_dx_.resize(r);
    task_xd_.resize(r);
    task_xdd_.resize(r);
    for (int i = 0; i < n_swing; ++i) {
      const int leg = swing_legs[i];
      const int c = plant::ContactIndex(leg, plant::ContactKind::kFoot);
      const plant::ContactJacobianType jf = plant::ContactJacobian(model_, data_, c);
      task_j_.middleRows<3>(3 * i) = jf;
      const Eigen::Vector3d e_f = command.p_W_foot[leg] - plant::ContactPosition(data_, c);
      const Eigen::Vector3d v_f = jf * state.v;
      task_dx_.segment<3>(3 * i) = e_f;
      task_xd_.segment<3>(3 * i) = command.v_W_foot[leg];
      task_xdd_.segment<3>(3 * i) = command.a_W_foot[leg] + options_.swing_foot.kp * e_f +
                                    options_.swing_foot.kd * (command.v_W_foot[leg] - v_f) -
                                    plant::ContactJdotV(data_, c);
    }
    LegTask(swing_legs, n_swing, task_dx_, task_xd_, task_xdd_, true);
  }

  out.vdot_cmd = vdot_task_;
  out.q_cmd = state.q + delta_q_.tail<kNumJoints>();
  out.qd_cmd = qd_task_.tail<kNumJoints>();
  const Clock::time_point t1 = Clock::now();
  out.time_kinematics = Seconds(t0, t1);

  // ---- WBIC QP.
  const int nz = 6 + 3 * n_stance;
  const int m_in = kInequalitiesPerFoot * n_stance;
  qp_G_.topLeftCorner(nz, nz).setZero();
  qp_G_.diagonal().head<6>().setConstant(options_.weight_floating_base);
  qp_G_.diagonal().segment(6, 3 * n_stance).setConstant(options_.weight_force);
  qp_g_.head(nz).setZero();
  // Equality: M_fb,fb δ_fb − J_c,fbᵀ δ_f = J_c,fbᵀ f_plan − M_fb,: v̇_cmd − b_fb.
  qp_A_eq_.leftCols<6>() = M.topLeftCorner<6, 6>();
  Eigen::Matrix<double, 6, 1> rhs = -M.topRows<6>() * vdot_task_ - b.head<6>();
  for (int i = 0; i < n_stance; ++i) {
    const Eigen::Matrix<double, 6, 3> jt = contact_j_.block<3, 6>(3 * i, 0).transpose();
    qp_A_eq_.block<6, 3>(0, 6 + 3 * i) = -jt;
    rhs.noalias() += jt * command.f_plan_W[stance_legs[i]];
  }
  qp_b_eq_ = rhs;
  // Inequalities on f = f_plan + δ_f, rows a·δ ≥ b.
  qp_A_in_.topLeftCorner(m_in, nz).setZero();
  const double mu = mu_pyramid_;
  for (int i = 0; i < n_stance; ++i) {
    const Eigen::Vector3d& fp = command.f_plan_W[stance_legs[i]];
    const int row = kInequalitiesPerFoot * i;
    const int col = 6 + 3 * i;
    auto a = qp_A_in_.block<kInequalitiesPerFoot, 3>(row, col);
    auto bin = qp_b_in_.segment<kInequalitiesPerFoot>(row);
    a.row(0) << 0.0, 0.0, 1.0;  // f_z ≥ 0
    bin(0) = -fp.z();
    a.row(1) << 0.0, 0.0, -1.0;  // f_z ≤ fz_max
    bin(1) = fp.z() - options_.fz_max;
    a.row(2) << -1.0, 0.0, mu;  // μ f_z − f_x ≥ 0
    bin(2) = fp.x() - mu * fp.z();
    a.row(3) << 1.0, 0.0, mu;  // μ f_z + f_x ≥ 0
    bin(3) = -fp.x() - mu * fp.z();
    a.row(4) << 0.0, -1.0, mu;  // μ f_z − f_y ≥ 0
    bin(4) = fp.y() - mu * fp.z();
    a.row(5) << 0.0, 1.0, mu;  // μ f_z + f_y ≥ 0
    bin(5) = -fp.y() - mu * fp.z();
  }
  QpResult& qp = qp_results_[n_stance];
  SolveQp(qp_G_.topLeftCorner(nz, nz), qp_g_.head(nz), qp_A_eq_.leftCols(nz), qp_b_eq_,
          qp_A_in_.topLeftCorner(m_in, nz), qp_b_in_.head(m_in), options_.qp, qp_workspace_, &qp);
  out.qp_status = qp.status;
  out.qp_iterations = qp.iterations;
  out.qp_objective = qp.objective;
  const bool qp_ok = qp.status == QpStatus::kOptimal;
  if (qp_ok) {
    out.delta_fb = qp.z.head<6>();
  }
  out.vdot = vdot_task_;
  out.vdot.head<6>() += out.delta_fb;
  for (int i = 0; i < n_stance; ++i) {
    const int leg = stance_legs[i];
    out.f_W[leg] = command.f_plan_W[leg];
    if (qp_ok) out.f_W[leg] += qp.z.segment<3>(6 + 3 * i);
  }
  const Clock::time_point t2 = Clock::now();
  out.time_qp = Seconds(t1, t2);

  // ---- Torques from the joint rows of the dynamics.
  plant::VelocityVector gen = M * out.vdot + b;
  for (int i = 0; i < n_stance; ++i) {
    gen.noalias() -= contact_j_.middleRows<3>(3 * i).transpose() * out.f_W[stance_legs[i]];
  }
  out.floating_base_residual = gen.head<6>().cwiseAbs().maxCoeff();
  out.tau_unclamped = gen.tail<kNumJoints>();
  out.tau = out.tau_unclamped.cwiseMax(-tau_limit_).cwiseMin(tau_limit_);
  for (int j = 0; j < kNumJoints; ++j) {
    if (out.tau(j) != out.tau_unclamped(j)) ++out.num_clamped;
  }
  out.torque_clamped = out.num_clamped > 0;

  if (!out.tau_unclamped.allFinite() || !out.vdot.allFinite() || !out.q_cmd.allFinite() ||
      !out.qd_cmd.allFinite()) {
    SafeOutput(state, WbcStatus::kNumericalError, "non-finite intermediate result", &out);
    return out;
  }
  out.status = qp_ok ? WbcStatus::kOk : WbcStatus::kQpFailed;
  out.message = qp_ok ? "ok" : "QP not optimal: plan forces and kinematic accelerations used";
  out.time_total = Seconds(t0, Clock::now());
  return out;
}

}  // namespace landkit::solvers

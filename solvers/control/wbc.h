// Whole-body controller (WBIC, after Cheetah-Software's KinWBC + WBIC) on the
// full floating-base dynamics of plant/multibody.h.
//
// One Compute() call, given the measured state, which feet are in stance and a command:
//   (1) Task-priority kinematics in the contact null space. Tasks in priority order: stance-foot
//       contact (zero foot acceleration), body orientation, body position, swing feet (all swing
//       feet stacked as one task). Each task is projected into the null space of the ones before
//       it (J_pre = J N_pre, N_pre ← N_pre (I − J_pre⁺ J_pre)) with a thresholded pseudo-inverse
//       (singular values below `pinv_threshold` dropped). The same projections give
//         Δq     (position errors, tangent space)   → q_cmd = q + Δq (joint part)
//         q̇_cmd (desired task velocities)           → joint part
//         v̇_cmd (task accelerations a_des + Kp e + Kd ė − J̇v)
//       Plain (unweighted) pseudo-inverses are used for all three, also for the acceleration
//       level where Cheetah-Software uses the M⁻¹-weighted (dynamically consistent) inverse:
//       every leg contributes 3 rows (contact or swing), so the stacked tasks always have
//       3·4 + 6 = 18 = n_v rows; away from singularities they determine v̇_cmd uniquely and
//       the choice of weighting does not change it (it only matters for rank-deficient,
//       thresholded directions). The QP below corrects the floating base in any case.
//       How it is computed (the result is the one of the formulas above up to rounding;
//       tests/solvers/control/wbc_reference_test.cc checks it against a plain SVD version):
//       - each task runs on fixed-size matrices of its row count (3, 6, 9 or 12);
//       - the pseudo-inverse is J_pre⁺ = J_preᵀ (J_pre J_preᵀ)⁻¹ from a Cholesky factorization
//         whenever 1/‖(J_pre J_preᵀ)⁻¹‖∞, a lower bound on the smallest eigenvalue σ_min²,
//         exceeds kFullRankMargin · pinv_threshold² (σ_min > 2 · pinv_threshold): then the
//         thresholded pseudo-inverse drops nothing and equals that inverse exactly. Otherwise
//         (a nearly singular task, e.g. straight legs; Cholesky failure; non-finite values)
//         the eigen-decomposition of J_pre J_preᵀ drops the eigenvalues ≤ pinv_threshold², as
//         before. So the thresholding semantics are unchanged; pinv_fallbacks() counts the
//         second path;
//       - structure: the first task uses N = I (no product); a leg's rows of J are non-zero
//         only in the 6 base and that leg's 3 joint columns, the body tasks only in 3 columns,
//         so J N and J x use those columns; for the stance task (first, J = [A | diag(B_i)])
//         J Jᵀ = A Aᵀ + diag(B_i B_iᵀ), J⁺ and J⁺ J are formed block by block; N ← N − (N J_pre⁺) J_pre (18 × r × 18) instead of
//         forming the 18 × 18 projector; the null space after the last task is not formed.
//   (2) WBIC QP over z = [δ_fb (6), δ_f (3 per stance foot)], cost ½ zᵀ diag(w_fb·1₆,
//       w_f·1₃ₙ) z, equality: the six floating-base rows of
//         M (v̇_cmd + [δ_fb; 0]) + b = J_cᵀ (f_plan + δ_f),
//       inequalities on f = f_plan + δ_f per stance foot: 0 ≤ f_z ≤ fz_max and the friction
//       pyramid |f_x|, |f_y| ≤ μ/√2 · f_z (inscribed in the Coulomb cone ‖f_t‖ ≤ μ f_z, so every
//       admissible force is inside the true cone). Flat ground, normal +z of the world.
//   (3) τ = joint rows of M v̇ + b − J_cᵀ f with v̇ = v̇_cmd + [δ_fb; 0], then clamped to the
//       model's joint torque limits (JointTypeParams::torque_limit); the joint PD gains of the
//       options are returned with q_cmd, q̇_cmd for the motor boards (controller_interface.h).
//
// Frames and units (SI): the state is plant::MultibodyState (v = [v_B, ω_B, q̇], body-frame
// base velocity, multibody.h). The command is in the world frame W: body position/velocity/
// acceleration of the trunk frame origin (the trunk COM), orientation R_WB, angular velocity
// and acceleration in W, foot positions/velocities/accelerations in W, forces on the robot in
// W (N). Orientation error: log(R_des R_WBᵀ) (rotation vector in W).
//
// Dynamics terms: Compute evaluates plant::ForwardKinematics, MassMatrix and BiasForces at the
// measured state through Dynamics(state), which keeps them for a bitwise identical state; a
// caller that needs M and b at the same state (the landing controller's momentum observer)
// can take them from Dynamics() and save one evaluation per tick.
//
// Allocation and exceptions: the constructor allocates every buffer (and throws ConfigError
// for invalid options); Compute() neither allocates (fixed-size Eigen objects with compile-time
// maxima plus dynamic QP buffers sized at construction, one QpResult per stance count —
// checked by tests/solvers/control/wbc_no_alloc_test.cc, which counts malloc calls) nor throws.
// Non-finite inputs give status kInvalidInput and a safe output: zero τ and a PD hold at the
// measured joint angles (the model's nominal angles if those are not finite). The output is
// finite for every input. One controller per thread.
#pragma once

#include <array>
#include <chrono>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "plant/controller_interface.h"
#include "plant/multibody.h"
#include "plant/robot_model.h"
#include "solvers/control/qp_solver.h"
#include "toolkit/common/enum_names.h"

namespace landkit::solvers {

struct WbcTaskGains {
  double kp = 100.0;  // 1/s^2
  double kd = 10.0;   // 1/s
};

struct WbcOptions {
  // Task-space PD gains (Cheetah-Software WBIC: body 100/10, orientation 100/10, foot 500/10).
  WbcTaskGains body_position{100.0, 10.0};
  WbcTaskGains body_orientation{100.0, 10.0};
  WbcTaskGains swing_foot{500.0, 10.0};
  // QP weights: δ_fb (generalized acceleration units) and δ_f (N).
  double weight_floating_base = 0.1;
  double weight_force = 1.0;
  // Coulomb friction coefficient of the ground; the pyramid uses μ/√2 (inscribed).
  double mu = 0.5;
  double fz_max = 1500.0;  // N, upper bound of each stance foot's normal force
  // Singular values of projected task Jacobians below this are treated as zero.
  double pinv_threshold = 1e-3;
  // Joint PD returned with the command, per joint type (ab/ad, hip, knee): N m/rad, N m s/rad.
  std::array<double, plant::kJointsPerLeg> joint_kp{3.0, 3.0, 3.0};
  std::array<double, plant::kJointsPerLeg> joint_kd{1.0, 0.2, 0.2};
  QpOptions qp;

  // Throws common::ConfigError naming the first invalid field (non-finite, negative gains,
  // non-positive weights/μ/fz_max/threshold).
  void Validate() const;
};

// What the plan / a higher-level controller asks of the body and the feet (world frame).
struct WbcCommand {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  // trunk origin, m
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();  // m/s
  Eigen::Vector3d a_W = Eigen::Vector3d::Zero();  // m/s^2
  Eigen::Matrix3d R_WB = Eigen::Matrix3d::Identity();
  Eigen::Vector3d omega_W = Eigen::Vector3d::Zero();     // rad/s, in W
  Eigen::Vector3d omegadot_W = Eigen::Vector3d::Zero();  // rad/s^2, in W
  // Feet: read for swing legs only.
  std::array<Eigen::Vector3d, plant::kNumLegs> p_W_foot{};
  std::array<Eigen::Vector3d, plant::kNumLegs> v_W_foot{};
  std::array<Eigen::Vector3d, plant::kNumLegs> a_W_foot{};
  // Planned ground reaction force on each foot (W, N): read for stance legs only.
  std::array<Eigen::Vector3d, plant::kNumLegs> f_plan_W{};

  WbcCommand() {
    for (int leg = 0; leg < plant::kNumLegs; ++leg) {
      p_W_foot[leg].setZero();
      v_W_foot[leg].setZero();
      a_W_foot[leg].setZero();
      f_plan_W[leg].setZero();
    }
  }
  // Sets R_WB from ZYX (roll, pitch, yaw) angles (plant/rotation.h convention).
  void SetOrientationRpy(const Eigen::Vector3d& rpy);
};

using StanceMask = std::array<bool, plant::kNumLegs>;

enum class WbcStatus {
  kOk,              // tasks, QP and torques computed (τ may still be clamped: see torque_clamped)
  kQpFailed,        // the QP did not return kOptimal: τ computed with δ = 0 (plan forces and the
                    // kinematic accelerations), qp_status says why
  kInvalidInput,    // non-finite state/command or a non-rotation R_WB: safe output
  kNumericalError,  // an intermediate result became non-finite: safe output
};

inline constexpr common::EnumSpelling<WbcStatus> kWbcStatusNames[] = {
    {WbcStatus::kOk, "ok"},
    {WbcStatus::kQpFailed, "qp_failed"},
    {WbcStatus::kInvalidInput, "invalid_input"},
    {WbcStatus::kNumericalError, "numerical_error"},
};
const char* WbcStatusName(WbcStatus status);

struct WbcOutput {
  WbcStatus status = WbcStatus::kInvalidInput;
  const char* message = "";  // static string, never allocated

  plant::JointVector tau = plant::JointVector::Zero();            // N m, clamped feed-forward
  plant::JointVector tau_unclamped = plant::JointVector::Zero();  // N m, before clamping
  bool torque_clamped = false;
  int num_clamped = 0;  // joints whose torque hit its limit

  plant::JointVector q_cmd = plant::JointVector::Zero();   // rad
  plant::JointVector qd_cmd = plant::JointVector::Zero();  // rad/s
  plant::JointVector kp = plant::JointVector::Zero();      // N m / rad
  plant::JointVector kd = plant::JointVector::Zero();      // N m s / rad

  plant::VelocityVector vdot_cmd = plant::VelocityVector::Zero();  // kinematic step (1)
  plant::VelocityVector vdot = plant::VelocityVector::Zero();      // v̇_cmd + [δ_fb; 0]
  plant::Vector6d delta_fb = plant::Vector6d::Zero();
  StanceMask stance{};
  // Ground reaction force on each foot (W, N), zero for swing legs.
  std::array<Eigen::Vector3d, plant::kNumLegs> f_W{};
  // ‖floating-base rows of M v̇ + b − J_cᵀ f‖∞ (N, N m): how well the QP equality holds.
  double floating_base_residual = 0.0;

  QpStatus qp_status = QpStatus::kInvalidInput;
  int qp_iterations = 0;
  double qp_objective = 0.0;

  // Wall time of the parts of the call, s (steady_clock).
  double time_kinematics = 0.0;  // dynamics terms + task priority
  double time_qp = 0.0;          // QP assembly + solve
  double time_total = 0.0;

  WbcOutput() {
    for (auto& f : f_W) f.setZero();
  }
  // The command for the motor boards: τ_ff = tau, q_des = q_cmd, qd_des = qd_cmd, kp, kd.
  plant::JointCommand ToJointCommand() const;
};

// Whether a measured orientation is usable: every entry finite, the quaternion of R_WB
// non-zero, and R_WB within kOrientationTolerance (largest entry difference) of the rotation
// of that quaternion once normalized. An estimator's matrix that has drifted off SO(3) by
// rounding passes; a zero, NaN or otherwise non-rotation matrix does not. No allocation.
inline constexpr double kOrientationTolerance = 0.05;
bool OrientationUsable(const Eigen::Matrix3d& R_WB) noexcept;

// The WBC's state from a controller sample (controller_interface.h): p_W, the measured R_WB as
// a unit quaternion (normalized here), q, and v = [R̂ᵀ v_W, ω_B, q̇] with R̂ the rotation of that
// unit quaternion. Returns false when the orientation is not usable (OrientationUsable); *s
// then has the identity orientation and the caller must treat the body estimate as invalid
// (the landing controller's invalid-estimate path). No allocation.
bool MultibodyStateFromInput(const plant::ControllerInput& in, plant::MultibodyState* s) noexcept;

// Static wrench distribution (a balance controller's force step, used for the stand phase):
// ground reaction forces f_i on the stance feet (W, N) with
//   Σ f_i = force_W,   Σ (p_foot_i − point_W) × f_i = moment_W,
// in the least-squares sense (moment rows weighted by 1/moment_arm² so that N and N m rows
// compare at the body's size) with a small Tikhonov term λ‖f − f_even‖², f_even = force_W / n,
// which picks the most even split among the exact solutions (a 4-foot stance has 6 of 12
// directions free). Swing legs get zero. Normal forces are then clamped to >= 0 unless
// clamp_normal is false (for a correction added to other forces, which may be negative); the
// WBIC QP enforces the friction pyramid on the sum in any case. No allocation, no throw;
// returns false (and *f zeroed) if there is no stance foot or a non-finite input.
bool DistributeWrench(const Eigen::Vector3d& point_W,
                      const std::array<Eigen::Vector3d, plant::kNumLegs>& p_foot_W,
                      const std::array<bool, plant::kNumLegs>& stance,
                      const Eigen::Vector3d& force_W, const Eigen::Vector3d& moment_W,
                      std::array<Eigen::Vector3d, plant::kNumLegs>* f,
                      double moment_arm = 0.2, double regularization = 1e-3,
                      bool clamp_normal = true) noexcept;

class WholeBodyController {
 public:
  static constexpr int kMaxTaskRows = 3 * plant::kNumLegs;       // 12
  static constexpr int kMaxQpVariables = 6 + 3 * plant::kNumLegs;  // 18
  static constexpr int kQpEqualities = 6;
  static constexpr int kInequalitiesPerFoot = 6;
  static constexpr int kMaxQpInequalities = kInequalitiesPerFoot * plant::kNumLegs;  // 24

  // Keeps a reference to `model` (must outlive the controller). Allocates all buffers.
  // Throws common::ConfigError for invalid options or a model the dynamics cannot use.
  WholeBodyController(const plant::RobotModel& model, const WbcOptions& options);

  // See the top of this file. No allocation, no throw; the output is always finite.
  WbcOutput Compute(const plant::MultibodyState& state, const StanceMask& stance,
                    const WbcCommand& command) noexcept;

  const WbcOptions& options() const { return options_; }

  // The dynamics terms at `state`: plant::ForwardKinematics, MassMatrix and BiasForces into
  // the controller's RobotData (data.mass_matrix, data.bias, and the kinematics that
  // ContactJacobian / ContactPosition / ContactJdotV read). When `state` is bitwise identical
  // to the one of the previous Dynamics or Compute call, the stored terms are returned without
  // recomputation; Compute goes through the same cache. So a caller that needs M and b at the
  // state it is about to pass to Compute (the landing controller's momentum observer) can take
  // them from here and Compute does not compute them a second time. The reference stays valid
  // until the next Dynamics or Compute call. No allocation, no throw.
  const plant::RobotData& Dynamics(const plant::MultibodyState& state) noexcept;

  // How many task pseudo-inverses since construction took the eigen-decomposition path
  // (ThresholdedPinv) because the Cholesky path could not prove full rank; for tests and
  // benchmarks.
  long pinv_fallbacks() const { return pinv_fallbacks_; }

  // FullRankPinv is used when λ_min(J Jᵀ) > kFullRankMargin · pinv_threshold² is proven.
  static constexpr double kFullRankMargin = 4.0;

 private:
  using TaskJacobian =
      Eigen::Matrix<double, Eigen::Dynamic, plant::kNv, Eigen::ColMajor, kMaxTaskRows, plant::kNv>;
  using TaskPinv =
      Eigen::Matrix<double, plant::kNv, Eigen::Dynamic, Eigen::ColMajor, plant::kNv, kMaxTaskRows>;
  using TaskVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxTaskRows, 1>;
  using TaskSquare = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor,
                                   kMaxTaskRows, kMaxTaskRows>;

  // One prioritized task, given J_pre = J N (N the current null space) and the residuals
  // e = target − J·(current Δq, q̇, v̇): updates Δq, q̇, v̇ and, unless `last`, the null space.
  // try_full_rank false: straight to ThresholdedPinv (the caller already saw FullRankInverse
  // fail on this J_pre J_preᵀ).
  template <int R>
  void ProjectedStep(const Eigen::Matrix<double, R, plant::kNv>& J_pre,
                     const Eigen::Matrix<double, R, 1>& e_dx,
                     const Eigen::Matrix<double, R, 1>& e_xd,
                     const Eigen::Matrix<double, R, 1>& e_xdd, bool last, bool try_full_rank);
  // A task of R = 3n rows, 3 per leg legs[0..n) (task_j_ holds J, whose row block of a leg is
  // non-zero only in the base and that leg's columns); dx, xd, xdd the task targets.
  template <int R>
  void LegTaskStep(const int* legs, const TaskVector& dx, const TaskVector& xd,
                   const TaskVector& xdd, bool last);
  void LegTask(const int* legs, int n, const TaskVector& dx, const TaskVector& xd,
               const TaskVector& xdd, bool last);
  // A body task: J = R_WB in columns col..col+2 (0: position, 3: orientation), zero elsewhere.
  void BodyTask(const Eigen::Matrix3d& R, int col, const Eigen::Vector3d& dx,
                const Eigen::Vector3d& xd, const Eigen::Vector3d& xdd, bool last);
  // The first task when it is a leg task (N = I): J Jᵀ, J⁺ and the new null space from the
  // leg block structure. False (nothing changed) when FullRankInverse fails; the caller then
  // takes the general path, which falls back to ThresholdedPinv.
  template <int R>
  bool FirstLegTaskStep(const int* legs, const TaskVector& dx, const TaskVector& xd,
                        const TaskVector& xdd, bool last);
  // a_inv = a⁻¹ for a = J Jᵀ (R × R) by Cholesky; true only if 1/‖a⁻¹‖∞ proves
  // λ_min(a) > kFullRankMargin · pinv_threshold² (see FullRankPinv).
  template <int R>
  bool FullRankInverse(const Eigen::Matrix<double, R, R>& a,
                       Eigen::Matrix<double, R, R>* a_inv) const;
  // out = J⁺ = Jᵀ (J Jᵀ)⁻¹ by Cholesky when a bound proves every singular value of J is above
  // √kFullRankMargin · pinv_threshold (ThresholdedPinv would then drop none); false otherwise.
  template <int R>
  bool FullRankPinv(const Eigen::Matrix<double, R, plant::kNv>& J,
                    Eigen::Matrix<double, plant::kNv, R>* out) const;
  // out = J⁺ with singular values < pinv_threshold dropped (via the eigen-decomposition of
  // J Jᵀ, whose size is at most kMaxTaskRows). The path for (nearly) rank-deficient tasks.
  void ThresholdedPinv(const TaskJacobian& J, TaskPinv* out);
  void SafeOutput(const plant::MultibodyState& state, WbcStatus status, const char* message,
                  WbcOutput* out) const;
  bool InputsFinite(const plant::MultibodyState& state, const WbcCommand& command) const;

  const plant::RobotModel& model_;
  WbcOptions options_;
  double mu_pyramid_;
  plant::RobotData data_;
  plant::MultibodyState dynamics_state_;  // the state data_ holds the dynamics terms of
  bool dynamics_valid_ = false;
  plant::JointVector joint_kp_, joint_kd_, tau_limit_;

  // Task-priority scratch (fixed maxima: no allocation).
  plant::MassMatrixType null_space_;
  bool null_space_is_identity_ = true;  // no task projected yet: null_space_ is not read
  long pinv_fallbacks_ = 0;
  plant::VelocityVector delta_q_, qd_task_, vdot_task_;
  TaskJacobian task_j_, task_j_pre_;
  TaskPinv task_pinv_;
  TaskVector task_dx_, task_xd_, task_xdd_;
  TaskSquare jjt_, jjt_inv_;
  Eigen::SelfAdjointEigenSolver<TaskSquare> eigen_;
  Eigen::Matrix<double, 3 * plant::kNumLegs, plant::kNv> contact_j_;  // stance rows first

  // QP buffers, sized to the maxima at construction; blocks of them are passed to SolveQp.
  Eigen::MatrixXd qp_G_, qp_A_eq_, qp_A_in_;
  Eigen::VectorXd qp_g_, qp_b_eq_, qp_b_in_;
  QpWorkspace qp_workspace_;
  std::array<QpResult, plant::kNumLegs + 1> qp_results_;  // one per stance count (no resize)
};

}  // namespace landkit::solvers

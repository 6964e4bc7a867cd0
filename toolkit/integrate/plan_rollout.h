// Integration of the continuous dynamics under a landing plan's inputs: what the landing NLP's
// discretization (forward Euler, trapezoidal, or the default trapezoidal_full) believes versus
// what the SRBM (and the full 18-DoF plant) actually do.
//
// The plan is taken as plain arrays (PlanArrays), not solvers::LandingPlan: toolkit/integrate
// may use plant/ only (the layering of the top-level README). Knots k = 0..N-1 at times t[k]; interval k = 0..N-2 spans
// [t[k], t[k+1]] and carries the feet c_k (world, m), forces f_k (world, N) and joint angles
// q_k (rad), 12 each, leg-major (FR, FL, HR, HL).
//
// Guarantees: no function throws for numerical trouble (integration failures are statuses in
// the results); common::ConfigError for a malformed plan (it may come from a user's file),
// common::InternalError for calls against the contract (an integrator of the wrong state size,
// substeps < 1, a full-plant rollout of a plan without joint angles). Results allocate (per call); the
// per-call SUNDIALS memory is the caller's Integrator, reused across plans.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "plant/multibody.h"
#include "plant/robot_model.h"
#include "plant/srbm.h"
#include "toolkit/integrate/integrator.h"

namespace landkit::integrate {

using Matrix12X = Eigen::Matrix<double, 12, Eigen::Dynamic>;
using Vector12 = Eigen::Matrix<double, 12, 1>;

struct PlanArrays {
  std::vector<double> t;  // N knot times, strictly increasing, s
  Matrix12X x;            // 12 x N SRBM states [p_W, Theta ZYX, omega_B, pdot_W]
  Matrix12X c;            // 12 x (N-1) feet, world, m
  Matrix12X f;            // 12 x (N-1) forces, world, N
  Matrix12X q;            // 12 x (N-1) joint angles, rad (only the full-plant rollout reads it)
  int NumKnots() const { return static_cast<int>(t.size()); }
  // Throws common::ConfigError when sizes disagree, N < 2, or time is not increasing.
  void Validate() const;
};

// How the inputs vary inside an interval.
enum class InputHold {
  kZeroOrder,  // c_k, f_k constant on [t_k, t_k+1): what forward Euler assumes
  kLinear,     // linear from (c_k, f_k) at t_k to (c_k+1, f_k+1) at t_k+1; last interval held
};
inline constexpr common::EnumSpelling<InputHold> kInputHoldNames[] = {
    {InputHold::kZeroOrder, "zero_order"}, {InputHold::kLinear, "linear"}};
const char* InputHoldName(InputHold hold);  // "zero_order", "linear"

enum class RolloutMode {
  kOpenLoop,     // one integration from x_0 over the whole horizon
  kPerInterval,  // each interval restarted from the plan's knot x_k: the one-step (local) error
};
inline constexpr common::EnumSpelling<RolloutMode> kRolloutModeNames[] = {
    {RolloutMode::kOpenLoop, "open_loop"}, {RolloutMode::kPerInterval, "per_interval"}};
const char* RolloutModeName(RolloutMode mode);  // "open_loop", "per_interval"

// Difference between a plan state and a true state at one knot.
struct KnotError {
  double position = 0.0;     // |p_true - p_plan|, m
  double orientation = 0.0;  // angle of R_plan^T R_true, rad, in [0, pi]
  double velocity = 0.0;     // |pdot_true - pdot_plan|, m/s
  double omega = 0.0;        // |omega_true - omega_plan| (body frames), rad/s
};
KnotError StateError(const Vector12& plan, const Vector12& truth);

struct SrbmRolloutResult {
  IntegrationStatus status = IntegrationStatus::kInvalidInput;
  std::string message;
  Matrix12X x;                   // 12 x N true states at the knots (x.col(0) = plan x_0)
  std::vector<KnotError> error;  // N entries (error[0] = 0)
  long rhs_evals = 0;
  bool ok() const { return status == IntegrationStatus::kOk; }
};

// SRBM inputs at time t inside interval k under `hold`.
void SrbmInputsAt(const PlanArrays& plan, InputHold hold, int k, double t, Vector12* c,
                  Vector12* f);

// Integrates the continuous SRBM (plant/srbm.h) under the plan's inputs with `integrator`
// (state size 12; restarted at every knot so no step straddles an input jump).
SrbmRolloutResult RolloutSrbm(const plant::SrbmParams& srbm, const PlanArrays& plan,
                              InputHold hold, RolloutMode mode, Integrator& integrator);

// The plan's own discretization re-done from x_0 with `substeps` equal fixed steps of `method`
// per interval under zero-order-hold inputs (substeps = 1 with forward Euler is exactly the
// paper's transcription). Returns the 12 x N knot states; on failure the remaining columns are
// NaN and *status (if given) says why.
Matrix12X DiscretizeSrbm(const plant::SrbmParams& srbm, const PlanArrays& plan,
                         FixedStepMethod method, int substeps,
                         IntegrationStatus* status = nullptr);

// Convergence study: the error of DiscretizeSrbm(method, m) for each m against `reference`
// (12 x N, e.g. the zero-order-hold open-loop rollout at tight tolerances), measured as the
// largest per-knot 12-state error norm. `order` is the least-squares slope of log(error)
// against log(h) over the substep list (NaN if fewer than two finite positive errors).
struct ConvergencePoint {
  int substeps = 1;
  double h_scale = 1.0;      // 1 / substeps: step relative to the plan's dt
  double max_error = 0.0;    // max_k |x_k - reference_k| (mixed units, as the NLP's state)
  KnotError final_error;     // at the last knot
};
struct ConvergenceResult {
  FixedStepMethod method = FixedStepMethod::kForwardEuler;
  std::vector<ConvergencePoint> points;
  double order = 0.0;
};
ConvergenceResult ConvergenceStudy(const plant::SrbmParams& srbm, const PlanArrays& plan,
                                   FixedStepMethod method, const std::vector<int>& substeps,
                                   const Matrix12X& reference);

// Least-squares slope of log(y) against log(x) over the entries with x, y > 0 and finite.
double LogLogSlope(const std::vector<double>& x, const std::vector<double>& y);

// ---- Full plant ----

// Joint trajectory imposed on the full plant: a C1 piecewise-cubic Hermite interpolation of
// the plan's q_k placed at t_k (k = 0..N-2), held at q_{N-2} at t_{N-1}; slopes are the
// non-uniform central differences of neighbouring knots, zero at both ends. q, qdot and qddot
// are exact derivatives of the same cubic (qddot jumps at knots, which the rollout restarts at).
class JointSpline {
 public:
  explicit JointSpline(const PlanArrays& plan);
  // Interval index containing t (clamped to the horizon).
  int Segment(double t) const;
  void Evaluate(double t, plant::JointVector* q, plant::JointVector* qd,
                plant::JointVector* qdd) const;

 private:
  std::vector<double> t_;
  std::vector<plant::JointVector> q_, slope_;
};

struct FootEvent {
  double t = 0.0;
  int leg = 0;
  int direction = 0;  // -1 foot reaching the ground (height falling through 0), +1 leaving
};

struct FullPlantRolloutResult {
  IntegrationStatus status = IntegrationStatus::kInvalidInput;
  std::string message;
  Matrix12X x;                   // 12 x N trunk states at the knots in the SRBM layout
  std::vector<KnotError> error;  // N entries against the plan's SRBM knots
  std::vector<FootEvent> events;
  long rhs_evals = 0;
  bool ok() const { return status == IntegrationStatus::kOk; }
};

// Where the plan's forces f_k act on the full plant.
enum class ForcePoint {
  kModelFeet,      // at the model's foot points (joint angles from the spline, the true trunk
                   // pose): the plan's legs carry its forces. A foot moves with the trunk, so once the trunk
                   // deviates the force acts where the plan never put it, which feeds back
                   // (feet shifted ahead of the COM pitch the trunk further: open loop diverges).
  kPlanFootholds,  // at the plan's world footholds c_k, as a wrench on the trunk: the forces
                   // the SRBM sees; isolates leg inertia and the COM offset.
};
inline constexpr common::EnumSpelling<ForcePoint> kForcePointNames[] = {
    {ForcePoint::kModelFeet, "feet"}, {ForcePoint::kPlanFootholds, "footholds"}};
const char* ForcePointName(ForcePoint point);  // "feet", "footholds"

struct FullPlantOptions {
  RolloutMode mode = RolloutMode::kOpenLoop;  // per interval: each interval from the plan's knot
  ForcePoint force_point = ForcePoint::kModelFeet;
  // Joints held at locked_q (qdot = qddot = 0) instead of following the plan: the robot is then
  // one rigid body (tests compare it with the SRBM of its composite inertia).
  bool lock_joints = false;
  plant::JointVector locked_q = plant::JointVector::Zero();
  bool detect_events = true;  // foot-ground roots
};

// Integrates the 18-DoF floating-base dynamics (plant/multibody.h) with the joints following
// JointSpline (their accelerations imposed) and the plan's forces f_k (zero-order hold)
// applied at options.force_point. Only the base is integrated: the 6 floating-base rows
// M_bb a_b = -M_bj qddot - b_b + (sum J^T f)_b give its acceleration (the joint torques that
// would realize qddot follow from the other 12 rows and are not needed). State (13) =
// [p_W, quat_WB (w, x, y, z), v_B, omega_B]; the trunk starts at the plan's x_0 (v_B =
// R^T pdot), or at every knot x_k in per-interval mode. The SRBM's p is the trunk origin, as
// here, so the comparison includes the COM offset of the legs that the SRBM neglects
// (srbm_params.h) as well as the leg inertia. Foot-ground events: non-terminal roots of each
// foot's world height (reported, the forces stay the plan's). `integrator` must have state
// size 13.
FullPlantRolloutResult RolloutFullPlant(const plant::RobotModel& model, const PlanArrays& plan,
                                        Integrator& integrator,
                                        const FullPlantOptions& options = {});

// The SRBM-layout state [p_W, Theta ZYX, omega_B, pdot_W] of the trunk from the 13-entry
// full-plant state [p_W, quat_WB (w, x, y, z), v_B, omega_B], and back.
Vector12 TrunkStateAsSrbm(const Eigen::VectorXd& s);
Eigen::VectorXd TrunkStateFromSrbm(const Vector12& x);

inline constexpr int kFullPlantStateSize = 13;

}  // namespace landkit::integrate

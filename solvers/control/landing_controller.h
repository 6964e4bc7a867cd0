// The real-time landing controller (Jeon, Kim & Kim 2022, with Cheetah-Software's WBIC):
// plans a landing with the SRBM trajectory optimization while the robot falls, detects
// touchdown, and tracks the latest feasible plan with the whole-body controller.
//
// Phases (LandingPhase):
//   kAirborne  joint PD (MIT jump-landing gains Kp 25, Kd 1.5) toward the landing crouch, then,
//              once a feasible plan was released, toward the plan's joint angles at its first
//              contact interval (plan_pose_blend, roll_compensation and pitch_compensation below
//              change that goal; their defaults keep the plan's pose). The PD target moves
//              along a velocity- and acceleration-limited profile (q_des, qd_des) so that the
//              joints track it with a small velocity error: the joint-velocity touchdown rule
//              watches that error. Plans are requested
//              (FallCondition = rpy, ω_B, v_W; an upward v_z is requested as 0, the NLP only takes
//              falling conditions) through a PlanChannel (plan_worker.h) that is only ever polled;
//              a request not answered within request_timeout is abandoned (its solve cancelled)
//              and a new one issued. The NLP takes its condition as the state at its first knot,
//              just above the ground, so the shipped controller file turns on predict_touchdown
//              and predict_leg_swing (the struct defaults are the paper's): a request is for the
//              estimate carried ballistically to the lowest foot's touchdown, with the trunk
//              turned by the legs' swing to their touchdown pose, re-requested when that
//              prediction moves. Off: the estimate now, every replan_period (≈10 Hz).
//   kStance    entered at the detected touchdown with a feasible plan: the plan is time-aligned
//              (its first-contact knot ↔ the detection time, plus detection_delay) and placed
//              in the world (below), sampled every tick (SamplePlan) and tracked by the WBC with
//              the plan's forces as f_plan (with stance_force_feedback, plus the body tasks'
//              PD wrench on the tracking error distributed over the stance feet: the plan is
//              open loop, and the QP alone lets its errors go into floating-base acceleration
//              error; with stance_mpc, the shipped setting, the forces come instead from the
//              convex MPC of stance_mpc.h over the plan's next 0.3 s). Stance legs are those
//              the plan has in contact at the sampled time (the plan rejects re-steps, so a leg
//              stays down once it touched).
//   kFinal     after the plan's horizon: the WBC holds all legs that touched in stance and
//              raises / lowers the body to stand_height above the ground estimate over
//              stand_ramp_time, level, at the plan's final x, y and yaw. f_plan is the body
//              wrench the WBC's body tasks ask for (m (a_des + g), I ω̇_des from their PD on the
//              measured pose) distributed over the measured stance feet (DistributeWrench,
//              wbc.h), so that it is consistent with where the COM is over the feet; with
//              stance_mpc the MPC's forces for this target instead.
//              Also entered straight from kAirborne at a touchdown without a feasible plan
//              (no_plan_action kStand, the default): the plan-free landing. A kNoPlanLanding
//              event, counted (NoPlanAtTouchdown()); the legs detected down are the stance legs
//              (a leg joins when the detector sees it land), the others reach for the ground
//              under their hips (level crouch, ground estimate = the detected feet); the body
//              reference first stops the fall and the horizontal velocity with a constant
//              deceleration that ends stop_height above the ground estimate (at least
//              stop_min_time), level at the touchdown yaw, then ramps to stand_height as above.
//   kFallback  touchdown without a feasible plan when no_plan_action is kFallbackPd, or the WBC
//              failing for max_wbc_failures consecutive ticks: joint PD holding the fallback
//              pose (the PD landing crouch, gains of plant::PdHoldOptions). Never left.
// A WBC failure is never silent: every failed tick is a kWbcFailure event, is counted
// (WbcFailures()) and returns status kFallback. Its safe action: an invalid WBC output is
// replaced by the fallback PD command; a failed QP uses the WBC's output with the QP's
// corrections set to zero (the plan's forces, which the NLP made friction-feasible).
//
// Touchdown detection (TouchdownDetection), armed touchdown_arm_time after Reset, run in every
// phase (per-leg events after the first touchdown are informative only: the stance legs are the
// plan's, and the fallback PD does not use them):
//   kMomentum (default): a generalized-momentum contact observer on the full floating-base
//     model (plant/multibody.h). With p = M(q) v, the equations of motion give
//     ṗ = S τ + Σ J_cᵀ f_c − b(q, v) + Ṁ v; the observer integrates the model's prediction of
//     p over each tick (τ: the previous command evaluated by the motor-board law at the start
//     and end of the tick, through the actuator model, minus joint damping and dry friction;
//     b and Ṁ v from the two ends) and its residual r = K (p − p̂) estimates the external
//     generalized force, which in flight is zero whatever the legs are commanded to do. A leg's
//     3 joint rows of r are J_legᵀ f: the estimated foot force f̂ = J_leg⁻ᵀ r_leg (damped), and
//     the leg touched when f̂_z exceeds touchdown_force_threshold. Needs the body estimate
//     (attitude, rates, velocity), which the WBC needs anyway.
//   kJointVelocity (the paper's rule, kept as the baseline): a leg touched when any of its
//     joints' velocity error |q̇ − q̇_des| exceeds touchdown_qd_threshold (the impact spikes
//     the joint rates while the profile keeps the flight error small; a plan switch that moves
//     the legs faster than they can follow fires it in the air).
//   kFootHeight: a leg touched when its foot, from the body estimate and forward kinematics, is
//     below ground_height + touchdown_foot_height (needs a height estimate the paper did not
//     assume). kEither: the first of both.
// The first leg that touched defines the touchdown time.
//
// Placing the plan in the world: the plan lives in the NLP's frame (knot 0 at the request's
// attitude, ground z = 0, x = y = 0 at knot 0). At touchdown the controller computes a
// PlanAlignment: a yaw rotation Δψ = measured yaw − plan yaw at the aligned time, a horizontal
// offset that puts the plan's body x, y at the measured ones, and a vertical offset = the
// ground estimate (mean height of the feet the plan has in contact then, from the estimate and
// forward kinematics; the feet detected down if the plan has none). All plan quantities (body
// pose and velocity, feet, forces) are mapped with it.
//
// Plan interpolation (SamplePlan): states linearly between knots; the accelerations are the
// knot differences over the interval (what the forward-Euler plan integrates); the forces (and
// joint angles) are held over an interval, as the NLP models them; the feet linearly between
// interval values (their velocity the difference quotient). At a knot time t_k the sample
// returns x_k, f_k, c_k, q_k exactly.
//
// Allocation and exceptions: the constructors allocate everything (event ring buffer, plan
// buffers, WBC, worker thread) and throw common::ConfigError for invalid options. Reset() may
// allocate. Tick() does not allocate, throw or wait for a plan: the plan channel is polled.
// Faults: non-finite encoder readings, or a non-finite command from any phase, give status
// kFault with a damping hold (τ_ff = 0, Kp = 0, Kd = fallback_kd toward q̇ = 0: the legs are
// braked, not released) and a kFault event. An invalid body estimate (an entry not finite, or
// R_WB not a rotation up to drift: solvers::OrientationUsable, e.g. a zero matrix) means no
// plan request and, in stance / final, the fallback PD command (status kFallback) for that tick (the
// airborne PD does not use the estimate). The returned command is always finite: τ_ff within
// the model's joint torque limits, q_des within the URDF joint limits, gains finite and >= 0.
//
// Events (plan requests with time, latency, status, iterations; touchdowns per leg; phase
// changes; timeouts; WBC failures) go to a preallocated ring buffer, read with DrainEvents()
// between ticks (never during one); when full, the oldest are overwritten and counted.
#pragma once

#include <array>
#include <chrono>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "plant/controller_interface.h"
#include "plant/multibody.h"
#include "plant/robot_model.h"
#include "solvers/planning/ipopt_solver.h"
#include "solvers/planning/landing_nlp.h"
#include "solvers/control/plan_worker.h"
#include "solvers/control/stance_mpc.h"
#include "solvers/control/wbc.h"
#include "toolkit/common/enum_names.h"

namespace landkit::solvers {

// Enum spellings in YAML, CSV and JSON (toolkit/common/enum_names.h): lower snake_case.
enum class LandingPhase { kAirborne, kStance, kFinal, kFallback };
inline constexpr common::EnumSpelling<LandingPhase> kLandingPhaseNames[] = {
    {LandingPhase::kAirborne, "airborne"},
    {LandingPhase::kStance, "stance"},
    {LandingPhase::kFinal, "final"},
    {LandingPhase::kFallback, "fallback"},
};
const char* LandingPhaseName(LandingPhase phase);  // kLandingPhaseNames

enum class TouchdownDetection { kMomentum, kJointVelocity, kFootHeight, kEither };
inline constexpr common::EnumSpelling<TouchdownDetection> kTouchdownDetectionNames[] = {
    {TouchdownDetection::kMomentum, "momentum"},
    {TouchdownDetection::kJointVelocity, "joint_velocity", "joint-velocity"},
    {TouchdownDetection::kFootHeight, "foot_height", "foot-height"},
    {TouchdownDetection::kEither, "either"},
};
const char* TouchdownDetectionName(TouchdownDetection d);  // kTouchdownDetectionNames
// Throws common::ConfigError("<what>: 'x' is not one of momentum, ...").
TouchdownDetection ParseTouchdownDetection(const std::string& name,
                                           const std::string& what = "touchdown detection");

using JointTypeArray = std::array<double, plant::kJointsPerLeg>;  // ab/ad, hip, knee

// What the controller does at a touchdown without a feasible plan (kFinal doc above).
enum class NoPlanAction { kStand, kFallbackPd };
inline constexpr common::EnumSpelling<NoPlanAction> kNoPlanActionNames[] = {
    {NoPlanAction::kStand, "stand"},
    {NoPlanAction::kFallbackPd, "fallback_pd"},
};
const char* NoPlanActionName(NoPlanAction a);
NoPlanAction ParseNoPlanAction(const std::string& name, const std::string& what = "no_plan_action");

struct LandingControllerOptions {
  double control_rate = 500.0;  // Hz, the rate the closed loop ticks Tick() at (MIT: 500)
  // Airborne joint PD (MIT jump landing) and the pose before a plan exists.
  JointTypeArray airborne_kp{25.0, 25.0, 25.0};  // N m / rad
  JointTypeArray airborne_kd{1.5, 1.5, 1.5};     // N m s / rad
  JointTypeArray airborne_q{0.0, -0.8, 1.6};     // rad, landing crouch
  // Airborne joint goal once a plan exists, per joint type: crouch + plan_pose_blend (plan
  // touchdown pose - crouch), each in [0, 2]. 1: the plan's pose (the paper's); 0: the crouch (the plan is used
  // from touchdown on). Swinging the legs to a rolled or pitched plan's pose turns the trunk
  // further (angular momentum the SRBM plan does not model).
  JointTypeArray plan_pose_blend{1.0, 1.0, 1.0};
  // Airborne, with a plan: keep the legs at the world orientation the plan's touchdown pose
  // has at the plan's touchdown attitude. The ab/ad goals are shifted by roll_compensation x
  // (plan roll - measured roll) and the hip goals by pitch_compensation x (measured pitch -
  // plan pitch), at the plan's first-contact knot (each error clamped to 0.6 rad): when the
  // trunk rolls or pitches away from the plan (the leg swing itself turns it), the legs still
  // reach for the ground where the plan put them. 0: off (the paper's); 1: full. In [0, 2].
  double roll_compensation = 0.0;
  double pitch_compensation = 0.0;
  double target_max_velocity = 8.0;              // rad/s, airborne PD target profile
  // Measured on a toy joint plant (tests: I = 0.01 kg m^2, Kp 25, Kd 1.5, PD at 1 kHz, 500 Hz
  // ticks): 200 rad/s^2 gave a 2.9 rad/s velocity error where the profile switches from
  // acceleration to braking; the error scales with the acceleration limit.
  double target_max_acceleration = 100.0;        // rad/s^2
  // Planning.
  double replan_period = 0.1;    // s between requests while airborne
  // Condition of a request. false (the paper's): the current estimate (rpy, ω_B, v_W), which a
  // plan takes as the state just before touchdown (a request at release from rest asks for a
  // landing at ≈0.5 m/s). true: the estimate propagated ballistically to the predicted
  // touchdown of the lowest foot on the ground at ground_height (v_W + g t_td, attitude
  // rotated by ω_B t_td, ω_B kept), and a re-plan only when that prediction moved by more than
  // replan_tolerance since the last request (a free fall is predictable: few plans, and the
  // warm re-plans of a nearly unchanged condition take 7-12 iterations instead of 54-66).
  // data/controllers/landing.yaml: true.
  bool predict_touchdown = false;
  double replan_tolerance = 0.05;  // max |Δv_W| (m/s), |Δrpy| (rad), |Δω_B| (rad/s) to skip
  // Once a plan is in use, no re-plan is requested whose release (request + the latency of the
  // last released answer) would come after the ballistically predicted touchdown of the lowest
  // foot on ground_height (it could never be used; its solve only takes CPU from the loop). A
  // ground lower than ground_height only loses such a late refinement.
  bool skip_late_replans = true;
  // Condition of a request: the trunk attitude the legs' swing to their touchdown pose will
  // give it (plant/flight_swing.h), instead of the attitude now. The goal pose is the active
  // plan's touchdown pose (the landing crouch before a plan exists) shifted as the next plan is
  // expected to shift it, by the attitude change: ab/ad by -Δroll, hip by +Δpitch (legs keep
  // their world orientation); three fixed-point passes. The request's ω_B (and the ballistic
  // rotation of predict_touchdown) is the rate the trunk keeps once the joints stop
  // (plant::StillJointsAngularVelocity): a rate the swing itself induces ends with the swing. A single-rigid-body plan otherwise
  // assumes the attitude of the request at touchdown while the swing rolls a 0.45 rad trunk to
  // ≈0.64 rad. False: the measured (or ballistically predicted) attitude.
  // data/controllers/landing.yaml: true.
  bool predict_leg_swing = false;
  double request_timeout = 0.3;  // s, an unanswered request is abandoned and re-issued
  PlanWorkerOptions worker;      // failure injection (tests)
  // Touchdown.
  TouchdownDetection touchdown_detection = TouchdownDetection::kMomentum;
  double touchdown_force_threshold = 40.0;  // N, estimated foot f_z (kMomentum)
  double observer_gain = 150.0;             // 1/s, K of the momentum observer (kMomentum)
  double touchdown_qd_threshold = 4.0;  // rad/s on |q̇ − q̇_des| (kJointVelocity, kEither)
  double touchdown_foot_height = 0.01;  // m above ground_height (kFootHeight)
  double ground_height = 0.0;           // m, world z of the ground (kFootHeight only)
  double touchdown_arm_time = 0.03;     // s after Reset before the detector is armed
  double detection_delay = 0.0;         // s, added to the aligned plan time at touchdown
  // Stance / final.
  WbcOptions wbc;
  double stand_height = 0.25;     // m, body above the ground estimate in kFinal
  // Stance: add to the plan's forces the body tasks' PD wrench on the tracking error (pose and
  // twist vs the plan), distributed over the stance feet (DistributeWrench). Off: the plan's
  // forces alone, the tracking feedback only through the WBC's task accelerations.
  bool stance_force_feedback = true;
  // Stance / final: a leg the touchdown detector saw land before the plan's contact for it is a
  // stance leg from then on (contact constraint, a share of the feedback wrench) instead of a
  // swing leg tracking the plan's foot, which is still in the air in the plan. Off (default):
  // the plan's contact sequence alone. Measured (1.5 m release, pitch -1.2..1.2 rad, 13 drops,
  // reports/closed_loop.md): on, pitch -1.0 ended knee_contact instead of success and the
  // knees came lower at -0.8; no condition improved. Kept for further experiments.
  bool stance_early_contact = false;
  // Stance / final: the stance feet's forces (the WBC's f_plan) from the short-horizon convex
  // MPC of stance_mpc.h, solved every stance_mpc_period from the measured trunk state and the
  // measured feet of the stance legs. Its reference is the plan placed in the world, sampled at
  // the horizon's steps (stance), or the final phase's target (the plan-free stop profile, the
  // height ramp, level); its force reference the plan's forces (stance) or m g shared evenly
  // (final). It replaces the feedback wrench's pseudo-inverse split (stance_force_feedback)
  // and the final phase's DistributeWrench, which after a large touchdown error ask for pulling
  // forces. A failed MPC solve is a kMpcFailure event, counted (MpcFailures()); its safe
  // action is that tick's split wrench. Off (the paper's): plan forces + the split feedback.
  // data/controllers/landing.yaml: on, with a friction pyramid of 0.4 (measured on the Table 1
  // sample: reports/closed_loop.md).
  bool stance_mpc = false;
  // Final phase: the stand target's horizontal position moves in stand_shift_time (a
  // smoothstep, at rest at both ends) from where the phase started (the plan's last body
  // position, or the plan-free stop's end) to above the centroid of the measured stance feet.
  // Off: it stays where the phase started, which after a bounce or a slip can lie beyond every
  // foot, and the MPC then pushes the trunk over its front feet (the 2.5 m, v_x 1 m/s drop).
  bool stand_over_feet = false;
  double stand_shift_time = 0.2;  // s
  // Stance: the plan's horizontal body path is shifted by the mean offset of the measured
  // stance feet from the plan's feet for the same legs, so the trunk keeps its planned place
  // over the feet it stands on rather than over where the plan put them. Off: the plan as
  // aligned at touchdown.
  bool stance_plan_over_feet = false;
  // Stance / final: a stance leg whose foot (estimate + forward kinematics) is more than
  // reacquire_height above the ground estimate while the momentum observer sees less than
  // touchdown_force_threshold on it has lost its contact (the trunk rolled or pitched away from
  // it): it becomes a swing leg reaching straight down for the ground estimate, and a stance
  // leg again once its foot is within 5 mm of the ground estimate or the observer sees the
  // force. Off: a planned stance leg stays a contact constraint in the air, holding its pose
  // relative to the trunk. Measured worse on the Table 1 sample (reports/closed_loop.md); off in
  // data/controllers/landing.yaml.
  bool stance_reacquire = false;
  double reacquire_height = 0.02;  // m
  // With stance_mpc: also while the plan is tracked (kStance); false: the final phase only
  // (after the plan's horizon, and the plan-free landing), the plan's stance keeping its own
  // forces + the split feedback.
  bool stance_mpc_during_plan = true;
  StanceMpcOptions mpc;
  double stance_mpc_period = 0.01;  // s between MPC solves (the forces are held between)
  // The impact: for the first mpc_impact_time s after a touchdown whose sink speed (the
  // trunk's −v_z at the last airborne tick or the touchdown tick, whichever is larger) is above
  // mpc_impact_min_speed, the MPC runs with mpc_impact instead, whose horizon starts with short
  // steps (StanceMpcOptions::first_steps). A 30 ms first step resolves a 7 m/s impact too
  // coarsely: it asks for less than half the force that stops the trunk above the knee stops.
  // At the Table 1 speeds (≤ 6 m/s), though, short first steps tip more drops, in the impact
  // window as well as all through stance (reports/closed_loop.md section 10).
  // mpc_impact_time 0: never.
  double mpc_impact_time = 0.0;
  double mpc_impact_min_speed = 6.0;  // m/s
  StanceMpcOptions mpc_impact;
  double stand_ramp_time = 0.5;   // s to move from the plan's final height to stand_height
  // Touchdown without a feasible plan (kFinal / kFallback doc above).
  NoPlanAction no_plan_action = NoPlanAction::kStand;
  double stop_height = 0.17;      // m, body above the ground estimate where the plan-free
                                  // landing's deceleration profile ends
  double stop_min_time = 0.08;    // s, shortest stop (caps the deceleration of slow touchdowns)
  // Experiment: true makes every touchdown a plan-free landing (plans are still requested and
  // recorded, never tracked). Default false.
  bool ignore_plan_at_touchdown = false;
  int max_wbc_failures = 10;      // consecutive invalid WBC outputs before kFallback
  // Fallback joint PD (plant::PdHoldOptions defaults: measured on ODE drops).
  JointTypeArray fallback_q{0.0, -0.8, 1.6};
  JointTypeArray fallback_kp{40.0, 40.0, 40.0};
  JointTypeArray fallback_kd{4.0, 4.0, 4.0};
  int event_capacity = 4096;      // ring buffer size

  double ControlPeriod() const { return 1.0 / control_rate; }
  // Throws common::ConfigError naming the first invalid field.
  void Validate() const;
};

// The controller configuration file (data/controllers/landing.yaml): the controller options
// and the options of its Ipopt plan source. Strict YAML; the planner's `nlp` key is a path to
// a LandingNlpOptions file relative to the directory of yaml_path. Throws common::ConfigError.
// The planner's `knee_min_height` replaces the NLP file's knee bound (that file bounds the knee
// joint centre; the controller's plans keep the world's knee sphere off the ground); both values
// are kept so that outputs can show the override. Likewise the planner's `mu` replaces the NLP
// file's friction coefficient: the controller plans with a margin below the ground's.
struct LandingControllerConfig {
  LandingControllerOptions controller;
  IpoptPlanSourceOptions planner;
  std::string nlp_file;                   // resolved path of the planner's `nlp` file
  double nlp_file_knee_min_height = 0.0;  // m, that file's knee_min_height (replaced)
  double nlp_file_mu = 0.0;               // that file's mu (replaced)
};
LandingControllerConfig LoadLandingControllerConfig(const std::string& yaml_path);

// One sample of a plan at plan time t (NLP frame, physical units).
struct PlanSample {
  int interval = 0;  // k with t_k <= t < t_{k+1}, clamped to [0, N-2]
  double s = 0.0;    // fraction of the interval, [0, 1]
  Eigen::Vector3d p = Eigen::Vector3d::Zero();           // body position, m
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();         // ZYX, rad
  Eigen::Vector3d omega_B = Eigen::Vector3d::Zero();     // rad/s
  Eigen::Vector3d v = Eigen::Vector3d::Zero();           // m/s
  Eigen::Vector3d a = Eigen::Vector3d::Zero();           // m/s^2
  Eigen::Vector3d omegadot_B = Eigen::Vector3d::Zero();  // rad/s^2
  std::array<Eigen::Vector3d, plant::kNumLegs> foot{};    // m
  std::array<Eigen::Vector3d, plant::kNumLegs> foot_v{};  // m/s
  std::array<Eigen::Vector3d, plant::kNumLegs> force{};   // N
  plant::JointVector q = plant::JointVector::Zero();     // rad
  PlanSample();
};

// Samples `plan` (>= 2 knots, matrices sized as LandingPlan says) at plan time t; t outside
// [t_0, t_{N-1}] is clamped. No allocation.
void SamplePlan(const LandingPlan& plan, double t, PlanSample* out) noexcept;

// Rigid placement of the plan in the world: p_W = Rz(yaw) p_plan + offset; vectors rotated by
// Rz(yaw); yaw added to the plan's yaw angle.
struct PlanAlignment {
  double yaw = 0.0;                                   // rad
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();   // m
};

// The WBC command of a sample placed with `alignment`. Stance legs read f_plan_W, swing legs
// their feet. No allocation.
void PlanSampleToWbcCommand(const PlanSample& sample, const PlanAlignment& alignment,
                            WbcCommand* command) noexcept;

enum class ControllerEventType {
  kPhaseChange,   // from, to
  kPlanRequest,   // request_id, condition in rpy / omega_B / v_W
  kPlanReleased,  // request_id, t_request, latency, solve_wall_time, status, iterations,
                  // plan_ok, plan_used (false when it arrived after touchdown or was infeasible)
  kPlanAbandoned, // request_id abandoned: request_timeout passed, or touchdown came first
  kTouchdown,     // leg (one event per leg, the first one also switches the phase)
  kWbcFailure,    // the WBC returned an invalid output this tick (message: why); a fault
  kInvalidEstimate,  // invalid body estimate or non-finite encoders (once per streak)
  kFault,         // a non-finite command was replaced by the damping hold
  kNoPlanLanding, // touchdown without a feasible plan: the plan-free landing (no_plan_action)
  kMpcFailure,    // the stance MPC did not solve (message: why); its safe action is used
};
inline constexpr common::EnumSpelling<ControllerEventType> kControllerEventTypeNames[] = {
    {ControllerEventType::kPhaseChange, "phase_change"},
    {ControllerEventType::kPlanRequest, "plan_request"},
    {ControllerEventType::kPlanReleased, "plan_released"},
    {ControllerEventType::kPlanAbandoned, "plan_abandoned"},
    {ControllerEventType::kTouchdown, "touchdown"},
    {ControllerEventType::kWbcFailure, "wbc_failure"},
    {ControllerEventType::kInvalidEstimate, "invalid_estimate"},
    {ControllerEventType::kFault, "fault"},
    {ControllerEventType::kNoPlanLanding, "no_plan_landing"},
    {ControllerEventType::kMpcFailure, "mpc_failure"},
};
const char* ControllerEventTypeName(ControllerEventType type);  // kControllerEventTypeNames

struct ControllerEvent {
  ControllerEventType type = ControllerEventType::kPhaseChange;
  double t = 0.0;  // s, tick time
  int request_id = -1;
  double t_request = 0.0;        // s
  double latency = 0.0;          // s, release time - request time
  double solve_wall_time = 0.0;  // s
  double solve_cpu_time = 0.0;   // s, CPU time of the worker thread on that solve
  // kPlanReleased of a re-plan used while airborne: largest change of the airborne joint goal
  // (the plans' touchdown poses), rad; 0 for the first plan. The commanded q_des moves there
  // along the rate-limited profile, so it never jumps itself.
  double joint_jump = 0.0;
  SolveStatus status = SolveStatus::kFailed;
  int iterations = 0;
  bool plan_ok = false;
  bool plan_used = false;
  bool warm_started = false;
  PlanStart start = PlanStart::kNone;  // kPlanReleased: how its solve started (plan_worker.h)
  int warm_iterations = 0;             // kPlanReleased: iterations of the warm attempt
  bool injected_failure = false;
  int leg = -1;
  LandingPhase from = LandingPhase::kAirborne, to = LandingPhase::kAirborne;
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero(), omega_B = Eigen::Vector3d::Zero(),
                  v_W = Eigen::Vector3d::Zero();  // kPlanRequest: the requested condition
  const char* message = "";  // static string
};

class LandingController final : public plant::Controller {
 public:
  // With the Ipopt plan source built from `planner`. The model is copied.
  LandingController(const plant::RobotModel& model, const LandingControllerOptions& options,
                    const IpoptPlanSourceOptions& planner);
  // With any plan source in a PlanWorker (tests: scripted or failing sources).
  LandingController(const plant::RobotModel& model, const LandingControllerOptions& options,
                    std::unique_ptr<PlanSource> source);
  // With any plan channel (a simulation's latency model around a PlanWorker). Non-null.
  LandingController(const plant::RobotModel& model, const LandingControllerOptions& options,
                    std::unique_ptr<PlanChannel> channel);
  ~LandingController() override;

  void Reset(const plant::ControllerInput& first) override;
  plant::ControllerOutput Tick(const plant::ControllerInput& in) noexcept override;
  std::string_view Name() const noexcept override { return "landing"; }

  // Appends the events since the last call to *out (allocates: call between ticks) and clears
  // the buffer. Returns how many events were lost to ring-buffer overflow since Reset.
  long DrainEvents(std::vector<ControllerEvent>* out);

  LandingPhase Phase() const noexcept { return phase_; }
  // True once the controller runs the plan-free landing (kFinal without a tracked plan).
  bool PlanFreeLanding() const noexcept { return plan_free_; }
  bool HasPlan() const noexcept { return has_plan_; }
  double TouchdownTime() const noexcept { return t_touchdown_; }  // -1 before touchdown
  // True if the first touchdown came without a feasible plan (outcome flag no_plan).
  bool NoPlanAtTouchdown() const noexcept { return no_plan_at_touchdown_; }
  // Desired ground reaction forces of the last tick (world, N; zero for swing legs): the WBC's
  // f_plan in stance and final. False (and *f zeroed) in the other phases.
  bool DesiredForces(std::array<Eigen::Vector3d, plant::kNumLegs>* f) const noexcept;
  // The plan in use (valid when HasPlan()) and its alignment (valid after touchdown).
  const LandingPlan& ActivePlan() const noexcept { return active_.result.plan; }
  const PlanAlignment& Alignment() const noexcept { return alignment_; }
  // The momentum observer's estimated foot forces of the last tick (world, N; zero before it
  // has two ticks or without a finite body estimate).
  const std::array<Eigen::Vector3d, plant::kNumLegs>& EstimatedFootForces() const noexcept {
    return obs_force_;
  }
  // The last WBC output (stance / final ticks).
  const WbcOutput& LastWbcOutput() const noexcept { return wbc_out_; }
  // The last WBC command (stance / final), for plotting desired vs actual forces.
  const WbcCommand& LastWbcCommand() const noexcept { return wbc_cmd_; }
  const StanceMask& Stance() const noexcept { return stance_; }
  const LandingControllerOptions& options() const noexcept { return options_; }
  const PlanChannel& Planner() const noexcept { return *planner_; }
  // Ticks since Reset whose WBC output was invalid (each also a kWbcFailure event), and ticks
  // with status kFault.
  long WbcFailures() const noexcept { return wbc_failures_total_; }
  long Faults() const noexcept { return faults_total_; }
  // Stance-MPC solves since Reset, and those that failed (each also a kMpcFailure event).
  long MpcSolves() const noexcept { return mpc_solves_; }
  long MpcFailures() const noexcept { return mpc_failures_; }
  // The forces in effect come from the impact MPC (mpc_impact_time after touchdown).
  bool MpcImpactActive() const noexcept { return mpc_impact_active_; }

 private:
  void Push(const ControllerEvent& e) noexcept;
  void SetPhase(double t, LandingPhase to, const char* why) noexcept;
  void HandleRelease(double t) noexcept;
  void MaybeRequest(const plant::ControllerInput& in) noexcept;
  // R_WB after the legs swing from in.q to the expected touchdown pose (predict_leg_swing).
  Eigen::Matrix3d PredictSwingAttitude(const plant::ControllerInput& in,
                                       const Eigen::Matrix3d& r_wb) noexcept;
  void DetectTouchdown(const plant::ControllerInput& in) noexcept;
  // Momentum observer: update with this tick's input (before the command is chosen), and
  // remember the torque of the new command at this input (after it is chosen).
  void ObserverUpdate(const plant::ControllerInput& in) noexcept;
  void ObserverCommand(const plant::ControllerInput& in, const plant::JointCommand& cmd) noexcept;
  plant::JointVector NetJointTorque(const plant::JointCommand& cmd, const plant::JointVector& q,
                                    const plant::JointVector& qd) const noexcept;
  void StartStance(const plant::ControllerInput& in) noexcept;
  // The plan-free landing (kFinal without a plan): its stop profile from the touchdown state.
  void StartPlanFreeLanding(const plant::ControllerInput& in, const char* why) noexcept;
  void AirborneCommand(const plant::ControllerInput& in, plant::JointCommand* cmd) noexcept;
  void FallbackCommand(plant::JointCommand* cmd) const noexcept;
  void DampingCommand(plant::JointCommand* cmd) const noexcept;
  // Returns false if the WBC failed this tick: an invalid output (the command is then the
  // fallback PD) or a failed QP (the WBC's output without QP corrections).
  bool StanceCommand(const plant::ControllerInput& in, plant::JointCommand* cmd) noexcept;
  bool FinalCommand(const plant::ControllerInput& in, plant::JointCommand* cmd) noexcept;
  // The body tasks' PD wrench on the error of the measured body vs wbc_cmd_ (W, about p_W):
  // force m (a_des + ff_gravity g ẑ), moment I_W ω̇_des.
  void TaskWrench(const plant::ControllerInput& in, bool with_feedforward, Eigen::Vector3d* force,
                  Eigen::Vector3d* moment) const noexcept;
  bool RunWbc(const plant::ControllerInput& in, plant::JointCommand* cmd) noexcept;
  // The final phase's body target at t_rel after t_final_ (stop profile, then height ramp).
  void FinalTarget(double t_rel, Eigen::Vector3d* p, Eigen::Vector3d* v,
                   Eigen::Vector3d* a) const noexcept;
  // Stance MPC (options_.stance_mpc): solves when due (or when the stance set changed) with
  // mpc_ref_ / mpc_f_ref_ filled by the caller through `fill` (called only when solving), and
  // writes the held forces to wbc_cmd_.f_plan_W. False when the MPC failed this tick (a
  // kMpcFailure event): f_plan_W is then untouched.
  template <typename Fill>
  bool MpcForces(const plant::ControllerInput& in, Fill fill) noexcept;
  // stance_reacquire: takes the legs that lost their contact out of stance_ (lifted_), and
  // ReachTargets gives them their swing targets (after the phase's own targets are set).
  void ReacquireContacts(const plant::ControllerInput& in) noexcept;
  void ReachTargets(const plant::ControllerInput& in) noexcept;
  void Sanitize(plant::JointCommand* cmd) const noexcept;
  Eigen::Vector3d FootWorld(const plant::ControllerInput& in, int leg) const noexcept;

  plant::RobotModel model_;  // owned copy: the WBC keeps a reference to it
  LandingControllerOptions options_;
  double mass_ = 0.0;
  Eigen::Matrix3d srbm_inertia_B_ = Eigen::Matrix3d::Identity();  // SRBM, about the COM
  std::unique_ptr<PlanChannel> planner_;
  WholeBodyController wbc_;

  plant::JointVector q_lo_, q_hi_, tau_limit_;
  plant::JointVector airborne_kp_, airborne_kd_, airborne_goal_, fallback_q_, fallback_kp_,
      fallback_kd_;

  // Run state.
  bool reset_done_ = false;
  LandingPhase phase_ = LandingPhase::kAirborne;
  double t_reset_ = 0.0, t_prev_ = 0.0;
  double next_request_t_ = 0.0;
  bool has_plan_ = false;
  PlanResponse incoming_, active_;
  int plan_first_contact_ = -1;  // earliest first-contact interval of the active plan
  bool has_requested_ = false;   // a request was issued since Reset (predict_touchdown)
  FallCondition last_condition_;  // its condition
  plant::JointVector target_q_, target_qd_;  // airborne PD profile
  plant::JointVector last_qd_des_;           // q̇_des of the previous command (detector)
  std::array<bool, plant::kNumLegs> leg_touched_{};
  double t_touchdown_ = -1.0;
  double touchdown_sink_speed_ = 0.0;  // −v_z of the trunk hitting the ground at t_touchdown_, m/s
  double airborne_sink_speed_ = 0.0;   // −v_z of the trunk at the last airborne tick, m/s
  bool no_plan_at_touchdown_ = false;
  double plan_t_touchdown_ = 0.0;  // plan time aligned with t_touchdown_
  PlanAlignment alignment_;
  double ground_z_ = 0.0;
  // Final phase targets. The stop profile (plan-free landing only; final_t_stop_ = 0 after a
  // plan): p = final_p0_ + final_v0_ s + a s^2 / 2, a = -final_v0_ / final_t_stop_, for
  // s = t - t_final_ < final_t_stop_; then the height ramp from final_z_start_.
  double t_final_ = 0.0, final_z_start_ = 0.0, final_yaw_ = 0.0, final_t_stop_ = 0.0;
  Eigen::Vector3d final_xy_ = Eigen::Vector3d::Zero();
  Eigen::Vector2d final_feet_xy_ = Eigen::Vector2d::Zero();  // stand_over_feet: this tick's
  Eigen::Vector3d final_p0_ = Eigen::Vector3d::Zero(), final_v0_ = Eigen::Vector3d::Zero();
  bool plan_free_ = false;  // kFinal entered at touchdown without tracking a plan
  int wbc_failures_ = 0;             // consecutive
  long wbc_failures_total_ = 0, faults_total_ = 0;
  double last_latency_ = 0.0;        // s, release - request of the last released answer
  bool invalid_streak_ = false;

  plant::RobotData swing_data_;  // scratch of PredictSwingAttitude

  // Momentum observer (its M, b and contact Jacobians are the WBC's, wbc_.Dynamics).
  bool obs_ready_ = false;         // p̂ initialised from a finite sample
  bool obs_cmd_valid_ = false;     // obs_cmd_ / obs_tau_start_ belong to the previous tick
  plant::VelocityVector obs_p_hat_ = plant::VelocityVector::Zero();
  plant::VelocityVector obs_r_ = plant::VelocityVector::Zero();
  plant::VelocityVector obs_v_prev_ = plant::VelocityVector::Zero();
  plant::VelocityVector obs_b_prev_ = plant::VelocityVector::Zero();
  plant::MassMatrixType obs_m_prev_ = plant::MassMatrixType::Zero();
  plant::JointVector obs_tau_start_ = plant::JointVector::Zero();
  plant::JointCommand obs_cmd_;
  std::array<Eigen::Vector3d, plant::kNumLegs> obs_force_{};

  // Stance MPC state and scratch.
  StanceMpc mpc_, mpc_impact_;
  bool mpc_impact_active_ = false;  // the last MPC solve was mpc_impact_'s
  std::array<StanceMpcState, StanceMpc::kMaxSteps> mpc_ref_{};
  std::array<std::array<Eigen::Vector3d, plant::kNumLegs>, StanceMpc::kMaxSteps> mpc_f_ref_{};
  std::array<Eigen::Vector3d, plant::kNumLegs> mpc_forces_{};
  std::array<bool, plant::kNumLegs> lifted_{};  // stance_reacquire: lost contact, reaching
  bool mpc_valid_ = false;     // mpc_forces_ hold a solve for mpc_stance_
  double mpc_t_ = 0.0;         // time of that solve
  StanceMask mpc_stance_{};
  long mpc_solves_ = 0, mpc_failures_ = 0;
  PlanSample mpc_sample_;
  WbcCommand mpc_cmd_;

  PlanSample sample_;
  WbcCommand wbc_cmd_;
  WbcOutput wbc_out_;
  StanceMask stance_{};

  std::vector<ControllerEvent> events_;  // ring buffer, capacity options_.event_capacity
  int event_head_ = 0, event_count_ = 0;
  long events_dropped_ = 0;
};

}  // namespace landkit::solvers

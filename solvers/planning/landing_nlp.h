// The landing NLP of Jeon, Kim & Kim (ICRA 2022) as a solver-independent
// SparseNlp: a contact-implicit trajectory optimization over the single-rigid-body model with
// leg kinematics, exact sparse first and second derivatives.
//
// Variables (see NlpLayout in nlp_layout.h for the exact indices), knots k = 0..N-1, intervals
// k = 0..N-2 (0-based; the paper's knot 1 is k = 0):
//   x_k  (12) SRBM state [p_W, Theta = (roll, pitch, yaw) ZYX, omega_B, pdot_W]
//   c_k  (12) foot positions in the world, leg-major (FR, FL, HR, HL), m
//   ft_k (12) SCALED ground reaction forces in the world: f = force_scale * ft,
//             force_scale = m g / 4 (measured to remove Ipopt restorations); 1 if
//             options.scale_forces is false. LandingPlan always holds physical forces (N).
//   q_k  (12) joint angles (only if options.kinematics), rad
// x_0 is fixed through equal bounds (from the FallCondition). c_0 is free within the legs'
// reach (options.free_initial_feet, the default; full problem only) or fixed the same way at
// its nominal, l_td below the SRBM hips, straight down or along the body axis
// (options.initial_feet); the nominal also fixes the initial height.
//
// Constraint rows (families, in this order of family index):
//   dynamics         12 / interval, = 0: the selected Transcription of the SRBM (plant/srbm.h)
//   complementarity  1 / leg / interval, f_z c_z <= eps (physical f)
//   no_slip          3 / leg / interval k < N-2, |f_z,k (c_{k+1} - c_k)| <= eps per axis
//   friction         4 / leg / interval, |f_x|, |f_y| <= 0.71 mu f_z (pyramid)
//   kinematic_box    3 / leg / interval k >= 1: p_rel = c - (p + R p_hip) (world frame, as
//                    the author), |x| <= x0 + b_x(v), y within [y_in inboard, y0 + b_y(v)
//                    outboard], z in [z_lo, z_hi]
//   leg_length       1 / leg / interval k >= 1: |p_rel|^2 <= l_max^2
//   foot_fk          3 / leg / interval: |c - (p + R FK(q))| <= fk_tolerance per axis
//   torque           3 / leg / interval: |J(q)^T (-R^T f)| <= tau_max per joint
//   knee_height      1 / leg / interval, only if options.knee_constraint and kinematics: knee
//                    p_z + (R knee_B(q))_z >= knee_min_height (not in the author's formulation;
//                    her validity check rejects knees below -2.5 cm after the fact)
// (box and leg length are skipped at k = 0, where all their variables are fixed.) The last
// three families exist only with kinematics. Variable-bound families (not rows) are reported
// through VariableFamily(), each variable in at most one: initial (x_0 fixed; c_0 too unless
// free_initial_feet), state_bounds (z >= z_min, |pitch| <= pitch_max at k = 1..N-2), terminal (z, roll, pitch,
// omega at k = N-1, intersected with the state bounds), contact_bounds (c_z >= 0 at k >= 1, a
// free c_0,z >= the lowest nominal knot-0 foot, f_z >= 0),
// joint_limits.
//
// Rows and bounds have one source: each family creates its rows together with their bound
// rule (a constant [lo, hi], or a rule re-evaluated by SetCondition: the velocity-dependent
// box widening of kinematic_box x and y and the fixed knot-0 values of initial). Rows are
// numbered in construction order: per interval k, the 12 dynamics rows, then per leg
// complementarity, no_slip, friction, kinematic_box, leg_length, foot_fk, torque,
// knee_height. Files: landing_nlp.cc (construction, bounds, evaluation calls),
// landing_nlp_{dynamics,contact,kinematics,objective}.cc (one file per family group, kernels
// and builders), landing_nlp_options.cc (conditions, options, YAML, enum spellings, initial
// state), landing_nlp_internal.h (the private tables).
//
// Cost: terminal, sum_i Q_i (x_{N-1,i} - x_ref,i)^2 with x_ref = 0 except z = z_ref; with
// options.objective = kRegularized plus the running terms weight_omega_running *
// sum_{k=1}^{N-2} dt_k |omega_k|^2, weight_force_rate * sum_k |ft_{k+1} - ft_k|^2 (scaled
// forces), foot placement toward a velocity-aligned world foothold, forces toward an even
// share of the weight, an even load share and joint angles near the crouch (see
// LandingNlpOptions).
//
// Derivatives: every nonlinear row is a sum of small element functions (<= 9 local inputs,
// each local input a variable or a difference of two), evaluated with the forward-mode AD
// types of element_ad.h; linear parts are constant triplets. Jacobian and Hessian structures
// are computed once in the constructor and have NO duplicate (row, col) entries; the Hessian
// holds the lower triangle (row >= col). The evaluation calls do not allocate.
//
// Thread safety: one object per thread (evaluation writes into internal scratch only through
// its outputs; no hidden static state).
#pragma once

#include <array>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "plant/robot_model.h"
#include "plant/srbm.h"
#include "solvers/planning/nlp_layout.h"
#include "solvers/planning/sparse_nlp.h"
#include "toolkit/common/enum_names.h"

namespace landkit::solvers {

namespace nlp_detail {
struct Tables;  // landing_nlp_internal.h
}

// The problem input z in R^9: the falling condition at the first knot.
struct FallCondition {
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();      // roll, pitch, yaw (ZYX), rad
  Eigen::Vector3d omega_B = Eigen::Vector3d::Zero();  // body angular velocity, rad/s
  Eigen::Vector3d v_W = Eigen::Vector3d(0, 0, -3);    // COM velocity in world, m/s (v_z <= 0)
};

// Throws common::ConfigError for non-finite values, |pitch| >= pi/2 (ZYX singularity) or
// v_z > 0 (not falling). Everything else the model can represent is accepted.
void ValidateCondition(const FallCondition& condition);

// Kinematic box of the foot relative to its SRBM hip (world-frame p_rel, as the author) with
// the velocity-dependent widening b(v) = b_max * min(|v|, v_max) / v_max per axis, v the
// initial COM velocity in the body frame (x uses v_x, y uses v_y).
struct BoxParams {
  double b_max_x = 0.15;   // m, widening of the x half-width at |v_x| >= v_max
  double b_max_y = 0.25;   // m, widening of the outboard y limit at |v_y| >= v_max
  double v_max = 2.0;      // m/s
  bool velocity_adaptive = true;  // false: b = 0
  double x_half = 0.125;      // m, |p_rel,x| <= x_half + b_x
  double y_outboard = 0.10;   // m, outboard limit without widening
  double y_inboard = 0.05;    // m, how far inboard of the hip the foot may go
  double z_min = -0.4;        // m, p_rel,z >= z_min
  double z_max = -0.075;      // m, p_rel,z <= z_max
  void Validate() const;      // throws common::ConfigError
  // b(v) for the given body-frame velocity: (b_x, b_y), m.
  Eigen::Vector2d Widening(const Eigen::Vector3d& v_B) const;
};

// Strict YAML through common::YamlReader (every key above required, unknown keys rejected).
// Throws common::ConfigError naming the file and key.
BoxParams LoadBoxParams(const std::string& yaml_path);

enum class Transcription {
  kForwardEuler,      // the paper's: every derivative at the interval start
  kTrapezoidal,       // p and Theta updated with the mean of their rates at both knots
  kTrapezoidalFull,   // p, Theta and omega trapezoidal (moment at both knots, same c, f)
};
// The spellings in the CLI, YAML and outputs (toolkit/common/enum_names.h); the functions below
// are one line over each table. Parse* throw common::ConfigError listing the valid spellings.
inline constexpr common::EnumSpelling<Transcription> kTranscriptionNames[] = {
    {Transcription::kForwardEuler, "forward_euler"},
    {Transcription::kTrapezoidal, "trapezoidal"},
    {Transcription::kTrapezoidalFull, "trapezoidal_full"},
};
const char* TranscriptionName(Transcription t);  // "forward_euler", "trapezoidal", ...
Transcription ParseTranscription(const std::string& name);

// Joint angles of the physical guess: the crouch everywhere, or inverse kinematics of the
// guessed feet.
enum class GuessJointAngles { kCrouch, kInverseKinematics };
inline constexpr common::EnumSpelling<GuessJointAngles> kGuessJointAnglesNames[] = {
    {GuessJointAngles::kCrouch, "crouch"},
    {GuessJointAngles::kInverseKinematics, "ik"},
};
const char* GuessJointAnglesName(GuessJointAngles g);  // "crouch", "ik"
GuessJointAngles ParseGuessJointAngles(const std::string& name);

// Which cost the NLP minimizes.
// - kTerminal: the author's terminal-only cost. It is zero on every feasible plan that ends at
//   the reference, so the optimum is a manifold: the multipliers carry no information and a
//   solver started near one solution drifts to another (warm starts do not grip, feet land
//   wherever the start put them).
// - kRegularized: the terminal cost plus small running terms that make every
//   optimum isolated and physically meaningful: foot placement near a velocity-aligned
//   nominal foothold, forces near an even share of the weight per leg (which rewards staying
//   loaded), optionally an even load share, force rate and body rate, and joint angles near
//   the crouch (see the weight_* fields). The problem stays nonconvex (contact
//   complementarity): starts far apart can still reach different local optima, typically
//   differing in the body rate just after touchdown (reports/solve_benchmark.md).
enum class Objective { kTerminal, kRegularized };
inline constexpr common::EnumSpelling<Objective> kObjectiveNames[] = {
    {Objective::kTerminal, "terminal"},
    {Objective::kRegularized, "regularized"},
};
const char* ObjectiveName(Objective o);              // "terminal", "regularized"
Objective ParseObjective(const std::string& name);

// Where the fixed feet of knot 0 are.
// - kWorldVertical: l_td straight below each SRBM hip in the world (the first implementation).
//   At a 60 deg roll such a foot needs an ab/ad angle at the optimizer's +-pi/3 limit: rolls of
//   about +-1 rad were infeasible.
// - kBodyFrame: l_td along the body's -z axis below each hip, i.e. where legs hanging in the
//   crouch actually are whatever the attitude (ab/ad angle 0).
enum class InitialFeet { kWorldVertical, kBodyFrame };
inline constexpr common::EnumSpelling<InitialFeet> kInitialFeetNames[] = {
    {InitialFeet::kWorldVertical, "world_vertical"},
    {InitialFeet::kBodyFrame, "body_frame"},
};
const char* InitialFeetName(InitialFeet f);              // "world_vertical", "body_frame"
InitialFeet ParseInitialFeet(const std::string& name);

struct LandingNlpOptions {
  // N-1 interval lengths, s (N = dt.size() + 1). Author: 0.05, 0.02 x 15, 0.05, 0.05, 0.1, 0.2.
  std::vector<double> dt = {0.05, 0.02, 0.02, 0.02, 0.02, 0.02, 0.02, 0.02, 0.02, 0.02,
                            0.02, 0.02, 0.02, 0.02, 0.02, 0.02, 0.05, 0.05, 0.1,  0.2};
  // Default trapezoidal_full: bench-solve (reports/solve_benchmark.md) measured no loss of
  // convergence against the paper's forward Euler and a 20x smaller per-interval orientation
  // error of the plan (median 0.004 vs 0.09 rad).
  Transcription transcription = Transcription::kTrapezoidalFull;
  bool kinematics = true;            // false = stage 1: no q, FK, torque, joint limits
  bool scale_forces = true;          // optimize ft with f = (m g / 4) ft
  // Add the knee_height family (ignored in stage 1: no q). Default on: the author's validity
  // rule (knee >= -2.5 cm) rejected most converged forward-Euler plans without it
  // (reports/solve_benchmark.md).
  bool knee_constraint = true;
  double knee_min_height = 0.0;      // m, knee height bound of that family
  double complementarity_eps = 1e-3; // N m
  double no_slip_eps = 1e-3;         // N m
  double mu = 0.75;                  // friction coefficient
  double pyramid_factor = 0.71;      // |f_x|, |f_y| <= pyramid_factor * mu * f_z
  double l_max = 0.4;                // m, leg length limit (hip to foot)
  double l_td = 0.35;                // m, nominal leg length at the expected touchdown
  double fk_tolerance = 0.01;        // m, |c - FK(q)| per axis
  double z_min = 0.075;              // m, COM height bound at k >= 1
  double pitch_max = 1.45;           // rad, |pitch| bound at k >= 1 (away from pi/2)
  double terminal_z_min = 0.15;      // m
  double terminal_roll_pitch_max = 0.1;  // rad
  double terminal_omega_max = 0.5;       // rad/s, per component
  double z_ref = 0.25;               // m, terminal COM height reference
  double weight_z = 100.0, weight_roll_pitch = 10.0, weight_omega = 10.0, weight_velocity = 10.0;
  // Regularization (not the author's): running cost weight_omega_running * dt_k * |omega_k|^2
  // over the free interior knots k = 1..N-2 (cost per rad^2/s). It makes the
  // optimum unique-er and discourages the impulsive spin-ups of a terminal-only cost. 0 = off.
  double weight_omega_running = 0.0;
  // Regularization (not the author's): weight_force_rate * sum_k |ft_{k+1} - ft_k|^2 over
  // consecutive intervals, in the scaled forces ft = f / (m g / 4) (dimensionless). It smooths
  // the force history (the author's re-step rule rejects a leg whose f_z dips below 5 N after
  // its touchdown). 0 = off.
  double weight_force_rate = 0.0;
  // The objective variant. With kTerminal every running weight (weight_omega_running,
  // weight_force_rate and the five below) is ignored. Measured offline (bench-solve, 2 s CPU
  // budget, two-stage, reports/solve_benchmark.md) the regularized objective with the effort
  // term pulled toward an even share of the weight (force_effort_fz_share 1, weight 1e-2) is
  // converged + checker-clean on 96/100 Table 1 conditions against 94/100 for the terminal
  // cost, and its warm starts grip better (7 vs 8.5 iterations median to a 1 % neighbour).
  // The default stays kTerminal because in closed loop the regularized plans made the asserted
  // 30-degree nose-down drop end in knee contact (min body height 0.158 m against 0.263 m;
  // reports/closed_loop.md). The first regularized version (plain effort toward zero force)
  // re-stepped on 7/10.
  Objective objective = Objective::kTerminal;
  // Running foot placement (kRegularized): weight_foot * sum_{k=1}^{N-2} dt_k *
  // |c_k,xy - n_xy|^2 per leg, cost per m^2 s. The nominal foothold n is fixed in the world:
  // the COM's x, y at the expected touchdown (knot 1, ballistic) plus hip_xy + d in the heading
  // frame (yaw of the initial attitude), d = l_td * tan(s * atan(v_h / |v_z|)) per horizontal
  // axis, v_h the initial COM velocity in the heading frame and s the foot slope of the leg
  // pair: the touchdown foot angle follows the COM velocity direction with a slope of order 0.6
  // in the author's stored solutions, front legs steeper than hind. A target fixed in the
  // world (not relative to the moving COM) costs a planted foot nothing extra as the body moves
  // on, so it gives no reason to unload a leg and re-place it (measured: a COM-relative target
  // made plans re-step). Convex quadratic in c with a constant Hessian.
  double weight_foot = 1.0;
  double foot_slope_front = 0.7;
  double foot_slope_hind = 0.5;
  // Force effort (kRegularized): weight_force_effort * sum_k dt_k |ft_k - ft_ref|^2 over all
  // legs, in the scaled forces (units of m g / 4), ft_ref = (0, 0, force_effort_fz_share).
  // For a given impulse it prefers an even split over legs and time. Cost per s.
  double weight_force_effort = 1e-2;
  // Reference of the effort term's normal forces, in shares of the weight per leg: the term is
  // weight_force_effort * sum_k dt_k sum_l |ft_k,l - (0, 0, s ft_w)|^2 with ft_w = m g / 4 in
  // the optimized units and s this value. s = 0: plain effort, which rewards unloading any
  // leg the dynamics can spare (measured: most regularized plans then re-step); s = 1: the
  // term pulls every stance leg toward an even share of the robot's weight, so it rewards
  // staying loaded, and a total normal force below m g (the body falling back after a
  // rebound, when the lightly loaded legs drop below the re-step threshold) costs too.
  double force_effort_fz_share = 1.0;
  // Joint angles near the crouch (kRegularized): weight_joint * sum_k dt_k |q_k - crouch_q|^2,
  // cost per rad^2 s. It picks one joint configuration inside the FK tolerance box.
  double weight_joint = 1e-2;
  // Even load share (kRegularized): weight_load_share * sum_k dt_k sum_l (ft_z,l - ft_z,mean)^2,
  // ft_z,mean the mean of the four legs' scaled normal forces of interval k. Zero in flight and
  // whenever every leg carries the same share; it penalizes a stance leg that carries much less
  // than the others, i.e. the unloading before a re-step (the author's validity rule rejects a
  // leg whose f_z drops below 5 N after its touchdown). Cost per s. 0 = off.
  double weight_load_share = 0.0;
  // Where the fixed feet of knot 0 are (see InitialFeet). Default kWorldVertical: body_frame
  // makes rolls of about +-60 deg feasible, but on 10 Table 1 conditions it was ok on 8/10
  // against 10/10 (reports/solve_benchmark.md); select it for strongly rolled falls.
  InitialFeet initial_feet = InitialFeet::kWorldVertical;
  // LandingSolver solves in the heading frame (the initial yaw removed: yaw 0, v_W rotated by
  // -yaw) and rotates the plan back, so that the same fall at another yaw is the same problem
  // and gives the same plan, rotated. The friction pyramid is then aligned with the heading.
  bool heading_frame = true;
  // Knot-0 feet free (full problem, kinematics on): c_0 is a decision variable bounded only by
  // knot 0's FK rows and joint limits (the legs' reach) and c_0,z >= the lowest nominal knot-0
  // foot (no foot starts lower than one first step above the ground); the nominal c_0 of
  // initial_feet is still the start and fixes the initial height. Stage 1 (no kinematics)
  // keeps c_0 fixed. The legs are in the air at knot 0, so where they hang then matters only
  // through the reach. With c_0 fixed (false, the first implementation) the knot-0 FK rows can
  // be unsatisfiable: a world-vertical leg below a hip of a body pitched or rolled by ~1 rad
  // needs joint angles past their limits, and Ipopt ends infeasible (checker: foot_fk at knot
  // 0). Measured (reports/solve_benchmark.md, 200 Table 1 + 200 beyond conditions, terminal
  // cost): ok 96.0 % vs 96.0 % and 85.0 % vs 67.0 %, 42 vs 55 iterations median, 0.150 vs
  // 0.198 s CPU; roll 1.047 rad and v_z -7 m/s converge clean in 22 and 24 iterations.
  bool free_initial_feet = true;
  // Relax-then-tighten across the two-stage start: complementarity and no-slip eps of stage 1
  // (stage 2 uses the values above). 0 = stage 1 uses the same eps as the full problem.
  // Default 1e-2: measured on the Table 1 sample (reports/solve_benchmark.md) fewer iterations
  // (55 vs 69 median) and more converged, checker-clean plans than 0.
  double stage1_complementarity_eps = 1e-2;  // N m
  GuessJointAngles guess_joint_angles = GuessJointAngles::kCrouch;
  Eigen::Vector3d crouch_q = Eigen::Vector3d(0.0, -0.8, 1.6);  // rad, per leg
  BoxParams box;

  int NumKnots() const { return static_cast<int>(dt.size()) + 1; }
  void Validate() const;  // throws common::ConfigError with a clear message
};

// Strict YAML (data/nlp/default.yaml) through common::YamlReader: every field above is a
// required key, unknown keys are rejected, enums use the spellings of the tables above. Key
// `box` is a path to a BoxParams file, relative to the directory of yaml_path (default:
// box_hand_tuned.yaml). Throws common::ConfigError "<file>: <key>: <what> (line N)".
LandingNlpOptions LoadLandingNlpOptions(const std::string& yaml_path);

// A trajectory in physical units.
struct LandingPlan {
  std::vector<double> t;                          // N knot times, t[0] = 0, s
  Eigen::Matrix<double, 12, Eigen::Dynamic> x;    // 12 x N SRBM states
  Eigen::Matrix<double, 12, Eigen::Dynamic> c;    // 12 x (N-1) feet (world), m
  Eigen::Matrix<double, 12, Eigen::Dynamic> f;    // 12 x (N-1) forces (world), N
  Eigen::Matrix<double, 12, Eigen::Dynamic> q;    // 12 x (N-1) joint angles (zeros in stage 1)
  Eigen::Matrix<double, 12, Eigen::Dynamic> tau;  // 12 x (N-1) joint torques J^T(-R^T f), N m
                                                  // (zeros in stage 1)
};

// Knot-0 quantities derived from a condition (shared by the NLP, the guess and the checker).
struct InitialState {
  Eigen::Matrix<double, 12, 1> x0;   // p = (0, 0, z_1), Theta, omega_B, pdot_W
  Eigen::Matrix<double, 12, 1> c0;   // feet l_td below the SRBM hips (options.initial_feet)
  Eigen::Vector2d box_widening;      // b(v) with v the initial body-frame COM velocity
};
// z_1 = |v_z dt_0| + the depth of the lowest knot-0 foot below the COM (at least l_td), so the
// lowest foot is exactly one first step above the ground: the problem always expects
// touchdown after the first interval and never needs the true height above the ground.
InitialState MakeInitialState(const plant::SrbmParams& srbm, const LandingNlpOptions& options,
                              const FallCondition& condition);
// Height of the lowest nominal knot-0 foot, min over legs of c0_z (= |v_z dt_0|), m.
double LowestInitialFoot(const InitialState& initial);
// The foot-placement nominal of the regularized objective (see LandingNlpOptions::weight_foot):
// world x, y of each leg's target foothold (knot 0 has the COM at x = y = 0).
std::array<Eigen::Vector2d, 4> NominalFootholds(const plant::SrbmParams& srbm,
                                                const LandingNlpOptions& options,
                                                const FallCondition& condition);

// Family indices (FamilyName gives the strings above).
enum NlpFamily : int {
  kFamDynamics = 0,
  kFamComplementarity,
  kFamNoSlip,
  kFamFriction,
  kFamKinematicBox,
  kFamLegLength,
  kFamFootFk,
  kFamTorque,
  kFamKneeHeight,
  kFamInitial,        // bound families from here on
  kFamStateBounds,
  kFamTerminal,
  kFamContactBounds,
  kFamJointLimits,
  kNumFamilies
};
const std::string& NlpFamilyName(int family);

class LandingNlp : public SparseNlp {
 public:
  // Builds the structure (allocates). Throws common::ConfigError if options are invalid.
  // The model and srbm are copied in what is needed; the default condition is a level drop
  // at v_z = -3 m/s, and the initial point is its PhysicalGuess().
  LandingNlp(const plant::RobotModel& model, const plant::SrbmParams& srbm,
             const LandingNlpOptions& options);
  ~LandingNlp() override;

  // Re-fixes x_0, c_0 and the box bounds; sparsity and structure unchanged; resets the initial
  // point to the new PhysicalGuess(). Throws common::ConfigError (ValidateCondition).
  void SetCondition(const FallCondition& condition);
  const FallCondition& Condition() const { return condition_; }
  const InitialState& Initial() const { return initial_; }
  // What InitialPoint() returns next. Size Sizes().n; fixed entries are overwritten with their
  // fixed values.
  void SetInitialPoint(std::span<const double> x);
  // Clips every entry of the initial point into its variable bounds [x_l, x_u].
  void ClipInitialPointToBounds();
  std::vector<double> PhysicalGuess() const;  // cold start for the current condition

  LandingPlan Unpack(std::span<const double> x) const;
  // Inverse of Unpack for x, c, f (and q if kinematics); t and tau are ignored.
  std::vector<double> Pack(const LandingPlan& plan) const;

  int NumFamilies() const { return kNumFamilies; }
  const std::string& FamilyName(int family) const { return NlpFamilyName(family); }
  int ConstraintFamily(int row) const;
  // Family of a variable's bounds, or -1 if the variable has no bounds.
  int VariableFamily(int var) const;

  const NlpLayout& Layout() const { return layout_; }
  const LandingNlpOptions& Options() const { return options_; }
  double ForceScale() const { return force_scale_; }

  // SparseNlp.
  NlpSizes Sizes() const override;
  void Bounds(std::span<double> x_l, std::span<double> x_u, std::span<double> g_l,
              std::span<double> g_u) const override;
  void InitialPoint(std::span<double> x) const override;
  double Objective(std::span<const double> x) override;
  void ObjectiveGradient(std::span<const double> x, std::span<double> grad) override;
  void Constraints(std::span<const double> x, std::span<double> g) override;
  void JacobianStructure(std::span<int> rows, std::span<int> cols) const override;
  void JacobianValues(std::span<const double> x, std::span<double> values) override;
  void HessianStructure(std::span<int> rows, std::span<int> cols) const override;
  void HessianValues(std::span<const double> x, double sigma, std::span<const double> lambda,
                     std::span<double> values) override;
  // Stage = knot: variables by their knot block (x_k, c_k, ft_k, q_k in knot k; x_{N-1} in
  // the last), a row by the latest knot among its variables: a dynamics row of interval k
  // goes with x_{k+1}, which it contains with an identity block, so every stage block of the
  // KKT matrix is regular on its own (with the earliest knot, the rows of interval 0 would
  // see only fixed x_0 and the forces in knot 0: a singular first block).
  bool StageStructure(std::span<int> var_stage, std::span<int> row_stage) const override;

 private:
  // Re-evaluates every row's and variable's recorded bound rule for the current condition.
  void UpdateBounds();

  plant::RobotModel model_;
  plant::SrbmParams srbm_;
  LandingNlpOptions options_;
  NlpLayout layout_;
  double force_scale_ = 1.0;
  FallCondition condition_;
  InitialState initial_;
  std::vector<double> x_l_, x_u_, g_l_, g_u_, x_init_;
  // Rows, bound rules, element lists, slot maps, kernel constants (landing_nlp_internal.h).
  std::unique_ptr<nlp_detail::Tables> impl_;
};

}  // namespace landkit::solvers

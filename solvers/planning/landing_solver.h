// The landing solve driver: builds the landing NLP(s), picks the start, runs Ipopt and checks
// the returned plan with the independent plan checker.
//
// Starts:
// - cold:      the full problem from the physical guess (MakePhysicalGuess).
// - two-stage: stage 1 = the problem without joint angles, FK, torque and joint limits
//              (options.kinematics = false) from the physical guess; joint angles by IK of
//              stage 1's feet (FillJointAnglesByIk); stage 2 = the full problem from that
//              primal point. The paper's baseline and the measured reliable recipe
//              (30/30 + 70/70 with mu_strategy adaptive and force scaling). With
//              nlp_options.stage1_complementarity_eps > 0, stage 1 solves with that relaxed
//              complementarity / no-slip eps and stage 2 tightens to the configured ones.
// - warm:      the full problem from a given plan (and, if given, its multipliers).
// With nlp_options.heading_frame the condition is solved with its initial yaw removed and the
// plan rotated back: the same fall at another yaw is the same problem.
// With options.kinematics = false there is no stage 2: two-stage is the same as cold.
//
// IpoptOptions::nlp_solver picks the NLP solver of both stages: "ipopt" (the default) or
// "ipm" (landkit's own interior-point method, solvers/planning/ipm/; same options, results
// and multiplier conventions).
// The wall-clock budget of IpoptOptions is the budget of the whole call: stage 2 gets what
// stage 1 left. Solves are serialized process-wide (MUMPS, ipopt_solver.h).
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "plant/robot_model.h"
#include "plant/srbm.h"
#include "solvers/planning/ipopt_solver.h"
#include "solvers/planning/landing_nlp.h"
#include "solvers/planning/plan_checker.h"
#include "toolkit/common/enum_names.h"

namespace landkit::solvers {
namespace ipm {
class InteriorPointSolver;
}

enum class StartKind { kCold, kTwoStage, kWarm };
inline constexpr common::EnumSpelling<StartKind> kStartKindNames[] = {
    {StartKind::kCold, "cold"},
    {StartKind::kTwoStage, "two_stage", "two-stage"},  // the old spelling still parses (warning)
    {StartKind::kWarm, "warm"},
};
const char* StartKindName(StartKind start);  // "cold", "two_stage", "warm"
// Throws common::ConfigError listing the valid names for anything else.
StartKind ParseStartKind(const std::string& name);

// The Ipopt options of the measured recipe (reports/solve_benchmark.md): tol 1e-4, constr_viol_tol 1e-4
// (below the plan checker's 1e-3), mu_strategy monotone (mu_init 0.1), Ipopt's gradient-based
// scaling (force scaling is inside the NLP), 2 s wall-clock budget. Monotone rather than
// adaptive mu: with free knot-0 feet, 200 Table 1 + 200 beyond conditions were ok on 100 % /
// 94.5 % against 96.0 % / 85.0 % (66 vs 42 iterations median, 0.168 vs 0.154 s CPU).
IpoptOptions LandingIpoptDefaults();

// A warm start. The plan is in physical units and in the world frame (as LandingSolveResult
// returns it). The multipliers (optional; all three or none) belong to the full NLP as the
// solver solved it, i.e. in the heading frame when nlp_options.heading_frame (as
// LandingSolveResult::lambda, z_l, z_u are): they are frame-independent there, so the
// multipliers of a solve at one yaw warm-start a solve at another. With multipliers the solve
// uses Ipopt's warm_start_init_point with the pushes and mu below (a primal-dual warm start);
// without, the plan is a primal start with Ipopt's normal initialization.
struct LandingWarmStart {
  LandingPlan plan;
  std::vector<double> lambda, z_l, z_u;
  double bound_push = 1e-6;       // warm_start_bound_push / _frac (also for slacks)
  double mult_bound_push = 1e-6;  // warm_start_mult_bound_push
  double mu_init = 1e-5;          // initial barrier parameter of the warm solve
  bool monotone_mu = true;        // monotone mu for the warm solve (see ipopt_solver.h)
  // Clip the plan's entries into the NLP's variable bounds before solving (a learned
  // prediction lies slightly outside bounds that are active at the optimum). A solve's own
  // plan is inside them already.
  bool clip_to_bounds = false;
  // Without multipliers: start primal-dual anyway, with multipliers on the central path of the
  // barrier problem at mu_init for the start's own slacks: z_l = mu / (x - x_l), z_u =
  // mu / (x_u - x) for finite bounds, and for an inequality row lambda = mu / (g_u - g) -
  // mu / (g - g_l) (Ipopt's sign: positive at an active upper bound), 0 for equality rows; each
  // distance at least bound_push. Then the solve uses warm_start_init_point with the pushes and
  // mu above instead of Ipopt's cold initialization (bound multipliers 1, mu 0.1), which makes
  // even a start at the exact solution take ~20 iterations.
  bool central_multipliers = false;
};

struct LandingSolveResult {
  SolveStatus status = SolveStatus::kFailed;  // of the final stage
  std::string message;
  StartKind start = StartKind::kCold;
  LandingPlan plan;                        // the final stage's iterate, physical units
  std::vector<SolveResult> stages;         // one per Ipopt solve (two for two-stage)
  // Final primal-dual point of the full NLP, in the frame it was solved in (the heading frame
  // when nlp_options.heading_frame; plan is always in the world frame).
  std::vector<double> x, lambda, z_l, z_u;
  double heading_yaw = 0.0;                // rad, yaw removed for the solve (0 if not)
  int iterations = 0;                      // summed over stages
  double solve_time = 0.0;                 // s, summed IpoptSolver::Solve wall times
  double solve_cpu_time = 0.0;             // s, summed IpoptSolver::Solve CPU times
  double wall_time = 0.0;                  // s, the whole call (guess, IK, check included)
  double time_linear_solver = 0.0;         // s, summed over stages (ipopt_solver.h)
  double time_function_evals = 0.0;        // s, summed over stages
  int ik_out_of_reach = 0;                 // two-stage lifting: targets out of reach
  // Max violation per NlpFamily as the NLP itself sees it (rows and variable bounds), in
  // the family's units; the checker's independent figures are in check.families.
  std::vector<double> nlp_family_violation;
  PlanCheck check;
  // Converged (not merely acceptable) and the plan checker is clean.
  bool Ok() const { return status == SolveStatus::kConverged && check.ok; }
};

// Reusable driver: keeps the NLPs and Ipopt applications across solves so that a re-solve
// of a new condition reuses the structure (ReOptimizeTNLP). Setup allocates and may throw
// common::ConfigError (invalid options); Solve() reports numerical outcomes as values and
// throws ConfigError only for an invalid condition or a missing / mis-sized warm start.
class LandingSolver {
 public:
  LandingSolver(const plant::RobotModel& model, const plant::SrbmParams& srbm,
                const LandingNlpOptions& nlp_options, const IpoptOptions& ipopt_options,
                const PlanCheckOptions& check_options = {});
  ~LandingSolver();

  LandingSolveResult Solve(const FallCondition& condition, StartKind start,
                           const LandingWarmStart* warm = nullptr);

  // Cancel flag handed to both NLP solvers (IpoptSolver::set_cancel_flag); nullptr: none.
  void SetCancelFlag(const std::atomic<bool>* flag);

  const LandingNlp& FullNlp() const { return *full_; }
  const LandingNlpOptions& NlpOptions() const { return nlp_options_; }

 private:
  LandingNlp& Stage1();  // built on first use

  plant::RobotModel model_;
  plant::SrbmParams srbm_;
  LandingNlpOptions nlp_options_;
  IpoptOptions ipopt_options_;
  PlanCheckOptions check_options_;
  std::unique_ptr<LandingNlp> full_, stage1_;
  std::unique_ptr<IpoptSolver> full_solver_, stage1_solver_;
  // landkit's interior-point method, used instead when ipopt_options.nlp_solver == "ipm".
  std::unique_ptr<ipm::InteriorPointSolver> full_ipm_, stage1_ipm_;
  SolveResult RunFull(const IpoptOptions& options, const WarmStart* warm);
  SolveResult RunStage1(LandingNlp& nlp);
  const std::atomic<bool>* cancel_ = nullptr;
};

// A primal-dual warm start from a solve's own result: its plan and its multipliers (empty if the
// result has none), with the default pushes and mu. Allocates.
LandingWarmStart WarmStartFromSolution(const LandingSolveResult& result);

// The warm start of a re-plan: the controller solved `previous` for a condition, the body flew
// on for `elapsed` seconds and now has the condition `next`. The returned warm start is the
// previous plan shifted in time by `shift` (usually 0 or elapsed; see below) and re-anchored to
// the next condition, with the previous multipliers:
// - every knot k takes the previous plan's values at t_k + shift (states interpolated linearly
//   between knots, interval quantities c, f, q taken from the interval containing that time;
//   times past the horizon end hold the last values);
// - the COM positions are translated so that knot 0 sits at the next problem's initial
//   position (MakeInitialState), the feet by the same horizontal offset (their heights kept:
//   the ground does not move); knot 0's state and feet are the next problem's fixed values;
// - lambda, z_l, z_u are copied (sizes of the full NLP; empty if previous has none).
// Use shift = 0: the problem always expects touchdown after its first interval, so a re-plan
// made while still airborne is the same plan structure started one step before touchdown, not
// the old plan 0.1 s later. Measured (bench-solve --warm, re-plan 0.1 s later, 16-17 Table 1
// conditions): shift 0 converged 16/17 in 20 iterations median, shift 0.1 s 1/16.
// Requires previous.plan to have options.NumKnots() knots (else common::ConfigError).
// Allocates; does not solve.
LandingWarmStart MakeReplanWarmStart(const plant::SrbmParams& srbm,
                                     const LandingNlpOptions& options,
                                     const LandingSolveResult& previous,
                                     const FallCondition& next, double shift);

// Plan rotated about the world z axis by yaw (positions, feet, forces, velocities; yaw angle
// += yaw; body rates, joint angles and torques unchanged).
LandingPlan RotatePlanYaw(const LandingPlan& plan, double yaw);

// One-shot convenience wrapper around LandingSolver.
LandingSolveResult SolveLanding(const plant::RobotModel& model, const plant::SrbmParams& srbm,
                                const LandingNlpOptions& nlp_options,
                                const FallCondition& condition, StartKind start,
                                const IpoptOptions& ipopt_options,
                                const LandingWarmStart* warm = nullptr,
                                const PlanCheckOptions& check_options = {});

}  // namespace landkit::solvers

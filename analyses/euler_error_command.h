// `landkit euler-error`: how far the continuous dynamics drift from what the landing NLP's
// discretization (forward_euler, trapezoidal, or the default trapezoidal_full) believes.
//
//   landkit euler-error [--plans DIR | --sample N --seed S] [--transcriptions a,b]
//                       [--analyses srbm,convergence,full] [--rtol R --atol A]
//                       [--method cvode_adams|cvode_bdf|arkode_erk] [--repeat K]
//                       [--plot-plan I] [--budget S] [--robot DIR] [--out DIR]
//
// Plans: solved on the fly (two-stage start) for a seeded Table 1 sample (SampleConditions of
// condition_sample.h), once per transcription on the same conditions; or read from every
// knots.csv under --plans (the outputs of `landkit solve`). Only converged or acceptable solves
// are analysed (the others are listed in plans.csv with their status).
// Per plan (toolkit/integrate/plan_rollout.h):
//   srbm         continuous SRBM under the plan's inputs, zero-order and linear hold, open loop
//                from x_0 and per interval restarted from the plan's knot;
//   convergence  the plan's inputs re-discretized with dt/1, /2, /4, /8 forward Euler and RK4,
//                error against the zero-order-hold continuous rollout, log-log order;
//   full         18-DoF plant, joints following the plan, the plan's forces at the feet;
//                foot-ground events by root finding. Also per interval (restarted from the
//                plan's knot: the one-interval error of leg inertia + COM offset) and open loop
//                with the forces at the plan's footholds (no feedback through the feet, which
//                move with the trunk when it deviates and make the open loop diverge).
// Writes knot_errors.csv (one row per plan and knot), plans.csv (one row per plan),
// convergence.csv, error_vs_t.csv / error_vs_dt.csv of the chosen plan, final_error_hist.csv,
// summary.json (medians, p90, worst cases per transcription), plots (error_vs_t, error_vs_dt,
// final_error_hist; PNG + gnuplot script from the templates reports/euler_error_*.gp) and
// manifest.json. --repeat K re-runs the SRBM analysis of the solved plans K times and reports
// the rate (plans per second and CPU seconds per 1000 plans, solving excluded). Exit 0 when at least one plan was analysed, 1 otherwise.
#pragma once

#include <string>

#include "analyses/cli_common.h"
#include "toolkit/common/enum_names.h"

namespace landkit::analyses {

// The parts of --analyses.
enum class EulerAnalysis { kSrbm, kConvergence, kFull };
inline constexpr common::EnumSpelling<EulerAnalysis> kEulerAnalysisNames[] = {
    {EulerAnalysis::kSrbm, "srbm"},
    {EulerAnalysis::kConvergence, "convergence"},
    {EulerAnalysis::kFull, "full"},
};

struct EulerErrorOptions {
  CommonOptions common;
  std::string plans_dir;  // --plans
  int sample = 100;
  std::string transcriptions = "forward_euler,trapezoidal,trapezoidal_full";
  std::string analyses = "srbm,convergence,full";
  double rtol = 1e-9;
  double atol = 1e-10;
  std::string method = "cvode_adams";  // SRBM integrator; the full plant uses cvode_bdf
  int repeat = 0;
  int plot_plan = -1;  // index into the analysed plans; -1 = the first
  double budget = 4.0;  // s of solver CPU time per solve
  std::string robot_dir;
};

int RunEulerErrorCommand(const EulerErrorOptions& options, const CliSession& session);

}  // namespace landkit::analyses

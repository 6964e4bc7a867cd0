// `landkit bench-solve`: the landing-solve benchmark of issue 3.
//
//   landkit bench-solve [--sample N=200] [--seed S] [--beyond | --only-beyond]
//                       [--starts two-stage,cold] [--transcriptions forward_euler,trapezoidal]
//                       [--budget 2] [--cpu-budget] [--config F] [--out DIR]
//
// Run it with OMP_NUM_THREADS=1 (Debian's MUMPS uses OpenMP). On a shared, overloaded
// machine use --cpu-budget: the budget then counts solver-thread CPU time, and the CSV's
// cpu_time column is the figure to read (wall time measures the neighbours too).
//
// Draws a seeded sample of falling conditions uniformly over Table 1 (DESIGN.md §4: roll
// +-pi/4, pitch +-pi/3, yaw +-pi/2, omega +-1 rad/s, v_x,y +-1.5 m/s, v_z in [-6, -2] m/s)
// and, with --beyond, a second sample beyond it (v_z in [-8, -0.5], |pitch| <= 1.3,
// |roll| <= 1.0, the rest as Table 1), reported separately. Solves every condition x start x
// transcription sequentially in this process (MUMPS is not thread-safe), writes one CSV row
// each (solves.csv), a per-group summary (summary.csv and stdout: convergence by status,
// checker-clean rate, best-start rate, median / p95 / max time, iterations, time per
// iteration, the MUMPS vs evaluation split, consistency errors), a box plot of solve times
// and the manifest. Progress on stderr. Exit 0 (it measures; it does not gate).
#pragma once

#include <string>
#include <vector>

#include "analyses/cli_common.h"
#include "solvers/landing_nlp.h"

namespace landkit::analyses {

struct BenchSolveOptions {
  CommonOptions common;
  int sample = 200;
  bool beyond = false;
  bool only_beyond = false;  // --only-beyond: skip the Table 1 sample
  std::string starts = "two-stage,cold";
  std::string transcriptions;  // empty: the config's transcription only
  double budget = 2.0;
  bool cpu_budget = false;  // --cpu-budget: IpoptOptions::budget_on_cpu_time
  std::string robot_dir;
};

// Condition ranges of one sample (uniform, independent per component).
struct ConditionRanges {
  Eigen::Vector3d rpy_max;      // |roll|, |pitch|, |yaw| <= these, rad
  double omega_max = 1.0;       // |omega_i| <=, rad/s
  double v_xy_max = 1.5;        // |v_x|, |v_y| <=, m/s
  double v_z_min = -6.0, v_z_max = -2.0;
};
ConditionRanges Table1Ranges();
ConditionRanges BeyondRanges();
// n conditions drawn with a std::mt19937_64 seeded by `seed` (deterministic).
std::vector<solvers::FallCondition> SampleConditions(const ConditionRanges& ranges, int n,
                                                     std::uint64_t seed);

int RunBenchSolveCommand(const BenchSolveOptions& options, const CliSession& session);

}  // namespace landkit::analyses

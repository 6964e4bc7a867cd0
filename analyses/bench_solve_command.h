// `landkit bench-solve`: the landing-solve benchmark.
//
//   landkit bench-solve [--sample N=200] [--seed S] [--beyond | --only-beyond]
//                       [--starts two_stage,cold,nn] [--network FILE]
//                       [--dataset DATASET.lkds [--split split.csv]]
//                       [--transcriptions forward_euler,trapezoidal]
//                       [--budget 2] [--cpu-budget] [--config F] [--out DIR]
//                       [--variant NAME[:key=value,key=value...]]... [--warm]
//                       [--uniqueness K]
//
// Run it with OMP_NUM_THREADS=1 (Debian's MUMPS uses OpenMP). On a shared, overloaded
// machine use --cpu-budget: the budget then counts solver-thread CPU time, and the CSV's
// cpu_time column is the figure to read (wall time measures the neighbours too).
//
// Draws a seeded sample of falling conditions uniformly over the paper's Table 1 (roll
// +-pi/4, pitch +-pi/3, yaw +-pi/2, omega +-1 rad/s, v_x,y +-1.5 m/s, v_z in [-6, -2] m/s)
// and, with --beyond, a second sample beyond it (v_z in [-8, -0.5], |pitch| <= 1.3,
// |roll| <= 1.0, the rest as Table 1), reported separately. Solves every condition x start x
// transcription sequentially in this process (MUMPS is not thread-safe), writes one CSV row
// each (solves.csv), a per-group summary (summary.csv and stdout: convergence by status,
// checker-clean rate, best-start rate, median / p95 / max time, iterations, time per
// iteration, the MUMPS vs evaluation split, consistency errors), a box plot of solve times
// and the manifest. Progress on stderr. Exit 0 (it measures; it does not gate).
//
// The nn start is a primal warm start from the warm-start network's prediction
// (solvers/planning/warmstart/network_warm_start.h; its prediction time counts in the row's
// time); every start after the first non-nn one is also compared with it on the conditions
// both solved ok (quality.csv: same first-contact pattern, final costs).
//
// Variants (levers compared on the same sample in one run): every --variant adds one set of
// overrides of the config's NLP options and of LandingIpoptDefaults(); groups are named
// sample/variant/transcription/start. Keys (ApplyVariantSetting): the NLP options
// transcription, knee_constraint, knee_min_height, scale_forces, complementarity_eps,
// no_slip_eps, stage1_complementarity_eps, weight_omega_running, weight_force_rate, objective
// (terminal | regularized), weight_foot, foot_slope_front, foot_slope_hind,
// weight_force_effort, weight_joint, weight_load_share, force_effort_fz_share, initial_feet, heading_frame, free_initial_feet, guess_joint_angles; the Ipopt
// fields mu_strategy (adaptive | monotone), mu_init, tol, linear_solver (mumps | structured:
// e.g. --variant mumps:linear_solver=mumps
// --variant structured:linear_solver=structured compares the two on the same conditions),
// nlp_solver (ipopt | ipm: --variant ipopt --variant ipm:nlp_solver=ipm compares Ipopt with
// landkit's own interior-point method, solvers/planning/ipm/);
// and any raw Ipopt option as ipopt.NAME=VALUE (e.g. ipopt.mumps_pivot_order=2).
// Without --variant there is one variant, "default" (the config and the Ipopt defaults). The
// conditions are the outer loop, so load changes on the shared machine hit all variants alike.
#pragma once

#include <string>
#include <vector>

#include "analyses/cli_common.h"
#include "analyses/condition_sample.h"  // ConditionRanges, SampleConditions (the samples it solves)
#include "solvers/planning/ipopt_solver.h"
#include "solvers/planning/landing_nlp.h"

namespace landkit::analyses {

struct BenchSolveOptions {
  CommonOptions common;
  int sample = 200;
  bool beyond = false;
  bool only_beyond = false;  // --only-beyond: skip the Table 1 sample
  std::string starts = "two_stage,cold";
  // The weights file of the nn start (solvers/planning/warmstart/mlp.h); empty: the shipped
  // data/warmstart/warmstart.mlp.
  std::string network;
  // --dataset FILE: solve the conditions of a `landkit dataset` file (at most `sample`)
  // instead of the seeded samples; --split FILE (split.csv of `landkit train-warmstart`): only
  // its test part, the conditions the network was not trained or stopped on.
  std::string dataset, split;
  std::string transcriptions;  // empty: the config's transcription only
  double budget = 2.0;
  bool cpu_budget = false;  // --cpu-budget: IpoptOptions::budget_on_cpu_time
  std::string robot_dir;
  std::vector<std::string> variants;  // --variant specs, see above
  // --warm: after the starts, warm rows from the first ok solution of each condition:
  // warm-exact (its own plan + multipliers), warm-neighbour (to a condition 1 % of each range
  // away), replan-0.1s / replan-0.1s-shifted (the condition after 0.1 s of ballistic flight,
  // MakeReplanWarmStart with shift 0 / 0.1 s). Not counted in the best-start rate.
  bool warm = false;
  // --uniqueness K: K more primal starts per condition (the physical guess with seeded noise
  // on feet, forces and joint angles) besides --starts; summary: the share of conditions where
  // every start was ok and all plans agree within 1e-3 relative (max knot-state difference),
  // and how often the ok starts agree. One row per condition goes to uniqueness.csv (flushed
  // at once: ok starts, largest difference, its state component and knot, the final cost of
  // every start) and a running tally to stderr, so a stopped run keeps its figures.
  int uniqueness = 0;
};

// One variant: a name and the options it solves with.
struct BenchVariant {
  std::string name;
  std::string spec;  // the overrides as given
  solvers::LandingNlpOptions nlp;
  solvers::IpoptOptions ipopt;
};
// Applies one key=value override (keys above). Throws common::ConfigError naming the key.
void ApplyVariantSetting(const std::string& key, const std::string& value,
                         solvers::LandingNlpOptions& nlp, solvers::IpoptOptions& ipopt);
// Parses "NAME[:key=value,...]" over the given bases. Throws common::ConfigError.
BenchVariant ParseVariant(const std::string& spec, const solvers::LandingNlpOptions& nlp_base,
                          const solvers::IpoptOptions& ipopt_base);

int RunBenchSolveCommand(const BenchSolveOptions& options, const CliSession& session);

}  // namespace landkit::analyses

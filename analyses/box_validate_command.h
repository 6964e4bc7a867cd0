// `landkit box-validate`: does a kinematic box help the landing NLP? The validation of the box
// fitted by `landkit fit-box` against the hand-tuned one.
//
//   landkit box-validate [--sample N=200] [--seed S] [--hand BOX.yaml] [--fitted BOX.yaml]
//                        [--start two_stage|cold] [--budget 2] [--cpu-budget]
//                        [--config NLP.yaml] [--robot DIR] [--out DIR]
//
// Run it with OMP_NUM_THREADS=1 (Debian's MUMPS uses OpenMP).
//
// Solves the solve benchmark's Table 1 sample (SampleConditions(Table1Ranges(), N, stream 0 of
// --seed): the same conditions as `landkit bench-solve --sample N --seed S`) with three boxes in
// ONE run, same NLP options (--config, default data/nlp/default.yaml), same start, same Ipopt
// options and budget:
//   hand    the author's hand-tuned box (default data/nlp/box_hand_tuned.yaml)
//   fitted  the box fitted by `landkit fit-box` (default data/nlp/box_fitted.yaml)
//   none    the hand-tuned box without velocity adaptation (b = 0)
// Per condition the three boxes run back to back (order rotated with the condition index), so
// load drift on the shared machine hits every box alike; CPU time of the solving thread is
// reported beside wall time. Writes to --out (default out/box-validate/):
//   validate.csv   one row per (condition, box): condition, box widening b_x, b_y used, status,
//                  converged / checker / ok flags, iterations, wall and CPU times, the box slack
//                  (smallest distance of any foot at knots 2..N to the x / outboard-y limit; < 1 mm
//                  = the box is active), first contact knots;
//   summary.csv    per box: counts by status, converged and converged + checker-clean rates with
//                  95 % Wilson intervals, iterations median / p95, wall and CPU time median / p95,
//                  share of converged solves with an active box;
//   paired.csv     per pair of boxes (fitted-hand, none-hand, fitted-none) on the same
//                  conditions: discordant ok counts with the exact McNemar (sign test) p-value,
//                  median ratios of iterations and CPU time where both are ok;
//   by_condition.csv  iterations and CPU time per condition, one column per box (plot data);
//   box_validate.png (+ .gp, from the template reports/box_validate.gp): rates with intervals,
//                  iterations and CPU time per box;
//   manifest.json. Summary on stdout, progress on stderr. Exit 0 (it measures, it does not
// gate); bad input (missing box file, --sample < 1, ...) -> one line on stderr, exit 2.
#pragma once

#include <string>

#include "analyses/cli_common.h"

namespace landkit::analyses {

struct BoxValidateOptions {
  CommonOptions common;
  int sample = 200;
  std::string hand_box;    // --hand (empty: data/nlp/box_hand_tuned.yaml)
  std::string fitted_box;  // --fitted (empty: data/nlp/box_fitted.yaml)
  std::string start = "two_stage";
  double budget = 2.0;     // s per solve (wall clock, or CPU with cpu_budget)
  bool cpu_budget = false;
  std::string robot_dir;
};

int RunBoxValidateCommand(const BoxValidateOptions& options, const CliSession& session);

}  // namespace landkit::analyses

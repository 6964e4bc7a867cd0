// `landkit fit-box`: calibrates the velocity-dependent kinematic box from a foot table
// (the table format and the fits are documented in toolkit/fit/box_fit.h).
//
//   landkit fit-box --data F.csv [--loss huber|cauchy|none] [--loss-scale S] [--fit-v-max]
//                   [--base-box BOX.yaml] [--bootstrap B=200] [--seed S] [--out DIR]
//
// Fits (1) foot angle vs velocity angle per leg pair and (2) the widening
// reach = base + b_max min(|v|, v_max) / v_max for x (|p_rel,x| vs |v_x|) and y (outboard
// p_rel,y vs |v_y|). Writes to --out (default out/fit-box/):
//   box_fitted.yaml   the BoxParams file `landkit solve --box-params` reads: the base box
//                     (default data/nlp/box_hand_tuned.yaml) with b_max_x, b_max_y (and v_max
//                     with --fit-v-max; from the x fit) replaced by the fitted values, with the
//                     standard errors and the data file in comments; re-read with
//                     LoadBoxParams before the command returns;
//   fit_params.csv    problem, param, value, std_error, bounds, fixed, at_bound, rms, sigma_hat,
//                     num_residuals, bootstrap_std_error (condition-level bootstrap with B
//                     replicates, seeded by --seed; box_fit.h BootstrapFit; nan with
//                     --bootstrap 0). The covariance std_error assumes independent rows; the
//                     bootstrap one does not assume that the legs of a condition are independent;
//   foot_angle.csv, box_x.csv, box_y.csv  one row per used sample: data, model, residual;
//   box_curves.csv    b(|v|) fitted and hand-tuned, both axes;
//   report.md, plots fit_box_foot_angle / fit_box_residuals / fit_box_box (PNG + .gp),
//   manifest.json.
// Bad data (missing/empty file, missing column, nothing usable, one velocity only) -> one line
// on stderr, exit 2. Exit 0 otherwise.
#pragma once

#include <string>

#include "analyses/cli_common.h"

namespace landkit::analyses {

struct FitBoxOptions {
  CommonOptions common;
  std::string data_path;   // --data
  std::string loss = "huber";
  double loss_scale = 0.0;  // 0: tuned from the data (toolkit/fit/box_fit.h)
  bool fit_v_max = false;
  std::string base_box;    // --base-box (empty: data/nlp/box_hand_tuned.yaml)
  int bootstrap = 200;     // --bootstrap replicates (0: off)
};

int RunFitBoxCommand(const FitBoxOptions& options, const CliSession& session);

}  // namespace landkit::analyses

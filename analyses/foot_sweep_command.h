// `landkit foot-sweep`: touchdown foot placements chosen freely by the landing NLP, the data of
// the kinematic-box calibration (table format in toolkit/fit/box_fit.h).
//
//   landkit foot-sweep [--pitch-step DEG] [--quick] [--budget S] [--cpu-budget] [--robot DIR]
//                      [--out DIR]
//
// Sweeps (conditions in the world frame, yaw 0, omega 0):
//   pitch   v_x over [-1.5, 1.5] step 0.25 at v_z = -3, pitch 0..60 deg step --pitch-step (5);
//   vy      v_y over [-1.5, 1.5] step 0.25 at v_z = -3, level;
//   roll    v_y over [-1.5, 1.5] step 0.5 at v_z = -3, roll 0..30 deg step 10.
// --quick: v_x in {-1, 0, 1} at pitch 0 and v_y in {-1, 1}: 5 solves, for tests.
// The box is wide (velocity adaptation off, x_half 0.4 m, y limits 0.4 m) so the optimizer
// picks the feet. Each solve: two-stage start. Writes foot_table.csv (one row per condition
// and leg; touchdown = first interval k >= 1 with normal force > 5 N; p_rel = c - (p + R
// p_hip) as the NLP's box, velocity in the body frame) and manifest.json. Exit 0 if at least
// one solve converged or was acceptable, 1 otherwise.
// On a loaded machine a wall-clock budget makes the slow solves (large pitch) differ run to run
// (measured: 4 of 93 conditions changed status between two runs, the other rows were
// bit-identical); --cpu-budget counts only the solver's own CPU time (a solve near the budget
// can still flip).
#pragma once

#include <string>

#include "analyses/cli_common.h"

namespace landkit::analyses {

struct FootSweepOptions {
  CommonOptions common;
  double pitch_step_deg = 5.0;
  bool quick = false;
  double budget = 2.0;  // s per solve
  bool cpu_budget = false;  // --cpu-budget: the budget counts solver-thread CPU time
  std::string robot_dir;
};

int RunFootSweepCommand(const FootSweepOptions& options, const CliSession& session);

}  // namespace landkit::analyses

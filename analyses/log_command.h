// `landkit log`: Mini Cheetah LCM logs (recorded on the robot with lcm-logger, or written by
// `landkit drop --lcm-log`).
//
//   landkit log export LOG [--out DIR]
//       every known channel to CSV: leg_control_data.csv, leg_control_command.csv,
//       state_estimator.csv (columns in toolkit/logs/csv_export.h; `t` first), manifest.json.
//   landkit log analyze LOG [--plan knots.csv] [--robot DIR] [--qd-threshold R]
//                           [--force-threshold N] [--no-plots] [--out DIR]
//       the landing in the log (analyses/log_analysis.h): summary.json (touchdowns per leg from
//       the encoders and from tau_est, the falling condition at touchdown, peak torque vs limit
//       and time saturated per joint, peak GRFs, heights, attitude, settle time, final height,
//       the plan tracking errors with --plan), landing.csv (one row per leg_control_data
//       event), joints.csv, plan_tracking.csv (with --plan), plots body.png (desired vs estimated
//       body height and velocity, the paper's hardware-figure layout), grf.png, torques.png with
//       their gnuplot scripts (templates reports/log_*.gp), manifest.json.
//   landkit log foot-angles LOG... [--robot DIR] [--out DIR]
//       foot_table.csv in the format `landkit fit-box --data` reads (toolkit/fit/box_fit.h): one
//       row per leg that touched down, per log (condition_id = the log's index): the body
//       velocity at touchdown in body axes (the falling condition), the foot relative to its
//       hip then, world axes, and the angles fit-box fits. status is `converged` (the marker
//       fit-box reads as usable), or `estimate_frozen` when the estimator was paused in the
//       air (its velocities are not the real ones; fit-box skips such rows).
//
// Every subcommand reads the whole log with the tolerant reader: defects are skipped, counted
// and reported in one warning line on stderr (and in summary.json / the manifest). Exit 0 when
// the log was read, 2 when the file is missing, is not an LCM event log or holds none of the
// three Mini Cheetah channels.
#pragma once

#include <string>
#include <vector>

#include "analyses/cli_common.h"
#include "analyses/log_analysis.h"

namespace landkit::analyses {

struct LogCommandOptions {
  CommonOptions common;
  std::vector<std::string> logs;  // LOG (several for foot-angles)
  std::string plan_path;          // analyze --plan
  std::string robot_dir;          // empty: data/robots/mini_cheetah
  LogAnalysisOptions analysis;
  bool plots = true;
};

int RunLogExport(const LogCommandOptions& options, const CliSession& session);
int RunLogAnalyze(const LogCommandOptions& options, const CliSession& session);
int RunLogFootAngles(const LogCommandOptions& options, const CliSession& session);

}  // namespace landkit::analyses

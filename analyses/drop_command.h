// `landkit drop`: one closed-loop drop of the Mini Cheetah in the ODE world.
//
//   landkit drop [--scenario F] [--height H] [--roll R] [--pitch P] [--yaw Y] [--wx ..]
//                [--wy ..] [--wz ..] [--vx ..] [--vy ..] [--vz ..] [--friction MU]
//                [--controller landing|pd] [--config CONTROLLER.yaml] [--duration T]
//                [--latency-mode fixed|solve_cpu|measured] [--latency S]
//                [--inject-failure-after N] [--estimate-error L] [--estimate-freeze]
//                [--estimate-seed N] [--robot DIR] [--no-plots] [--out DIR]
//                [--lcm-log FILE]
//
// The scenario (default data/scenarios/drop_default.yaml, format in drop_config.h) gives the
// release state, world, controller and duration; flags override single values. --config names
// the controller file (default data/controllers/pd_landing.yaml for pd,
// data/controllers/landing.yaml for landing). The latency flags (the simulated plan latency,
// analyses/plan_latency.h; they override the scenario's controller.latency_mode / latency) and
// --inject-failure-after (a test hook: every plan request from that index on fails) apply to
// the landing controller.
//
// Writes to --out (default out/drop/): timeseries.csv (one row per physics step), events.csv,
// outcome.json, manifest.json and the plots body.png, grf.png, torques.png with their gnuplot
// scripts (from the templates reports/drop_*.gp); with --lcm-log, the run as a Mini Cheetah LCM
// log too (analyses/lcm_drop_log.h). Prints the outcome class, the real-time
// factor and the output directory on stdout. Exit 0 whenever the run completed, whatever the
// outcome (a drop is a measurement); 2 on bad input.
//
// timeseries.csv has, besides body state, joints, torques and forces (measured, desired and,
// for the landing controller, the WBC QP's: <leg>_force_qp_[xyz]),
// per leg the foot contact, the knee contact and the knee joint centre's height (<leg>_knee_z,
// the point the NLP's knee bound constrains). events.csv has one row per event; a
// plan_released row says how its solve started (start: cold | warm | warm_primal |
// cold_fallback | none, plan_worker.h) with its iterations (iterations: all attempts,
// warm_iterations: the warm attempt's). For the landing controller, outcome.json has a "plans"
// block (first plan and re-plans: iterations, solve CPU, starts; the largest change of the
// airborne joint goal at a plan switch and the largest commanded q_des step at that tick) and
// stdout the same in two lines. manifest.json records every option in effect: the scenario,
// the world, and for the landing controller every controller, WBC, planner, NLP and Ipopt
// option (drop_config.h LandingConfigToJson; the planner's knee_min_height override shows
// there with the NLP file's value it replaced).
#pragma once

#include <filesystem>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

#include "analyses/cli_common.h"
#include "analyses/closed_loop.h"
#include "analyses/drop_config.h"
#include "plant/robot_model.h"
#include "toolkit/sim/outcome.h"

namespace landkit::analyses {

struct DropCommandOptions {
  CommonOptions common;
  std::string scenario_path;  // empty: data/scenarios/drop_default.yaml
  std::string robot_dir;      // empty: data/robots/mini_cheetah
  std::string controller;     // empty: the scenario's
  // Overrides; NaN = not given.
  double height, roll, pitch, yaw, wx, wy, wz, vx, vy, vz, friction, duration;
  std::string latency_mode;   // empty: the scenario's (fixed | solve_cpu | measured)
  double latency;             // NaN: the scenario's (fixed mode)
  int inject_failure_after = -2;  // -2: the controller file's; -1 never; >= 0 request index
  bool plots = true;
  // State-estimate error (estimate_error.h): NaN / false / -1 = the scenario's. A level given
  // without an estimate_error block in the scenario scales the reference model.
  double estimate_error_level;
  bool estimate_freeze = false;
  long long estimate_seed = -1;
  std::string lcm_log;        // --lcm-log FILE: also write the run as a Mini Cheetah LCM log
  DropCommandOptions();
};

// The scenario after the file and the flag overrides; validated (throws common::ConfigError
// naming the flag or key).
DropScenario ResolveDropScenario(const DropCommandOptions& options);

// Output files of one run (paths inside out_dir). Throw common::ConfigError on I/O errors.
// timeseries.csv needs the model for the knee heights (<leg>_knee_z).
void WriteTimeseriesCsv(const std::filesystem::path& path, const plant::RobotModel& model,
                        const ClosedLoopResult& result);
void WriteEventsCsv(const std::filesystem::path& path, const ClosedLoopResult& result);
nlohmann::json OutcomeToJson(const plant::RobotModel& model, const sim::Outcome& outcome);

int RunDropCommand(const DropCommandOptions& options, const CliSession& session);

}  // namespace landkit::analyses

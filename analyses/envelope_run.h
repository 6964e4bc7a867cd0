// One drop of a sweep, run in the calling process, and its row of results.csv.
//
// results.csv columns (one row per condition and controller):
//   condition, controller                     the key (condition index of the spec, pd|landing)
//   height .. estimate_error                  every axis value of the condition (envelope_spec.h)
//   latency_mode                              landing: the plan latency mode used; pd: none
//   outcome, flags                            sim::ClassifyRun's class and every flag raised
//                                             ("|"-separated, "none")
//   peak_torque_ratio_{abad,hip,knee}         max |tau| / limit over the four legs
//   peak_grf_n, peak_total_grf_z_10ms_n       max |f| of any foot; 10 ms average of summed f_z
//   min_body_height_m, min_knee_height_m      lowest B origin; lowest knee centre (ground = 0)
//   min_trunk_clearance_m, max_tilt_rad
//   final_{roll,pitch,yaw}_rad, final_height_m, settle_time_s (nan: never settled)
//   td_true_{fr,fl,hr,hl}_s                   first ground-truth contact of each foot (nan: none)
//   td_detected_{fr,fl,hr,hl}_s               the landing controller's detection (nan: none/pd)
//   plans_requested, plans_released, plans_feasible, plans_used, ticks_fallback
//   solver_statuses                           "status:count" of released plans, ";"-separated
//   first_ground_contact_s                    first contact of any part (foot, knee, trunk)
//   td_false_in_flight                        legs the controller detected before that contact
//   max_goal_change_at_switch_rad             landing: largest joint-goal change of a used
//                                             plan release (LoopEvent::joint_jump); pd: nan
//   max_q_des_step_at_switch_rad              landing: largest commanded q_des step at the tick
//                                             of a re-plan switch (MaxQDesStepAtPlanSwitch)
//   solve_wall_median_s, solve_wall_max_s     of the released plans (nan: none)
//   drop_cpu_s                                process CPU time of the whole drop (all threads)
// The last three columns measure the machine, not the drop: they differ between two runs of the
// same condition. Everything before them is a deterministic function of (spec, seed, condition,
// controller) when the plan latency mode is fixed (kNondeterministicColumns).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analyses/envelope_spec.h"
#include "plant/robot_model.h"

namespace landkit::analyses {

const std::vector<std::string>& EnvelopeColumns();
constexpr int kNondeterministicColumns = 3;  // the trailing columns listed above

struct EnvelopeRow {
  int condition = 0;
  DropControllerType controller = DropControllerType::kPd;
  bool success = false;
  std::string outcome;
  std::string line;  // the CSV row, no newline
};

// Runs condition `c` of `spec` under `controller` (latency_mode: empty = the spec's, else the
// name of a PlanLatencyMode, plan_latency.h) and formats its row. Throws common::ConfigError on setup
// errors (a controller file that does not load).
EnvelopeRow RunEnvelopeDrop(const plant::RobotModel& model, const SweepSpec& spec,
                            const EnvelopeCondition& c, DropControllerType controller,
                            const std::string& latency_mode);

// The controllers of a sweep with every option in effect, for the manifest: per controller
// name, its file and options as the drops load them (landing: LandingConfigToJson of
// drop_config.h, with the plan latency mode the drops use; pd: its gains). The controller
// files do not depend on a condition's values; the first condition's scenario is used.
nlohmann::json EnvelopeControllersJson(const SweepSpec& spec, std::uint64_t seed,
                                       const std::string& latency_mode_flag);

// Splits one results.csv line into cells (no quoting is ever needed: no cell holds a comma).
std::vector<std::string> SplitEnvelopeLine(const std::string& line);

}  // namespace landkit::analyses

// Independent checker of a landing plan: re-evaluates every constraint family of the landing
// NLP directly in double (not through the NLP's element code), the author's validity rules,
// first contacts, and the plan's dynamic consistency against a fine RK4 integration of the
// continuous SRBM under the plan's inputs (held constant per interval). Allocates; no throw
// for a bad plan (bad plans are reported), throws common::InternalError only for plan matrices
// of the wrong size (a caller bug).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "plant/robot_model.h"
#include "plant/srbm.h"
#include "solvers/planning/landing_nlp.h"

namespace landkit::solvers {

struct PlanCheckOptions {
  double tolerance = 1e-3;          // max allowed violation of any family (its own units)
  double ground_clearance = -0.025; // m, knee / foot below this height = invalid (author)
  double restep_force = 5.0;        // N, f_z below this after a leg's first touchdown = re-step
  int rk4_steps_per_interval = 50;  // fine fixed-step RK4 per interval
};

struct FamilyViolation {
  std::string name;
  double max_violation = 0.0;  // >= 0, in the family's units (m, rad, N m, ...)
  int worst_knot = -1;         // knot / interval index of the worst violation (-1: none)
  int worst_leg = -1;          // leg of the worst violation (-1: not per leg)
};

struct PlanCheck {
  bool ok = false;
  std::string message;                    // "ok" or what failed
  std::vector<FamilyViolation> families;  // one per NlpFamily, in that order
  double max_violation = 0.0;             // over all families
  // Author's validity rules.
  double min_foot_height = 0.0;           // m, over intervals, from FK (or c without kinematics)
  double min_knee_height = 0.0;           // m, over intervals (IK of c in stage 1)
  bool below_ground = false;
  bool restep = false;
  std::array<int, 4> first_contact_knot{{-1, -1, -1, -1}};    // interval index, -1 = never
  std::array<double, 4> first_contact_time{{-1, -1, -1, -1}}; // s (start of that interval)
  // Consistency: each interval restarted from the plan's knot x_k, integrated over dt_k.
  double max_interval_position_error = 0.0;     // m
  double max_interval_orientation_error = 0.0;  // rad (rotation angle of R_plan^T R_rk4)
  int worst_orientation_interval = -1;
  // Open loop from x_0 over the whole horizon, error at the last knot.
  double open_loop_position_error = 0.0;     // m
  double open_loop_orientation_error = 0.0;  // rad
  double peak_total_normal_force = 0.0;      // N
  double peak_omega = 0.0;                   // rad/s, max |omega_B|
};

PlanCheck CheckPlan(const plant::RobotModel& model, const plant::SrbmParams& srbm,
                    const LandingNlpOptions& options, const FallCondition& condition,
                    const LandingPlan& plan, const PlanCheckOptions& check_options = {});

}  // namespace landkit::solvers

// Classification of a recorded drop into the outcome classes below, with metrics.
// Engine-independent: works on samples taken from any World after every step.
//
// Classes, checked in this order (the first that applies is the class; every condition found
// is listed in the message and in OutcomeFlags):
//   diverged      the world reported a non-finite state
//   tipped        |roll| or |pitch| > tip_angle at any sample from tip_grace after the first
//                 touchdown on (the start attitude itself may exceed it: Table 1 has 45° rolls)
//   body_contact  the trunk box touched the ground, or came closer than min_trunk_clearance,
//                 or "bottomed out": a joint at its stop with its foot loaded while the trunk
//                 was lower than bottom_out_clearance (measured: at 6–8 m the knees hit
//                 their stops and the trunk ends ~3 cm up without touching)
//   knee_contact  a knee sphere touched the ground
//   slipped       a stance foot slid more than max_slip horizontally during one contact phase
//   not_settled   the run did not end at rest, level, near nominal_height: the trailing
//                 interval at rest (|v| < settle_speed, |ω| < settle_rate, height within
//                 height_tolerance, |roll| and |pitch| < settle_tilt) is shorter than
//                 settle_hold or starts after settle_deadline. A robot resting tilted on a
//                 bent leg is not a landing.
//   success       none of the above
// no_plan (the caller says no feasible plan was tracked from touchdown: the landing controller
// then lands plan-free or holds its fallback PD) is a flag listed in the message and in
// OutcomeFlags, not a class: such a landing is classified by what happened, like any other.
// kNoPlan stays a spelling (older results files) and is never assigned.
// Tipping is checked before body contact because a robot that flips over lands on its back:
// the flip is the cause worth reporting.
#pragma once

#include <array>
#include <limits>
#include <string>
#include <vector>

#include "plant/robot_model.h"
#include "toolkit/common/enum_names.h"
#include "toolkit/sim/world.h"

namespace landkit::sim {

enum class OutcomeClass {
  kSuccess,
  kBodyContact,
  kKneeContact,
  kTipped,
  kNotSettled,
  kSlipped,
  kNoPlan,
  kDiverged,
};

// The spellings in outcome.json, results.csv and the CLI's output.
inline constexpr common::EnumSpelling<OutcomeClass> kOutcomeNames[] = {
    {OutcomeClass::kSuccess, "success"},         {OutcomeClass::kBodyContact, "body_contact"},
    {OutcomeClass::kKneeContact, "knee_contact"}, {OutcomeClass::kTipped, "tipped"},
    {OutcomeClass::kNotSettled, "not_settled"},  {OutcomeClass::kSlipped, "slipped"},
    {OutcomeClass::kNoPlan, "no_plan"},          {OutcomeClass::kDiverged, "diverged"},
};
const char* OutcomeName(OutcomeClass c);

// One sample per world step.
struct RunSample {
  double t = 0.0;
  plant::BodyState body;
  JointVector q = JointVector::Zero();
  JointVector qd = JointVector::Zero();
  JointVector tau_applied = JointVector::Zero();
  std::array<Eigen::Vector3d, kNumLegs> p_W_foot{};
  std::array<Eigen::Vector3d, kNumLegs> foot_force_W{};
  std::array<bool, kNumLegs> foot_contact{};
  std::array<bool, kNumLegs> knee_contact{};
  bool trunk_contact = false;
  double trunk_clearance = 0.0;
  double max_penetration = 0.0;
};

RunSample MakeSample(const WorldState& state, const ContactReport& contacts,
                     const JointVector& tau_applied);

struct RunRecord {
  std::vector<RunSample> samples;
  bool diverged = false;  // set when World::Step returned kDiverged (recording stops there)
  bool no_plan = false;   // set by the caller: no feasible plan at touchdown
};

struct OutcomeOptions {
  double tip_angle = 40.0 * M_PI / 180.0;  // rad
  double tip_grace = 0.3;                  // s after the first touchdown
  double min_trunk_clearance = 0.01;       // m
  double bottom_out_clearance = 0.05;      // m, with a loaded joint at its stop
  double stop_margin = 0.02;               // rad: "at its stop" within this of a URDF limit
  double loaded_force = 5.0;               // N, a foot counts as loaded above this |f|
  double max_slip = 0.03;                  // m
  double nominal_height = 0.25;            // m, B origin height expected at rest
  double height_tolerance = 0.1;           // m
  double settle_speed = 0.1;               // m/s, |v_W| at rest
  double settle_rate = 0.5;                // rad/s, |omega_B| at rest
  double settle_tilt = 0.1;                // rad, |roll| and |pitch| at rest
  double settle_hold = 0.2;                // s the robot must stay at rest at the end
  double settle_deadline = std::numeric_limits<double>::infinity();  // s, run time
  // Throws common::ConfigError naming the field if a value is out of range.
  void Validate() const;
};

struct OutcomeMetrics {
  double duration = 0.0;                                   // s, last sample time
  JointVector peak_torque_ratio = JointVector::Zero();     // max |tau_applied| / torque_limit
  std::array<double, kNumLegs> peak_grf{};                 // N, max |f| per foot
  // N, max sum of f_z over single steps: at touchdown this is the contact impulse divided by
  // the step (rigid contact), so it grows as the step shrinks (1 m PD drop: ~7 kN at 1 ms,
  // ~12.6 kN at 0.5 ms). Compare runs with the windowed value below.
  double peak_total_grf_z = 0.0;
  // N, max of the 10 ms moving average of the summed f_z: step-size independent.
  double peak_total_grf_z_10ms = 0.0;
  double min_body_height = 0.0;                            // m, B origin
  double min_trunk_clearance = 0.0;                        // m
  double max_penetration = 0.0;                            // m
  double max_tilt = 0.0;    // rad, max(|roll|, |pitch|) after first touchdown + grace
  std::array<double, kNumLegs> touchdown_time{};           // s; NaN if the foot never touched
  std::array<double, kNumLegs> max_slip{};                 // m, per foot
  double settle_time = std::numeric_limits<double>::quiet_NaN();  // s; NaN if never settled
  bool joint_stop_loaded = false;  // a joint sat at its stop with its foot loaded
  Eigen::Vector3d final_rpy = Eigen::Vector3d::Zero();
  double final_height = 0.0;
};

struct OutcomeFlags {
  bool diverged = false, no_plan = false, tipped = false, body_contact = false,
       knee_contact = false, slipped = false, not_settled = false;
};

struct Outcome {
  OutcomeClass outcome = OutcomeClass::kSuccess;
  std::string message;  // human-readable: every condition found, with the numbers
  OutcomeFlags flags;
  OutcomeMetrics metrics;
};

// Classifies a recorded run. An empty record is `diverged` if flagged, else `not_settled`.
Outcome ClassifyRun(const plant::RobotModel& model, const RunRecord& record,
                    const OutcomeOptions& options = OutcomeOptions{});

}  // namespace landkit::sim

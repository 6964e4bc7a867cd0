// The drop scenario of `landkit drop` (data/scenarios/drop_*.yaml) and the PD-landing controller
// file (data/controllers/pd_landing.yaml): strict YAML (common::yaml_config) -> plain structs.
//
// Scenario file (every key required unless marked optional):
//   description: text
//   initial:
//     height: 1.0                  # m, lowest foot sphere bottom above the ground at t = 0
//     rpy: [0, 0, 0]               # rad, ZYX roll pitch yaw of the trunk at t = 0
//     omega_B: [0, 0, 0]           # rad/s, trunk angular velocity, body frame
//     v_W: [0, 0, 0]               # m/s, trunk velocity at t = 0, world frame
//     joint_angles: [0, -0.8, 1.6] # rad, ab/ad hip knee of every leg at t = 0 (at rest)
//   world:
//     friction: 0.75               # ground Coulomb coefficient, > 0
//     time_step: 0.001             # s, physics step (ODE dWorldStep)
//     contact_erp: 0.8             # optional, soft-contact ERP in (0, 1]; absent: OdeWorldOptions'
//     contact_cfm: 1.0e-5          # optional, soft-contact CFM > 0; absent: OdeWorldOptions'
//   controller:
//     type: pd                     # pd | landing
//     rate: 500                    # Hz, control ticks; the world rate must be a multiple
//     config: ../controllers/x.yaml  # optional, relative to the scenario file's directory;
//                                  # absent: data/controllers/{pd_landing,landing}.yaml
//     latency_mode: fixed          # optional, landing only: when plans reach the controller in
//                                  # simulated time: fixed | solve_cpu | measured
//                                  # (analyses/plan_latency.h); absent: fixed
//     latency: 0.1                 # optional, s, fixed mode; absent: 0.1
//   duration: 2.0                  # s of simulated time
//   settle_deadline: 1.5           # optional, s: the run must be at rest by then (else the
//                                  # classifier's default, no deadline)
//   estimate_error:                # optional: what the controller sees (estimate_error.h)
//     level: 1.0                   #   scale of the model below; 0 = no bias/noise
//     rpy_bias: [0.05, 0.05, 0.05] #   optional, rad (absent: the level-1 reference model's)
//     omega_bias: [0.1, 0.1, 0.1]  #   optional, rad/s
//     v_bias: [0.2, 0.2, 0.2]      #   optional, m/s
//     rpy_noise: 0.01              #   optional, rad (std dev per component, per tick)
//     omega_noise: 0.05            #   optional, rad/s
//     v_noise: 0.05                #   optional, m/s
//     freeze_airborne: false       #   optional: hold the release estimate until touchdown
//     seed: 1                      #   optional, noise stream
//
// Why the start is a release at rest from `height` (not a state at touchdown with
// v_z = -sqrt(2 g h)): the landing controller plans while it falls (≈10 Hz, ≈100 ms
// latency); a run that starts at touchdown would give it no flight time to plan. The
// touchdown speed of a release at rest from h is sqrt(2 g h) (4.43 m/s for 1 m), plus whatever
// initial v_W the scenario adds.
//
// Every loader throws common::ConfigError naming the file and key; Validate() names the field.
#pragma once

#include <array>
#include <limits>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "analyses/closed_loop.h"
#include "analyses/estimate_error.h"
#include "analyses/plan_latency.h"
#include "plant/pd_controller.h"
#include "plant/robot_model.h"
#include "solvers/control/landing_controller.h"
#include "toolkit/common/enum_names.h"
#include "toolkit/sim/ode_world.h"
#include "toolkit/sim/world.h"

namespace landkit::analyses {

enum class DropControllerType { kPd, kLanding };
inline constexpr common::EnumSpelling<DropControllerType> kDropControllerNames[] = {
    {DropControllerType::kPd, "pd"},
    {DropControllerType::kLanding, "landing"},
};
const char* DropControllerName(DropControllerType type);     // "pd", "landing"
// Throws common::ConfigError(source, "controller", ...) for anything else.
DropControllerType ParseDropController(const std::string& name, const std::string& source);

struct DropScenario {
  std::string description;
  double height = 1.0;                                 // m, see above
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();       // rad
  Eigen::Vector3d omega_B = Eigen::Vector3d::Zero();   // rad/s
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();       // m/s
  std::array<double, plant::kJointsPerLeg> joint_angles{0.0, -0.8, 1.6};  // rad
  double friction = 0.75;
  double time_step = 1e-3;        // s
  double contact_erp = sim::OdeWorldOptions{}.contact_erp;  // ODE soft contact (ode_world.h)
  double contact_cfm = sim::OdeWorldOptions{}.contact_cfm;
  DropControllerType controller = DropControllerType::kPd;
  double control_rate = 500.0;    // Hz
  std::string controller_config;  // resolved path; empty: the default of the controller type
  PlanLatencyOptions plan_latency;  // landing controller: simulated plan latency
  double duration = 2.0;          // s
  double settle_deadline = std::numeric_limits<double>::infinity();  // s
  EstimateErrorOptions estimate_error;  // default: the controller sees the truth

  // Throws common::ConfigError(source, <field>, why) for a non-finite value, height < 0,
  // |pitch| >= pi/2 (ZYX singularity), friction <= 0, a time step outside (0, 0.01], a control
  // rate that is not a divisor of the world rate or above it, a duration outside (0, 60] s.
  void Validate(const std::string& source) const;
  // The whole number of physics steps per control tick (after Validate).
  int ControlDivider() const;
};

// Reads a scenario file (format above). controller.config is resolved against the file's
// directory. Validates.
DropScenario LoadDropScenario(const std::string& path);

// The robot's initial state of a scenario: joints at joint_angles (at rest), trunk at rpy with
// its B origin placed so that the lowest foot sphere's bottom is `height` above z = 0.
sim::InitialState MakeInitialState(const plant::RobotModel& model, const DropScenario& s);

// data/controllers/pd_landing.yaml: q_target, kp, kd (3 numbers each, ab/ad hip knee), strict.
plant::PdHoldOptions LoadPdLandingConfig(const std::string& path);

// The setup of one drop, shared by `landkit drop` and the envelope runs (validated; throw
// common::ConfigError): the ODE world of the scenario (friction, time step), the closed-loop
// options (control divider, duration, settle deadline, estimate error), and the landing
// controller's config (the scenario's controller file, ticking at the scenario's control rate;
// inject_failure_after >= -1 replaces the file's failure injection, -2 keeps it).
sim::OdeWorldOptions DropWorldOptions(const DropScenario& s);
ClosedLoopOptions DropLoopOptions(const DropScenario& s);
solvers::LandingControllerConfig DropLandingConfig(const DropScenario& s,
                                                   int inject_failure_after = -2);

// Every option of a landing controller config in effect, for manifests: the controller options
// (WBC and QP included), the planner's start recipe, the NLP options (with knee_min_height the
// controller's value, and knee_min_height_override naming the NLP file and the value it had),
// the Ipopt options and the Ipopt settings of a re-plan's primal-dual warm start.
nlohmann::json LandingConfigToJson(const solvers::LandingControllerConfig& cfg);

}  // namespace landkit::analyses

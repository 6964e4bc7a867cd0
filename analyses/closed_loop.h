// The closed loop of `landkit drop` (closed loops are composed here, in analyses/):
// a sim::World, a plant::Controller ticked at the control rate, the motor board that evaluates
// the controller's JointCommand at every physics step on the latest encoder readings
// (controller_interface.h), and a recorder that keeps one row per physics step plus the
// controller's events, then classifies the run with sim::ClassifyRun.
//
// Timing: with physics step h and control divider n (e.g. 1 kHz world, 500 Hz control: n = 2),
// the controller ticks at t = 0, n h, 2 n h, ... on World::Sense() taken at that time; the
// command of a tick holds until the next tick. Before each tick the probe may hold the simulated
// clock (ControllerProbe::BeforeTick: the landing controller's simulated plan latency waits
// there for a solve whose release is due, plan_latency.h); the controller's Tick() never waits.
//
// Controller-specific data (phase, desired forces, plan events) comes through a ControllerProbe
// the caller supplies (nullptr: none); the harness itself knows only plant::Controller.
//
// Allocation: RunClosedLoop reserves its buffers for the whole duration up front; the loop then
// appends without reallocating except for events (a drop has few). Throws common::ConfigError
// for invalid options; run-time outcomes are values (Outcome, ControllerStatus counts).
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "analyses/estimate_error.h"
#include "plant/controller_interface.h"
#include "plant/robot_model.h"
#include "analyses/plan_latency.h"
#include "solvers/control/landing_controller.h"
#include "toolkit/sim/outcome.h"
#include "toolkit/sim/world.h"

namespace landkit::analyses {

// One row of events.csv. Fields that do not apply to an event type are NaN / -1 / empty.
struct LoopEvent {
  double t = 0.0;       // s, simulated time
  std::string type;     // "touchdown" (world contact), "touchdown_detected", "phase_change",
                        // "plan_request", "plan_released", "plan_abandoned", "wbc_failure",
                        // "invalid_estimate", "controller_status"
  std::string source;   // "world" or "controller"
  int leg = -1;         // 0..3 (FR FL HR HL)
  int request_id = -1;
  double t_request = std::numeric_limits<double>::quiet_NaN();        // s
  double latency = std::numeric_limits<double>::quiet_NaN();          // s
  double solve_wall_time = std::numeric_limits<double>::quiet_NaN();  // s
  double solve_cpu_time = std::numeric_limits<double>::quiet_NaN();   // s
  double joint_jump = std::numeric_limits<double>::quiet_NaN();  // rad, plan_released (used)
  std::string status;   // solver status name (plan events)
  int iterations = -1;
  std::string start;    // plan_released: how its solve started (solvers::kPlanStartNames)
  int warm_iterations = -1;  // plan_released: iterations of the warm attempt (0 without one)
  int plan_ok = -1, plan_used = -1;  // 0 / 1, -1 when not applicable
  std::string from, to;              // phase_change
  std::string message;
};

// What the recorder asks of a particular controller between ticks.
class ControllerProbe {
 public:
  virtual ~ControllerProbe() = default;
  // Index of the current phase into PhaseNames().
  virtual int Phase() const = 0;
  virtual const std::vector<std::string>& PhaseNames() const = 0;
  // Desired ground reaction force on each foot (world, N) of the last tick; false if the
  // controller has none then (e.g. airborne, or a PD controller).
  virtual bool DesiredForces(std::array<Eigen::Vector3d, plant::kNumLegs>* f) const = 0;
  // True if the controller ever produces desired forces (decides the plot style).
  virtual bool HasDesiredForces() const = 0;
  // The contact forces its own optimization settled on in the last tick (world, N; the WBC
  // QP's forces for the landing controller), false if it has none (default).
  virtual bool SolvedForces(std::array<Eigen::Vector3d, plant::kNumLegs>* /*f*/) const {
    return false;
  }
  // Appends the controller's events since the last call (called after each tick).
  virtual void DrainEvents(std::vector<LoopEvent>* out) = 0;
  // True if the controller reached touchdown without a feasible plan (sim::RunRecord::no_plan).
  virtual bool NoPlanAtTouchdown() const = 0;
  // Called before the tick at simulated time t, outside the tick's timing; returns the wall
  // seconds it held the simulation (default: none).
  virtual double BeforeTick(double /*t*/) { return 0.0; }
};

// A probe for controllers with a single phase and no desired forces (the PD baseline).
class SinglePhaseProbe final : public ControllerProbe {
 public:
  explicit SinglePhaseProbe(std::string phase_name) : names_{std::move(phase_name)} {}
  int Phase() const override { return 0; }
  const std::vector<std::string>& PhaseNames() const override { return names_; }
  bool DesiredForces(std::array<Eigen::Vector3d, plant::kNumLegs>*) const override { return false; }
  bool HasDesiredForces() const override { return false; }
  void DrainEvents(std::vector<LoopEvent>*) override {}
  bool NoPlanAtTouchdown() const override { return false; }

 private:
  std::vector<std::string> names_;
};

// The probe of solvers::LandingController: phases airborne / stance / final / fallback; desired
// forces are the WBC command's f_plan_W on the stance legs (zero on swing legs) in stance and
// final; the controller's events (plan requests and releases, detected touchdowns, phase
// changes, WBC failures, the no_plan_landing event) become LoopEvents. No plan at touchdown =
// the controller's no_plan_landing event (touchdown without a feasible plan, whatever its
// no_plan_action, or with ignore_plan_at_touchdown).
class LandingControllerProbe final : public ControllerProbe {
 public:
  // `latency`: the controller's simulated plan channel, if it has one (BeforeTick waits there).
  explicit LandingControllerProbe(solvers::LandingController& controller,
                                  SimulatedLatencyChannel* latency = nullptr);
  double BeforeTick(double t) override;
  int Phase() const override;
  const std::vector<std::string>& PhaseNames() const override { return names_; }
  bool DesiredForces(std::array<Eigen::Vector3d, plant::kNumLegs>* f) const override;
  bool HasDesiredForces() const override { return true; }
  // The WBC output's f_W (stance and final phases).
  bool SolvedForces(std::array<Eigen::Vector3d, plant::kNumLegs>* f) const override;
  void DrainEvents(std::vector<LoopEvent>* out) override;
  bool NoPlanAtTouchdown() const override { return no_plan_; }
  long EventsLost() const { return events_lost_; }

 private:
  // Non-const: DrainEvents() empties the controller's event buffer.
  solvers::LandingController& controller_;
  SimulatedLatencyChannel* latency_ = nullptr;
  std::vector<std::string> names_;
  std::vector<solvers::ControllerEvent> buffer_;
  bool no_plan_ = false;
  long events_lost_ = 0;
};

struct ClosedLoopOptions {
  int control_divider = 2;   // physics steps per control tick, >= 1
  double duration = 2.0;     // s of simulated time, > 0
  sim::OutcomeOptions outcome;
  // What the controller sees of the trunk (estimate_error.h); the default perturbs nothing.
  EstimateErrorOptions estimate_error;
  void Validate() const;     // throws common::ConfigError("ClosedLoopOptions", field, why)
};

// Per physics step, aligned with RunRecord::samples (same index, same t).
struct StepLog {
  plant::JointVector tau_cmd = plant::JointVector::Zero();  // board output (desired), N m
  plant::JointVector tau_ff = plant::JointVector::Zero();   // feedforward of the command
  plant::JointVector q_des = plant::JointVector::Zero();    // PD target of the command, rad
  std::array<Eigen::Vector3d, plant::kNumLegs> f_des{};     // N, world; NaN when none
  std::array<Eigen::Vector3d, plant::kNumLegs> f_qp{};      // N, world (SolvedForces); NaN when none
  int phase = 0;                                            // index into phase_names
  plant::ControllerStatus status = plant::ControllerStatus::kOk;
  bool ticked = false;                                      // the controller ticked at this step
  double tick_wall_time = 0.0;  // s, wall time of that Tick() (0 if not ticked)
};

struct ClosedLoopResult {
  sim::RunRecord record;
  std::vector<StepLog> steps;
  std::vector<LoopEvent> events;   // in time order (world and controller events merged)
  std::vector<std::string> phase_names;
  bool has_desired_forces = false;
  sim::Outcome outcome;
  int ticks = 0;
  int ticks_fallback = 0, ticks_fault = 0;  // ticks by ControllerStatus
  double loop_wall_time = 0.0;     // s, the stepping loop (world + controller + recorder)
  double tick_wall_time = 0.0;     // s, summed over ticks (Tick() alone)
  double max_tick_wall_time = 0.0; // s
  double plan_wait_wall_time = 0.0;  // s, the simulation held for due plans (BeforeTick)
  long non_finite_torque_steps = 0;  // World::NonFiniteTorqueSteps() at the end (a fault)
  // Simulated over wall time of the loop; 0 if nothing ran.
  double RealTimeFactor() const;
};

// Touchdown detection against the world's ground truth, per leg, from a run's events: the
// first "touchdown" (world) and "touchdown_detected" (controller) of each leg. A detection
// before the leg's first world contact is a false detection (the controller thought the leg was
// down while it was in the air); delay = detected - world contact otherwise. NaN where absent.
struct TouchdownDetectionStats {
  std::array<double, plant::kNumLegs> t_contact{}, t_detected{}, delay{};
  int false_detections = 0;  // legs detected before their world contact
  int missed = 0;            // legs that touched but were never detected
  double max_plan_switch_jump = 0.0;  // rad, largest joint_jump of a used plan release
};
TouchdownDetectionStats AnalyzeTouchdownDetection(const std::vector<LoopEvent>& events);

// Largest |Δq_des| of one joint between an airborne tick that switched to a re-plan (the first
// tick after a used plan release other than the first) and the tick before it: the command's
// step at a plan switch, not the goal's change. 0 without a switch.
double MaxQDesStepAtPlanSwitch(const ClosedLoopResult& r);
// Largest |q_des| step of one joint between consecutive ticked airborne rows: at a plan switch
// (the first tick after a re-plan is used) and over every airborne tick, rad.
struct QDesSteps {
  double at_switch = 0.0;
  double airborne = 0.0;
};
QDesSteps CommandedQDesSteps(const ClosedLoopResult& r);

// Time of the first world contact of any robot part with the ground (a foot, a knee or the
// trunk) in a run's record; NaN if none. Before it the robot is in flight.
double FirstGroundContactTime(const ClosedLoopResult& r);

// Runs `controller` in `world` (already Reset to the initial state) for options.duration.
// Recording stops early if the world diverges (record.diverged). Classifies the run.
ClosedLoopResult RunClosedLoop(const plant::RobotModel& model, sim::World& world,
                               plant::Controller& controller, ControllerProbe* probe,
                               const ClosedLoopOptions& options);

}  // namespace landkit::analyses

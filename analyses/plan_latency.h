// Plan latency as a property of the simulation. The landing controller only ever polls its plan
// channel (solvers/control/plan_worker.h); on hardware a plan arrives when its solve has finished. In
// a simulation the simulated time does not run with the wall clock (faster or slower than real
// time, on a loaded or an idle machine), so "when the solve finished" would make every run
// depend on the machine. SimulatedLatencyChannel wraps the real PlanWorker and decides, in
// simulated time, when an answer is released:
//
//   fixed      a plan requested at simulated time t is released at the first poll at or after
//              t + latency (the paper's ≈ 0.1 s), never earlier. Reproducible.
//   solve_cpu  released at the first poll at or after t + c, c the CPU time the worker thread
//              spent on that very solve (its own thread CPU clock, so it does not count the
//              simulation or neighbours on the machine). What a dedicated core would give.
//   measured   passed through: released as soon as the solve finished in wall time (what the
//              library does on its own; the simulated latency is then the wall time scaled by
//              the loop's real-time factor).
//
// Waiting: when a release is due (fixed: t >= t_request + latency; solve_cpu: the solve's CPU
// time so far is <= the elapsed simulated time) but the solve has not finished, the simulation
// must stop its clock until it has. AwaitDue(t) does that; the closed loop calls it BEFORE
// ticking the controller at t, so Tick() itself never waits. Time spent in AwaitDue is reported
// (WaitWallTime) and is not part of the controller's tick time.
//
// Threads: everything here runs on the simulation (control) thread; the worker runs the solves.
// Allocation: none after construction.
#pragma once

#include <memory>
#include <string>

#include "plant/robot_model.h"
#include "solvers/control/landing_controller.h"
#include "solvers/control/plan_worker.h"
#include "toolkit/common/enum_names.h"

namespace landkit::analyses {

enum class PlanLatencyMode { kFixed, kSolveCpu, kMeasured };
inline constexpr common::EnumSpelling<PlanLatencyMode> kPlanLatencyModeNames[] = {
    {PlanLatencyMode::kFixed, "fixed"},
    {PlanLatencyMode::kSolveCpu, "solve_cpu"},
    {PlanLatencyMode::kMeasured, "measured"},
};
const char* PlanLatencyModeName(PlanLatencyMode mode);  // "fixed", "solve_cpu", "measured"
// Throws common::ConfigError(source, "latency_mode", ...) for anything else.
PlanLatencyMode ParsePlanLatencyMode(const std::string& name, const std::string& source);

struct PlanLatencyOptions {
  PlanLatencyMode mode = PlanLatencyMode::kFixed;
  double latency = 0.1;  // s, fixed mode
  // Throws common::ConfigError(source, "latency", ...) unless 0 <= latency <= 10 s.
  void Validate(const std::string& source = "PlanLatencyOptions") const;
};

class SimulatedLatencyChannel final : public solvers::PlanChannel {
 public:
  // Takes ownership of the worker. Throws common::ConfigError for a null worker or bad options.
  SimulatedLatencyChannel(std::unique_ptr<solvers::PlanWorker> worker,
                          const PlanLatencyOptions& options);

  // Simulation side, before the tick at simulated time t: waits (wall clock) for the
  // outstanding solve if its release is due at t. Returns the seconds waited.
  double AwaitDue(double t) noexcept;
  double WaitWallTime() const noexcept { return wait_wall_time_; }
  int Waits() const noexcept { return waits_; }

  void Reset() noexcept override;
  int Request(double t, const solvers::FallCondition& condition) noexcept override;
  void Abandon() noexcept override { worker_->Abandon(); }
  bool Outstanding() const noexcept override { return worker_->Outstanding(); }
  int OutstandingId() const noexcept override { return worker_->OutstandingId(); }
  double OutstandingRequestTime() const noexcept override {
    return worker_->OutstandingRequestTime();
  }
  // Releases only when the answer is due in simulated time (see the modes above).
  bool Poll(double t, solvers::PlanResponse* out) noexcept override;
  int NumKnots() const noexcept override { return worker_->NumKnots(); }

  const PlanLatencyOptions& options() const noexcept { return options_; }
  const solvers::PlanWorker& Worker() const noexcept { return *worker_; }

 private:
  std::unique_ptr<solvers::PlanWorker> worker_;
  PlanLatencyOptions options_;
  double wait_wall_time_ = 0.0;
  int waits_ = 0;
};

// The landing controller of a simulation: the real Ipopt plan source in a PlanWorker (with the
// config's failure injection) inside a SimulatedLatencyChannel. `latency` points into the
// controller (it owns the channel); pass it to LandingControllerProbe so that the closed loop
// waits for due plans. Throws common::ConfigError for invalid options.
struct SimulatedLandingController {
  std::unique_ptr<solvers::LandingController> controller;
  SimulatedLatencyChannel* latency = nullptr;
};
SimulatedLandingController MakeSimulatedLandingController(
    const plant::RobotModel& model, const solvers::LandingControllerConfig& config,
    const PlanLatencyOptions& latency);

}  // namespace landkit::analyses

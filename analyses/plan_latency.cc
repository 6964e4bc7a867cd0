#include "analyses/plan_latency.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <utility>

#include "toolkit/common/error.h"

namespace landkit::analyses {

const char* PlanLatencyModeName(PlanLatencyMode mode) {
  return common::EnumName(kPlanLatencyModeNames, mode);
}

PlanLatencyMode ParsePlanLatencyMode(const std::string& name, const std::string& source) {
  if (const auto mode = common::FindEnum(kPlanLatencyModeNames, name, source + ": latency_mode"))
    return *mode;
  throw common::ConfigError(source, "latency_mode",
                            "'" + name + "' is not one of " +
                                common::EnumNameList(kPlanLatencyModeNames));
}

void PlanLatencyOptions::Validate(const std::string& source) const {
  if (!std::isfinite(latency) || latency < 0.0 || latency > 10.0)
    throw common::ConfigError(source, "latency", "must be in [0, 10] s");
}

SimulatedLatencyChannel::SimulatedLatencyChannel(std::unique_ptr<solvers::PlanWorker> worker,
                                                 const PlanLatencyOptions& options)
    : worker_(std::move(worker)), options_(options) {
  if (!worker_) throw common::ConfigError("SimulatedLatencyChannel", "worker", "must not be null");
  options_.Validate();
}

void SimulatedLatencyChannel::Reset() noexcept {
  worker_->Reset();
  wait_wall_time_ = 0.0;
  waits_ = 0;
}

int SimulatedLatencyChannel::Request(double t, const solvers::FallCondition& condition) noexcept {
  return worker_->Request(t, condition);
}

double SimulatedLatencyChannel::AwaitDue(double t) noexcept {
  if (!worker_->Outstanding() || options_.mode == PlanLatencyMode::kMeasured) return 0.0;
  const double elapsed = t - worker_->OutstandingRequestTime();
  if (worker_->OutstandingFinished(nullptr)) return 0.0;
  double bound = std::numeric_limits<double>::infinity();
  if (options_.mode == PlanLatencyMode::kFixed) {
    if (elapsed < options_.latency) return 0.0;
  } else {
    // Due only if the solve could end within the elapsed simulated time: wait while its CPU
    // time so far has not passed that; once it has, the answer is not due yet at t.
    if (worker_->OutstandingCpuSoFar() > elapsed) return 0.0;
    bound = elapsed;
  }
  const auto t0 = std::chrono::steady_clock::now();
  worker_->WaitForCompletion(bound);
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  wait_wall_time_ += waited;
  ++waits_;
  return waited;
}

bool SimulatedLatencyChannel::Poll(double t, solvers::PlanResponse* out) noexcept {
  if (!worker_->Outstanding()) return false;
  if (options_.mode == PlanLatencyMode::kMeasured) return worker_->Poll(t, out);
  const double elapsed = t - worker_->OutstandingRequestTime();
  double cpu = 0.0;
  if (!worker_->OutstandingFinished(&cpu)) return false;
  const double due = options_.mode == PlanLatencyMode::kFixed ? options_.latency : cpu;
  if (elapsed < due) return false;
  return worker_->PollLocked(t, out);
}

SimulatedLandingController MakeSimulatedLandingController(
    const plant::RobotModel& model, const solvers::LandingControllerConfig& config,
    const PlanLatencyOptions& latency) {
  config.controller.Validate();
  auto worker = std::make_unique<solvers::PlanWorker>(
      std::make_unique<solvers::IpoptPlanSource>(model, config.planner), config.controller.worker);
  auto channel = std::make_unique<SimulatedLatencyChannel>(std::move(worker), latency);
  SimulatedLandingController out;
  out.latency = channel.get();
  out.controller = std::make_unique<solvers::LandingController>(
      model, config.controller, std::unique_ptr<solvers::PlanChannel>(std::move(channel)));
  return out;
}

}  // namespace landkit::analyses

// Shared by the landing-controller tests: the repository's robot, fast scripted plan sources
// (no Ipopt) and a sensor sample of a falling robot.
#pragma once

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <thread>

#include "plant/controller_interface.h"
#include "plant/robot_loader.h"
#include "plant/robot_model.h"
#include "plant/rotation.h"
#include "plant/srbm_params.h"
#include "solvers/planning/initial_guess.h"
#include "solvers/control/landing_controller.h"
#include "solvers/planning/landing_nlp.h"
#include "solvers/planning/plan_checker.h"
#include "solvers/control/plan_worker.h"

namespace landkit::solvers::testing {

inline plant::RobotModel ControllerTestModel() {
  return plant::LoadRobotModel(LANDKIT_SOURCE_DIR "/data/robots/mini_cheetah");
}

// Answers every condition with the NLP's physical guess (flight, then a deceleration with
// forces matching the translational dynamics) marked ok, after an optional real delay. The
// first contacts come from the plan checker's rule (f_z >= 5 N). `fail` answers kFailed.
class GuessSource final : public PlanSource {
 public:
  GuessSource(const plant::RobotModel& model, double delay_s = 0.0, bool fail = false)
      : model_(model), srbm_(plant::MakeSrbmParams(model)), delay_s_(delay_s), fail_(fail) {}
  int NumKnots() const override { return options_.NumKnots(); }
  void Solve(const FallCondition& condition, const LandingPlan* warm,
             const std::atomic<bool>& cancel, PlanSourceResult* out) override {
    ++calls_;
    if (warm != nullptr) ++warm_calls_;
    // Sleeps in 1 ms slices and checks the cancel flag between them, as Ipopt does per iteration.
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(delay_s_);
    while (std::chrono::steady_clock::now() < end) {
      if (cancel.load()) {
        ++cancelled_;
        out->ok = false;
        out->status = SolveStatus::kFailed;
        out->message = "cancelled";
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    out->plan = MakePhysicalGuess(model_, srbm_, options_, condition);
    const PlanCheck check = CheckPlan(model_, srbm_, options_, condition, out->plan);
    out->first_contact_knot = check.first_contact_knot;
    out->iterations = 7;
    out->warm_started = warm != nullptr;
    out->ok = !fail_;
    out->status = fail_ ? SolveStatus::kFailed : SolveStatus::kConverged;
    out->message = fail_ ? "scripted failure" : "scripted guess";
  }
  std::atomic<int> calls_{0}, warm_calls_{0}, cancelled_{0};

 private:
  plant::RobotModel model_;
  plant::SrbmParams srbm_;
  LandingNlpOptions options_;
  double delay_s_;
  bool fail_;
};

// Test fixture only: a channel that releases a PlanWorker's answers exactly `latency` after the
// request in simulated time, waiting inside Poll() for a solve that is due (so Tick() waits:
// that is what the library controller must never do with its own channel; here it makes the
// controller's logic testable tick by tick without a simulation around it).
class FixedLatencyTestChannel final : public PlanChannel {
 public:
  FixedLatencyTestChannel(std::unique_ptr<PlanSource> source, double latency,
                          PlanWorkerOptions options = {})
      : worker_(std::move(source), options), latency_(latency) {}
  void Reset() noexcept override { worker_.Reset(); }
  int Request(double t, const FallCondition& c) noexcept override { return worker_.Request(t, c); }
  void Abandon() noexcept override { worker_.Abandon(); }
  bool Outstanding() const noexcept override { return worker_.Outstanding(); }
  int OutstandingId() const noexcept override { return worker_.OutstandingId(); }
  double OutstandingRequestTime() const noexcept override {
    return worker_.OutstandingRequestTime();
  }
  bool Poll(double t, PlanResponse* out) noexcept override {
    if (!worker_.Outstanding() || t - worker_.OutstandingRequestTime() < latency_ - 1e-12)
      return false;
    worker_.WaitForCompletion(std::numeric_limits<double>::infinity());
    return worker_.PollLocked(t, out);
  }
  int NumKnots() const noexcept override { return worker_.NumKnots(); }
  PlanWorker& Worker() { return worker_; }

 private:
  PlanWorker worker_;
  double latency_;
};

inline std::unique_ptr<PlanChannel> FixedLatency(std::unique_ptr<PlanSource> source,
                                                 double latency = 0.1,
                                                 PlanWorkerOptions options = {}) {
  return std::make_unique<FixedLatencyTestChannel>(std::move(source), latency, options);
}

// A falling robot: level, v_z = -3 m/s, legs at the crouch, at rest.
inline plant::ControllerInput FallingInput(double t) {
  plant::ControllerInput in;
  in.t = t;
  for (int leg = 0; leg < plant::kNumLegs; ++leg) in.q.segment<3>(3 * leg) << 0.0, -0.8, 1.6;
  in.qd.setZero();
  in.body.p_W = Eigen::Vector3d(0.0, 0.0, 1.0);
  in.body.v_W = Eigen::Vector3d(0.0, 0.0, -3.0);
  return in;
}

}  // namespace landkit::solvers::testing

// Shared by the landing-controller tests: the repository's robot, fast scripted plan sources
// (no Ipopt) and a sensor sample of a falling robot.
#pragma once

#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <thread>

#include "plant/controller_interface.h"
#include "plant/robot_loader.h"
#include "plant/robot_model.h"
#include "plant/rotation.h"
#include "plant/srbm_params.h"
#include "solvers/initial_guess.h"
#include "solvers/landing_controller.h"
#include "solvers/landing_nlp.h"
#include "solvers/plan_checker.h"
#include "solvers/plan_worker.h"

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
             PlanSourceResult* out) override {
    ++calls_;
    if (warm != nullptr) ++warm_calls_;
    if (delay_s_ > 0.0) std::this_thread::sleep_for(std::chrono::duration<double>(delay_s_));
    out->plan = MakePhysicalGuess(model_, srbm_, options_, condition);
    const PlanCheck check = CheckPlan(model_, srbm_, options_, condition, out->plan);
    out->first_contact_knot = check.first_contact_knot;
    out->iterations = 7;
    out->warm_started = warm != nullptr;
    out->ok = !fail_;
    out->status = fail_ ? SolveStatus::kFailed : SolveStatus::kConverged;
    out->message = fail_ ? "scripted failure" : "scripted guess";
  }
  std::atomic<int> calls_{0}, warm_calls_{0};

 private:
  plant::RobotModel model_;
  plant::SrbmParams srbm_;
  LandingNlpOptions options_;
  double delay_s_;
  bool fail_;
};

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

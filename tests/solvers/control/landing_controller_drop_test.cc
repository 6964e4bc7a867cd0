// The landing controller with the real Ipopt plan source in an ODE drop (toolkit/sim), a
// minimal closed loop written here (the full harness is `landkit drop`, analyses/): 1 kHz world,
// controller at 500 Hz, the motor-board PD evaluated every physics step on the latest encoders.
// Checks the touchdown detector against the world's contacts, the phase sequence and that the
// robot ends upright off its trunk. Prints the numbers (detection delay, solves, final state).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "plant/leg_kinematics.h"
#include "plant/robot_loader.h"
#include "solvers/control/landing_controller.h"
#include "tests/solvers/control/controller_test_util.h"
#include "toolkit/sim/ode_world.h"

namespace landkit::solvers {
namespace {

struct DropResult {
  double t_world_contact = -1.0;
  double t_detected = -1.0;
  std::vector<LandingPhase> phases;
  std::vector<ControllerEvent> events;
  double min_trunk_clearance = 1e9;
  bool trunk_contact = false;
  bool finite = true;
  Eigen::Vector3d final_rpy = Eigen::Vector3d::Zero();
  double final_z = 0.0;
  double wall_time = 0.0;
  double sim_time = 0.0;
  std::vector<double> tick_airborne, tick_stance;  // Tick() compute times, s
};

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(p * (v.size() - 1))];
}

DropResult Drop(const plant::RobotModel& model, const LandingControllerConfig& cfg,
                double foot_height, double roll, double duration) {
  sim::OdeWorld world(model);
  sim::InitialState init;
  for (int leg = 0; leg < plant::kNumLegs; ++leg) init.q.segment<3>(3 * leg) << 0.0, -0.8, 1.6;
  init.rpy = Eigen::Vector3d(roll, 0.0, 0.0);
  const Eigen::Matrix3d r = plant::RotationFromEulerZYX<double>(init.rpy);
  double lowest = 0.0;
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    const Eigen::Vector3d q = init.q.segment<3>(3 * leg);
    lowest = std::min(lowest, (r * plant::FootPositionInBody<double>(model.legs, leg, q)).z());
  }
  init.p_W = Eigen::Vector3d(0.0, 0.0, foot_height - lowest + model.contact.foot_radius);
  world.Reset(init);
  // Plans released 0.1 s after their request in simulated time (the test channel waits for the
  // solve when it is due; the full harness holds the simulation instead, analyses/plan_latency.h).
  LandingController ctrl(model, cfg.controller,
                         testing::FixedLatency(std::make_unique<IpoptPlanSource>(model, cfg.planner),
                                               0.1, cfg.controller.worker));
  const int divider = std::max(
      1, static_cast<int>(std::lround(cfg.controller.ControlPeriod() / world.TimeStep())));
  DropResult res;
  plant::ControllerInput in = world.Sense();
  ctrl.Reset(in);
  plant::JointCommand cmd;
  LandingPhase last = ctrl.Phase();
  res.phases.push_back(last);
  const auto w0 = std::chrono::steady_clock::now();
  const int steps = static_cast<int>(duration / world.TimeStep());
  for (int i = 0; i < steps; ++i) {
    if (i % divider == 0) {
      in = world.Sense();
      const plant::ControllerOutput out = ctrl.Tick(in);
      cmd = out.command;
      (ctrl.Phase() == LandingPhase::kAirborne ? res.tick_airborne : res.tick_stance)
          .push_back(out.compute_time);
      if (ctrl.Phase() != last) {
        last = ctrl.Phase();
        res.phases.push_back(last);
      }
      if (res.t_detected < 0.0 && ctrl.TouchdownTime() >= 0.0) res.t_detected = in.t;
    }
    const sim::WorldState& s = world.State();
    const plant::JointVector tau = plant::EvaluateJointCommand(cmd, s.q, s.qd);
    res.finite = res.finite && tau.allFinite();
    if (world.Step(tau) != sim::StepStatus::kOk) {
      res.finite = false;
      break;
    }
    const sim::ContactReport& c = world.Contacts();
    for (int leg = 0; leg < plant::kNumLegs; ++leg) {
      if (res.t_world_contact < 0.0 && c.foot_contact[leg]) res.t_world_contact = world.Time();
    }
    res.trunk_contact = res.trunk_contact || c.trunk_contact;
    res.min_trunk_clearance = std::min(res.min_trunk_clearance, world.State().trunk_clearance);
  }
  res.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  res.sim_time = world.Time();
  res.final_rpy = world.State().body.rpy;
  res.final_z = world.State().body.p_W.z();
  ctrl.DrainEvents(&res.events);
  return res;
}

void Print(const char* name, const DropResult& r) {
  std::printf("%s: world contact %.3f s, detected %.3f s (delay %.1f ms), final z %.3f m, "
              "roll %.3f pitch %.3f rad, min trunk clearance %.3f m, real-time factor %.1f\n",
              name, r.t_world_contact, r.t_detected, 1e3 * (r.t_detected - r.t_world_contact),
              r.final_z, r.final_rpy.x(), r.final_rpy.y(), r.min_trunk_clearance,
              r.sim_time / r.wall_time);
  std::printf("  Tick() airborne median %.1f us p99 %.1f us; stance/final/fallback median %.1f us "
              "p99 %.1f us\n",
              1e6 * Percentile(r.tick_airborne, 0.5), 1e6 * Percentile(r.tick_airborne, 0.99),
              1e6 * Percentile(r.tick_stance, 0.5), 1e6 * Percentile(r.tick_stance, 0.99));
  for (const ControllerEvent& e : r.events) {
    if (e.type == ControllerEventType::kPlanReleased) {
      std::printf("  plan %d requested %.3f released %.3f: %s, %d it, %.3f s wall, used %d (%s)\n",
                  e.request_id, e.t_request, e.t, SolveStatusName(e.status), e.iterations,
                  e.solve_wall_time, e.plan_used ? 1 : 0, e.message);
    } else if (e.type == ControllerEventType::kPhaseChange) {
      std::printf("  %.3f phase %s -> %s (%s)\n", e.t, LandingPhaseName(e.from),
                  LandingPhaseName(e.to), e.message);
    } else if (e.type == ControllerEventType::kTouchdown) {
      std::printf("  %.3f touchdown leg %d (%s)\n", e.t, e.leg, e.message);
    } else if (e.type == ControllerEventType::kWbcFailure) {
      std::printf("  %.3f wbc failure (%s)\n", e.t, e.message);
    }
  }
}

TEST(LandingControllerDrop, LevelHalfMeterDropLandsThroughStanceAndFinal) {
  const plant::RobotModel model =
      plant::LoadRobotModel(LANDKIT_SOURCE_DIR "/data/robots/mini_cheetah");
  const LandingControllerConfig cfg =
      LoadLandingControllerConfig(LANDKIT_SOURCE_DIR "/data/controllers/landing.yaml");
  const DropResult r = Drop(model, cfg, 0.5, 0.0, 1.6);
  Print("0.5 m level", r);
  ASSERT_TRUE(r.finite);
  ASSERT_GT(r.t_world_contact, 0.0);
  ASSERT_GT(r.t_detected, 0.0) << "touchdown never detected";
  EXPECT_GE(r.t_detected, r.t_world_contact - 1e-9) << "detected before any foot touched";
  EXPECT_LT(r.t_detected - r.t_world_contact, 0.015);
  ASSERT_GE(r.phases.size(), 3u);
  EXPECT_EQ(r.phases[1], LandingPhase::kStance);
  EXPECT_EQ(r.phases.back(), LandingPhase::kFinal);
  EXPECT_FALSE(r.trunk_contact);
  EXPECT_LT(std::abs(r.final_rpy.x()), 0.1);
  EXPECT_LT(std::abs(r.final_rpy.y()), 0.1);
  EXPECT_GT(r.final_z, 0.15);
}

TEST(LandingControllerDrop, OneMeterDropWithRollAtOneKilohertz) {
  const plant::RobotModel model =
      plant::LoadRobotModel(LANDKIT_SOURCE_DIR "/data/robots/mini_cheetah");
  LandingControllerConfig cfg =
      LoadLandingControllerConfig(LANDKIT_SOURCE_DIR "/data/controllers/landing.yaml");
  cfg.controller.control_rate = 1000.0;
  const DropResult r = Drop(model, cfg, 1.0, 0.3, 1.8);
  Print("1 m, roll 0.3 rad, 1 kHz control", r);
  ASSERT_TRUE(r.finite);
  ASSERT_GT(r.t_detected, 0.0) << "touchdown never detected";
  EXPECT_GE(r.t_detected, r.t_world_contact - 1e-9);
  EXPECT_LT(r.t_detected - r.t_world_contact, 0.015);
  ASSERT_GE(r.phases.size(), 3u);
  EXPECT_EQ(r.phases[1], LandingPhase::kStance);
  EXPECT_EQ(r.phases.back(), LandingPhase::kFinal);
  EXPECT_FALSE(r.trunk_contact);
  // Lands (the PD baseline flips at this roll) and ends level: within the outcome classifier's
  // at-rest tilt bound of 0.1 rad (measured: |roll|, |pitch| < 0.005 rad).
  EXPECT_LT(std::abs(r.final_rpy.x()), 0.1);
  EXPECT_LT(std::abs(r.final_rpy.y()), 0.1);
}

// Every solve fails. With no_plan_action fallback_pd the controller holds the PD landing pose;
// with the default (stand) it lands plan-free: final phase straight from airborne, one
// no_plan_landing event, the trunk off the ground and level at the end.
TEST(LandingControllerDrop, InjectedFailureFallsBackAndStaysFinite) {
  const plant::RobotModel model =
      plant::LoadRobotModel(LANDKIT_SOURCE_DIR "/data/robots/mini_cheetah");
  LandingControllerConfig cfg =
      LoadLandingControllerConfig(LANDKIT_SOURCE_DIR "/data/controllers/landing.yaml");
  cfg.controller.worker.inject_failure_after = 0;
  cfg.controller.no_plan_action = NoPlanAction::kFallbackPd;
  const DropResult r = Drop(model, cfg, 0.5, 0.0, 1.0);
  Print("0.5 m level, injected failure, fallback_pd", r);
  ASSERT_TRUE(r.finite);
  ASSERT_GE(r.phases.size(), 2u);
  EXPECT_EQ(r.phases[1], LandingPhase::kFallback);
  EXPECT_EQ(r.phases.back(), LandingPhase::kFallback);

  cfg.controller.no_plan_action = NoPlanAction::kStand;
  const DropResult s = Drop(model, cfg, 0.5, 0.0, 1.6);
  Print("0.5 m level, injected failure, plan-free landing", s);
  ASSERT_TRUE(s.finite);
  ASSERT_GE(s.phases.size(), 2u);
  EXPECT_EQ(s.phases[1], LandingPhase::kFinal);
  EXPECT_EQ(s.phases.back(), LandingPhase::kFinal);
  int landings = 0;
  for (const ControllerEvent& e : s.events)
    landings += e.type == ControllerEventType::kNoPlanLanding ? 1 : 0;
  EXPECT_EQ(landings, 1);
  EXPECT_FALSE(s.trunk_contact);
  EXPECT_LT(std::abs(s.final_rpy.x()), 0.1);
  EXPECT_LT(std::abs(s.final_rpy.y()), 0.1);
}

// Commanded leg motion in flight must not look like a touchdown. Released from 2 m with the legs
// folded, an airborne profile far faster than the default (30 rad/s, 3000 rad/s^2) swings them
// hard toward the crouch and
// then to each plan's pose (scripted plans, 0.1 s latency). The paper's joint-velocity rule
// fires in the air; the momentum observer fires only at the world's first foot contact, within
// one control tick. Stops 20 ms after the first contact.
TEST(LandingControllerDrop, MomentumObserverIsNotFooledByCommandedLegMotion) {
  const plant::RobotModel model =
      plant::LoadRobotModel(LANDKIT_SOURCE_DIR "/data/robots/mini_cheetah");
  struct Run {
    double t_contact = -1.0, t_detected = -1.0;
  };
  auto run = [&](TouchdownDetection mode) {
    LandingControllerOptions o;
    o.touchdown_detection = mode;
    o.target_max_velocity = 30.0;
    o.target_max_acceleration = 3000.0;
    LandingController ctrl(model, o,
                           testing::FixedLatency(std::make_unique<testing::GuessSource>(model)));
    sim::OdeWorld world(model);
    sim::InitialState init;
    for (int leg = 0; leg < plant::kNumLegs; ++leg) init.q.segment<3>(3 * leg) << 0.0, -1.45, 2.65;
    double lowest = 0.0;
    for (int leg = 0; leg < plant::kNumLegs; ++leg)
      lowest = std::min(lowest, plant::FootPositionInBody<double>(
                                    model.legs, leg, init.q.segment<3>(3 * leg)).z());
    init.p_W = Eigen::Vector3d(0.0, 0.0, 2.0 - lowest + model.contact.foot_radius);
    world.Reset(init);
    Run r;
    plant::JointCommand cmd;
    ctrl.Reset(world.Sense());
    for (int i = 0; i < 3000; ++i) {
      if (i % 2 == 0) {
        const plant::ControllerInput in = world.Sense();
        cmd = ctrl.Tick(in).command;
        if (r.t_detected < 0.0 && ctrl.TouchdownTime() >= 0.0) r.t_detected = in.t;
      }
      const sim::WorldState& s = world.State();
      if (world.Step(plant::EvaluateJointCommand(cmd, s.q, s.qd)) != sim::StepStatus::kOk) break;
      for (int leg = 0; leg < plant::kNumLegs; ++leg)
        if (r.t_contact < 0.0 && world.Contacts().foot_contact[leg]) r.t_contact = world.Time();
      if (r.t_contact > 0.0 && world.Time() > r.t_contact + 0.02) break;
    }
    return r;
  };
  const Run qd = run(TouchdownDetection::kJointVelocity);
  const Run mo = run(TouchdownDetection::kMomentum);
  std::printf("2 m, folded legs, fast profile: world contact %.3f s; joint-velocity rule %.3f s, "
              "momentum observer %.3f s\n",
              mo.t_contact, qd.t_detected, mo.t_detected);
  ASSERT_GT(mo.t_contact, 0.5);
  EXPECT_LT(qd.t_detected, qd.t_contact - 0.1) << "the baseline rule was expected to fire in the air";
  ASSERT_GT(mo.t_detected, 0.0);
  EXPECT_GE(mo.t_detected, mo.t_contact - 1e-9) << "momentum observer fired in the air";
  EXPECT_LE(mo.t_detected - mo.t_contact, 0.004 + 1e-9);
}

}  // namespace
}  // namespace landkit::solvers

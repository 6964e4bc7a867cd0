// LandingController and PlanWorker: plan interpolation, a tick that never waits for a solve,
// cancelled solves, timeouts, failure injection and fallback, touchdown detection, bounded output
// for random inputs. Plans come from scripted sources (tests/solvers/control/controller_test_util.h), not
// Ipopt; tests of the controller's timing logic use the fixed-latency test channel there.
#include <gtest/gtest.h>

#include <algorithm>

#include <chrono>
#include <cmath>
#include <thread>
#include <limits>
#include <random>
#include <vector>

#include "plant/flight_swing.h"
#include "plant/leg_kinematics.h"
#include "plant/rotation.h"
#include "toolkit/common/error.h"
#include "tests/solvers/control/controller_test_util.h"

namespace landkit::solvers {
namespace {

using testing::ControllerTestModel;
using testing::FallingInput;
using testing::FixedLatency;
using testing::GuessSource;

LandingPlan RandomPlan(int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  LandingPlan p = MakePlanBuffer(n);
  double t = 0.0;
  for (int k = 0; k < n; ++k) {
    p.t[k] = t;
    t += 0.01 + 0.1 * (u(rng) + 1.0);
  }
  for (int i = 0; i < p.x.size(); ++i) p.x.data()[i] = u(rng);
  for (int i = 0; i < p.c.size(); ++i) p.c.data()[i] = u(rng);
  for (int i = 0; i < p.f.size(); ++i) p.f.data()[i] = 100.0 * u(rng);
  for (int i = 0; i < p.q.size(); ++i) p.q.data()[i] = u(rng);
  return p;
}

TEST(SamplePlan, KnotTimesReturnKnotValues) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const LandingPlan p = RandomPlan(21, rng);
    PlanSample s;
    for (int k = 0; k < 21; ++k) {
      SamplePlan(p, p.t[k], &s);
      EXPECT_LT((s.p - p.x.col(k).segment<3>(0)).norm(), 1e-12) << "knot " << k;
      EXPECT_LT((s.rpy - p.x.col(k).segment<3>(3)).norm(), 1e-12);
      EXPECT_LT((s.omega_B - p.x.col(k).segment<3>(6)).norm(), 1e-12);
      EXPECT_LT((s.v - p.x.col(k).segment<3>(9)).norm(), 1e-12);
      const int ki = std::min(k, 19);  // inputs live on the 20 intervals
      for (int leg = 0; leg < 4; ++leg) {
        EXPECT_LT((s.force[leg] - p.f.col(ki).segment<3>(3 * leg)).norm(), 1e-12);
        EXPECT_LT((s.foot[leg] - p.c.col(ki).segment<3>(3 * leg)).norm(), 1e-12);
      }
      EXPECT_LT((s.q - p.q.col(ki)).norm(), 1e-12);
    }
  }
}

TEST(SamplePlan, LinearBetweenKnotsHeldInputsAndClamped) {
  std::mt19937_64 rng(12);
  const LandingPlan p = RandomPlan(6, rng);
  PlanSample s;
  const int k = 2;
  const double dt = p.t[k + 1] - p.t[k];
  SamplePlan(p, p.t[k] + 0.25 * dt, &s);
  EXPECT_EQ(s.interval, k);
  EXPECT_NEAR(s.s, 0.25, 1e-12);
  const Eigen::Vector3d p_expect =
      0.75 * p.x.col(k).segment<3>(0) + 0.25 * p.x.col(k + 1).segment<3>(0);
  EXPECT_LT((s.p - p_expect).norm(), 1e-12);
  EXPECT_LT((s.force[1] - p.f.col(k).segment<3>(3)).norm(), 1e-12);  // held over the interval
  const Eigen::Vector3d a_expect =
      (p.x.col(k + 1).segment<3>(9) - p.x.col(k).segment<3>(9)) / dt;
  EXPECT_LT((s.a - a_expect).norm(), 1e-9);
  SamplePlan(p, -5.0, &s);
  EXPECT_LT((s.p - p.x.col(0).segment<3>(0)).norm(), 1e-12);
  SamplePlan(p, 1e9, &s);
  EXPECT_LT((s.p - p.x.col(5).segment<3>(0)).norm(), 1e-12);
  SamplePlan(p, std::numeric_limits<double>::quiet_NaN(), &s);
  EXPECT_TRUE(s.p.allFinite());
}

TEST(PlanSampleToWbcCommand, YawAlignmentIsARigidPlacement) {
  std::mt19937_64 rng(13);
  const LandingPlan p = RandomPlan(5, rng);
  PlanSample s;
  SamplePlan(p, p.t[1], &s);
  PlanAlignment a;
  a.yaw = 0.7;
  a.offset = Eigen::Vector3d(0.3, -0.2, 0.05);
  WbcCommand c;
  PlanSampleToWbcCommand(s, a, &c);
  const Eigen::Matrix3d rz = plant::RotZ<double>(0.7);
  EXPECT_LT((c.R_WB - rz * plant::RotationFromEulerZYX<double>(s.rpy)).norm(), 1e-12);
  EXPECT_LT((c.p_W - (rz * s.p + a.offset)).norm(), 1e-12);
  // Distances between body and feet are preserved; forces keep their magnitude.
  for (int leg = 0; leg < 4; ++leg) {
    EXPECT_NEAR((c.p_W_foot[leg] - c.p_W).norm(), (s.foot[leg] - s.p).norm(), 1e-12);
    EXPECT_NEAR(c.f_plan_W[leg].norm(), s.force[leg].norm(), 1e-9);
    EXPECT_NEAR(c.f_plan_W[leg].z(), s.force[leg].z(), 1e-9);
  }
  EXPECT_LT((c.omega_W - c.R_WB * s.omega_B).norm(), 1e-12);
}

LandingControllerOptions FastOptions() { return LandingControllerOptions(); }

// A controller whose plans arrive `latency` after the request (test channel).
std::unique_ptr<LandingController> Fixed(const plant::RobotModel& model,
                                         const LandingControllerOptions& o,
                                         std::unique_ptr<PlanSource> source,
                                         double latency = 0.1) {
  return std::make_unique<LandingController>(model, o,
                                             FixedLatency(std::move(source), latency, o.worker));
}

std::vector<ControllerEvent> Events(LandingController& c) {
  std::vector<ControllerEvent> ev;
  c.DrainEvents(&ev);
  return ev;
}

// Ticks a falling robot (the input's time only advances) until t_end.
void TickFalling(LandingController& c, double t_begin, double t_end, double period) {
  for (double t = t_begin; t < t_end - 1e-12; t += period) {
    const plant::ControllerOutput out = c.Tick(FallingInput(t));
    ASSERT_NE(out.status, plant::ControllerStatus::kFault) << out.message;
  }
}

TEST(LandingController, FixedLatencyPlanNeverUsedEarly) {
  const plant::RobotModel model = ControllerTestModel();
  for (double rate : {500.0, 1000.0}) {
    // The source takes 40 ms of real time: the release must still wait for simulated 100 ms.
    for (double source_delay : {0.0, 0.04}) {
      LandingControllerOptions o = FastOptions();
      o.control_rate = rate;
      o.touchdown_arm_time = 10.0;  // no touchdown in this test
      auto cp = Fixed(model, o, std::make_unique<GuessSource>(model, source_delay));
  LandingController& c = *cp;
      c.Reset(FallingInput(0.0));
      TickFalling(c, 0.0, 0.55, 1.0 / rate);
      int released = 0, requests = 0;
      for (const ControllerEvent& e : Events(c)) {
        if (e.type == ControllerEventType::kPlanRequest) ++requests;
        if (e.type != ControllerEventType::kPlanReleased) continue;
        ++released;
        EXPECT_GE(e.t, e.t_request + 0.1 - 1e-9) << "released early, rate " << rate;
        EXPECT_LT(e.t, e.t_request + 0.1 + 1.0 / rate + 1e-9) << "released late";
        EXPECT_TRUE(e.plan_used);
      }
      EXPECT_EQ(released, 5) << "rate " << rate;  // requests at 0, 0.1, ..., 0.5
      EXPECT_EQ(requests, 6);
      EXPECT_TRUE(c.HasPlan());
    }
  }
}

// predict_touchdown: the request is for the ballistic touchdown state of the lowest foot, and a
// steady fall (the test input does not change) is planned once; a changed estimate (here a
// sideways push) re-plans.
TEST(LandingController, PredictedTouchdownRequestsOnceForASteadyFall) {
  const plant::RobotModel model = ControllerTestModel();
  LandingControllerOptions o = FastOptions();
  o.touchdown_arm_time = 10.0;
  o.predict_touchdown = true;
  auto cp = Fixed(model, o, std::make_unique<GuessSource>(model, 0.0));
  LandingController& c = *cp;
  c.Reset(FallingInput(0.0));
  TickFalling(c, 0.0, 0.55, 0.002);
  std::vector<ControllerEvent> requests;
  for (const ControllerEvent& e : Events(c))
    if (e.type == ControllerEventType::kPlanRequest) requests.push_back(e);
  ASSERT_EQ(requests.size(), 1u);
  const plant::ControllerInput in = FallingInput(0.0);
  double h = 1e9;
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    const Eigen::Vector3d q = in.q.segment<3>(3 * leg);
    h = std::min(h, in.body.p_W.z() + plant::FootPositionInBody<double>(model.legs, leg, q).z() -
                        model.contact.foot_radius);
  }
  const double vz = in.body.v_W.z();
  EXPECT_NEAR(requests[0].v_W.z(), -std::sqrt(vz * vz + 2.0 * model.gravity * h), 1e-9);
  EXPECT_NEAR(requests[0].rpy.norm(), 0.0, 1e-12);
  // A lateral push: the prediction moved by more than the tolerance, a new request follows.
  for (double t = 0.55; t < 0.8; t += 0.002) {
    plant::ControllerInput pushed = FallingInput(t);
    pushed.body.v_W.x() = 0.5;
    c.Tick(pushed);
  }
  int more = 0;
  for (const ControllerEvent& e : Events(c)) more += e.type == ControllerEventType::kPlanRequest;
  EXPECT_EQ(more, 1);
}

// predict_leg_swing: a rolled release in the crouch. Before a plan exists the legs are expected
// to swing to the crouch with the ab/ad joints turned against the roll (feet toward the world
// vertical); in flight that rolls the trunk further (plant/flight_swing.h), so the request's roll
// is larger than the measured one, and it is the fixed point of that swing. Off: the measured roll.
TEST(LandingController, PredictedLegSwingRollsTheRequestFurther) {
  const plant::RobotModel model = ControllerTestModel();
  plant::ControllerInput in = FallingInput(0.0);
  in.body.rpy = Eigen::Vector3d(0.3, 0.0, 0.0);
  in.body.R_WB = plant::RotationFromEulerZYX<double>(in.body.rpy);
  auto first_request = [&](bool predict) {
    LandingControllerOptions o = FastOptions();
    o.touchdown_arm_time = 10.0;
    o.predict_leg_swing = predict;
    auto cp = Fixed(model, o, std::make_unique<GuessSource>(model, 0.0));
    cp->Reset(in);
    cp->Tick(in);
    for (const ControllerEvent& e : Events(*cp))
      if (e.type == ControllerEventType::kPlanRequest) return e;
    ADD_FAILURE() << "no request";
    return ControllerEvent{};
  };
  const ControllerEvent off = first_request(false);
  EXPECT_NEAR(off.rpy.x(), 0.3, 1e-12);
  const ControllerEvent on = first_request(true);
  EXPECT_GT(on.rpy.x(), 0.3 + 0.05);
  EXPECT_LT(on.rpy.x(), 0.3 + 0.6);
  EXPECT_LT(std::abs(on.rpy.y()), 0.02);
  // Fixed point: the swing to the pose chosen for the predicted roll gives that roll.
  plant::JointVector goal = in.q;
  for (int leg = 0; leg < plant::kNumLegs; ++leg) goal(3 * leg) -= on.rpy.x();
  plant::RobotData data(model);
  const Eigen::Vector3d rpy = plant::EulerZYXFromRotation(
      in.body.R_WB * plant::FlightSwingRotation(model, data, in.q, goal));
  EXPECT_NEAR(rpy.x(), on.rpy.x(), 0.02);
}

// skip_late_replans: close to the ground (predicted touchdown sooner than the 100 ms latency)
// and with a plan in use, no re-plan is requested; with the option off, requests go on.
TEST(LandingController, NoReplanThatWouldArriveAfterThePredictedTouchdown) {
  const plant::RobotModel model = ControllerTestModel();
  for (bool skip : {true, false}) {
    LandingControllerOptions o = FastOptions();
    o.touchdown_arm_time = 10.0;
    o.skip_late_replans = skip;
    auto cp = Fixed(model, o, std::make_unique<GuessSource>(model, 0.0));
  LandingController& c = *cp;
    c.Reset(FallingInput(0.0));
    TickFalling(c, 0.0, 0.15, 0.002);  // first plan released at 0.1 s, a re-plan requested
    ASSERT_TRUE(c.HasPlan());
    Events(c);
    for (double t = 0.15; t < 0.45; t += 0.002) {
      plant::ControllerInput low = FallingInput(t);
      low.body.p_W.z() = 0.5;  // lowest foot ~0.2 m up at 3 m/s: touchdown in < 0.1 s
      c.Tick(low);
    }
    int requests = 0;
    for (const ControllerEvent& e : Events(c)) requests += e.type == ControllerEventType::kPlanRequest;
    if (skip) {
      EXPECT_EQ(requests, 0);
    } else {
      EXPECT_GE(requests, 2);
    }
  }
}

TEST(LandingController, FixedLatencyRunIsReproducible) {
  const plant::RobotModel model = ControllerTestModel();
  std::vector<std::vector<double>> runs;
  for (int run = 0; run < 2; ++run) {
    LandingControllerOptions o = FastOptions();
    o.touchdown_arm_time = 10.0;
    // A different real solve time per run must not change anything in simulated time.
    auto cp = Fixed(model, o, std::make_unique<GuessSource>(model, run == 0 ? 0.0 : 0.03));
  LandingController& c = *cp;
    c.Reset(FallingInput(0.0));
    std::vector<double> trace;
    for (int i = 0; i < 200; ++i) {
      plant::ControllerInput in = FallingInput(0.002 * i);
      in.body.v_W.z() = -3.0 - 9.81 * in.t;
      const plant::ControllerOutput out = c.Tick(in);
      for (int j = 0; j < 12; ++j) trace.push_back(out.command.q_des(j));
    }
    for (const ControllerEvent& e : Events(c)) {
      trace.push_back(static_cast<double>(e.type));
      trace.push_back(e.t);
    }
    runs.push_back(trace);
  }
  EXPECT_EQ(runs[0], runs[1]);
}

// The library channel releases an answer at the first poll after its solve finished and never
// waits: with a solver that sleeps 0.3 s, every poll returns at once.
TEST(PlanWorker, PollNeverWaitsAndReleasesWhenTheSolveFinished) {
  const plant::RobotModel model = ControllerTestModel();
  PlanWorker w(std::make_unique<GuessSource>(model, 0.3), PlanWorkerOptions{});
  PlanResponse r;
  r.result.plan = MakePlanBuffer(w.NumKnots());
  const int id = w.Request(1.0, FallCondition{});
  double worst = 0.0;
  for (int i = 0; i < 50; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_FALSE(w.Poll(1.0 + 0.002 * i, &r)) << "released before the solve could finish";
    worst = std::max(worst, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  EXPECT_LT(worst, 0.01) << "Poll waited";
  ASSERT_TRUE(w.WaitForCompletion(std::numeric_limits<double>::infinity()));
  // Poll only try-locks: right after the completion the worker thread may still hold the lock
  // for a moment (seen under ThreadSanitizer), and then the answer comes at one of the next
  // polls, released at that poll's time.
  bool released = false;
  double t_poll = 2.0;
  for (int i = 0; i < 1000 && !released; ++i) {
    t_poll = 2.0 + 0.001 * i;
    released = w.Poll(t_poll, &r);
    if (!released) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_TRUE(released);
  EXPECT_EQ(r.request_id, id);
  EXPECT_DOUBLE_EQ(r.t_request, 1.0);
  EXPECT_DOUBLE_EQ(r.t_release, t_poll);
  EXPECT_TRUE(r.result.ok);
  EXPECT_GE(r.solve_wall_time, 0.3);
  EXPECT_LT(r.solve_cpu_time, 0.5 * r.solve_wall_time) << "a sleeping solver uses little CPU";
  EXPECT_FALSE(w.Outstanding());
  EXPECT_FALSE(w.Poll(3.0, &r));  // released once
}

TEST(PlanWorker, WarmPlanComesFromTheLastReleasedPlan) {
  const plant::RobotModel model = ControllerTestModel();
  auto source = std::make_unique<GuessSource>(model);
  GuessSource* src = source.get();
  PlanWorker w(std::move(source), PlanWorkerOptions{});
  PlanResponse r;
  r.result.plan = MakePlanBuffer(w.NumKnots());
  const double inf = std::numeric_limits<double>::infinity();
  w.Request(0.0, FallCondition{});
  ASSERT_TRUE(w.WaitForCompletion(inf));
  ASSERT_TRUE(w.PollLocked(0.1, &r));
  EXPECT_FALSE(r.result.warm_started);
  w.Request(0.1, FallCondition{});
  ASSERT_TRUE(w.WaitForCompletion(inf));
  ASSERT_TRUE(w.PollLocked(0.2, &r));
  EXPECT_TRUE(r.result.warm_started);
  EXPECT_EQ(src->warm_calls_.load(), 1);
  w.Reset();
  w.Request(0.0, FallCondition{});
  ASSERT_TRUE(w.WaitForCompletion(inf));
  ASSERT_TRUE(w.PollLocked(0.1, &r));
  EXPECT_FALSE(r.result.warm_started) << "Reset must forget the warm plan";
}

// An abandoned request and a superseded one stop their running solve through the cancel flag
// (the source sleeps 5 s in 1 ms slices unless cancelled).
TEST(PlanWorker, AbandonedAndSupersededSolvesAreCancelled) {
  const plant::RobotModel model = ControllerTestModel();
  auto source = std::make_unique<GuessSource>(model, 5.0);
  GuessSource* src = source.get();
  PlanWorker w(std::move(source), PlanWorkerOptions{});
  auto wait_solves = [&](int n) {
    const auto t0 = std::chrono::steady_clock::now();
    while (w.SolvesCompleted() < n &&
           std::chrono::steady_clock::now() - t0 < std::chrono::seconds(2))
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  w.Request(0.0, FallCondition{});
  while (src->calls_.load() < 1) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  w.Abandon();
  EXPECT_LT(wait_solves(1), 1.0) << "the abandoned solve ran on";
  EXPECT_EQ(w.SolvesCancelled(), 1);
  w.Request(1.0, FallCondition{});
  while (src->calls_.load() < 2) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  w.Request(1.1, FallCondition{});  // supersedes the running one
  EXPECT_LT(wait_solves(2), 1.0) << "the superseded solve ran on";
  EXPECT_EQ(w.SolvesCancelled(), 2);
  while (src->calls_.load() < 3) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_EQ(src->cancelled_.load(), 2);
  EXPECT_TRUE(w.Outstanding());  // the newest request is being solved, not cancelled
}

// The controller's real-time contract: with the library channel and a solver that sleeps
// 0.4 s, no tick waits (each tick's wall time stays far below the solve time), the plan is
// used once it has arrived, and its release event carries the solve's wall time.
TEST(LandingController, TickNeverBlocksWithASleepingSolver) {
  const plant::RobotModel model = ControllerTestModel();
  LandingControllerOptions o = FastOptions();
  o.touchdown_arm_time = 10.0;
  o.request_timeout = 5.0;
  LandingController c(model, o, std::make_unique<GuessSource>(model, 0.4));
  c.Reset(FallingInput(0.0));
  double worst = 0.0;
  for (int i = 0; i < 100; ++i) {  // 0.2 s of simulated time, as fast as the ticks go
    const auto t0 = std::chrono::steady_clock::now();
    c.Tick(FallingInput(0.002 * i));
    worst = std::max(worst, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  EXPECT_LT(worst, 0.02) << "a tick waited for the solve";
  EXPECT_FALSE(c.HasPlan());
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  c.Tick(FallingInput(0.2));
  EXPECT_TRUE(c.HasPlan());
  bool released = false;
  for (const ControllerEvent& e : Events(c)) {
    if (e.type != ControllerEventType::kPlanReleased) continue;
    released = true;
    EXPECT_GE(e.solve_wall_time, 0.4);
    EXPECT_TRUE(e.plan_used);
  }
  EXPECT_TRUE(released);
}

TEST(LandingController, UnansweredRequestIsRestartedAfterTimeout) {
  const plant::RobotModel model = ControllerTestModel();
  LandingControllerOptions o = FastOptions();
  o.touchdown_arm_time = 10.0;
  // A latency longer than the 0.3 s timeout: never answered in time.
  auto cp = Fixed(model, o, std::make_unique<GuessSource>(model), 0.5);
  LandingController& c = *cp;
  c.Reset(FallingInput(0.0));
  TickFalling(c, 0.0, 0.95, 0.002);
  std::vector<double> abandoned, requested;
  for (const ControllerEvent& e : Events(c)) {
    if (e.type == ControllerEventType::kPlanAbandoned) abandoned.push_back(e.t_request);
    if (e.type == ControllerEventType::kPlanRequest) requested.push_back(e.t);
    EXPECT_NE(e.type, ControllerEventType::kPlanReleased);
  }
  ASSERT_EQ(abandoned.size(), 3u);  // requests at 0, ~0.302, ~0.604 time out
  ASSERT_EQ(requested.size(), 4u);
  for (size_t i = 1; i < requested.size(); ++i) {
    EXPECT_NEAR(requested[i] - requested[i - 1], 0.302, 0.0021);
  }
  EXPECT_FALSE(c.HasPlan());
}

// Feeds a touchdown: the FL leg's knee suddenly moves at 15 rad/s.
plant::ControllerInput SpikeInput(double t) {
  plant::ControllerInput in = FallingInput(t);
  in.qd(5) = 15.0;
  return in;
}

TEST(LandingController, InjectedSolverFailureTakesTheFallbackPath) {
  const plant::RobotModel model = ControllerTestModel();
  LandingControllerOptions o = FastOptions();
  o.worker.inject_failure_after = 0;
  o.no_plan_action = NoPlanAction::kFallbackPd;
  auto source = std::make_unique<GuessSource>(model);
  GuessSource* src = source.get();
  auto cp = Fixed(model, o, std::move(source));
  LandingController& c = *cp;
  c.Reset(FallingInput(0.0));
  TickFalling(c, 0.0, 0.3, 0.002);
  EXPECT_FALSE(c.HasPlan());
  EXPECT_EQ(c.Phase(), LandingPhase::kAirborne);
  const plant::ControllerOutput out = c.Tick(SpikeInput(0.3));
  EXPECT_EQ(c.Phase(), LandingPhase::kFallback);
  EXPECT_EQ(out.status, plant::ControllerStatus::kFallback);
  for (int leg = 0; leg < 4; ++leg) {
    EXPECT_DOUBLE_EQ(out.command.q_des(3 * leg + 1), o.fallback_q[1]);
    EXPECT_DOUBLE_EQ(out.command.kp(3 * leg + 2), o.fallback_kp[2]);
  }
  EXPECT_TRUE(out.command.tau_ff.isZero());
  EXPECT_EQ(src->calls_.load(), 0) << "injected failures must not call the source";
  int failures = 0;
  for (const ControllerEvent& e : Events(c)) {
    if (e.type == ControllerEventType::kPlanReleased) {
      ++failures;
      EXPECT_TRUE(e.injected_failure);
      EXPECT_FALSE(e.plan_ok);
    }
  }
  EXPECT_GE(failures, 2);  // releases at ≈0.1 and ≈0.2 s (0.3 s may fall one tick later)
  // Stays in fallback.
  const plant::ControllerOutput later = c.Tick(FallingInput(0.5));
  EXPECT_EQ(later.status, plant::ControllerStatus::kFallback);
}

TEST(LandingController, ScriptedSourceFailureAlsoFallsBack) {
  const plant::RobotModel model = ControllerTestModel();
  LandingControllerOptions o = FastOptions();
  o.no_plan_action = NoPlanAction::kFallbackPd;
  auto cp = Fixed(model, o, std::make_unique<GuessSource>(model, 0.0, true));
  LandingController& c = *cp;
  c.Reset(FallingInput(0.0));
  TickFalling(c, 0.0, 0.3, 0.002);
  c.Tick(SpikeInput(0.3));
  EXPECT_EQ(c.Phase(), LandingPhase::kFallback);
  EXPECT_TRUE(c.NoPlanAtTouchdown());
}

// roll_compensation: with the trunk rolled 0.2 rad away from the plan's touchdown attitude
// (one plan, requested level), the airborne ab/ad goals move by -gain x 0.2 rad against the
// uncompensated controller's; the hips and knees do not move.
TEST(LandingController, RollCompensationShiftsTheAbAdGoals) {
  const plant::RobotModel model = ControllerTestModel();
  std::array<plant::JointVector, 2> q_des;
  for (int variant = 0; variant < 2; ++variant) {
    LandingControllerOptions o = FastOptions();
    o.touchdown_arm_time = 10.0;  // no touchdown
    o.replan_period = 10.0;       // one plan, requested level
    o.roll_compensation = variant == 0 ? 0.0 : 1.0;
    auto cp = Fixed(model, o, std::make_unique<GuessSource>(model));
    LandingController& c = *cp;
    c.Reset(FallingInput(0.0));
    plant::ControllerOutput out;
    for (double t = 0.0; t < 0.4; t += 0.002) {
      plant::ControllerInput in = FallingInput(t);
      if (t > 0.15) {  // rolled after the plan's request
        in.body.rpy = Eigen::Vector3d(0.2, 0.0, 0.0);
        in.body.R_WB = plant::RotationFromEulerZYX<double>(in.body.rpy);
      }
      out = c.Tick(in);
    }
    ASSERT_TRUE(c.HasPlan());
    ASSERT_EQ(c.Phase(), LandingPhase::kAirborne);
    q_des[variant] = out.command.q_des;
  }
  for (int leg = 0; leg < 4; ++leg) {
    EXPECT_NEAR(q_des[1](3 * leg) - q_des[0](3 * leg), -0.2, 1e-6) << leg;
    EXPECT_NEAR(q_des[1](3 * leg + 1), q_des[0](3 * leg + 1), 1e-12) << leg;
    EXPECT_NEAR(q_des[1](3 * leg + 2), q_des[0](3 * leg + 2), 1e-12) << leg;
  }
}

// The default no-plan action: a touchdown without a plan starts the plan-free landing (kFinal
// without a plan), announced by one kNoPlanLanding event; only the leg detected down is a
// stance leg, the WBC runs (status ok, torques not all zero), and the body reference starts at
// the measured state and decelerates (the fall is stopped, not ignored).
TEST(LandingController, TouchdownWithoutAPlanLandsPlanFree) {
  const plant::RobotModel model = ControllerTestModel();
  LandingControllerOptions o = FastOptions();
  ASSERT_EQ(o.no_plan_action, NoPlanAction::kStand);
  auto cp = Fixed(model, o, std::make_unique<GuessSource>(model, 0.0, true));
  LandingController& c = *cp;
  c.Reset(FallingInput(0.0));
  TickFalling(c, 0.0, 0.3, 0.002);
  const plant::ControllerInput td = SpikeInput(0.3);
  const plant::ControllerOutput out = c.Tick(td);
  EXPECT_EQ(c.Phase(), LandingPhase::kFinal);
  EXPECT_TRUE(c.PlanFreeLanding());
  EXPECT_TRUE(c.NoPlanAtTouchdown());
  EXPECT_FALSE(c.HasPlan());
  EXPECT_EQ(out.status, plant::ControllerStatus::kOk) << out.message;
  EXPECT_FALSE(out.command.tau_ff.isZero());
  for (int leg = 0; leg < 4; ++leg) EXPECT_EQ(c.Stance()[leg], leg == 1) << leg;  // FL spiked
  const WbcCommand& cmd = c.LastWbcCommand();
  EXPECT_NEAR(cmd.v_W.z(), td.body.v_W.z(), 1e-9);
  ASSERT_LT(td.body.v_W.z(), 0.0);
  EXPECT_GT(cmd.a_W.z(), 0.0) << "the reference decelerates the fall";
  int landings = 0;
  for (const ControllerEvent& e : Events(c))
    landings += e.type == ControllerEventType::kNoPlanLanding ? 1 : 0;
  EXPECT_EQ(landings, 1);
  // Later ticks stay in the plan-free landing.
  c.Tick(FallingInput(0.302));
  EXPECT_EQ(c.Phase(), LandingPhase::kFinal);
}

// Reset, 0.3 s of falling at 500 Hz, then the joint-velocity spike of a touchdown.
void FallThenTouchDown(LandingController& c) {
  c.Reset(FallingInput(0.0));
  TickFalling(c, 0.0, 0.3, 0.002);
  c.Tick(SpikeInput(0.3));
}

// A controller with options o and scripted plans (GuessSource; `fail`: every solve fails) that
// has fallen 0.3 s and touched down (FallThenTouchDown).
std::unique_ptr<LandingController> TouchedDown(const plant::RobotModel& model,
                                               const LandingControllerOptions& o,
                                               bool fail = false) {
  auto c = Fixed(model, o, std::make_unique<GuessSource>(model, 0.0, fail));
  FallThenTouchDown(*c);
  return c;
}

// After a touchdown the trunk is rolled 0.4 rad and rolling on at 3 rad/s while the plan is
// level. The split PD feedback wrench then asks a stance foot to pull (f_z < 0), which the
// WBC's QP can only clip; the stance MPC's forces stay inside its friction pyramid with
// f_z >= 0, and it solves without failure.
TEST(LandingController, StanceMpcNeverAsksAFootToPull) {
  const plant::RobotModel model = ControllerTestModel();
  double min_fz[2] = {0.0, 0.0};
  for (int mpc = 0; mpc < 2; ++mpc) {
    LandingControllerOptions o = FastOptions();
    o.stance_mpc = mpc == 1;
    auto cp = TouchedDown(model, o);
    LandingController& c = *cp;
    ASSERT_EQ(c.Phase(), LandingPhase::kStance);
    min_fz[mpc] = std::numeric_limits<double>::infinity();
    int stance_ticks = 0;
    for (int i = 1; i <= 20; ++i) {
      plant::ControllerInput in = FallingInput(0.3 + 0.002 * i);
      in.body.v_W.setZero();
      in.body.R_WB = plant::RotX<double>(0.4);
      in.body.omega_B = Eigen::Vector3d(3.0, 0.0, 0.0);
      const plant::ControllerOutput out = c.Tick(in);
      ASSERT_NE(out.status, plant::ControllerStatus::kFault) << out.message;
      std::array<Eigen::Vector3d, plant::kNumLegs> f;
      if (!c.DesiredForces(&f)) continue;
      for (int leg = 0; leg < plant::kNumLegs; ++leg) {
        if (!c.Stance()[leg]) continue;
        ++stance_ticks;
        min_fz[mpc] = std::min(min_fz[mpc], f[leg].z());
        if (mpc == 1) {
          EXPECT_LE(std::abs(f[leg].x()), o.mpc.mu * f[leg].z() + 1e-9) << leg;
          EXPECT_LE(std::abs(f[leg].y()), o.mpc.mu * f[leg].z() + 1e-9) << leg;
        }
      }
    }
    ASSERT_GT(stance_ticks, 20);
    if (mpc == 1) {
      EXPECT_GE(c.MpcSolves(), 2);
      EXPECT_EQ(c.MpcFailures(), 0);
    } else {
      EXPECT_EQ(c.MpcSolves(), 0);
    }
  }
  EXPECT_LT(min_fz[0], -1.0) << "premise: the split feedback wrench asks a foot to pull";
  EXPECT_GE(min_fz[1], -1e-9);
}

// mpc_impact_time: for that long after a touchdown faster than mpc_impact_min_speed the
// stance forces come from the impact MPC (a horizon whose first steps are 10 ms), then from the
// usual one. With the trunk sinking at 3 m/s the two MPCs ask for different forces inside the
// window; after it, both controllers see the same inputs and run the same MPC, so they ask for
// the same forces. A touchdown slower than the threshold never uses the impact MPC.
TEST(LandingController, ImpactMpcRunsForItsWindowAfterAFastTouchdown) {
  const plant::RobotModel model = ControllerTestModel();
  constexpr double kWindow = 0.04;
  // Runs: 0 impact MPC off, 1 on (threshold 0), 2 on with a threshold above this touchdown.
  std::vector<double> t[3];
  std::vector<std::array<Eigen::Vector3d, plant::kNumLegs>> forces[3];
  std::vector<bool> active[3];
  double td[3] = {0.0, 0.0, 0.0};
  for (int run = 0; run < 3; ++run) {
    LandingControllerOptions o = FastOptions();
    o.stance_mpc = true;
    o.mpc_impact_time = run > 0 ? kWindow : 0.0;
    o.mpc_impact_min_speed = run == 2 ? 20.0 : 0.0;  // the scripted fall lands at ≈ 3 m/s
    o.mpc_impact = o.mpc;
    o.mpc_impact.horizon_steps = 12;
    o.mpc_impact.first_steps = 3;
    o.mpc_impact.first_dt = 0.01;
    auto cp = TouchedDown(model, o);
    LandingController& c = *cp;
    ASSERT_EQ(c.Phase(), LandingPhase::kStance);
    td[run] = c.TouchdownTime();
    for (int i = 1; i <= 50; ++i) {
      plant::ControllerInput in = FallingInput(0.3 + 0.002 * i);
      in.body.v_W = Eigen::Vector3d(0.0, 0.0, -3.0);
      in.body.omega_B.setZero();
      const plant::ControllerOutput out = c.Tick(in);
      ASSERT_NE(out.status, plant::ControllerStatus::kFault) << out.message;
      std::array<Eigen::Vector3d, plant::kNumLegs> f;
      ASSERT_TRUE(c.DesiredForces(&f));
      t[run].push_back(in.t);
      forces[run].push_back(f);
      active[run].push_back(c.MpcImpactActive());
    }
    EXPECT_EQ(c.MpcFailures(), 0);
  }
  ASSERT_EQ(td[0], td[1]);
  ASSERT_EQ(td[0], td[2]);
  auto max_diff = [&](int a, int b, std::size_t i) {
    double d = 0.0;
    for (int leg = 0; leg < plant::kNumLegs; ++leg)
      d = std::max(d, (forces[a][i][leg] - forces[b][i][leg]).norm());
    return d;
  };
  int inside = 0, after = 0;
  for (std::size_t i = 0; i < t[0].size(); ++i) {
    const double since = t[0][i] - td[0];
    EXPECT_FALSE(active[0][i]);
    EXPECT_FALSE(active[2][i]);
    EXPECT_EQ(max_diff(0, 2, i), 0.0) << "t - touchdown " << since;
    EXPECT_EQ(active[1][i], since < kWindow - 1e-9) << "t - touchdown " << since;
    if (since < kWindow - 1e-9) {
      EXPECT_GT(max_diff(0, 1, i), 1.0) << "inside the window, t - touchdown " << since;
      ++inside;
    } else if (since > kWindow + 0.011) {  // after the usual MPC's next solve
      EXPECT_LT(max_diff(0, 1, i), 1e-6) << "after the window, t - touchdown " << since;
      ++after;
    }
  }
  EXPECT_GE(inside, 15);
  EXPECT_GE(after, 20);
}

// stance_reacquire: with the trunk 5 cm above where it touched down, every stance foot is
// more than reacquire_height above the ground estimate, so each becomes a swing leg reaching
// below the ground estimate; back at the touchdown height they are stance legs again. (The
// observer's force rule is switched off here with a huge threshold: the scripted inputs do not
// move as the commanded torques would.)
TEST(LandingController, LiftedStanceLegsReachForTheGround) {
  const plant::RobotModel model = ControllerTestModel();
  LandingControllerOptions o = FastOptions();
  o.stance_reacquire = true;
  o.touchdown_detection = TouchdownDetection::kJointVelocity;
  o.touchdown_force_threshold = 1e9;
  auto cp = Fixed(model, o, std::make_unique<GuessSource>(model, 0.0));
  LandingController& c = *cp;
  FallThenTouchDown(c);
  ASSERT_EQ(c.Phase(), LandingPhase::kStance);
  auto input = [&](double t, double dz) {
    plant::ControllerInput in = FallingInput(t);
    in.body.v_W.setZero();
    in.body.p_W.z() += dz;
    return in;
  };
  // Ticks at the touchdown height until the plan has legs in stance.
  double t = 0.302;
  StanceMask planned{};
  for (; t < 0.5; t += 0.002) {
    c.Tick(input(t, 0.0));
    planned = c.Stance();
    if (std::count(planned.begin(), planned.end(), true) > 0) break;
  }
  ASSERT_GT(std::count(planned.begin(), planned.end(), true), 0);
  const plant::ControllerInput raised = input(t + 0.002, 0.05);
  c.Tick(raised);
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    EXPECT_FALSE(c.Stance()[leg]) << leg;
    if (planned[leg]) {
      // The foot is 5 cm above the ground estimate (the feet at touchdown); the target is 2 cm
      // below that estimate.
      const double foot_z =
          raised.body.p_W.z() +
          (raised.body.R_WB * plant::FootPositionInBody<double>(model.legs, leg,
                                                                raised.q.segment<3>(3 * leg)))
              .z();
      EXPECT_NEAR(c.LastWbcCommand().p_W_foot[leg].z(), foot_z - 0.07, 0.01) << leg;
    }
  }
  c.Tick(input(t + 0.004, 0.0));
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    if (planned[leg]) {
      EXPECT_TRUE(c.Stance()[leg]) << leg;
    }
  }
}

// stand_over_feet: after a plan-free touchdown on the FL foot alone, the stand target's
// horizontal position ends (after the stop and the height ramp) above that foot; without it
// the target stays where the stop ended, above the trunk's touchdown position.
TEST(LandingController, StandTargetMovesOverTheStanceFeet) {
  const plant::RobotModel model = ControllerTestModel();
  Eigen::Vector2d end_xy[2];
  for (int over = 0; over < 2; ++over) {
    LandingControllerOptions o = FastOptions();
    o.stand_over_feet = over == 1;
    auto cp = TouchedDown(model, o, /*fail=*/true);
    LandingController& c = *cp;
    ASSERT_TRUE(c.PlanFreeLanding());
    plant::ControllerInput in;
    for (double t = 0.302; t < 0.3 + o.stop_min_time + o.stand_ramp_time + 0.2; t += 0.002) {
      in = FallingInput(t);
      in.body.v_W.setZero();
      ASSERT_NE(c.Tick(in).status, plant::ControllerStatus::kFault);
    }
    ASSERT_EQ(c.Phase(), LandingPhase::kFinal);
    for (int leg = 0; leg < plant::kNumLegs; ++leg) ASSERT_EQ(c.Stance()[leg], leg == 1) << leg;
    end_xy[over] = c.LastWbcCommand().p_W.head<2>();
    if (over == 1) {
      const Eigen::Vector3d fl =
          in.body.p_W + plant::FootPositionInBody<double>(model.legs, 1, in.q.segment<3>(3));
      EXPECT_NEAR(end_xy[1].x(), fl.x(), 1e-9);
      EXPECT_NEAR(end_xy[1].y(), fl.y(), 1e-9);
      EXPECT_GT(fl.head<2>().norm(), 0.1) << "premise: the foot is not under the trunk";
    }
  }
  EXPECT_NEAR(end_xy[0].norm(), 0.0, 1e-9) << "off: above the trunk's touchdown position";
}

// stance_plan_over_feet: with the stance feet measured away from the plan's feet (the hips
// swung 0.3 rad from the pose the plan assumed), the body reference moves by the mean offset of
// the measured stance feet from the plan's, and only in the horizontal.
TEST(LandingController, PlanBodyPathFollowsTheMeasuredStanceFeet) {
  const plant::RobotModel model = ControllerTestModel();
  WbcCommand cmd[2];
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();
  for (int over = 0; over < 2; ++over) {
    LandingControllerOptions o = FastOptions();
    o.stance_plan_over_feet = over == 1;
    auto cp = TouchedDown(model, o);
    LandingController& c = *cp;
    ASSERT_EQ(c.Phase(), LandingPhase::kStance);
    auto input = [](double t) {
      plant::ControllerInput in = FallingInput(t);
      in.body.v_W.setZero();
      for (int leg = 0; leg < plant::kNumLegs; ++leg) in.q(3 * leg + 1) = -0.5;
      return in;
    };
    double t = 0.302;
    for (; t < 0.5; t += 0.002) {
      c.Tick(input(t));
      if (std::count(c.Stance().begin(), c.Stance().end(), true) > 0) break;
    }
    ASSERT_GT(std::count(c.Stance().begin(), c.Stance().end(), true), 0);
    const plant::ControllerInput in = input(t + 0.002);
    c.Tick(in);
    cmd[over] = c.LastWbcCommand();
    if (over == 0) {
      int n = 0;
      for (int leg = 0; leg < plant::kNumLegs; ++leg) {
        if (!c.Stance()[leg]) continue;
        const Eigen::Vector3d foot =
            in.body.p_W + in.body.R_WB * plant::FootPositionInBody<double>(
                                             model.legs, leg, in.q.segment<3>(3 * leg));
        offset += (foot - cmd[0].p_W_foot[leg]).head<2>();
        ++n;
      }
      offset /= n;
    }
  }
  ASSERT_GT(offset.norm(), 0.01) << "premise: the measured feet are off the plan's";
  EXPECT_NEAR((cmd[1].p_W - cmd[0].p_W).x(), offset.x(), 1e-9);
  EXPECT_NEAR((cmd[1].p_W - cmd[0].p_W).y(), offset.y(), 1e-9);
  EXPECT_NEAR((cmd[1].p_W - cmd[0].p_W).z(), 0.0, 1e-12);
}

// A body estimate whose orientation is not a rotation (a zero matrix, all entries finite) is an
// invalid estimate like a non-finite one: one invalid_estimate event for the streak, no plan
// request, no fault status; the first usable sample requests a plan.
TEST(LandingController, ZeroOrientationIsAnInvalidEstimate) {
  const plant::RobotModel model = ControllerTestModel();
  auto cp = Fixed(model, FastOptions(), std::make_unique<GuessSource>(model));
  LandingController& c = *cp;
  c.Reset(FallingInput(0.0));
  for (int i = 0; i < 20; ++i) {
    plant::ControllerInput in = FallingInput(0.002 * i);
    in.body.R_WB.setZero();
    const plant::ControllerOutput out = c.Tick(in);
    EXPECT_NE(out.status, plant::ControllerStatus::kFault) << i;
    ASSERT_TRUE(out.command.q_des.allFinite() && out.command.tau_ff.allFinite()) << i;
  }
  int invalid = 0, requests = 0;
  for (const ControllerEvent& e : Events(c)) {
    invalid += e.type == ControllerEventType::kInvalidEstimate;
    requests += e.type == ControllerEventType::kPlanRequest;
  }
  EXPECT_EQ(invalid, 1);
  EXPECT_EQ(requests, 0);
  c.Tick(FallingInput(0.04));
  for (const ControllerEvent& e : Events(c)) requests += e.type == ControllerEventType::kPlanRequest;
  EXPECT_EQ(requests, 1);
}

TEST(LandingController, TouchdownDetectedOnJointVelocitySpike) {
  const plant::RobotModel model = ControllerTestModel();
  auto cp = Fixed(model, FastOptions(), std::make_unique<GuessSource>(model));
  LandingController& c = *cp;
  c.Reset(FallingInput(0.0));
  TickFalling(c, 0.0, 0.25, 0.002);
  ASSERT_TRUE(c.HasPlan());
  EXPECT_EQ(c.Phase(), LandingPhase::kAirborne);
  EXPECT_LT(c.TouchdownTime(), 0.0);
  // A rate below the threshold does not trigger.
  plant::ControllerInput small = FallingInput(0.25);
  small.qd(5) = 0.5 * c.options().touchdown_qd_threshold;
  c.Tick(small);
  EXPECT_EQ(c.Phase(), LandingPhase::kAirborne);
  const plant::ControllerOutput out = c.Tick(SpikeInput(0.252));
  EXPECT_EQ(c.Phase(), LandingPhase::kStance);
  EXPECT_DOUBLE_EQ(c.TouchdownTime(), 0.252);
  EXPECT_TRUE(out.command.tau_ff.allFinite());
  bool saw_fl = false;
  for (const ControllerEvent& e : Events(c)) {
    if (e.type == ControllerEventType::kTouchdown) {
      EXPECT_EQ(e.leg, 1);
      saw_fl = true;
    }
  }
  EXPECT_TRUE(saw_fl);
  // Stance continues, then the plan horizon (0.75 s) ends in the final phase.
  for (double t = 0.254; t < 1.2; t += 0.002) c.Tick(FallingInput(t));
  EXPECT_EQ(c.Phase(), LandingPhase::kFinal);
}

// A toy joint plant: each joint an inertia of 0.01 kg m^2 driven by the motor-board PD at
// 1 kHz, the controller at 500 Hz. Flight from the folded home pose to the crouch and then to a
// plan's pose must not look like a touchdown.
TEST(LandingController, NoFalseTouchdownWhileTrackingTheAirborneProfile) {
  const plant::RobotModel model = ControllerTestModel();
  auto cp = Fixed(model, FastOptions(), std::make_unique<GuessSource>(model));
  LandingController& c = *cp;
  plant::ControllerInput in = FallingInput(0.0);
  for (int leg = 0; leg < 4; ++leg) in.q.segment<3>(3 * leg) << 0.0, -1.45, 2.65;
  c.Reset(in);
  const double inertia = 0.01, h = 0.001;
  plant::JointCommand cmd;
  double max_err = 0.0;
  for (int step = 0; step < 800; ++step) {
    in.t = step * h;
    if (step % 2 == 0) {
      const plant::ControllerOutput out = c.Tick(in);
      cmd = out.command;
      if (step > 60) max_err = std::max(max_err, (in.qd - cmd.qd_des).cwiseAbs().maxCoeff());
    }
    const plant::JointVector tau = plant::EvaluateJointCommand(cmd, in.q, in.qd);
    in.qd += h * tau / inertia;
    in.q += h * in.qd;
  }
  EXPECT_EQ(c.Phase(), LandingPhase::kAirborne) << "false touchdown";
  EXPECT_TRUE(c.HasPlan());
  EXPECT_LT(max_err, 0.5 * c.options().touchdown_qd_threshold)
      << "flight tracking error close to the threshold";
  RecordProperty("max_flight_velocity_error", std::to_string(max_err));
  std::printf("max flight joint-velocity error on the toy plant: %.3f rad/s\n", max_err);
}

TEST(LandingController, OutputFiniteAndBoundedForRandomInputs) {
  const plant::RobotModel model = ControllerTestModel();
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> p01(0.0, 1.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int run = 0; run < 6; ++run) {
    LandingControllerOptions o = FastOptions();
    o.worker.inject_failure_after = run == 5 ? 0 : -1;
    auto cp = Fixed(model, o, std::make_unique<GuessSource>(model));
  LandingController& c = *cp;
    c.Reset(FallingInput(0.0));
    int faults = 0;
    for (int i = 0; i < 1500; ++i) {
      plant::ControllerInput in;
      in.t = 0.002 * i;
      for (int j = 0; j < 12; ++j) {
        in.q(j) = model.Joint(j).q_min - 0.5 +
                  (model.Joint(j).q_max - model.Joint(j).q_min + 1.0) * p01(rng);
        in.qd(j) = (i > 150 + 100 * run ? 30.0 : 2.0) * u(rng);  // touchdown spike later
      }
      const Eigen::Vector3d rpy(u(rng), 1.5 * u(rng), 3.0 * u(rng));
      in.body.rpy = rpy;
      in.body.R_WB = plant::RotationFromEulerZYX<double>(rpy);
      in.body.p_W = Eigen::Vector3d(u(rng), u(rng), 0.3 + 0.5 * p01(rng));
      in.body.omega_B = 5.0 * Eigen::Vector3d(u(rng), u(rng), u(rng));
      in.body.v_W = 4.0 * Eigen::Vector3d(u(rng), u(rng), u(rng));
      const double r = p01(rng);
      bool bad_encoder = false;
      if (r < 0.02) {
        in.body.v_W.x() = nan;
      } else if (r < 0.03) {
        in.q(3) = nan;
        bad_encoder = true;
      } else if (r < 0.04) {
        in.body.R_WB(0, 1) = std::numeric_limits<double>::infinity();
      }
      const plant::ControllerOutput out = c.Tick(in);
      const plant::JointCommand& cmd = out.command;
      ASSERT_TRUE(cmd.tau_ff.allFinite() && cmd.q_des.allFinite() && cmd.qd_des.allFinite() &&
                  cmd.kp.allFinite() && cmd.kd.allFinite())
          << "run " << run << " tick " << i << " phase " << LandingPhaseName(c.Phase());
      if (out.status == plant::ControllerStatus::kFault) ++faults;
      EXPECT_EQ(out.status == plant::ControllerStatus::kFault, bad_encoder);
      for (int j = 0; j < 12; ++j) {
        ASSERT_LE(std::abs(cmd.tau_ff(j)), model.Joint(j).torque_limit + 1e-12);
        ASSERT_GE(cmd.q_des(j), model.Joint(j).q_min - 1e-12);
        ASSERT_LE(cmd.q_des(j), model.Joint(j).q_max + 1e-12);
        ASSERT_GE(cmd.kp(j), 0.0);
        ASSERT_GE(cmd.kd(j), 0.0);
        ASSERT_LE(cmd.kp(j), 1000.0);
        ASSERT_LE(cmd.kd(j), 100.0);
      }
      if (!bad_encoder) {
        const plant::JointVector tau = plant::EvaluateJointCommand(cmd, in.q, in.qd);
        ASSERT_TRUE(tau.allFinite());
      }
    }
    EXPECT_NE(c.Phase(), LandingPhase::kAirborne) << "run " << run << ": never touched down";
    std::vector<ControllerEvent> ev;
    c.DrainEvents(&ev);
    EXPECT_FALSE(ev.empty());
  }
}

TEST(LandingController, TickBeforeResetIsAFault) {
  const plant::RobotModel model = ControllerTestModel();
  auto cp = Fixed(model, FastOptions(), std::make_unique<GuessSource>(model));
  LandingController& c = *cp;
  const plant::ControllerOutput out = c.Tick(FallingInput(0.0));
  EXPECT_EQ(out.status, plant::ControllerStatus::kFault);
  EXPECT_TRUE(out.command.tau_ff.isZero());
  EXPECT_TRUE(out.command.kp.isZero());
  EXPECT_GT(out.command.kd.minCoeff(), 0.0) << "a fault holds the joints with damping";
}

TEST(LandingController, EventRingBufferOverwritesOldestAndCounts) {
  const plant::RobotModel model = ControllerTestModel();
  LandingControllerOptions o = FastOptions();
  o.event_capacity = 16;
  o.replan_period = 0.002;
  o.touchdown_arm_time = 10.0;
  // Zero latency: a request and a release every tick.
  auto cp = Fixed(model, o, std::make_unique<GuessSource>(model), 0.0);
  LandingController& c = *cp;
  c.Reset(FallingInput(0.0));
  TickFalling(c, 0.0, 0.1, 0.002);
  std::vector<ControllerEvent> ev;
  const long dropped = c.DrainEvents(&ev);
  EXPECT_EQ(ev.size(), 16u);
  EXPECT_GT(dropped, 0);
  for (size_t i = 1; i < ev.size(); ++i) EXPECT_GE(ev[i].t, ev[i - 1].t);
  ev.clear();
  c.DrainEvents(&ev);
  EXPECT_TRUE(ev.empty());
}

TEST(LandingControllerOptions, ValidateAndYaml) {
  LandingControllerOptions o;
  EXPECT_NO_THROW(o.Validate());
  o.request_timeout = -1.0;
  EXPECT_THROW(o.Validate(), common::ConfigError);
  o = LandingControllerOptions();
  o.airborne_kd[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(o.Validate(), common::ConfigError);
  const LandingControllerConfig cfg =
      LoadLandingControllerConfig(LANDKIT_SOURCE_DIR "/data/controllers/landing.yaml");
  EXPECT_DOUBLE_EQ(cfg.controller.control_rate, 500.0);
  EXPECT_DOUBLE_EQ(cfg.controller.airborne_kp[0], 25.0);
  EXPECT_DOUBLE_EQ(cfg.controller.airborne_kd[2], 1.5);
  EXPECT_DOUBLE_EQ(cfg.controller.request_timeout, 1.0);
  EXPECT_EQ(cfg.planner.nlp.NumKnots(), 21);
  EXPECT_EQ(cfg.controller.no_plan_action, NoPlanAction::kStand);
  EXPECT_FALSE(cfg.controller.ignore_plan_at_touchdown);
  // The impact MPC: its own horizon, every other option the stance MPC's.
  const LandingControllerOptions& c = cfg.controller;
  EXPECT_DOUBLE_EQ(c.mpc_impact_time, 0.05);
  EXPECT_DOUBLE_EQ(c.mpc_impact_min_speed, 6.0);
  EXPECT_EQ(c.mpc_impact.horizon_steps, 12);
  EXPECT_EQ(c.mpc_impact.first_steps, 3);
  EXPECT_DOUBLE_EQ(c.mpc_impact.first_dt, 0.01);
  EXPECT_EQ(c.mpc.first_steps, 0);
  EXPECT_DOUBLE_EQ(c.mpc_impact.dt, c.mpc.dt);
  EXPECT_EQ(c.mpc_impact.blocks, c.mpc.blocks);
  EXPECT_EQ(c.mpc_impact.weights, c.mpc.weights);
  EXPECT_DOUBLE_EQ(c.mpc_impact.mu, c.mpc.mu);
  o = LandingControllerOptions();
  o.mpc_impact.first_steps = o.mpc_impact.horizon_steps + 1;
  EXPECT_THROW(o.Validate(), common::ConfigError);
  o = LandingControllerOptions();
  o.mpc_impact_min_speed = -1.0;
  EXPECT_THROW(o.Validate(), common::ConfigError);
  o = LandingControllerOptions();
  o.roll_compensation = 2.5;
  EXPECT_THROW(o.Validate(), common::ConfigError);
  o = LandingControllerOptions();
  o.plan_pose_blend[0] = -0.1;
  EXPECT_THROW(o.Validate(), common::ConfigError);
  o = LandingControllerOptions();
  o.stop_height = 0.0;
  EXPECT_THROW(o.Validate(), common::ConfigError);
  EXPECT_EQ(ParseNoPlanAction("fallback_pd"), NoPlanAction::kFallbackPd);
  EXPECT_THROW(ParseNoPlanAction("hover"), common::ConfigError);
}

}  // namespace
}  // namespace landkit::solvers

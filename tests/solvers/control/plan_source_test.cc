// The controller's Ipopt plan source with real solves: a re-plan starts from the previous plan
// re-anchored to the new condition with that solve's multipliers (MakeReplanWarmStart), through
// the PlanWorker as the controller uses it; a warm plan the source did not produce starts
// without multipliers; a failed warm solve followed by a cold one is labelled as such.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>

#include "plant/robot_loader.h"
#include "solvers/control/landing_controller.h"
#include "solvers/control/plan_worker.h"
#include "toolkit/common/error.h"

namespace landkit::solvers {
namespace {

struct Fixture {
  plant::RobotModel model =
      plant::LoadRobotModel(LANDKIT_SOURCE_DIR "/data/robots/mini_cheetah");
  LandingControllerConfig cfg =
      LoadLandingControllerConfig(LANDKIT_SOURCE_DIR "/data/controllers/landing.yaml");
};

// A release at rest from about 1 m, at the first request and 0.1 s later (the controller's
// re-plan period): the second condition is the first one 0.1 s further into the fall.
FallCondition First() {
  FallCondition c;
  c.rpy = Eigen::Vector3d(0.1, 0.05, 0.0);
  c.omega_B = Eigen::Vector3d(0.2, 0.0, 0.0);
  c.v_W = Eigen::Vector3d(0.0, 0.0, -2.5);
  return c;
}
FallCondition Later() {
  FallCondition c = First();
  c.rpy.x() += 0.02;
  c.v_W.z() -= 0.98;
  return c;
}

// One solve of `src` for condition c (warm from *warm if given), never cancelled.
PlanSourceResult SolveOnce(IpoptPlanSource& src, const FallCondition& c,
                           const LandingPlan* warm = nullptr) {
  const std::atomic<bool> no_cancel{false};
  PlanSourceResult r;
  r.plan = MakePlanBuffer(src.NumKnots());
  src.Solve(c, warm, no_cancel, &r);
  return r;
}

PlanResponse RequestAndWait(PlanWorker& w, double t, const FallCondition& c) {
  w.Request(t, c);
  EXPECT_TRUE(w.WaitForCompletion(std::numeric_limits<double>::infinity()));
  PlanResponse r;
  r.result.plan = MakePlanBuffer(w.NumKnots());
  EXPECT_TRUE(w.PollLocked(t, &r));
  return r;
}

TEST(IpoptPlanSource, ReplanThroughTheWorkerStartsFromThePreviousPlanWithItsMultipliers) {
  Fixture f;
  PlanWorker worker(std::make_unique<IpoptPlanSource>(f.model, f.cfg.planner), {});
  const PlanResponse first = RequestAndWait(worker, 0.0, First());
  ASSERT_TRUE(first.result.ok) << first.result.message;
  EXPECT_EQ(first.result.start, PlanStart::kCold);
  EXPECT_FALSE(first.result.warm_started);

  const PlanResponse replan = RequestAndWait(worker, 0.1, Later());
  ASSERT_TRUE(replan.result.ok) << replan.result.message;
  EXPECT_EQ(replan.result.start, PlanStart::kWarm) << PlanStartName(replan.result.start);
  EXPECT_TRUE(replan.result.warm_started);
  EXPECT_EQ(replan.result.warm_iterations, replan.result.iterations);

  // The same condition solved cold, for comparison: the warm re-plan needs fewer iterations.
  IpoptPlanSource cold(f.model, f.cfg.planner);
  const PlanSourceResult c = SolveOnce(cold, Later());
  ASSERT_TRUE(c.ok) << c.message;
  EXPECT_EQ(c.start, PlanStart::kCold);
  std::printf("re-plan: warm %d iterations, cold two-stage %d\n", replan.result.iterations,
              c.iterations);
  EXPECT_LT(replan.result.iterations, c.iterations);
}

TEST(IpoptPlanSource, ForeignWarmPlanStartsWithoutMultipliers) {
  Fixture f;
  IpoptPlanSource src(f.model, f.cfg.planner);
  const PlanSourceResult a = SolveOnce(src, First());
  ASSERT_TRUE(a.ok) << a.message;
  // A plan this source did not return (changed in one force): no multipliers are known for it.
  LandingPlan foreign = a.plan;
  foreign.f(2, 3) += 1.0;
  const PlanSourceResult b = SolveOnce(src, Later(), &foreign);
  EXPECT_TRUE(b.warm_started);
  EXPECT_TRUE(b.start == PlanStart::kWarmPrimal || b.start == PlanStart::kColdFallback)
      << PlanStartName(b.start);
  // Its own answer (bit-identical): with multipliers.
  const PlanSourceResult c = SolveOnce(src, Later(), &a.plan);
  EXPECT_EQ(c.start, PlanStart::kWarm) << PlanStartName(c.start);
}

TEST(IpoptPlanSource, FailedWarmSolveFollowedByAColdOneIsLabelled) {
  Fixture f;
  IpoptPlanSource src(f.model, f.cfg.planner);
  const PlanSourceResult a = SolveOnce(src, First());
  ASSERT_TRUE(a.ok) << a.message;
  // A warm plan that cannot be evaluated: the warm solve fails, the cold retry answers.
  LandingPlan broken = a.plan;
  broken.x.rightCols(3).setConstant(std::numeric_limits<double>::quiet_NaN());
  const PlanSourceResult b = SolveOnce(src, Later(), &broken);
  EXPECT_TRUE(b.warm_started);
  EXPECT_EQ(b.start, PlanStart::kColdFallback) << PlanStartName(b.start) << ": " << b.message;
  EXPECT_TRUE(b.ok) << b.message;
  EXPECT_STREQ(b.message, "warm failed, cold ok");
  EXPECT_GE(b.iterations, b.warm_iterations);

  // Without the cold retry the failure is the warm solve's.
  IpoptPlanSourceOptions no_retry = f.cfg.planner;
  no_retry.cold_retry_after_warm_failure = false;
  IpoptPlanSource src2(f.model, no_retry);
  const PlanSourceResult d = SolveOnce(src2, Later(), &broken);
  EXPECT_FALSE(d.ok);
  EXPECT_EQ(d.start, PlanStart::kWarmPrimal);
}

// knee_angle_min raises the plans' knee bound: a hard nose-up landing (6 m/s down, 0.5 m/s
// forward) planned with the robot's limit (0 = straight) brings a knee to 0.28 rad; with the
// controller's bound every planned knee angle stays at or above it. A non-finite value is refused.
TEST(IpoptPlanSource, KneeAngleMinBoundsThePlannedKnees) {
  Fixture f;
  FallCondition c;
  c.rpy = Eigen::Vector3d(0.0, -0.4, 0.0);
  c.v_W = Eigen::Vector3d(0.5, 0.0, -6.0);
  auto min_knee = [](const PlanSourceResult& r) {
    double m = std::numeric_limits<double>::infinity();
    for (int k = 0; k < r.plan.q.cols(); ++k)
      for (int leg = 0; leg < 4; ++leg) m = std::min(m, r.plan.q(3 * leg + 2, k));
    return m;
  };
  IpoptPlanSourceOptions free = f.cfg.planner;
  free.knee_angle_min = 0.0;
  IpoptPlanSource src_free(f.model, free);
  const PlanSourceResult r_free = SolveOnce(src_free, c);
  ASSERT_TRUE(r_free.ok) << r_free.message;
  EXPECT_LT(min_knee(r_free), 0.45);
  IpoptPlanSourceOptions bounded = f.cfg.planner;
  bounded.knee_angle_min = 0.5;
  IpoptPlanSource src(f.model, bounded);
  const PlanSourceResult r = SolveOnce(src, c);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_GE(min_knee(r), 0.5 - 1e-6);
  bounded.knee_angle_min = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(IpoptPlanSource(f.model, bounded), common::ConfigError);
}

// The controller file's network use (after_cold_failure): a first request whose cold recipe
// fails (a nose-up touchdown at pitch -0.85 and 5.4 m/s, infeasible from the two-stage start with
// the controller's bounds) is retried from the shipped network and answered with its plan.
TEST(IpoptPlanSource, FailedColdFirstPlanIsRetriedFromTheNetwork) {
  Fixture f;
  ASSERT_TRUE(f.cfg.planner.network_after_cold_failure);
  ASSERT_FALSE(f.cfg.planner.warm_start_network.empty());
  FallCondition c;
  c.rpy = Eigen::Vector3d(0.0, -0.85, 0.0);
  c.v_W = Eigen::Vector3d(0.0, 0.0, -5.425);
  IpoptPlanSourceOptions no_network = f.cfg.planner;
  no_network.warm_start_network.clear();
  IpoptPlanSource cold_only(f.model, no_network);
  const PlanSourceResult r_cold = SolveOnce(cold_only, c);
  EXPECT_FALSE(r_cold.ok) << "the cold recipe must fail here for the test to mean anything";
  EXPECT_EQ(r_cold.start, PlanStart::kCold);
  IpoptPlanSource src(f.model, f.cfg.planner);
  const PlanSourceResult r = SolveOnce(src, c);
  EXPECT_EQ(r.start, PlanStart::kNetworkFallback) << PlanStartName(r.start) << ": " << r.message;
  EXPECT_TRUE(r.ok) << r.message;
  EXPECT_STREQ(r.message, "cold failed, network ok");
  EXPECT_GT(r.iterations, r.warm_iterations);  // both solves counted
}

TEST(PlanStart, SpellingsAreSnakeCaseAndComplete) {
  for (PlanStart s : {PlanStart::kNone, PlanStart::kCold, PlanStart::kWarm,
                      PlanStart::kWarmPrimal, PlanStart::kColdFallback, PlanStart::kNetwork,
                      PlanStart::kNetworkFallback}) {
    const std::string name = PlanStartName(s);
    EXPECT_NE(name, "unknown");
    EXPECT_EQ(common::ParseEnum(kPlanStartNames, name, "start"), s);
  }
}

}  // namespace
}  // namespace landkit::solvers

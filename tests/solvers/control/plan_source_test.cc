// The controller's Ipopt plan source with real solves: a re-plan starts from the previous plan
// re-anchored to the new condition with that solve's multipliers (MakeReplanWarmStart), through
// the PlanWorker as the controller uses it; a warm plan the source did not produce starts
// without multipliers; a failed warm solve followed by a cold one is labelled as such.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>

#include "plant/robot_loader.h"
#include "solvers/control/landing_controller.h"
#include "solvers/control/plan_worker.h"
#include "toolkit/common/error.h"

namespace landkit::solvers {
namespace {

// The controller file's planner, with the network as the retry of a failed cold first plan
// (after_cold_failure) and no cold re-plan after a network plan: the recipe most tests here are
// about. The file itself starts first plans from the network (tested in
// ReplanAfterANetworkPlanIsSolvedCold and network_warm_start_test.cc).
struct Fixture {
  plant::RobotModel model =
      plant::LoadRobotModel(LANDKIT_SOURCE_DIR "/data/robots/mini_cheetah");
  LandingControllerConfig cfg =
      LoadLandingControllerConfig(LANDKIT_SOURCE_DIR "/data/controllers/landing.yaml");
  Fixture() {
    cfg.planner.network_after_cold_failure = true;
    cfg.planner.cold_after_network = false;
  }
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

// The network use after_cold_failure: a first request whose cold recipe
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

// first_attempt_max_iter: the same first request (the cold recipe fails on it) with the cold
// attempt cut after the cap reaches the network's plan after fewer iterations, and the cut
// attempt's own iterations stay within the cap per stage (two_stage: two stages).
TEST(IpoptPlanSource, CappedColdFirstPlanReachesTheNetworkSooner) {
  Fixture f;
  ASSERT_TRUE(f.cfg.planner.network_after_cold_failure);
  ASSERT_EQ(f.cfg.planner.cold_start, StartKind::kTwoStage);
  FallCondition c;
  c.rpy = Eigen::Vector3d(0.0, -0.85, 0.0);
  c.v_W = Eigen::Vector3d(0.0, 0.0, -5.425);
  IpoptPlanSourceOptions uncapped = f.cfg.planner;
  uncapped.first_attempt_max_iter = 0;
  IpoptPlanSource src_uncapped(f.model, uncapped);
  const PlanSourceResult r0 = SolveOnce(src_uncapped, c);
  ASSERT_EQ(r0.start, PlanStart::kNetworkFallback) << r0.message;
  ASSERT_TRUE(r0.ok) << r0.message;
  constexpr int kCap = 40;
  ASSERT_GT(r0.iterations - r0.warm_iterations, 2 * kCap)
      << "the uncapped cold attempt must take longer than the cap for the test to mean anything";
  IpoptPlanSourceOptions capped = f.cfg.planner;
  capped.first_attempt_max_iter = kCap;
  IpoptPlanSource src_capped(f.model, capped);
  const PlanSourceResult r1 = SolveOnce(src_capped, c);
  EXPECT_EQ(r1.start, PlanStart::kNetworkFallback) << PlanStartName(r1.start) << ": " << r1.message;
  EXPECT_TRUE(r1.ok) << r1.message;
  EXPECT_STREQ(r1.message, "cold failed, network ok");
  EXPECT_LE(r1.iterations - r1.warm_iterations, 2 * kCap);
  EXPECT_LT(r1.iterations, r0.iterations);
  std::printf("cold then network: %d + %d iterations uncapped, %d + %d with the cap %d\n",
              r0.iterations - r0.warm_iterations, r0.warm_iterations,
              r1.iterations - r1.warm_iterations, r1.warm_iterations, kCap);
}

// The cap acts only where a second start exists: a first request outside the network's
// training ranges (v_z -1 m/s, trained -6..-2) has the cold recipe alone, which runs uncapped
// even with a cap of 1 iteration; a source without a network is never capped either.
TEST(IpoptPlanSource, FirstAttemptCapLeavesASingleStartUncapped) {
  Fixture f;
  FallCondition c = First();
  c.v_W.z() = -1.0;
  IpoptPlanSourceOptions o = f.cfg.planner;
  o.first_attempt_max_iter = 1;
  IpoptPlanSource src(f.model, o);
  const PlanSourceResult r = SolveOnce(src, c);
  EXPECT_EQ(r.start, PlanStart::kCold) << PlanStartName(r.start) << ": " << r.message;
  EXPECT_TRUE(r.ok) << r.message;
  EXPECT_GT(r.iterations, 2);
  o.warm_start_network.clear();
  IpoptPlanSource no_network(f.model, o);
  const PlanSourceResult r2 = SolveOnce(no_network, First());
  EXPECT_EQ(r2.start, PlanStart::kCold);
  EXPECT_TRUE(r2.ok) << r2.message;
  EXPECT_GT(r2.iterations, 2);
  o.first_attempt_max_iter = -1;
  EXPECT_THROW(o.Validate(), common::ConfigError);
}

// cold_after_network: with the network first, the first plan starts from the network; the
// re-plan after it is the cold recipe's (start kCold, its iterations those of a cold solve of
// that condition), and the one after that is warm from the cold plan again. Without the option
// the re-plan after the network's plan is warm from it.
TEST(IpoptPlanSource, ReplanAfterANetworkPlanIsSolvedCold) {
  Fixture f;
  IpoptPlanSourceOptions o = f.cfg.planner;
  o.network_after_cold_failure = false;  // the network first
  ASSERT_FALSE(o.warm_start_network.empty());
  o.cold_after_network = true;
  IpoptPlanSource src(f.model, o);
  const PlanSourceResult a = SolveOnce(src, First());
  ASSERT_TRUE(a.ok) << a.message;
  ASSERT_EQ(a.start, PlanStart::kNetwork) << PlanStartName(a.start) << ": " << a.message;
  const PlanSourceResult b = SolveOnce(src, Later(), &a.plan);
  ASSERT_TRUE(b.ok) << b.message;
  EXPECT_EQ(b.start, PlanStart::kCold) << PlanStartName(b.start);
  EXPECT_FALSE(b.warm_started);
  EXPECT_STREQ(b.message, "cold after a network plan: ok");
  IpoptPlanSource cold(f.model, f.cfg.planner);
  const PlanSourceResult reference = SolveOnce(cold, Later());
  ASSERT_TRUE(reference.ok) << reference.message;
  EXPECT_EQ(b.iterations, reference.iterations) << "the same cold recipe from scratch";
  FallCondition later2 = Later();
  later2.v_W.z() -= 0.98;
  const PlanSourceResult c = SolveOnce(src, later2, &b.plan);
  ASSERT_TRUE(c.ok) << c.message;
  EXPECT_EQ(c.start, PlanStart::kWarm) << PlanStartName(c.start);

  o.cold_after_network = false;
  IpoptPlanSource plain(f.model, o);
  const PlanSourceResult a2 = SolveOnce(plain, First());
  ASSERT_EQ(a2.start, PlanStart::kNetwork);
  const PlanSourceResult b2 = SolveOnce(plain, Later(), &a2.plan);
  EXPECT_EQ(b2.start, PlanStart::kWarm) << PlanStartName(b2.start);
}

// The controller file's planner.first_attempt_max_iter: strict (missing, negative, non-integer
// or unknown neighbouring keys are one ConfigError naming the file).
TEST(LandingControllerConfig, FirstAttemptMaxIterIsParsedStrictly) {
  const std::string src_dir = LANDKIT_SOURCE_DIR;
  std::ifstream in(src_dir + "/data/controllers/landing.yaml");
  std::stringstream buf;
  buf << in.rdbuf();
  std::string text = buf.str();
  // Relative paths of the shipped file, made absolute for copies elsewhere.
  auto replace = [](std::string s, const std::string& from, const std::string& to) {
    const std::size_t at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) s.replace(at, from.size(), to);
    return s;
  };
  text = replace(text, "nlp: ../nlp/default.yaml", "nlp: " + src_dir + "/data/nlp/default.yaml");
  text = replace(text, "warm_start_network: ../warmstart/warmstart.mlp",
                 "warm_start_network: " + src_dir + "/data/warmstart/warmstart.mlp");
  const std::size_t key = text.find("  first_attempt_max_iter:");
  ASSERT_NE(key, std::string::npos);
  const std::size_t eol = text.find('\n', key);
  const std::string line = text.substr(key, eol - key);
  const std::string path =
      (std::filesystem::path(::testing::TempDir()) / "landkit_first_attempt_test.yaml").string();
  auto load_with = [&](const std::string& replacement) {
    std::ofstream(path) << replace(text, line, replacement);
    return LoadLandingControllerConfig(path);
  };
  EXPECT_EQ(load_with("  first_attempt_max_iter: 25").planner.first_attempt_max_iter, 25);
  EXPECT_EQ(load_with("  first_attempt_max_iter: 0").planner.first_attempt_max_iter, 0);
  for (const char* bad : {"  first_attempt_max_iter: -1", "  first_attempt_max_iter: 2.5",
                          "  first_attempt_max_iter: many", "  first_attempt_max_iter:",
                          "  first_attempt_max_itr: 25", ""}) {
    EXPECT_THROW(load_with(bad), common::ConfigError) << "'" << bad << "'";
  }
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

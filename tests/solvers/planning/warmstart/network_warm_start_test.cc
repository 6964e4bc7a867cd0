// The learned warm start as the solver uses it (solvers/planning/warmstart/network_warm_start.h),
// with real Ipopt solves: a network whose prediction is a condition's exact solution (all weights
// zero, the output mean = that plan in the heading frame) warm-starts that condition in few
// iterations, also at another yaw (the prediction is rotated back to the world frame); a network
// for another grid is refused, one for another formulation is accepted and names the difference;
// the controller's plan source starts the first plan of a fall from the network and labels it.
#include <atomic>
#include <cmath>
#include <filesystem>
#include <string>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "solvers/control/landing_controller.h"
#include "solvers/control/plan_worker.h"
#include "solvers/planning/landing_solver.h"
#include "solvers/planning/warmstart/network_warm_start.h"
#include "solvers/planning/warmstart/plan_vector.h"
#include "tests/common/mini_cheetah.h"
#include "toolkit/common/error.h"
#include "toolkit/learn/mlp_export.h"

namespace landkit::solvers {
namespace {

FallCondition Condition() {
  FallCondition c;
  c.rpy = Eigen::Vector3d(0.15, -0.2, 0.0);
  c.omega_B = Eigen::Vector3d(0.2, 0.1, 0.0);
  c.v_W = Eigen::Vector3d(0.4, -0.3, -3.0);
  return c;
}

// A 9 -> 8 -> n network whose output is `y` for every input (zero weights and biases, output
// mean y, std 1), with the plan-vector meta of `options`.
// With `ranges`, the meta says the training data were drawn from Table 1 (as `landkit dataset`
// writes it).
std::string WriteConstantNetwork(const std::string& name, const std::vector<double>& y,
                                 const LandingNlpOptions& options, bool ranges = false) {
  learn::MlpWeights w;
  w.sizes = {kNetworkInputs, 8, static_cast<int>(y.size())};
  w.activation = "tanh";
  w.meta = PlanVectorMeta(options);
  if (ranges) {
    w.meta["generation"]["ranges"] = {{"rpy_max", {M_PI / 4, M_PI / 3, M_PI / 2}},
                                      {"omega_max", 1.0},
                                      {"v_xy_max", 1.5},
                                      {"v_z", {-6.0, -2.0}}};
  }
  w.input_mean.assign(kNetworkInputs, 0.0);
  w.input_std.assign(kNetworkInputs, 1.0);
  w.output_mean = y;
  w.output_std.assign(y.size(), 1.0);
  for (std::size_t l = 1; l < w.sizes.size(); ++l) {
    w.weight.emplace_back(static_cast<std::size_t>(w.sizes[l] * w.sizes[l - 1]), 0.0f);
    w.bias.emplace_back(static_cast<std::size_t>(w.sizes[l]), 0.0f);
  }
  const std::string path =
      (std::filesystem::path(::testing::TempDir()) / (name + ".mlp")).string();
  learn::WriteMlpFile(path, w);
  return path;
}

struct Solved {
  LandingSolveResult result;
  std::vector<double> y;  // its plan in the heading frame, flattened
};

const Solved& ReferenceSolve() {
  static const Solved s = [] {
    Solved out;
    out.result = SolveLanding(testing::MiniCheetahModel(), testing::MiniCheetahSrbm(),
                              LandingNlpOptions{}, Condition(), StartKind::kTwoStage,
                              LandingIpoptDefaults());
    out.y = FlattenPlan(RotatePlanYaw(out.result.plan, -out.result.heading_yaw));
    return out;
  }();
  return s;
}

TEST(NetworkWarmStart, ExactPredictionConvergesInFewIterations) {
  const Solved& ref = ReferenceSolve();
  ASSERT_TRUE(ref.result.Ok()) << ref.result.message;
  const LandingNlpOptions options;
  const std::string path = WriteConstantNetwork("exact", ref.y, options);
  const NetworkWarmStart net(path, options);
  EXPECT_TRUE(net.FormulationDifferences().empty());

  LandingSolver solver(testing::MiniCheetahModel(), testing::MiniCheetahSrbm(), options,
                       LandingIpoptDefaults());
  // The default: primal only, the solver's cold multipliers; the barrier starts at mu_init
  // (0.1) and has to come down again, so even the exact solution takes a number of iterations.
  const LandingWarmStart primal = net.MakeWarmStart(Condition());
  EXPECT_TRUE(primal.clip_to_bounds);
  EXPECT_FALSE(primal.central_multipliers);
  EXPECT_TRUE(primal.lambda.empty());
  const LandingSolveResult rp = solver.Solve(Condition(), StartKind::kWarm, &primal);
  ASSERT_TRUE(rp.Ok()) << rp.message;
  EXPECT_LT(rp.iterations, ref.result.iterations) << ref.result.iterations;
  // Multipliers on the central path at a small mu: very few iterations from the exact point.
  NetworkWarmStart central(path, options);
  central.SetMultiplierInit(true, 1e-3);
  const LandingWarmStart w = central.MakeWarmStart(Condition());
  EXPECT_TRUE(w.central_multipliers);
  const LandingSolveResult r = solver.Solve(Condition(), StartKind::kWarm, &w);
  ASSERT_TRUE(r.Ok()) << r.message;
  EXPECT_LE(r.iterations, 8) << "primal start: " << rp.iterations;
  EXPECT_LT(r.iterations, rp.iterations);
  EXPECT_NEAR((r.plan.x - ref.result.plan.x).cwiseAbs().maxCoeff(), 0.0, 0.05);

  // The same fall at another yaw: the heading-frame prediction is rotated into the world frame.
  FallCondition turned = Condition();
  turned.rpy.z() = 1.0;
  turned.v_W = Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()) * Condition().v_W;
  const LandingPlan p = net.Predict(turned);
  const LandingPlan expected = RotatePlanYaw(ref.result.plan, 1.0);
  EXPECT_NEAR((p.x - expected.x).cwiseAbs().maxCoeff(), 0.0, 1e-5);
  EXPECT_NEAR((p.c - expected.c).cwiseAbs().maxCoeff(), 0.0, 1e-5);
  // Central start (its few iterations show how close the start is): rotated, it is the same
  // problem in the heading frame; the unrotated plan is a much worse start for the turned fall.
  const LandingWarmStart wt = central.MakeWarmStart(turned);
  const LandingSolveResult rw = solver.Solve(turned, StartKind::kWarm, &wt);
  ASSERT_TRUE(rw.Ok()) << rw.message;
  EXPECT_EQ(rw.iterations, r.iterations);
  const LandingSolveResult rt = solver.Solve(turned, StartKind::kWarm, &w);
  EXPECT_GT(rt.iterations + (rt.Ok() ? 0 : 1000), rw.iterations);
}

TEST(NetworkWarmStart, AnotherGridIsRefusedAnotherFormulationNamed) {
  const LandingNlpOptions options;
  std::vector<double> y(PlanVectorSize(options), 0.0);
  const std::string path = WriteConstantNetwork("grid", y, options);
  LandingNlpOptions other_grid = options;
  other_grid.dt.back() = 0.25;
  try {
    NetworkWarmStart net(path, other_grid);
    ADD_FAILURE() << "accepted a network for another grid";
  } catch (const common::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("dt"), std::string::npos) << e.what();
  }
  LandingNlpOptions other_knee = options;
  other_knee.knee_min_height = 0.04;
  const NetworkWarmStart net(path, other_knee);
  ASSERT_EQ(net.FormulationDifferences().size(), 1u);
  EXPECT_EQ(net.FormulationDifferences()[0], "formulation.knee_min_height");
  LandingNlpOptions no_heading = options;
  no_heading.heading_frame = false;
  EXPECT_THROW(NetworkWarmStart(path, no_heading), common::ConfigError);
  EXPECT_THROW(NetworkWarmStart(path + ".missing", options), common::ConfigError);
}

TEST(NetworkWarmStart, CoversOnlyTheTrainingRanges) {
  const LandingNlpOptions options;
  const std::vector<double> y(PlanVectorSize(options), 0.0);
  const NetworkWarmStart unknown(WriteConstantNetwork("no_ranges", y, options), options);
  FallCondition rest;
  rest.v_W.setZero();
  EXPECT_TRUE(unknown.Covers(rest));  // the file does not say: everything
  const NetworkWarmStart net(WriteConstantNetwork("ranges", y, options, true), options);
  EXPECT_TRUE(net.Covers(Condition()));
  EXPECT_FALSE(net.Covers(rest));  // released at rest: v_z = 0, trained on [-6, -2]
  FallCondition c = Condition();
  c.v_W.z() = -6.3;  // inside the margin (10 % of the 4 m/s range)
  EXPECT_TRUE(net.Covers(c));
  c.v_W.z() = -7.0;
  EXPECT_FALSE(net.Covers(c));
  c = Condition();
  c.rpy.x() = 1.0;  // roll beyond pi/4 * 1.1
  EXPECT_FALSE(net.Covers(c));
  c = Condition();
  c.rpy.z() = 2.5;  // any yaw: the heading frame removes it
  EXPECT_TRUE(net.Covers(c));
}

TEST(NetworkWarmStart, PlanSourceStartsTheFirstPlanFromTheNetwork) {
  const Solved& ref = ReferenceSolve();
  ASSERT_TRUE(ref.result.Ok()) << ref.result.message;
  LandingControllerConfig cfg =
      LoadLandingControllerConfig(LANDKIT_SOURCE_DIR "/data/controllers/landing.yaml");
  cfg.planner.warm_start_network =
      WriteConstantNetwork("source", ref.y, cfg.planner.nlp, /*ranges=*/true);
  cfg.planner.network_after_cold_failure = false;  // the network first
  cfg.planner.cold_after_network = false;          // re-plans warm from the network's plan
  IpoptPlanSource src(testing::MiniCheetahModel(), cfg.planner);
  const std::atomic<bool> no_cancel{false};
  PlanSourceResult r;
  r.plan = MakePlanBuffer(src.NumKnots());
  src.Solve(Condition(), nullptr, no_cancel, &r);
  EXPECT_EQ(r.start, PlanStart::kNetwork) << PlanStartName(r.start) << ": " << r.message;
  EXPECT_TRUE(r.ok) << r.message;
  EXPECT_TRUE(r.warm_started);
  EXPECT_STREQ(r.message, "ok (network)");
  EXPECT_LT(r.iterations, ref.result.iterations);
  // A re-plan with a warm plan starts from that plan, not from the network.
  PlanSourceResult r2;
  r2.plan = MakePlanBuffer(src.NumKnots());
  src.Solve(Condition(), &r.plan, no_cancel, &r2);
  EXPECT_EQ(r2.start, PlanStart::kWarm) << PlanStartName(r2.start);
  // A first request outside the network's training ranges starts cold.
  FallCondition rest = Condition();
  rest.v_W = Eigen::Vector3d(0.0, 0.0, -0.5);
  PlanSourceResult r3;
  r3.plan = MakePlanBuffer(src.NumKnots());
  src.Solve(rest, nullptr, no_cancel, &r3);
  EXPECT_EQ(r3.start, PlanStart::kCold) << PlanStartName(r3.start);
}

}  // namespace
}  // namespace landkit::solvers

// The learned warm start's vectors (solvers/planning/warmstart/plan_vector.h): the heading-frame
// input, the flattened plan and its inverse, the metadata check, and the NLP's clipping of a
// start into its bounds.
#include "solvers/planning/warmstart/plan_vector.h"

#include <cmath>
#include <string>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "solvers/planning/initial_guess.h"
#include "tests/common/mini_cheetah.h"
#include "toolkit/common/error.h"

namespace landkit::solvers {
namespace {

FallCondition Condition(double yaw) {
  FallCondition c;
  c.rpy = Eigen::Vector3d(0.2, -0.3, yaw);
  c.omega_B = Eigen::Vector3d(0.1, -0.4, 0.6);
  c.v_W = Eigen::Vector3d(1.0, -0.5, -3.0);
  return c;
}

TEST(PlanVector, InputIsTheHeadingFrameCondition) {
  // The same fall turned by 1.1 rad about z (velocity turned with it).
  const FallCondition c0 = Condition(0.0);
  FallCondition c1 = Condition(1.1);
  c1.v_W = Eigen::AngleAxisd(1.1, Eigen::Vector3d::UnitZ()) * c0.v_W;
  const auto z0 = NetworkInput(c0);
  const auto z1 = NetworkInput(c1);
  for (int i = 0; i < kNetworkInputs; ++i) EXPECT_NEAR(z0[i], z1[i], 1e-12) << i;
  EXPECT_EQ(z1[2], 0.0);
  // A yaw of +90 deg turns world +x velocity into heading-frame -y.
  FallCondition c = Condition(M_PI / 2);
  c.v_W = Eigen::Vector3d(1.0, 0.0, -2.0);
  const auto z = NetworkInput(c);
  EXPECT_NEAR(z[6], 0.0, 1e-12);
  EXPECT_NEAR(z[7], -1.0, 1e-12);
  EXPECT_NEAR(z[8], -2.0, 1e-12);
  EXPECT_DOUBLE_EQ(z[0], 0.2);
  EXPECT_DOUBLE_EQ(z[4], -0.4);
}

TEST(PlanVector, FlattenAndUnflattenAreInverse) {
  const LandingNlpOptions options;
  const LandingPlan plan = MakePhysicalGuess(testing::MiniCheetahModel(),
                                             testing::MiniCheetahSrbm(), options, Condition(0.3));
  const std::vector<double> y = FlattenPlan(plan);
  ASSERT_EQ(static_cast<int>(y.size()), PlanVectorSize(options));
  EXPECT_EQ(PlanVectorSize(options), 972);
  // Layout: x column by column first, then c, f, q.
  EXPECT_EQ(y[12 * 3 + 2], plan.x(2, 3));
  EXPECT_EQ(y[12 * 21 + 12 * 4 + 5], plan.c(5, 4));
  EXPECT_EQ(y[12 * 21 + 12 * 20 + 12 * 7 + 1], plan.f(1, 7));
  EXPECT_EQ(y[12 * 21 + 2 * 12 * 20 + 12 * 7 + 1], plan.q(1, 7));
  EXPECT_EQ(y.back(), plan.q(11, 19));
  const LandingPlan back = UnflattenPlan(y, options);
  EXPECT_EQ(back.x, plan.x);
  EXPECT_EQ(back.c, plan.c);
  EXPECT_EQ(back.f, plan.f);
  EXPECT_EQ(back.q, plan.q);
  ASSERT_EQ(back.t.size(), plan.t.size());
  for (std::size_t k = 0; k < plan.t.size(); ++k) EXPECT_NEAR(back.t[k], plan.t[k], 1e-12);
  std::vector<double> short_y(y.begin(), y.end() - 1);
  EXPECT_THROW(UnflattenPlan(short_y, options), common::ConfigError);
  LandingNlpOptions stage1 = options;
  stage1.kinematics = false;
  EXPECT_THROW(PlanVectorSize(stage1), common::ConfigError);
}

TEST(PlanVector, MetaRefusesAnotherGridOrFormulation) {
  const LandingNlpOptions options;
  // Through text and back (as a file stores it): still accepted.
  const nlohmann::json meta = nlohmann::json::parse(PlanVectorMeta(options).dump());
  EXPECT_NO_THROW(CheckPlanVectorMeta(meta, options, "net"));
  // Extra top-level fields (how a dataset was made) are allowed.
  nlohmann::json with_info = meta;
  with_info["seed"] = 7;
  EXPECT_NO_THROW(CheckPlanVectorMeta(with_info, options, "net"));

  auto message = [&](const LandingNlpOptions& other) {
    try {
      CheckPlanVectorMeta(meta, other, "net.mlp");
    } catch (const common::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  LandingNlpOptions dt = options;
  dt.dt[3] = 0.03;
  EXPECT_NE(message(dt).find("dt"), std::string::npos) << message(dt);
  LandingNlpOptions obj = options;
  obj.objective = Objective::kRegularized;
  EXPECT_NE(message(obj).find("formulation.objective"), std::string::npos) << message(obj);
  LandingNlpOptions box = options;
  box.box.x_half = 0.2;
  EXPECT_NE(message(box).find("formulation.box.x_half"), std::string::npos) << message(box);
  LandingNlpOptions solver_only = options;  // how a plan is found, not which one
  solver_only.stage1_complementarity_eps = 0.0;
  EXPECT_EQ(message(solver_only), "accepted");
  nlohmann::json missing = meta;
  missing["formulation"].erase("mu");
  EXPECT_THROW(CheckPlanVectorMeta(missing, options, "net"), common::ConfigError);
  nlohmann::json extra = meta;
  extra["formulation"]["new_option"] = 1;
  EXPECT_THROW(CheckPlanVectorMeta(extra, options, "net"), common::ConfigError);
  EXPECT_THROW(CheckPlanVectorMeta(nlohmann::json::array(), options, "net"), common::ConfigError);
}

TEST(PlanVector, ClipInitialPointToBounds) {
  LandingNlp nlp(testing::MiniCheetahModel(), testing::MiniCheetahSrbm(), LandingNlpOptions{});
  nlp.SetCondition(Condition(0.0));
  const int n = nlp.Sizes().n;
  std::vector<double> x(n), xl(n), xu(n), gl(nlp.Sizes().m), gu(nlp.Sizes().m);
  nlp.Bounds(xl, xu, gl, gu);
  nlp.InitialPoint(x);
  for (int i = 0; i < n; ++i) x[i] += (i % 2 ? 1e3 : -1e3);  // far outside every finite bound
  nlp.SetInitialPoint(x);
  nlp.ClipInitialPointToBounds();
  std::vector<double> clipped(n);
  nlp.InitialPoint(clipped);
  int moved = 0;
  for (int i = 0; i < n; ++i) {
    EXPECT_GE(clipped[i], xl[i]) << i;
    EXPECT_LE(clipped[i], xu[i]) << i;
    moved += clipped[i] != x[i] ? 1 : 0;
  }
  EXPECT_GT(moved, 100);  // the bounded variables came back
}

}  // namespace
}  // namespace landkit::solvers

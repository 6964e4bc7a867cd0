// landkit's interior-point solver on the real landing NLP (integration): two-stage solves of a
// few conditions converge with a clean plan checker and Ipopt's cost, a primal-dual warm start
// from its own solution takes at most 3 iterations, the budget stops a solve.
#include <cmath>

#include <gtest/gtest.h>

#include "plant/robot_loader.h"
#include "plant/srbm_params.h"
#include "solvers/planning/ipm/interior_point_solver.h"
#include "solvers/planning/landing_solver.h"

namespace landkit::solvers {
namespace {

class IpmLandingTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    model_ = new plant::RobotModel(
        plant::LoadRobotModel(LANDKIT_SOURCE_DIR "/data/robots/mini_cheetah"));
    srbm_ = new plant::SrbmParams(plant::MakeSrbmParams(*model_));
  }
  static void TearDownTestSuite() {
    delete srbm_;
    delete model_;
  }
  // Generous budget: correctness must not depend on the machine's load.
  static IpoptOptions Options(const std::string& nlp_solver) {
    IpoptOptions o = LandingIpoptDefaults();
    o.wall_time_budget = 60.0;
    o.nlp_solver = nlp_solver;
    return o;
  }
  static plant::RobotModel* model_;
  static plant::SrbmParams* srbm_;
};
plant::RobotModel* IpmLandingTest::model_ = nullptr;
plant::SrbmParams* IpmLandingTest::srbm_ = nullptr;

// Same algorithm, same arithmetic: with monotone mu the first iterates of the relaxed first
// stage equal Ipopt's (same starting point pushes, scaling, least-squares multipliers, Newton
// step, fraction to the boundary, line search) to rounding.
TEST_F(IpmLandingTest, FirstIteratesEqualIpoptMonotoneOnes) {
  LandingNlpOptions o;
  o.kinematics = false;
  LandingNlp nlp(*model_, *srbm_, o);
  FallCondition c;
  c.v_W = Eigen::Vector3d(0.3, -0.2, -3.5);
  c.rpy = Eigen::Vector3d(0.1, 0.2, 0.3);
  nlp.SetCondition(c);
  for (int iters = 1; iters <= 3; ++iters) {
    IpoptOptions io = Options("ipopt");
    io.mu_adaptive = false;
    io.max_iter = iters;
    IpoptSolver ipopt(io);
    const SolveResult a = ipopt.Solve(nlp);
    io.nlp_solver = "ipm";
    ipm::InteriorPointSolver mine(io);
    const SolveResult b = mine.Solve(nlp);
    ASSERT_EQ(a.x.size(), b.x.size());
    double dx = 0.0, dl = 0.0, dz = 0.0, lmax = 0.0;
    for (size_t i = 0; i < a.x.size(); ++i) {
      dx = std::max(dx, std::abs(a.x[i] - b.x[i]));
      dz = std::max({dz, std::abs(a.z_l[i] - b.z_l[i]), std::abs(a.z_u[i] - b.z_u[i])});
    }
    for (size_t j = 0; j < a.lambda.size(); ++j) {
      dl = std::max(dl, std::abs(a.lambda[j] - b.lambda[j]));
      lmax = std::max(lmax, std::abs(a.lambda[j]));
    }
    EXPECT_GT(lmax, 1e-3);  // the multipliers compared are real ones, not zeroed
    EXPECT_LT(dx, 1e-8) << iters << " iterations";
    EXPECT_LT(dl, 1e-7 * std::max(1.0, lmax)) << iters << " iterations";
    EXPECT_LT(dz, 1e-7) << iters << " iterations";
  }
}

TEST_F(IpmLandingTest, TwoStageSolvesPassThePlanCheckerWithIpoptsCost) {
  LandingNlpOptions o;
  LandingSolver ipm(*model_, *srbm_, o, Options("ipm"));
  LandingSolver ipopt(*model_, *srbm_, o, Options("ipopt"));
  FallCondition conditions[3];
  conditions[0].v_W = Eigen::Vector3d(0, 0, -3.0);
  conditions[1].v_W = Eigen::Vector3d(0, 0, -3.0);
  conditions[1].rpy = Eigen::Vector3d(0.0, 0.5, 0.0);
  conditions[2].v_W = Eigen::Vector3d(0.5, -0.3, -4.0);
  conditions[2].rpy = Eigen::Vector3d(0.2, -0.2, 0.3);
  conditions[2].omega_B = Eigen::Vector3d(0.3, -0.2, 0.4);
  for (int i = 0; i < 3; ++i) {
    const LandingSolveResult r = ipm.Solve(conditions[i], StartKind::kTwoStage);
    ASSERT_EQ(r.status, SolveStatus::kConverged) << "condition " << i << ": " << r.message;
    ASSERT_EQ(r.stages.size(), 2u);
    EXPECT_EQ(r.stages[0].status, SolveStatus::kConverged) << r.stages[0].message;
    EXPECT_TRUE(r.check.ok) << "condition " << i << ": " << r.check.message;
    EXPECT_LT(r.check.max_violation, 1e-3);
    const LandingSolveResult ref = ipopt.Solve(conditions[i], StartKind::kTwoStage);
    ASSERT_EQ(ref.status, SolveStatus::kConverged) << ref.message;
    const double c = r.stages.back().cost, c_ref = ref.stages.back().cost;
    // Both are local solutions to tol 1e-4 of the same NLP from the same start.
    EXPECT_NEAR(c, c_ref, 0.05 * std::abs(c_ref) + 1e-3) << "condition " << i;
  }
}

TEST_F(IpmLandingTest, PrimalDualWarmStartFromItsOwnSolutionTakesAtMostThreeIterations) {
  LandingNlpOptions o;
  o.objective = Objective::kRegularized;
  LandingSolver solver(*model_, *srbm_, o, Options("ipm"));
  FallCondition c;
  c.v_W = Eigen::Vector3d(0, 0, -3.0);
  c.rpy = Eigen::Vector3d(0.0, 0.3, 0.0);
  const LandingSolveResult base = solver.Solve(c, StartKind::kTwoStage);
  ASSERT_TRUE(base.Ok()) << base.message << " / " << base.check.message;
  const LandingWarmStart warm = WarmStartFromSolution(base);
  const LandingSolveResult again = solver.Solve(c, StartKind::kWarm, &warm);
  ASSERT_TRUE(again.Ok()) << again.message;
  EXPECT_LE(again.iterations, 3);
  EXPECT_LT((again.plan.x - base.plan.x).cwiseAbs().maxCoeff(), 1e-3);
}

TEST_F(IpmLandingTest, BudgetAndCancelStopALandingSolve) {
  LandingNlpOptions o;
  IpoptOptions io = Options("ipm");
  io.wall_time_budget = 0.0;
  FallCondition c;
  c.v_W = Eigen::Vector3d(0, 0, -3.0);
  const LandingSolveResult r = SolveLanding(*model_, *srbm_, o, c, StartKind::kCold, io);
  EXPECT_EQ(r.status, SolveStatus::kBudgetExceeded) << r.message;
  EXPECT_LE(r.iterations, 1);

  std::atomic<bool> cancel{true};
  LandingSolver solver(*model_, *srbm_, o, Options("ipm"));
  solver.SetCancelFlag(&cancel);
  const LandingSolveResult rc = solver.Solve(c, StartKind::kTwoStage);
  EXPECT_EQ(rc.status, SolveStatus::kFailed);
  EXPECT_TRUE(rc.stages.back().cancelled);
}

}  // namespace
}  // namespace landkit::solvers

// Tests of the landing solve driver on the full landing NLP (integration: real Ipopt solves).
#include "solvers/planning/landing_solver.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "tests/common/mini_cheetah.h"
#include "toolkit/common/error.h"

namespace landkit::solvers {
namespace {

class LandingSolverTest : public ::testing::Test {
 protected:
  static FallCondition Level(double vz) {
    FallCondition c;
    c.v_W = Eigen::Vector3d(0, 0, vz);
    return c;
  }
  // The NLP's terminal bounds with the checker's tolerance.
  static void ExpectTerminalInBounds(const LandingNlpOptions& o, const LandingPlan& plan) {
    const int last = static_cast<int>(plan.x.cols()) - 1;
    const double tol = 1e-3;
    EXPECT_GE(plan.x(2, last), o.terminal_z_min - tol);
    EXPECT_LE(std::abs(plan.x(3, last)), o.terminal_roll_pitch_max + tol);
    EXPECT_LE(std::abs(plan.x(4, last)), o.terminal_roll_pitch_max + tol);
    for (int i = 6; i < 9; ++i) EXPECT_LE(std::abs(plan.x(i, last)), o.terminal_omega_max + tol);
  }
  // Correctness tests must not depend on the machine's load: a generous budget (speed is
  // measured by `landkit bench-solve`).
  static IpoptOptions TestIpopt() {
    IpoptOptions o = LandingIpoptDefaults();
    o.wall_time_budget = 60.0;
    return o;
  }
  const plant::RobotModel* model_ = &landkit::testing::MiniCheetahModel();
  const plant::SrbmParams* srbm_ = &landkit::testing::MiniCheetahSrbm();
};

TEST_F(LandingSolverTest, IpoptDerivativeCheckerIsCleanOnLandingNlp) {
  for (bool kinematics : {false, true}) {
    // Ipopt 3.11's derivative checker compares densely (minutes for the 972-variable NLP),
    // so it runs on the same families over a 6-knot grid (same element code, 252 variables).
    LandingNlpOptions o;
    o.kinematics = kinematics;
    o.dt = {0.05, 0.02, 0.02, 0.05, 0.2};
    LandingNlp nlp(*model_, *srbm_, o);
    FallCondition c;
    c.rpy = Eigen::Vector3d(0.2, -0.3, 0.4);
    c.omega_B = Eigen::Vector3d(0.5, -0.4, 0.3);
    c.v_W = Eigen::Vector3d(0.7, -0.5, -3.5);
    nlp.SetCondition(c);
    // A generic point: the physical guess with seeded perturbations (so no product term
    // vanishes identically), then the derivative checker before iteration 0.
    std::vector<double> x = nlp.PhysicalGuess();
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-0.05, 0.05);
    for (double& v : x) v += u(rng);
    nlp.SetInitialPoint(x);
    IpoptOptions io = LandingIpoptDefaults();
    io.derivative_test = true;
    // Ipopt's forward differences (perturbation 1e-8) reach ~1e-4 relative error on exact
    // unit entries of the linear dynamics rows; a wrong derivative is off by O(1).
    io.derivative_test_tol = 1e-3;
    io.max_iter = 0;
    io.wall_time_budget = 600.0;
    IpoptSolver solver(io);
    const SolveResult r = solver.Solve(nlp);
    EXPECT_EQ(r.derivative_test_errors, 0)
        << "kinematics=" << kinematics << "\n" << r.derivative_test_report.substr(0, 4000);
  }
}

TEST_F(LandingSolverTest, LevelDropConvergesWithAllFeetAtFirstContactKnot) {
  LandingNlpOptions o;
  const LandingSolveResult r =
      SolveLanding(*model_, *srbm_, o, Level(-3.0), StartKind::kTwoStage, TestIpopt());
  ASSERT_EQ(r.status, SolveStatus::kConverged) << r.message;
  ASSERT_EQ(r.stages.size(), 2u);
  EXPECT_TRUE(r.check.ok) << r.check.message;
  // The initial-height construction puts the expected touchdown right after the first
  // interval: a level drop lands on all four feet there.
  for (int leg = 0; leg < 4; ++leg) {
    EXPECT_EQ(r.check.first_contact_knot[leg], 1) << "leg " << leg;
  }
  ExpectTerminalInBounds(o, r.plan);
  EXPECT_LT(r.check.max_violation, 1e-3);
}

TEST_F(LandingSolverTest, NoseDownDropLandsOnFrontLegsFirst) {
  LandingNlpOptions o;
  FallCondition c = Level(-3.0);
  c.rpy = Eigen::Vector3d(0.0, 0.5, 0.0);  // +pitch = nose down (ZYX, y left)
  const LandingSolveResult r =
      SolveLanding(*model_, *srbm_, o, c, StartKind::kTwoStage, TestIpopt());
  ASSERT_EQ(r.status, SolveStatus::kConverged) << r.message;
  EXPECT_TRUE(r.check.ok) << r.check.message;
  const auto& k = r.check.first_contact_knot;
  for (int leg = 0; leg < 4; ++leg) ASSERT_GE(k[leg], 0) << "leg " << leg << " never lands";
  const int front = std::min(k[0], k[1]);
  const int hind = std::min(k[2], k[3]);
  EXPECT_LT(front, hind) << "front " << k[0] << "," << k[1] << " hind " << k[2] << "," << k[3];
  EXPECT_LE(std::max(k[0], k[1]), hind);
  ExpectTerminalInBounds(o, r.plan);
}

// A strongly nose-up, sideways fall: with the knot-0 feet fixed straight below the hips the
// knot-0 FK rows need joint angles past their limits (Ipopt ends infeasible); free knot-0
// feet make it a regular problem.
TEST_F(LandingSolverTest, FreeInitialFeetSolveAStronglyPitchedFall) {
  LandingNlpOptions o;
  o.objective = Objective::kRegularized;
  o.free_initial_feet = true;
  FallCondition c;
  c.rpy = Eigen::Vector3d(0.04, -1.25, 0.0);
  c.omega_B = Eigen::Vector3d(0.49, -0.20, 0.0);
  c.v_W = Eigen::Vector3d(1.01, -1.09, -3.0);
  const LandingSolveResult r =
      SolveLanding(*model_, *srbm_, o, c, StartKind::kTwoStage, TestIpopt());
  ASSERT_EQ(r.status, SolveStatus::kConverged) << r.message;
  EXPECT_TRUE(r.check.ok) << r.check.message;
  const InitialState init = MakeInitialState(*srbm_, o, c);
  const double lowest = LowestInitialFoot(init);
  double moved = 0.0;
  for (int l = 0; l < 4; ++l) {
    EXPECT_GE(r.plan.c(3 * l + 2, 0), lowest - 1e-6) << "leg " << l;
    moved = std::max(moved, (r.plan.c.block<3, 1>(3 * l, 0) - init.c0.segment<3>(3 * l)).norm());
  }
  EXPECT_GT(moved, 0.02);  // the nominal knot-0 feet were out of reach
  ExpectTerminalInBounds(o, r.plan);
}

TEST_F(LandingSolverTest, ConvergedSolutionsPassThePlanChecker) {
  LandingNlpOptions o;
  LandingSolver solver(*model_, *srbm_, o, TestIpopt());
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int converged = 0;
  for (int i = 0; i < 4; ++i) {
    FallCondition c;
    c.rpy = Eigen::Vector3d(0.3 * u(rng), 0.4 * u(rng), 0.5 * u(rng));
    c.omega_B = Eigen::Vector3d(0.5 * u(rng), 0.5 * u(rng), 0.5 * u(rng));
    c.v_W = Eigen::Vector3d(0.8 * u(rng), 0.8 * u(rng), -4.0 + 1.5 * u(rng));
    const LandingSolveResult r = solver.Solve(c, StartKind::kTwoStage);
    if (r.status != SolveStatus::kConverged) {
      ADD_FAILURE() << "sample " << i << " did not converge: " << r.message;
      continue;
    }
    ++converged;
    EXPECT_TRUE(r.check.ok) << "sample " << i << ": " << r.check.message;
    for (size_t f = 0; f < r.nlp_family_violation.size(); ++f) {
      EXPECT_LT(r.nlp_family_violation[f], 1e-3) << NlpFamilyName(static_cast<int>(f));
    }
  }
  EXPECT_GE(converged, 3);
}

TEST_F(LandingSolverTest, WarmStartFromNearbySolutionReusesStructureAndIsCheaper) {
  LandingNlpOptions o;
  LandingSolver solver(*model_, *srbm_, o, TestIpopt());
  FallCondition c = Level(-3.0);
  c.rpy = Eigen::Vector3d(0.1, 0.2, 0.0);
  const LandingSolveResult base = solver.Solve(c, StartKind::kTwoStage);
  ASSERT_EQ(base.status, SolveStatus::kConverged) << base.message;
  FallCondition near = c;
  near.rpy += Eigen::Vector3d(0.01, -0.01, 0.01);
  near.v_W.z() -= 0.05;
  LandingWarmStart warm{base.plan, {}, {}, {}};
  const LandingSolveResult hot = solver.Solve(near, StartKind::kWarm, &warm);
  ASSERT_EQ(hot.status, SolveStatus::kConverged) << hot.message;
  ASSERT_EQ(hot.stages.size(), 1u);
  EXPECT_TRUE(hot.stages[0].reoptimized);
  EXPECT_LT(hot.iterations, base.iterations);
  EXPECT_TRUE(hot.check.ok) << hot.check.message;
}

// The regularized objective has a unique optimum whose multipliers mean something: started
// from its own primal-dual solution, Ipopt needs (almost) no iterations; and the re-plan warm
// start of a condition 0.1 s later converges from the previous plan.
TEST_F(LandingSolverTest, PrimalDualWarmStartFromItsOwnSolutionNeedsAFewIterations) {
  LandingNlpOptions o;
  o.objective = Objective::kRegularized;
  LandingSolver solver(*model_, *srbm_, o, TestIpopt());
  FallCondition c = Level(-3.0);
  c.rpy = Eigen::Vector3d(0.0, 0.3, 0.0);
  const LandingSolveResult base = solver.Solve(c, StartKind::kTwoStage);
  ASSERT_TRUE(base.Ok()) << base.message << " / " << base.check.message;
  const LandingWarmStart warm = WarmStartFromSolution(base);
  const LandingSolveResult again = solver.Solve(c, StartKind::kWarm, &warm);
  ASSERT_TRUE(again.Ok()) << again.message;
  EXPECT_LE(again.iterations, 3);
  EXPECT_LT((again.plan.x - base.plan.x).cwiseAbs().maxCoeff(), 1e-3);

  FallCondition later = c;
  later.v_W.z() -= srbm_->gravity * 0.1;
  const LandingWarmStart replan = MakeReplanWarmStart(*srbm_, o, base, later, 0.0);
  const InitialState init = MakeInitialState(*srbm_, o, later);
  EXPECT_EQ(replan.plan.x.col(0), init.x0);
  EXPECT_EQ(replan.plan.c.col(0), init.c0);
  EXPECT_EQ(replan.lambda.size(), base.lambda.size());
  const LandingSolveResult next = solver.Solve(later, StartKind::kWarm, &replan);
  EXPECT_TRUE(next.Ok()) << next.message << " / " << next.check.message;
  EXPECT_THROW(MakeReplanWarmStart(*srbm_, o, base, later, -1.0), common::ConfigError);
}

// The regularized objective has isolated optima: a primal start a few millimetres,
// percent and centiradians away from a solution (no multipliers, Ipopt's normal
// initialization) converges back to the same plan (the terminal-only cost has a manifold of
// optima instead; bench-solve --uniqueness measures both).
TEST_F(LandingSolverTest, RegularizedOptimumIsIsolated) {
  LandingNlpOptions o;
  o.objective = Objective::kRegularized;
  IpoptOptions ip = TestIpopt();
  ip.tol = 1e-6;  // agreement to 1e-3 needs the optimum resolved below Ipopt's default 1e-4
  LandingSolver solver(*model_, *srbm_, o, ip);
  FallCondition c = Level(-3.0);
  c.rpy = Eigen::Vector3d(0.1, 0.2, 0.0);
  c.v_W = Eigen::Vector3d(0.3, -0.2, -3.0);
  const LandingSolveResult base = solver.Solve(c, StartKind::kTwoStage);
  ASSERT_TRUE(base.Ok()) << base.message << " / " << base.check.message;
  LandingWarmStart w;
  w.plan = base.plan;
  for (int k = 1; k < w.plan.c.cols(); ++k)
    for (int e = 0; e < 12; ++e) {
      const double sign = (k + e) % 2 == 0 ? 1.0 : -1.0;
      if (e % 3 != 2) w.plan.c(e, k) += 0.005 * sign;
      w.plan.f(e, k) *= 1.0 + 0.05 * sign;
      w.plan.q(e, k) += 0.02 * sign;
    }
  const LandingSolveResult again = solver.Solve(c, StartKind::kWarm, &w);
  ASSERT_TRUE(again.Ok()) << again.message << " / " << again.check.message;
  double worst = 0.0;
  for (int i = 0; i < 12; ++i) {
    const double scale = std::max(1.0, base.plan.x.row(i).cwiseAbs().maxCoeff());
    worst = std::max(worst, (base.plan.x.row(i) - again.plan.x.row(i)).cwiseAbs().maxCoeff() / scale);
  }
  EXPECT_LT(worst, 1e-3);
}

// In the heading frame the same fall at another yaw is the same problem: the plan is the
// first one rotated about the vertical.
TEST_F(LandingSolverTest, HeadingFrameMakesThePlanIndependentOfYaw) {
  LandingNlpOptions o;
  ASSERT_TRUE(o.heading_frame);
  LandingSolver solver(*model_, *srbm_, o, TestIpopt());
  FallCondition a;
  a.rpy = Eigen::Vector3d(0.1, -0.2, 0.0);
  a.omega_B = Eigen::Vector3d(0.2, 0.1, -0.3);
  a.v_W = Eigen::Vector3d(0.6, -0.4, -3.0);
  const double yaw = 1.1;
  FallCondition b = a;
  b.rpy.z() = yaw;
  b.v_W = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * a.v_W;
  const LandingSolveResult ra = solver.Solve(a, StartKind::kTwoStage);
  const LandingSolveResult rb = solver.Solve(b, StartKind::kTwoStage);
  ASSERT_TRUE(ra.Ok()) << ra.message;
  ASSERT_TRUE(rb.Ok()) << rb.message;
  EXPECT_EQ(ra.iterations, rb.iterations);
  const LandingPlan rotated = RotatePlanYaw(ra.plan, yaw);
  EXPECT_LT((rotated.x - rb.plan.x).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((rotated.c - rb.plan.c).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((rotated.f - rb.plan.f).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_NEAR(rb.heading_yaw, yaw, 1e-15);
}

TEST_F(LandingSolverTest, BadInputsThrowConfigError) {
  LandingNlpOptions o;
  LandingSolver solver(*model_, *srbm_, o, TestIpopt());
  FallCondition c = Level(-3.0);
  c.v_W.z() = std::nan("");
  EXPECT_THROW(solver.Solve(c, StartKind::kCold), common::ConfigError);
  EXPECT_THROW(solver.Solve(Level(-3.0), StartKind::kWarm, nullptr), common::ConfigError);
  EXPECT_THROW(ParseStartKind("hot"), common::ConfigError);
  EXPECT_EQ(ParseStartKind("two_stage"), StartKind::kTwoStage);
  EXPECT_EQ(ParseStartKind("two-stage"), StartKind::kTwoStage);  // deprecated, still accepted
  for (StartKind k : {StartKind::kCold, StartKind::kTwoStage, StartKind::kWarm})
    EXPECT_EQ(ParseStartKind(StartKindName(k)), k);
}

}  // namespace
}  // namespace landkit::solvers

// Tests of the Ipopt adapter on small textbook problems with known answers.
#include "solvers/planning/ipopt_solver.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "tests/solvers/planning/test_nlps.h"
#include "toolkit/common/error.h"

namespace landkit::solvers {
namespace {

using test_nlps::Hs071;
using test_nlps::InfeasibleToy;

IpoptOptions TightOptions() {
  IpoptOptions o;
  o.tol = 1e-9;
  o.constr_viol_tol = 1e-9;
  o.acceptable_iter = 0;
  o.mu_adaptive = false;
  return o;
}

TEST(IpoptSolver, Hs071ConvergesToKnownOptimum) {
  Hs071 nlp;
  IpoptSolver solver(TightOptions());
  const SolveResult r = solver.Solve(nlp);
  ASSERT_EQ(r.status, SolveStatus::kConverged) << r.message;
  EXPECT_NEAR(r.cost, 17.014017145, 1e-6);
  EXPECT_NEAR(r.x[0], 1.0, 1e-6);
  EXPECT_NEAR(r.x[1], 4.742999637, 1e-6);
  EXPECT_NEAR(r.x[2], 3.821149984, 1e-6);
  EXPECT_NEAR(r.x[3], 1.379408293, 1e-6);
  // Ipopt relaxes bounds by bound_relax_factor (1e-8 relative): x0 may sit 1e-8 below 1.
  EXPECT_LT(r.max_violation, 1e-7);
  EXPECT_GT(r.iterations, 0);
  EXPECT_GT(r.num_hessian_evals, 0);
  EXPECT_GT(r.wall_time, 0.0);
  EXPECT_GE(r.time_linear_solver, 0.0);
  // Multipliers of the active inequality are nonzero at the optimum.
  ASSERT_EQ(r.lambda.size(), 2u);
  EXPECT_GT(std::abs(r.lambda[0]), 1e-3);
}

TEST(IpoptSolver, ZeroBudgetReturnsBudgetExceededWithIterate) {
  Hs071 nlp;
  IpoptOptions o = TightOptions();
  o.wall_time_budget = 0.0;
  IpoptSolver solver(o);
  const SolveResult r = solver.Solve(nlp);
  EXPECT_EQ(r.status, SolveStatus::kBudgetExceeded) << r.message;
  ASSERT_EQ(r.x.size(), 4u);
  for (double v : r.x) EXPECT_TRUE(std::isfinite(v));
  EXPECT_LE(r.iterations, 1);
  EXPECT_GT(r.max_violation, 0.0);  // the starting point violates sum x^2 = 40
}

TEST(IpoptSolver, MaxIterIsBudgetExceeded) {
  Hs071 nlp;
  IpoptOptions o = TightOptions();
  o.max_iter = 2;
  IpoptSolver solver(o);
  const SolveResult r = solver.Solve(nlp);
  EXPECT_EQ(r.status, SolveStatus::kBudgetExceeded) << r.message;
  EXPECT_EQ(r.iterations, 2);
}

TEST(IpoptSolver, InfeasibleToyIsInfeasible) {
  InfeasibleToy nlp;
  IpoptSolver solver(TightOptions());
  const SolveResult r = solver.Solve(nlp);
  EXPECT_EQ(r.status, SolveStatus::kInfeasible) << r.message;
  EXPECT_GT(r.max_violation, 0.1);
}

TEST(IpoptSolver, ReSolveReusesStructureAndMatchesFreshSolve) {
  Hs071 nlp;
  nlp.fixed_x3 = 1.5;
  IpoptSolver solver(TightOptions());
  const SolveResult first = solver.Solve(nlp);
  ASSERT_EQ(first.status, SolveStatus::kConverged) << first.message;
  EXPECT_FALSE(first.reoptimized);
  // New data, same structure: a different fixed value and a different equality right side.
  nlp.fixed_x3 = 2.0;
  nlp.rhs = 38.0;
  const SolveResult again = solver.Solve(nlp);
  ASSERT_EQ(again.status, SolveStatus::kConverged) << again.message;
  EXPECT_TRUE(again.reoptimized);
  EXPECT_DOUBLE_EQ(again.x[3], 2.0);

  Hs071 fresh_nlp;
  fresh_nlp.fixed_x3 = 2.0;
  fresh_nlp.rhs = 38.0;
  IpoptSolver fresh(TightOptions());
  const SolveResult ref = fresh.Solve(fresh_nlp);
  ASSERT_EQ(ref.status, SolveStatus::kConverged) << ref.message;
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(again.x[i], ref.x[i], 1e-7) << i;
  EXPECT_NEAR(again.cost, ref.cost, 1e-7);
  EXPECT_LT(again.max_violation, 1e-6);
  EXPECT_NEAR(again.max_violation, ref.max_violation, 1e-7);
}

TEST(IpoptSolver, WarmStartWithMultipliersFromSolutionIsFast) {
  Hs071 nlp;
  IpoptSolver solver(TightOptions());
  const SolveResult cold = solver.Solve(nlp);
  ASSERT_EQ(cold.status, SolveStatus::kConverged);
  WarmStart warm{cold.x, cold.lambda, cold.z_l, cold.z_u};
  warm.mu_init = 1e-9;
  const SolveResult hot = solver.Solve(nlp, &warm);
  ASSERT_EQ(hot.status, SolveStatus::kConverged) << hot.message;
  EXPECT_LT(hot.iterations, cold.iterations);
  EXPECT_NEAR(hot.cost, cold.cost, 1e-7);
}

TEST(IpoptSolver, DerivativeCheckerCleanOnCorrectAndFlagsBrokenHessian) {
  IpoptOptions o = TightOptions();
  o.derivative_test = true;
  o.max_iter = 0;
  IpoptSolver solver(o);
  Hs071 good;
  const SolveResult r = solver.Solve(good);
  EXPECT_EQ(r.derivative_test_errors, 0) << r.derivative_test_report;
  Hs071 bad;
  bad.broken_hessian = true;
  const SolveResult rb = solver.Solve(bad);
  EXPECT_GT(rb.derivative_test_errors, 0) << rb.derivative_test_report;
}

TEST(IpoptSolver, InvalidOptionsThrowConfigError) {
  IpoptOptions o;
  o.tol = -1.0;
  EXPECT_THROW(IpoptSolver{o}, common::ConfigError);
  o = IpoptOptions{};
  o.wall_time_budget = std::nan("");
  EXPECT_THROW(o.Validate(), common::ConfigError);
  o = IpoptOptions{};
  o.linear_solver = "ma57";
  EXPECT_THROW(o.Validate(), common::ConfigError);
  o = IpoptOptions{};
  o.extra["no_such_ipopt_option"] = "1";
  IpoptSolver s(o);
  Hs071 nlp;
  EXPECT_THROW(s.Solve(nlp), common::ConfigError);
  o.extra.clear();
  o.extra["max_iter"] = "ten";
  s.set_options(o);
  EXPECT_THROW(s.Solve(nlp), common::ConfigError);
}

TEST(IpoptSolver, ExtraOptionsAreApplied) {
  IpoptOptions o = TightOptions();
  o.extra["max_iter"] = "1";
  IpoptSolver solver(o);
  Hs071 nlp;
  const SolveResult r = solver.Solve(nlp);
  EXPECT_EQ(r.status, SolveStatus::kBudgetExceeded);
  EXPECT_EQ(r.iterations, 1);
}

}  // namespace
}  // namespace landkit::solvers

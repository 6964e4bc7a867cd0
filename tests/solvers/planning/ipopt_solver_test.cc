// Tests of the Ipopt adapter on small textbook problems with known answers.
#include "solvers/planning/ipopt_solver.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "toolkit/common/error.h"

namespace landkit::solvers {
namespace {

// Hock-Schittkowski problem 71:
//   min x0 x3 (x0 + x1 + x2) + x2  s.t.  x0 x1 x2 x3 >= 25,  sum x_i^2 = rhs,  1 <= x <= 5.
// With rhs = 40 the optimum is x* = (1, 4.7429996, 3.8211499, 1.3794082), f* = 17.0140173.
// Optionally x3 is fixed (x_l = x_u) to exercise fixed-variable handling on re-solves, and the
// Hessian can be deliberately broken to check that the derivative checker catches it.
class Hs071 : public SparseNlp {
 public:
  double rhs = 40.0;
  double fixed_x3 = 0.0;  // 0 = free
  bool broken_hessian = false;

  NlpSizes Sizes() const override { return {4, 2, 8, 10}; }
  void Bounds(std::span<double> x_l, std::span<double> x_u, std::span<double> g_l,
              std::span<double> g_u) const override {
    for (int i = 0; i < 4; ++i) {
      x_l[i] = 1.0;
      x_u[i] = 5.0;
    }
    if (fixed_x3 > 0.0) x_l[3] = x_u[3] = fixed_x3;
    g_l[0] = 25.0;
    g_u[0] = 1e20;
    g_l[1] = g_u[1] = rhs;
  }
  void InitialPoint(std::span<double> x) const override {
    x[0] = 1.0;
    x[1] = 5.0;
    x[2] = 5.0;
    x[3] = fixed_x3 > 0.0 ? fixed_x3 : 1.0;
  }
  double Objective(std::span<const double> x) override {
    return x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2];
  }
  void ObjectiveGradient(std::span<const double> x, std::span<double> g) override {
    g[0] = x[3] * (2 * x[0] + x[1] + x[2]);
    g[1] = x[0] * x[3];
    g[2] = x[0] * x[3] + 1.0;
    g[3] = x[0] * (x[0] + x[1] + x[2]);
  }
  void Constraints(std::span<const double> x, std::span<double> g) override {
    g[0] = x[0] * x[1] * x[2] * x[3];
    g[1] = x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3];
  }
  void JacobianStructure(std::span<int> rows, std::span<int> cols) const override {
    for (int k = 0; k < 8; ++k) {
      rows[k] = k / 4;
      cols[k] = k % 4;
    }
  }
  void JacobianValues(std::span<const double> x, std::span<double> v) override {
    v[0] = x[1] * x[2] * x[3];
    v[1] = x[0] * x[2] * x[3];
    v[2] = x[0] * x[1] * x[3];
    v[3] = x[0] * x[1] * x[2];
    for (int i = 0; i < 4; ++i) v[4 + i] = 2.0 * x[i];
  }
  // Lower triangle, row-major: (0,0) (1,0) (1,1) (2,0) (2,1) (2,2) (3,0) (3,1) (3,2) (3,3).
  void HessianStructure(std::span<int> rows, std::span<int> cols) const override {
    int k = 0;
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c <= r; ++c) {
        rows[k] = r;
        cols[k] = c;
        ++k;
      }
    }
  }
  void HessianValues(std::span<const double> x, double s, std::span<const double> l,
                     std::span<double> v) override {
    v[0] = s * 2 * x[3] + l[1] * 2;
    v[1] = s * x[3] + l[0] * x[2] * x[3];
    v[2] = l[1] * 2;
    v[3] = s * x[3] + l[0] * x[1] * x[3];
    v[4] = l[0] * x[0] * x[3];
    v[5] = l[1] * 2;
    v[6] = s * (2 * x[0] + x[1] + x[2]) + l[0] * x[1] * x[2];
    v[7] = s * x[0] + l[0] * x[0] * x[2];
    v[8] = s * x[0] + l[0] * x[0] * x[1];
    v[9] = l[1] * 2;
    if (broken_hessian) v[4] *= 1.5;
  }
};

// x0^2 + x1^2 <= 1 and x0 + x1 >= 3 cannot both hold.
class InfeasibleToy : public SparseNlp {
 public:
  NlpSizes Sizes() const override { return {2, 2, 4, 2}; }
  void Bounds(std::span<double> x_l, std::span<double> x_u, std::span<double> g_l,
              std::span<double> g_u) const override {
    x_l[0] = x_l[1] = -1e20;
    x_u[0] = x_u[1] = 1e20;
    g_l[0] = -1e20;
    g_u[0] = 1.0;
    g_l[1] = 3.0;
    g_u[1] = 1e20;
  }
  void InitialPoint(std::span<double> x) const override { x[0] = x[1] = 0.2; }
  double Objective(std::span<const double> x) override { return (x[0] - 1) * (x[0] - 1); }
  void ObjectiveGradient(std::span<const double> x, std::span<double> g) override {
    g[0] = 2 * (x[0] - 1);
    g[1] = 0.0;
  }
  void Constraints(std::span<const double> x, std::span<double> g) override {
    g[0] = x[0] * x[0] + x[1] * x[1];
    g[1] = x[0] + x[1];
  }
  void JacobianStructure(std::span<int> rows, std::span<int> cols) const override {
    const int r[4] = {0, 0, 1, 1}, c[4] = {0, 1, 0, 1};
    for (int k = 0; k < 4; ++k) {
      rows[k] = r[k];
      cols[k] = c[k];
    }
  }
  void JacobianValues(std::span<const double> x, std::span<double> v) override {
    v[0] = 2 * x[0];
    v[1] = 2 * x[1];
    v[2] = 1.0;
    v[3] = 1.0;
  }
  void HessianStructure(std::span<int> rows, std::span<int> cols) const override {
    rows[0] = cols[0] = 0;
    rows[1] = cols[1] = 1;
  }
  void HessianValues(std::span<const double>, double s, std::span<const double> l,
                     std::span<double> v) override {
    v[0] = 2 * s + 2 * l[0];
    v[1] = 2 * l[0];
  }
};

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

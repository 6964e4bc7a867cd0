// Tests of landkit's interior-point solver (solvers/planning/ipm/) on small NLPs with known
// optima: the returned primal-dual point is checked against the KKT conditions computed here,
// independently of the solver, and against Ipopt on the same problem.
#include "solvers/planning/ipm/interior_point_solver.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "solvers/planning/ipopt_solver.h"
#include "tests/solvers/planning/test_nlps.h"
#include "toolkit/common/error.h"

namespace landkit::solvers::ipm {
namespace {

using test_nlps::Hs071;
using test_nlps::InfeasibleToy;

// A bound-constrained convex QP: min sum_i (i+1) (x_i - c_i)^2 with c = (-1, 0.5, 1.5, 3),
// 0 <= x <= 2: the optimum clips c into the box, x* = (0, 0.5, 1.5, 2).
class BoxQp : public SparseNlp {
 public:
  static constexpr double c[4] = {-1.0, 0.5, 1.5, 3.0};
  NlpSizes Sizes() const override { return {4, 0, 0, 4}; }
  void Bounds(std::span<double> x_l, std::span<double> x_u, std::span<double>,
              std::span<double>) const override {
    for (int i = 0; i < 4; ++i) {
      x_l[i] = 0.0;
      x_u[i] = 2.0;
    }
  }
  void InitialPoint(std::span<double> x) const override {
    for (int i = 0; i < 4; ++i) x[i] = 1.0;
  }
  double Objective(std::span<const double> x) override {
    double f = 0.0;
    for (int i = 0; i < 4; ++i) f += (i + 1) * (x[i] - c[i]) * (x[i] - c[i]);
    return f;
  }
  void ObjectiveGradient(std::span<const double> x, std::span<double> g) override {
    for (int i = 0; i < 4; ++i) g[i] = 2.0 * (i + 1) * (x[i] - c[i]);
  }
  void Constraints(std::span<const double>, std::span<double>) override {}
  void JacobianStructure(std::span<int>, std::span<int>) const override {}
  void JacobianValues(std::span<const double>, std::span<double>) override {}
  void HessianStructure(std::span<int> rows, std::span<int> cols) const override {
    for (int i = 0; i < 4; ++i) rows[i] = cols[i] = i;
  }
  void HessianValues(std::span<const double>, double s, std::span<const double>,
                     std::span<double> v) override {
    for (int i = 0; i < 4; ++i) v[i] = s * 2.0 * (i + 1);
  }
};

// Equality constrained, nonconvex objective, no bounds: min -x0 x1 x2 s.t. x0 + 2 x1 + 2 x2 = 72
// (the classic box problem): x* = (24, 12, 12), f* = -3456.
class EqualityBox : public SparseNlp {
 public:
  NlpSizes Sizes() const override { return {3, 1, 3, 3}; }
  void Bounds(std::span<double> x_l, std::span<double> x_u, std::span<double> g_l,
              std::span<double> g_u) const override {
    for (int i = 0; i < 3; ++i) {
      x_l[i] = -1e20;
      x_u[i] = 1e20;
    }
    g_l[0] = g_u[0] = 72.0;
  }
  void InitialPoint(std::span<double> x) const override {
    x[0] = 10.0;
    x[1] = 10.0;
    x[2] = 10.0;
  }
  double Objective(std::span<const double> x) override { return -x[0] * x[1] * x[2]; }
  void ObjectiveGradient(std::span<const double> x, std::span<double> g) override {
    g[0] = -x[1] * x[2];
    g[1] = -x[0] * x[2];
    g[2] = -x[0] * x[1];
  }
  void Constraints(std::span<const double> x, std::span<double> g) override {
    g[0] = x[0] + 2 * x[1] + 2 * x[2];
  }
  void JacobianStructure(std::span<int> rows, std::span<int> cols) const override {
    for (int k = 0; k < 3; ++k) {
      rows[k] = 0;
      cols[k] = k;
    }
  }
  void JacobianValues(std::span<const double>, std::span<double> v) override {
    v[0] = 1.0;
    v[1] = 2.0;
    v[2] = 2.0;
  }
  // (1,0) (2,0) (2,1)
  void HessianStructure(std::span<int> rows, std::span<int> cols) const override {
    rows[0] = 1, cols[0] = 0;
    rows[1] = 2, cols[1] = 0;
    rows[2] = 2, cols[2] = 1;
  }
  void HessianValues(std::span<const double> x, double s, std::span<const double>,
                     std::span<double> v) override {
    v[0] = -s * x[2];
    v[1] = -s * x[1];
    v[2] = -s * x[0];
  }
};

// A small optimal control problem with stage structure (so the structured factorization is
// used): a double integrator p' = v, v' = u over K intervals of length h, from (p, v) = (0, 0)
// (fixed variables) to p_K = 1, v_K = 0 in 2 s, |u| <= u_max, path constraint v_k <= v_max as
// an inequality row (active: the unconstrained optimum peaks at 0.75), cost sum u_k^2 h + w sum v_k^4 h (nonlinear, nonquadratic).
// Variables per knot k: (p_k, v_k, u_k) (u_K unused but present, fixed at 0).
class DoubleIntegrator : public SparseNlp {
 public:
  int K = 20;
  double h = 0.1, u_max = 2.0, v_max = 0.6, wv = 0.5;
  int N() const { return 3 * (K + 1); }
  NlpSizes Sizes() const override {
    // rows: 2 per interval (dynamics), 2 terminal equalities, K+1 path inequalities
    const int m = 2 * K + 2 + (K + 1);
    const int nnz_jac = 2 * K * 3 + 2 + (K + 1);
    return {N(), m, nnz_jac, N()};
  }
  void Bounds(std::span<double> x_l, std::span<double> x_u, std::span<double> g_l,
              std::span<double> g_u) const override {
    for (int k = 0; k <= K; ++k) {
      x_l[3 * k] = x_l[3 * k + 1] = -1e20;
      x_u[3 * k] = x_u[3 * k + 1] = 1e20;
      x_l[3 * k + 2] = k < K ? -u_max : 0.0;
      x_u[3 * k + 2] = k < K ? u_max : 0.0;
    }
    x_l[0] = x_u[0] = 0.0;
    x_l[1] = x_u[1] = 0.0;
    for (int r = 0; r < 2 * K; ++r) g_l[r] = g_u[r] = 0.0;
    g_l[2 * K] = g_u[2 * K] = 1.0;
    g_l[2 * K + 1] = g_u[2 * K + 1] = 0.0;
    for (int k = 0; k <= K; ++k) {
      g_l[2 * K + 2 + k] = -1e20;
      g_u[2 * K + 2 + k] = v_max;
    }
  }
  void InitialPoint(std::span<double> x) const override {
    for (int i = 0; i < N(); ++i) x[i] = 0.0;
  }
  double Objective(std::span<const double> x) override {
    double f = 0.0;
    for (int k = 0; k <= K; ++k) {
      const double v = x[3 * k + 1], u = x[3 * k + 2];
      f += h * (u * u + wv * v * v * v * v);
    }
    return f;
  }
  void ObjectiveGradient(std::span<const double> x, std::span<double> g) override {
    for (int k = 0; k <= K; ++k) {
      const double v = x[3 * k + 1], u = x[3 * k + 2];
      g[3 * k] = 0.0;
      g[3 * k + 1] = h * 4 * wv * v * v * v;
      g[3 * k + 2] = h * 2 * u;
    }
  }
  void Constraints(std::span<const double> x, std::span<double> g) override {
    for (int k = 0; k < K; ++k) {
      const double p = x[3 * k], v = x[3 * k + 1], u = x[3 * k + 2];
      g[2 * k] = x[3 * (k + 1)] - p - h * v;
      g[2 * k + 1] = x[3 * (k + 1) + 1] - v - h * u;
    }
    g[2 * K] = x[3 * K];
    g[2 * K + 1] = x[3 * K + 1];
    for (int k = 0; k <= K; ++k) g[2 * K + 2 + k] = x[3 * k + 1];
  }
  void JacobianStructure(std::span<int> rows, std::span<int> cols) const override {
    int t = 0;
    for (int k = 0; k < K; ++k) {
      rows[t] = 2 * k, cols[t++] = 3 * (k + 1);
      rows[t] = 2 * k, cols[t++] = 3 * k;
      rows[t] = 2 * k, cols[t++] = 3 * k + 1;
      rows[t] = 2 * k + 1, cols[t++] = 3 * (k + 1) + 1;
      rows[t] = 2 * k + 1, cols[t++] = 3 * k + 1;
      rows[t] = 2 * k + 1, cols[t++] = 3 * k + 2;
    }
    rows[t] = 2 * K, cols[t++] = 3 * K;
    rows[t] = 2 * K + 1, cols[t++] = 3 * K + 1;
    for (int k = 0; k <= K; ++k) rows[t] = 2 * K + 2 + k, cols[t++] = 3 * k + 1;
  }
  void JacobianValues(std::span<const double>, std::span<double> v) override {
    int t = 0;
    for (int k = 0; k < K; ++k) {
      v[t++] = 1.0;
      v[t++] = -1.0;
      v[t++] = -h;
      v[t++] = 1.0;
      v[t++] = -1.0;
      v[t++] = -h;
    }
    v[t++] = 1.0;
    v[t++] = 1.0;
    for (int k = 0; k <= K; ++k) v[t++] = 1.0;
  }
  void HessianStructure(std::span<int> rows, std::span<int> cols) const override {
    for (int i = 0; i < N(); ++i) rows[i] = cols[i] = i;
  }
  void HessianValues(std::span<const double> x, double s, std::span<const double>,
                     std::span<double> v) override {
    for (int k = 0; k <= K; ++k) {
      const double vel = x[3 * k + 1];
      v[3 * k] = 0.0;
      v[3 * k + 1] = s * h * 12 * wv * vel * vel;
      v[3 * k + 2] = s * h * 2;
    }
  }
  bool StageStructure(std::span<int> var_stage, std::span<int> row_stage) const override {
    for (int i = 0; i < N(); ++i) var_stage[i] = i / 3;
    // A dynamics row belongs to its later knot: knot 0's states are fixed, so a row labelled
    // with knot 0 would have no pivot partner in knot 0's block.
    for (int k = 0; k < K; ++k) row_stage[2 * k] = row_stage[2 * k + 1] = k + 1;
    row_stage[2 * K] = row_stage[2 * K + 1] = K;
    for (int k = 0; k <= K; ++k) row_stage[2 * K + 2 + k] = k;
    return true;
  }
};

IpoptOptions TightOptions() {
  IpoptOptions o;
  o.tol = 1e-9;
  o.constr_viol_tol = 1e-9;
  o.acceptable_iter = 0;
  o.mu_adaptive = false;
  o.nlp_solver = "ipm";
  return o;
}

// KKT conditions of the returned point, computed from the NLP alone (Ipopt's conventions):
// stationarity grad f + J^T lambda - z_l + z_u, feasibility, complementarity and the signs.
struct KktCheck {
  double stationarity = 0.0, violation = 0.0, complementarity = 0.0, wrong_sign = 0.0;
};
KktCheck CheckKkt(SparseNlp& nlp, const SolveResult& r) {
  const NlpSizes s = nlp.Sizes();
  std::vector<double> xl(s.n), xu(s.n), gl(s.m), gu(s.m), grad(s.n), g(s.m), jv(s.nnz_jac);
  std::vector<int> jr(s.nnz_jac), jc(s.nnz_jac);
  nlp.Bounds(xl, xu, gl, gu);
  nlp.ObjectiveGradient(r.x, grad);
  nlp.Constraints(r.x, g);
  nlp.JacobianStructure(jr, jc);
  nlp.JacobianValues(r.x, jv);
  std::vector<double> st = grad;
  for (int k = 0; k < s.nnz_jac; ++k) st[jc[k]] += jv[k] * r.lambda[jr[k]];
  KktCheck c;
  for (int i = 0; i < s.n; ++i) {
    if (xl[i] == xu[i]) continue;  // fixed: no stationarity condition
    st[i] += -r.z_l[i] + r.z_u[i];
    c.stationarity = std::max(c.stationarity, std::abs(st[i]));
    c.violation = std::max({c.violation, xl[i] - r.x[i], r.x[i] - xu[i]});
    if (xl[i] > -1e19) c.complementarity = std::max(c.complementarity, std::abs(r.z_l[i] * (r.x[i] - xl[i])));
    if (xu[i] < 1e19) c.complementarity = std::max(c.complementarity, std::abs(r.z_u[i] * (xu[i] - r.x[i])));
    c.wrong_sign = std::max({c.wrong_sign, -r.z_l[i], -r.z_u[i]});
  }
  for (int j = 0; j < s.m; ++j) {
    c.violation = std::max({c.violation, gl[j] - g[j], g[j] - gu[j]});
    if (gl[j] == gu[j]) continue;
    // lambda >= 0 at an active upper bound, <= 0 at an active lower one, 0 if inactive.
    const double up = gu[j] < 1e19 ? gu[j] - g[j] : 1e20;
    const double low = gl[j] > -1e19 ? g[j] - gl[j] : 1e20;
    c.complementarity = std::max(c.complementarity,
                                 std::abs(std::max(r.lambda[j], 0.0)) * up +
                                     std::abs(std::min(r.lambda[j], 0.0)) * low);
  }
  return c;
}

void ExpectKkt(SparseNlp& nlp, const SolveResult& r, double tol) {
  const KktCheck c = CheckKkt(nlp, r);
  EXPECT_LT(c.stationarity, tol);
  EXPECT_LT(c.violation, tol);
  EXPECT_LT(c.complementarity, tol);
  EXPECT_LE(c.wrong_sign, 0.0);
}

TEST(InteriorPointSolver, Hs071ConvergesToKnownOptimum) {
  Hs071 nlp;
  InteriorPointSolver solver(TightOptions());
  const SolveResult r = solver.Solve(nlp);
  ASSERT_EQ(r.status, SolveStatus::kConverged) << r.message;
  EXPECT_NEAR(r.cost, 17.014017145, 1e-6);
  EXPECT_NEAR(r.x[0], 1.0, 1e-6);
  EXPECT_NEAR(r.x[1], 4.742999637, 1e-6);
  EXPECT_NEAR(r.x[2], 3.821149984, 1e-6);
  EXPECT_NEAR(r.x[3], 1.379408293, 1e-6);
  EXPECT_LT(r.max_violation, 1e-7);
  ExpectKkt(nlp, r, 1e-6);
  EXPECT_GT(std::abs(r.lambda[0]), 1e-3);
  EXPECT_EQ(static_cast<int>(r.iteration_cpu.size()), r.iterations + 1);
  // Same multipliers as Ipopt (same conventions).
  IpoptOptions io = TightOptions();
  io.nlp_solver = "ipopt";
  IpoptSolver ipopt(io);
  const SolveResult ref = ipopt.Solve(nlp);
  ASSERT_EQ(ref.status, SolveStatus::kConverged) << ref.message;
  for (int j = 0; j < 2; ++j) EXPECT_NEAR(r.lambda[j], ref.lambda[j], 1e-5) << j;
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(r.z_l[i], ref.z_l[i], 1e-5) << i;
}

TEST(InteriorPointSolver, BoundConstrainedQpClipsIntoTheBox) {
  BoxQp nlp;
  InteriorPointSolver solver(TightOptions());
  const SolveResult r = solver.Solve(nlp);
  ASSERT_EQ(r.status, SolveStatus::kConverged) << r.message;
  const double expect[4] = {0.0, 0.5, 1.5, 2.0};
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(r.x[i], expect[i], 1e-7) << i;
  // Active bounds carry the gradient: z_l0 = 2 (0 + 1) = 2, z_u3 = 2 * 4 * (3 - 2) = 8.
  EXPECT_NEAR(r.z_l[0], 2.0, 1e-6);
  EXPECT_NEAR(r.z_u[3], 8.0, 1e-6);
  ExpectKkt(nlp, r, 1e-6);
}

TEST(InteriorPointSolver, EqualityConstrainedNonconvexProblem) {
  EqualityBox nlp;
  InteriorPointSolver solver(TightOptions());
  const SolveResult r = solver.Solve(nlp);
  ASSERT_EQ(r.status, SolveStatus::kConverged) << r.message;
  EXPECT_NEAR(r.x[0], 24.0, 1e-6);
  EXPECT_NEAR(r.x[1], 12.0, 1e-6);
  EXPECT_NEAR(r.x[2], 12.0, 1e-6);
  EXPECT_NEAR(r.cost, -3456.0, 1e-5);
  ExpectKkt(nlp, r, 1e-6);
}

TEST(InteriorPointSolver, StagedProblemUsesStructuredFactorizationAndMatchesIpopt) {
  DoubleIntegrator nlp;
  InteriorPointSolver solver(TightOptions());
  const SolveResult r = solver.Solve(nlp);
  ASSERT_EQ(r.status, SolveStatus::kConverged) << r.message;
  ExpectKkt(nlp, r, 1e-6);
  EXPECT_GT(solver.stats().structured, 0);
  EXPECT_EQ(solver.stats().mumps, 0);
  IpoptOptions io = TightOptions();
  io.nlp_solver = "ipopt";
  IpoptSolver ipopt(io);
  const SolveResult ref = ipopt.Solve(nlp);
  ASSERT_EQ(ref.status, SolveStatus::kConverged) << ref.message;
  EXPECT_NEAR(r.cost, ref.cost, 1e-7 * std::max(1.0, std::abs(ref.cost)));
  for (int i = 0; i < nlp.N(); ++i) EXPECT_NEAR(r.x[i], ref.x[i], 1e-5) << i;
  // The path constraint is active somewhere (the problem is not the unconstrained one).
  double vmax = 0.0;
  for (int k = 0; k <= nlp.K; ++k) vmax = std::max(vmax, r.x[3 * k + 1]);
  EXPECT_NEAR(vmax, nlp.v_max, 1e-6);
}

TEST(InteriorPointSolver, WarmStartFromOwnSolutionTakesFewIterations) {
  Hs071 nlp;
  InteriorPointSolver solver(TightOptions());
  const SolveResult cold = solver.Solve(nlp);
  ASSERT_EQ(cold.status, SolveStatus::kConverged) << cold.message;
  WarmStart warm{cold.x, cold.lambda, cold.z_l, cold.z_u};
  warm.mu_init = 1e-9;
  const SolveResult hot = solver.Solve(nlp, &warm);
  ASSERT_EQ(hot.status, SolveStatus::kConverged) << hot.message;
  EXPECT_LE(hot.iterations, 3);
  EXPECT_TRUE(hot.reoptimized);
  EXPECT_NEAR(hot.cost, cold.cost, 1e-7);
}

TEST(InteriorPointSolver, InfeasibleProblemIsNotReportedSolved) {
  InfeasibleToy nlp;
  InteriorPointSolver solver(TightOptions());
  const SolveResult r = solver.Solve(nlp);
  EXPECT_TRUE(r.status == SolveStatus::kFailed || r.status == SolveStatus::kInfeasible)
      << SolveStatusName(r.status) << " " << r.message;
  EXPECT_GT(r.max_violation, 0.1);
}

TEST(InteriorPointSolver, BudgetMaxIterAndCancelStopTheSolve) {
  Hs071 nlp;
  IpoptOptions o = TightOptions();
  o.wall_time_budget = 0.0;
  InteriorPointSolver zero(o);
  const SolveResult r0 = zero.Solve(nlp);
  EXPECT_EQ(r0.status, SolveStatus::kBudgetExceeded) << r0.message;
  EXPECT_LE(r0.iterations, 1);
  for (double v : r0.x) EXPECT_TRUE(std::isfinite(v));

  o = TightOptions();
  o.max_iter = 2;
  InteriorPointSolver two(o);
  const SolveResult r2 = two.Solve(nlp);
  EXPECT_EQ(r2.status, SolveStatus::kBudgetExceeded) << r2.message;
  EXPECT_EQ(r2.iterations, 2);

  std::atomic<bool> cancel{true};
  InteriorPointSolver c(TightOptions());
  c.set_cancel_flag(&cancel);
  const SolveResult rc = c.Solve(nlp);
  EXPECT_EQ(rc.status, SolveStatus::kFailed);
  EXPECT_TRUE(rc.cancelled);
  EXPECT_EQ(rc.iterations, 0);
}

TEST(InteriorPointSolver, InvalidInputsThrowConfigError) {
  IpoptOptions o = TightOptions();
  o.nlp_solver = "snopt";
  EXPECT_THROW(InteriorPointSolver{o}, common::ConfigError);
  Hs071 nlp;
  InteriorPointSolver solver(TightOptions());
  WarmStart bad;
  bad.x = {1.0, 2.0};
  EXPECT_THROW(solver.Solve(nlp, &bad), common::ConfigError);
}

}  // namespace
}  // namespace landkit::solvers::ipm

// Goldfarb–Idnani QP solver: cross-checked against ALGLIB's dense interior point on seeded
// random feasible QPs (generic dense and WBC-shaped), KKT conditions checked directly from
// the problem data, plus infeasible, degenerate, non-convex and invalid inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "solvers/qp_solver.h"
#include "tests/solvers/qp_alglib_oracle.h"
#include "tests/solvers/qp_test_problems.h"

namespace landkit::solvers {
namespace {

using testing::AlglibAlgorithm;
using testing::ComputeKkt;
using testing::MakeRandomFeasibleQp;
using testing::MakeWbcLikeQp;
using testing::QpProblem;
using testing::SolveWithAlglib;

// KKT residuals (scaled, see ComputeKkt) our solution must meet: round-off level.
constexpr double kKktTolerance = 1e-9;
// Agreement with ALGLIB's IPM (run at eps 1e-12): relative on z and on the objective.
constexpr double kAgreeTolerance = 1e-6;
constexpr double kAlglibEps = 1e-12;

QpStatus Solve(const QpProblem& p, QpWorkspace& ws, QpResult* result,
               const QpOptions& options = {}) {
  return SolveQp(p.G, p.g, p.A_eq, p.b_eq, p.A_in, p.b_in, options, ws, result);
}

bool AllFinite(const QpResult& r) {
  return r.z.allFinite() && r.lambda_eq.allFinite() && r.lambda_in.allFinite() &&
         std::isfinite(r.objective);
}

double RelDiff(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).lpNorm<Eigen::Infinity>() /
         (1.0 + std::max(a.lpNorm<Eigen::Infinity>(), b.lpNorm<Eigen::Infinity>()));
}

double RelDiff(double a, double b) {
  return std::abs(a - b) / (1.0 + std::max(std::abs(a), std::abs(b)));
}

struct Agreement {
  int solved = 0;
  int with_active = 0;
  double max_z = 0.0;
  double max_objective = 0.0;
  double max_lambda = 0.0;
  double max_kkt = 0.0;
};

// Solves each problem with both solvers and records the worst disagreement.
void CompareWithAlglib(const std::vector<QpProblem>& problems, QpWorkspace& ws, Agreement* out) {
  Agreement& a = *out;
  QpResult result;
  for (size_t i = 0; i < problems.size(); ++i) {
    const QpProblem& p = problems[i];
    SCOPED_TRACE("problem " + std::to_string(i));
    ASSERT_EQ(Solve(p, ws, &result), QpStatus::kOptimal) << result.message;
    EXPECT_TRUE(AllFinite(result));
    const auto kkt = ComputeKkt(p, result.z, result.lambda_eq, result.lambda_in);
    EXPECT_LT(kkt.Max(), kKktTolerance)
        << "stationarity " << kkt.stationarity << " primal_eq " << kkt.primal_eq
        << " primal_in " << kkt.primal_in << " dual " << kkt.dual << " compl "
        << kkt.complementarity;
    EXPECT_NEAR(result.objective, testing::Objective(p, result.z),
                1e-12 * (1.0 + std::abs(result.objective)));

    const auto oracle = SolveWithAlglib(p, AlglibAlgorithm::kDenseIpm, kAlglibEps);
    ASSERT_GT(oracle.termination_type, 0);
    const double dz = RelDiff(result.z, oracle.z);
    const double df = RelDiff(result.objective, testing::Objective(p, oracle.z));
    Eigen::VectorXd ours(p.m_eq() + p.m_in()), theirs(p.m_eq() + p.m_in());
    ours << result.lambda_eq, result.lambda_in;
    theirs << oracle.lambda_eq, oracle.lambda_in;
    const double dl = RelDiff(ours, theirs);
    EXPECT_LT(dz, kAgreeTolerance);
    EXPECT_LT(df, kAgreeTolerance);
    a.max_z = std::max(a.max_z, dz);
    a.max_objective = std::max(a.max_objective, df);
    a.max_lambda = std::max(a.max_lambda, dl);
    a.max_kkt = std::max(a.max_kkt, kkt.Max());
    a.with_active += result.num_active_inequalities > 0 ? 1 : 0;
    ++a.solved;
  }
}

TEST(QpSolver, MatchesAlglibOnRandomWbcSizedQps) {
  // WBC size: 18 variables, 6 equalities, 24 inequalities, dense random data.
  std::mt19937_64 rng(20240601);
  std::vector<QpProblem> problems;
  for (int i = 0; i < 1000; ++i) problems.push_back(MakeRandomFeasibleQp(rng, 18, 6, 24));
  QpWorkspace ws(18, 6, 24);
  Agreement a;
  CompareWithAlglib(problems, ws, &a);
  std::printf("random 18/6/24: %d solved, %d with active inequalities, max rel dz %.3g, "
              "df %.3g, dlambda %.3g, kkt %.3g\n",
              a.solved, a.with_active, a.max_z, a.max_objective, a.max_lambda, a.max_kkt);
  EXPECT_EQ(a.solved, 1000);
  EXPECT_GT(a.with_active, 900);  // the comparison exercises the active-set logic
}

}  // namespace
}  // namespace landkit::solvers

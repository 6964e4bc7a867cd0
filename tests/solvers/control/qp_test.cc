// Goldfarb–Idnani QP solver: cross-checked against ALGLIB's dense interior point on seeded
// random feasible QPs (generic dense and WBC-shaped), KKT conditions checked directly from
// the problem data, plus infeasible, degenerate, non-convex and invalid inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "solvers/control/qp_solver.h"
#include "toolkit/common/error.h"
#include "tests/common/enum_spelling_check.h"
#include "tests/solvers/control/qp_alglib_oracle.h"
#include "tests/solvers/control/qp_test_problems.h"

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

// Solves each problem with both solvers and records the worst disagreement. Multipliers
// are compared only when they are unique (check_multipliers): random dense rows satisfy
// LICQ almost surely, WBC friction pyramids do not (at f = 0 five rows meet in R³).
void CompareWithAlglib(const std::vector<QpProblem>& problems, QpWorkspace& ws, Agreement* out,
                       bool check_multipliers) {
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
    // Round-off scale of the objective: |z|ᵀ|G||z| + |g|ᵀ|z| (cancellation for large z).
    const Eigen::VectorXd z_abs = result.z.cwiseAbs();
    const double objective_scale =
        1.0 + z_abs.dot(p.G.cwiseAbs() * z_abs) + p.g.cwiseAbs().dot(z_abs);
    EXPECT_NEAR(result.objective, testing::Objective(p, result.z), 1e-13 * objective_scale);

    const auto oracle = SolveWithAlglib(p, AlglibAlgorithm::kDenseIpm, kAlglibEps);
    ASSERT_GT(oracle.termination_type, 0);
    const double dz = RelDiff(result.z, oracle.z);
    const double df = RelDiff(result.objective, testing::Objective(p, oracle.z));
    Eigen::VectorXd ours(p.m_eq() + p.m_in()), theirs(p.m_eq() + p.m_in());
    ours << result.lambda_eq, result.lambda_in;
    theirs << oracle.lambda_eq, oracle.lambda_in;
    const double dl = RelDiff(ours, theirs);
    if (check_multipliers) {
      EXPECT_LT(dl, kAgreeTolerance);
    }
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
  CompareWithAlglib(problems, ws, &a, true);
  std::printf("random 18/6/24: %d solved, %d with active inequalities, max rel dz %.3g, "
              "df %.3g, dlambda %.3g, kkt %.3g\n",
              a.solved, a.with_active, a.max_z, a.max_objective, a.max_lambda, a.max_kkt);
  EXPECT_EQ(a.solved, 1000);
  EXPECT_GT(a.with_active, 900);  // the comparison exercises the active-set logic
}

TEST(QpSolver, MatchesAlglibOnWbcShapedQps) {
  // The WBC's own structure (diagonal cost, floating-base equality, friction pyramids),
  // 4 stance feet = 18 variables, 6 equalities, 24 inequalities; plus 1–3 feet.
  std::mt19937_64 rng(7);
  std::vector<QpProblem> problems;
  for (int i = 0; i < 1000; ++i) problems.push_back(MakeWbcLikeQp(rng, 4));
  for (int feet = 1; feet <= 3; ++feet) {
    for (int i = 0; i < 100; ++i) problems.push_back(MakeWbcLikeQp(rng, feet));
  }
  QpWorkspace ws(18, 6, 24);
  Agreement a;
  CompareWithAlglib(problems, ws, &a, false);
  std::printf("WBC-shaped: %d solved, %d with active inequalities, max rel dz %.3g, df %.3g, "
              "dlambda %.3g, kkt %.3g\n",
              a.solved, a.with_active, a.max_z, a.max_objective, a.max_lambda, a.max_kkt);
  EXPECT_EQ(a.solved, 1300);
  EXPECT_GT(a.with_active, 1000);
}

TEST(QpSolver, MatchesAlglibOnMixedShapesAndConditioning) {
  // Sizes around the WBC's, some with more inequalities than variables active-capable,
  // ill-conditioned G (cond 1e6), and one workspace reused across all of them.
  std::mt19937_64 rng(99);
  std::uniform_int_distribution<int> n_dist(1, 30);
  std::vector<QpProblem> problems;
  for (int i = 0; i < 400; ++i) {
    const int n = n_dist(rng);
    const int m_eq = std::uniform_int_distribution<int>(0, std::max(0, n - 1))(rng);
    const int m_in = std::uniform_int_distribution<int>(0, 2 * n + 5)(rng);
    const double condition = i % 4 == 0 ? 1e6 : 1e2;
    problems.push_back(MakeRandomFeasibleQp(rng, n, m_eq, m_in, condition, 0.5));
  }
  QpWorkspace ws(30, 29, 65);
  Agreement a;
  CompareWithAlglib(problems, ws, &a, false);
  std::printf("mixed shapes: %d solved, max rel dz %.3g, df %.3g, dlambda %.3g, kkt %.3g\n",
              a.solved, a.max_z, a.max_objective, a.max_lambda, a.max_kkt);
  EXPECT_EQ(a.solved, 400);
}

TEST(QpSolver, UnconstrainedIsNewtonStep) {
  std::mt19937_64 rng(3);
  const Eigen::MatrixXd G = testing::RandomSpd(rng, 10, 1e3);
  const Eigen::VectorXd g = testing::RandomGaussian(rng, 10, 1);
  const Eigen::MatrixXd none(0, 10);
  const Eigen::VectorXd none_b(0);
  QpWorkspace ws(10, 0, 0);
  QpResult r;
  ASSERT_EQ(SolveQp(G, g, none, none_b, none, none_b, {}, ws, &r), QpStatus::kOptimal);
  const Eigen::VectorXd expected = -G.llt().solve(g);
  EXPECT_LT(RelDiff(r.z, expected), 1e-12);
  EXPECT_NEAR(r.objective, -0.5 * g.dot(G.llt().solve(g)), 1e-10 * (1 + std::abs(r.objective)));
  EXPECT_EQ(r.iterations, 0);
  EXPECT_EQ(r.num_active_inequalities, 0);
}

TEST(QpSolver, ProjectionOntoHalfspaceHasClosedForm) {
  // min ½‖z − c‖² s.t. aᵀz ≥ b: z = c + max(0, b − aᵀc)/‖a‖² a, λ = max(0, b − aᵀc)/‖a‖².
  std::mt19937_64 rng(11);
  QpWorkspace ws(5, 0, 1);
  QpResult r;
  int active = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::VectorXd c = testing::RandomGaussian(rng, 5, 1);
    const Eigen::VectorXd a = testing::RandomGaussian(rng, 5, 1);
    const double b = testing::RandomGaussian(rng, 1, 1)(0);
    const Eigen::MatrixXd G = Eigen::MatrixXd::Identity(5, 5);
    const Eigen::VectorXd g = -c;
    const Eigen::MatrixXd A_in = a.transpose();
    const Eigen::VectorXd b_in = Eigen::VectorXd::Constant(1, b);
    ASSERT_EQ(SolveQp(G, g, Eigen::MatrixXd(0, 5), Eigen::VectorXd(0), A_in, b_in, {}, ws, &r),
              QpStatus::kOptimal);
    const double lambda = std::max(0.0, b - a.dot(c)) / a.squaredNorm();
    EXPECT_LT(RelDiff(r.z, c + lambda * a), 1e-13);
    EXPECT_NEAR(r.lambda_in(0), lambda, 1e-13 * (1 + lambda));
    active += lambda > 0 ? 1 : 0;
  }
  EXPECT_GT(active, 10);
  EXPECT_LT(active, 40);
}

// Farkas-certified infeasible inequalities: rows a_1..a_k and −Σ c_j a_j (c_j > 0) with
// Σ c_j b_j + b_last > 0 cannot all hold. Random consistent equalities are added on top.
QpProblem MakeInfeasibleQp(std::mt19937_64& rng, int n, int m_eq, int k) {
  QpProblem p = MakeRandomFeasibleQp(rng, n, m_eq, k);
  std::uniform_real_distribution<double> unit(0.1, 1.0);
  Eigen::VectorXd c(k);
  for (int j = 0; j < k; ++j) c(j) = unit(rng);
  p.A_in.conservativeResize(k + 1, n);
  p.b_in.conservativeResize(k + 1);
  p.A_in.row(k) = -(c.transpose() * p.A_in.topRows(k));
  p.b_in(k) = -c.dot(p.b_in.head(k)) + unit(rng);
  return p;
}

TEST(QpSolver, DetectsInfeasibleInequalities) {
  std::mt19937_64 rng(5);
  QpWorkspace ws(18, 6, 25);
  QpResult r;
  int alglib_agrees = 0;
  for (int i = 0; i < 300; ++i) {
    const int k = std::uniform_int_distribution<int>(1, 24)(rng);
    const QpProblem p = MakeInfeasibleQp(rng, 18, 6, k);
    SCOPED_TRACE("problem " + std::to_string(i));
    EXPECT_EQ(Solve(p, ws, &r), QpStatus::kInfeasible);
    EXPECT_TRUE(AllFinite(r));
    EXPECT_EQ(r.z.size(), 18);
    const auto oracle = SolveWithAlglib(p, AlglibAlgorithm::kDenseIpm, kAlglibEps);
    alglib_agrees += oracle.termination_type < 0 ? 1 : 0;
  }
  std::printf("infeasible: ALGLIB IPM also reported failure on %d/300\n", alglib_agrees);
  EXPECT_EQ(alglib_agrees, 300);
}

TEST(QpSolver, DetectsInfeasibleEqualityInequalityPairs) {
  // z0 = 1 and −z0 ≥ 0.
  const Eigen::MatrixXd G = Eigen::MatrixXd::Identity(3, 3);
  const Eigen::VectorXd g = Eigen::VectorXd::Zero(3);
  const Eigen::MatrixXd A_eq = Eigen::RowVector3d(1, 0, 0);
  const Eigen::VectorXd b_eq = Eigen::VectorXd::Constant(1, 1.0);
  const Eigen::MatrixXd A_in = Eigen::RowVector3d(-1, 0, 0);
  const Eigen::VectorXd b_in = Eigen::VectorXd::Zero(1);
  QpWorkspace ws(3, 1, 1);
  QpResult r;
  EXPECT_EQ(SolveQp(G, g, A_eq, b_eq, A_in, b_in, {}, ws, &r), QpStatus::kInfeasible);
  EXPECT_TRUE(AllFinite(r));
}

TEST(QpSolver, InconsistentDependentEqualitiesAreInfeasible) {
  std::mt19937_64 rng(8);
  QpProblem p = MakeRandomFeasibleQp(rng, 12, 4, 10);
  p.A_eq.conservativeResize(5, 12);
  p.b_eq.conservativeResize(5);
  p.A_eq.row(4) = 2.0 * p.A_eq.row(0) - 0.5 * p.A_eq.row(2);
  p.b_eq(4) = 2.0 * p.b_eq(0) - 0.5 * p.b_eq(2) + 0.1;
  QpWorkspace ws(12, 5, 10);
  QpResult r;
  EXPECT_EQ(Solve(p, ws, &r), QpStatus::kInfeasible);
  EXPECT_TRUE(AllFinite(r));
  // More equalities than variables, consistent: rank n → the unique feasible point.
  QpProblem over = MakeRandomFeasibleQp(rng, 3, 3, 0);
  over.A_eq.conservativeResize(5, 3);
  over.b_eq.conservativeResize(5);
  over.A_eq.row(3) = over.A_eq.row(0) + over.A_eq.row(1);
  over.A_eq.row(4) = -over.A_eq.row(2);
  over.b_eq = over.A_eq * over.z_feasible;
  QpWorkspace ws3(3, 5, 0);
  ASSERT_EQ(Solve(over, ws3, &r), QpStatus::kOptimal) << r.message;
  EXPECT_EQ(r.num_redundant_equalities, 2);
  EXPECT_LT(RelDiff(r.z, over.z_feasible), 1e-10);
  EXPECT_LT(ComputeKkt(over, r.z, r.lambda_eq, r.lambda_in).Max(), kKktTolerance);
}

TEST(QpSolver, DegenerateButFeasibleProblemsSolve) {
  // Duplicated inequality rows, redundant equalities and zero rows (b ≤ 0) must not change
  // the solution of the underlying QP, and the KKT conditions of the augmented problem hold.
  std::mt19937_64 rng(13);
  QpWorkspace ws(18, 8, 40);
  QpResult base_result, r;
  int duplicated_active = 0;
  for (int i = 0; i < 200; ++i) {
    SCOPED_TRACE("problem " + std::to_string(i));
    const QpProblem base = MakeRandomFeasibleQp(rng, 18, 6, 24);
    ASSERT_EQ(Solve(base, ws, &base_result), QpStatus::kOptimal);
    QpProblem p = base;
    // Duplicate every active inequality (twice when active) and add two zero rows.
    std::vector<int> dup;
    for (int j = 0; j < base.m_in(); ++j) {
      if (base_result.lambda_in(j) > 0) dup.push_back(j);
    }
    if (dup.size() > 6) dup.resize(6);
    duplicated_active += static_cast<int>(dup.size());
    const int m_in = base.m_in() + 2 * static_cast<int>(dup.size()) + 2;
    p.A_in.conservativeResize(m_in, 18);
    p.b_in.conservativeResize(m_in);
    int row = base.m_in();
    for (int j : dup) {
      for (int copy = 0; copy < 2; ++copy) {
        p.A_in.row(row) = base.A_in.row(j);
        p.b_in(row) = base.b_in(j);
        ++row;
      }
    }
    p.A_in.row(row).setZero();
    p.b_in(row++) = 0.0;
    p.A_in.row(row).setZero();
    p.b_in(row++) = -1.0;
    // A redundant equality (combination of two others) and a zero equality row.
    p.A_eq.conservativeResize(8, 18);
    p.b_eq.conservativeResize(8);
    p.A_eq.row(6) = 0.3 * base.A_eq.row(1) - 1.7 * base.A_eq.row(4);
    p.b_eq(6) = 0.3 * base.b_eq(1) - 1.7 * base.b_eq(4);
    p.A_eq.row(7).setZero();
    p.b_eq(7) = 0.0;

    ASSERT_EQ(Solve(p, ws, &r), QpStatus::kOptimal) << r.message;
    EXPECT_TRUE(AllFinite(r));
    EXPECT_EQ(r.num_redundant_equalities, 2);
    EXPECT_LT(RelDiff(r.z, base_result.z), 1e-9);
    EXPECT_LT(RelDiff(r.objective, base_result.objective), 1e-10);
    EXPECT_LT(ComputeKkt(p, r.z, r.lambda_eq, r.lambda_in).Max(), kKktTolerance);
  }
  EXPECT_GT(duplicated_active, 200);
}

TEST(QpSolver, NearlyParallelRowsAndScalingKeepTheSolution) {
  // (a) Every inequality row gets a twin perturbed by 1e-9 (right side shifted by up to
  // 1e-9): near-dependent active sets, multipliers ill-determined, z still unique.
  // (b) The same QP with the objective scaled by 1e4 and each constraint row by 10^U(−3,3):
  // z is invariant, multipliers scale by the objective factor over the row factor.
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  QpWorkspace ws(18, 6, 48);
  QpResult base_result, r;
  for (int i = 0; i < 200; ++i) {
    SCOPED_TRACE("problem " + std::to_string(i));
    const QpProblem base = MakeRandomFeasibleQp(rng, 18, 6, 24);
    ASSERT_EQ(Solve(base, ws, &base_result), QpStatus::kOptimal);

    QpProblem twins = base;
    twins.A_in.conservativeResize(48, 18);
    twins.b_in.conservativeResize(48);
    twins.A_in.bottomRows(24) = base.A_in + 1e-9 * testing::RandomGaussian(rng, 24, 18);
    for (int j = 0; j < 24; ++j) twins.b_in(24 + j) = base.b_in(j) - 1e-9 * unit(rng);
    ASSERT_EQ(Solve(twins, ws, &r), QpStatus::kOptimal) << r.message;
    EXPECT_TRUE(AllFinite(r));
    EXPECT_LT(RelDiff(r.z, base_result.z), 1e-6);
    EXPECT_LT(ComputeKkt(twins, r.z, r.lambda_eq, r.lambda_in).Max(), 1e-8);

    QpProblem scaled = base;
    scaled.G *= 1e4;
    scaled.g *= 1e4;
    Eigen::VectorXd row_scale(24);
    for (int j = 0; j < 24; ++j) row_scale(j) = std::pow(10.0, 6.0 * unit(rng) - 3.0);
    scaled.A_in = row_scale.asDiagonal() * base.A_in;
    scaled.b_in = row_scale.asDiagonal() * base.b_in;
    ASSERT_EQ(Solve(scaled, ws, &r), QpStatus::kOptimal) << r.message;
    EXPECT_LT(RelDiff(r.z, base_result.z), 1e-8);
    const Eigen::VectorXd expected_lambda =
        1e4 * base_result.lambda_in.cwiseQuotient(row_scale);
    EXPECT_LT(RelDiff(r.lambda_in, expected_lambda), 1e-6);
  }
}

TEST(QpSolver, ZeroRowsWithImpossibleRightSideAreInfeasible) {
  const Eigen::MatrixXd G = Eigen::MatrixXd::Identity(2, 2);
  const Eigen::VectorXd g = Eigen::VectorXd::Ones(2);
  QpWorkspace ws(2, 1, 1);
  QpResult r;
  const Eigen::MatrixXd zero_row = Eigen::MatrixXd::Zero(1, 2);
  const Eigen::VectorXd one = Eigen::VectorXd::Ones(1);
  EXPECT_EQ(SolveQp(G, g, zero_row, one, Eigen::MatrixXd(0, 2), Eigen::VectorXd(0), {}, ws, &r),
            QpStatus::kInfeasible);
  EXPECT_TRUE(AllFinite(r));
  EXPECT_EQ(SolveQp(G, g, Eigen::MatrixXd(0, 2), Eigen::VectorXd(0), zero_row, one, {}, ws, &r),
            QpStatus::kInfeasible);
  EXPECT_TRUE(AllFinite(r));
}

TEST(QpSolver, NonFiniteInputIsInvalid) {
  std::mt19937_64 rng(17);
  const QpProblem base = MakeRandomFeasibleQp(rng, 18, 6, 24);
  QpWorkspace ws(18, 6, 24);
  QpResult r;
  const double bad_values[2] = {std::numeric_limits<double>::quiet_NaN(),
                                std::numeric_limits<double>::infinity()};
  for (double bad : bad_values) {
    for (int field = 0; field < 6; ++field) {
      SCOPED_TRACE("field " + std::to_string(field));
      QpProblem p = base;
      switch (field) {
        case 0: p.G(3, 2) = bad; break;
        case 1: p.g(5) = bad; break;
        case 2: p.A_eq(1, 7) = bad; break;
        case 3: p.b_eq(2) = bad; break;
        case 4: p.A_in(20, 0) = bad; break;
        case 5: p.b_in(9) = bad; break;
      }
      EXPECT_EQ(Solve(p, ws, &r), QpStatus::kInvalidInput);
      EXPECT_TRUE(AllFinite(r));
      EXPECT_EQ(r.z.size(), 18);
      EXPECT_EQ(r.z.lpNorm<Eigen::Infinity>(), 0.0);
    }
  }
}

TEST(QpSolver, BadDimensionsAreInvalid) {
  std::mt19937_64 rng(19);
  const QpProblem p = MakeRandomFeasibleQp(rng, 10, 3, 8);
  QpResult r;
  QpWorkspace small(9, 3, 8);  // too few variables
  EXPECT_EQ(Solve(p, small, &r), QpStatus::kInvalidInput);
  QpWorkspace few_in(10, 3, 7);  // too few inequalities
  EXPECT_EQ(Solve(p, few_in, &r), QpStatus::kInvalidInput);
  QpWorkspace ws(10, 3, 8);
  EXPECT_EQ(SolveQp(p.G, p.g, p.A_eq, p.b_eq.head(2), p.A_in, p.b_in, {}, ws, &r),
            QpStatus::kInvalidInput);
  EXPECT_EQ(SolveQp(p.G, p.g, p.A_eq.leftCols(9), p.b_eq, p.A_in, p.b_in, {}, ws, &r),
            QpStatus::kInvalidInput);
  EXPECT_EQ(SolveQp(p.G.topLeftCorner(9, 9), p.g, p.A_eq, p.b_eq, p.A_in, p.b_in, {}, ws, &r),
            QpStatus::kInvalidInput);
  EXPECT_TRUE(AllFinite(r));
  EXPECT_THROW(QpWorkspace(0, 1, 1), common::InternalError);
  EXPECT_THROW(QpWorkspace(3, -1, 1), common::InternalError);
}

TEST(QpSolver, NotPositiveDefiniteIsReported) {
  std::mt19937_64 rng(23);
  const QpProblem base = MakeRandomFeasibleQp(rng, 6, 2, 5);
  QpWorkspace ws(6, 2, 5);
  QpResult r;
  Eigen::MatrixXd indefinite = Eigen::MatrixXd::Identity(6, 6);
  indefinite(4, 4) = -1.0;
  Eigen::MatrixXd semidefinite = Eigen::MatrixXd::Identity(6, 6);
  semidefinite(2, 2) = 0.0;
  const Eigen::VectorXd v = testing::RandomGaussian(rng, 6, 1);
  const Eigen::MatrixXd rank_one = v * v.transpose();
  for (const Eigen::MatrixXd& G :
       {indefinite, semidefinite, Eigen::MatrixXd(Eigen::MatrixXd::Zero(6, 6)), rank_one}) {
    EXPECT_EQ(SolveQp(G, base.g, base.A_eq, base.b_eq, base.A_in, base.b_in, {}, ws, &r),
              QpStatus::kNotPositiveDefinite);
    EXPECT_TRUE(AllFinite(r));
    EXPECT_EQ(r.z.lpNorm<Eigen::Infinity>(), 0.0);
  }
}

TEST(QpSolver, IterationLimitIsReportedWithFiniteIterate) {
  std::mt19937_64 rng(29);
  QpWorkspace ws(18, 6, 24);
  QpResult full, r;
  QpOptions options;
  int checked = 0;
  for (int i = 0; i < 20; ++i) {
    const QpProblem p = MakeRandomFeasibleQp(rng, 18, 6, 24);
    ASSERT_EQ(Solve(p, ws, &full), QpStatus::kOptimal);
    if (full.iterations <= 8) continue;
    options.max_iterations = 8;
    EXPECT_EQ(Solve(p, ws, &r, options), QpStatus::kMaxIterations);
    EXPECT_TRUE(AllFinite(r));
    EXPECT_LE(r.iterations, 8);
    options.max_iterations = full.iterations;
    EXPECT_EQ(Solve(p, ws, &r, options), QpStatus::kOptimal);
    ++checked;
  }
  EXPECT_GT(checked, 10);
}

TEST(QpSolver, EveryStatusHasOneSpelling) {
  landkit::testing::ExpectCompleteSpellings(
      kQpStatusNames, {QpStatus::kOptimal, QpStatus::kInfeasible, QpStatus::kNotPositiveDefinite,
                       QpStatus::kMaxIterations, QpStatus::kInvalidInput, QpStatus::kNumericalError});
  EXPECT_EQ(QpStatusName(QpStatus::kOptimal), "optimal");
}

}  // namespace
}  // namespace landkit::solvers

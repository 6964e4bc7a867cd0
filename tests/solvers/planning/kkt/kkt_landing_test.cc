// The structured KKT solver on the real landing NLP: the augmented systems Ipopt builds
// during real solves (captured by the solver) checked against dense (Eigen) and MUMPS
// references, and whole landing solves against the Ipopt + MUMPS reference.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <Eigen/Dense>

#include "solvers/planning/kkt/mumps_fallback.h"
#include "solvers/planning/kkt/structured_kkt.h"
#include "solvers/planning/kkt/structured_solver.h"
#include "solvers/planning/landing_solver.h"
#include "tests/common/mini_cheetah.h"
#include "tests/solvers/planning/kkt/kkt_test_util.h"

namespace landkit::solvers {
namespace {

class KktLandingTest : public ::testing::Test {
 protected:
  static IpoptOptions Options(const char* linear_solver) {
    IpoptOptions o = LandingIpoptDefaults();
    o.wall_time_budget = 60.0;  // correctness, not speed
    o.linear_solver = linear_solver;
    return o;
  }
  static FallCondition Condition(double roll, double pitch, double vx, double vz) {
    FallCondition c;
    c.rpy = Eigen::Vector3d(roll, pitch, 0.1);
    c.omega_B = Eigen::Vector3d(0.2, -0.3, 0.1);
    c.v_W = Eigen::Vector3d(vx, 0.3, vz);
    return c;
  }
  // Ipopt's augmented order [x, s, y_c, y_d]: every slack couples only to its own
  // inequality multiplier, with coefficient -1.
  static void ExpectIpoptOrdering(const kkt::CapturedMatrix& m, int nx, int nc, int nd) {
    ASSERT_EQ(m.n, nx + nc + 2 * nd);
    std::vector<int> degree(m.n, 0);
    std::vector<std::vector<std::pair<int, double>>> nb(m.n);
    for (int i = 0; i < m.n; ++i) {
      for (int p = m.ia[i] - 1; p < m.ia[i + 1] - 1; ++p) {
        const int j = m.ja[p] - 1;
        if (j == i || m.a[p] == 0.0) continue;
        nb[i].push_back({j, m.a[p]});
        nb[j].push_back({i, m.a[p]});
      }
    }
    for (int d = 0; d < nd; ++d) {
      const int s = nx + d;
      ASSERT_EQ(nb[s].size(), 1u) << "slack " << d;
      EXPECT_EQ(nb[s][0].first, nx + nd + nc + d) << "slack " << d;
      EXPECT_EQ(nb[s][0].second, -1.0);
    }
  }
  const plant::RobotModel* model_ = &landkit::testing::MiniCheetahModel();
  const plant::SrbmParams* srbm_ = &landkit::testing::MiniCheetahSrbm();
};

// A 6-knot grid of the same NLP: its augmented systems are small enough for a dense
// eigenvalue reference.
TEST_F(KktLandingTest, SmallGridMatricesHaveTheDenseInertia) {
  LandingNlpOptions o;
  o.dt = {0.05, 0.02, 0.02, 0.05, 0.2};
  LandingNlp nlp(*model_, *srbm_, o);
  nlp.SetCondition(Condition(0.2, -0.3, 0.5, -3.0));
  IpoptOptions io = Options("structured");
  io.max_iter = 25;
  IpoptSolver solver(io);
  kkt::TakeCapturedMatrices();
  landkit_kkt_set_capture(12);
  solver.Solve(nlp);
  landkit_kkt_set_capture(0);
  const std::vector<kkt::CapturedMatrix> mats = kkt::TakeCapturedMatrices();
  ASSERT_EQ(mats.size(), 12u);
  std::vector<double> xl(nlp.Sizes().n), xu(nlp.Sizes().n), gl(nlp.Sizes().m), gu(nlp.Sizes().m);
  nlp.Bounds(xl, xu, gl, gu);
  int nx = 0, nc = 0, nd = 0;
  for (size_t i = 0; i < xl.size(); ++i) nx += xl[i] != xu[i];
  for (size_t j = 0; j < gl.size(); ++j) (gl[j] == gu[j] ? nc : nd) += 1;
  int structured = 0;
  for (const kkt::CapturedMatrix& m : mats) {
    ExpectIpoptOrdering(m, nx, nc, nd);
    const Eigen::MatrixXd k = kkt::testing::DenseFromCsr(m.n, m.ia, m.ja, m.a);
    EXPECT_EQ(m.reported_negative, kkt::testing::DenseNegativeCount(k));
    structured += m.structured;
  }
  EXPECT_GE(structured, 10);
}

// The full NLP during a two-stage solve: structured inertia = MUMPS inertia on every matrix,
// refined structured solves accurate.
TEST_F(KktLandingTest, FullNlpMatricesMatchMumps) {
  LandingSolver solver(*model_, *srbm_, LandingNlpOptions{}, Options("structured"));
  kkt::TakeCapturedMatrices();
  landkit_kkt_set_capture(40);
  const LandingSolveResult r = solver.Solve(Condition(0.3, 0.4, -0.6, -3.5), StartKind::kTwoStage);
  landkit_kkt_set_capture(0);
  EXPECT_EQ(r.status, SolveStatus::kConverged) << r.message;
  const std::vector<kkt::CapturedMatrix> mats = kkt::TakeCapturedMatrices();
  ASSERT_EQ(mats.size(), 40u);
  int structured = 0;
  for (const kkt::CapturedMatrix& m : mats) {
    kkt::MumpsFallback ref;
    ref.SetPattern(m.n, m.ia.data(), m.ja.data(), 1);
    ASSERT_EQ(ref.Factor(m.a.data()), kkt::MumpsFallback::Status::kOk);
    EXPECT_EQ(m.reported_negative, ref.NumNegative());
    if (!m.structured) continue;
    ++structured;
    kkt::StructuredKkt s;
    std::string why;
    ASSERT_TRUE(s.Analyse(m.n, m.ia.data(), m.ja.data(), 1, m.stage, &why)) << why;
    ASSERT_EQ(s.Factor(m.a.data()), kkt::StructuredKkt::FactorStatus::kOk);
    EXPECT_EQ(s.NumNegative(), ref.NumNegative());
    Eigen::VectorXd b = Eigen::VectorXd::Random(m.n), x(m.n);
    const kkt::RefineResult res = s.Solve(b.data(), x.data(), 3, 1e-15);
    EXPECT_LT(res.backward_error, 1e-12);
  }
  EXPECT_GE(structured, 36);
}

// Whole landing solves: the structured solver finds the same plans as Ipopt + MUMPS. With
// the terminal-only cost the optimum is not unique (every feasible plan costs ~0), so round-off
// differences between two correct linear solvers can end on different plans; the comparison
// runs on the regularized objective (running omega and force-rate terms). The NLP is still
// nonconvex (complementarity, bilinear moments): a long solve can be steered to another local
// optimum by round-off, so every condition must converge with both solvers and at least two of
// the three must end on the same plan in about the same number of iterations.
TEST_F(KktLandingTest, PlansMatchTheMumpsReference) {
  LandingNlpOptions nlp;
  nlp.weight_omega_running = 0.05;
  nlp.weight_force_rate = 1e-2;
  LandingSolver mumps(*model_, *srbm_, nlp, Options("mumps"));
  LandingSolver structured(*model_, *srbm_, nlp, Options("structured"));
  const FallCondition conditions[] = {Condition(0.0, 0.0, 0.0, -3.0),
                                      Condition(0.3, -0.5, 0.8, -4.0),
                                      Condition(-0.4, 0.6, -1.0, -2.5)};
  int same_plans = 0;
  for (const FallCondition& c : conditions) {
    landkit_kkt_reset_stats();
    const LandingSolveResult a = mumps.Solve(c, StartKind::kTwoStage);
    const LandingSolveResult b = structured.Solve(c, StartKind::kTwoStage);
    LandkitKktStats st{};
    landkit_kkt_get_stats(&st);
    ASSERT_EQ(a.status, SolveStatus::kConverged) << a.message;
    ASSERT_EQ(b.status, SolveStatus::kConverged) << b.message;
    EXPECT_EQ(a.check.ok, b.check.ok);
    // Most factorizations on the structured path (restoration phases may fall back).
    EXPECT_GE(st.structured, 0.8 * st.factorizations);
    double worst = 0.0, scale = 0.0;
    for (size_t i = 0; i < a.x.size(); ++i) {
      worst = std::max(worst, std::abs(a.x[i] - b.x[i]));
      scale = std::max(scale, std::abs(a.x[i]));
    }
    const bool same = worst < 1e-3 * scale && std::abs(a.iterations - b.iterations) <= 3;
    same_plans += same;
    std::printf("condition: iterations mumps %d structured %d, max plan difference %.2e (scale %.2f)\n",
                a.iterations, b.iterations, worst, scale);
  }
  EXPECT_GE(same_plans, 2);
}

}  // namespace
}  // namespace landkit::solvers

// Structured KKT factorization against dense references (Eigen): block-tridiagonal LDL^T,
// the condensed elimination, and the PARDISO entry points Ipopt calls.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include <Eigen/Dense>

#include "solvers/planning/kkt/block_tridiagonal_ldlt.h"
#include "solvers/planning/kkt/mumps_fallback.h"
#include "solvers/planning/kkt/structured_kkt.h"
#include "solvers/planning/kkt/structured_solver.h"
#include "tests/solvers/planning/kkt/kkt_test_util.h"

extern "C" {
void pardisoinit(void* pt, const int* mtype, const int* solver, int* iparm, double* dparm,
                 int* error);
void pardiso(void** pt, const int* maxfct, const int* mnum, const int* mtype, const int* phase,
             const int* n, const double* a, const int* ia, const int* ja, const int* perm,
             const int* nrhs, int* iparm, const int* msglvl, double* b, double* x, int* error,
             double* dparm);
}

namespace landkit::solvers::kkt {
namespace {

using testing::DenseFromCsr;
using testing::DenseNegativeCount;
using testing::MakeRandomKkt;
using testing::UpperCsr;

// Rebuilds P L D L^T P^T from BunchKaufmanLower's output (the dsytrf_rk format).
Eigen::MatrixXd Reassemble(int n, const std::vector<double>& f, const std::vector<double>& e,
                           const std::vector<int>& ipiv) {
  Eigen::MatrixXd l = Eigen::MatrixXd::Identity(n, n), d = Eigen::MatrixXd::Zero(n, n);
  for (int j = 0; j < n; ++j) {
    for (int i = j + 1; i < n; ++i) l(i, j) = f[i + j * n];
  }
  for (int k = 0; k < n;) {
    d(k, k) = f[k + k * n];
    if (ipiv[k] > 0) {
      k += 1;
    } else {
      d(k + 1, k + 1) = f[(k + 1) + (k + 1) * n];
      d(k + 1, k) = d(k, k + 1) = e[k];
      k += 2;
    }
  }
  Eigen::MatrixXd m = l * d * l.transpose();
  // A = P L D L^T P^T with P = P_0 P_1 ... (interchange k <-> |ipiv[k]|-1): undo from the last.
  for (int k = n - 1; k >= 0; --k) {
    const int kp = std::abs(ipiv[k]) - 1;
    if (kp != k) {
      m.row(k).swap(m.row(kp));
      m.col(k).swap(m.col(kp));
    }
  }
  return m;
}

TEST(BunchKaufmanLower, ReassemblesTheMatrixWithTheDenseInertia) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int two_by_two = 0, interchanges = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 1 + trial % 17 + (trial / 17) * 20;  // 1..17, 21..37, 41..46
    Eigen::MatrixXd a(n, n);
    for (int j = 0; j < n; ++j) {
      for (int i = j; i < n; ++i) a(i, j) = a(j, i) = u(rng);
    }
    // KKT-like blocks: a zero diagonal forces 2x2 pivots and interchanges.
    if (trial % 2 == 1) {
      for (int i = n / 2; i < n; ++i) a(i, i) = 0.0;
    }
    if (trial % 5 == 0) a.diagonal().array() *= 1e-6;
    std::vector<double> f(static_cast<size_t>(n) * n), e(n);
    std::vector<int> ipiv(n);
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) f[i + j * n] = i >= j ? a(i, j) : 12345.0;  // upper ignored
    }
    BunchKaufmanLower(n, f.data(), e.data(), ipiv.data());
    int neg = 0;
    for (int k = 0; k < n;) {
      if (std::abs(ipiv[k]) - 1 != k) ++interchanges;
      if (ipiv[k] > 0) {
        neg += f[k + k * n] < 0.0;
        k += 1;
      } else {
        ++two_by_two;
        const double p = f[k + k * n], q = e[k], r = f[(k + 1) + (k + 1) * n];
        const double det = p * r - q * q;
        neg += det < 0.0 ? 1 : (p + r < 0.0 ? 2 : 0);
        k += 2;
      }
    }
    const Eigen::MatrixXd back = Reassemble(n, f, e, ipiv);
    EXPECT_LT((back - a).cwiseAbs().maxCoeff(), 1e-12 * std::max(1.0, a.cwiseAbs().maxCoeff()))
        << "trial " << trial << " n " << n;
    EXPECT_EQ(neg, DenseNegativeCount(a)) << "trial " << trial;
  }
  EXPECT_GT(two_by_two, 0);
  EXPECT_GT(interchanges, 0);
}

class BlockTridiagonalLdltKernels
    : public ::testing::TestWithParam<BlockTridiagonalLdlt::BlockKernel> {};

TEST_P(BlockTridiagonalLdltKernels, MatchesDenseInertiaAndSolution) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const std::vector<int> sizes = {5, 7, 6, 3, 8};
    const int num = static_cast<int>(sizes.size());
    std::vector<std::vector<int>> rows(num - 1), cols(num - 1);
    for (int s = 0; s + 1 < num; ++s) {
      for (int i = 0; i < sizes[s + 1]; i += 1 + trial % 2) rows[s].push_back(i);
      for (int j = sizes[s] / 2; j < sizes[s]; ++j) cols[s].push_back(j);
    }
    BlockTridiagonalLdlt f;
    f.SetBlockKernel(GetParam());
    f.Setup(sizes, rows, cols);
    const int n = f.Dimension();
    Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n, n);
    f.Zero();
    int off = 0;
    for (int s = 0; s < num; ++s) {
      const int ns = sizes[s];
      for (int j = 0; j < ns; ++j) {
        for (int i = j; i < ns; ++i) {
          const double v = u(rng) + (i == j ? 0.3 * (trial % 3 - 1) : 0.0);
          f.Diagonal(s)[i + j * ns] = v;
          m(off + i, off + j) = m(off + j, off + i) = v;
        }
      }
      if (s + 1 < num) {
        const int nr = static_cast<int>(rows[s].size());
        for (size_t c = 0; c < cols[s].size(); ++c) {
          for (int r = 0; r < nr; ++r) {
            const double v = u(rng);
            f.Coupling(s)[r + c * nr] = v;
            m(off + ns + rows[s][r], off + cols[s][c]) = v;
            m(off + cols[s][c], off + ns + rows[s][r]) = v;
          }
        }
      }
      off += ns;
    }
    ASSERT_EQ(f.Factor(1e-14), BlockTridiagonalLdlt::Status::kOk);
    EXPECT_EQ(f.NumNegative(), DenseNegativeCount(m)) << "trial " << trial;
    EXPECT_EQ(f.NumPositive() + f.NumNegative(), n);
    Eigen::VectorXd b = Eigen::VectorXd::Random(n);
    Eigen::VectorXd x = b;
    f.Solve(x.data());
    const Eigen::VectorXd ref = m.fullPivLu().solve(b);
    EXPECT_LT((x - ref).norm() / ref.norm(), 1e-8) << "trial " << trial;
  }
}

INSTANTIATE_TEST_SUITE_P(Kernels, BlockTridiagonalLdltKernels,
                         ::testing::Values(BlockTridiagonalLdlt::BlockKernel::kEigen,
                                           BlockTridiagonalLdlt::BlockKernel::kLapack));

TEST(BlockTridiagonalLdlt, ReportsASingularBlock) {
  BlockTridiagonalLdlt f;
  f.Setup({2, 2}, {{0}}, {{1}});
  f.Zero();
  f.Diagonal(0)[0] = 1.0;  // [1 0; 0 0]: singular first block
  f.Diagonal(1)[0] = 1.0;
  f.Diagonal(1)[3] = -1.0;
  f.Coupling(0)[0] = 1.0;
  EXPECT_EQ(f.Factor(1e-13), BlockTridiagonalLdlt::Status::kTinyPivot);
}

struct KktCase {
  int stages, nv, nce, nie;
  double hess_shift, sigma_range;
};

class StructuredKktRandom : public ::testing::TestWithParam<KktCase> {};

TEST_P(StructuredKktRandom, InertiaAndSolveMatchDense) {
  const KktCase c = GetParam();
  std::mt19937_64 rng(1000 + c.stages * 31 + c.nie);
  int wrong_inertia_seen = 0;
  for (int trial = 0; trial < 12; ++trial) {
    testing::RandomKkt r = MakeRandomKkt(rng, c.stages, c.nv, c.nce, c.nie, c.hess_shift,
                                         c.sigma_range);
    const testing::Csr csr = UpperCsr(r.k);
    StructuredKkt kkt;
    std::string why;
    ASSERT_TRUE(kkt.Analyse(csr.n, csr.ia.data(), csr.ja.data(), 1, r.labels, &why)) << why;
    EXPECT_EQ(kkt.NumStages(), c.stages);
    EXPECT_EQ(kkt.NumKept(), c.stages * c.nv + (c.stages - 1) * c.nce);
    ASSERT_EQ(kkt.Factor(csr.a.data()), StructuredKkt::FactorStatus::kOk);
    const int dense_neg = DenseNegativeCount(r.k);
    EXPECT_EQ(kkt.NumNegative(), dense_neg) << "trial " << trial;
    EXPECT_EQ(kkt.NumNegative() + kkt.NumPositive(), csr.n);
    wrong_inertia_seen += dense_neg != r.num_rows;
    Eigen::VectorXd b = Eigen::VectorXd::Random(csr.n);
    Eigen::VectorXd x(csr.n);
    const RefineResult res = kkt.Solve(b.data(), x.data(), 3, 1e-15);
    EXPECT_LT(res.backward_error, 1e-12);
    const Eigen::VectorXd ref = r.k.fullPivLu().solve(b);
    EXPECT_LT((x - ref).norm() / ref.norm(), 1e-7) << "trial " << trial;
  }
  // The indefinite cases must actually exercise a count above the number of rows.
  if (c.hess_shift < -1.0) {
    EXPECT_GT(wrong_inertia_seen, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Shapes, StructuredKktRandom,
    ::testing::Values(KktCase{4, 6, 2, 5, 2.0, 2.0},     // convex, moderate slack scaling
                      KktCase{6, 8, 3, 10, -2.5, 2.0},   // indefinite Hessian
                      KktCase{5, 5, 2, 8, 0.0, 6.0},     // slack scaling over 12 decades
                      KktCase{3, 10, 4, 3, -4.0, 1.0}));

TEST(StructuredKkt, RejectsAPatternThatIsNotBlockTridiagonal) {
  std::mt19937_64 rng(3);
  testing::RandomKkt r = MakeRandomKkt(rng, 4, 4, 2, 3, 1.0, 1.0);
  // Couple knot 0 and knot 2 through a Hessian entry.
  r.k(0, 9) = r.k(9, 0) = 0.5;
  const testing::Csr csr = UpperCsr(r.k);
  StructuredKkt kkt;
  std::string why;
  EXPECT_FALSE(kkt.Analyse(csr.n, csr.ia.data(), csr.ja.data(), 1, r.labels, &why));
  EXPECT_NE(why.find("block tridiagonal"), std::string::npos) << why;
}

TEST(MumpsFallback, InertiaMatchesDense) {
  std::mt19937_64 rng(11);
  testing::RandomKkt r = MakeRandomKkt(rng, 5, 6, 2, 6, -2.0, 2.0);
  const testing::Csr csr = UpperCsr(r.k);
  MumpsFallback m;
  m.SetPattern(csr.n, csr.ia.data(), csr.ja.data(), 1);
  ASSERT_EQ(m.Factor(csr.a.data()), MumpsFallback::Status::kOk);
  EXPECT_EQ(m.NumNegative(), DenseNegativeCount(r.k));
  Eigen::VectorXd b = Eigen::VectorXd::Random(csr.n);
  Eigen::VectorXd x = b;
  ASSERT_EQ(m.Solve(x.data()), MumpsFallback::Status::kOk);
  EXPECT_LT((r.k * x - b).norm() / b.norm(), 1e-8);
}

// Drives the entry points the way Ipopt's PARDISO interface does: init, analysis (11),
// factorization (22) with the inertia in IPARM(22/23), solve (33) overwriting the rhs.
void RunPardisoPhases(const testing::RandomKkt& r, bool with_structure, int* negative,
                      double* residual) {
  const testing::Csr csr = UpperCsr(r.k);
  if (with_structure) {
    landkit_kkt_set_structure(r.x_stage.data(), static_cast<int>(r.x_stage.size()),
                              r.eq_stage.data(), static_cast<int>(r.eq_stage.size()),
                              r.ineq_stage.data(), static_cast<int>(r.ineq_stage.size()));
  } else {
    landkit_kkt_clear_structure();
  }
  void* pt[64];
  int iparm[64];
  double dparm[64];
  const int mtype = -2, solver = 0, one = 1, msglvl = 0;
  int error = 0;
  pardisoinit(pt, &mtype, &solver, iparm, dparm, &error);
  ASSERT_EQ(error, 0);
  iparm[5] = 1;  // overwrite the right-hand side, as Ipopt asks
  int phase = 11, nrhs = 0, perm = 0;
  double ddum = 0.0;
  pardiso(pt, &one, &one, &mtype, &phase, &csr.n, csr.a.data(), csr.ia.data(), csr.ja.data(),
          &perm, &nrhs, iparm, &msglvl, &ddum, &ddum, &error, dparm);
  ASSERT_EQ(error, 0);
  phase = 22;
  pardiso(pt, &one, &one, &mtype, &phase, &csr.n, csr.a.data(), csr.ia.data(), csr.ja.data(),
          &perm, &nrhs, iparm, &msglvl, &ddum, &ddum, &error, dparm);
  ASSERT_EQ(error, 0);
  *negative = iparm[22];
  EXPECT_EQ(iparm[21] + iparm[22], csr.n);
  EXPECT_EQ(iparm[13], 0);
  Eigen::VectorXd b = Eigen::VectorXd::Random(csr.n);
  Eigen::VectorXd x = b;
  std::vector<double> xdum(csr.n);
  phase = 33;
  nrhs = 1;
  pardiso(pt, &one, &one, &mtype, &phase, &csr.n, csr.a.data(), csr.ia.data(), csr.ja.data(),
          &perm, &nrhs, iparm, &msglvl, x.data(), xdum.data(), &error, dparm);
  ASSERT_EQ(error, 0);
  *residual = (r.k * x - b).norm() / b.norm();
  phase = -1;
  pardiso(pt, &one, &one, &mtype, &phase, &csr.n, csr.a.data(), csr.ia.data(), csr.ja.data(),
          &perm, &nrhs, iparm, &msglvl, &ddum, &ddum, &error, dparm);
  EXPECT_EQ(pt[0], nullptr);
}

TEST(PardisoInterface, StructuredAndFallbackPathsGiveTheDenseInertia) {
  std::mt19937_64 rng(5);
  testing::RandomKkt r = MakeRandomKkt(rng, 6, 6, 2, 7, -1.5, 3.0);
  const int dense_neg = DenseNegativeCount(r.k);
  landkit_kkt_reset_stats();
  int neg = -1;
  double res = 1.0;
  RunPardisoPhases(r, /*with_structure=*/true, &neg, &res);
  EXPECT_EQ(neg, dense_neg);
  EXPECT_LT(res, 1e-10);
  LandkitKktStats st{};
  landkit_kkt_get_stats(&st);
  EXPECT_EQ(st.factorizations, 1);
  EXPECT_EQ(st.structured, 1);

  RunPardisoPhases(r, /*with_structure=*/false, &neg, &res);
  EXPECT_EQ(neg, dense_neg);
  EXPECT_LT(res, 1e-8);
  landkit_kkt_get_stats(&st);
  EXPECT_EQ(st.factorizations, 2);
  EXPECT_EQ(st.structured, 1);
  EXPECT_EQ(st.fallback_no_structure, 1);
  landkit_kkt_clear_structure();
}

TEST(PardisoInterface, LabelsFollowIpoptsAugmentedOrder) {
  const std::vector<int> xs = {0, 0, 1}, cs = {0}, ds = {0, 1};
  landkit_kkt_set_structure(xs.data(), 3, cs.data(), 1, ds.data(), 2);
  // [x (3), s (2), y_c (1), y_d (2)]
  EXPECT_EQ(LabelsForDimension(8), (std::vector<int>{0, 0, 1, -1, -1, 0, -1, -1}));
  // restoration: [x, n_c, p_c, n_d, p_d (6 elastic), s, y_c, y_d]
  const std::vector<int> resto = LabelsForDimension(3 + 3 * 1 + 4 * 2);
  ASSERT_EQ(resto.size(), 14u);
  EXPECT_EQ(resto[11], 0);  // y_c
  EXPECT_EQ(resto[3], -1);
  EXPECT_TRUE(LabelsForDimension(9).empty());
  landkit_kkt_clear_structure();
  EXPECT_TRUE(LabelsForDimension(8).empty());
}

}  // namespace
}  // namespace landkit::solvers::kkt

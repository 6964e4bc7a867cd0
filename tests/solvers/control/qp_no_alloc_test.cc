// The QP solve does not touch the heap once its workspace and result are sized.
//
// How it is checked: this executable interposes malloc, calloc, realloc and the aligned
// allocators (glibc exports the real ones as __libc_*), so every heap request of the process
// — Eigen's aligned_malloc, operator new, std::vector — is counted while a flag is on. It is
// a separate executable so the interposition affects nothing else. Under AddressSanitizer
// (which owns malloc) the interposition is compiled out and the tests are skipped.
#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>
#include <limits>
#include <random>
#include <vector>

#include "solvers/control/qp_solver.h"
#include "tests/solvers/control/qp_test_problems.h"

#include "tests/common/malloc_counter.h"

namespace landkit::solvers {
namespace {

using testing::MakeRandomFeasibleQp;
using testing::MakeWbcLikeQp;
using testing::QpProblem;

// Counts heap requests made while it is alive.
class AllocationCounter {
 public:
  AllocationCounter() {
    test::g_heap_calls.store(0);
    test::t_counting = true;
  }
  ~AllocationCounter() { test::t_counting = false; }
  long count() const { return test::g_heap_calls.load(); }
};

QpStatus Solve(const QpProblem& p, QpWorkspace& ws, QpResult* r) {
  return SolveQp(p.G, p.g, p.A_eq, p.b_eq, p.A_in, p.b_in, QpOptions{}, ws, r);
}

TEST(QpNoAlloc, CounterSeesEigenAndNewAllocations) {
  if (!LANDKIT_COUNT_MALLOC) GTEST_SKIP() << "malloc interposition off under ASan";
  long count = 0;
  {
    AllocationCounter counter;
    Eigen::VectorXd v(100);
    v.setOnes();
    std::vector<int> w(10, 1);
    count = counter.count();
    EXPECT_GT(v.sum() + w[0], 0.0);
  }
  EXPECT_GE(count, 2);
}

TEST(QpNoAlloc, RepeatedWbcSizedSolvesDoNotAllocate) {
  if (!LANDKIT_COUNT_MALLOC) GTEST_SKIP() << "malloc interposition off under ASan";
  std::mt19937_64 rng(41);
  std::vector<QpProblem> problems;
  for (int i = 0; i < 100; ++i) problems.push_back(MakeWbcLikeQp(rng, 4));
  for (int i = 0; i < 100; ++i) problems.push_back(MakeRandomFeasibleQp(rng, 18, 6, 24));
  QpWorkspace ws(18, 6, 24);
  QpResult result;
  ASSERT_EQ(Solve(problems[0], ws, &result), QpStatus::kOptimal);  // sizes the result

  int optimal = 0;
  long count = 0;
  {
    AllocationCounter counter;
    for (const QpProblem& p : problems) optimal += Solve(p, ws, &result) == QpStatus::kOptimal;
    count = counter.count();
  }
  EXPECT_EQ(count, 0);
  EXPECT_EQ(optimal, 200);
}

TEST(QpNoAlloc, SmallerProblemsAndFailuresDoNotAllocate) {
  if (!LANDKIT_COUNT_MALLOC) GTEST_SKIP() << "malloc interposition off under ASan";
  // One workspace sized for 4 feet; stance sets of 1–4 feet (one result per size, as a WBC
  // would keep them), plus infeasible, non-convex and NaN inputs.
  std::mt19937_64 rng(43);
  std::vector<QpProblem> problems[4];
  for (int feet = 1; feet <= 4; ++feet) {
    for (int i = 0; i < 25; ++i) problems[feet - 1].push_back(MakeWbcLikeQp(rng, feet));
  }
  QpProblem infeasible = MakeRandomFeasibleQp(rng, 18, 6, 23);
  infeasible.A_in.conservativeResize(24, 18);
  infeasible.b_in.conservativeResize(24);
  infeasible.A_in.row(23) = -infeasible.A_in.row(0);
  infeasible.b_in(23) = -infeasible.b_in(0) + 1.0;
  QpProblem non_convex = MakeRandomFeasibleQp(rng, 18, 6, 24);
  non_convex.G(5, 5) = -1.0;
  QpProblem with_nan = MakeRandomFeasibleQp(rng, 18, 6, 24);
  with_nan.b_in(3) = std::numeric_limits<double>::quiet_NaN();

  QpWorkspace ws(18, 6, 24);
  QpResult results[4];
  for (int k = 0; k < 4; ++k) ASSERT_EQ(Solve(problems[k][0], ws, &results[k]), QpStatus::kOptimal);
  QpResult full_size = results[3];

  int optimal = 0;
  QpStatus s_infeasible, s_non_convex, s_nan;
  long count = 0;
  {
    AllocationCounter counter;
    for (int i = 0; i < 25; ++i) {
      for (int k = 0; k < 4; ++k) {
        optimal += Solve(problems[k][i], ws, &results[k]) == QpStatus::kOptimal;
      }
    }
    s_infeasible = Solve(infeasible, ws, &full_size);
    s_non_convex = Solve(non_convex, ws, &full_size);
    s_nan = Solve(with_nan, ws, &full_size);
    count = counter.count();
  }
  EXPECT_EQ(count, 0);
  EXPECT_EQ(optimal, 100);
  EXPECT_EQ(s_infeasible, QpStatus::kInfeasible);
  EXPECT_EQ(s_non_convex, QpStatus::kNotPositiveDefinite);
  EXPECT_EQ(s_nan, QpStatus::kInvalidInput);
}

}  // namespace
}  // namespace landkit::solvers

// WholeBodyController::Compute does not touch the heap once the controller is built.
//
// How it is checked: this executable replaces malloc, calloc, realloc and the aligned
// allocators with counting wrappers around glibc's __libc_* entry points, so every heap request
// (Eigen's aligned_malloc, operator new, std::vector) is counted while a flag is on. Separate
// executable so the interposition affects nothing else; compiled out (tests skipped) under
// AddressSanitizer, which owns malloc.
#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>
#include <limits>
#include <random>
#include <vector>

#include "solvers/control/wbc.h"
#include "tests/solvers/control/wbc_test_util.h"

#include "tests/common/malloc_counter.h"

namespace landkit::solvers {
namespace {

TEST(WbcNoAllocTest, CounterSeesAllocations) {
#if !LANDKIT_COUNT_MALLOC
  GTEST_SKIP() << "malloc counting disabled under AddressSanitizer";
#endif
  test::g_heap_calls.store(0);
  test::t_counting = true;
  Eigen::VectorXd v(100);
  v.setOnes();
  test::t_counting = false;
  EXPECT_GE(test::g_heap_calls.load(), 1) << "the interposed malloc is not being called";
  EXPECT_EQ(v.sum(), 100.0);
}

TEST(WbcNoAllocTest, ComputeDoesNotAllocate) {
#if !LANDKIT_COUNT_MALLOC
  GTEST_SKIP() << "malloc counting disabled under AddressSanitizer";
#endif
  const plant::RobotModel model = testing::WbcTestModel();
  plant::RobotData data(model);
  WholeBodyController wbc(model, WbcOptions{});
  std::mt19937_64 rng(31);
  const StanceMask masks[] = {{true, true, true, true},   {true, false, false, true},
                              {false, false, false, false}, {true, true, true, false},
                              {false, true, false, false}};
  // Inputs prepared outside the counted region; stance counts change between calls so the
  // per-count QP results are all exercised, plus a NaN input and an infeasible force plan.
  // Calls 40..59 have straight knees (rank-deficient leg Jacobians): the task priority's
  // eigen-decomposition path (wbc.h) is exercised too.
  constexpr int kCalls = 60;
  std::vector<plant::MultibodyState> states;
  std::vector<WbcCommand> commands;
  std::vector<StanceMask> stances;
  for (int i = 0; i < kCalls; ++i) {
    const StanceMask& m = masks[i % 5];
    states.push_back(testing::RandomState(model, data, rng));
    if (i >= 40) {
      for (int leg = 0; leg < plant::kNumLegs; ++leg) states.back().q(3 * leg + 2) = 0.0;
    }
    commands.push_back(testing::RandomCommand(model, data, states.back(), m, rng));
    stances.push_back(m);
  }
  commands[7].f_plan_W[0] = Eigen::Vector3d(100.0, 0.0, 5.0);
  states[11].q(3) = std::numeric_limits<double>::quiet_NaN();
  int ok = 0;
  test::g_heap_calls.store(0);
  test::t_counting = true;
  for (int i = 0; i < kCalls; ++i) {
    const WbcOutput out = wbc.Compute(states[i], stances[i], commands[i]);
    ok += out.status == WbcStatus::kOk ? 1 : 0;
  }
  test::t_counting = false;
  EXPECT_EQ(test::g_heap_calls.load(), 0);
  EXPECT_EQ(ok, kCalls - 1);
  EXPECT_GT(wbc.pinv_fallbacks(), 0) << "the eigen path was not exercised";
}

}  // namespace
}  // namespace landkit::solvers

// LandingController::Tick does not touch the heap once the controller is built and reset,
// through every phase: airborne ticks with plan requests and releases (the plan copies),
// touchdown, stance (WBC), final, and non-finite inputs; with and without the stance MPC.
//
// How it is checked: this executable replaces malloc, calloc, realloc and the aligned
// allocators with counting wrappers around glibc's __libc_* entry points. Only the calling
// thread counts (thread_local flag): the plan worker thread allocates freely by design
// (plan_worker.h). Compiled out (tests skipped) under AddressSanitizer, which owns malloc.
#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>
#include <limits>
#include <vector>

#include "tests/solvers/control/controller_test_util.h"

#include "tests/common/malloc_counter.h"

namespace landkit::solvers {
namespace {

TEST(LandingControllerNoAlloc, CounterSeesAllocations) {
#if !LANDKIT_COUNT_MALLOC
  GTEST_SKIP() << "malloc counting disabled under AddressSanitizer";
#endif
  test::g_heap_calls.store(0);
  test::t_counting = true;
  std::vector<double> v(100, 1.0);
  test::t_counting = false;
  EXPECT_GE(test::g_heap_calls.load(), 1) << "the interposed malloc is not being called";
  EXPECT_EQ(v.size(), 100u);
}

TEST(LandingControllerNoAlloc, TickDoesNotAllocateInAnyPhase) {
#if !LANDKIT_COUNT_MALLOC
  GTEST_SKIP() << "malloc counting disabled under AddressSanitizer";
#endif
  const plant::RobotModel model = testing::ControllerTestModel();
  for (int variant = 0; variant < 4; ++variant) {
    const bool fail = variant % 2 == 1;
    LandingControllerOptions o;
    o.stance_mpc = variant >= 2;  // stance / final forces from the stance MPC
    LandingController c(model, o,
                        testing::FixedLatency(std::make_unique<testing::GuessSource>(model, 0.0, fail)));
    // Inputs prepared outside the counted region.
    std::vector<plant::ControllerInput> inputs;
    for (int i = 0; i < 700; ++i) {
      plant::ControllerInput in = testing::FallingInput(0.002 * i);
      if (i >= 150) in.body.v_W.setZero();
      if (i == 150) in.qd(5) = 15.0;  // touchdown
      if (i == 200) in.body.v_W.x() = std::numeric_limits<double>::quiet_NaN();
      if (i == 201) in.q(2) = std::numeric_limits<double>::quiet_NaN();
      inputs.push_back(in);
    }
    c.Reset(inputs[0]);
    bool stance = false, final_phase = false, fallback = false;
    long heap = 0;
    for (const plant::ControllerInput& in : inputs) {
      test::g_heap_calls.store(0);
      test::t_counting = true;
      const plant::ControllerOutput out = c.Tick(in);
      test::t_counting = false;
      heap += test::g_heap_calls.load();
      EXPECT_EQ(test::g_heap_calls.load(), 0) << "t = " << in.t << " phase " << LandingPhaseName(c.Phase())
                                        << ": " << out.message;
      stance |= c.Phase() == LandingPhase::kStance;
      final_phase |= c.Phase() == LandingPhase::kFinal;
      fallback |= c.Phase() == LandingPhase::kFallback;
    }
    EXPECT_EQ(heap, 0);
    if (o.stance_mpc) {
      EXPECT_GT(c.MpcSolves(), 10) << "the MPC must run in the counted ticks";
    } else {
      EXPECT_EQ(c.MpcSolves(), 0);
    }
    if (fail) {
      EXPECT_TRUE(final_phase) << "plan-free landing";
      EXPECT_TRUE(c.PlanFreeLanding());
      EXPECT_FALSE(stance);
      EXPECT_FALSE(fallback);
    } else {
      EXPECT_TRUE(stance);
      EXPECT_TRUE(final_phase);
    }
  }
}

}  // namespace
}  // namespace landkit::solvers

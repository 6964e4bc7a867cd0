// The landing NLP's evaluation callbacks (objective, gradient, constraints, Jacobian, Hessian)
// do not touch the heap. Checked by interposing malloc / calloc / realloc / aligned allocation
// in this separate executable (glibc exports the real allocators as __libc_*); operator new
// ends in malloc, so std::vector and Eigen allocations are counted too. Skipped under ASan,
// which owns malloc.
#include <atomic>
#include <cstddef>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "solvers/planning/landing_nlp.h"
#include "tests/solvers/planning/nlp_test_model.h"

#include "tests/common/malloc_counter.h"

namespace landkit::solvers {
namespace {

TEST(LandingNlpNoAlloc, EvaluationCallbacksDoNotAllocate) {
#if !LANDKIT_COUNT_MALLOC
  GTEST_SKIP() << "malloc interposition disabled under AddressSanitizer";
#endif
  // The counter itself must see allocations, or the test could not fail.
  ASSERT_TRUE(test::CounterSeesAllocations()) << "allocation counting is not active";

  const plant::RobotModel model = testing::MakeTestRobotModel();
  const plant::SrbmParams srbm = testing::MakeTestSrbmParams(model);
  for (Transcription tr : {Transcription::kForwardEuler, Transcription::kTrapezoidalFull}) {
    for (bool kin : {true, false}) {
      LandingNlpOptions o;
      o.transcription = tr;
      o.kinematics = kin;
      LandingNlp nlp(model, srbm, o);
      const NlpSizes sz = nlp.Sizes();
      std::vector<double> x(sz.n), grad(sz.n), g(sz.m), lambda(sz.m, 0.3), jac(sz.nnz_jac),
          hess(sz.nnz_hess);
      nlp.InitialPoint(x);
      test::g_heap_calls.store(0);
      test::t_counting = true;
      double f = 0.0;
      for (int rep = 0; rep < 3; ++rep) {
        f += nlp.Objective(x);
        nlp.ObjectiveGradient(x, grad);
        nlp.Constraints(x, g);
        nlp.JacobianValues(x, jac);
        nlp.HessianValues(x, 1.0, lambda, hess);
      }
      test::t_counting = false;
      EXPECT_EQ(test::g_heap_calls.load(), 0) << TranscriptionName(tr) << (kin ? "" : " stage 1");
      EXPECT_TRUE(std::isfinite(f));
    }
  }
}

}  // namespace
}  // namespace landkit::solvers

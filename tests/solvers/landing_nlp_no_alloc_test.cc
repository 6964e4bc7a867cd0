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

#include "solvers/landing_nlp.h"
#include "tests/solvers/nlp_test_model.h"

#if defined(__SANITIZE_ADDRESS__)
#define LANDKIT_NLP_COUNT_MALLOC 0
#else
#define LANDKIT_NLP_COUNT_MALLOC 1
#endif

namespace {
std::atomic<bool> g_count{false};
std::atomic<long> g_calls{0};
void Note() {
  if (g_count.load(std::memory_order_relaxed)) g_calls.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

#if LANDKIT_NLP_COUNT_MALLOC
extern "C" {
void* __libc_malloc(size_t size);
void* __libc_calloc(size_t n, size_t size);
void* __libc_realloc(void* p, size_t size);
void* __libc_memalign(size_t alignment, size_t size);
void* malloc(size_t size) {
  Note();
  return __libc_malloc(size);
}
void* calloc(size_t n, size_t size) {
  Note();
  return __libc_calloc(n, size);
}
void* realloc(void* p, size_t size) {
  Note();
  return __libc_realloc(p, size);
}
void* memalign(size_t alignment, size_t size) {
  Note();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(size_t alignment, size_t size) {
  Note();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, size_t alignment, size_t size) {
  Note();
  *out = __libc_memalign(alignment, size);
  return *out ? 0 : 12;
}
}
#endif

namespace landkit::solvers {
namespace {

TEST(LandingNlpNoAlloc, EvaluationCallbacksDoNotAllocate) {
#if !LANDKIT_NLP_COUNT_MALLOC
  GTEST_SKIP() << "malloc interposition disabled under AddressSanitizer";
#endif
  // The counter itself must see allocations, or the test could not fail.
  g_calls = 0;
  g_count = true;
  std::vector<double>* probe = new std::vector<double>(100);
  g_count = false;
  delete probe;
  ASSERT_GT(g_calls.load(), 0) << "allocation counting is not active";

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
      g_calls = 0;
      g_count = true;
      double f = 0.0;
      for (int rep = 0; rep < 3; ++rep) {
        f += nlp.Objective(x);
        nlp.ObjectiveGradient(x, grad);
        nlp.Constraints(x, g);
        nlp.JacobianValues(x, jac);
        nlp.HessianValues(x, 1.0, lambda, hess);
      }
      g_count = false;
      EXPECT_EQ(g_calls.load(), 0) << TranscriptionName(tr) << (kin ? "" : " stage 1");
      EXPECT_TRUE(std::isfinite(f));
    }
  }
}

}  // namespace
}  // namespace landkit::solvers

// solvers::Mlp::Predict does not touch the heap (it runs in the controller's first airborne
// solve). Checked by interposing the allocator in this separate executable
// (tests/common/malloc_counter.h); skipped under ASan, which owns malloc.
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "solvers/planning/warmstart/mlp.h"
#include "tests/solvers/planning/warmstart/mlp_test_net.h"

#include "tests/common/malloc_counter.h"

namespace landkit::solvers {
namespace {

TEST(MlpNoAlloc, PredictDoesNotAllocate) {
#if !LANDKIT_COUNT_MALLOC
  GTEST_SKIP() << "malloc interposition disabled under AddressSanitizer";
#endif
  // The counter itself must see allocations, or the test could not fail.
  ASSERT_TRUE(test::CounterSeesAllocations()) << "allocation counting is not active";

  const std::string path = ::testing::TempDir() + "landkit_mlp_no_alloc.mlp";
  for (const char* activation : {"tanh", "relu"}) {
    const learn::MlpWeights w = landkit::testing::MakeRandomMlpWeights({9, 128, 128, 972}, activation, 3);
    learn::WriteMlpFile(path, w);
    const Mlp net = Mlp::Load(path);
    std::mt19937_64 rng(4);
    const std::vector<double> z = landkit::testing::RandomInput(w, rng);
    std::vector<double> y(972);
    net.Predict(z, y);  // nothing lazily initialized either: counted from the first call on
    long calls = 0;
    {
      test::HeapCallCounter counter;
      for (int k = 0; k < 10; ++k) net.Predict(z, y);
      calls = counter.count();
    }
    EXPECT_EQ(calls, 0) << activation;
  }
  std::remove(path.c_str());
}

}  // namespace
}  // namespace landkit::solvers

// The multibody algorithms do not touch the heap after RobotData is constructed (multibody.h).
//
// How it is checked: this executable replaces malloc, calloc, realloc and the aligned
// allocators with counting wrappers (tests/common/malloc_counter.h), so every heap request made
// while the algorithms run is counted — Eigen's aligned_malloc, operator new, std containers.
// It links the same landkit_plant library as everything else (no second copy of multibody.cc).
// Separate executable so the interposition affects nothing else; compiled out (tests skipped)
// under AddressSanitizer, which owns malloc.
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "plant/multibody.h"
#include "tests/plant/dynamics_test_util.h"

#include "tests/common/malloc_counter.h"

namespace landkit::plant {
namespace {

TEST(MultibodyNoAllocTest, AlgorithmsDoNotAllocate) {
#if !LANDKIT_COUNT_MALLOC
  GTEST_SKIP() << "malloc counting disabled under AddressSanitizer";
#endif
  const RobotModel model = testing::TestModel();
  RobotData data(model);
  std::mt19937_64 rng(41);
  std::vector<MultibodyState> states;
  for (int i = 0; i < 20; ++i) states.push_back(testing::RandomState(model, rng));
  ContactForces f;
  for (auto& fc : f) fc = Eigen::Vector3d(1.0, -2.0, 30.0);
  const JointVector tau = JointVector::Constant(0.5);
  double sink = 0.0;
  long heap_calls = 0;
  {
    test::HeapCallCounter counter;
    for (const MultibodyState& s : states) {
      ForwardKinematics(model, data, s);
      sink += MassMatrix(model, data)(0, 0);
      sink += BiasForces(model, data)(6);
      for (int c = 0; c < kNumContactPoints; ++c) {
        sink += ContactPosition(data, c).x();
        sink += ContactJacobian(model, data, c)(0, 0);
        sink += ContactJdotV(data, c).z();
      }
      sink += ForwardDynamics(model, data, s, tau, &f)(0);
      sink += KineticEnergy(model, data, s.v);
      sink += CompositeInertia(model, data, s.q).mass;
    }
    heap_calls = counter.count();
  }
  EXPECT_EQ(heap_calls, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

// The counter works: a heap allocation while counting is seen (Eigen and operator new).
TEST(MultibodyNoAllocTest, CounterSeesAllocations) {
#if !LANDKIT_COUNT_MALLOC
  GTEST_SKIP() << "malloc counting disabled under AddressSanitizer";
#endif
  long heap_calls = 0;
  {
    test::HeapCallCounter counter;
    Eigen::VectorXd v(100);
    v.setOnes();
    auto* p = new std::vector<double>(100);
    heap_calls = counter.count();
    delete p;
  }
  EXPECT_GE(heap_calls, 2);
}

}  // namespace
}  // namespace landkit::plant

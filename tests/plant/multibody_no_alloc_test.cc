// The multibody algorithms do not allocate after RobotData is constructed (multibody.h). This
// executable compiles plant/multibody.cc itself with EIGEN_RUNTIME_NO_MALLOC and assertions on
// (NDEBUG removed), so any Eigen heap allocation inside the algorithms aborts the test, and it
// counts every global operator new (std containers, strings) while the algorithms run.
#include <atomic>
#include <cstdlib>
#include <new>
#include <random>

#include <gtest/gtest.h>

#include "plant/multibody.h"
#include "tests/plant/dynamics_test_util.h"

namespace {
std::atomic<long> g_news{0};
bool g_counting = false;
}  // namespace

// The replacements pair new with malloc and delete with free; GCC cannot see that pairing.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  if (g_counting) ++g_news;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace landkit::plant {
namespace {

TEST(MultibodyNoAllocTest, AlgorithmsDoNotAllocate) {
  const RobotModel model = testing::TestModel();
  RobotData data(model);
  std::mt19937_64 rng(41);
  std::vector<MultibodyState> states;
  for (int i = 0; i < 20; ++i) states.push_back(testing::RandomState(model, rng));
  ContactForces f;
  for (auto& fc : f) fc = Eigen::Vector3d(1.0, -2.0, 30.0);
  const JointVector tau = JointVector::Constant(0.5);
  double sink = 0.0;
  g_counting = true;
  Eigen::internal::set_is_malloc_allowed(false);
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
  Eigen::internal::set_is_malloc_allowed(true);
  g_counting = false;
  EXPECT_EQ(g_news.load(), 0);
  EXPECT_TRUE(std::isfinite(sink));
}

// The counter works: a heap allocation while counting is seen.
TEST(MultibodyNoAllocTest, CounterSeesAllocations) {
  g_news = 0;
  g_counting = true;
  auto* p = new std::vector<double>(100);
  g_counting = false;
  delete p;
  EXPECT_GE(g_news.load(), 1);
}

}  // namespace
}  // namespace landkit::plant

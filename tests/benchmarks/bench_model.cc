// Speed of the full-plant quantities a whole-body controller needs each tick: forward
// kinematics, mass matrix (CRBA), bias forces (RNEA), the 8 contact Jacobians and their J-dot v,
// measured as one set (target <= 10 us on the project machine) and separately.
// Uses the repository's Mini Cheetah model (data/robots/mini_cheetah).
#include <random>

#include <benchmark/benchmark.h>

#include "plant/multibody.h"
#include "plant/robot_loader.h"

namespace landkit::plant {
namespace {

RobotModel BenchModel() { return LoadRobotModel(LANDKIT_SOURCE_DIR "/data/robots/mini_cheetah"); }

// A fixed pool of random states so the branch predictor does not see one state only.
std::vector<MultibodyState> States(const RobotModel& model) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<MultibodyState> states(64);
  for (MultibodyState& s : states) {
    s.p_W = Eigen::Vector3d(u(rng), u(rng), 0.5);
    s.quat_WB = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
    for (int j = 0; j < kNumJoints; ++j) s.q(j) = model.nominal_q(j) + u(rng);
    for (int i = 0; i < kNv; ++i) s.v(i) = 3.0 * u(rng);
  }
  return states;
}

void BM_ModelSet(benchmark::State& st) {
  const RobotModel model = BenchModel();
  RobotData data(model);
  const std::vector<MultibodyState> states = States(model);
  std::array<ContactJacobianType, kNumContactPoints> jac;
  std::array<Eigen::Vector3d, kNumContactPoints> jdv;
  size_t k = 0;
  for (auto _ : st) {
    const MultibodyState& s = states[k++ % states.size()];
    ForwardKinematics(model, data, s);
    benchmark::DoNotOptimize(MassMatrix(model, data).data());
    benchmark::DoNotOptimize(BiasForces(model, data).data());
    for (int c = 0; c < kNumContactPoints; ++c) {
      jac[c] = ContactJacobian(model, data, c);
      jdv[c] = ContactJdotV(data, c);
    }
    benchmark::DoNotOptimize(jac.data());
    benchmark::DoNotOptimize(jdv.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_ModelSet);

void BM_ForwardKinematics(benchmark::State& st) {
  const RobotModel model = BenchModel();
  RobotData data(model);
  const std::vector<MultibodyState> states = States(model);
  size_t k = 0;
  for (auto _ : st) {
    ForwardKinematics(model, data, states[k++ % states.size()]);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_ForwardKinematics);

void BM_MassMatrix(benchmark::State& st) {
  const RobotModel model = BenchModel();
  RobotData data(model);
  const std::vector<MultibodyState> states = States(model);
  ForwardKinematics(model, data, states[0]);
  for (auto _ : st) benchmark::DoNotOptimize(MassMatrix(model, data).data());
}
BENCHMARK(BM_MassMatrix);

void BM_BiasForces(benchmark::State& st) {
  const RobotModel model = BenchModel();
  RobotData data(model);
  const std::vector<MultibodyState> states = States(model);
  ForwardKinematics(model, data, states[0]);
  for (auto _ : st) benchmark::DoNotOptimize(BiasForces(model, data).data());
}
BENCHMARK(BM_BiasForces);

void BM_ForwardDynamics(benchmark::State& st) {
  const RobotModel model = BenchModel();
  RobotData data(model);
  const std::vector<MultibodyState> states = States(model);
  const JointVector tau = JointVector::Constant(1.0);
  ContactForces f;
  for (auto& fc : f) fc = Eigen::Vector3d(1.0, 2.0, 30.0);
  size_t k = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(
        ForwardDynamics(model, data, states[k++ % states.size()], tau, &f).data());
  }
}
BENCHMARK(BM_ForwardDynamics);

}  // namespace
}  // namespace landkit::plant

BENCHMARK_MAIN();

// Cost of one OdeWorld::Step (dWorldStep at 1 kHz + collision + actuator model + sensors) for
// the Mini Cheetah: in flight (no contacts) and standing under joint PD (4 feet, up to 4
// contacts each), with and without the reflected-rotor-inertia rows.
//   build/tests/benchmarks/bench_world --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "plant/leg_kinematics.h"
#include "plant/pd_controller.h"
#include "plant/robot_loader.h"
#include "toolkit/sim/ode_world.h"

namespace {

using landkit::plant::JointVector;
using namespace landkit;

const plant::RobotModel& Model() {
  static const plant::RobotModel model =
      plant::LoadRobotModel(LANDKIT_SOURCE_DIR "/data/robots/mini_cheetah");
  return model;
}

sim::InitialState Crouch(bool standing) {
  sim::InitialState s;
  for (int leg = 0; leg < 4; ++leg) s.q.segment<3>(3 * leg) << 0.0, -0.8, 1.6;
  double lowest = 0.0;
  for (int leg = 0; leg < 4; ++leg) {
    const Eigen::Vector3d q_leg = s.q.segment<3>(3 * leg);
    lowest = std::min(lowest, plant::FootPositionInBody<double>(Model().legs, leg, q_leg).z());
  }
  s.p_W = Eigen::Vector3d(0, 0, -lowest + Model().contact.foot_radius + (standing ? 0.002 : 50.0));
  return s;
}

// state.range(0): 1 standing on the ground, 0 in flight; state.range(1): rotor rows on/off;
// state.range(2): dry friction as implicit bounded rows (1) or explicit regularised (0).
void BM_OdeStep(benchmark::State& state) {
  const bool standing = state.range(0) != 0;
  sim::OdeWorldOptions o;
  o.rotor_inertia = state.range(1) != 0;
  o.implicit_dry_friction = state.range(2) != 0;
  sim::OdeWorld world(Model(), o);
  world.Reset(Crouch(standing));
  plant::PdHoldController pd;
  const plant::JointCommand cmd = pd.Command();
  // Settle first so the contacts are steady.
  for (int i = 0; i < 1000; ++i) {
    const auto& s = world.State();
    world.Step(plant::EvaluateJointCommand(cmd, s.q, s.qd));
  }
  int steps = 0;
  for (auto _ : state) {
    const auto& s = world.State();
    benchmark::DoNotOptimize(world.Step(plant::EvaluateJointCommand(cmd, s.q, s.qd)));
    if (!standing && ++steps == 2000) {  // keep the free fall from going on forever
      state.PauseTiming();
      world.Reset(Crouch(false));
      steps = 0;
      state.ResumeTiming();
    }
  }
  state.counters["contacts"] = world.Contacts().num_contacts;
  state.SetLabel(std::string(standing ? "standing" : "flight") +
                 (o.rotor_inertia ? ", rotor rows" : ", no rotor rows") +
                 (o.implicit_dry_friction ? ", implicit dry friction" : ", explicit dry friction"));
}
BENCHMARK(BM_OdeStep)->ArgsProduct({{0, 1}, {0, 1}, {0, 1}})->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();

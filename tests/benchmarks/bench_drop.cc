// Real-time factor of a whole `landkit drop` loop (ODE world 1 kHz + controller 500 Hz +
// recorder + outcome classification; no file output): simulated seconds per wall second,
// reported as the counter `rtf`. Two stacks: the PD baseline and the landing controller with
// real Ipopt plans in deterministic latency mode (the simulation waits for each solve, so its
// RTF is bounded by the solves: ~4 plans of 0.3-0.7 s for a 1 m drop). Run e.g.
//   build/tests/benchmarks/bench_drop --benchmark_repetitions=3
#include <cstdlib>

#include <benchmark/benchmark.h>

#include "analyses/closed_loop.h"
#include "analyses/drop_config.h"
#include "plant/pd_controller.h"
#include "plant/robot_loader.h"
#include "solvers/landing_controller.h"
#include "toolkit/sim/ode_world.h"

namespace {

using namespace landkit;

const plant::RobotModel& Model() {
  static const plant::RobotModel m =
      plant::LoadRobotModel(LANDKIT_SOURCE_DIR "/data/robots/mini_cheetah");
  return m;
}

analyses::DropScenario OneMetre() {
  analyses::DropScenario s;
  s.height = 1.0;
  s.duration = 2.0;
  return s;
}

void BM_DropPd(benchmark::State& state) {
  const analyses::DropScenario s = OneMetre();
  double sim = 0.0, wall = 0.0;
  for (auto _ : state) {
    sim::OdeWorld world(Model());
    world.Reset(analyses::MakeInitialState(Model(), s));
    plant::PdHoldController pd;
    analyses::ClosedLoopOptions o;
    o.control_divider = s.ControlDivider();
    o.duration = s.duration;
    const analyses::ClosedLoopResult r = analyses::RunClosedLoop(Model(), world, pd, nullptr, o);
    sim += r.record.samples.back().t;
    wall += r.loop_wall_time;
  }
  state.counters["rtf"] = sim / wall;
}
BENCHMARK(BM_DropPd)->Unit(benchmark::kMillisecond);

void BM_DropLandingDeterministic(benchmark::State& state) {
  ::setenv("OMP_NUM_THREADS", "1", 0);
  const analyses::DropScenario s = OneMetre();
  const solvers::LandingControllerConfig cfg =
      solvers::LoadLandingControllerConfig(LANDKIT_SOURCE_DIR "/data/controllers/landing.yaml");
  double sim = 0.0, wall = 0.0;
  for (auto _ : state) {
    sim::OdeWorld world(Model());
    world.Reset(analyses::MakeInitialState(Model(), s));
    solvers::LandingController c(Model(), cfg.controller, cfg.planner);
    analyses::LandingControllerProbe probe(c);
    analyses::ClosedLoopOptions o;
    o.control_divider = s.ControlDivider();
    o.duration = s.duration;
    const analyses::ClosedLoopResult r = analyses::RunClosedLoop(Model(), world, c, &probe, o);
    sim += r.record.samples.back().t;
    wall += r.loop_wall_time;
  }
  state.counters["rtf"] = sim / wall;
}
BENCHMARK(BM_DropLandingDeterministic)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();

// Real-time factor of a whole `landkit drop` loop (ODE world 1 kHz + controller 500 Hz +
// recorder + outcome classification; no file output): simulated seconds per wall second,
// reported as the counter `rtf`. Two stacks: the PD baseline and the landing controller with
// real Ipopt plans at a fixed simulated latency of 0.1 s (the simulation waits for each solve, so
// its RTF is bounded by the solves: ~4 plans of 0.3-0.7 s for a 1 m drop). Run e.g.
//   build/tests/benchmarks/bench_drop --benchmark_repetitions=3
#include <sys/resource.h>

#include <cmath>
#include <cstdlib>

#include <benchmark/benchmark.h>

#include "analyses/closed_loop.h"
#include "analyses/drop_config.h"
#include "analyses/plan_latency.h"
#include "plant/pd_controller.h"
#include "plant/robot_loader.h"
#include "solvers/control/landing_controller.h"
#include "toolkit/sim/ode_world.h"
#include "toolkit/common/cpu_time.h"

namespace {

using namespace landkit;

double ProcessCpu() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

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
  double sim = 0.0, wall = 0.0, cpu_process = 0.0, cpu_main = 0.0, solve_wall = 0.0,
         wbc_ticks = 0.0, waits = 0.0;
  int solves = 0;
  for (auto _ : state) {
    sim::OdeWorld world(Model());
    world.Reset(analyses::MakeInitialState(Model(), s));
    analyses::SimulatedLandingController sc =
        analyses::MakeSimulatedLandingController(Model(), cfg, analyses::PlanLatencyOptions{});
    solvers::LandingController& c = *sc.controller;
    analyses::LandingControllerProbe probe(c, sc.latency);
    analyses::ClosedLoopOptions o;
    o.control_divider = s.ControlDivider();
    o.duration = s.duration;
    const double p0 = ProcessCpu(), m0 = landkit::common::ThreadCpuSeconds();
    const analyses::ClosedLoopResult r = analyses::RunClosedLoop(Model(), world, c, &probe, o);
    cpu_process += ProcessCpu() - p0;
    cpu_main += landkit::common::ThreadCpuSeconds() - m0;
    sim += r.record.samples.back().t;
    wall += r.loop_wall_time;
    for (const analyses::LoopEvent& e : r.events) {
      if (e.type == "plan_released" && std::isfinite(e.solve_wall_time)) {
        solve_wall += e.solve_wall_time;
        ++solves;
      }
    }
    const int airborne = 0;  // LandingControllerProbe phase index of kAirborne
    for (const analyses::StepLog& st : r.steps)
      if (st.ticked && st.phase != airborne) wbc_ticks += st.tick_wall_time;  // stance / final
    waits += r.plan_wait_wall_time;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["rtf"] = sim / wall;
  // Per drop, s: process CPU, the worker's CPU (= process - main thread: the Ipopt solves),
  // the main thread's CPU (ODE + controller ticks + recorder), of which the WBC ticks; the
  // released solves' summed wall time, and the time the simulation held its clock for due
  // plans (fixed 0.1 s latency: the solves take longer than that).
  state.counters["cpu_process_s"] = cpu_process / n;
  state.counters["cpu_worker_s"] = (cpu_process - cpu_main) / n;
  state.counters["cpu_main_s"] = cpu_main / n;
  state.counters["wbc_ticks_s"] = wbc_ticks / n;
  state.counters["solve_wall_s"] = solve_wall / n;
  state.counters["solves"] = solves / n;
  state.counters["plan_wait_wall_s"] = waits / n;
}
BENCHMARK(BM_DropLandingDeterministic)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();

// WholeBodyController::Compute cost (target: ≤ 100 µs per call, the QP ≤ 20 µs of it), alone
// (BM_WbcCompute), as a 500 Hz tick beside a running Ipopt solve (BM_WbcTickBesideSolve;
// requirement: tick median ≤ 50 µs, p99 ≤ 100 µs with the solve running), and the whole
// LandingController::Tick in the stance phase beside a solve (BM_LandingTickBesideSolve), and
// the stance MPC's solve alone (BM_StanceMpcSolve).
//
// Each iteration runs Compute on the next of 64 seeded (state, command) pairs near a standing
// pose. Besides Google Benchmark's mean, the p50/p90/p99 of the per-call total, kinematics
// (dynamics terms + task priority) and QP (assembly + solve) times measured inside Compute
// are reported as counters in µs, with the mean QP iteration count. Run e.g.
//   build/tests/benchmarks/bench_wbc --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// BM_WbcTickBesideSolve: the real-time contract with a solve on the other core. The control
// thread (pinned to CPU 0) ticks at 500 Hz (absolute sleeps) for kTicks ticks; each tick is one
// WBC Compute plus a PlanWorker Poll (what LandingController::Tick adds around it). The worker
// thread (pinned to CPU 1) runs the controller's Ipopt plan source (data/controllers/landing.yaml).
// Arg 0: no solve. Arg 1: a solve running all the time (a new request as soon as an answer is
// released, alternating two falls). Arg 2: a request abandoned (its solve cancelled) 50 ms
// after it started, the ticks timed after the cancel. Counters: tick wall p50/p99 (µs),
// thread CPU p50/p99, lost_p50/p99 = wall − CPU (time the tick was off the CPU), the 1-minute
// load average before and after, solves completed, and for Arg 2 the time from Abandon() until
// the solve returned (cancel_latency_ms). Run e.g.
//   OMP_NUM_THREADS=1 build/tests/benchmarks/bench_wbc --benchmark_filter=Beside
#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <cstdlib>
#include <initializer_list>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Geometry>

#include "solvers/control/landing_controller.h"
#include "solvers/control/plan_worker.h"
#include "solvers/control/wbc.h"
#include "tests/solvers/control/controller_test_util.h"
#include "tests/solvers/control/wbc_test_util.h"

namespace {

using landkit::plant::MultibodyState;
using landkit::plant::RobotData;
using landkit::plant::RobotModel;
using landkit::solvers::StanceMask;
using landkit::solvers::WbcCommand;
using landkit::solvers::WbcOptions;
using landkit::solvers::WbcOutput;
using landkit::solvers::WbcStatus;
using landkit::solvers::WholeBodyController;

constexpr int kPoolSize = 64;

// The inputs both benchmarks cycle through: kPoolSize seeded (state, command) pairs near a
// standing pose for the stance `mask` (the same seed, so both see the same pool).
struct WbcPool {
  std::vector<MultibodyState> states;
  std::vector<WbcCommand> commands;
};

// straight_knees: every knee angle set to 0 after drawing the state (hip and knee axes parallel,
// the foot on their plane: each leg's Jacobian loses rank, the 4-foot contact task has rank
// 11 and the WBC takes its thresholded eigen path instead of the Cholesky one, wbc.h).
WbcPool MakeWbcPool(const RobotModel& model, RobotData& data, const StanceMask& mask,
                    bool straight_knees = false) {
  std::mt19937_64 rng(2024);
  WbcPool pool;
  for (int i = 0; i < kPoolSize; ++i) {
    pool.states.push_back(landkit::solvers::testing::RandomState(model, data, rng));
    if (straight_knees) {
      for (int leg = 0; leg < landkit::plant::kNumLegs; ++leg) {
        pool.states.back().q(3 * leg + 2) = 0.0;
      }
    }
    pool.commands.push_back(
        landkit::solvers::testing::RandomCommand(model, data, pool.states.back(), mask, rng));
  }
  return pool;
}

double ThreadCpuUs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e6 * t.tv_sec + 1e-3 * t.tv_nsec;
}

double Percentile(std::vector<double>& v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(p * (v.size() - 1) + 0.5));
  return v[i];
}

// Counters "<name>_p50_us", "<name>_p99_us", ... of `v` (µs) at the fractions `ps` (1 is
// named "<name>_max_us").
void PercentileCounters(benchmark::State& state, const std::string& name, std::vector<double> v,
                        std::initializer_list<double> ps) {
  for (double p : ps) {
    std::string key = name;
    key += p >= 1.0 ? "_max" : "_p";
    if (p < 1.0) key += std::to_string(std::lround(100.0 * p));
    key += "_us";
    state.counters[key] = Percentile(v, p);
  }
}

void RunWbcCompute(benchmark::State& state, bool straight_knees) {
  const RobotModel model = landkit::solvers::testing::WbcTestModel();
  RobotData data(model);
  WholeBodyController wbc(model, WbcOptions{});
  const int n_stance = static_cast<int>(state.range(0));
  StanceMask mask{false, false, false, false};
  if (n_stance == 4) mask = {true, true, true, true};
  if (n_stance == 2) mask = {true, false, false, true};
  const WbcPool pool = MakeWbcPool(model, data, mask, straight_knees);
  const std::vector<MultibodyState>& states = pool.states;
  const std::vector<WbcCommand>& commands = pool.commands;
  std::vector<double> total, kin, qp, cpu;
  std::vector<int> iters;
  cpu.reserve(1 << 20);
  iters.reserve(1 << 20);
  total.reserve(1 << 20);
  kin.reserve(1 << 20);
  qp.reserve(1 << 20);
  long iterations_sum = 0, failures = 0, calls = 0;
  int k = 0;
  for (auto _ : state) {
    const double c0 = ThreadCpuUs();
    const WbcOutput out = wbc.Compute(states[k], mask, commands[k]);
    const double c1 = ThreadCpuUs();
    benchmark::DoNotOptimize(out.tau.data());
    if (total.size() < total.capacity()) {
      total.push_back(out.time_total * 1e6);
      kin.push_back(out.time_kinematics * 1e6);
      qp.push_back(out.time_qp * 1e6);
      cpu.push_back(c1 - c0);
      iters.push_back(out.qp_iterations);
    }
    iterations_sum += out.qp_iterations;
    failures += out.status == WbcStatus::kOk ? 0 : 1;
    ++calls;
    k = (k + 1) % kPoolSize;
  }
  // What makes the tail: the calls above the wall-time p99, their QP iterations and thread
  // CPU time against all calls (CPU ≈ median while wall is far above: preemption by the
  // loaded machine, not work), and the first call (cold caches).
  if (!total.empty()) {
    state.counters["first_call_us"] = total.front();
    std::vector<double> sorted = total;
    const double p99 = Percentile(sorted, 0.99);
    double tail_cpu = 0.0, tail_iters = 0.0, all_iters = 0.0;
    int tail_n = 0;
    for (size_t i = 0; i < total.size(); ++i) {
      all_iters += iters[i];
      if (total[i] < p99) continue;
      tail_cpu += cpu[i];
      tail_iters += iters[i];
      ++tail_n;
    }
    state.counters["tail_cpu_mean_us"] = tail_n > 0 ? tail_cpu / tail_n : 0.0;
    state.counters["tail_qp_iters"] = tail_n > 0 ? tail_iters / tail_n : 0.0;
    state.counters["all_qp_iters"] = all_iters / total.size();
    PercentileCounters(state, "cpu", cpu, {0.5, 0.99});
  }
  PercentileCounters(state, "total", total, {0.5, 0.9, 0.99});
  PercentileCounters(state, "kin", kin, {0.5});
  PercentileCounters(state, "qp", qp, {0.5, 0.99});
  state.counters["qp_iters"] = calls > 0 ? static_cast<double>(iterations_sum) / calls : 0.0;
  state.counters["failures"] = static_cast<double>(failures);
  // Task pseudo-inverses that took the eigen path (wbc.h), per call.
  state.counters["pinv_fallbacks"] =
      calls > 0 ? static_cast<double>(wbc.pinv_fallbacks()) / calls : 0.0;
}
// state.range(0): number of stance feet (4: standing, 2: diagonal pair FR + HL, 0: flight).
void BM_WbcCompute(benchmark::State& state) { RunWbcCompute(state, false); }
BENCHMARK(BM_WbcCompute)->Arg(4)->Arg(2)->Arg(0)->Unit(benchmark::kMicrosecond);
// The same pool with straight knees (MakeWbcPool): the rank-deficient worst case.
void BM_WbcComputeStraightKnees(benchmark::State& state) { RunWbcCompute(state, true); }
BENCHMARK(BM_WbcComputeStraightKnees)->Arg(4)->Unit(benchmark::kMicrosecond);

double LoadAverage1() {
  double l[1] = {0.0};
  return getloadavg(l, 1) == 1 ? l[0] : -1.0;
}

void PinCurrentThread(int cpu) {
  if (static_cast<int>(std::thread::hardware_concurrency()) <= cpu) return;
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
}

void UnpinCurrentThread() {
  cpu_set_t set;
  CPU_ZERO(&set);
  for (unsigned c = 0; c < std::thread::hardware_concurrency(); ++c) CPU_SET(c, &set);
  pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
}

double WallUs() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return 1e6 * t.tv_sec + 1e-3 * t.tv_nsec;
}

landkit::solvers::FallCondition Fall(int k) {
  landkit::solvers::FallCondition c;
  c.rpy = Eigen::Vector3d(k % 2 ? 0.2 : -0.1, k % 2 ? -0.1 : 0.15, 0.0);
  c.omega_B = Eigen::Vector3d(k % 2 ? 0.5 : 0.0, 0.0, 0.0);
  c.v_W = Eigen::Vector3d(0.0, 0.0, k % 2 ? -3.0 : -2.5);
  return c;
}

void BM_WbcTickBesideSolve(benchmark::State& state) {
  using namespace landkit::solvers;
  ::setenv("OMP_NUM_THREADS", "1", 0);  // MUMPS' OpenMP threads would take the control core
  const int mode = static_cast<int>(state.range(0));
  constexpr int kTicks = 2000;           // 4 s at 500 Hz
  constexpr double kPeriodUs = 2000.0;
  const RobotModel model = landkit::solvers::testing::WbcTestModel();
  RobotData data(model);
  WholeBodyController wbc(model, WbcOptions{});
  const StanceMask mask{true, true, true, true};
  const WbcPool pool = MakeWbcPool(model, data, mask);
  const std::vector<MultibodyState>& states = pool.states;
  const std::vector<WbcCommand>& commands = pool.commands;
  const LandingControllerConfig cfg =
      LoadLandingControllerConfig(LANDKIT_SOURCE_DIR "/data/controllers/landing.yaml");
  // The worker inherits the creating thread's affinity: CPU 1 for it, then CPU 0 for the ticks.
  PinCurrentThread(1);
  PlanWorker worker(std::make_unique<IpoptPlanSource>(model, cfg.planner), PlanWorkerOptions{});
  PinCurrentThread(0);
  PlanResponse response;
  response.result.plan = MakePlanBuffer(worker.NumKnots());

  double cancel_latency_ms = std::numeric_limits<double>::quiet_NaN();
  for (auto _ : state) {
    int request = 0;
    if (mode == 1) worker.Request(0.0, Fall(request++));
    if (mode == 2) {
      worker.Request(0.0, Fall(0));
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      const int cancelled0 = worker.SolvesCancelled();
      const int completed0 = worker.SolvesCompleted();
      const double t0 = WallUs();
      worker.Abandon();
      while (worker.SolvesCompleted() == completed0) std::this_thread::sleep_for(std::chrono::microseconds(100));
      cancel_latency_ms = 1e-3 * (WallUs() - t0);
      if (worker.SolvesCancelled() == cancelled0) state.SkipWithError("the solve was not cancelled");
    }
    const double load0 = LoadAverage1();
    std::vector<double> wall, cpu;
    wall.reserve(kTicks);
    cpu.reserve(kTicks);
    const int solves0 = worker.SolvesCompleted();
    timespec next{};
    clock_gettime(CLOCK_MONOTONIC, &next);
    for (int i = 0; i < kTicks; ++i) {
      next.tv_nsec += static_cast<long>(kPeriodUs * 1000.0);
      while (next.tv_nsec >= 1000000000L) {
        next.tv_nsec -= 1000000000L;
        ++next.tv_sec;
      }
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
      const double w0 = WallUs(), c0 = ThreadCpuUs();
      const WbcOutput out = wbc.Compute(states[i % kPoolSize], mask, commands[i % kPoolSize]);
      if (worker.Poll(0.002 * i, &response) && mode == 1) worker.Request(0.002 * i, Fall(request++));
      const double c1 = ThreadCpuUs(), w1 = WallUs();
      benchmark::DoNotOptimize(out.tau.data());
      wall.push_back(w1 - w0);
      cpu.push_back(c1 - c0);
    }
    std::vector<double> lost(wall.size());
    for (size_t i = 0; i < wall.size(); ++i) lost[i] = std::max(0.0, wall[i] - cpu[i]);
    PercentileCounters(state, "wall", wall, {0.5, 0.99, 1.0});
    PercentileCounters(state, "cpu", cpu, {0.5, 0.99});
    PercentileCounters(state, "lost", lost, {0.5, 0.99});
    state.counters["solves"] = worker.SolvesCompleted() - solves0;
    state.counters["load1_before"] = load0;
    state.counters["load1_after"] = LoadAverage1();
    if (mode == 2) state.counters["cancel_latency_ms"] = cancel_latency_ms;
    worker.Abandon();
    worker.WaitForCompletion(std::numeric_limits<double>::infinity());
  }
  UnpinCurrentThread();
}
BENCHMARK(BM_WbcTickBesideSolve)
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

// BM_LandingTickBesideSolve: what the real loop pays per stance tick. A LandingController
// (data/controllers/landing.yaml options; a scripted plan source, the physical guess, so that
// it reaches stance quickly) is driven through airborne → touchdown → stance at 500 Hz
// on CPU 0, cycle after cycle (Reset between cycles), while a separate PlanWorker runs Ipopt on
// CPU 1 as in BM_WbcTickBesideSolve (Arg 0: no solve, Arg 1: a solve running all the time).
// The sample is the falling robot of the controller tests (level, legs at the crouch; at rest
// after touchdown; 300 ticks per cycle, all inside the plan's stance). Every Tick after
// touchdown that ends in the stance phase is timed (plan tracking: observer, plan sample, WBC):
// stance_wall/cpu p50/p99; other_phase counts timed ticks that ended elsewhere (not in the
// percentiles), not_ok ticks whose status was not kOk (both should be 0).
void BM_LandingTickBesideSolve(benchmark::State& state) {
  using namespace landkit::solvers;
  ::setenv("OMP_NUM_THREADS", "1", 0);
  const int mode = static_cast<int>(state.range(0));
  constexpr int kStanceTicks = 2000;  // timed stance ticks to collect
  constexpr int kTicksAfterTouchdown = 300;  // per cycle (the plan's stance lasts longer)
  constexpr double kPeriodUs = 2000.0;
  const RobotModel model = landkit::solvers::testing::WbcTestModel();
  const LandingControllerConfig cfg =
      LoadLandingControllerConfig(LANDKIT_SOURCE_DIR "/data/controllers/landing.yaml");
  PinCurrentThread(1);
  PlanWorker worker(std::make_unique<IpoptPlanSource>(model, cfg.planner), PlanWorkerOptions{});
  LandingController controller(model, cfg.controller,
                               std::make_unique<landkit::solvers::testing::GuessSource>(model));
  PinCurrentThread(0);
  PlanResponse response;
  response.result.plan = MakePlanBuffer(worker.NumKnots());

  for (auto _ : state) {
    int request = 0;
    if (mode == 1) worker.Request(0.0, Fall(request++));
    const double load0 = LoadAverage1();
    const int solves0 = worker.SolvesCompleted();
    std::vector<double> stance_wall, stance_cpu;
    stance_wall.reserve(kStanceTicks);
    stance_cpu.reserve(kStanceTicks);
    long not_ok = 0, cycles = 0, no_touchdown = 0, other_phase = 0;
    double t_worker = 0.0;
    timespec next{};
    clock_gettime(CLOCK_MONOTONIC, &next);
    auto wait_period = [&] {
      next.tv_nsec += static_cast<long>(kPeriodUs * 1000.0);
      while (next.tv_nsec >= 1000000000L) {
        next.tv_nsec -= 1000000000L;
        ++next.tv_sec;
      }
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr);
      t_worker += 0.002;
      if (worker.Poll(t_worker, &response) && mode == 1) worker.Request(t_worker, Fall(request++));
    };
    while (static_cast<int>(stance_wall.size()) < kStanceTicks && cycles < 200) {
      ++cycles;
      landkit::plant::ControllerInput in = landkit::solvers::testing::FallingInput(0.0);
      controller.Reset(in);
      int i = 0;
      // Airborne until the plan is in and the touchdown detector is armed.
      for (; i < 500 && !(controller.HasPlan() && 0.002 * i > 0.05); ++i) {
        wait_period();
        in = landkit::solvers::testing::FallingInput(0.002 * i);
        benchmark::DoNotOptimize(controller.Tick(in).command.tau_ff.data());
      }
      for (int k = 0; k < kTicksAfterTouchdown; ++k, ++i) {
        wait_period();
        in = landkit::solvers::testing::FallingInput(0.002 * i);
        in.body.v_W.setZero();
        if (k == 0) in.qd(5) = 15.0;  // the joint-velocity touchdown of the controller tests
        const double w0 = WallUs(), c0 = ThreadCpuUs();
        const landkit::plant::ControllerOutput out = controller.Tick(in);
        const double c1 = ThreadCpuUs(), w1 = WallUs();
        benchmark::DoNotOptimize(out.command.tau_ff.data());
        if (controller.Phase() == LandingPhase::kAirborne) {
          ++no_touchdown;
          break;
        }
        if (out.status != landkit::plant::ControllerStatus::kOk) ++not_ok;
        if (controller.Phase() == LandingPhase::kStance) {
          if (static_cast<int>(stance_wall.size()) < kStanceTicks) {
            stance_wall.push_back(w1 - w0);
            stance_cpu.push_back(c1 - c0);
          }
        } else {
          ++other_phase;
        }
      }
    }
    PercentileCounters(state, "stance_wall", stance_wall, {0.5, 0.99, 1.0});
    PercentileCounters(state, "stance_cpu", stance_cpu, {0.5, 0.99});
    state.counters["stance_ticks"] = static_cast<double>(stance_wall.size());
    state.counters["other_phase"] = static_cast<double>(other_phase);
    state.counters["not_ok"] = static_cast<double>(not_ok);
    state.counters["cycles"] = static_cast<double>(cycles);
    state.counters["no_touchdown"] = static_cast<double>(no_touchdown);
    state.counters["solves"] = worker.SolvesCompleted() - solves0;
    state.counters["load1_before"] = load0;
    state.counters["load1_after"] = LoadAverage1();
    if (stance_wall.empty()) state.SkipWithError("the controller never reached stance");
    worker.Abandon();
    worker.WaitForCompletion(std::numeric_limits<double>::infinity());
  }
  UnpinCurrentThread();
}
BENCHMARK(BM_LandingTickBesideSolve)->Arg(0)->Arg(1)->Iterations(1)->Unit(benchmark::kMillisecond);

// BM_StanceMpcSolve: one StanceMpc::Solve (stance_mpc.h) of the stance forces, four feet down,
// the options of data/controllers/landing.yaml with Arg(0) force blocks, Arg(1) horizon
// steps, Arg(2) the step dt in ms and Arg(3) how many first steps are 10 ms long instead
// ({3, 12, 30, 3}: the impact horizon of stance.mpc.impact). The state is a rolled, falling
// trunk after touchdown (64 seeded variants), the reference level at rest. Counter
// qp_iterations: mean active-set changes.
void BM_StanceMpcSolve(benchmark::State& state) {
  using namespace landkit::solvers;
  const LandingControllerConfig cfg =
      LoadLandingControllerConfig(LANDKIT_SOURCE_DIR "/data/controllers/landing.yaml");
  StanceMpcOptions o = cfg.controller.mpc;
  o.blocks = static_cast<int>(state.range(0));
  o.horizon_steps = static_cast<int>(state.range(1));
  o.dt = 1e-3 * static_cast<double>(state.range(2));
  o.first_steps = static_cast<int>(state.range(3));
  o.first_dt = 0.01;
  const Eigen::Matrix3d inertia = Eigen::Vector3d(0.07, 0.26, 0.24).asDiagonal();
  StanceMpc mpc(9.0, inertia, 9.81, o);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  struct Case {
    StanceMpcState x0;
    std::array<Eigen::Vector3d, 4> feet;
  };
  std::vector<Case> cases(64);
  for (Case& c : cases) {
    c.x0.R_WB = Eigen::AngleAxisd(0.4 * u(rng), Eigen::Vector3d(u(rng), u(rng), 0.2).normalized())
                    .toRotationMatrix();
    c.x0.p_W = Eigen::Vector3d(0.0, 0.0, 0.25);
    c.x0.omega_W = Eigen::Vector3d(u(rng), u(rng), 0.3 * u(rng));
    c.x0.v_W = Eigen::Vector3d(u(rng), u(rng), -2.0 + u(rng));
    const double x[] = {0.19, 0.19, -0.19, -0.19}, y[] = {-0.11, 0.11, -0.11, 0.11};
    for (int i = 0; i < 4; ++i) c.feet[i] = Eigen::Vector3d(x[i] + 0.03 * u(rng), y[i], 0.0);
  }
  std::vector<StanceMpcState> ref(o.horizon_steps);
  for (auto& r : ref) r.p_W = Eigen::Vector3d(0.0, 0.0, 0.25);
  std::vector<std::array<Eigen::Vector3d, 4>> f_ref(o.horizon_steps);
  for (auto& f : f_ref) f.fill(Eigen::Vector3d(0.0, 0.0, 22.0));
  const StanceMask all{true, true, true, true};
  std::array<Eigen::Vector3d, 4> out;
  long iterations = 0, solves = 0, failed = 0;
  size_t i = 0;
  for (auto _ : state) {
    const Case& c = cases[i++ % cases.size()];
    failed += mpc.Solve(c.x0, c.feet, all, ref.data(), f_ref.data(), &out) == StanceMpcStatus::kOk
                  ? 0 : 1;
    benchmark::DoNotOptimize(out[0].data());
    iterations += mpc.qp_iterations();
    ++solves;
  }
  state.counters["qp_iterations"] = static_cast<double>(iterations) / std::max(1L, solves);
  state.counters["failed"] = static_cast<double>(failed);
}
BENCHMARK(BM_StanceMpcSolve)
    ->Args({3, 30, 10, 0})
    ->Args({3, 20, 15, 0})
    ->Args({3, 10, 30, 0})
    ->Args({3, 12, 30, 3})
    ->Args({4, 12, 30, 3})
    ->Args({2, 10, 30, 0})
    ->Args({1, 10, 30, 0})
    ->Args({5, 10, 30, 0})
    ->Args({3, 6, 30, 0})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();

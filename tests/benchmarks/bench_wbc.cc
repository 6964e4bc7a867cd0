// WholeBodyController::Compute cost (target: ≤ 100 µs per call, the QP ≤ 20 µs of it).
//
// Each iteration runs Compute on the next of 64 seeded (state, command) pairs near a standing
// pose. Besides Google Benchmark's mean, the p50/p90/p99 of the per-call total, kinematics
// (dynamics terms + task priority) and QP (assembly + solve) times measured inside Compute
// are reported as counters in µs, with the mean QP iteration count. Run e.g.
//   build/tests/benchmarks/bench_wbc --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <time.h>

#include <benchmark/benchmark.h>

#include <algorithm>
#include <random>
#include <vector>

#include "solvers/control/wbc.h"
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

// state.range(0): number of stance feet (4: standing, 2: diagonal pair FR + HL, 0: flight).
void BM_WbcCompute(benchmark::State& state) {
  const RobotModel model = landkit::solvers::testing::WbcTestModel();
  RobotData data(model);
  WholeBodyController wbc(model, WbcOptions{});
  const int n_stance = static_cast<int>(state.range(0));
  StanceMask mask{false, false, false, false};
  if (n_stance == 4) mask = {true, true, true, true};
  if (n_stance == 2) mask = {true, false, false, true};
  std::mt19937_64 rng(2024);
  std::vector<MultibodyState> states;
  std::vector<WbcCommand> commands;
  for (int i = 0; i < kPoolSize; ++i) {
    states.push_back(landkit::solvers::testing::RandomState(model, data, rng));
    commands.push_back(
        landkit::solvers::testing::RandomCommand(model, data, states.back(), mask, rng));
  }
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
    std::vector<double> c = cpu;
    state.counters["cpu_p50_us"] = Percentile(c, 0.5);
    state.counters["cpu_p99_us"] = Percentile(c, 0.99);
  }
  state.counters["total_p50_us"] = Percentile(total, 0.5);
  state.counters["total_p90_us"] = Percentile(total, 0.9);
  state.counters["total_p99_us"] = Percentile(total, 0.99);
  state.counters["kin_p50_us"] = Percentile(kin, 0.5);
  state.counters["qp_p50_us"] = Percentile(qp, 0.5);
  state.counters["qp_p99_us"] = Percentile(qp, 0.99);
  state.counters["qp_iters"] = calls > 0 ? static_cast<double>(iterations_sum) / calls : 0.0;
  state.counters["failures"] = static_cast<double>(failures);
}
BENCHMARK(BM_WbcCompute)->Arg(4)->Arg(2)->Arg(0)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();

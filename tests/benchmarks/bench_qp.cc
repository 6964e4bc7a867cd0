// Dense QP at WBC size (18 variables, 6 equalities, 24 inequalities): landkit's
// Goldfarb–Idnani solver against ALGLIB's dense IPM and BLEIC-QP in the same run.
//
// Each iteration solves the next problem of a pool of 64 seeded problems (so the branch
// predictor and caches do not see one problem forever). Besides Google Benchmark's mean per
// iteration, every solve is timed individually with steady_clock and the p50/p90/p99 of
// those single-solve times are reported as counters (µs). Run e.g.
//   build/tests/benchmarks/bench_qp --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// ALGLIB is timed for what a per-tick call costs: building its state from the data and
// optimizing (it has no workspace-reuse API for a new problem); eps 0 = its automatic
// tolerance.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <random>
#include <vector>

#include "solvers/control/qp_solver.h"
#include "tests/solvers/control/qp_alglib_oracle.h"
#include "tests/solvers/control/qp_test_problems.h"

namespace {

using landkit::solvers::QpOptions;
using landkit::solvers::QpResult;
using landkit::solvers::QpStatus;
using landkit::solvers::QpWorkspace;
using landkit::solvers::SolveQp;
using landkit::solvers::testing::AlglibAlgorithm;
using landkit::solvers::testing::MakeRandomFeasibleQp;
using landkit::solvers::testing::MakeWbcLikeQp;
using landkit::solvers::testing::QpProblem;
using landkit::solvers::testing::SolveWithAlglib;

constexpr int kPoolSize = 64;

enum Shape { kWbcShaped = 0, kDenseRandom = 1 };

const std::vector<QpProblem>& Pool(int shape) {
  static const std::vector<QpProblem> pools[2] = {
      [] {
        std::mt19937_64 rng(1001);
        std::vector<QpProblem> v;
        for (int i = 0; i < kPoolSize; ++i) v.push_back(MakeWbcLikeQp(rng, 4));
        return v;
      }(),
      [] {
        std::mt19937_64 rng(1002);
        std::vector<QpProblem> v;
        for (int i = 0; i < kPoolSize; ++i) v.push_back(MakeRandomFeasibleQp(rng, 18, 6, 24));
        return v;
      }()};
  return pools[shape];
}

// Adds p50/p90/p99 (µs) of the recorded single-solve times as counters.
void ReportPercentiles(benchmark::State& state, std::vector<double>& seconds) {
  if (seconds.empty()) return;
  std::sort(seconds.begin(), seconds.end());
  auto at = [&](double q) {
    return 1e6 * seconds[std::min(seconds.size() - 1, static_cast<size_t>(q * seconds.size()))];
  };
  state.counters["p50_us"] = at(0.5);
  state.counters["p90_us"] = at(0.9);
  state.counters["p99_us"] = at(0.99);
}

void BM_GoldfarbIdnani(benchmark::State& state, int shape) {
  const auto& pool = Pool(shape);
  QpWorkspace ws(18, 6, 24);
  QpResult result;
  const QpOptions options;
  std::vector<double> seconds;
  seconds.reserve(1 << 20);
  size_t i = 0;
  long iterations = 0, active = 0, failures = 0;
  for (auto _ : state) {
    const QpProblem& p = pool[i++ % pool.size()];
    const auto t0 = std::chrono::steady_clock::now();
    const QpStatus status =
        SolveQp(p.G, p.g, p.A_eq, p.b_eq, p.A_in, p.b_in, options, ws, &result);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(result.z.data());
    if (seconds.size() < seconds.capacity()) {
      seconds.push_back(std::chrono::duration<double>(t1 - t0).count());
    }
    failures += status != QpStatus::kOptimal;
    iterations += result.iterations;
    active += result.num_active_inequalities;
  }
  ReportPercentiles(state, seconds);
  state.counters["gi_iterations"] = benchmark::Counter(
      static_cast<double>(iterations), benchmark::Counter::kAvgIterations);
  state.counters["active_in"] =
      benchmark::Counter(static_cast<double>(active), benchmark::Counter::kAvgIterations);
  state.counters["failures"] = static_cast<double>(failures);
}
BENCHMARK_CAPTURE(BM_GoldfarbIdnani, wbc_shaped, kWbcShaped);
BENCHMARK_CAPTURE(BM_GoldfarbIdnani, dense_random, kDenseRandom);

void BM_Alglib(benchmark::State& state, int shape, AlglibAlgorithm algorithm) {
  const auto& pool = Pool(shape);
  std::vector<double> seconds;
  seconds.reserve(1 << 16);
  size_t i = 0;
  long failures = 0;
  for (auto _ : state) {
    const QpProblem& p = pool[i++ % pool.size()];
    const auto t0 = std::chrono::steady_clock::now();
    const auto out = SolveWithAlglib(p, algorithm, 0.0);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(out.z.data());
    if (seconds.size() < seconds.capacity()) {
      seconds.push_back(std::chrono::duration<double>(t1 - t0).count());
    }
    failures += out.termination_type <= 0;
  }
  ReportPercentiles(state, seconds);
  state.counters["failures"] = static_cast<double>(failures);
}
BENCHMARK_CAPTURE(BM_Alglib, ipm_wbc_shaped, kWbcShaped, AlglibAlgorithm::kDenseIpm);
BENCHMARK_CAPTURE(BM_Alglib, ipm_dense_random, kDenseRandom, AlglibAlgorithm::kDenseIpm);
BENCHMARK_CAPTURE(BM_Alglib, bleic_wbc_shaped, kWbcShaped, AlglibAlgorithm::kBleic);
BENCHMARK_CAPTURE(BM_Alglib, bleic_dense_random, kDenseRandom, AlglibAlgorithm::kBleic);

}  // namespace

BENCHMARK_MAIN();

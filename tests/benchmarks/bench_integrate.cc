// Cost of integrating the SRBM over one landing plan: 0.75 s, 21 knots (the author's spacing
// dt = [0.05, 0.02 x 15, 0.05, 0.05, 0.1, 0.2] s), inputs held constant per interval, the method
// restarted at every knot (IntegrateSegments). One benchmark iteration = one plan; 64 seeded
// plans are cycled. Target: 1,000 plans' SRBM analysis in < 60 s, i.e. < 60 ms per
// plan for everything the analysis integrates per plan.
//
// Run: build/tests/benchmarks/bench_integrate --benchmark_repetitions=5
//        --benchmark_report_aggregates_only=true
// On a shared machine read the CPU column (wall time includes waiting for the core).
// Counters: steps and f evaluations per plan (mean over the cycled plans).
#include <cmath>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "plant/rotation.h"
#include "plant/srbm.h"
#include "tests/toolkit/integrate/srbm_plan_inputs.h"
#include "toolkit/integrate/integrator.h"

namespace landkit::integrate {
namespace {

struct Plan {
  Eigen::VectorXd x0;
  std::vector<plant::SrbmLegVector<double>> c, f;
};

// Seeded plan-like inputs: a Table-1-like falling condition, the first interval in flight, then
// feet at the hips' ground projections and forces around m g / 4 per leg (srbm_plan_inputs.h;
// the SRBM there is MIT's convex-MPC one, close enough to the loader's for a cost measurement).
std::vector<Plan> MakePlans(const plant::SrbmParams& prm, int count) {
  std::mt19937 rng(2022);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<Plan> plans;
  for (int n = 0; n < count; ++n) {
    Plan plan;
    plan.x0.resize(12);
    plan.x0 << 0.0, 0.0, 0.45, 0.3 * unit(rng), 0.3 * unit(rng), 0.5 * unit(rng), unit(rng),
        unit(rng), unit(rng), 0.5 * unit(rng), 0.5 * unit(rng), -0.5 - 0.2 * (1.0 + unit(rng));
    for (int k = 0; k < 20; ++k) {
      plant::SrbmLegVector<double> c, f;
      testing::SeededSegmentInputs(prm, plan.x0, k == 0, 0.0, rng, &c, &f);
      plan.c.push_back(c);
      plan.f.push_back(f);
    }
    plans.push_back(std::move(plan));
  }
  return plans;
}

void RunSundials(benchmark::State& state, Method method) {
  const plant::SrbmParams prm = testing::HandSrbmParams();
  const std::vector<double> knots = testing::PlanKnots();
  const std::vector<Plan> plans = MakePlans(prm, 64);
  IntegratorOptions options;
  options.method = method;
  options.rtol = std::pow(10.0, -static_cast<double>(state.range(0)));
  options.atol = options.rtol * 1e-2;
  Integrator integrator(12, options);
  size_t i = 0;
  long steps = 0, evals = 0, plans_done = 0, failures = 0;
  for (auto _ : state) {
    const Plan& plan = plans[i++ % plans.size()];
    const SegmentRhsFunction rhs = [&](int k, double, const ConstVectorRef& x, VectorRef xdot) {
      xdot = plant::SrbmDynamics<double>(prm, plant::SrbmState<double>(x), plan.c[k], plan.f[k]);
    };
    const IntegrationResult r = IntegrateSegments(integrator, rhs, knots, plan.x0);
    benchmark::DoNotOptimize(r.x_final.data());
    steps += r.stats.steps;
    evals += r.stats.rhs_evals;
    failures += r.status != IntegrationStatus::kOk;
    ++plans_done;
  }
  state.counters["steps"] = static_cast<double>(steps) / plans_done;
  state.counters["f_evals"] = static_cast<double>(evals) / plans_done;
  state.counters["failures"] = static_cast<double>(failures);
}

void BM_SrbmPlanCvodeBdf(benchmark::State& s) { RunSundials(s, Method::kCvodeBdf); }
void BM_SrbmPlanCvodeAdams(benchmark::State& s) { RunSundials(s, Method::kCvodeAdams); }
void BM_SrbmPlanArkodeErk(benchmark::State& s) { RunSundials(s, Method::kArkodeErk); }
// Argument: -log10(rtol).
BENCHMARK(BM_SrbmPlanCvodeBdf)->Arg(6)->Arg(8)->Arg(10)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SrbmPlanCvodeAdams)->Arg(6)->Arg(8)->Arg(10)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SrbmPlanArkodeErk)->Arg(6)->Arg(8)->Arg(10)->Unit(benchmark::kMicrosecond);

// Fixed-step RK4 with the given number of steps per interval, for comparison (no SUNDIALS).
void BM_SrbmPlanRk4(benchmark::State& state) {
  const plant::SrbmParams prm = testing::HandSrbmParams();
  const std::vector<double> knots = testing::PlanKnots();
  const std::vector<Plan> plans = MakePlans(prm, 64);
  const int steps_per_interval = static_cast<int>(state.range(0));
  size_t i = 0;
  for (auto _ : state) {
    const Plan& plan = plans[i++ % plans.size()];
    Eigen::VectorXd x = plan.x0;
    for (size_t k = 0; k + 1 < knots.size(); ++k) {
      const RhsFunction rhs = [&](double, const ConstVectorRef& xs, VectorRef xdot) {
        xdot = plant::SrbmDynamics<double>(prm, plant::SrbmState<double>(xs), plan.c[k], plan.f[k]);
      };
      x = IntegrateFixedStep(rhs, FixedStepMethod::kRk4, knots[k], x, knots[k + 1], steps_per_interval).x_final;
    }
    benchmark::DoNotOptimize(x.data());
  }
}
BENCHMARK(BM_SrbmPlanRk4)->Arg(10)->Arg(100)->Unit(benchmark::kMicrosecond);

// Setup cost: building an Integrator (SUNDIALS context, vectors, solver memory) per plan.
void BM_IntegratorConstruction(benchmark::State& state) {
  IntegratorOptions options;
  options.method = state.range(0) == 0 ? Method::kCvodeBdf : Method::kArkodeErk;
  for (auto _ : state) {
    Integrator integrator(12, options);
    benchmark::DoNotOptimize(&integrator);
  }
}
BENCHMARK(BM_IntegratorConstruction)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace landkit::integrate

BENCHMARK_MAIN();

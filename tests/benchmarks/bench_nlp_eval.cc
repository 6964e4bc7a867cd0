// Evaluation cost of the landing NLP's callbacks (constraints, Jacobian, Lagrangian Hessian) at
// the physical guess of a Table-1-like condition, N = 21, per transcription and for stage 1.
// Targets: Hessian <= 0.3 ms, Jacobian <= 0.1 ms per evaluation.
//   build/tests/benchmarks/bench_nlp_eval --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <random>

#include <benchmark/benchmark.h>

#include "solvers/planning/landing_nlp.h"
#include "tests/solvers/planning/nlp_test_model.h"

namespace {

using landkit::solvers::LandingNlp;
using landkit::solvers::LandingNlpOptions;
using landkit::solvers::Transcription;

struct Fixture {
  explicit Fixture(int variant) {
    const auto model = landkit::solvers::testing::MakeTestRobotModel();
    const auto srbm = landkit::solvers::testing::MakeTestSrbmParams(model);
    LandingNlpOptions o;
    o.transcription = variant == 1 ? Transcription::kTrapezoidal
                      : variant == 2 ? Transcription::kTrapezoidalFull
                                     : Transcription::kForwardEuler;
    o.kinematics = variant != 3;
    nlp = std::make_unique<LandingNlp>(model, srbm, o);
    landkit::solvers::FallCondition c;
    c.rpy = Eigen::Vector3d(0.2, 0.5, -0.3);
    c.omega_B = Eigen::Vector3d(0.4, -0.6, 0.3);
    c.v_W = Eigen::Vector3d(0.7, -0.4, -4.0);
    nlp->SetCondition(c);
    const auto sz = nlp->Sizes();
    x.resize(sz.n);
    nlp->InitialPoint(x);
    g.resize(sz.m);
    lambda.resize(sz.m);
    std::mt19937 rng(1);
    std::normal_distribution<double> n01(0.0, 1.0);
    for (double& l : lambda) l = n01(rng);
    jac.resize(sz.nnz_jac);
    hess.resize(sz.nnz_hess);
  }
  std::unique_ptr<LandingNlp> nlp;
  std::vector<double> x, g, lambda, jac, hess;
};

const char* VariantName(int v) {
  return v == 0 ? "forward_euler" : v == 1 ? "trapezoidal" : v == 2 ? "trapezoidal_full" : "forward_euler_stage1";
}

void BM_Constraints(benchmark::State& st) {
  Fixture f(static_cast<int>(st.range(0)));
  for (auto _ : st) {
    f.nlp->Constraints(f.x, f.g);
    benchmark::DoNotOptimize(f.g.data());
  }
  st.SetLabel(VariantName(static_cast<int>(st.range(0))));
}
void BM_Jacobian(benchmark::State& st) {
  Fixture f(static_cast<int>(st.range(0)));
  for (auto _ : st) {
    f.nlp->JacobianValues(f.x, f.jac);
    benchmark::DoNotOptimize(f.jac.data());
  }
  st.counters["nnz"] = static_cast<double>(f.jac.size());
  st.SetLabel(VariantName(static_cast<int>(st.range(0))));
}
void BM_Hessian(benchmark::State& st) {
  Fixture f(static_cast<int>(st.range(0)));
  for (auto _ : st) {
    f.nlp->HessianValues(f.x, 1.0, f.lambda, f.hess);
    benchmark::DoNotOptimize(f.hess.data());
  }
  st.counters["nnz"] = static_cast<double>(f.hess.size());
  st.SetLabel(VariantName(static_cast<int>(st.range(0))));
}

BENCHMARK(BM_Constraints)->DenseRange(0, 3)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Jacobian)->DenseRange(0, 3)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Hessian)->DenseRange(0, 3)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();

// Single-sample inference of the warm-start network 9 -> 128 -> 128 -> 972 (random weights of
// a trained network's scale): solvers::Mlp::Predict (float32 weights, float64 arithmetic, no
// LibTorch; target <= 5 us) against the LibTorch forward pass of the same module (float32,
// NoGradGuard, one thread), per hidden activation (0 tanh, 1 relu).
//   build/tests/benchmarks/bench_mlp --benchmark_repetitions=10 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>
#include <vector>

#include <torch/torch.h>

#include "solvers/planning/warmstart/mlp.h"
#include "tests/solvers/planning/warmstart/mlp_test_net.h"
#include "toolkit/learn/torch_mlp.h"

namespace {

const char* ActivationOf(const benchmark::State& st) { return st.range(0) == 0 ? "tanh" : "relu"; }

void BM_MlpPredict(benchmark::State& st) {
  const landkit::learn::MlpWeights w =
      landkit::testing::MakeRandomMlpWeights({9, 128, 128, 972}, ActivationOf(st), 1);
  const std::string path = (std::filesystem::temp_directory_path() / "landkit_bench_mlp.mlp").string();
  landkit::learn::WriteMlpFile(path, w);
  const landkit::solvers::Mlp net = landkit::solvers::Mlp::Load(path);
  std::filesystem::remove(path);
  std::mt19937_64 rng(2);
  std::vector<std::vector<double>> inputs;
  for (int k = 0; k < 64; ++k) inputs.push_back(landkit::testing::RandomInput(w, rng));
  std::vector<double> y(972);
  std::size_t k = 0;
  for (auto _ : st) {
    net.Predict(inputs[k++ & 63], y);
    benchmark::DoNotOptimize(y.data());
    benchmark::ClobberMemory();
  }
  st.SetLabel(ActivationOf(st));
}

void BM_TorchForward(benchmark::State& st) {
  torch::set_num_threads(1);
  torch::manual_seed(1);
  torch::nn::Sequential module = landkit::learn::MakeTorchMlp({9, 128, 128, 972}, ActivationOf(st));
  module->eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor x = torch::randn({1, 9});
  for (auto _ : st) {
    torch::Tensor y = module->forward(x);
    benchmark::DoNotOptimize(y.data_ptr<float>());
  }
  st.SetLabel(ActivationOf(st));
}

BENCHMARK(BM_MlpPredict)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TorchForward)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();

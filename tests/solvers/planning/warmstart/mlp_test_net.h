// Hand-made warm-start networks for the tests and the benchmark of solvers::Mlp: seeded random
// weights and statistics in the writer's terms (toolkit/learn/mlp_export.h), and a naive
// float64 forward pass of them, the oracle Mlp::Predict is compared with.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "toolkit/learn/mlp_export.h"

namespace landkit::testing {

// Weights ~ U(-1, 1) / sqrt(fan_in) (a trained network's scale), biases ~ U(-0.1, 0.1),
// input means/stds and output means/stds of assorted scales; meta {"num_inputs", "num_outputs",
// "note"}.
inline learn::MlpWeights MakeRandomMlpWeights(const std::vector<int>& sizes,
                                              const std::string& activation, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  learn::MlpWeights w;
  w.sizes = sizes;
  w.activation = activation;
  w.meta = {{"num_inputs", sizes.front()}, {"num_outputs", sizes.back()}, {"note", "random test network"}};
  for (int i = 0; i < sizes.front(); ++i) {
    w.input_mean.push_back(0.5 * u(rng));
    w.input_std.push_back(std::pow(10.0, u(rng)));  // 0.1 .. 10
  }
  for (int i = 0; i < sizes.back(); ++i) {
    w.output_mean.push_back(2.0 * u(rng));
    w.output_std.push_back(std::pow(10.0, 1.5 * u(rng)));
  }
  for (std::size_t l = 1; l < sizes.size(); ++l) {
    const double scale = 1.0 / std::sqrt(static_cast<double>(sizes[l - 1]));
    std::vector<float> weight(static_cast<std::size_t>(sizes[l]) * static_cast<std::size_t>(sizes[l - 1]));
    for (float& x : weight) x = static_cast<float>(scale * u(rng));
    std::vector<float> bias(static_cast<std::size_t>(sizes[l]));
    for (float& x : bias) x = static_cast<float>(0.1 * u(rng));
    w.weight.push_back(std::move(weight));
    w.bias.push_back(std::move(bias));
  }
  return w;
}

// The network's function, written out: row-major weights as in the file, float64 throughout.
inline std::vector<double> ReferenceForward(const learn::MlpWeights& w, const std::vector<double>& z) {
  std::vector<double> h(z.size());
  for (std::size_t i = 0; i < z.size(); ++i) h[i] = (z[i] - w.input_mean[i]) / w.input_std[i];
  for (std::size_t l = 1; l < w.sizes.size(); ++l) {
    const std::size_t in = static_cast<std::size_t>(w.sizes[l - 1]);
    const std::size_t out = static_cast<std::size_t>(w.sizes[l]);
    std::vector<double> next(out);
    for (std::size_t r = 0; r < out; ++r) {
      double s = w.bias[l - 1][r];
      for (std::size_t c = 0; c < in; ++c) s += static_cast<double>(w.weight[l - 1][r * in + c]) * h[c];
      if (l + 1 < w.sizes.size()) s = w.activation == "tanh" ? std::tanh(s) : std::max(s, 0.0);
      next[r] = s;
    }
    h = std::move(next);
  }
  for (std::size_t i = 0; i < h.size(); ++i) h[i] = h[i] * w.output_std[i] + w.output_mean[i];
  return h;
}

// A condition-like input: each entry mean + std * U(-2, 2).
inline std::vector<double> RandomInput(const learn::MlpWeights& w, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::vector<double> z(w.input_mean.size());
  for (std::size_t i = 0; i < z.size(); ++i) z[i] = w.input_mean[i] + w.input_std[i] * u(rng);
  return z;
}

}  // namespace landkit::testing

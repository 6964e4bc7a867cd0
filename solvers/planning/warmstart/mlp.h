// Inference of the learned warm start without LibTorch: a small multilayer perceptron read from
// a weights file ("warmstart.mlp", written by toolkit/learn/mlp_export.h, `landkit
// train-warmstart`) and evaluated in float32 with vectorized loops (no LibTorch, no BLAS).
//
//   const solvers::Mlp net = solvers::Mlp::Load("out/train-warmstart/warmstart.mlp");
//   solvers::CheckPlanVectorMeta(net.Meta(), options, path);   // the caller's check
//   net.Predict(solvers::NetworkInput(condition), y);         // y: NumOutputs() entries
//
// The function: y = out_std .* f((z - in_mean) ./ in_std) + out_mean, where f is the MLP
// h_0 = normalized z, h_l = act(W_l h_{l-1} + b_l) for the hidden layers (act = tanh or relu as
// the file says), and f = W_L h_{L-1} + b_L (linear output layer).
//
// File format (version 1; every integer and float little-endian):
//   offset 0   8 bytes   magic "LKMLP\x01\0\0" (kMlpMagic)
//   offset 8   uint32    format version (kMlpFormatVersion = 1)
//   offset 12  uint64    H, the length of the JSON header in bytes
//   offset 20  H bytes   JSON header (UTF-8, no terminator), an object:
//                          "format": "landkit-mlp",
//                          "layers": [n_0, n_1, ..., n_L]  sizes, inputs first (9, 128, 128, 972);
//                                                          L >= 1, n_0 and hidden sizes <=
//                                                          kMlpMaxWidth, n_L <= kMlpMaxOutputs
//                          "activation": "tanh" | "relu"   hidden layers; the output is linear
//                          "payload_fnv1a64": "<16 hex digits>"  FNV-1a 64 hash of the payload
//                          "meta": {...}                   an object: the dataset's plan-vector
//                                                          meta plus "training" (how it was made);
//                                                          if it has "num_inputs" / "num_outputs"
//                                                          they must equal n_0 / n_L
//   then the payload, no padding:
//     float64 in_mean[n_0], in_std[n_0], out_mean[n_L], out_std[n_L]   (stds > 0)
//     for l = 1..L: float32 W_l[n_l x n_{l-1}] row-major (row = output unit, the layout of a
//                   PyTorch Linear's weight), then float32 b_l[n_l]
//   The file ends exactly there: 20 + H + 8 (2 n_0 + 2 n_L) + 4 sum_l (n_l n_{l-1} + n_l) bytes.
// Load refuses, with a common::ConfigError naming the file and what is wrong: a file that cannot
// be read, a bad magic, another version, a truncated file or extra bytes, a malformed header
// (not JSON, missing or wrong-typed field, unknown activation), sizes that are inconsistent (a
// layer of size < 1 or > the limit, meta sizes that differ), a payload whose hash differs
// (corrupted), non-finite weights or statistics, a standard deviation <= 0.
//
// Arithmetic: float32 like the LibTorch forward pass the network was trained with (the
// normalization of z and of y in float64). The float32 sums run in another order than
// LibTorch's, so the two differ by float32 rounding (~1e-7 of the output scale), and Eigen's
// float tanh (a rational approximation) differs from std::tanh by a few ulp. The dense layers
// stream each block of 64 outputs' weights once, with the 64 sums in registers: an AVX-512
// kernel when the CPU has it (checked once at Load), else plain loops compiled for AVX2 + FMA
// and baseline x86-64 (GCC function multiversioning) or the target's default elsewhere.
// float32 sums rather than float64: the weights (568 KB for 9-128-128-972) are read once per
// call either way, and float64 sums made Predict ~2x slower.
//
// Cost and threads: Predict allocates nothing; its scratch lives on the stack (two hidden
// vectors and the padded output, 4 (2 kMlpMaxWidth + kMlpMaxOutputs) bytes = 24 KiB), so
// Predict is const, reentrant and thread-safe: any number of threads may call it on one Mlp.
// Load allocates.
// Benchmark: tests/benchmarks/bench_mlp.cc. For 9-128-128-972 on the 2-core development machine
// (AMD EPYC with AVX-512, other builds running): 3.3-4.7 us CPU per Predict with tanh, 3.3-4.0
// with relu; LibTorch's float32 forward of the same module 45-74 us. The portable kernel (AVX2)
// measured 4.1 us (relu) / 6.0 us (tanh).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "toolkit/common/enum_names.h"

namespace landkit::solvers {

inline constexpr char kMlpMagic[8] = {'L', 'K', 'M', 'L', 'P', '\x01', '\0', '\0'};
inline constexpr std::uint32_t kMlpFormatVersion = 1;
// Widest input or hidden layer Load accepts (bounds Predict's stack scratch).
inline constexpr int kMlpMaxWidth = 1024;
// Widest output layer Load accepts (4096: plans of up to 86 knots).
inline constexpr int kMlpMaxOutputs = 4096;

enum class MlpActivation { kTanh, kRelu };
inline constexpr common::EnumSpelling<MlpActivation> kMlpActivationNames[] = {
    {MlpActivation::kTanh, "tanh"},
    {MlpActivation::kRelu, "relu"},
};

class Mlp {
 public:
  // Reads and checks a weights file (format above). Throws common::ConfigError.
  static Mlp Load(const std::string& path);

  int NumInputs() const { return sizes_.front(); }
  int NumOutputs() const { return sizes_.back(); }
  // Layer sizes, inputs first (e.g. 9, 128, 128, 972).
  const std::vector<int>& LayerSizes() const { return sizes_; }
  MlpActivation Activation() const { return activation_; }
  // The header's "meta" object (the dataset's plan-vector meta + training info).
  const nlohmann::json& Meta() const { return meta_; }

  // y = the network's prediction for z (physical units in and out, normalization inside).
  // z.size() must be NumInputs() and y.size() NumOutputs() (common::InternalError otherwise).
  // No allocation; thread-safe (see above).
  void Predict(std::span<const double> z, std::span<double> y) const;

 private:
  struct Layer {
    int in = 0, out = 0;
    int out_padded = 0;         // out rounded up to the kernel's block of outputs
    // Panels (mlp.cc): per block of outputs, input by input; zero in the padding.
    std::vector<float> weight;
    std::vector<float> bias;    // out_padded entries, zero in the padding
  };
  Mlp() = default;

  std::vector<int> sizes_;
  MlpActivation activation_ = MlpActivation::kTanh;
  std::vector<Layer> layers_;
  std::vector<double> in_mean_, in_std_, out_mean_, out_std_;
  nlohmann::json meta_;
  bool avx512_ = false;  // the CPU has AVX-512F: the kernel with 16-float vectors
};

// "tanh" / "relu" (kMlpActivationNames, the header's spelling).
const char* MlpActivationName(MlpActivation activation);

}  // namespace landkit::solvers

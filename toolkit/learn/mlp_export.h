// The writer of the warm-start network's weights file ("warmstart.mlp"), independent of its
// reader (solvers/planning/warmstart/mlp.h, which documents the format and which toolkit/ may
// not use). No LibTorch here: the training (train_warmstart.h) copies a module's parameters into
// MlpWeights, and tests write hand-made networks with it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace landkit::learn {

// Must stay equal to solvers::kMlpMagic / kMlpFormatVersion (mlp.h); a test checks that a file
// written here loads there.
inline constexpr char kMlpFileMagic[8] = {'L', 'K', 'M', 'L', 'P', '\x01', '\0', '\0'};
inline constexpr std::uint32_t kMlpFileVersion = 1;

// A whole network in the file's terms.
struct MlpWeights {
  std::vector<int> sizes;         // n_0 (inputs), hidden sizes..., n_L (outputs); at least 2
  std::string activation;         // of the hidden layers: "tanh" or "relu"
  nlohmann::json meta;            // an object (the dataset's meta + "training")
  std::vector<double> input_mean, input_std, output_mean, output_std;  // stds > 0
  // Per layer l = 1..L: weight n_l x n_{l-1} row-major (a PyTorch Linear's weight), bias n_l.
  std::vector<std::vector<float>> weight, bias;
};

// The file's bytes. Throws common::InternalError if `net` is inconsistent (sizes of the vectors,
// meta not an object, unknown activation, non-finite value, std <= 0): the writer never makes a
// file the reader refuses.
std::string EncodeMlpFile(const MlpWeights& net);

// Writes EncodeMlpFile(net) to `path` atomically ("<path>.tmp", then renamed over `path`).
// An I/O failure is a common::ConfigError naming the file.
void WriteMlpFile(const std::string& path, const MlpWeights& net);

}  // namespace landkit::learn

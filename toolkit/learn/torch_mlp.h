// The LibTorch module of the warm-start network and its conversions (library
// landkit_learn_torch; includes LibTorch headers).
//
// The module is a torch::nn::Sequential of Linear(n_{l-1}, n_l) layers with Tanh or ReLU
// between them (children "0", "1", ...: parameters "0.weight", "0.bias", "2.weight", ...). It
// works on normalized values; the normalization lives in the weights file (MlpWeights).
// The .pt file TrainWarmStart writes is torch::save of this module: a C++-frontend archive
// (parameters by name, no code), read back with torch::load into a module of the same layers,
// which LoadTorchMlp does.
#pragma once

#include <string>
#include <vector>

#include <torch/torch.h>

#include "toolkit/learn/mlp_export.h"

namespace landkit::learn {

// sizes: n_0, hidden..., n_L; activation "tanh" or "relu" (common::InternalError otherwise).
torch::nn::Sequential MakeTorchMlp(const std::vector<int>& sizes, const std::string& activation);

// The module's Linear layers as MlpWeights (weights and biases; sizes and activation as given).
// The caller fills meta and the normalization vectors.
MlpWeights TorchMlpWeights(const torch::nn::Sequential& module, const std::vector<int>& sizes,
                           const std::string& activation);

// torch::load of a .pt file written by TrainWarmStart into MakeTorchMlp(sizes, activation).
// Throws common::ConfigError naming the file if it cannot be read or does not fit.
torch::nn::Sequential LoadTorchMlp(const std::string& path, const std::vector<int>& sizes,
                                   const std::string& activation);

}  // namespace landkit::learn

// The LibTorch module of the warm-start network (torch_mlp.h).
#include "toolkit/learn/torch_mlp.h"

#include <cstring>

#include "toolkit/common/error.h"

namespace landkit::learn {

torch::nn::Sequential MakeTorchMlp(const std::vector<int>& sizes, const std::string& activation) {
  if (sizes.size() < 2) throw common::InternalError("MakeTorchMlp", "needs at least two layer sizes");
  if (activation != "tanh" && activation != "relu") {
    throw common::InternalError("MakeTorchMlp", "activation '" + activation + "' is not tanh or relu");
  }
  torch::nn::Sequential seq;
  for (std::size_t l = 1; l < sizes.size(); ++l) {
    seq->push_back(torch::nn::Linear(sizes[l - 1], sizes[l]));
    if (l + 1 < sizes.size()) {
      if (activation == "tanh") seq->push_back(torch::nn::Tanh());
      else seq->push_back(torch::nn::ReLU());
    }
  }
  return seq;
}

MlpWeights TorchMlpWeights(const torch::nn::Sequential& module, const std::vector<int>& sizes,
                           const std::string& activation) {
  MlpWeights w;
  w.sizes = sizes;
  w.activation = activation;
  w.meta = nlohmann::json::object();
  for (const auto& child : module->children()) {
    const auto* linear = child->as<torch::nn::LinearImpl>();
    if (linear == nullptr) continue;
    const torch::Tensor weight = linear->weight.detach().to(torch::kCPU, torch::kFloat32).contiguous();
    const torch::Tensor bias = linear->bias.detach().to(torch::kCPU, torch::kFloat32).contiguous();
    const std::size_t l = w.weight.size() + 1;
    if (l >= sizes.size() || weight.size(0) != sizes[l] || weight.size(1) != sizes[l - 1] ||
        bias.numel() != sizes[l]) {
      throw common::InternalError("TorchMlpWeights", "the module's layers do not match the sizes");
    }
    w.weight.emplace_back(weight.data_ptr<float>(), weight.data_ptr<float>() + weight.numel());
    w.bias.emplace_back(bias.data_ptr<float>(), bias.data_ptr<float>() + bias.numel());
  }
  if (w.weight.size() + 1 != sizes.size()) {
    throw common::InternalError("TorchMlpWeights", "the module has another number of Linear layers");
  }
  return w;
}

torch::nn::Sequential LoadTorchMlp(const std::string& path, const std::vector<int>& sizes,
                                   const std::string& activation) {
  torch::nn::Sequential seq = MakeTorchMlp(sizes, activation);
  try {
    torch::load(seq, path);
  } catch (const c10::Error& e) {
    std::string what = e.what_without_backtrace();
    if (const auto nl = what.find('\n'); nl != std::string::npos) what.resize(nl);
    throw common::ConfigError(path, "torch::load", what);
  }
  // torch::load replaces parameters by name whatever their shape: check the layers.
  try {
    TorchMlpWeights(seq, sizes, activation);
  } catch (const common::InternalError&) {
    throw common::ConfigError(path, "layers", "the module's Linear layers do not have the sizes of the network");
  }
  return seq;
}

}  // namespace landkit::learn

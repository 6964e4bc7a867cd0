// Training of the warm-start network with LibTorch (train_warmstart.h).
#include "toolkit/learn/train_warmstart.h"

#include <cmath>
#include <ctime>
#include <filesystem>
#include <limits>
#include <random>
#include <system_error>

#include "toolkit/common/error.h"
#include "toolkit/learn/torch_mlp.h"

namespace landkit::learn {
namespace {

double CpuSeconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

// (m - mean) ./ std row by row, as a float32 tensor n x cols.
torch::Tensor NormalizedTensor(const Eigen::MatrixXd& m, const Eigen::VectorXd& mean,
                               const Eigen::VectorXd& std) {
  Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> n(m.rows(), m.cols());
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    for (Eigen::Index j = 0; j < m.cols(); ++j) {
      n(i, j) = static_cast<float>((m(i, j) - mean(j)) / std(j));
    }
  }
  return torch::from_blob(n.data(), {m.rows(), m.cols()}, torch::kFloat32).clone();
}

torch::Tensor RowIndex(const std::vector<int>& rows) {
  std::vector<std::int64_t> r(rows.begin(), rows.end());
  return torch::from_blob(r.data(), {static_cast<std::int64_t>(r.size())}, torch::kInt64).clone();
}

double Mse(torch::nn::Sequential& model, const torch::Tensor& x, const torch::Tensor& y) {
  torch::NoGradGuard no_grad;
  return torch::mse_loss(model->forward(x), y).item<double>();
}

void CheckData(const WarmStartDataset& d, const DatasetSplit& s) {
  const Eigen::Index n = d.inputs.rows();
  auto fail = [](const std::string& what) { return common::ConfigError("dataset", "", what); };
  if (d.outputs.rows() != n || static_cast<Eigen::Index>(d.ids.size()) != n) {
    throw fail("inputs, outputs and ids have different numbers of samples");
  }
  if (d.inputs.cols() < 1 || d.outputs.cols() < 1) throw fail("no input or output columns");
  if (d.input_mean.size() != d.inputs.cols() || d.input_std.size() != d.inputs.cols() ||
      d.output_mean.size() != d.outputs.cols() || d.output_std.size() != d.outputs.cols()) {
    throw fail("the normalization vectors do not match the column counts");
  }
  if (!(d.input_std.array() > 0.0).all() || !(d.output_std.array() > 0.0).all()) {
    throw fail("a standard deviation is not positive");
  }
  if (!d.meta.is_object()) throw fail("meta is not a JSON object");
  for (const auto* rows : {&s.train_rows, &s.validation_rows, &s.test_rows}) {
    if (rows->empty()) throw fail("a part of the split has no samples");
    for (const int r : *rows) {
      if (r < 0 || r >= n) throw fail("a split row is out of range");
    }
  }
}

}  // namespace

TrainResult TrainWarmStart(const WarmStartDataset& data, const TrainConfig& config,
                           const DatasetSplit& split, const std::string& module_path) {
  config.Validate("training config");
  CheckData(data, split);
  const int n_in = static_cast<int>(data.inputs.cols());
  const int n_out = static_cast<int>(data.outputs.cols());
  std::vector<int> sizes = {n_in};
  sizes.insert(sizes.end(), config.hidden.begin(), config.hidden.end());
  sizes.push_back(n_out);

  torch::set_num_threads(config.num_threads);
  torch::manual_seed(config.seed);
  const torch::Tensor x = NormalizedTensor(data.inputs, data.input_mean, data.input_std);
  const torch::Tensor y = NormalizedTensor(data.outputs, data.output_mean, data.output_std);
  const torch::Tensor x_train = x.index_select(0, RowIndex(split.train_rows));
  const torch::Tensor y_train = y.index_select(0, RowIndex(split.train_rows));
  const torch::Tensor x_val = x.index_select(0, RowIndex(split.validation_rows));
  const torch::Tensor y_val = y.index_select(0, RowIndex(split.validation_rows));
  const torch::Tensor x_test = x.index_select(0, RowIndex(split.test_rows));
  const torch::Tensor y_test = y.index_select(0, RowIndex(split.test_rows));

  torch::nn::Sequential model = MakeTorchMlp(sizes, config.activation);
  torch::optim::Adam adam(model->parameters(), torch::optim::AdamOptions(config.learning_rate)
                                                   .weight_decay(config.weight_decay));
  std::vector<torch::Tensor> best;
  for (const torch::Tensor& p : model->parameters()) best.push_back(p.detach().clone());

  TrainResult result;
  const double cpu0 = CpuSeconds();
  // The batch order: its own generator (the split used `seed` itself).
  std::seed_seq seq{static_cast<std::uint32_t>(config.seed), static_cast<std::uint32_t>(config.seed >> 32),
                    std::uint32_t{1}};
  std::mt19937_64 rng(seq);
  const std::int64_t n_train = x_train.size(0);
  std::vector<std::int64_t> order(static_cast<std::size_t>(n_train));
  for (std::int64_t i = 0; i < n_train; ++i) order[static_cast<std::size_t>(i)] = i;
  double best_val = std::numeric_limits<double>::infinity();
  int since_best = 0;
  for (int epoch = 1; epoch <= config.epochs; ++epoch) {
    for (std::size_t i = order.size(); i > 1; --i) {
      std::swap(order[i - 1], order[static_cast<std::size_t>(rng() % i)]);
    }
    model->train();
    for (std::int64_t start = 0; start < n_train; start += config.batch_size) {
      const std::int64_t count = std::min<std::int64_t>(config.batch_size, n_train - start);
      const torch::Tensor idx =
          torch::from_blob(order.data() + start, {count}, torch::kInt64);
      const torch::Tensor loss =
          torch::mse_loss(model->forward(x_train.index_select(0, idx)), y_train.index_select(0, idx));
      adam.zero_grad();
      loss.backward();
      adam.step();
    }
    model->eval();
    EpochLoss e;
    e.epoch = epoch;
    e.train = Mse(model, x_train, y_train);
    e.validation = Mse(model, x_val, y_val);
    result.curve.push_back(e);
    if (!std::isfinite(e.train) || !std::isfinite(e.validation)) {
      throw common::ConfigError("training", "loss",
                                "is not finite at epoch " + std::to_string(epoch) +
                                    " (diverged; lower the learning rate)");
    }
    if (e.validation < best_val) {
      best_val = e.validation;
      result.best_epoch = epoch;
      since_best = 0;
      torch::NoGradGuard no_grad;
      std::size_t k = 0;
      for (const torch::Tensor& p : model->parameters()) best[k++].copy_(p);
    } else if (++since_best >= config.patience) {
      result.stopped_early = epoch < config.epochs;
      break;
    }
  }
  {
    torch::NoGradGuard no_grad;
    std::size_t k = 0;
    for (torch::Tensor& p : model->parameters()) p.copy_(best[k++]);
  }
  result.train_cpu_seconds = CpuSeconds() - cpu0;
  model->eval();
  result.train_loss = Mse(model, x_train, y_train);
  result.validation_loss = Mse(model, x_val, y_val);
  result.test_loss = Mse(model, x_test, y_test);

  result.weights = TorchMlpWeights(model, sizes, config.activation);
  result.weights.meta = data.meta;
  result.weights.meta["training"] = {
      {"config", TrainConfigJson(config)},
      {"layers", sizes},
      {"epochs_run", static_cast<int>(result.curve.size())},
      {"best_epoch", result.best_epoch},
      {"stopped_early", result.stopped_early},
      {"train_loss", result.train_loss},
      {"validation_loss", result.validation_loss},
      {"test_loss", result.test_loss},
      {"train_conditions", split.train_ids.size()},
      {"validation_conditions", split.validation_ids.size()},
      {"test_conditions", split.test_ids.size()},
      {"torch_version", TORCH_VERSION}};
  auto to_vector = [](const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); };
  result.weights.input_mean = to_vector(data.input_mean);
  result.weights.input_std = to_vector(data.input_std);
  result.weights.output_mean = to_vector(data.output_mean);
  result.weights.output_std = to_vector(data.output_std);

  if (!module_path.empty()) {
    const std::string tmp = module_path + ".tmp";
    try {
      torch::save(model, tmp);
    } catch (const c10::Error& e) {
      std::string what = e.what_without_backtrace();
      if (const auto nl = what.find('\n'); nl != std::string::npos) what.resize(nl);
      throw common::ConfigError(module_path, "torch::save", what);
    }
    std::error_code ec;
    std::filesystem::rename(tmp, module_path, ec);
    if (ec) throw common::ConfigError(module_path, "write", "cannot rename '" + tmp + "' over it: " + ec.message());
  }
  return result;
}

}  // namespace landkit::learn

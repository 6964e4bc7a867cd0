// The LibTorch side of the warm start (toolkit/learn/train_warmstart.h, torch_mlp.h,
// train_config.h): the config file, the split by condition, training that lowers the
// validation loss with early stopping that keeps the best epoch, seeded determinism, and the
// exported weights file whose solvers::Mlp prediction equals the LibTorch forward pass.
#include "toolkit/learn/train_warmstart.h"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "solvers/planning/warmstart/mlp.h"
#include "tests/toolkit/learn/train_test_data.h"
#include "toolkit/common/csv_writer.h"
#include "toolkit/common/error.h"
#include "toolkit/common/text_file.h"
#include "toolkit/learn/mlp_export.h"
#include "toolkit/learn/torch_mlp.h"
#include "toolkit/learn/train_config.h"
#include "toolkit/learn/train_plugin.h"

namespace landkit::learn {
namespace {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("landkit_train_test_" + std::to_string(::getpid()) + "_" + name);
  fs::create_directories(d);
  return d;
}

TrainConfig SmallConfig() {
  TrainConfig c;
  c.hidden = {32, 32};
  c.activation = "tanh";
  c.epochs = 60;
  c.learning_rate = 3e-3;
  c.batch_size = 32;
  c.patience = 10;
  c.train_fraction = 0.7;
  c.validation_fraction = 0.15;
  c.seed = 3;
  return c;
}

TEST(TrainConfig, TheDefaultFileLoadsAndBadFilesAreRefused) {
  const TrainConfig c = LoadTrainConfig(std::string(LANDKIT_SOURCE_DIR) + "/data/warmstart/train.yaml");
  EXPECT_EQ(c.hidden, (std::vector<int>{128, 128}));
  EXPECT_EQ(c.activation, "tanh");
  EXPECT_EQ(c.num_threads, 1);
  const fs::path dir = TempDir("config");
  const std::string good = common::ReadText(std::string(LANDKIT_SOURCE_DIR) + "/data/warmstart/train.yaml");
  auto refused = [&](const std::string& text, const std::string& needle) {
    const fs::path p = dir / "c.yaml";
    std::ofstream(p) << text;
    try {
      LoadTrainConfig(p.string());
      ADD_FAILURE() << "accepted: " << needle;
    } catch (const common::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  refused(good + "dropout: 0.1\n", "dropout");
  refused("hidden: [128]\n", "activation");
  std::string bad = good;
  bad.replace(bad.find("activation: tanh"), 16, "activation: gelu");
  refused(bad, "activation");
  bad = good;
  bad.replace(bad.find("hidden: [128, 128]"), 18, "hidden: [128, 0.5]");
  refused(bad, "hidden");
  bad = good;
  bad.replace(bad.find("validation_fraction: 0.1"), 24, "validation_fraction: 0.3");
  refused(bad, "validation_fraction");
  fs::remove_all(dir);
}

TEST(SplitByCondition, KeepsConditionsTogetherAndIsSeeded) {
  const WarmStartDataset d = landkit::testing::MakeSyntheticDataset(100, 1);
  const DatasetSplit a = SplitByCondition(d.ids, 0.8, 0.1, 5, "d");
  const DatasetSplit b = SplitByCondition(d.ids, 0.8, 0.1, 5, "d");
  const DatasetSplit c = SplitByCondition(d.ids, 0.8, 0.1, 6, "d");
  EXPECT_EQ(a.train_ids, b.train_ids);
  EXPECT_EQ(a.test_rows, b.test_rows);
  EXPECT_NE(a.train_ids, c.train_ids);
  EXPECT_EQ(a.train_ids.size(), 80u);
  EXPECT_EQ(a.validation_ids.size(), 10u);
  EXPECT_EQ(a.test_ids.size(), 10u);
  EXPECT_EQ(a.train_rows.size() + a.validation_rows.size() + a.test_rows.size(), d.ids.size());
  std::set<std::int64_t> seen;
  for (const auto* rows : {&a.train_rows, &a.validation_rows, &a.test_rows}) {
    std::set<std::int64_t> part;
    for (const int r : *rows) part.insert(d.ids[static_cast<std::size_t>(r)]);
    for (const std::int64_t id : part) EXPECT_TRUE(seen.insert(id).second) << "id " << id << " in two parts";
  }
  EXPECT_THROW(SplitByCondition({1, 2, 3}, 0.8, 0.1, 1, "d"), common::ConfigError);
}

TEST(TrainWarmStart, LowersTheValidationLossAndKeepsTheBestEpoch) {
  const WarmStartDataset d = landkit::testing::MakeSyntheticDataset(300, 2);
  const TrainConfig config = SmallConfig();
  const DatasetSplit split = SplitByCondition(d.ids, config.train_fraction, config.validation_fraction, config.seed, "d");
  const fs::path dir = TempDir("train");
  const TrainResult r = TrainWarmStart(d, config, split, (dir / "m.pt").string());
  ASSERT_FALSE(r.curve.empty());
  ASSERT_GE(r.best_epoch, 1);
  ASSERT_LE(r.best_epoch, static_cast<int>(r.curve.size()));
  // After one epoch the network is still close to its random start; trained, far better than
  // predicting the mean (MSE 1 in normalized units).
  EXPECT_LT(r.validation_loss, 0.5 * r.curve.front().validation);
  EXPECT_LT(r.validation_loss, 0.2);
  EXPECT_LT(r.test_loss, 0.3);
  EXPECT_DOUBLE_EQ(r.validation_loss, r.curve[static_cast<std::size_t>(r.best_epoch - 1)].validation);
  for (const EpochLoss& e : r.curve) EXPECT_GE(e.validation, r.validation_loss);
  if (r.stopped_early) {
    EXPECT_EQ(static_cast<int>(r.curve.size()) - r.best_epoch, config.patience);
  } else {
    EXPECT_EQ(static_cast<int>(r.curve.size()), config.epochs);
  }
  EXPECT_EQ(r.weights.meta["num_knots"], 2);
  EXPECT_EQ(r.weights.meta["training"]["best_epoch"], r.best_epoch);

  // The saved module reloads with the same parameters.
  torch::nn::Sequential reloaded = LoadTorchMlp((dir / "m.pt").string(), r.weights.sizes, "tanh");
  const MlpWeights again = TorchMlpWeights(reloaded, r.weights.sizes, "tanh");
  EXPECT_EQ(again.weight, r.weights.weight);
  EXPECT_EQ(again.bias, r.weights.bias);
  EXPECT_THROW(LoadTorchMlp((dir / "missing.pt").string(), r.weights.sizes, "tanh"), common::ConfigError);
  EXPECT_THROW(LoadTorchMlp((dir / "m.pt").string(), {9, 16, 60}, "tanh"), common::ConfigError);
  fs::remove_all(dir);
}

TEST(TrainWarmStart, IsDeterministicForASeed) {
  const WarmStartDataset d = landkit::testing::MakeSyntheticDataset(80, 4);
  TrainConfig config = SmallConfig();
  config.epochs = 4;
  const DatasetSplit split = SplitByCondition(d.ids, config.train_fraction, config.validation_fraction, config.seed, "d");
  const TrainResult a = TrainWarmStart(d, config, split, "");
  const TrainResult b = TrainWarmStart(d, config, split, "");
  EXPECT_EQ(a.weights.weight, b.weights.weight);
  EXPECT_EQ(a.validation_loss, b.validation_loss);
  config.seed = 4;
  const TrainResult c = TrainWarmStart(d, config, split, "");
  EXPECT_NE(a.weights.weight, c.weights.weight);
}

// Eigen-free solvers::Mlp on the exported file against the LibTorch module it came from, on
// random inputs: float32 both, so equal to float32 rounding (1e-6 of each output's std; the
// module in float64 bounds what the float32 roundings of both add up to).
TEST(TrainWarmStart, ExportedFileEqualsTheTorchForwardPass) {
  const WarmStartDataset d = landkit::testing::MakeSyntheticDataset(120, 5);
  for (const char* activation : {"tanh", "relu"}) {
    TrainConfig config = SmallConfig();
    config.activation = activation;
    config.epochs = 8;
    const DatasetSplit split = SplitByCondition(d.ids, config.train_fraction, config.validation_fraction, config.seed, "d");
    const fs::path dir = TempDir(std::string("export_") + activation);
    const TrainResult r = TrainWarmStart(d, config, split, (dir / "m.pt").string());
    WriteMlpFile((dir / "w.mlp").string(), r.weights);
    const solvers::Mlp net = solvers::Mlp::Load((dir / "w.mlp").string());
    torch::nn::Sequential module = LoadTorchMlp((dir / "m.pt").string(), r.weights.sizes, activation);
    module->eval();
    torch::nn::Sequential module64 = LoadTorchMlp((dir / "m.pt").string(), r.weights.sizes, activation);
    module64->to(torch::kFloat64);
    module64->eval();
    torch::NoGradGuard no_grad;
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> u(-2.0, 2.0);
    double worst32 = 0.0, worst64 = 0.0;
    std::vector<double> z(9), y(60);
    for (int k = 0; k < 200; ++k) {
      for (int i = 0; i < 9; ++i) z[static_cast<std::size_t>(i)] = d.input_mean(i) + d.input_std(i) * u(rng);
      net.Predict(z, y);
      torch::Tensor x64 = torch::empty({1, 9}, torch::kFloat64);
      for (int i = 0; i < 9; ++i) x64[0][i] = (z[static_cast<std::size_t>(i)] - d.input_mean(i)) / d.input_std(i);
      const torch::Tensor out32 = module->forward(x64.to(torch::kFloat32)).to(torch::kFloat64);
      const torch::Tensor out64 = module64->forward(x64);
      for (int j = 0; j < 60; ++j) {
        const double mine = (y[static_cast<std::size_t>(j)] - d.output_mean(j)) / d.output_std(j);
        worst32 = std::max(worst32, std::abs(mine - out32[0][j].item<double>()));
        worst64 = std::max(worst64, std::abs(mine - out64[0][j].item<double>()));
      }
    }
    EXPECT_LT(worst32, 1e-6) << activation;
    EXPECT_LT(worst64, 1e-6) << activation;
    RecordProperty(std::string("max_normalized_difference_") + activation, common::FormatDouble(worst32));
    RecordProperty(std::string("max_normalized_difference_float64_") + activation, common::FormatDouble(worst64));
    fs::remove_all(dir);
  }
}

TEST(TrainWarmStart, RefusesDataThatDoesNotFit) {
  WarmStartDataset d = landkit::testing::MakeSyntheticDataset(40, 6);
  const TrainConfig config = SmallConfig();
  DatasetSplit split = SplitByCondition(d.ids, 0.7, 0.15, 1, "d");
  split.test_rows.push_back(100000);
  EXPECT_THROW(TrainWarmStart(d, config, split, ""), common::ConfigError);
  split = SplitByCondition(d.ids, 0.7, 0.15, 1, "d");
  d.ids.pop_back();
  EXPECT_THROW(TrainWarmStart(d, config, split, ""), common::ConfigError);
}

TEST(TrainWarmStartInPlugin, AMissingPluginIsAnInternalError) {
  const WarmStartDataset d = landkit::testing::MakeSyntheticDataset(40, 7);
  const DatasetSplit split = SplitByCondition(d.ids, 0.7, 0.15, 1, "d");
  EXPECT_THROW(TrainWarmStartInPlugin("/nonexistent/liblandkit_torch_train.so", d, SmallConfig(), split, ""),
               common::InternalError);
}

}  // namespace
}  // namespace landkit::learn

// `landkit train-warmstart` end to end through the binary: a small synthetic dataset trains
// and every output is written (the weights file loads in solvers::Mlp and carries the
// dataset's meta); bad input is one line on stderr and exit code 2.
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "solvers/planning/warmstart/mlp.h"
#include "tests/analyses/cli_run.h"
#include "tests/toolkit/learn/train_test_data.h"
#include "toolkit/learn/dataset.h"

namespace landkit::learn {
namespace {

namespace fs = std::filesystem;
using landkit::testing::Lines;
using landkit::testing::ReadAll;
using landkit::testing::RunLandkit;

class TrainWarmStartCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("landkit_train_cli_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    data_ = (dir_ / "d.lkds").string();
    WriteWarmStartDataset(data_, landkit::testing::MakeSyntheticDataset(120, 8));
    config_ = (dir_ / "train.yaml").string();
    std::ofstream(config_) << "hidden: [16, 16]\nactivation: tanh\nepochs: 15\nlearning_rate: 3.0e-3\n"
                              "batch_size: 32\nweight_decay: 0.0\npatience: 50\ntrain_fraction: 0.7\n"
                              "validation_fraction: 0.15\nseed: 2\nnum_threads: 1\n";
  }
  void TearDown() override { fs::remove_all(dir_); }
  landkit::testing::RunResult Landkit(const std::string& args) { return RunLandkit(args, dir_, dir_); }

  fs::path dir_;
  std::string data_, config_;
};

TEST_F(TrainWarmStartCli, TrainsAndWritesEveryOutput) {
  const fs::path out = dir_ / "out";
  const auto r = Landkit("train-warmstart --data " + data_ + " --config " + config_ + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"warmstart.mlp", "warmstart.pt", "loss.csv", "loss.gp", "split.csv",
                        "summary.json", "manifest.json"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  const nlohmann::json summary = nlohmann::json::parse(ReadAll(out / "summary.json"));
  EXPECT_EQ(summary["epochs_run"], 15);
  const int n_test = summary["samples"]["test"].get<int>();
  EXPECT_GT(n_test, 0);
  for (const char* g : {"x", "c", "f", "q", "all"}) {
    EXPECT_TRUE(summary["test_rms_physical"].contains(g)) << g;
    EXPECT_GT(summary["test_rms_physical"][g].get<double>(), 0.0) << g;
  }
  // The weights file's test loss is the LibTorch one up to float32 rounding.
  EXPECT_NEAR(summary["loss_normalized"]["test_through_weights_file"].get<double>(),
              summary["loss_normalized"]["test"].get<double>(),
              1e-5 * summary["loss_normalized"]["test"].get<double>());
  EXPECT_EQ(Lines(ReadAll(out / "loss.csv")), 16);  // header + 15 epochs
  EXPECT_EQ(Lines(ReadAll(out / "split.csv")), 121);  // header + 120 conditions
  const solvers::Mlp net = solvers::Mlp::Load((out / "warmstart.mlp").string());
  EXPECT_EQ(net.LayerSizes(), (std::vector<int>{9, 16, 16, 60}));
  EXPECT_EQ(net.Meta()["num_knots"], 2);
  EXPECT_EQ(net.Meta()["training"]["config"]["seed"], 2);
  const nlohmann::json manifest = nlohmann::json::parse(ReadAll(out / "manifest.json"));
  EXPECT_EQ(manifest["seed"], 2);

  // --seed replaces the config's seed (another split, other weights).
  const fs::path out2 = dir_ / "out2";
  const auto r2 = Landkit("train-warmstart --data " + data_ + " --config " + config_ + " --seed 9 --out " + out2.string());
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  EXPECT_NE(ReadAll(out2 / "split.csv"), ReadAll(out / "split.csv"));
  EXPECT_EQ(solvers::Mlp::Load((out2 / "warmstart.mlp").string()).Meta()["training"]["config"]["seed"], 9);
}

TEST_F(TrainWarmStartCli, BadInputIsOneLineAndExitTwo) {
  std::ofstream(dir_ / "corrupt.lkds") << "LKDSET not really";
  std::ofstream(dir_ / "bad.yaml") << "hidden: [16]\n";
  const std::string out = " --out " + (dir_ / "o").string();
  for (const std::string& args :
       {"train-warmstart --data " + (dir_ / "missing.lkds").string() + " --config " + config_ + out,
        "train-warmstart --data " + (dir_ / "corrupt.lkds").string() + " --config " + config_ + out,
        "train-warmstart --data " + data_ + " --config " + (dir_ / "bad.yaml").string() + out,
        "train-warmstart --data " + data_ + " --config " + config_ + " --epochs 3" + out}) {
    const auto r = Landkit(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_EQ(Lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("landkit: error:"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir_ / "o" / "warmstart.mlp"));
}

}  // namespace
}  // namespace landkit::learn

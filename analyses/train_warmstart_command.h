// `landkit train-warmstart`: trains the warm-start network (LibTorch MLP, toolkit/learn/
// train_warmstart.h) on a dataset of `landkit dataset` and exports it for solvers::Mlp.
//
//   landkit train-warmstart [--data out/dataset/dataset.lkds] [--config data/warmstart/train.yaml]
//                           [--seed N] [--out out/train-warmstart]
//
// The dataset's conditions are split by id into train / validation / test (fractions and seed
// from the config; --seed, when given, replaces the config's seed). Writes to --out:
//   warmstart.mlp   the weights file solvers::Mlp::Load reads (format in
//                   solvers/planning/warmstart/mlp.h); re-loaded before the command returns
//   warmstart.pt    the LibTorch module (torch::save of a torch::nn::Sequential; read back with
//                   learn::LoadTorchMlp, toolkit/learn/torch_mlp.h)
//   loss.csv        epoch, train_loss, validation_loss (MSE of the normalized outputs)
//   loss.png + loss.gp   the loss curves (reports/train_warmstart_loss.gp)
//   split.csv       id, part (train / validation / test), samples: where each condition went
//   summary.json    losses of the kept model on each part (normalized units), the best epoch,
//                   whether it stopped early, CPU time, and the test set's RMS error per
//                   output group (x, c, f, q and all, physical units) of warmstart.mlp through
//                   solvers::Mlp, with the largest normalized difference between that and the
//                   LibTorch test loss
//   manifest.json
// LibTorch is loaded only here, from the plugin liblandkit_torch_train.so
// (toolkit/learn/train_plugin.h). Bad input (missing or corrupt dataset, bad config, a split
// that leaves a part empty, unknown option) -> one line on stderr, exit 2.
#pragma once

#include <string>

#include "analyses/cli_common.h"

namespace landkit::analyses {

inline constexpr const char* kDefaultWarmStartDataset = "out/dataset/dataset.lkds";
inline constexpr const char* kDefaultTrainConfig = "data/warmstart/train.yaml";

struct TrainWarmStartOptions {
  CommonOptions common;
  std::string data_path = kDefaultWarmStartDataset;  // --data
  bool seed_given = false;                            // --seed on the command line
};

int RunTrainWarmStartCommand(const TrainWarmStartOptions& options, const CliSession& session);

}  // namespace landkit::analyses

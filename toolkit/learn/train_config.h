// What the training of the warm-start network needs besides the data, without LibTorch: the
// training settings (data/warmstart/train.yaml, strict YAML), the train / validation / test
// split by condition id, and the result types TrainWarmStart (train_warmstart.h) returns.
//
// Config keys (all required; `landkit train-warmstart --config`):
//   hidden: [128, 128]        hidden layer sizes (1 to 8 layers, each 1..1024)
//   activation: tanh          hidden activation: tanh or relu (the output layer is linear)
//   epochs: 2000              maximal number of passes over the training conditions
//   learning_rate: 1.0e-3     Adam's step size
//   batch_size: 64            samples per Adam step (the last batch of an epoch may be smaller)
//   weight_decay: 0.0         Adam's L2 weight decay (added to the gradient)
//   patience: 100             stop after this many epochs without a lower validation loss
//   train_fraction: 0.8       of the condition ids; validation_fraction: 0.1; the test set is
//   validation_fraction: 0.1  the rest. Each part must get at least one condition.
//   seed: 1                   weight initialization (torch::manual_seed), the split, the batches
//   num_threads: 1            LibTorch intra-op threads (torch::set_num_threads)
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "toolkit/learn/mlp_export.h"

namespace landkit::learn {

struct TrainConfig {
  std::vector<int> hidden = {128, 128};
  std::string activation = "tanh";
  int epochs = 2000;
  double learning_rate = 1e-3;
  int batch_size = 64;
  double weight_decay = 0.0;
  int patience = 100;
  double train_fraction = 0.8;
  double validation_fraction = 0.1;
  std::uint64_t seed = 1;
  int num_threads = 1;

  // Throws common::ConfigError("<what>", "<key>", ...) for a value out of range.
  void Validate(const std::string& what) const;
};

// Strict YAML (common::YamlReader): every key above, nothing else. Throws common::ConfigError.
TrainConfig LoadTrainConfig(const std::string& path);
nlohmann::json TrainConfigJson(const TrainConfig& config);

// The condition ids of each part and the dataset rows that belong to them (a condition's
// samples stay together). Deterministic from the seed: the sorted distinct ids are shuffled
// (mt19937_64 seeded with `seed`, Fisher-Yates), the first round(train_fraction * n) go to
// train, the next round(validation_fraction * n) to validation, the rest to test; each id list
// is sorted, each row list ascending.
struct DatasetSplit {
  std::vector<std::int64_t> train_ids, validation_ids, test_ids;
  std::vector<int> train_rows, validation_rows, test_rows;
};
// Throws common::ConfigError("<what>", "split", ...) if a part would get no condition.
DatasetSplit SplitByCondition(const std::vector<std::int64_t>& ids, double train_fraction,
                              double validation_fraction, std::uint64_t seed,
                              const std::string& what);

struct EpochLoss {
  int epoch = 0;            // 1-based
  double train = 0.0;       // MSE of the normalized outputs over the training rows, after the epoch
  double validation = 0.0;  // the same over the validation rows
};

struct TrainResult {
  MlpWeights weights;              // of the best epoch (lowest validation loss)
  std::vector<EpochLoss> curve;    // every epoch run
  int best_epoch = 0;
  bool stopped_early = false;      // patience ran out before `epochs`
  // Normalized MSE of the best model on each part (test: never seen by the training).
  double train_loss = 0.0, validation_loss = 0.0, test_loss = 0.0;
  double train_cpu_seconds = 0.0;  // process CPU time of the training loop
};

}  // namespace landkit::learn

// Training of the warm-start network with LibTorch (library landkit_learn_torch; this header
// itself needs no LibTorch headers, torch_mlp.h has the module-level functions).
//
// The model: an MLP n_in -> hidden... -> n_out (TrainConfig: sizes, tanh or relu, linear
// output) on z-score normalized inputs and outputs (the dataset's statistics, so the same
// normalization the weights file stores). Loss: the mean squared error of the normalized
// outputs. Adam (learning rate, weight decay), mini-batches of the training rows reshuffled
// every epoch (mt19937_64 from the seed), float32, torch::manual_seed(seed) before the weights
// are initialized, torch::set_num_threads(config.num_threads). After each epoch the MSE over the
// training and validation rows is recorded; the model of the lowest validation loss is kept,
// and training stops after `patience` epochs without a lower one. Same seed, same data, same
// threads: the same weights.
#pragma once

#include <string>

#include "toolkit/learn/dataset.h"
#include "toolkit/learn/train_config.h"

namespace landkit::learn {

// Trains on split.train_rows, stops early on split.validation_rows, reports the test loss on
// split.test_rows. The result's weights carry meta = data.meta + {"training": {config, sizes,
// best epoch, losses}}. With a non-empty `module_path`, also saves the best module there with
// torch::save (torch_mlp.h: LoadTorchMlp reads it back). Throws common::ConfigError for data
// that does not fit (sizes, empty parts, a row index out of range) or a file that cannot be
// written; LibTorch failures as common::InternalError.
TrainResult TrainWarmStart(const WarmStartDataset& data, const TrainConfig& config,
                           const DatasetSplit& split, const std::string& module_path);

}  // namespace landkit::learn

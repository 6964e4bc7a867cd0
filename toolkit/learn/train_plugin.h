// TrainWarmStart run from a plugin that is loaded only when needed: the `landkit` binary does
// not link LibTorch, because loading libtorch_cpu costs every process start ~0.5 s of CPU and
// ~160 MB (its static initializers), also for the commands that never train. The plugin
// (liblandkit_torch_train.so, built from train_plugin_entry.cc with landkit_learn_torch) is
// dlopen'ed by TrainWarmStartInPlugin on the first call and stays loaded.
//
// Interface: one C symbol, kTrainPluginSymbol, of type TrainPluginEntry, called with a
// TrainPluginRequest and a TrainPluginReply (C++ types: the plugin is built by the same build
// as its caller; the "_v1" in the symbol changes with these structs).
#pragma once

#include <string>

#include "toolkit/learn/dataset.h"
#include "toolkit/learn/train_config.h"

namespace landkit::learn {

inline constexpr const char* kTrainPluginSymbol = "landkit_learn_train_warmstart_v1";
inline constexpr const char* kTrainPluginFile = "liblandkit_torch_train.so";

struct TrainPluginRequest {
  const WarmStartDataset* data = nullptr;
  const TrainConfig* config = nullptr;
  const DatasetSplit* split = nullptr;
  std::string module_path;
};

struct TrainPluginReply {
  int status = -1;     // 0 ok, 2 a common::ConfigError, 3 any other exception
  std::string error;   // its message
  TrainResult result;  // when ok
};

extern "C" {
using TrainPluginEntry = void (*)(const TrainPluginRequest* request, TrainPluginReply* reply);
}

// Loads `plugin_path` (dlopen, once per process and path) and runs TrainWarmStart in it. A
// ConfigError inside is rethrown as common::ConfigError; a plugin that cannot be loaded or
// lacks the symbol, or any other failure inside, as common::InternalError.
TrainResult TrainWarmStartInPlugin(const std::string& plugin_path, const WarmStartDataset& data,
                                   const TrainConfig& config, const DatasetSplit& split,
                                   const std::string& module_path);

}  // namespace landkit::learn

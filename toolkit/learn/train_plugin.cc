// Loading the LibTorch training plugin on demand (train_plugin.h).
#include "toolkit/learn/train_plugin.h"

#include <dlfcn.h>

#include <map>
#include <mutex>

#include "toolkit/common/error.h"

namespace landkit::learn {

TrainResult TrainWarmStartInPlugin(const std::string& plugin_path, const WarmStartDataset& data,
                                   const TrainConfig& config, const DatasetSplit& split,
                                   const std::string& module_path) {
  static std::mutex mutex;
  static std::map<std::string, TrainPluginEntry> entries;
  TrainPluginEntry entry = nullptr;
  {
    std::lock_guard<std::mutex> lock(mutex);
    auto it = entries.find(plugin_path);
    if (it == entries.end()) {
      void* handle = dlopen(plugin_path.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (handle == nullptr) {
        const char* why = dlerror();
        throw common::InternalError("TrainWarmStartInPlugin",
                                    "cannot load the LibTorch training plugin " + plugin_path + ": " +
                                        (why != nullptr ? why : "unknown error"));
      }
      void* symbol = dlsym(handle, kTrainPluginSymbol);
      if (symbol == nullptr) {
        throw common::InternalError("TrainWarmStartInPlugin",
                                    plugin_path + " has no symbol " + kTrainPluginSymbol);
      }
      it = entries.emplace(plugin_path, reinterpret_cast<TrainPluginEntry>(symbol)).first;
    }
    entry = it->second;
  }
  TrainPluginRequest request;
  request.data = &data;
  request.config = &config;
  request.split = &split;
  request.module_path = module_path;
  TrainPluginReply reply;
  entry(&request, &reply);
  if (reply.status == 2) throw common::ConfigError(reply.error);
  if (reply.status != 0) throw common::InternalError("TrainWarmStart (plugin)", reply.error);
  return std::move(reply.result);
}

}  // namespace landkit::learn

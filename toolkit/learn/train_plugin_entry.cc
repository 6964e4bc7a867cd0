// The entry point of the LibTorch training plugin liblandkit_torch_train.so (train_plugin.h):
// runs TrainWarmStart and hands back its result or its error (no exception crosses the
// plugin boundary).
#include <exception>

#include "toolkit/common/error.h"
#include "toolkit/learn/train_plugin.h"
#include "toolkit/learn/train_warmstart.h"

extern "C" __attribute__((visibility("default"))) void landkit_learn_train_warmstart_v1(
    const landkit::learn::TrainPluginRequest* request, landkit::learn::TrainPluginReply* reply) {
  try {
    reply->result = landkit::learn::TrainWarmStart(*request->data, *request->config, *request->split,
                                                   request->module_path);
    reply->status = 0;
  } catch (const landkit::common::ConfigError& e) {
    reply->status = 2;
    reply->error = e.what();
  } catch (const std::exception& e) {
    reply->status = 3;
    reply->error = e.what();
  } catch (...) {
    reply->status = 3;
    reply->error = "unknown exception";
  }
}

// Training settings, the split by condition (train_config.h).
#include "toolkit/learn/train_config.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <random>

#include "toolkit/common/error.h"
#include "toolkit/common/yaml_config.h"

namespace landkit::learn {

void TrainConfig::Validate(const std::string& what) const {
  auto fail = [&what](const std::string& key, const std::string& text) {
    return common::ConfigError(what, key, text);
  };
  if (hidden.empty() || hidden.size() > 8) throw fail("hidden", "needs 1 to 8 hidden layer sizes");
  for (const int h : hidden) {
    if (h < 1 || h > 1024) throw fail("hidden", "a layer size must be in [1, 1024]");
  }
  if (activation != "tanh" && activation != "relu") {
    throw fail("activation", "'" + activation + "' is not one of tanh, relu");
  }
  if (epochs < 1) throw fail("epochs", "must be >= 1");
  if (!(learning_rate > 0.0) || !std::isfinite(learning_rate)) throw fail("learning_rate", "must be > 0");
  if (batch_size < 1) throw fail("batch_size", "must be >= 1");
  if (!(weight_decay >= 0.0) || !std::isfinite(weight_decay)) throw fail("weight_decay", "must be >= 0");
  if (patience < 1) throw fail("patience", "must be >= 1");
  if (!(train_fraction > 0.0 && train_fraction < 1.0)) throw fail("train_fraction", "must be in (0, 1)");
  if (!(validation_fraction > 0.0 && validation_fraction < 1.0) ||
      !(train_fraction + validation_fraction < 1.0)) {
    throw fail("validation_fraction",
               "must be in (0, 1) with train_fraction + validation_fraction < 1 (the rest is the test set)");
  }
  if (num_threads < 1) throw fail("num_threads", "must be >= 1");
}

TrainConfig LoadTrainConfig(const std::string& path) {
  common::YamlReader r = common::YamlReader::FromFile(path);
  TrainConfig c;
  c.hidden.clear();
  for (const double h : r.DoubleVector("hidden", 1, 8)) {
    if (h != std::floor(h) || h < 1 || h > 1024) {
      throw r.Error("hidden", "layer sizes must be integers in [1, 1024]");
    }
    c.hidden.push_back(static_cast<int>(h));
  }
  c.activation = r.String("activation");
  if (c.activation != "tanh" && c.activation != "relu") {
    throw r.Error("activation", "'" + c.activation + "' is not one of tanh, relu");
  }
  c.epochs = r.IntInRange("epochs", 1, 1000000);
  c.learning_rate = r.PositiveDouble("learning_rate");
  c.batch_size = r.IntInRange("batch_size", 1, 1 << 24);
  c.weight_decay = r.DoubleInRange("weight_decay", 0.0, 1.0);
  c.patience = r.IntInRange("patience", 1, 1000000);
  c.train_fraction = r.DoubleInRange("train_fraction", 1e-9, 1.0 - 1e-9);
  c.validation_fraction = r.DoubleInRange("validation_fraction", 1e-9, 1.0 - 1e-9);
  c.seed = static_cast<std::uint64_t>(r.IntInRange("seed", 0, INT_MAX));
  c.num_threads = r.IntInRange("num_threads", 1, 256);
  r.Finish();
  c.Validate(path);
  return c;
}

nlohmann::json TrainConfigJson(const TrainConfig& c) {
  return {{"hidden", c.hidden},
          {"activation", c.activation},
          {"epochs", c.epochs},
          {"learning_rate", c.learning_rate},
          {"batch_size", c.batch_size},
          {"weight_decay", c.weight_decay},
          {"patience", c.patience},
          {"train_fraction", c.train_fraction},
          {"validation_fraction", c.validation_fraction},
          {"seed", c.seed},
          {"num_threads", c.num_threads}};
}

DatasetSplit SplitByCondition(const std::vector<std::int64_t>& ids, double train_fraction,
                              double validation_fraction, std::uint64_t seed,
                              const std::string& what) {
  std::vector<std::int64_t> distinct = ids;
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  const std::size_t n = distinct.size();
  const std::size_t n_train = static_cast<std::size_t>(std::llround(train_fraction * static_cast<double>(n)));
  const std::size_t n_val = static_cast<std::size_t>(std::llround(validation_fraction * static_cast<double>(n)));
  if (n_train < 1 || n_val < 1 || n_train + n_val >= n) {
    throw common::ConfigError(
        what, "split",
        std::to_string(n) + " distinct condition ids cannot be split into train (" +
            std::to_string(n_train) + "), validation (" + std::to_string(n_val) +
            ") and a non-empty test set; more conditions or other fractions are needed");
  }
  // Fisher-Yates with the raw generator output (portable: no std distribution involved).
  std::mt19937_64 rng(seed);
  for (std::size_t i = n; i > 1; --i) {
    const std::size_t j = static_cast<std::size_t>(rng() % i);
    std::swap(distinct[i - 1], distinct[j]);
  }
  DatasetSplit s;
  s.train_ids.assign(distinct.begin(), distinct.begin() + static_cast<std::ptrdiff_t>(n_train));
  s.validation_ids.assign(distinct.begin() + static_cast<std::ptrdiff_t>(n_train),
                          distinct.begin() + static_cast<std::ptrdiff_t>(n_train + n_val));
  s.test_ids.assign(distinct.begin() + static_cast<std::ptrdiff_t>(n_train + n_val), distinct.end());
  for (auto* v : {&s.train_ids, &s.validation_ids, &s.test_ids}) std::sort(v->begin(), v->end());
  for (std::size_t row = 0; row < ids.size(); ++row) {
    const std::int64_t id = ids[row];
    const int r = static_cast<int>(row);
    if (std::binary_search(s.train_ids.begin(), s.train_ids.end(), id)) s.train_rows.push_back(r);
    else if (std::binary_search(s.validation_ids.begin(), s.validation_ids.end(), id)) s.validation_rows.push_back(r);
    else s.test_rows.push_back(r);
  }
  return s;
}

}  // namespace landkit::learn

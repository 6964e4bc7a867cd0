// Strict YAML -> struct helpers used by every config file of landkit: unknown and missing keys,
// wrong types and out-of-range numbers are ConfigErrors naming the file and key.
//
// Usage:
//   common::YamlReader r = common::YamlReader::FromFile(path);
//   const double g = r.DoubleInRange("gravity", 0.0, 100.0);
//   common::YamlReader motor = r.Child("motor");
//   const double kt = motor.Double("kt");
//   r.Finish();  // every key present in the file must have been read
//
// Guarantees:
// - Every failure throws common::ConfigError with the one-line message
//   "<file>: <full.key.path>: <what> (line N)", e.g.
//   "robot.yaml: actuators.knee.gear_ratio: expected a finite number, got '.nan' (line 31)".
//   Parse errors name the file and line; duplicate mapping keys are parse errors.
// - Missing keys, wrong node types (a map where a number is expected, a number that does not
//   parse, a non-integral value for an integer, a sequence of the wrong length), non-finite
//   numbers and range violations are errors. There are no silent defaults: optional keys are
//   explicit (Has() / the *Or getters).
// - Finish() on any reader checks the subtree under it: a key present in the file that was
//   never read (directly, or as a Child whose own keys were all read) is an "unknown key" error.
//   Readers made by Child() share the bookkeeping of their root, so one Finish() on the root
//   checks the whole file.
// - Readers are cheap to copy (they share state); not thread-safe. They allocate; use them at
//   setup time only.
#pragma once

#include <array>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include "toolkit/common/error.h"

namespace landkit::common {

// Parses a YAML file. Throws ConfigError "<path>: cannot open file" or
// "<path>:<line>:<column>: YAML parse error: <message>" (also for duplicate keys).
YAML::Node LoadYamlFile(const std::string& path);
// Same for YAML text held in memory; `name` stands for the file name in messages.
YAML::Node ParseYamlString(const std::string& text, const std::string& name);

class YamlReader {
 public:
  // Loads `path` (LoadYamlFile) and reads its top-level mapping.
  static YamlReader FromFile(const std::string& path);
  // Reads `root` (must be a mapping); `file` names it in messages.
  YamlReader(const YAML::Node& root, const std::string& file);

  const std::string& file() const;
  // Full key path of this reader ("" for the root, "actuators.knee" for a child).
  const std::string& path() const { return path_; }
  // Keys present in this mapping, in file order.
  std::vector<std::string> Keys() const;
  // True if `key` is present; does not mark it as read.
  bool Has(const std::string& key) const;

  // Typed getters. Each marks `key` as read and throws ConfigError on a missing key, a wrong
  // type, a non-finite number or a range violation (bounds inclusive).
  double Double(const std::string& key);
  double DoubleInRange(const std::string& key, double lo, double hi);
  double PositiveDouble(const std::string& key);  // > 0
  int Int(const std::string& key);
  int IntInRange(const std::string& key, int lo, int hi);
  std::string String(const std::string& key);
  bool Bool(const std::string& key);
  Eigen::Vector3d Vector3(const std::string& key);
  // A sequence of numbers of any length (min_size..max_size elements).
  std::vector<double> DoubleVector(const std::string& key, std::size_t min_size = 0,
                                   std::size_t max_size = static_cast<std::size_t>(-1));
  template <std::size_t N>
  std::array<double, N> DoubleArray(const std::string& key) {
    const std::vector<double> v = DoubleVector(key, N, N);
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) out[i] = v[i];
    return out;
  }
  std::vector<std::string> StringVector(const std::string& key);

  // Optional keys: the fallback when absent; when present, the same checks as above.
  double DoubleOr(const std::string& key, double fallback);
  int IntOr(const std::string& key, int fallback);
  std::string StringOr(const std::string& key, const std::string& fallback);
  bool BoolOr(const std::string& key, bool fallback);

  // A nested mapping. Marks `key` as read; Finish() then also requires its keys to be read.
  YamlReader Child(const std::string& key);
  // A sequence of mappings (e.g. a list of scenarios), one reader per element ("key[i]").
  std::vector<YamlReader> ChildList(const std::string& key);

  // Throws ConfigError naming the first key under this reader that was never read.
  void Finish() const;

  // A ConfigError for `key` of this reader (full key path, file and line of the node).
  ConfigError Error(const std::string& key, const std::string& what) const;

 private:
  struct State;
  YamlReader(std::shared_ptr<State> state, const YAML::Node& node, std::string path);
  std::string FullKey(const std::string& key) const;
  YAML::Node Require(const std::string& key);  // marks read, throws if missing
  double ScalarToDouble(const YAML::Node& n, const std::string& full_key) const;
  void CheckSubtree(const YAML::Node& node, const std::string& path) const;

  std::shared_ptr<State> state_;
  YAML::Node node_;
  std::string path_;
};

}  // namespace landkit::common

#include "toolkit/common/yaml_config.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "toolkit/common/text_file.h"

namespace landkit::common {

namespace {

std::string LineSuffix(const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  if (m.line < 0) return "";
  return " (line " + std::to_string(m.line + 1) + ")";
}

std::string Describe(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null:
      return "null";
    case YAML::NodeType::Sequence:
      return "a sequence";
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Scalar:
      return "'" + n.Scalar() + "'";
    default:
      return "nothing";
  }
}

// yaml-cpp keeps duplicate mapping keys (the first one wins on lookup); a config with two
// values for one key is almost always a mistake, so it is rejected at parse time.
void CheckDuplicateKeys(const YAML::Node& node, const std::string& name) {
  if (node.IsMap()) {
    std::set<std::string> seen;
    for (const auto& kv : node) {
      const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : std::string("<complex>");
      if (!seen.insert(key).second) {
        const YAML::Mark m = kv.first.Mark();
        throw ConfigError(name + ":" + std::to_string(m.line + 1) + ":" +
                          std::to_string(m.column + 1) + ": YAML parse error: duplicate key '" +
                          key + "'");
      }
      CheckDuplicateKeys(kv.second, name);
    }
  } else if (node.IsSequence()) {
    for (const auto& e : node) CheckDuplicateKeys(e, name);
  }
}

YAML::Node ParseChecked(std::istream& in, const std::string& name) {
  YAML::Node root;
  try {
    root = YAML::Load(in);
  } catch (const YAML::Exception& e) {
    throw ConfigError(name + ":" + std::to_string(e.mark.line + 1) + ":" +
                      std::to_string(e.mark.column + 1) + ": YAML parse error: " + e.msg);
  }
  CheckDuplicateKeys(root, name);
  return root;
}

}  // namespace

YAML::Node LoadYamlFile(const std::string& path) {
  std::istringstream in(ReadText(path));
  return ParseChecked(in, path);
}

YAML::Node ParseYamlString(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  return ParseChecked(in, name);
}

// Bookkeeping shared by a root reader and all readers made from it: which full key paths were
// read as values (leaves) and which as children (whose keys are checked in turn).
struct YamlReader::State {
  std::string file;
  std::set<std::string> read_leaf;
  std::set<std::string> read_child;
};

YamlReader YamlReader::FromFile(const std::string& path) {
  return YamlReader(LoadYamlFile(path), path);
}

YamlReader::YamlReader(const YAML::Node& root, const std::string& file)
    : state_(std::make_shared<State>()), node_(root) {
  state_->file = file;
  if (!root.IsMap()) {
    throw ConfigError(file + ": expected a mapping of keys at the top level, got " +
                      Describe(root));
  }
}

YamlReader::YamlReader(std::shared_ptr<State> state, const YAML::Node& node, std::string path)
    : state_(std::move(state)), node_(node), path_(std::move(path)) {}

const std::string& YamlReader::file() const { return state_->file; }

std::string YamlReader::FullKey(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

ConfigError YamlReader::Error(const std::string& key, const std::string& what) const {
  const YAML::Node n = node_[key];
  return ConfigError(state_->file, FullKey(key), what + LineSuffix(n.IsDefined() ? n : node_));
}

std::vector<std::string> YamlReader::Keys() const {
  std::vector<std::string> keys;
  for (const auto& kv : node_) keys.push_back(kv.first.Scalar());
  return keys;
}

bool YamlReader::Has(const std::string& key) const { return node_[key].IsDefined(); }

YAML::Node YamlReader::Require(const std::string& key) {
  // Look up through a const handle: yaml-cpp's non-const operator[] may add the key.
  const YAML::Node& map = node_;
  const YAML::Node n = map[key];
  if (!n.IsDefined()) {
    throw ConfigError(state_->file, FullKey(key),
                      "missing key" + (path_.empty() ? std::string() : " in '" + path_ + "'") +
                          LineSuffix(node_));
  }
  state_->read_leaf.insert(FullKey(key));
  return n;
}

double YamlReader::ScalarToDouble(const YAML::Node& n, const std::string& full_key) const {
  // Quoted scalars are strings, not numbers ("1.0" in quotes is a typo waiting to happen).
  if (!n.IsScalar() || n.Tag() == "!") {
    throw ConfigError(state_->file, full_key,
                      "expected a finite number, got " + Describe(n) + LineSuffix(n));
  }
  double v = 0.0;
  if (!YAML::convert<double>::decode(n, v) || !std::isfinite(v)) {
    throw ConfigError(state_->file, full_key,
                      "expected a finite number, got " + Describe(n) + LineSuffix(n));
  }
  return v;
}

double YamlReader::Double(const std::string& key) {
  return ScalarToDouble(Require(key), FullKey(key));
}

double YamlReader::DoubleInRange(const std::string& key, double lo, double hi) {
  const double v = Double(key);
  if (!(v >= lo && v <= hi)) {
    std::ostringstream os;
    os.precision(17);
    os << "expected a number in [" << lo << ", " << hi << "], got " << v;
    throw Error(key, os.str());
  }
  return v;
}

double YamlReader::PositiveDouble(const std::string& key) {
  const double v = Double(key);
  if (!(v > 0.0)) {
    std::ostringstream os;
    os.precision(17);
    os << "expected a positive number, got " << v;
    throw Error(key, os.str());
  }
  return v;
}

int YamlReader::Int(const std::string& key) {
  const YAML::Node n = Require(key);
  // Decimal only: yaml-cpp's own conversion reads "010" as octal 8.
  int v = 0;
  bool ok = n.IsScalar() && n.Tag() != "!" && !n.Scalar().empty();
  if (ok) {
    const std::string& s = n.Scalar();
    const char* first = s.data() + (s[0] == '+' ? 1 : 0);
    const auto [end, ec] = std::from_chars(first, s.data() + s.size(), v);
    ok = ec == std::errc() && end == s.data() + s.size();
  }
  if (!ok) {
    throw ConfigError(state_->file, FullKey(key),
                      "expected an integer, got " + Describe(n) + LineSuffix(n));
  }
  return v;
}

int YamlReader::IntInRange(const std::string& key, int lo, int hi) {
  const int v = Int(key);
  if (v < lo || v > hi) {
    throw Error(key, "expected an integer in [" + std::to_string(lo) + ", " +
                         std::to_string(hi) + "], got " + std::to_string(v));
  }
  return v;
}

std::string YamlReader::String(const std::string& key) {
  const YAML::Node n = Require(key);
  if (!n.IsScalar()) {
    throw ConfigError(state_->file, FullKey(key),
                      "expected a string, got " + Describe(n) + LineSuffix(n));
  }
  return n.Scalar();
}

bool YamlReader::Bool(const std::string& key) {
  const YAML::Node n = Require(key);
  // Only true/false: YAML 1.1's yes/no/on/off turn country codes and typos into booleans.
  if (n.IsScalar() && n.Tag() != "!") {
    const std::string& s = n.Scalar();
    if (s == "true" || s == "True" || s == "TRUE") return true;
    if (s == "false" || s == "False" || s == "FALSE") return false;
  }
  throw ConfigError(state_->file, FullKey(key),
                    "expected true or false, got " + Describe(n) + LineSuffix(n));
}

std::vector<double> YamlReader::DoubleVector(const std::string& key, std::size_t min_size,
                                             std::size_t max_size) {
  const YAML::Node n = Require(key);
  if (!n.IsSequence()) {
    throw ConfigError(state_->file, FullKey(key),
                      "expected a sequence of numbers, got " + Describe(n) + LineSuffix(n));
  }
  if (n.size() < min_size || n.size() > max_size) {
    const std::string want = min_size == max_size
                                 ? std::to_string(min_size)
                                 : "between " + std::to_string(min_size) + " and " +
                                       (max_size == static_cast<std::size_t>(-1)
                                            ? std::string("any number of")
                                            : std::to_string(max_size));
    throw ConfigError(state_->file, FullKey(key),
                      "expected " + want + " numbers, got " + std::to_string(n.size()) +
                          LineSuffix(n));
  }
  std::vector<double> out;
  out.reserve(n.size());
  for (std::size_t i = 0; i < n.size(); ++i) {
    out.push_back(ScalarToDouble(n[i], FullKey(key) + "[" + std::to_string(i) + "]"));
  }
  return out;
}

Eigen::Vector3d YamlReader::Vector3(const std::string& key) {
  const std::vector<double> v = DoubleVector(key, 3, 3);
  return {v[0], v[1], v[2]};
}

std::vector<std::string> YamlReader::StringVector(const std::string& key) {
  const YAML::Node n = Require(key);
  if (!n.IsSequence()) {
    throw ConfigError(state_->file, FullKey(key),
                      "expected a sequence of strings, got " + Describe(n) + LineSuffix(n));
  }
  std::vector<std::string> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    if (!n[i].IsScalar()) {
      throw ConfigError(state_->file, FullKey(key) + "[" + std::to_string(i) + "]",
                        "expected a string, got " + Describe(n[i]) + LineSuffix(n[i]));
    }
    out.push_back(n[i].Scalar());
  }
  return out;
}

double YamlReader::DoubleOr(const std::string& key, double fallback) {
  return Has(key) ? Double(key) : fallback;
}
int YamlReader::IntOr(const std::string& key, int fallback) {
  return Has(key) ? Int(key) : fallback;
}
std::string YamlReader::StringOr(const std::string& key, const std::string& fallback) {
  return Has(key) ? String(key) : fallback;
}
bool YamlReader::BoolOr(const std::string& key, bool fallback) {
  return Has(key) ? Bool(key) : fallback;
}

YamlReader YamlReader::Child(const std::string& key) {
  const YAML::Node n = Require(key);
  if (!n.IsMap()) {
    throw ConfigError(state_->file, FullKey(key),
                      "expected a mapping of keys, got " + Describe(n) + LineSuffix(n));
  }
  state_->read_leaf.erase(FullKey(key));
  state_->read_child.insert(FullKey(key));
  return YamlReader(state_, n, FullKey(key));
}

std::vector<YamlReader> YamlReader::ChildList(const std::string& key) {
  const YAML::Node n = Require(key);
  if (!n.IsSequence()) {
    throw ConfigError(state_->file, FullKey(key),
                      "expected a sequence of mappings, got " + Describe(n) + LineSuffix(n));
  }
  state_->read_leaf.erase(FullKey(key));
  state_->read_child.insert(FullKey(key));
  std::vector<YamlReader> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string p = FullKey(key) + "[" + std::to_string(i) + "]";
    if (!n[i].IsMap()) {
      throw ConfigError(state_->file, p,
                        "expected a mapping of keys, got " + Describe(n[i]) + LineSuffix(n[i]));
    }
    state_->read_child.insert(p);
    out.push_back(YamlReader(state_, n[i], p));
  }
  return out;
}

void YamlReader::CheckSubtree(const YAML::Node& node, const std::string& path) const {
  for (const auto& kv : node) {
    const std::string key = kv.first.Scalar();
    const std::string full = path.empty() ? key : path + "." + key;
    if (state_->read_leaf.count(full)) continue;
    if (!state_->read_child.count(full)) {
      throw ConfigError(state_->file, full, "unknown key" + LineSuffix(kv.first));
    }
    if (kv.second.IsMap()) {
      CheckSubtree(kv.second, full);
    } else if (kv.second.IsSequence()) {
      for (std::size_t i = 0; i < kv.second.size(); ++i) {
        CheckSubtree(kv.second[i], full + "[" + std::to_string(i) + "]");
      }
    }
  }
}

void YamlReader::Finish() const { CheckSubtree(node_, path_); }

}  // namespace landkit::common

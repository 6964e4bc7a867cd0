// The warm-start dataset file: writer, checked reader and the normalization statistics
// (format in dataset.h).
#include "toolkit/learn/dataset.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "toolkit/common/error.h"
#include "toolkit/common/text_file.h"

namespace landkit::learn {
namespace {

using common::ConfigError;
using common::InternalError;

constexpr std::size_t kPrefixBytes = 8 + 4 + 8;  // magic, version, header length

// --------------------------------------------------------------- little-endian encoding

void PutU64(std::string& out, std::uint64_t v) {
  for (int b = 0; b < 8; ++b) out.push_back(static_cast<char>((v >> (8 * b)) & 0xffu));
}
void PutU32(std::string& out, std::uint32_t v) {
  for (int b = 0; b < 4; ++b) out.push_back(static_cast<char>((v >> (8 * b)) & 0xffu));
}
void PutF64(std::string& out, double v) { PutU64(out, std::bit_cast<std::uint64_t>(v)); }

std::uint64_t GetU64(const char* p) {
  std::uint64_t v = 0;
  for (int b = 0; b < 8; ++b) v |= static_cast<std::uint64_t>(static_cast<unsigned char>(p[b])) << (8 * b);
  return v;
}
std::uint32_t GetU32(const char* p) {
  std::uint32_t v = 0;
  for (int b = 0; b < 4; ++b) v |= static_cast<std::uint32_t>(static_cast<unsigned char>(p[b])) << (8 * b);
  return v;
}
double GetF64(const char* p) { return std::bit_cast<double>(GetU64(p)); }

// Reads the consecutive float64 values of a block, checking that each is finite.
class BlockReader {
 public:
  BlockReader(const std::string& path, const std::string& bytes, std::size_t offset)
      : path_(path), bytes_(bytes), pos_(offset) {}
  std::int64_t Int() {
    const std::int64_t v = static_cast<std::int64_t>(GetU64(bytes_.data() + pos_));
    pos_ += 8;
    return v;
  }
  double Finite(const std::string& block, std::int64_t index) {
    const double v = GetF64(bytes_.data() + pos_);
    pos_ += 8;
    if (!std::isfinite(v))
      throw ConfigError(path_, block, "non-finite value at entry " + std::to_string(index));
    return v;
  }
  void Matrix(const std::string& block, Eigen::MatrixXd& m) {
    std::int64_t k = 0;
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      for (Eigen::Index j = 0; j < m.cols(); ++j) m(i, j) = Finite(block, k++);
  }
  void Vector(const std::string& block, Eigen::VectorXd& v, bool positive) {
    for (Eigen::Index i = 0; i < v.size(); ++i) {
      v(i) = Finite(block, i);
      if (positive && !(v(i) > 0.0))
        throw ConfigError(path_, block, "entry " + std::to_string(i) + " is " + std::to_string(v(i)) +
                                            ", a standard deviation must be positive");
    }
  }
  std::size_t pos() const { return pos_; }

 private:
  const std::string& path_;
  const std::string& bytes_;
  std::size_t pos_;
};

std::int64_t HeaderCount(const std::string& path, const nlohmann::json& header, const char* key) {
  const auto it = header.find(key);
  if (it == header.end()) throw ConfigError(path, std::string("header.") + key, "missing");
  if (!it->is_number_integer()) throw ConfigError(path, std::string("header.") + key, "not an integer");
  const std::int64_t v = it->get<std::int64_t>();
  // Bounded so that the size arithmetic below cannot overflow.
  if (v < 0 || v > (std::int64_t{1} << 31))
    throw ConfigError(path, std::string("header.") + key, "out of range: " + std::to_string(v));
  return v;
}

void CheckConsistent(const std::string& path, const WarmStartDataset& d) {
  const std::string where = "WriteWarmStartDataset " + path;
  if (!d.meta.is_object()) throw InternalError(where, "meta must be a JSON object");
  const Eigen::Index n = d.inputs.rows();
  if (d.outputs.rows() != n || static_cast<Eigen::Index>(d.ids.size()) != n)
    throw InternalError(where, "inputs, outputs and ids have " + std::to_string(n) + ", " +
                                   std::to_string(d.outputs.rows()) + " and " + std::to_string(d.ids.size()) +
                                   " rows");
  if (d.input_mean.size() != d.inputs.cols() || d.input_std.size() != d.inputs.cols() ||
      d.output_mean.size() != d.outputs.cols() || d.output_std.size() != d.outputs.cols())
    throw InternalError(where, "statistics sizes do not match the columns (call ComputeStatistics)");
  if (!d.inputs.allFinite() || !d.outputs.allFinite() || !d.input_mean.allFinite() ||
      !d.input_std.allFinite() || !d.output_mean.allFinite() || !d.output_std.allFinite())
    throw InternalError(where, "non-finite value");
  if ((d.input_std.array() <= 0.0).any() || (d.output_std.array() <= 0.0).any())
    throw InternalError(where, "a standard deviation is not positive");
  for (const auto& [meta_key, count] :
       {std::pair<const char*, Eigen::Index>{"num_inputs", d.inputs.cols()}, {"num_outputs", d.outputs.cols()}}) {
    const auto it = d.meta.find(meta_key);
    if (it != d.meta.end() && !(it->is_number_integer() && it->get<std::int64_t>() == count))
      throw InternalError(where, std::string("meta.") + meta_key + " is " + it->dump() + ", the data has " +
                                     std::to_string(count) + " columns");
  }
}

}  // namespace

void ColumnStatistics(const Eigen::MatrixXd& m, Eigen::VectorXd& mean, Eigen::VectorXd& std) {
  const Eigen::Index n = m.rows();
  mean = Eigen::VectorXd::Zero(m.cols());
  std = Eigen::VectorXd::Ones(m.cols());
  if (n == 0) return;
  mean = m.colwise().mean().transpose();
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    const double var = (m.col(j).array() - mean(j)).square().sum() / static_cast<double>(n);
    const double s = std::sqrt(var);
    std(j) = s < kStdFloor ? 1.0 : s;
  }
}

void ComputeStatistics(WarmStartDataset& data) {
  ColumnStatistics(data.inputs, data.input_mean, data.input_std);
  ColumnStatistics(data.outputs, data.output_mean, data.output_std);
}

void WriteWarmStartDataset(const std::string& path, const WarmStartDataset& d) {
  CheckConsistent(path, d);
  const Eigen::Index n = d.inputs.rows(), n_in = d.inputs.cols(), n_out = d.outputs.cols();
  const nlohmann::json header = {{"meta", d.meta}, {"n", n}, {"n_in", n_in}, {"n_out", n_out}};
  const std::string header_text = header.dump();

  std::string bytes;
  bytes.reserve(kPrefixBytes + header_text.size() +
                8 * static_cast<std::size_t>(n + n * n_in + n * n_out + 2 * n_in + 2 * n_out));
  bytes.append(kWarmStartDatasetMagic, sizeof(kWarmStartDatasetMagic));
  PutU32(bytes, kWarmStartDatasetVersion);
  PutU64(bytes, header_text.size());
  bytes += header_text;
  for (const std::int64_t id : d.ids) PutU64(bytes, static_cast<std::uint64_t>(id));
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n_in; ++j) PutF64(bytes, d.inputs(i, j));
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n_out; ++j) PutF64(bytes, d.outputs(i, j));
  for (const Eigen::VectorXd* v : {&d.input_mean, &d.input_std, &d.output_mean, &d.output_std})
    for (Eigen::Index j = 0; j < v->size(); ++j) PutF64(bytes, (*v)(j));

  const std::filesystem::path tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw ConfigError(path + ": cannot open '" + tmp.string() + "' for writing");
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) throw ConfigError(path + ": write error");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw ConfigError(path + ": cannot rename '" + tmp.string() + "' over it: " + ec.message());
}

WarmStartDataset ReadWarmStartDataset(const std::string& path) {
  const std::string bytes = common::ReadText(path);
  if (bytes.size() < kPrefixBytes)
    throw ConfigError(path + ": not a landkit warm-start dataset (file of " + std::to_string(bytes.size()) +
                      " bytes is shorter than the " + std::to_string(kPrefixBytes) + "-byte prefix)");
  if (std::memcmp(bytes.data(), kWarmStartDatasetMagic, sizeof(kWarmStartDatasetMagic)) != 0)
    throw ConfigError(path + ": not a landkit warm-start dataset (bad magic)");
  const std::uint32_t version = GetU32(bytes.data() + 8);
  if (version != kWarmStartDatasetVersion)
    throw ConfigError(path + ": dataset format version " + std::to_string(version) + ", this build reads " +
                      std::to_string(kWarmStartDatasetVersion));
  const std::uint64_t header_len = GetU64(bytes.data() + 12);
  if (header_len > bytes.size() - kPrefixBytes)
    throw ConfigError(path + ": truncated: the header of " + std::to_string(header_len) + " bytes ends past the " +
                      std::to_string(bytes.size()) + "-byte file");
  nlohmann::json header;
  try {
    header = nlohmann::json::parse(bytes.begin() + kPrefixBytes,
                                   bytes.begin() + static_cast<std::ptrdiff_t>(kPrefixBytes + header_len));
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(path + ": malformed JSON header: " + e.what());
  }
  if (!header.is_object()) throw ConfigError(path + ": the JSON header is not an object");
  const std::int64_t n = HeaderCount(path, header, "n");
  const std::int64_t n_in = HeaderCount(path, header, "n_in");
  const std::int64_t n_out = HeaderCount(path, header, "n_out");
  if (!header.contains("meta") || !header["meta"].is_object())
    throw ConfigError(path, "header.meta", "missing or not an object");
  // A plan-vector meta states the sizes too: they must agree with the blocks.
  for (const auto& [meta_key, count] :
       {std::pair<const char*, std::int64_t>{"num_inputs", n_in}, {"num_outputs", n_out}}) {
    const auto it = header["meta"].find(meta_key);
    if (it != header["meta"].end() && !(it->is_number_integer() && it->get<std::int64_t>() == count))
      throw ConfigError(path, std::string("header.meta.") + meta_key,
                        it->dump() + " differs from the blocks' " + std::to_string(count));
  }

  const std::uint64_t values = static_cast<std::uint64_t>(n + n * n_in + n * n_out + 2 * n_in + 2 * n_out);
  const std::uint64_t expected = kPrefixBytes + header_len + 8 * values;
  if (bytes.size() != expected)
    throw ConfigError(path + ": " + (bytes.size() < expected ? "truncated" : "extra bytes") + ": " +
                      std::to_string(bytes.size()) + " bytes, n = " + std::to_string(n) + ", n_in = " +
                      std::to_string(n_in) + ", n_out = " + std::to_string(n_out) + " need " +
                      std::to_string(expected));

  WarmStartDataset d;
  d.meta = std::move(header["meta"]);
  BlockReader r(path, bytes, kPrefixBytes + header_len);
  d.ids.resize(static_cast<std::size_t>(n));
  for (std::int64_t& id : d.ids) id = r.Int();
  d.inputs.resize(n, n_in);
  d.outputs.resize(n, n_out);
  d.input_mean.resize(n_in);
  d.input_std.resize(n_in);
  d.output_mean.resize(n_out);
  d.output_std.resize(n_out);
  r.Matrix("inputs", d.inputs);
  r.Matrix("outputs", d.outputs);
  r.Vector("input_mean", d.input_mean, false);
  r.Vector("input_std", d.input_std, true);
  r.Vector("output_mean", d.output_mean, false);
  r.Vector("output_std", d.output_std, true);
  if (r.pos() != bytes.size()) throw InternalError("ReadWarmStartDataset " + path, "block sizes do not add up");
  return d;
}

}  // namespace landkit::learn

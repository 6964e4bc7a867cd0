// The weights-file writer (mlp_export.h; the format is documented in
// solvers/planning/warmstart/mlp.h).
#include "toolkit/learn/mlp_export.h"

#include <bit>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "toolkit/common/error.h"

namespace landkit::learn {
namespace {

void PutLe(std::string& out, std::uint64_t v, int width) {
  for (int k = 0; k < width; ++k, v >>= 8) out.push_back(static_cast<char>(v & 0xff));
}

std::uint64_t Fnv1a64(const std::string& bytes, std::size_t from) {
  std::uint64_t h = 14695981039346656037ull;
  for (std::size_t i = from; i < bytes.size(); ++i) {
    h ^= static_cast<unsigned char>(bytes[i]);
    h *= 1099511628211ull;
  }
  return h;
}

std::string Hex16(std::uint64_t v) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string s(16, '0');
  for (int i = 15; i >= 0; --i, v >>= 4) s[static_cast<std::size_t>(i)] = kDigits[v & 0xf];
  return s;
}

void Require(bool ok, const std::string& what) {
  if (!ok) throw common::InternalError("EncodeMlpFile", what);
}

void CheckStats(const std::vector<double>& v, int n, const char* name, bool is_std) {
  Require(v.size() == static_cast<std::size_t>(n),
          std::string(name) + " has " + std::to_string(v.size()) + " entries, needs " +
              std::to_string(n));
  for (const double x : v) {
    Require(std::isfinite(x) && (!is_std || x > 0.0), std::string(name) + " has a value that is " +
                                                          (is_std ? "not finite and > 0" : "not finite"));
  }
}

}  // namespace

std::string EncodeMlpFile(const MlpWeights& net) {
  const std::size_t num_layers = net.sizes.size();
  Require(num_layers >= 2, "needs at least an input and an output size");
  for (const int s : net.sizes) Require(s >= 1, "a layer size < 1");
  Require(net.activation == "tanh" || net.activation == "relu",
          "activation '" + net.activation + "' is not tanh or relu");
  Require(net.meta.is_object(), "meta is not a JSON object");
  Require(net.weight.size() == num_layers - 1 && net.bias.size() == num_layers - 1,
          "needs one weight matrix and one bias per layer");
  const int n_in = net.sizes.front(), n_out = net.sizes.back();
  CheckStats(net.input_mean, n_in, "input_mean", false);
  CheckStats(net.input_std, n_in, "input_std", true);
  CheckStats(net.output_mean, n_out, "output_mean", false);
  CheckStats(net.output_std, n_out, "output_std", true);

  std::string payload;
  for (const std::vector<double>* v :
       {&net.input_mean, &net.input_std, &net.output_mean, &net.output_std}) {
    for (const double x : *v) PutLe(payload, std::bit_cast<std::uint64_t>(x), 8);
  }
  for (std::size_t l = 1; l < num_layers; ++l) {
    const std::size_t in = static_cast<std::size_t>(net.sizes[l - 1]);
    const std::size_t out = static_cast<std::size_t>(net.sizes[l]);
    const std::vector<float>& w = net.weight[l - 1];
    const std::vector<float>& b = net.bias[l - 1];
    Require(w.size() == in * out && b.size() == out,
            "layer " + std::to_string(l) + ": weight/bias sizes do not match the layer sizes");
    for (const float x : w) {
      Require(std::isfinite(x), "layer " + std::to_string(l) + ": a weight is not finite");
      PutLe(payload, std::bit_cast<std::uint32_t>(x), 4);
    }
    for (const float x : b) {
      Require(std::isfinite(x), "layer " + std::to_string(l) + ": a bias is not finite");
      PutLe(payload, std::bit_cast<std::uint32_t>(x), 4);
    }
  }

  nlohmann::json header;
  header["format"] = "landkit-mlp";
  header["layers"] = net.sizes;
  header["activation"] = net.activation;
  header["payload_fnv1a64"] = Hex16(Fnv1a64(payload, 0));
  header["meta"] = net.meta;
  const std::string header_text = header.dump();

  std::string bytes(kMlpFileMagic, sizeof(kMlpFileMagic));
  PutLe(bytes, kMlpFileVersion, 4);
  PutLe(bytes, header_text.size(), 8);
  bytes += header_text;
  bytes += payload;
  return bytes;
}

void WriteMlpFile(const std::string& path, const MlpWeights& net) {
  const std::string bytes = EncodeMlpFile(net);
  const std::filesystem::path tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw common::ConfigError(path, "write", "cannot open '" + tmp.string() + "'");
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) throw common::ConfigError(path, "write", "write error");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    throw common::ConfigError(path, "write", "cannot rename '" + tmp.string() + "' over it: " +
                                                 ec.message());
  }
}

}  // namespace landkit::learn

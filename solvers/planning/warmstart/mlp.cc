// The warm-start network without LibTorch: weights-file reader and Eigen-free forward pass
// (mlp.h documents the format and the arithmetic).
#include "solvers/planning/warmstart/mlp.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <string_view>

#include <Eigen/Core>

#include "toolkit/common/error.h"
#include "toolkit/common/text_file.h"

namespace landkit::solvers {
namespace {

// The dense layers work on "panels": the outputs in blocks of kBlock, each block's weights
// stored input by input (n_in x kBlock floats, contiguous), the last block padded with zero
// weights and biases. A block's kBlock sums then stay in registers while its panel streams
// through once. 64 measured faster than 32 and 128 (3.3 us against 3.9 and 5.3 for
// 9-128-128-972 on the development machine's AVX-512 path).
constexpr int kBlock = 64;

int Padded(int n) { return (n + kBlock - 1) / kBlock * kBlock; }

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define LANDKIT_MLP_X86 1
// AVX-512 (x86-64-v4): 4 vectors of 16 floats hold a block's sums.
using V16f = float __attribute__((vector_size(64)));

__attribute__((target("arch=x86-64-v4"))) void DenseLayerAvx512(const float* __restrict panels,
                                                           const float* __restrict bias,
                                                           const float* __restrict x, int n_in,
                                                           int n_out_padded, float* __restrict y) {
  constexpr int kVectors = kBlock / 16;
  for (int i0 = 0; i0 < n_out_padded; i0 += kBlock) {
    V16f acc[kVectors];
    for (int q = 0; q < kVectors; ++q) std::memcpy(&acc[q], bias + i0 + 16 * q, sizeof(V16f));
    const float* panel = panels + static_cast<std::size_t>(i0) * static_cast<std::size_t>(n_in);
    for (int j = 0; j < n_in; ++j) {
      const float xj = x[j];
      const float* w = panel + static_cast<std::size_t>(j) * kBlock;
      for (int q = 0; q < kVectors; ++q) {
        V16f wq;
        std::memcpy(&wq, w + 16 * q, sizeof(V16f));
        acc[q] += wq * xj;
      }
    }
    for (int q = 0; q < kVectors; ++q) std::memcpy(y + i0 + 16 * q, &acc[q], sizeof(V16f));
  }
}
#if defined(__SANITIZE_THREAD__)
// No clones under ThreadSanitizer: target_clones dispatches through an ifunc resolver, which
// runs during relocation, before the TSan runtime is initialized, and crashes the program.
#define LANDKIT_MLP_FALLBACK_CLONES
#else
#define LANDKIT_MLP_FALLBACK_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#endif
#else
#define LANDKIT_MLP_X86 0
#define LANDKIT_MLP_FALLBACK_CLONES
#endif

// Any CPU: the same sums with plain loops the compiler vectorizes (AVX2 + FMA or baseline
// copies on x86-64).
LANDKIT_MLP_FALLBACK_CLONES
void DenseLayerPortable(const float* __restrict panels, const float* __restrict bias,
                        const float* __restrict x, int n_in, int n_out_padded, float* __restrict y) {
  for (int i0 = 0; i0 < n_out_padded; i0 += kBlock) {
    float* __restrict acc = y + i0;
    for (int k = 0; k < kBlock; ++k) acc[k] = bias[i0 + k];
    const float* panel = panels + static_cast<std::size_t>(i0) * static_cast<std::size_t>(n_in);
    for (int j = 0; j < n_in; ++j) {
      const float xj = x[j];
      const float* w = panel + static_cast<std::size_t>(j) * kBlock;
      for (int k = 0; k < kBlock; ++k) acc[k] += w[k] * xj;
    }
  }
}

bool HaveAvx512() {
#if LANDKIT_MLP_X86
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
         __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq") &&
         __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
  return false;
#endif
}

void DenseLayer(bool avx512, const float* panels, const float* bias, const float* x, int n_in,
                int n_out_padded, float* y) {
#if LANDKIT_MLP_X86
  if (avx512) {
    DenseLayerAvx512(panels, bias, x, n_in, n_out_padded, y);
    return;
  }
#endif
  (void)avx512;
  DenseLayerPortable(panels, bias, x, n_in, n_out_padded, y);
}

void Activate(MlpActivation activation, float* h, int n) {
  Eigen::Map<Eigen::ArrayXf> a(h, n);
  if (activation == MlpActivation::kRelu) {
    a = a.max(0.0f);
  } else {
    a = a.tanh();  // Eigen's vectorized float tanh (a rational approximation, float accuracy)
  }
}

// FNV-1a, 64 bit: the payload hash of the header (detects a corrupted file).
std::uint64_t Fnv1a64(std::string_view bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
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

// Little-endian reads from a byte string at a running offset (the caller checked the length).
std::uint64_t ReadLe(std::string_view bytes, std::size_t at, int width) {
  std::uint64_t v = 0;
  for (int k = width - 1; k >= 0; --k) {
    v = (v << 8) | static_cast<unsigned char>(bytes[at + static_cast<std::size_t>(k)]);
  }
  return v;
}

class PayloadReader {
 public:
  explicit PayloadReader(std::string_view payload) : bytes_(payload) {}
  double Double() {
    const double v = std::bit_cast<double>(ReadLe(bytes_, at_, 8));
    at_ += 8;
    return v;
  }
  float Float() {
    const float v = std::bit_cast<float>(static_cast<std::uint32_t>(ReadLe(bytes_, at_, 4)));
    at_ += 4;
    return v;
  }

 private:
  std::string_view bytes_;
  std::size_t at_ = 0;
};

constexpr std::size_t kFixedBytes = 20;  // magic + version + header length

}  // namespace

const char* MlpActivationName(MlpActivation activation) {
  return common::EnumName(kMlpActivationNames, activation);
}

Mlp Mlp::Load(const std::string& path) {
  const std::string file = common::ReadText(path);
  const std::string_view bytes(file);
  auto fail = [&path](const std::string& key, const std::string& what) {
    return common::ConfigError(path, key, what);
  };
  if (bytes.size() < kFixedBytes) {
    if (bytes.size() >= 8 && std::memcmp(bytes.data(), kMlpMagic, 8) != 0) {
      throw fail("magic", "not a landkit MLP weights file");
    }
    throw fail("file", "truncated: " + std::to_string(bytes.size()) + " bytes, the fixed part alone has " +
                           std::to_string(kFixedBytes));
  }
  if (std::memcmp(bytes.data(), kMlpMagic, 8) != 0) {
    throw fail("magic", "not a landkit MLP weights file (bad magic)");
  }
  const std::uint64_t version = ReadLe(bytes, 8, 4);
  if (version != kMlpFormatVersion) {
    throw fail("version", "format version " + std::to_string(version) + ", this build reads " +
                              std::to_string(kMlpFormatVersion));
  }
  const std::uint64_t header_bytes = ReadLe(bytes, 12, 8);
  if (header_bytes > bytes.size() - kFixedBytes) {
    throw fail("header", "truncated: the header needs " + std::to_string(header_bytes) +
                             " bytes, the file has " + std::to_string(bytes.size() - kFixedBytes) +
                             " after the fixed part");
  }
  const nlohmann::json header =
      nlohmann::json::parse(bytes.substr(kFixedBytes, header_bytes), nullptr, false);
  if (header.is_discarded() || !header.is_object()) {
    throw fail("header", "is not a JSON object");
  }
  auto field = [&](const char* key) -> const nlohmann::json& {
    if (!header.contains(key)) throw fail(std::string("header.") + key, "missing");
    return header.at(key);
  };
  if (field("format") != "landkit-mlp") throw fail("header.format", "is not \"landkit-mlp\"");

  Mlp net;
  const nlohmann::json& layers = field("layers");
  if (!layers.is_array() || layers.size() < 2 || layers.size() > 64) {
    throw fail("header.layers", "must be an array of 2 to 64 layer sizes");
  }
  for (std::size_t l = 0; l < layers.size(); ++l) {
    const bool last = l + 1 == layers.size();
    const std::int64_t limit = last ? kMlpMaxOutputs : kMlpMaxWidth;
    if (!layers[l].is_number_integer() || layers[l].get<std::int64_t>() < 1 ||
        layers[l].get<std::int64_t>() > limit) {
      throw fail("header.layers[" + std::to_string(l) + "]",
                 "must be an integer in [1, " + std::to_string(limit) + "]");
    }
    net.sizes_.push_back(static_cast<int>(layers[l].get<std::int64_t>()));
  }
  const nlohmann::json& activation = field("activation");
  const std::optional<MlpActivation> act =
      activation.is_string()
          ? common::FindEnum(kMlpActivationNames, activation.get<std::string>(), "activation")
          : std::nullopt;
  if (!act) {
    throw fail("header.activation",
               "must be one of " + common::EnumNameList(kMlpActivationNames));
  }
  net.activation_ = *act;
  const nlohmann::json& hash = field("payload_fnv1a64");
  if (!hash.is_string()) throw fail("header.payload_fnv1a64", "must be a string");
  net.meta_ = field("meta");
  if (!net.meta_.is_object()) throw fail("header.meta", "must be a JSON object");
  for (const auto& [key, size] : {std::pair{"num_inputs", net.NumInputs()},
                                  std::pair{"num_outputs", net.NumOutputs()}}) {
    if (net.meta_.contains(key) &&
        (!net.meta_[key].is_number_integer() || net.meta_[key].get<std::int64_t>() != size)) {
      throw fail(std::string("header.meta.") + key,
                 "differs from the layer sizes (" + std::to_string(size) + ")");
    }
  }

  const int n_in = net.NumInputs(), n_out = net.NumOutputs();
  std::uint64_t payload_bytes = 8ull * (2ull * static_cast<std::uint64_t>(n_in) + 2ull * n_out);
  for (std::size_t l = 1; l < net.sizes_.size(); ++l) {
    const std::uint64_t in = static_cast<std::uint64_t>(net.sizes_[l - 1]);
    const std::uint64_t out = static_cast<std::uint64_t>(net.sizes_[l]);
    payload_bytes += 4ull * (out * in + out);
  }
  const std::uint64_t have = bytes.size() - kFixedBytes - header_bytes;
  if (have < payload_bytes) {
    throw fail("payload", "truncated: layers " + layers.dump() + " need " +
                              std::to_string(payload_bytes) + " bytes of weights, the file has " +
                              std::to_string(have));
  }
  if (have > payload_bytes) {
    throw fail("payload", std::to_string(have - payload_bytes) +
                              " bytes after the weights of layers " + layers.dump() +
                              " (sizes inconsistent)");
  }
  const std::string_view payload = bytes.substr(kFixedBytes + header_bytes);
  if (Hex16(Fnv1a64(payload)) != hash.get<std::string>()) {
    throw fail("payload", "corrupted: its FNV-1a hash " + Hex16(Fnv1a64(payload)) +
                              " differs from the header's " + hash.get<std::string>());
  }

  PayloadReader r(payload);
  auto read_stats = [&](int n, std::vector<double>& v, const char* name, bool is_std) {
    v.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      v[static_cast<std::size_t>(i)] = r.Double();
      const double x = v[static_cast<std::size_t>(i)];
      if (!std::isfinite(x) || (is_std && !(x > 0.0))) {
        throw fail(std::string(name) + "[" + std::to_string(i) + "]",
                   is_std ? "must be finite and > 0" : "must be finite");
      }
    }
  };
  read_stats(n_in, net.in_mean_, "in_mean", false);
  read_stats(n_in, net.in_std_, "in_std", true);
  read_stats(n_out, net.out_mean_, "out_mean", false);
  read_stats(n_out, net.out_std_, "out_std", true);
  for (std::size_t l = 1; l < net.sizes_.size(); ++l) {
    Layer layer;
    layer.in = net.sizes_[l - 1];
    layer.out = net.sizes_[l];
    layer.out_padded = Padded(layer.out);
    const std::size_t in = static_cast<std::size_t>(layer.in), out = static_cast<std::size_t>(layer.out);
    layer.weight.assign(in * static_cast<std::size_t>(layer.out_padded), 0.0f);
    for (std::size_t row = 0; row < out; ++row) {
      for (std::size_t col = 0; col < in; ++col) {
        const float w = r.Float();
        if (!std::isfinite(w)) {
          throw fail("layer " + std::to_string(l) + " weight[" + std::to_string(row) + "][" +
                         std::to_string(col) + "]",
                     "is not finite");
        }
        // file row-major -> the panel of row's block, input col, lane row % kBlock
        const std::size_t block = row / kBlock;
        layer.weight[block * kBlock * in + col * kBlock + row % kBlock] = w;
      }
    }
    layer.bias.assign(static_cast<std::size_t>(layer.out_padded), 0.0f);
    for (std::size_t row = 0; row < out; ++row) {
      layer.bias[row] = r.Float();
      if (!std::isfinite(layer.bias[row])) {
        throw fail("layer " + std::to_string(l) + " bias[" + std::to_string(row) + "]",
                   "is not finite");
      }
    }
    net.layers_.push_back(std::move(layer));
  }
  net.avx512_ = HaveAvx512();
  return net;
}

void Mlp::Predict(std::span<const double> z, std::span<double> y) const {
  if (z.size() != static_cast<std::size_t>(NumInputs()) ||
      y.size() != static_cast<std::size_t>(NumOutputs())) {
    throw common::InternalError("Mlp::Predict",
                                "z has " + std::to_string(z.size()) + " entries, y " +
                                    std::to_string(y.size()) + "; the network maps " +
                                    std::to_string(NumInputs()) + " -> " +
                                    std::to_string(NumOutputs()));
  }
  // All scratch on the stack (thread-safe): kMlpMaxWidth and kMlpMaxOutputs are multiples of
  // kBlock, so the padded layers fit.
  static_assert(kMlpMaxWidth % kBlock == 0 && kMlpMaxOutputs % kBlock == 0);
  alignas(64) float buffer_a[kMlpMaxWidth];
  alignas(64) float buffer_b[kMlpMaxWidth];
  alignas(64) float result[kMlpMaxOutputs];
  float* current = buffer_a;
  float* next = buffer_b;
  for (int i = 0; i < NumInputs(); ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    current[i] = static_cast<float>((z[k] - in_mean_[k]) / in_std_[k]);
  }
  const std::size_t last = layers_.size() - 1;
  for (std::size_t l = 0; l < last; ++l) {
    const Layer& layer = layers_[l];
    DenseLayer(avx512_, layer.weight.data(), layer.bias.data(), current, layer.in,
               layer.out_padded, next);
    Activate(activation_, next, layer.out);
    std::swap(current, next);
  }
  const Layer& out = layers_[last];
  DenseLayer(avx512_, out.weight.data(), out.bias.data(), current, out.in, out.out_padded, result);
  for (std::size_t i = 0; i < y.size(); ++i) {
    y[i] = static_cast<double>(result[i]) * out_std_[i] + out_mean_[i];
  }
}

}  // namespace landkit::solvers

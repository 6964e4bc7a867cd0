// solvers::Mlp (solvers/planning/warmstart/mlp.h): a file written by the independent writer
// (toolkit/learn/mlp_export.h) loads with its sizes, activation and meta; Predict equals a
// naive float64 forward pass of the same weights; every kind of bad file is a ConfigError
// naming the file; Predict is safe to call from several threads at once.
#include "solvers/planning/warmstart/mlp.h"

#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "tests/common/enum_spelling_check.h"
#include "tests/solvers/planning/warmstart/mlp_test_net.h"
#include "toolkit/common/csv_writer.h"
#include "toolkit/common/error.h"
#include "toolkit/learn/mlp_export.h"

namespace landkit::solvers {
namespace {

namespace fs = std::filesystem;

class MlpFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("landkit_mlp_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string WriteBytes(const std::string& name, const std::string& bytes) {
    const fs::path p = dir_ / name;
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return p.string();
  }

  // Load must throw a ConfigError whose message names the file and contains `needle`.
  void ExpectRefused(const std::string& bytes, const std::string& needle) {
    const std::string path = WriteBytes("bad.mlp", bytes);
    try {
      Mlp::Load(path);
      ADD_FAILURE() << "loaded a bad file, expected an error containing '" << needle << "'";
    } catch (const common::ConfigError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path), std::string::npos) << what;
      EXPECT_NE(what.find(needle), std::string::npos) << what;
    }
  }

  fs::path dir_;
};

// Splits a valid file into its header JSON and payload, and puts them back together with a
// recomputed payload hash (so that a test can change a value the hash would otherwise catch).
struct FileParts {
  nlohmann::json header;
  std::string payload;
};
std::uint64_t ReadLe(const std::string& b, std::size_t at, int width) {
  std::uint64_t v = 0;
  for (int k = width - 1; k >= 0; --k) v = (v << 8) | static_cast<unsigned char>(b[at + static_cast<std::size_t>(k)]);
  return v;
}
FileParts Split(const std::string& bytes) {
  const std::size_t h = static_cast<std::size_t>(ReadLe(bytes, 12, 8));
  return {nlohmann::json::parse(bytes.substr(20, h)), bytes.substr(20 + h)};
}
std::string Assemble(nlohmann::json header, const std::string& payload, bool rehash = true) {
  if (rehash) {
    std::uint64_t hash = 14695981039346656037ull;
    for (const char c : payload) {
      hash ^= static_cast<unsigned char>(c);
      hash *= 1099511628211ull;
    }
    char hex[17];
    std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(hash));
    header["payload_fnv1a64"] = hex;
  }
  const std::string text = header.dump();
  std::string out(kMlpMagic, 8);
  for (int k = 0; k < 4; ++k) out.push_back(static_cast<char>((kMlpFormatVersion >> (8 * k)) & 0xff));
  for (int k = 0; k < 8; ++k) out.push_back(static_cast<char>((text.size() >> (8 * k)) & 0xff));
  return out + text + payload;
}

TEST(MlpActivation, Spellings) {
  landkit::testing::ExpectCompleteSpellings(kMlpActivationNames,
                                            {MlpActivation::kTanh, MlpActivation::kRelu});
}

TEST(MlpFormat, WriterAndReaderAgreeOnMagicAndVersion) {
  EXPECT_EQ(std::string(kMlpMagic, 8), std::string(learn::kMlpFileMagic, 8));
  EXPECT_EQ(kMlpFormatVersion, learn::kMlpFileVersion);
}

TEST_F(MlpFileTest, PredictEqualsTheReferenceForwardPass) {
  struct Case {
    std::vector<int> sizes;
    const char* activation;
  };
  const Case cases[] = {{{9, 128, 128, 972}, "tanh"}, {{9, 128, 128, 972}, "relu"},
                        {{3, 7, 5}, "tanh"},          {{1, 1}, "relu"},
                        {{9, 33, 17, 6, 45}, "tanh"}};  // odd widths: the kernel's remainders
  std::uint64_t seed = 11;
  for (const Case& c : cases) {
    const learn::MlpWeights w = landkit::testing::MakeRandomMlpWeights(c.sizes, c.activation, seed++);
    const std::string path = (dir_ / "net.mlp").string();
    learn::WriteMlpFile(path, w);
    const Mlp net = Mlp::Load(path);
    EXPECT_EQ(net.NumInputs(), c.sizes.front());
    EXPECT_EQ(net.NumOutputs(), c.sizes.back());
    EXPECT_EQ(net.LayerSizes(), c.sizes);
    EXPECT_STREQ(MlpActivationName(net.Activation()), c.activation);
    EXPECT_EQ(net.Meta(), w.meta);
    std::mt19937_64 rng(seed);
    std::vector<double> y(static_cast<std::size_t>(net.NumOutputs()));
    double worst = 0.0;  // in normalized output units
    for (int trial = 0; trial < 20; ++trial) {
      const std::vector<double> z = landkit::testing::RandomInput(w, rng);
      net.Predict(z, y);
      const std::vector<double> ref = landkit::testing::ReferenceForward(w, z);
      for (std::size_t i = 0; i < y.size(); ++i) {
        worst = std::max(worst, std::abs(y[i] - ref[i]) / w.output_std[i]);
      }
    }
    // float32 sums and tanh against the float64 oracle: a few float32 roundings of O(1) values
    // (a wrong index or a missed input would be an O(0.1) error).
    EXPECT_LT(worst, 2e-6) << c.activation << " " << c.sizes.size() << " layers";
    RecordProperty("max_error_" + std::to_string(seed), common::FormatDouble(worst));
  }
}

TEST_F(MlpFileTest, PredictChecksTheSpanSizes) {
  const learn::MlpWeights w = landkit::testing::MakeRandomMlpWeights({4, 8, 3}, "tanh", 1);
  const std::string path = (dir_ / "net.mlp").string();
  learn::WriteMlpFile(path, w);
  const Mlp net = Mlp::Load(path);
  std::vector<double> z(4), y(3), short_z(3), long_y(4);
  EXPECT_NO_THROW(net.Predict(z, y));
  EXPECT_THROW(net.Predict(short_z, y), common::InternalError);
  EXPECT_THROW(net.Predict(z, long_y), common::InternalError);
}

TEST_F(MlpFileTest, ConcurrentPredictionsEqualSerialOnes) {
  const learn::MlpWeights w = landkit::testing::MakeRandomMlpWeights({9, 64, 64, 100}, "tanh", 5);
  const std::string path = (dir_ / "net.mlp").string();
  learn::WriteMlpFile(path, w);
  const Mlp net = Mlp::Load(path);
  std::mt19937_64 rng(3);
  std::vector<std::vector<double>> inputs, serial;
  for (int k = 0; k < 64; ++k) {
    inputs.push_back(landkit::testing::RandomInput(w, rng));
    serial.emplace_back(100);
    net.Predict(inputs.back(), serial.back());
  }
  std::vector<std::vector<std::vector<double>>> parallel(4, std::vector<std::vector<double>>(64, std::vector<double>(100)));
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int rep = 0; rep < 20; ++rep)
        for (int k = 0; k < 64; ++k) net.Predict(inputs[static_cast<std::size_t>(k)], parallel[static_cast<std::size_t>(t)][static_cast<std::size_t>(k)]);
    });
  }
  for (std::thread& th : threads) th.join();
  for (int t = 0; t < 4; ++t)
    for (int k = 0; k < 64; ++k) EXPECT_EQ(parallel[static_cast<std::size_t>(t)][static_cast<std::size_t>(k)], serial[static_cast<std::size_t>(k)]);
}

TEST_F(MlpFileTest, RefusesBadFiles) {
  const learn::MlpWeights w = landkit::testing::MakeRandomMlpWeights({9, 16, 12, 30}, "tanh", 7);
  const std::string good = learn::EncodeMlpFile(w);
  ASSERT_NO_THROW(Mlp::Load(WriteBytes("good.mlp", good)));

  // Missing file, empty file, other magic, other version.
  EXPECT_THROW(Mlp::Load((dir_ / "missing.mlp").string()), common::ConfigError);
  ExpectRefused("", "truncated");
  std::string bad = good;
  bad[0] = 'X';
  ExpectRefused(bad, "magic");
  ExpectRefused(std::string("LKDSET\x01\0", 8) + good.substr(8), "magic");  // a dataset file
  bad = good;
  bad[8] = 2;
  ExpectRefused(bad, "version");

  // Truncated anywhere: in the fixed part, the header, the payload, one byte short. Extra bytes.
  const FileParts parts = Split(good);
  const std::size_t header_end = good.size() - parts.payload.size();
  for (const std::size_t keep : {std::size_t{10}, std::size_t{19}, std::size_t{25}, header_end - 1,
                                 header_end, header_end + 100, good.size() - 1}) {
    ExpectRefused(good.substr(0, keep), "truncated");
  }
  ExpectRefused(good + '\0', "bytes after the weights");

  // Corrupted: a flipped bit in the weights (the hash), garbage in the header.
  bad = good;
  bad[good.size() - 50] ^= 0x10;
  ExpectRefused(bad, "corrupted");
  bad = good;
  bad[22] = '#';
  ExpectRefused(bad, "header");

  // A consistent file (hash recomputed) with wrong content.
  auto with = [&](const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json h = parts.header;
    edit(h);
    return Assemble(h, parts.payload);
  };
  ExpectRefused(with([](nlohmann::json& h) {
                  h["layers"] = {9, 16, 12, 31};
                  h["meta"]["num_outputs"] = 31;
                }),
                "truncated");
  ExpectRefused(with([](nlohmann::json& h) { h["layers"] = {9, 16, 30}; }), "bytes after the weights");
  ExpectRefused(with([](nlohmann::json& h) { h["layers"] = {9, 0, 30}; }), "layers[1]");
  ExpectRefused(with([](nlohmann::json& h) { h["layers"] = {9, 2000, 30}; }), "layers[1]");
  ExpectRefused(with([](nlohmann::json& h) {
                  h["layers"] = {9, 16, 5000};
                  h["meta"]["num_outputs"] = 5000;
                }),
                "layers[2]");
  ExpectRefused(with([](nlohmann::json& h) { h["layers"] = {9}; }), "layers");
  ExpectRefused(with([](nlohmann::json& h) { h["layers"] = "9,16"; }), "layers");
  ExpectRefused(with([](nlohmann::json& h) { h.erase("layers"); }), "header.layers");
  ExpectRefused(with([](nlohmann::json& h) { h["activation"] = "sigmoid"; }), "activation");
  ExpectRefused(with([](nlohmann::json& h) { h["format"] = "other"; }), "format");
  ExpectRefused(with([](nlohmann::json& h) { h["meta"] = 3; }), "meta");
  ExpectRefused(with([](nlohmann::json& h) { h["meta"]["num_outputs"] = 972; }), "num_outputs");
  ExpectRefused(Assemble(parts.header, parts.payload, false).substr(0, 8) + "x", "truncated");

  // Non-finite values and a zero std, with a valid hash.
  auto patch = [&](std::size_t at, const std::string& value) {
    std::string p = parts.payload;
    p.replace(at, value.size(), value);
    return Assemble(parts.header, p);
  };
  auto f64 = [](double v) {
    std::string s(8, '\0');
    const std::uint64_t b = std::bit_cast<std::uint64_t>(v);
    for (int k = 0; k < 8; ++k) s[static_cast<std::size_t>(k)] = static_cast<char>((b >> (8 * k)) & 0xff);
    return s;
  };
  auto f32 = [](float v) {
    std::string s(4, '\0');
    const std::uint32_t b = std::bit_cast<std::uint32_t>(v);
    for (int k = 0; k < 4; ++k) s[static_cast<std::size_t>(k)] = static_cast<char>((b >> (8 * k)) & 0xff);
    return s;
  };
  ExpectRefused(patch(0, f64(std::nan(""))), "in_mean[0]");
  ExpectRefused(patch(8 * 9 + 8 * 3, f64(0.0)), "in_std[3]");
  ExpectRefused(patch(8 * (18 + 30 + 5), f64(-1.0)), "out_std[5]");
  const std::size_t weights_at = 8 * (18 + 60);
  ExpectRefused(patch(weights_at + 4 * 17, f32(std::numeric_limits<float>::infinity())),
                "layer 1 weight[1][8]");
  ExpectRefused(patch(weights_at + 4 * (16 * 9 + 2), f32(std::nanf(""))), "layer 1 bias[2]");
}

TEST(MlpExport, WriterRefusesInconsistentNetworks) {
  const learn::MlpWeights good = landkit::testing::MakeRandomMlpWeights({3, 4, 2}, "relu", 2);
  EXPECT_NO_THROW(learn::EncodeMlpFile(good));
  std::vector<learn::MlpWeights> bad(7, good);
  bad[0].activation = "sigmoid";
  bad[1].weight[0].pop_back();
  bad[2].bias.pop_back();
  bad[3].input_std[1] = 0.0;
  bad[4].output_mean.push_back(1.0);
  bad[5].weight[1][0] = std::nanf("");
  bad[6].meta = nlohmann::json::array();
  for (const learn::MlpWeights& b : bad) EXPECT_THROW(learn::EncodeMlpFile(b), common::InternalError);
}

}  // namespace
}  // namespace landkit::solvers

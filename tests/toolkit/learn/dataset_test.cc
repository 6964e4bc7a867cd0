// Tests of the warm-start dataset file (toolkit/learn/dataset.h): round trip, the reader's
// checks (magic, version, truncated or extra bytes, malformed header, non-finite values,
// non-positive stds), the writer's consistency checks and the normalization statistics.
#include "toolkit/learn/dataset.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "tests/toolkit/common/test_dir.h"
#include "toolkit/common/error.h"
#include "toolkit/common/text_file.h"

namespace landkit::learn {
namespace {

using landkit::testing::TempDir;

// A seeded random dataset of n samples, 9 inputs (column 2 constant 0, like the heading-frame
// yaw) and n_out outputs.
WarmStartDataset RandomDataset(int n, int n_out, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  WarmStartDataset d;
  d.meta = {{"format", "landkit-plan-vector"}, {"num_outputs", n_out}, {"generation", {{"seed", seed}}}};
  d.inputs.resize(n, 9);
  d.outputs.resize(n, n_out);
  for (int i = 0; i < n; ++i) {
    d.ids.push_back(3 * i + 1);
    for (int j = 0; j < 9; ++j) d.inputs(i, j) = j == 2 ? 0.0 : (j + 1) * normal(rng) + j;
    for (int j = 0; j < n_out; ++j) d.outputs(i, j) = 1e-3 * normal(rng) - 0.5 * j;
  }
  ComputeStatistics(d);
  return d;
}

void WriteBytes(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

// The message of the ConfigError that reading `path` throws ("" and a failure if none).
std::string ReadError(const std::filesystem::path& path) {
  try {
    ReadWarmStartDataset(path.string());
  } catch (const common::ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "reading " << path << " did not throw";
  return "";
}

// Offset of the first float64 block (after magic, version, header length and header).
std::size_t DataOffset(const std::string& bytes) {
  std::uint64_t len = 0;
  for (int b = 0; b < 8; ++b) len |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[12 + b])) << (8 * b);
  return 20 + len;
}

TEST(WarmStartDataset, RoundTripIsExact) {
  TempDir dir;
  const WarmStartDataset d = RandomDataset(7, 13, 5);
  const std::string path = (dir.path() / "d.lkds").string();
  WriteWarmStartDataset(path, d);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  const WarmStartDataset r = ReadWarmStartDataset(path);
  EXPECT_EQ(r.meta, d.meta);
  EXPECT_EQ(r.ids, d.ids);
  ASSERT_EQ(r.inputs.rows(), 7);
  ASSERT_EQ(r.inputs.cols(), 9);
  ASSERT_EQ(r.outputs.cols(), 13);
  EXPECT_TRUE(r.inputs == d.inputs);  // bitwise: float64 blocks, no text round trip
  EXPECT_TRUE(r.outputs == d.outputs);
  EXPECT_TRUE(r.input_mean == d.input_mean);
  EXPECT_TRUE(r.input_std == d.input_std);
  EXPECT_TRUE(r.output_mean == d.output_mean);
  EXPECT_TRUE(r.output_std == d.output_std);
  // The documented length: 20 + L + 8 (n + n n_in + n n_out + 2 n_in + 2 n_out).
  const std::string bytes = common::ReadText(path);
  EXPECT_EQ(bytes.size(), DataOffset(bytes) + 8u * (7 + 7 * 9 + 7 * 13 + 2 * 9 + 2 * 13));
  EXPECT_EQ(std::memcmp(bytes.data(), kWarmStartDatasetMagic, 8), 0);
}

TEST(WarmStartDataset, LittleEndianLayout) {
  TempDir dir;
  WarmStartDataset d = RandomDataset(2, 3, 1);
  d.ids = {258, -1};
  d.inputs(0, 0) = 1.0;  // 0x3ff0000000000000
  ComputeStatistics(d);
  const std::string path = (dir.path() / "d.lkds").string();
  WriteWarmStartDataset(path, d);
  const std::string bytes = common::ReadText(path);
  const std::size_t off = DataOffset(bytes);
  EXPECT_EQ(static_cast<unsigned char>(bytes[8]), kWarmStartDatasetVersion);  // version, LE
  EXPECT_EQ(static_cast<unsigned char>(bytes[off + 0]), 2u);                   // 258 = 0x0102
  EXPECT_EQ(static_cast<unsigned char>(bytes[off + 1]), 1u);
  EXPECT_EQ(static_cast<unsigned char>(bytes[off + 8]), 0xffu);                // -1
  EXPECT_EQ(static_cast<unsigned char>(bytes[off + 16 + 7]), 0x3fu);          // 1.0, high byte last
  EXPECT_EQ(static_cast<unsigned char>(bytes[off + 16 + 6]), 0xf0u);
  const nlohmann::json header =
      nlohmann::json::parse(bytes.substr(20, off - 20));
  EXPECT_EQ(header["n"], 2);
  EXPECT_EQ(header["n_in"], 9);
  EXPECT_EQ(header["n_out"], 3);
  EXPECT_EQ(header["meta"], d.meta);
}

TEST(WarmStartDataset, EmptyDatasetRoundTrips) {
  TempDir dir;
  WarmStartDataset d;
  d.meta = nlohmann::json::object();
  d.inputs.resize(0, 9);
  d.outputs.resize(0, 4);
  ComputeStatistics(d);
  EXPECT_TRUE(d.input_mean.isZero());
  EXPECT_TRUE(d.output_std.isOnes());
  const std::string path = (dir.path() / "e.lkds").string();
  WriteWarmStartDataset(path, d);
  const WarmStartDataset r = ReadWarmStartDataset(path);
  EXPECT_EQ(r.inputs.rows(), 0);
  EXPECT_EQ(r.inputs.cols(), 9);
  EXPECT_EQ(r.outputs.cols(), 4);
}

TEST(WarmStartDataset, TruncatedOrExtraBytesAreRefused) {
  TempDir dir;
  const std::string path = (dir.path() / "d.lkds").string();
  WriteWarmStartDataset(path, RandomDataset(4, 5, 2));
  const std::string bytes = common::ReadText(path);
  const std::filesystem::path bad = dir.path() / "bad.lkds";
  for (const std::size_t keep : {bytes.size() - 1, bytes.size() - 8, DataOffset(bytes), std::size_t{25},
                                 std::size_t{19}, std::size_t{0}}) {
    WriteBytes(bad, bytes.substr(0, keep));
    const std::string msg = ReadError(bad);
    EXPECT_NE(msg.find(bad.string()), std::string::npos) << msg;
    EXPECT_TRUE(msg.find("truncated") != std::string::npos || msg.find("shorter") != std::string::npos)
        << keep << ": " << msg;
  }
  WriteBytes(bad, bytes + std::string(8, '\0'));
  const std::string msg = ReadError(bad);
  EXPECT_NE(msg.find("extra bytes"), std::string::npos) << msg;
  EXPECT_NE(msg.find(bad.string()), std::string::npos) << msg;
}

TEST(WarmStartDataset, BadMagicVersionOrHeaderAreRefused) {
  TempDir dir;
  const std::string path = (dir.path() / "d.lkds").string();
  WriteWarmStartDataset(path, RandomDataset(3, 2, 3));
  const std::string bytes = common::ReadText(path);
  const std::filesystem::path bad = dir.path() / "bad.lkds";

  std::string b = bytes;
  b[0] = 'X';
  WriteBytes(bad, b);
  EXPECT_NE(ReadError(bad).find("bad magic"), std::string::npos);

  b = bytes;
  b[8] = 2;
  WriteBytes(bad, b);
  EXPECT_NE(ReadError(bad).find("version 2"), std::string::npos);

  b = bytes;
  b[20] = '[';  // the header's opening brace
  WriteBytes(bad, b);
  EXPECT_NE(ReadError(bad).find("malformed JSON header"), std::string::npos);

  // A header whose n does not match the blocks: same length, "n":3 -> "n":4.
  b = bytes;
  const std::size_t at = b.find("\"n\":3");
  ASSERT_NE(at, std::string::npos);
  b[at + 4] = '4';
  WriteBytes(bad, b);
  EXPECT_NE(ReadError(bad).find("truncated"), std::string::npos);

  // A meta whose num_outputs disagrees with the blocks: "num_outputs":2 -> 3.
  b = bytes;
  const std::size_t no = b.find("\"num_outputs\":2");
  ASSERT_NE(no, std::string::npos);
  b[no + 14] = '3';
  WriteBytes(bad, b);
  EXPECT_NE(ReadError(bad).find(bad.string() + ": header.meta.num_outputs: 3 differs"), std::string::npos)
      << ReadError(bad);

  // A header length past the end of the file.
  b = bytes;
  b[12 + 5] = 1;
  WriteBytes(bad, b);
  EXPECT_NE(ReadError(bad).find("truncated"), std::string::npos);

  EXPECT_NE(ReadError(dir.path() / "missing.lkds").find("cannot open"), std::string::npos);
}

TEST(WarmStartDataset, NonFiniteValuesAndBadStdsAreRefused) {
  TempDir dir;
  const std::string path = (dir.path() / "d.lkds").string();
  const int n = 3, n_out = 2;
  WriteWarmStartDataset(path, RandomDataset(n, n_out, 4));
  const std::string bytes = common::ReadText(path);
  const std::size_t off = DataOffset(bytes);
  const std::filesystem::path bad = dir.path() / "bad.lkds";
  const auto put = [](std::string& b, std::size_t at, double v) {
    std::uint64_t u = 0;
    std::memcpy(&u, &v, 8);
    for (int k = 0; k < 8; ++k) b[at + k] = static_cast<char>((u >> (8 * k)) & 0xffu);
  };
  const std::size_t inputs = off + 8 * n, outputs = inputs + 8 * n * 9, in_mean = outputs + 8 * n * n_out;
  const std::size_t in_std = in_mean + 8 * 9, out_std = in_std + 8 * 9 + 8 * n_out;
  struct Case {
    std::size_t at;
    double value;
    std::string block;
  };
  for (const Case& c : {Case{inputs + 8 * 4, std::nan(""), "inputs"},
                        Case{outputs + 8, std::numeric_limits<double>::infinity(), "outputs"},
                        Case{in_mean, -std::numeric_limits<double>::infinity(), "input_mean"},
                        Case{in_std + 8, 0.0, "input_std"}, Case{out_std, -1.0, "output_std"}}) {
    std::string b = bytes;
    put(b, c.at, c.value);
    WriteBytes(bad, b);
    const std::string msg = ReadError(bad);
    EXPECT_NE(msg.find(bad.string() + ": " + c.block + ": "), std::string::npos) << msg;
  }
}

TEST(WarmStartDataset, WriterRefusesInconsistentData) {
  TempDir dir;
  const std::string path = (dir.path() / "d.lkds").string();
  WarmStartDataset d = RandomDataset(3, 2, 6);
  d.ids.pop_back();
  EXPECT_THROW(WriteWarmStartDataset(path, d), common::InternalError);
  d = RandomDataset(3, 2, 6);
  d.outputs(1, 1) = std::nan("");
  EXPECT_THROW(WriteWarmStartDataset(path, d), common::InternalError);
  d = RandomDataset(3, 2, 6);
  d.output_std.resize(1);
  EXPECT_THROW(WriteWarmStartDataset(path, d), common::InternalError);
  d = RandomDataset(3, 2, 6);
  d.meta["num_outputs"] = 5;
  EXPECT_THROW(WriteWarmStartDataset(path, d), common::InternalError);
  d = RandomDataset(3, 2, 6);
  d.meta = nlohmann::json::array();
  EXPECT_THROW(WriteWarmStartDataset(path, d), common::InternalError);
  EXPECT_FALSE(std::filesystem::exists(path));
  d = RandomDataset(3, 2, 6);
  EXPECT_THROW(WriteWarmStartDataset((dir.path() / "no_dir" / "d.lkds").string(), d), common::ConfigError);
}

TEST(WarmStartDataset, StatisticsFloorTheZeroSpreadColumn) {
  const WarmStartDataset d = RandomDataset(50, 3, 7);
  ASSERT_EQ(d.input_mean.size(), 9);
  ASSERT_EQ(d.output_std.size(), 3);
  for (int j = 0; j < 9; ++j) {
    const double mean = d.inputs.col(j).mean();
    const double var = (d.inputs.col(j).array() - mean).square().mean();
    EXPECT_NEAR(d.input_mean(j), mean, 1e-14);
    if (j == 2) {
      EXPECT_EQ(d.input_mean(j), 0.0);
      EXPECT_EQ(d.input_std(j), 1.0);  // zero spread -> 1
    } else {
      EXPECT_NEAR(d.input_std(j), std::sqrt(var), 1e-12);
      EXPECT_GT(std::abs(d.input_std(j) - 1.0), 1e-6);  // the random columns are not floored
    }
  }
  // Small but real spreads (1e-3) are kept; a spread below the floor is not.
  for (int j = 0; j < 3; ++j) EXPECT_LT(d.output_std(j), 0.01);
  Eigen::MatrixXd m(4, 2);
  m << 1.0, 5.0, 1.0, 5.0 + 1e-14, 1.0, 5.0, 1.0, 5.0;
  Eigen::VectorXd mean, std;
  ColumnStatistics(m, mean, std);
  EXPECT_EQ(std(0), 1.0);
  EXPECT_EQ(std(1), 1.0);
  EXPECT_NEAR(mean(1), 5.0, 1e-13);
  m << 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 2.0, 4.0;
  ColumnStatistics(m, mean, std);
  EXPECT_DOUBLE_EQ(mean(0), 1.0);
  EXPECT_DOUBLE_EQ(std(0), 1.0);  // population std of {0, 2, 0, 2} is exactly 1
  EXPECT_DOUBLE_EQ(mean(1), 1.0);
  EXPECT_DOUBLE_EQ(std(1), std::sqrt(3.0));  // {0, 0, 0, 4}: variance (1 + 1 + 1 + 9) / 4
}

}  // namespace
}  // namespace landkit::learn

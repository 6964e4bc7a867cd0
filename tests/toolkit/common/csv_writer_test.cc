#include "toolkit/common/csv_writer.h"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/toolkit/common/test_dir.h"
#include "toolkit/common/error.h"

namespace landkit::common {
namespace {

std::vector<std::string> ReadLines(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::uint64_t Bits(double d) {
  std::uint64_t u;
  std::memcpy(&u, &d, sizeof(u));
  return u;
}

TEST(CsvWriter, WritesExactlyOneHeaderRowAndTheRows) {
  testing::TempDir dir;
  const auto path = dir.path() / "a.csv";
  {
    CsvWriter csv(path, {"t", "f_z", "tau_knee"}, CsvKind::kTimeSeries);
    csv.WriteRow({0.0, 1.5, -2.0});
    csv.WriteRow({0.001, 2.5, 3.0});
    EXPECT_EQ(csv.rows_written(), 2u);
    csv.Close();
  }
  const auto lines = ReadLines(path);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0], "t,f_z,tau_knee");
  EXPECT_EQ(lines[1], "0,1.5,-2");
  EXPECT_EQ(lines[2], "0.001,2.5,3");
}

TEST(CsvWriter, DoublesRoundTripBitExactly) {
  testing::TempDir dir;
  const auto path = dir.path() / "p.csv";
  std::vector<double> values = {0.1,
                                1.0 / 3.0,
                                -0.0,
                                1e-300,
                                std::numeric_limits<double>::denorm_min(),
                                std::numeric_limits<double>::max(),
                                -std::numeric_limits<double>::min(),
                                9.81,
                                123456789.12345678};
  // Random bit patterns cover every exponent; non-finite patterns are skipped.
  std::mt19937_64 rng(20261214);
  while (values.size() < 2000) {
    const std::uint64_t u = rng();
    double d;
    std::memcpy(&d, &u, sizeof(d));
    if (std::isfinite(d)) values.push_back(d);
  }
  {
    CsvWriter csv(path, {"value"});
    for (double v : values) csv.WriteRow({v});
    csv.Close();
  }
  const auto lines = ReadLines(path);
  ASSERT_EQ(lines.size(), values.size() + 1);
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double back = std::strtod(lines[i + 1].c_str(), nullptr);
    ASSERT_EQ(Bits(back), Bits(values[i])) << "row " << i << ": " << lines[i + 1];
  }
  // Shortest form: 0.1 is written as "0.1", not 0.10000000000000001.
  EXPECT_EQ(lines[1], "0.1");
}

TEST(CsvWriter, NonFiniteValuesAreWrittenAsNanAndInf) {
  testing::TempDir dir;
  const auto path = dir.path() / "n.csv";
  {
    CsvWriter csv(path, {"a", "b", "c"});
    csv.WriteRow({std::nan(""), std::numeric_limits<double>::infinity(),
                  -std::numeric_limits<double>::infinity()});
  }
  EXPECT_EQ(ReadLines(path).at(1), "nan,inf,-inf");
}

TEST(CsvWriter, RejectsNonIncreasingTime) {
  testing::TempDir dir;
  CsvWriter csv(dir.path() / "t.csv", {"t", "x"}, CsvKind::kTimeSeries);
  csv.WriteRow({0.0, 1.0});
  csv.WriteRow({0.5, 1.0});
  EXPECT_THROW(csv.WriteRow({0.5, 2.0}), ConfigError);   // equal
  EXPECT_THROW(csv.WriteRow({0.25, 2.0}), ConfigError);  // decreasing
  EXPECT_THROW(csv.WriteRow({std::nan(""), 2.0}), ConfigError);
  EXPECT_THROW(csv.WriteRow({std::numeric_limits<double>::infinity(), 2.0}), ConfigError);
  csv.WriteRow({0.75, 3.0});  // a good row after rejected ones is still accepted
  EXPECT_EQ(csv.rows_written(), 3u);
}

TEST(CsvWriter, TableDoesNotRequireIncreasingFirstColumn) {
  testing::TempDir dir;
  CsvWriter csv(dir.path() / "t.csv", {"x", "y"});
  csv.WriteRow({1.0, 1.0});
  EXPECT_NO_THROW(csv.WriteRow({0.0, 1.0}));
}

TEST(CsvWriter, RejectsDuplicateAndBadColumnNames) {
  testing::TempDir dir;
  const auto p = dir.path() / "h.csv";
  EXPECT_THROW(CsvWriter(p, {"t", "x", "x"}, CsvKind::kTimeSeries), InternalError);
  EXPECT_THROW(CsvWriter(p, {"a", "Fz"}), InternalError);
  EXPECT_THROW(CsvWriter(p, {"a", "f z"}), InternalError);
  EXPECT_THROW(CsvWriter(p, {"a", "1x"}), InternalError);
  EXPECT_THROW(CsvWriter(p, {"a", ""}), InternalError);
  EXPECT_THROW(CsvWriter(p, std::vector<std::string>{}), InternalError);
  EXPECT_THROW(CsvWriter(p, {"time", "x"}, CsvKind::kTimeSeries), InternalError);
  EXPECT_NO_THROW(CsvWriter(p, {"t", "q_fr_abad", "tau2"}, CsvKind::kTimeSeries));
}

TEST(CsvWriter, DuplicateColumnMessageNamesFileAndColumn) {
  testing::TempDir dir;
  const auto p = dir.path() / "dup.csv";
  try {
    CsvWriter csv(p, {"a", "b", "a"});
    FAIL() << "no exception";
  } catch (const InternalError& e) {
    EXPECT_NE(std::string(e.what()).find("dup.csv"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'a'"), std::string::npos) << e.what();
  }
}

TEST(CsvWriter, RejectsRowOfWrongWidth) {
  testing::TempDir dir;
  CsvWriter csv(dir.path() / "w.csv", {"a", "b"});
  EXPECT_THROW(csv.WriteRow({1.0}), InternalError);
  EXPECT_THROW(csv.WriteRow({1.0, 2.0, 3.0}), InternalError);
  EXPECT_EQ(csv.rows_written(), 0u);
}

TEST(CsvWriter, MixedCellsQuoteOnlyWhenNeeded) {
  testing::TempDir dir;
  const auto path = dir.path() / "m.csv";
  {
    CsvWriter csv(path, {"index", "body", "mass"});
    csv.WriteRow(std::vector<CsvCell>{std::int64_t{3}, std::string("FR_thigh"), 0.634});
    csv.WriteRow(std::vector<CsvCell>{std::int64_t{-4}, std::string("a,\"b\""), 1e-3});
    csv.Close();
  }
  const auto lines = ReadLines(path);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[1], "3,FR_thigh,0.634");
  EXPECT_EQ(lines[2], "-4,\"a,\"\"b\"\"\",0.001");
}

TEST(CsvWriter, MixedTimeSeriesNeedsNumericTime) {
  testing::TempDir dir;
  CsvWriter csv(dir.path() / "m.csv", {"t", "status"}, CsvKind::kTimeSeries);
  csv.WriteRow(std::vector<CsvCell>{0.0, std::string("ok")});
  EXPECT_THROW(csv.WriteRow(std::vector<CsvCell>{std::string("0.1"), std::string("ok")}),
               ConfigError);
  EXPECT_THROW(csv.WriteRow(std::vector<CsvCell>{0.0, std::string("ok")}), ConfigError);
}

TEST(CsvWriter, UnwritablePathThrowsConfigError) {
  testing::TempDir dir;
  EXPECT_THROW(CsvWriter(dir.path() / "missing_dir" / "x.csv", {"a"}), ConfigError);
  // A directory cannot be opened as a file.
  EXPECT_THROW(CsvWriter(dir.path(), {"a"}), ConfigError);
}

TEST(CsvWriter, FullDeviceIsReportedOnClose) {
  // /dev/full accepts open() and fails every write with ENOSPC (Linux).
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  EXPECT_THROW(
      {
        CsvWriter csv("/dev/full", {"a"});
        for (int i = 0; i < 100000; ++i) csv.WriteRow({static_cast<double>(i)});
        csv.Close();
      },
      ConfigError);
}

TEST(CsvWriter, SnakeCaseNameRule) {
  EXPECT_TRUE(IsSnakeCaseName("t"));
  EXPECT_TRUE(IsSnakeCaseName("grf_fr_z"));
  EXPECT_TRUE(IsSnakeCaseName("q3"));
  EXPECT_FALSE(IsSnakeCaseName("_x"));
  EXPECT_FALSE(IsSnakeCaseName("x-y"));
  EXPECT_FALSE(IsSnakeCaseName("xY"));
}

TEST(CsvWriter, FormatDoubleIsShortestRoundTrip) {
  EXPECT_EQ(FormatDouble(0.1), "0.1");
  EXPECT_EQ(FormatDouble(-2.5), "-2.5");
  EXPECT_EQ(FormatDouble(1e21), "1e+21");
  EXPECT_EQ(FormatDouble(-std::nan("")), "nan");
  EXPECT_EQ(std::strtod(FormatDouble(1.0 / 3.0).c_str(), nullptr), 1.0 / 3.0);
}

}  // namespace
}  // namespace landkit::common

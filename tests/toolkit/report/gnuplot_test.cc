#include "toolkit/report/gnuplot.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/common/enum_spelling_check.h"
#include "tests/toolkit/common/test_dir.h"
#include "toolkit/common/csv_writer.h"
#include "toolkit/common/text_file.h"

namespace landkit::report {
namespace {

std::filesystem::path WriteSeries(const std::filesystem::path& dir) {
  const auto csv = dir / "torque.csv";
  common::CsvWriter w(csv, {"t", "tau_hip", "tau_knee"}, common::CsvKind::kTimeSeries);
  for (int i = 0; i < 50; ++i) w.WriteRow({0.01 * i, 10.0 * std::sin(0.2 * i), 20.0 * std::cos(0.2 * i)});
  w.Close();
  return csv;
}

TEST(Gnuplot, EveryPlotStatusHasOneSpelling) {
  landkit::testing::ExpectCompleteSpellings(
      kPlotStatusNames, {PlotStatus::kRendered, PlotStatus::kSkipped, PlotStatus::kFailed});
  EXPECT_STREQ(ToString(PlotStatus::kSkipped), "skipped");
}

TEST(Gnuplot, QuoteDoublesSingleQuotes) {
  EXPECT_EQ(GnuplotQuote("knee's torque"), "'knee''s torque'");
}

TEST(Gnuplot, ReadsCsvHeader) {
  landkit::testing::TempDir dir;
  const auto csv = WriteSeries(dir.path());
  EXPECT_EQ(ReadCsvHeader(csv), (std::vector<std::string>{"t", "tau_hip", "tau_knee"}));
  EXPECT_TRUE(ReadCsvHeader(dir.path() / "missing.csv").empty());
}

TEST(Gnuplot, ScriptUsesColumnIndicesAndDashedLimits) {
  TimePlotSpec spec;
  spec.title = "joint torques";
  spec.y_label = "tau [N m]";
  spec.y_columns = {"tau_knee", "tau_hip"};
  spec.limits = {{26.0, "knee limit", true}};
  std::string error;
  const std::string s = TimeSeriesScript("torque.csv", {"t", "tau_hip", "tau_knee"}, spec, &error);
  ASSERT_FALSE(s.empty()) << error;
  EXPECT_NE(s.find("'torque.csv' skip 1 using 1:3 with lines"), std::string::npos) << s;
  EXPECT_NE(s.find("'' using 1:2 with lines"), std::string::npos) << s;
  EXPECT_NE(s.find("26 with lines dt 2"), std::string::npos) << s;
  EXPECT_NE(s.find("-26 with lines dt 2"), std::string::npos) << s;
  EXPECT_NE(s.find("set datafile separator ','"), std::string::npos) << s;
}

TEST(Gnuplot, ScriptRejectsUnknownColumnAndNonTimeSeries) {
  TimePlotSpec spec;
  spec.y_columns = {"nope"};
  std::string error;
  EXPECT_TRUE(TimeSeriesScript("a.csv", {"t", "x"}, spec, &error).empty());
  EXPECT_NE(error.find("nope"), std::string::npos) << error;
  spec.y_columns = {"x"};
  EXPECT_TRUE(TimeSeriesScript("a.csv", {"time", "x"}, spec, &error).empty());
  EXPECT_TRUE(TimeSeriesScript("a.csv", {}, spec, &error).empty());
}

TEST(Gnuplot, MissingGnuplotSkipsWithOneWarningAndWritesScript) {
  landkit::testing::TempDir dir;
  const auto csv = WriteSeries(dir.path());
  std::ostringstream warnings;
  GnuplotOptions opt;
  opt.executable = "landkit-no-such-gnuplot";
  opt.warnings = &warnings;
  GnuplotRenderer r(opt);
  EXPECT_FALSE(r.available());
  TimePlotSpec spec;
  spec.y_columns = {"tau_hip"};
  const PlotResult a = r.PlotTimeSeries(csv, dir.path() / "a.png", spec);
  const PlotResult b = r.PlotTimeSeries(csv, dir.path() / "b.png", spec);
  EXPECT_EQ(a.status, PlotStatus::kSkipped);
  EXPECT_EQ(b.status, PlotStatus::kSkipped);
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "a.gp"));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "a.png"));
  const std::string w = warnings.str();
  EXPECT_NE(w.find("plots skipped"), std::string::npos) << w;
  EXPECT_EQ(std::count(w.begin(), w.end(), '\n'), 1) << w;  // warned once
}

TEST(Gnuplot, RendersPngAndScriptBesideIt) {
  GnuplotRenderer r;
  if (!r.available()) GTEST_SKIP() << "gnuplot not installed";
  landkit::testing::TempDir dir;
  const auto csv = WriteSeries(dir.path());
  TimePlotSpec spec;
  spec.title = "torques";
  spec.y_columns = {"tau_hip", "tau_knee"};
  spec.limits = {{17.0, "hip limit", true}};
  const PlotResult res = r.PlotTimeSeries(csv, dir.path() / "torque.png", spec);
  ASSERT_EQ(res.status, PlotStatus::kRendered) << res.message;
  EXPECT_GT(std::filesystem::file_size(dir.path() / "torque.png"), 1000u);
  // The script names the CSV relative to its directory, so it re-renders from there.
  const std::string script = common::ReadText(dir.path() / "torque.gp");
  EXPECT_NE(script.find("set terminal pngcairo"), std::string::npos);
  EXPECT_NE(script.find("set output 'torque.png'"), std::string::npos);
  EXPECT_NE(script.find("'torque.csv'"), std::string::npos);
  EXPECT_EQ(script.find(dir.path().string()), std::string::npos) << script;
}

TEST(Gnuplot, CsvInAnotherDirectoryIsReferencedByAbsolutePath) {
  GnuplotRenderer r;
  if (!r.available()) GTEST_SKIP() << "gnuplot not installed";
  landkit::testing::TempDir dir;
  std::filesystem::create_directories(dir.path() / "data");
  std::filesystem::create_directories(dir.path() / "plots");
  const auto csv = WriteSeries(dir.path() / "data");
  TimePlotSpec spec;
  spec.y_columns = {"tau_knee"};
  const PlotResult res = r.PlotTimeSeries(csv, dir.path() / "plots" / "k.png", spec);
  ASSERT_EQ(res.status, PlotStatus::kRendered) << res.message;
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "plots" / "k.png"));
}

TEST(Gnuplot, GnuplotErrorIsAFailedStatusWithItsMessage) {
  GnuplotRenderer r;
  if (!r.available()) GTEST_SKIP() << "gnuplot not installed";
  landkit::testing::TempDir dir;
  const PlotResult res = r.RenderPng(dir.path() / "bad.png", "plot 'does_not_exist.csv' using 1:2\n");
  EXPECT_EQ(res.status, PlotStatus::kFailed);
  EXPECT_NE(res.message.find("does_not_exist.csv"), std::string::npos) << res.message;
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "bad.png"));
}

TEST(Gnuplot, FindExecutable) {
  EXPECT_FALSE(FindExecutable("sh").empty());
  EXPECT_TRUE(FindExecutable("landkit-no-such-program").empty());
  EXPECT_TRUE(FindExecutable("/nonexistent/gnuplot").empty());
}

}  // namespace
}  // namespace landkit::report

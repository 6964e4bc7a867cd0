// `landkit drop --lcm-log` and `landkit log ...` end to end through the binary, on the landing
// controller's default drop (1 m, level):
// - the drop writes 3 x 1000 events (2 s at 500 Hz); export writes one CSV per channel;
// - analyze finds every leg's touchdown within 5 ms of the simulator's first contact
//   (events.csv) and the falling condition within 2.5 cm / 0.1 m/s of the true state just
//   before it (timeseries.csv); with a plan it writes the tracking errors;
// - foot-angles writes rows `fit-box` reads back;
// - a corrupted copy is read with a warning naming the defect; a file that is not an LCM log,
//   or a missing one, exits 2 with one `landkit: error:` line.
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "plant/robot_model.h"
#include "tests/analyses/cli_run.h"
#include "tests/toolkit/logs/test_logs.h"
#include "toolkit/common/error.h"
#include "toolkit/fit/box_fit.h"

namespace landkit::testing {
namespace {

class LogCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // (TempDir names itself after the running test; there is none during suite set-up.)
    dir_ = new std::filesystem::path(std::filesystem::temp_directory_path() /
                                     ("landkit_log_cli_" + std::to_string(::getpid())));
    std::filesystem::remove_all(*dir_);
    std::filesystem::create_directories(*dir_);
    const RunResult r = RunLandkit("drop --no-plots --out drop --lcm-log drop.lcmlog", Dir(), Dir(),
                                   "OMP_NUM_THREADS=1 ");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    drop_out_ = r.out;
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    std::filesystem::remove_all(*dir_, ec);
    delete dir_;
    dir_ = nullptr;
  }
  static std::filesystem::path Dir() { return *dir_; }
  static std::filesystem::path* dir_;
  static std::string drop_out_;
};
std::filesystem::path* LogCli::dir_ = nullptr;
std::string LogCli::drop_out_;

// Column index by name in a CSV header line.
std::size_t Col(const std::vector<std::string>& header, const std::string& name) {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return i;
  ADD_FAILURE() << "no column " << name;
  return 0;
}

TEST_F(LogCli, DropWritesThreeChannelsAt500Hz) {
  EXPECT_NE(drop_out_.find("wrote LCM log drop.lcmlog (3000 events)"), std::string::npos) << drop_out_;
  const RunResult r = RunLandkit("log export drop.lcmlog --out export", Dir(), Dir());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");  // a clean log: no warning
  for (const char* ch : {"leg_control_data", "leg_control_command", "state_estimator"}) {
    const std::string text = ReadAll(Dir() / "export" / (std::string(ch) + ".csv"));
    EXPECT_EQ(Lines(text), 1001) << ch;
    EXPECT_EQ(text.substr(0, 15), "t,timestamp_us,") << ch;
    EXPECT_NE(text.find("\n0.002,2000,"), std::string::npos) << ch;
  }
  EXPECT_TRUE(std::filesystem::exists(Dir() / "export" / "manifest.json"));
}

TEST_F(LogCli, AnalyzeFindsTheTrueTouchdownAndFallingCondition) {
  const RunResult r = RunLandkit("log analyze drop.lcmlog --out analyze --no-plots", Dir(), Dir());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json s = nlohmann::json::parse(ReadAll(Dir() / "analyze" / "summary.json"));
  // Ground truth: the world's first contact per leg.
  std::vector<double> t_true(4, NAN);
  std::stringstream events(ReadAll(Dir() / "drop" / "events.csv"));
  std::string line;
  std::getline(events, line);
  while (std::getline(events, line)) {
    const std::vector<std::string> c = SplitCsvLine(line);
    if (c[1] == "touchdown" && c[2] == "world") t_true[std::stoul(c[3])] = std::stod(c[0]);
  }
  const auto& legs = plant::kLegNames;
  double first = INFINITY;
  for (int leg = 0; leg < 4; ++leg) {
    ASSERT_TRUE(std::isfinite(t_true[leg])) << leg;
    first = std::min(first, t_true[leg]);
    EXPECT_NEAR(s["touchdown_encoder_s"][legs[leg]].get<double>(), t_true[leg], 0.005) << legs[leg];
    EXPECT_NEAR(s["touchdown_torque_s"][legs[leg]].get<double>(), t_true[leg], 0.005) << legs[leg];
  }
  EXPECT_NEAR(s["touchdown_s"].get<double>(), first, 0.005);
  // The true state at the last physics step before the first contact.
  std::stringstream ts(ReadAll(Dir() / "drop" / "timeseries.csv"));
  std::getline(ts, line);
  const std::vector<std::string> h = SplitCsvLine(line);
  std::vector<std::string> prev, row;
  while (std::getline(ts, line)) {
    row = SplitCsvLine(line);
    if (std::stod(row[0]) >= first - 1e-9) break;
    prev = row;
  }
  ASSERT_FALSE(prev.empty());
  const nlohmann::json& f = s["falling_condition"];
  EXPECT_NEAR(f["p_w_m"][2].get<double>(), std::stod(prev[Col(h, "pz")]), 0.025);
  EXPECT_NEAR(f["v_w_mps"][0].get<double>(), std::stod(prev[Col(h, "vx")]), 0.1);
  EXPECT_NEAR(f["v_w_mps"][2].get<double>(), std::stod(prev[Col(h, "vz")]), 0.1);
  EXPECT_NEAR(f["rpy_rad"][1].get<double>(), std::stod(prev[Col(h, "pitch")]), 0.01);
  EXPECT_FALSE(f["estimate_frozen"].get<bool>());
  EXPECT_LT(f["v_w_mps"][2].get<double>(), -4.0);  // 1 m drop: ~4.3 m/s at touchdown
  // Landed and stood up: settle time and final height as the drop's outcome says.
  const nlohmann::json o = nlohmann::json::parse(ReadAll(Dir() / "drop" / "outcome.json"));
  EXPECT_NEAR(s["settle_time_s"].get<double>(), o["metrics"]["settle_time_s"].get<double>(), 0.02);
  EXPECT_NEAR(s["final_estimated_height_m"].get<double>(), o["metrics"]["final_height_m"].get<double>(), 0.01);
  EXPECT_EQ(s["read"]["defects"].get<int>(), 0);
  EXPECT_EQ(Lines(ReadAll(Dir() / "analyze" / "landing.csv")), 1001);
  EXPECT_EQ(Lines(ReadAll(Dir() / "analyze" / "joints.csv")), 13);
  // The printed touchdown is the world's first contact (which moves with the flight's joint
  // motion, i.e. with the plans).
  const std::size_t at = r.out.find("touchdown ");
  ASSERT_NE(at, std::string::npos) << r.out;
  EXPECT_NEAR(std::strtod(r.out.c_str() + at + 10, nullptr), first, 0.005) << r.out;
}

TEST_F(LogCli, AnalyzeWithAPlanWritesTrackingErrors) {
  const RunResult solve = RunLandkit("solve --vz -4.2 --budget 60 --out plan", Dir(), Dir(), "OMP_NUM_THREADS=1 ");
  ASSERT_EQ(solve.exit_code, 0) << solve.err;
  const RunResult r = RunLandkit("log analyze drop.lcmlog --plan plan/knots.csv --out tracked", Dir(), Dir());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json s = nlohmann::json::parse(ReadAll(Dir() / "tracked" / "summary.json"));
  const nlohmann::json& p = s["plan_tracking"];
  EXPECT_GT(p["knots_compared"].get<int>(), 10);
  // The WBC tracks a plan of a similar condition: errors of centimetres, not decimetres.
  EXPECT_LT(p["rms_height_m"].get<double>(), 0.1);
  EXPECT_LT(p["rms_velocity_mps"].get<double>(), 1.0);
  EXPECT_GT(Lines(ReadAll(Dir() / "tracked" / "plan_tracking.csv")), 10);
  EXPECT_NE(r.out.find("plan tracking over"), std::string::npos);
}

TEST_F(LogCli, FootAnglesAreReadByFitBox) {
  const RunResult r = RunLandkit("log foot-angles drop.lcmlog drop.lcmlog --out feet", Dir(), Dir());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fit::FootTable t = fit::ReadFootTable(Dir() / "feet" / "foot_table.csv");
  EXPECT_EQ(t.rows_read, 8);
  EXPECT_EQ(t.rows.size(), 8u);
  for (const fit::FootSample& x : t.rows) {
    EXPECT_LT(x.v_z, -4.0);
    EXPECT_LT(x.p_rel_z, -0.1);
    EXPECT_NEAR(x.foot_angle_x, std::atan(x.p_rel_x / x.p_rel_z), 1e-12);
  }
}

// The hardware situation: the estimator paused in the air (the drop's --estimate-freeze). The
// encoders still give the touchdown; the estimate's falling condition is flagged as not real,
// and foot-angles marks its rows so fit-box does not use them.
TEST_F(LogCli, FrozenEstimateIsFlagged) {
  const RunResult drop = RunLandkit(
      "drop --estimate-freeze --duration 0.8 --no-plots --out frozen --lcm-log frozen.lcmlog", Dir(),
      Dir(), "OMP_NUM_THREADS=1 ");
  ASSERT_EQ(drop.exit_code, 0) << drop.err;
  const RunResult r = RunLandkit("log analyze frozen.lcmlog --out frozen_an --no-plots", Dir(), Dir());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("estimate frozen"), std::string::npos) << r.out;
  const nlohmann::json s = nlohmann::json::parse(ReadAll(Dir() / "frozen_an" / "summary.json"));
  EXPECT_TRUE(s["falling_condition"]["estimate_frozen"].get<bool>());
  EXPECT_EQ(s["falling_condition"]["v_w_mps"][2].get<double>(), 0.0);  // the release estimate
  std::stringstream events(ReadAll(Dir() / "frozen" / "events.csv"));
  std::string line;
  double first = INFINITY;
  while (std::getline(events, line)) {
    const std::vector<std::string> c = SplitCsvLine(line);
    if (c.size() > 2 && c[1] == "touchdown" && c[2] == "world") first = std::min(first, std::stod(c[0]));
  }
  EXPECT_NEAR(s["touchdown_s"].get<double>(), first, 0.005);
  // The kinematic height above the feet does not need the estimator's height.
  EXPECT_GT(s["falling_condition"]["height_above_feet_m"].get<double>(), 0.25);
  const RunResult feet = RunLandkit("log foot-angles frozen.lcmlog --out frozen_feet", Dir(), Dir());
  EXPECT_EQ(feet.exit_code, 0) << feet.err;
  EXPECT_NE(feet.err.find("frozen"), std::string::npos) << feet.err;
  EXPECT_NE(ReadAll(Dir() / "frozen_feet" / "foot_table.csv").find("estimate_frozen"), std::string::npos);
  EXPECT_THROW(fit::ReadFootTable(Dir() / "frozen_feet" / "foot_table.csv"), common::ConfigError);
}

TEST_F(LogCli, CorruptedLogIsReadWithAWarning) {
  std::vector<std::uint8_t> b = ReadBytes(Dir() / "drop.lcmlog");
  std::vector<std::uint8_t> c(b.begin(), b.begin() + 100000);
  for (int i = 0; i < 50; ++i) c.push_back(static_cast<std::uint8_t>(i));
  c.insert(c.end(), b.begin() + 100000, b.end() - 100);  // garbage inside, truncated end
  WriteBytes(Dir() / "bad.lcmlog", c);
  const RunResult r = RunLandkit("log analyze bad.lcmlog --out bad --no-plots", Dir(), Dir());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: bad.lcmlog:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("not events"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("possibly corrupted"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("truncated"), std::string::npos) << r.err;
  const nlohmann::json s = nlohmann::json::parse(ReadAll(Dir() / "bad" / "summary.json"));
  EXPECT_EQ(s["read"]["truncated"].get<int>(), 1);
  EXPECT_EQ(s["read"]["garbage_regions"].get<int>(), 1);  // the 50 bytes + the split event's rest
  EXPECT_EQ(s["read"]["unterminated"].get<int>(), 1);     // the split event, not decoded
  // Same touchdown as the intact log: the world's first contact in the drop that wrote it.
  std::stringstream events(ReadAll(Dir() / "drop" / "events.csv"));
  std::string line;
  double first = INFINITY;
  while (std::getline(events, line)) {
    const std::vector<std::string> e = SplitCsvLine(line);
    if (e.size() > 2 && e[1] == "touchdown" && e[2] == "world") first = std::min(first, std::stod(e[0]));
  }
  ASSERT_TRUE(std::isfinite(first));
  EXPECT_NEAR(s["touchdown_s"].get<double>(), first, 0.005);
}

TEST_F(LogCli, NotAnLcmLogExitsTwo) {
  WriteBytes(Dir() / "notes.txt", std::vector<std::uint8_t>(5000, 'x'));
  for (const char* sub : {"export", "analyze", "foot-angles"}) {
    const RunResult r = RunLandkit(std::string("log ") + sub + " notes.txt --out x", Dir(), Dir());
    EXPECT_EQ(r.exit_code, 2) << sub;
    EXPECT_EQ(Lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("landkit: error: notes.txt: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("not an LCM event log"), std::string::npos) << r.err;
  }
  const RunResult missing = RunLandkit("log analyze nothing.lcmlog", Dir(), Dir());
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_EQ(Lines(missing.err), 1) << missing.err;
  const RunResult no_sub = RunLandkit("log", Dir(), Dir());
  EXPECT_EQ(no_sub.exit_code, 2);
  const RunResult bad_path = RunLandkit("drop --duration 0.01 --lcm-log /nonexistent/dir/x.lcmlog --out d2", Dir(), Dir());
  EXPECT_EQ(bad_path.exit_code, 2);
  EXPECT_NE(bad_path.err.find("--lcm-log"), std::string::npos) << bad_path.err;
}

}  // namespace
}  // namespace landkit::testing

// End-to-end tests of `landkit solve` (the built binary): a level drop writes knots.csv,
// summary.json, the five plots and the manifest, with the contents the issue promises; a warm
// start from that knots.csv re-solves; a scenario file is read; bad input (non-finite,
// out-of-range, impossible or malformed configs) exits 2 with one line on stderr.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/analyses/cli_run.h"
#include "tests/toolkit/common/test_dir.h"

namespace {

using landkit::testing::Lines;
using landkit::testing::ReadAll;
using landkit::testing::RunResult;
using landkit::testing::SplitCsvLine;

bool HaveGnuplot() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

class SolveCli : public ::testing::Test {
 protected:
  // Runs `landkit <args>` from the source directory (default data files), single-threaded MUMPS.
  RunResult Landkit(const std::string& args) {
    return landkit::testing::RunLandkit(args, LANDKIT_SOURCE_DIR, dir_.path(), "OMP_NUM_THREADS=1 ");
  }
  // Expects exit 2 with exactly one line on stderr that mentions `what`.
  void ExpectUsageError(const std::string& args, const std::string& what) {
    const RunResult r = Landkit(args + " --out '" + (dir_.path() / "bad").string() + "'");
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.out << r.err;
    EXPECT_EQ(Lines(r.err), 1) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("error"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << args << ": " << r.err;
  }
  std::filesystem::path WriteFile(const std::string& name, const std::string& text) {
    const auto p = dir_.path() / name;
    std::ofstream(p) << text;
    return p;
  }
  landkit::testing::TempDir dir_;
};

TEST_F(SolveCli, LevelDropWritesKnotsSummaryPlotsAndManifest) {
  const auto out = dir_.path() / "level";
  const RunResult r = Landkit("solve --vz -3 --start two_stage --budget 20 --out '" +
                              out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("status converged"), std::string::npos) << r.out;

  // knots.csv: header with t first, 21 knots, strictly increasing t from 0 to 0.75 s, the last
  // knot without an interval (nan feet / forces).
  const std::string knots = ReadAll(out / "knots.csv");
  std::stringstream ss(knots);
  std::string line;
  ASSERT_TRUE(std::getline(ss, line));
  const std::vector<std::string> header = SplitCsvLine(line);
  ASSERT_GE(header.size(), 62u);
  EXPECT_EQ(header[0], "t");
  for (const char* col : {"pz", "pitch", "fr_foot_z", "hl_force_z", "fl_q_knee", "hr_tau_hip",
                          "force_z_total"}) {
    EXPECT_NE(std::find(header.begin(), header.end(), col), header.end()) << col;
  }
  std::vector<double> t;
  std::vector<std::string> last;
  while (std::getline(ss, line)) {
    if (line.empty()) continue;
    const std::vector<std::string> cells = SplitCsvLine(line);
    ASSERT_EQ(cells.size(), header.size()) << line;
    t.push_back(std::stod(cells[0]));
    last = cells;
  }
  ASSERT_EQ(t.size(), 21u);
  EXPECT_EQ(t.front(), 0.0);
  EXPECT_NEAR(t.back(), 0.75, 1e-12);
  for (size_t k = 1; k < t.size(); ++k) EXPECT_GT(t[k], t[k - 1]);
  const auto fz_col = std::find(header.begin(), header.end(), "fr_force_z") - header.begin();
  EXPECT_TRUE(std::isnan(std::strtod(last[fz_col].c_str(), nullptr)));

  // summary.json: status, iterations, time, cost, per-family violations, first contacts.
  const nlohmann::json s = nlohmann::json::parse(ReadAll(out / "summary.json"));
  EXPECT_EQ(s.at("status"), "converged");
  EXPECT_TRUE(s.at("ok").get<bool>());
  EXPECT_EQ(s.at("start"), "two_stage");
  EXPECT_GT(s.at("iterations").get<int>(), 0);
  EXPECT_GT(s.at("solve_time_s").get<double>(), 0.0);
  EXPECT_GE(s.at("cost").get<double>(), 0.0);
  EXPECT_EQ(s.at("stages").size(), 2u);
  const nlohmann::json& fam = s.at("check").at("max_violation_per_family");
  for (const char* f : {"dynamics", "complementarity", "no_slip", "friction", "kinematic_box",
                        "leg_length", "foot_fk", "torque", "initial", "state_bounds", "terminal",
                        "contact_bounds", "joint_limits"}) {
    ASSERT_TRUE(fam.contains(f)) << f;
    EXPECT_LE(fam.at(f).at("max_violation").get<double>(), 1e-3) << f;
  }
  EXPECT_TRUE(s.at("max_violation_per_family_nlp").contains("dynamics"));
  // A level drop: all four feet touch down at the same (first contact) knot.
  const nlohmann::json& fc = s.at("first_contact");
  const int k_fr = fc.at("fr").at("knot").get<int>();
  EXPECT_GE(k_fr, 0);
  for (const char* leg : {"fl", "hr", "hl"}) {
    EXPECT_EQ(fc.at(leg).at("knot").get<int>(), k_fr) << leg;
    EXPECT_DOUBLE_EQ(fc.at(leg).at("time_s").get<double>(), fc.at("fr").at("time_s").get<double>());
  }
  EXPECT_EQ(s.at("condition").at("v_W")[2].get<double>(), -3.0);

  // Plots (PNG + the gnuplot script that drew each) and the manifest.
  if (HaveGnuplot()) {
    for (const char* p : {"grf", "body_height", "pitch_roll", "foot_heights", "joint_torques"}) {
      EXPECT_TRUE(std::filesystem::exists(out / (std::string(p) + ".png"))) << p;
      EXPECT_TRUE(std::filesystem::exists(out / (std::string(p) + ".gp"))) << p;
      EXPECT_GT(std::filesystem::file_size(out / (std::string(p) + ".png")), 1000u) << p;
    }
    EXPECT_NE(ReadAll(out / "joint_torques.gp").find(" dt "), std::string::npos)
        << "torque limits are drawn dashed";
  }
  const nlohmann::json m = nlohmann::json::parse(ReadAll(out / "manifest.json"));
  EXPECT_EQ(m.at("results").at("status"), "converged");
  EXPECT_TRUE(m.at("config").contains("nlp"));

  // Warm start from the written plan: same condition, converges, reuses the plan.
  const auto warm = dir_.path() / "warm";
  const RunResult w = Landkit("solve --vz -3 --warm-from '" + (out / "knots.csv").string() +
                              "' --budget 20 --out '" + warm.string() + "'");
  ASSERT_EQ(w.exit_code, 0) << w.out << w.err;
  const nlohmann::json ws = nlohmann::json::parse(ReadAll(warm / "summary.json"));
  EXPECT_EQ(ws.at("start"), "warm");
  EXPECT_EQ(ws.at("stages").size(), 1u);
  EXPECT_LT(ws.at("iterations").get<int>(), s.at("iterations").get<int>());
  // multipliers.csv beside knots.csv makes it a primal-dual warm start that grips.
  EXPECT_TRUE(std::filesystem::exists(out / "multipliers.csv"));
  const nlohmann::json wm = nlohmann::json::parse(ReadAll(warm / "manifest.json"));
  EXPECT_EQ(wm.at("config").at("warm_multipliers"), (out / "multipliers.csv").string());
  EXPECT_LE(ws.at("iterations").get<int>(), 3);

  // A truncated multipliers.csv is a usage error naming the file.
  const auto bad = dir_.path() / "bad_mult";
  std::filesystem::create_directories(bad);
  std::filesystem::copy_file(out / "knots.csv", bad / "knots.csv");
  {
    std::ofstream f(bad / "multipliers.csv");
    f << "index,lambda,z_l,z_u\n0,1,0,0\n";
  }
  ExpectUsageError("solve --vz -3 --warm-from '" + (bad / "knots.csv").string() + "'",
                   "multipliers.csv");
}

TEST_F(SolveCli, ScenarioFileGivesTheConditionAndFlagsOverrideIt) {
  const auto out = dir_.path() / "scenario";
  const RunResult r = Landkit("solve --scenario data/scenarios/nose_down.yaml --vz -2.5 "
                              "--budget 20 --out '" + out.string() + "'");
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.out << r.err;
  const nlohmann::json s = nlohmann::json::parse(ReadAll(out / "summary.json"));
  EXPECT_DOUBLE_EQ(s.at("condition").at("rpy")[1].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(s.at("condition").at("v_W")[2].get<double>(), -2.5);
  EXPECT_EQ(s.at("start"), "two_stage");
  if (r.exit_code == 0) {
    // Nose down: a front leg (fr / fl) touches first.
    const nlohmann::json& fc = s.at("first_contact");
    const int front = std::min(fc.at("fr").at("knot").get<int>(), fc.at("fl").at("knot").get<int>());
    const int hind = std::min(fc.at("hr").at("knot").get<int>(), fc.at("hl").at("knot").get<int>());
    EXPECT_LT(front, hind);
  }
}

TEST_F(SolveCli, NonFiniteAndOutOfRangeConditionsExit2WithOneLine) {
  ExpectUsageError("solve --vz nan", "--vz");
  ExpectUsageError("solve --roll inf", "--roll");
  ExpectUsageError("solve --vz 1.0", "v_z");          // rising, not falling
  ExpectUsageError("solve --pitch 1.6", "pitch");     // beyond the ZYX singularity
  ExpectUsageError("solve --vz abc", "--vz");
  ExpectUsageError("solve --budget -1", "budget");
  ExpectUsageError("solve --start sideways", "sideways");
  ExpectUsageError("solve --start warm", "warm-from");
  ExpectUsageError("solve --transcription rk4", "rk4");
  ExpectUsageError("solve --warm-from /nonexistent/knots.csv", "knots.csv");
  const auto not_knots = WriteFile("not_knots.csv", "a,b\n1,2\n");
  ExpectUsageError("solve --warm-from '" + not_knots.string() + "'", "knots.csv");
}

TEST_F(SolveCli, BadConfigsExit2WithOneLine) {
  ExpectUsageError("solve --config /nonexistent/nlp.yaml", "nlp.yaml");
  std::string def = ReadAll(std::string(LANDKIT_SOURCE_DIR) + "/data/nlp/default.yaml");
  ASSERT_FALSE(def.empty());
  // The box file is relative to the config: point the copies at the original.
  const size_t box = def.find("\nbox:");
  ASSERT_NE(box, std::string::npos);
  def = def.substr(0, box) + "\nbox: " + LANDKIT_SOURCE_DIR + "/data/nlp/box_hand_tuned.yaml\n";
  {
    const auto ok = WriteFile("ok.yaml", def);
    const RunResult r = Landkit("solve --config '" + ok.string() + "' --budget 0 --out '" +
                                (dir_.path() / "ok").string() + "'");
    EXPECT_NE(r.exit_code, 2) << "the unmodified copy is a valid config: " << r.err;
  }
  // Unknown key.
  const auto unknown = WriteFile("unknown.yaml", def + "surprise: 1\n");
  ExpectUsageError("solve --config '" + unknown.string() + "'", "surprise");
  // Impossible values: negative epsilon, leg shorter at touchdown than its limit reversed.
  auto replace = [&](const std::string& key, const std::string& line) {
    std::stringstream in(def), out;
    std::string l;
    bool found = false, skipping = false;
    while (std::getline(in, l)) {
      if (l.rfind(key + ":", 0) == 0) {
        out << line << "\n";
        found = true;
        skipping = true;  // and the entry's continuation lines (indented)
      } else if (skipping && !l.empty() && l[0] == ' ') {
        continue;
      } else {
        skipping = false;
        out << l << "\n";
      }
    }
    EXPECT_TRUE(found) << key;
    return out.str();
  };
  const auto eps = WriteFile("eps.yaml", replace("complementarity_eps", "complementarity_eps: -1"));
  ExpectUsageError("solve --config '" + eps.string() + "'", "complementarity_eps");
  const auto legs = WriteFile("legs.yaml", replace("l_td", "l_td: 0.5"));
  ExpectUsageError("solve --config '" + legs.string() + "'", "l_td");
  const auto dt = WriteFile("dt.yaml", replace("dt", "dt: [0.05]"));
  ExpectUsageError("solve --config '" + dt.string() + "'", "dt");
  const auto tr = WriteFile("tr.yaml", replace("transcription", "transcription: euler"));
  ExpectUsageError("solve --config '" + tr.string() + "'", "euler");
  const auto yaml = WriteFile("broken.yaml", "dt: [0.05, \n  : :\n");
  ExpectUsageError("solve --config '" + yaml.string() + "'", "broken.yaml");
  // A scenario with a missing key.
  const auto scen = WriteFile("scen.yaml", "description: x\ncondition:\n  rpy: [0, 0, 0]\n"
                                           "  omega_B: [0, 0, 0]\n");
  ExpectUsageError("solve --scenario '" + scen.string() + "'", "v_W");
}

}  // namespace

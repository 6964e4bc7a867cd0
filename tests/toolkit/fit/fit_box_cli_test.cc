// `landkit fit-box` end to end: a synthetic foot table from known parameters is fitted, the
// written box YAML carries the fitted widening and is what `solve --box-params` reads; bad
// tables give one error line and exit 2.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "toolkit/common/csv_writer.h"
#include "toolkit/common/text_file.h"
#include "toolkit/fit/box_fit.h"

namespace {

namespace fs = std::filesystem;

std::string ReadAll(const fs::path& p) {
  return landkit::common::TryReadText(p).value_or(std::string());
}

struct CliRun {
  int exit_code;
  std::string out, err;
};

class FitBoxCli : public ::testing::Test {
 protected:
  fs::path dir_ = fs::temp_directory_path() / ("landkit_fit_cli_" + std::to_string(::getpid()));
  void SetUp() override { fs::create_directories(dir_); }
  void TearDown() override { fs::remove_all(dir_); }

  CliRun Landkit(const std::string& args) {
    const std::string cmd = std::string(LANDKIT_BINARY) + " " + args + " >" +
                            (dir_ / "stdout.txt").string() + " 2>" + (dir_ / "stderr.txt").string();
    const int status = std::system(cmd.c_str());
    return {WEXITSTATUS(status), ReadAll(dir_ / "stdout.txt"), ReadAll(dir_ / "stderr.txt")};
  }

  // b_max_x = 0.18, b_max_y = 0.22 (v_max 2), noise 5 mm; foot angles slope 0.6.
  fs::path WriteSynthetic() {
    const fs::path path = dir_ / "feet.csv";
    std::mt19937 rng(7);
    std::normal_distribution<double> n(0.0, 1.0);
    landkit::common::CsvWriter w(path, landkit::fit::FootTableColumns());
    int id = 0;
    for (double vx = -1.5; vx <= 1.5001; vx += 0.25) {
      for (double vy : {-1.5, -0.5, 0.0, 0.5, 1.5}) {
        for (int leg = 0; leg < 4; ++leg) {
          const double vz = -3.0, va = std::atan(vx / vz);
          const double side = (leg == 0 || leg == 2) ? -1.0 : 1.0;
          const double px = 0.03 + 0.18 * std::abs(vx) / 2.0 + 0.005 * n(rng);
          const double py = side * (0.06 + 0.22 * std::abs(vy) / 2.0 + 0.005 * n(rng));
          const double pz = -0.3;
          const double fa = 0.6 * va + (leg < 2 ? 0.05 : -0.05) + 0.01 * n(rng);
          w.WriteRow(std::vector<landkit::common::CsvCell>{
              std::int64_t{id}, std::string("synthetic"), 0.0, 0.0, 0.0, vx, vy, vz, va,
              std::atan(vy / vz), std::int64_t{leg}, px, py, pz, fa, std::atan(py / pz),
              std::int64_t{5}, 0.1, std::string("converged")});
        }
        ++id;
      }
    }
    w.Close();
    return path;
  }
};

double YamlNumber(const std::string& text, const std::string& key) {
  const size_t at = text.find("\n" + key + ": ");
  if (at == std::string::npos) return std::nan("");
  return std::strtod(text.c_str() + at + key.size() + 3, nullptr);
}

TEST_F(FitBoxCli, FitsSyntheticTableAndWritesABoxTheSolverReads) {
  const fs::path data = WriteSynthetic();
  const fs::path out = dir_ / "out";
  const CliRun r = Landkit("fit-box --data " + data.string() + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("box x: b_max"), std::string::npos) << r.out;
  const std::string yaml = landkit::common::ReadText(out / "box_fitted.yaml");
  EXPECT_NEAR(YamlNumber(yaml, "b_max_x"), 0.18, 0.01) << yaml;
  EXPECT_NEAR(YamlNumber(yaml, "b_max_y"), 0.22, 0.01) << yaml;
  EXPECT_EQ(YamlNumber(yaml, "x_half"), 0.125);  // copied from the hand-tuned base box
  // Condition-level bootstrap standard errors beside the covariance ones (independent rows
  // here: the two agree within a factor ~1.5).
  EXPECT_NE(yaml.find("(bootstrap +- "), std::string::npos) << yaml;
  {
    std::ifstream in(out / "fit_params.csv");
    std::string header, line;
    std::getline(in, header);
    EXPECT_NE(header.find(",bootstrap_std_error"), std::string::npos) << header;
    int checked = 0;
    while (std::getline(in, line)) {
      if (line.rfind("box_x,b_max,", 0) != 0) continue;
      std::vector<double> v;
      std::stringstream ss(line);
      std::string cell;
      while (std::getline(ss, cell, ',')) v.push_back(std::strtod(cell.c_str(), nullptr));
      const double se = v[3], boot = v.back();
      EXPECT_GT(boot, se / 1.5) << line;
      EXPECT_LT(boot, se * 1.5) << line;
      ++checked;
    }
    EXPECT_EQ(checked, 1);
  }
  for (const char* f : {"fit_params.csv", "foot_angle.csv", "box_x.csv", "box_y.csv",
                        "box_curves.csv", "report.md", "manifest.json", "fit_box_foot_angle.gp"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  // The fitted box is accepted by the solver's loader (`solve --box-params`): a bad file would
  // make the solve exit 2 before solving.
  const CliRun s = Landkit("solve --vx 0.5 --vz -3 --budget 0.5 --box-params " +
                        (out / "box_fitted.yaml").string() + " --out " + (dir_ / "solve").string());
  EXPECT_NE(s.exit_code, 2) << s.err;
}

TEST_F(FitBoxCli, BadDataIsOneLineAndExitTwo) {
  std::ofstream(dir_ / "empty.csv") << "";
  std::ofstream(dir_ / "missing.csv") << "v_x,v_y\n1,2\n";
  {
    std::ofstream one(dir_ / "one.csv");
    one << "v_x,v_y,v_z,velocity_angle_x,leg,p_rel_x,p_rel_y,p_rel_z,foot_angle_x,status\n";
    for (int leg = 0; leg < 4; ++leg)
      one << "0.5,0,-3,-0.165,"<< leg << ",0.1,0.1,-0.3,-0.3,converged\n";
  }
  {
    std::ofstream nan(dir_ / "nan.csv");
    nan << "v_x,v_y,v_z,velocity_angle_x,leg,p_rel_x,p_rel_y,p_rel_z,foot_angle_x,status\n"
        << "nan,0,-3,nan,0,nan,nan,nan,nan,converged\n";
  }
  for (const char* f : {"empty.csv", "missing.csv", "one.csv", "nan.csv", "absent.csv"}) {
    const CliRun r = Landkit("fit-box --data " + (dir_ / f).string() + " --out " +
                          (dir_ / "bad").string());
    EXPECT_EQ(r.exit_code, 2) << f << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << f << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "bad" / "box_fitted.yaml")) << f;
  }
  EXPECT_EQ(Landkit("fit-box --data " + WriteSynthetic().string() + " --loss l1").exit_code, 2);
  EXPECT_EQ(Landkit("fit-box --data " + WriteSynthetic().string() + " --bootstrap 1").exit_code, 2);
}

}  // namespace

namespace {

// foot-sweep --quick: 5 real NLP solves with the wide box, then fit-box must read its table.
TEST_F(FitBoxCli, QuickFootSweepWritesATableFitBoxReads) {
  const fs::path out = dir_ / "sweep";
  const CliRun r = Landkit("foot-sweep --quick --budget 3 --out " + out.string());
  ASSERT_NE(r.exit_code, 2) << r.err;
  const landkit::fit::FootTable t = landkit::fit::ReadFootTable(out / "foot_table.csv");
  EXPECT_EQ(t.rows_read, 20);  // 5 conditions x 4 legs
  for (const landkit::fit::FootSample& s : t.rows) {
    EXPECT_LT(s.p_rel_z, 0.0);  // feet below the hips
    EXPECT_NEAR(s.foot_angle_x, std::atan(s.p_rel_x / s.p_rel_z), 1e-12);
  }
  std::cout << "foot-sweep --quick: " << t.rows.size() << " usable rows of 20\n";
}

}  // namespace

namespace {

std::vector<std::vector<std::string>> ReadCsv(const fs::path& p, std::vector<std::string>* header) {
  std::ifstream in(p);
  std::string line;
  std::vector<std::vector<std::string>> rows;
  bool first = true;
  while (std::getline(in, line)) {
    std::vector<std::string> cells(1);  // RFC 4180 quoting (checker messages may hold commas)
    bool quoted = false;
    for (size_t i = 0; i < line.size(); ++i) {
      const char ch = line[i];
      if (quoted && ch == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cells.back().push_back('"');
        ++i;
      } else if (ch == '"') {
        quoted = !quoted;
      } else if (ch == ',' && !quoted) {
        cells.emplace_back();
      } else {
        cells.back().push_back(ch);
      }
    }
    if (first) {
      *header = cells;
      first = false;
    } else {
      rows.push_back(cells);
    }
  }
  return rows;
}

size_t Col(const std::vector<std::string>& header, const std::string& name) {
  const auto it = std::find(header.begin(), header.end(), name);
  EXPECT_NE(it, header.end()) << name;
  return static_cast<size_t>(it - header.begin());
}

// box-validate: the same conditions are solved with the three boxes (real NLP solves), the
// widening each row reports is the box's b(v) of the body-frame velocity, and the summary has
// one row per box.
TEST_F(FitBoxCli, BoxValidateSolvesTheSameConditionsWithThreeBoxes) {
  const fs::path out = dir_ / "validate";
  const CliRun r = Landkit("box-validate --sample 2 --budget 3 --cpu-budget --seed 5 --out " +
                           out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("fitted vs hand"), std::string::npos) << r.out;
  std::vector<std::string> h;
  const auto rows = ReadCsv(out / "validate.csv", &h);
  ASSERT_EQ(rows.size(), 6u);
  std::map<std::string, int> per_box;
  std::map<std::string, std::string> condition_of;  // index -> roll,pitch,vx,vz text
  for (const auto& row : rows) {
    ASSERT_EQ(row.size(), h.size());
    const std::string box = row[Col(h, "box")];
    ++per_box[box];
    const std::string cond = row[Col(h, "roll")] + row[Col(h, "pitch")] + row[Col(h, "vx")] +
                             row[Col(h, "vz")];
    const std::string idx = row[Col(h, "index")];
    if (condition_of.count(idx)) {
      EXPECT_EQ(condition_of[idx], cond) << "index " << idx;
    }
    condition_of[idx] = cond;
    const double vbx = std::stod(row[Col(h, "v_body_x")]), vby = std::stod(row[Col(h, "v_body_y")]);
    const double bx = std::stod(row[Col(h, "b_x")]), by = std::stod(row[Col(h, "b_y")]);
    if (box == "none") {
      EXPECT_EQ(bx, 0.0);
      EXPECT_EQ(by, 0.0);
    } else if (box == "hand") {  // data/nlp/box_hand_tuned.yaml: 0.15, 0.25, v_max 2
      EXPECT_NEAR(bx, 0.15 * std::min(std::abs(vbx), 2.0) / 2.0, 1e-12);
      EXPECT_NEAR(by, 0.25 * std::min(std::abs(vby), 2.0) / 2.0, 1e-12);
    }
    EXPECT_GT(std::stoi(row[Col(h, "iterations")]), 0);
    EXPECT_GT(std::stod(row[Col(h, "cpu_time")]), 0.0);
  }
  EXPECT_EQ(per_box["hand"], 2);
  EXPECT_EQ(per_box["fitted"], 2);
  EXPECT_EQ(per_box["none"], 2);
  EXPECT_EQ(condition_of.size(), 2u);
  std::vector<std::string> sh;
  const auto summary = ReadCsv(out / "summary.csv", &sh);
  ASSERT_EQ(summary.size(), 3u);
  for (const auto& row : summary) EXPECT_EQ(row[Col(sh, "n")], "2");
  EXPECT_EQ(ReadCsv(out / "paired.csv", &sh).size(), 3u);
  for (const char* f : {"by_condition.csv", "manifest.json", "box_validate.gp"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
}

TEST_F(FitBoxCli, BoxValidateBadInputIsOneLineAndExitTwo) {
  for (const std::string& args : std::vector<std::string>{
           "--sample 0", "--fitted " + (dir_ / "absent.yaml").string(), "--start warm",
        "--budget -1"}) {
    const CliRun r = Landkit("box-validate " + args + " --out " + (dir_ / "bad").string());
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "bad" / "validate.csv")) << args;
  }
}

}  // namespace

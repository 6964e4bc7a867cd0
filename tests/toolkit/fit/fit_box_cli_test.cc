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
#include <random>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "toolkit/common/csv_writer.h"
#include "toolkit/fit/box_fit.h"

namespace {

namespace fs = std::filesystem;

struct CliRun {
  int exit_code;
  std::string out, err;
};

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class FitBoxCli : public ::testing::Test {
 protected:
  fs::path dir_ = fs::temp_directory_path() / ("landkit_fit_cli_" + std::to_string(::getpid()));
  void SetUp() override { fs::create_directories(dir_); }
  void TearDown() override { fs::remove_all(dir_); }

  CliRun Landkit(const std::string& args) {
    const std::string cmd = std::string(LANDKIT_BINARY) + " " + args + " >" +
                            (dir_ / "stdout.txt").string() + " 2>" + (dir_ / "stderr.txt").string();
    const int status = std::system(cmd.c_str());
    return {WEXITSTATUS(status), Slurp(dir_ / "stdout.txt"), Slurp(dir_ / "stderr.txt")};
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
  const std::string yaml = Slurp(out / "box_fitted.yaml");
  EXPECT_NEAR(YamlNumber(yaml, "b_max_x"), 0.18, 0.01) << yaml;
  EXPECT_NEAR(YamlNumber(yaml, "b_max_y"), 0.22, 0.01) << yaml;
  EXPECT_EQ(YamlNumber(yaml, "x_half"), 0.125);  // copied from the hand-tuned base box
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

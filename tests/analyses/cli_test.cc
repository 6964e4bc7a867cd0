// End-to-end tests of the `landkit` binary: exit codes, one-line errors, `model` output.
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/analyses/cli_run.h"
#include "tests/toolkit/common/test_dir.h"

namespace {

using landkit::testing::Lines;
using landkit::testing::ReadAll;
using landkit::testing::RunResult;

class Cli : public ::testing::Test {
 protected:
  RunResult Landkit(const std::string& args) { return landkit::testing::RunLandkit(args, dir_.path(), dir_.path()); }
  landkit::testing::TempDir dir_;
};

TEST_F(Cli, HelpListsSubcommands) {
  const RunResult r = Landkit("--help");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("model"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Subcommands"), std::string::npos) << r.out;
}

TEST_F(Cli, SubcommandHelpShowsCommonOptions) {
  const RunResult r = Landkit("model --help");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  for (const char* opt : {"--robot", "--config", "--out", "--seed"})
    EXPECT_NE(r.out.find(opt), std::string::npos) << opt << "\n" << r.out;
}

TEST_F(Cli, NoSubcommandIsAUsageError) {
  const RunResult r = Landkit("");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err.rfind("landkit: error: ", 0), 0u) << r.err;
}

TEST_F(Cli, UnknownOptionExits2WithOneLine) {
  const RunResult r = Landkit("model --no-such-option");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_EQ(r.err.rfind("landkit: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("--no-such-option"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

// An unknown subcommand is named, with the valid ones, whether or not --help follows it (CLI11
// alone would print the top-level help and exit 0 for `fly --help`).
TEST_F(Cli, UnknownSubcommandIsNamedAndExits2) {
  for (const std::string args : {"fly", "fly --help", "--help fly", "fly --seed 3", "fly model"}) {
    SCOPED_TRACE(args);
    const RunResult r = Landkit(args);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(Lines(r.err), 1) << r.err;
    EXPECT_EQ(r.err.rfind("landkit: error: unknown subcommand 'fly'", 0), 0u) << r.err;
    for (const char* valid : {"model", "solve", "drop", "euler-error", "fit-box", "box-validate"})
      EXPECT_NE(r.err.find(valid), std::string::npos) << valid << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
}

// A known subcommand after top-level flags is still found.
TEST_F(Cli, KnownSubcommandAfterTopLevelHelpShowsHelp) {
  const RunResult r = Landkit("model --help");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("--out"), std::string::npos) << r.out;
}

TEST_F(Cli, BadSeedExits2) {
  EXPECT_EQ(Landkit("model --seed minus-one").exit_code, 2);
  EXPECT_EQ(Landkit("model --seed -1").exit_code, 2);
  EXPECT_EQ(Landkit("model --seed 18446744073709551616").exit_code, 2);  // 2^64
  EXPECT_EQ(Landkit("model --seed 1.5").exit_code, 2);
  const RunResult max = Landkit("model --seed 18446744073709551615 --out max");
  EXPECT_EQ(max.exit_code, 0) << max.err;
  std::ifstream mf(dir_.path() / "max" / "manifest.json");
  ASSERT_TRUE(mf.good());
  EXPECT_EQ(nlohmann::json::parse(mf).at("seed").get<std::uint64_t>(), 18446744073709551615ull);
}

TEST_F(Cli, BadRobotDirExits2WithOneLine) {
  const RunResult r = Landkit("model --robot /nonexistent/robot_dir");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_EQ(r.err.rfind("landkit: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("/nonexistent/robot_dir"), std::string::npos) << r.err;
}

TEST_F(Cli, RobotDirWithoutFilesExits2WithOneLine) {
  std::filesystem::create_directories(dir_.path() / "empty_robot");
  const RunResult r = Landkit("model --robot empty_robot");
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_EQ(r.err.rfind("landkit: error: ", 0), 0u) << r.err;
}

TEST_F(Cli, ModelRejectsConfigFile) {
  std::ofstream(dir_.path() / "c.yaml") << "robot: x\n";
  const RunResult r = Landkit("model --config c.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--config"), std::string::npos) << r.err;
}

TEST_F(Cli, VersionExits0) {
  const RunResult r = Landkit("--version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("landkit "), std::string::npos) << r.out;
}

// Runs from a scratch directory: the default robot dir is found in the source tree compiled in.
TEST_F(Cli, ModelPrintsTotalMass) {
  const RunResult r = Landkit("model");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex(R"(total mass\s+([0-9.]+) kg)"))) << r.out;
  // The robot files (data/robots/mini_cheetah/README.md): 3.3 + 4 (0.54 + 0.634 + 0.064) + 12 x 0.055 rotors = 8.912 kg.
  EXPECT_NEAR(std::stod(m[1].str()), 8.912, 5e-3) << r.out;
  EXPECT_NE(r.out.find("SRBM"), std::string::npos);
  EXPECT_TRUE(r.err.empty()) << r.err;
  // Without --out nothing is written.
  EXPECT_FALSE(std::filesystem::exists(dir_.path() / "out"));
}

TEST_F(Cli, ModelWithOutWritesJsonCsvAndManifest) {
  const RunResult r = Landkit("model --out res --seed 5");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto res = dir_.path() / "res";
  std::ifstream mj(res / "model.json");
  ASSERT_TRUE(mj.good());
  const nlohmann::json model = nlohmann::json::parse(mj);
  EXPECT_NEAR(model.at("total_mass").get<double>(), 8.912, 5e-3);
  EXPECT_EQ(model.at("bodies").size(), 13u);
  EXPECT_NEAR(model.at("srbm").at("mass").get<double>(), model.at("total_mass").get<double>(), 1e-12);
  EXPECT_EQ(model.at("joint_types").size(), 3u);

  const std::string csv = ReadAll(res / "bodies.csv");
  EXPECT_EQ(Lines(csv), 14) << csv;  // header + 13 bodies
  EXPECT_EQ(csv.rfind("index,body,parent,joint,mass,", 0), 0u) << csv;

  std::ifstream mf(res / "manifest.json");
  ASSERT_TRUE(mf.good());
  const nlohmann::json manifest = nlohmann::json::parse(mf);
  EXPECT_EQ(manifest.at("command"), "model");
  EXPECT_EQ(manifest.at("seed"), 5u);
  EXPECT_EQ(manifest.at("command_line").back(), "5");
  EXPECT_TRUE(manifest.at("config").contains("robot_dir"));
  EXPECT_TRUE(manifest.at("versions").contains("ipopt"));
  EXPECT_EQ(manifest.at("outputs"), nlohmann::json({"model.json", "bodies.csv", "manifest.json"}));
}

TEST_F(Cli, OutPathBlockedByAFileExits2) {
  std::ofstream(dir_.path() / "blocked") << "x";
  const RunResult r = Landkit("model --out blocked");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
}

}  // namespace

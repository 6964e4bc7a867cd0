// `landkit dataset` end to end (the built binary, real solves): a tiny run on two worker
// processes, the dataset it writes against samples.csv, a resume after records were lost, and
// the refusals (a resume with other options, bad input).
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "solvers/planning/landing_nlp.h"
#include "solvers/planning/warmstart/plan_vector.h"
#include "tests/analyses/cli_run.h"
#include "tests/toolkit/common/test_dir.h"
#include "toolkit/learn/dataset.h"

namespace landkit::analyses {
namespace {

namespace fs = std::filesystem;
using landkit::testing::ReadAll;
using landkit::testing::RunLandkit;

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int Col(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  }
};

Table ReadCsv(const fs::path& path) {
  std::ifstream in(path);
  Table t;
  std::string line;
  if (std::getline(in, line)) t.header = landkit::testing::SplitCsvLine(line);
  while (std::getline(in, line)) t.rows.push_back(landkit::testing::SplitCsvLine(line));
  return t;
}

std::vector<std::string> ReadLines(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

class DatasetCli : public ::testing::Test {
 protected:
  // The four-condition run the tests compare against, made once per test process (ctest runs
  // each test in its own process) and removed after the suite.
  struct TinyRun {
    fs::path dir;
    landkit::testing::RunResult result;
  };
  static const TinyRun& Tiny() {
    if (tiny_ == nullptr) {
      tiny_ = new TinyRun;
      tiny_->dir = fs::temp_directory_path() / ("landkit_dataset_tiny_" + std::to_string(::getpid()));
      fs::remove_all(tiny_->dir);
      fs::create_directories(tiny_->dir);
      tiny_->result = RunLandkit("dataset --samples 4 --jobs 2 --seed 3 --cpu-budget --out '" +
                                     (tiny_->dir / "out").string() + "'",
                                 LANDKIT_SOURCE_DIR, tiny_->dir, "OMP_NUM_THREADS=1 ");
      tiny_->dir /= "out";
    }
    return *tiny_;
  }
  static void TearDownTestSuite() {
    if (tiny_ == nullptr) return;
    std::error_code ec;
    fs::remove_all(tiny_->dir.parent_path(), ec);
    delete tiny_;
    tiny_ = nullptr;
  }
  landkit::testing::RunResult Run(const std::string& args) {
    return RunLandkit(args, LANDKIT_SOURCE_DIR, dir_.path(), "OMP_NUM_THREADS=1 ");
  }
  std::string Out(const std::string& name) { return "'" + (dir_.path() / name).string() + "'"; }
  // data/nlp/default.yaml as `name` in the test directory, with `from` replaced by `to` (the box
  // file it names is copied beside it).
  std::string NlpConfig(const std::string& name, const std::string& from, const std::string& to) {
    const fs::path nlp_dir = fs::path(LANDKIT_SOURCE_DIR) / "data/nlp";
    if (!fs::exists(dir_.path() / "box_hand_tuned.yaml"))
      fs::copy_file(nlp_dir / "box_hand_tuned.yaml", dir_.path() / "box_hand_tuned.yaml");
    std::string yaml = ReadAll(nlp_dir / "default.yaml");
    const std::size_t at = yaml.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) yaml.replace(at, from.size(), to);
    std::ofstream(dir_.path() / name) << yaml;
    return Out(name);
  }
  landkit::testing::TempDir dir_;
  static inline TinyRun* tiny_ = nullptr;
};

TEST_F(DatasetCli, TinyRunKeepsExactlyTheOkSamples) {
  const TinyRun& run = Tiny();
  ASSERT_EQ(run.result.exit_code, 0) << run.result.err;
  const Table samples = ReadCsv(run.dir / "samples.csv");
  ASSERT_EQ(samples.rows.size(), 4u);
  const int c_id = samples.Col("id"), c_status = samples.Col("status"), c_checker = samples.Col("checker_ok"),
            c_kept = samples.Col("kept"), c_z = samples.Col("z_roll"), c_iter = samples.Col("iterations");
  ASSERT_GE(c_id, 0);
  ASSERT_GE(c_status, 0);
  ASSERT_GE(c_checker, 0);
  ASSERT_GE(c_kept, 0);
  ASSERT_GE(c_z, 0);
  ASSERT_GE(c_iter, 0);
  std::vector<std::int64_t> ok_ids;
  for (std::size_t i = 0; i < samples.rows.size(); ++i) {
    const auto& row = samples.rows[i];
    EXPECT_EQ(row[c_id], std::to_string(i));
    const bool ok = row[c_status] == "converged" && row[c_checker] == "1";
    EXPECT_EQ(row[c_kept], ok ? "1" : "0");
    EXPECT_GT(std::stoi(row[c_iter]), 0);
    if (ok) ok_ids.push_back(static_cast<std::int64_t>(i));
  }
  EXPECT_GE(ok_ids.size(), 1u) << "no condition of the tiny run converged";
  EXPECT_EQ(ReadCsv(run.dir / "failures.csv").rows.size(), 4u - ok_ids.size());

  const learn::WarmStartDataset d = learn::ReadWarmStartDataset((run.dir / "dataset.lkds").string());
  solvers::LandingNlpOptions nlp = solvers::LoadLandingNlpOptions(LANDKIT_SOURCE_DIR "/data/nlp/default.yaml");
  solvers::CheckPlanVectorMeta(d.meta, nlp, "dataset.lkds");  // throws on a mismatch
  const int n_out = solvers::PlanVectorSize(nlp);
  EXPECT_EQ(n_out, 972);
  EXPECT_EQ(d.ids, ok_ids);
  ASSERT_EQ(d.inputs.rows(), static_cast<Eigen::Index>(ok_ids.size()));
  ASSERT_EQ(d.inputs.cols(), 9);
  ASSERT_EQ(d.outputs.cols(), n_out);
  EXPECT_EQ(d.meta["generation"]["seed"], 3);
  EXPECT_EQ(d.meta["generation"]["samples"], 4);
  EXPECT_EQ(d.meta["generation"]["start"], "two_stage");
  EXPECT_EQ(d.meta["generation"]["counts"]["kept"], static_cast<int>(ok_ids.size()));
  EXPECT_EQ(d.input_std(2), 1.0);  // the heading-frame yaw: always 0, floored spread
  for (Eigen::Index r = 0; r < d.inputs.rows(); ++r) {
    const auto& row = samples.rows[static_cast<std::size_t>(d.ids[r])];
    for (int j = 0; j < 9; ++j) EXPECT_EQ(d.inputs(r, j), std::stod(row[c_z + j])) << r << " " << j;
    EXPECT_EQ(d.inputs(r, 2), 0.0);
    // y is the heading-frame plan: knot 0 holds the condition, x0 = [p, Theta, omega, v],
    // with yaw 0 and v rotated like z.
    const solvers::LandingPlan plan =
        solvers::UnflattenPlan(std::vector<double>(d.outputs.row(r).begin(), d.outputs.row(r).end()), nlp);
    for (int j = 0; j < 9; ++j) EXPECT_NEAR(plan.x(3 + j, 0), d.inputs(r, j), 1e-9) << r << " " << j;
  }
  const nlohmann::json manifest = nlohmann::json::parse(ReadAll(run.dir / "manifest.json"));
  EXPECT_EQ(manifest["results"]["kept"], static_cast<int>(ok_ids.size()));
  EXPECT_EQ(manifest["results"]["dataset_bytes"], fs::file_size(run.dir / "dataset.lkds"));
  EXPECT_GT(manifest["results"]["cpu_s_solves"].get<double>(), 0.0);
  EXPECT_EQ(ReadLines(run.dir / "records.jsonl").size(), 4u);
}

TEST_F(DatasetCli, ResumeAfterLostRecordsReproducesTheDataset) {
  const TinyRun& run = Tiny();
  ASSERT_EQ(run.result.exit_code, 0) << run.result.err;
  const fs::path part = dir_.path() / "part";
  fs::create_directories(part);
  fs::copy_file(run.dir / "meta.json", part / "meta.json");
  // Keep two of the four records, and a last line cut short as by a kill.
  const std::vector<std::string> lines = ReadLines(run.dir / "records.jsonl");
  ASSERT_EQ(lines.size(), 4u);
  {
    std::ofstream out(part / "records.jsonl");
    out << lines[1] << "\n" << lines[3] << "\n" << lines[0].substr(0, lines[0].size() / 2);
  }
  const auto r = Run("dataset --samples 4 --jobs 2 --seed 3 --cpu-budget --resume --out " + Out("part"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("2 already done (a partial last line dropped)"), std::string::npos) << r.err;
  EXPECT_EQ(ReadLines(part / "records.jsonl").size(), 4u);
  const learn::WarmStartDataset a = learn::ReadWarmStartDataset((run.dir / "dataset.lkds").string());
  const learn::WarmStartDataset b = learn::ReadWarmStartDataset((part / "dataset.lkds").string());
  EXPECT_EQ(a.ids, b.ids);
  EXPECT_EQ(a.meta, b.meta);
  EXPECT_TRUE(a.inputs == b.inputs);
  ASSERT_EQ(a.outputs.rows(), b.outputs.rows());
  ASSERT_EQ(a.outputs.cols(), b.outputs.cols());
  EXPECT_EQ((a.outputs - b.outputs).cwiseAbs().maxCoeff(), 0.0) << "the re-solved plans differ";
  EXPECT_TRUE(a.output_std == b.output_std);

  // A resume with nothing left to do rewrites the same dataset.
  const auto again = Run("dataset --samples 4 --jobs 2 --seed 3 --cpu-budget --resume --out " + Out("part"));
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.err.find("4 already done"), std::string::npos) << again.err;
  EXPECT_EQ(ReadAll(part / "dataset.lkds"), ReadAll(run.dir / "dataset.lkds"));
}

TEST_F(DatasetCli, ResumeWithOtherOptionsIsRefused) {
  const TinyRun& run = Tiny();
  ASSERT_EQ(run.result.exit_code, 0) << run.result.err;
  const fs::path part = dir_.path() / "part";
  fs::create_directories(part);
  fs::copy_file(run.dir / "meta.json", part / "meta.json");
  fs::copy_file(run.dir / "records.jsonl", part / "records.jsonl");
  const std::string records = ReadAll(part / "records.jsonl");

  // Another NLP config (a different terminal height reference): same grid, other optimum.
  auto r = Run("dataset --samples 4 --jobs 2 --seed 3 --cpu-budget --resume --config " +
               NlpConfig("other.yaml", "z_ref: 0.25", "z_ref: 0.30") + " --out " + Out("part"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(landkit::testing::Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("landkit: error: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("meta.json"), std::string::npos) << r.err;
  // The same options from a copy of the default file resume (nothing left to solve).
  r = Run("dataset --samples 4 --jobs 2 --seed 3 --cpu-budget --resume --config " +
          NlpConfig("same.yaml", "z_ref: 0.25", "z_ref: 0.25") + " --out " + Out("part"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("4 already done"), std::string::npos) << r.err;

  // Another grid: CheckPlanVectorMeta names the field.
  r = Run("dataset --samples 4 --seed 3 --cpu-budget --resume --config " +
          NlpConfig("grid.yaml", "0.05, 0.05, 0.1, 0.2]", "0.05, 0.05, 0.1, 0.3]") + " --out " + Out("part"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("meta.json: dt: differs"), std::string::npos) << r.err;

  // Another seed, sample count or start.
  for (const char* args : {"--samples 4 --seed 4 --cpu-budget", "--samples 5 --seed 3 --cpu-budget",
                                  "--samples 4 --seed 3 --cpu-budget --start cold", "--samples 4 --seed 3"}) {
    r = Run(std::string("dataset ") + args + " --resume --out " + Out("part"));
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find("--resume"), std::string::npos) << args << ": " << r.err;
  }
  EXPECT_EQ(ReadAll(part / "records.jsonl"), records);  // nothing was touched
}

TEST_F(DatasetCli, BadInputExits2WithOneLineAndWritesNothing) {
  std::ofstream(dir_.path() / "bad.yaml") << "dt: [0.1\n";
  const std::string unknown = NlpConfig("unknown.yaml", "z_ref: 0.25", "z_ref: 0.25\nsurprise: 1");
  for (const std::string& args :
       {std::string("--samples 0"), std::string("--samples -3"), std::string("--start warm"),
        std::string("--start sideways"), std::string("--ranges moon"), std::string("--budget 0"),
        std::string("--bogus"), std::string("--config ") + Out("bad.yaml"),
        "--config " + unknown, std::string("--config ") + Out("missing.yaml"),
        std::string("--jobs -1")}) {
    const auto r = Run("dataset " + args + " --out " + Out("never"));
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_EQ(landkit::testing::Lines(r.err), 1) << args << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir_.path() / "never")) << args;
  }
  const auto r = Run("dataset --config " + unknown + " --out " + Out("never"));
  EXPECT_NE(r.err.find("surprise"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace landkit::analyses

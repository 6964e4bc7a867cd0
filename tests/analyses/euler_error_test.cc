// End-to-end test of `landkit euler-error`: a two-condition run solves, analyses and writes
// every promised file; a forward-Euler plan's own one-step Euler error is at the NLP's
// tolerance level while the continuous SRBM is measurably off; bad input exits 2.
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

#include "analyses/euler_error_command.h"
#include "tests/common/enum_spelling_check.h"
#include "toolkit/common/text_file.h"

namespace {

std::string ReadAll(const std::filesystem::path& p) {
  return landkit::common::TryReadText(p).value_or(std::string());
}

TEST(EulerErrorCliTest, EveryAnalysisHasOneSpelling) {
  using landkit::analyses::EulerAnalysis;
  landkit::testing::ExpectCompleteSpellings(
      landkit::analyses::kEulerAnalysisNames,
      {EulerAnalysis::kSrbm, EulerAnalysis::kConvergence, EulerAnalysis::kFull});
}

TEST(EulerErrorCliTest, SmallSampleWritesTheFiles) {
  const std::filesystem::path out =
      std::filesystem::temp_directory_path() / ("landkit_euler_error_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(out);
  const std::string cmd = std::string("cd ") + LANDKIT_SOURCE_DIR + " && OMP_NUM_THREADS=1 " +
                          LANDKIT_BINARY + " euler-error --sample 2 --seed 3 " +
                          "--transcriptions forward_euler,trapezoidal --out " + out.string() +
                          " > " + (out.string() + ".stdout") + " 2> " + (out.string() + ".stderr");
  const int status = std::system(cmd.c_str());
  ASSERT_EQ(WEXITSTATUS(status), 0) << ReadAll(out.string() + ".stderr");
  for (const char* f : {"knot_errors.csv", "plans.csv", "convergence.csv", "error_vs_t.csv",
                        "error_vs_dt.csv", "final_error_hist.csv", "summary.json",
                        "manifest.json"}) {
    EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
  }
  const nlohmann::json s = nlohmann::json::parse(ReadAll(out / "summary.json"));
  EXPECT_EQ(s.at("plans").get<int>(), 4);
  ASSERT_GE(s.at("analysed").get<int>(), 1);
  const nlohmann::json& fe = s.at("transcriptions").at("forward_euler");
  if (fe.at("analysed").get<int>() > 0) {
    // Each knot of a forward-Euler plan is one Euler step of the previous one, to within the
    // dynamics constraint tolerance (1e-4 of Ipopt's scaled problem): far below the
    // continuous-dynamics error the analysis reports for the same plan.
    const double self = fe.at("euler_self_max_orientation").at("max").get<double>();
    const double cont = fe.at("max_orientation_zoh_interval").at("median").get<double>();
    EXPECT_LT(self, 1e-3);
    EXPECT_GT(cont, 10 * self);
    // (No order check here: solved plans are impulsive and m = 1..8 is pre-asymptotic for
    // them, measured 0.39 on one; the order 1 +- 0.1 check on a smooth plan is in
    // plan_rollout_test.)
  }
  // Every transcription asked for is analysed side by side, with the full-plant variants.
  EXPECT_TRUE(s.at("transcriptions").contains("trapezoidal"));
  for (const auto& [name, tr] : s.at("transcriptions").items()) {
    if (tr.at("analysed").get<int>() == 0) continue;
    for (const char* m : {"final_orientation_full", "max_orientation_full_interval",
                          "final_orientation_full_footholds"}) {
      const double med = tr.at(m).at("median").get<double>();
      EXPECT_TRUE(std::isfinite(med)) << name << " " << m;
      EXPECT_GE(med, 0.0) << name << " " << m;
    }
  }
  // Headers of the per-knot file.
  const std::string knots = ReadAll(out / "knot_errors.csv");
  EXPECT_EQ(knots.rfind("plan,transcription,k,t,zoh_open_position", 0), 0u);
  EXPECT_NE(knots.find(",full_interval_orientation,"), std::string::npos);
  EXPECT_NE(knots.find(",full_footholds_orientation,"), std::string::npos);
  std::filesystem::remove_all(out);
}

// Bad input: exit 2 with one `landkit: error:` line on stderr, nothing solved.
TEST(EulerErrorCliTest, BadInputExitsTwoWithOneLine) {
  const std::string base = std::filesystem::temp_directory_path() /
                           ("landkit_euler_error_bad_" + std::to_string(::getpid()));
  const std::vector<std::string> bad = {
      "--sample 0",
      "--sample 2 --transcriptions nonsense",
      "--sample 2 --analyses srbm,bogus",
      "--sample 2 --method rk45",
      "--sample 2 --rtol -1",
      "--sample 2 --repeat -3",
      "--plans /nonexistent/landkit/plans",
      "--sample 2 --plans /tmp",
      "--sample two",
  };
  for (const std::string& args : bad) {
    const std::string err = base + ".stderr";
    const std::string cmd = std::string("cd ") + LANDKIT_SOURCE_DIR + " && " + LANDKIT_BINARY +
                            " euler-error " + args + " --out " + base + " > /dev/null 2> " + err;
    const int status = std::system(cmd.c_str());
    EXPECT_EQ(WEXITSTATUS(status), 2) << args;
    const std::string text = ReadAll(err);
    EXPECT_EQ(text.rfind("landkit: error: ", 0), 0u) << args << ": " << text;
    EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << args << ": " << text;
  }
  std::filesystem::remove_all(base);
  std::filesystem::remove(base + ".stderr");
}

}  // namespace

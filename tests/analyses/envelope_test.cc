// `landkit envelope` end to end (the built binary) and the state-estimate error model in process.
// Sweeps here are tiny and short (PD drops of 1 s simulated cost ~0.05 s CPU); one landing-stack
// drop runs end to end.
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "analyses/drop_config.h"
#include "analyses/envelope_spec.h"
#include "analyses/estimate_error.h"
#include "plant/rotation.h"
#include "tests/analyses/cli_run.h"
#include "tests/common/enum_spelling_check.h"
#include "tests/toolkit/common/test_dir.h"
#include "toolkit/common/error.h"

namespace landkit::analyses {
namespace {

namespace fs = std::filesystem;
using landkit::testing::ReadAll;
using landkit::testing::RunLandkit;

constexpr int kNondeterministic = 3;  // trailing machine-dependent columns of results.csv

// Data lines of results.csv with the machine-dependent trailing columns removed.
std::vector<std::string> DeterministicRows(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::vector<std::string> rows;
  bool header = true;
  while (std::getline(in, line)) {
    if (header) {
      header = false;
      continue;
    }
    std::vector<std::string> cells = landkit::testing::SplitCsvLine(line);
    std::string kept;
    for (std::size_t i = 0; i + kNondeterministic < cells.size(); ++i) kept += cells[i] + ",";
    rows.push_back(kept);
  }
  return rows;
}

int DataRows(const fs::path& csv) {
  const std::string text = ReadAll(csv);
  return std::max(0, landkit::testing::Lines(text) - 1);
}

class EnvelopeCli : public ::testing::Test {
 protected:
  fs::path Spec(const std::string& name, const std::string& body) {
    const fs::path p = dir_.path() / (name + ".yaml");
    std::ofstream(p) << "description: " << name << "\nbase: " << LANDKIT_SOURCE_DIR
                     << "/data/scenarios/drop_default.yaml\n"
                     << body;
    return p;
  }
  // 2 x 2 grid, PD only, 1 s simulated.
  fs::path TinyGrid() {
    return Spec("tiny", "mode: grid\naxes:\n  - {name: height, min: 0.4, max: 0.6, count: 2}\n"
                        "  - {name: pitch, min: -0.1, max: 0.1, count: 2}\ncontrollers: [pd]\n"
                        "duration: 1.0\nclaims:\n  - {name: low, axis: height, min: 0, max: 0.45, "
                        "required_success: 0.5}\n");
  }
  // 12 PD conditions of a random sample (long enough to be killed part way).
  fs::path RandomPd() {
    return Spec("random", "mode: random\nsamples: 12\naxes:\n  - {name: height, min: 0.3, max: 1.0}\n"
                          "  - {name: roll, min: -0.3, max: 0.3}\ncontrollers: [pd]\nduration: 1.5\n");
  }
  landkit::testing::RunResult Run(const std::string& args) {
    return RunLandkit(args, LANDKIT_SOURCE_DIR, dir_.path(), "OMP_NUM_THREADS=1 ");
  }
  landkit::testing::TempDir dir_;
};

TEST_F(EnvelopeCli, TinyGridRunsEndToEnd) {
  const fs::path out = dir_.path() / "grid";
  const auto r = Run("envelope --spec '" + TinyGrid().string() + "' --jobs 2 --out '" + out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("4/4 done"), std::string::npos) << r.err;
  EXPECT_EQ(DataRows(out / "results.csv"), 4);
  const auto rows = DeterministicRows(out / "results.csv");
  ASSERT_EQ(rows.size(), 4u);
  // Sorted by condition once complete; grid order: height slowest.
  for (int i = 0; i < 4; ++i) EXPECT_EQ(rows[i].substr(0, rows[i].find(',')), std::to_string(i));
  const nlohmann::json s = nlohmann::json::parse(ReadAll(out / "summary.json"));
  EXPECT_EQ(s["controllers"]["pd"]["overall"]["drops"], 4);
  EXPECT_TRUE(s["complete"].get<bool>());
  const nlohmann::json& claim = s["controllers"]["pd"]["claims"][0];
  EXPECT_EQ(claim["drops"], 2);  // the two 0.4 m conditions
  const double lo = s["controllers"]["pd"]["overall"]["ci95"][0];
  const double hi = s["controllers"]["pd"]["overall"]["ci95"][1];
  const double p = s["controllers"]["pd"]["overall"]["rate"];
  EXPECT_LE(lo, p);
  EXPECT_GE(hi, p);
  EXPECT_GT(hi - lo, 0.2);  // four drops cannot pin a rate down
  for (const char* f : {"sweep.json", "manifest.json", "curve_height.gp", "curve_pitch.gp",
                        "heatmap_pd.gp", "heatmap_pd.csv"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_NE(r.out.find("pd"), std::string::npos);
}

TEST_F(EnvelopeCli, OneLandingStackDropEndToEnd) {
  const fs::path spec = Spec("landing", "mode: grid\naxes:\n  - {name: height, min: 0.5, max: 0.5, count: 1}\n"
                                        "controllers: [landing]\nduration: 1.0\n");
  const fs::path out = dir_.path() / "landing";
  const auto r = Run("envelope --spec '" + spec.string() + "' --jobs 1 --no-plots --out '" + out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(out / "results.csv");
  std::string header, row;
  std::getline(in, header);
  std::getline(in, row);
  const auto h = landkit::testing::SplitCsvLine(header);
  const auto c = landkit::testing::SplitCsvLine(row);
  ASSERT_EQ(h.size(), c.size());
  auto cell = [&](const std::string& name) {
    for (std::size_t i = 0; i < h.size(); ++i)
      if (h[i] == name) return c[i];
    return std::string("<missing>");
  };
  EXPECT_EQ(cell("controller"), "landing");
  EXPECT_EQ(cell("latency_mode"), "fixed");
  EXPECT_GE(std::stoi(cell("plans_requested")), 1);
  EXPECT_GE(std::stoi(cell("plans_feasible")), 1);
  EXPECT_TRUE(std::isfinite(std::stod(cell("td_detected_fr_s"))));
  EXPECT_NE(cell("outcome"), "no_plan");
  EXPECT_NE(cell("outcome"), "diverged");
  // The detection and plan-switch columns: the first ground contact is a foot's (0.5 m level
  // release), no leg was detected before it, and the command moves at most by the airborne
  // rate limit at a switch (8 rad/s x 2 ms = 0.016 rad).
  const double t_ground = std::stod(cell("first_ground_contact_s"));
  double t_foot = 1e9;
  for (const char* l : {"fr", "fl", "hr", "hl"}) {
    const double t = std::stod(cell(std::string("td_true_") + l + "_s"));
    if (std::isfinite(t)) t_foot = std::min(t_foot, t);
  }
  EXPECT_DOUBLE_EQ(t_ground, t_foot);
  EXPECT_EQ(cell("td_false_in_flight"), "0");
  EXPECT_GE(std::stod(cell("max_goal_change_at_switch_rad")), 0.0);
  const double step = std::stod(cell("max_q_des_step_at_switch_rad"));
  EXPECT_GE(step, 0.0);
  EXPECT_LE(step, 0.0161);
  // The manifest records the controller's options as the drops used them.
  const nlohmann::json m = nlohmann::json::parse(ReadAll(out / "manifest.json"));
  const nlohmann::json& landing = m["config"]["controllers_in_effect"]["landing"];
  EXPECT_EQ(landing["latency_mode"], "fixed");
  EXPECT_DOUBLE_EQ(landing["planner"]["nlp"]["knee_min_height_override"]["controller_value"].get<double>(), 0.04);
  EXPECT_EQ(landing["planner"]["ipopt"]["option_file_name"], "");
  EXPECT_TRUE(landing["wbc"].contains("qp"));
}

TEST_F(EnvelopeCli, KilledAndResumedGivesTheSameRows) {
  const fs::path spec = RandomPd();
  const fs::path whole = dir_.path() / "whole";
  ASSERT_EQ(Run("envelope --spec '" + spec.string() + "' --jobs 1 --no-plots --out '" + whole.string() + "'").exit_code, 0);
  const auto expected = DeterministicRows(whole / "results.csv");
  ASSERT_EQ(expected.size(), 12u);

  const fs::path part = dir_.path() / "part";
  const std::string cmd = "cd '" LANDKIT_SOURCE_DIR "' && OMP_NUM_THREADS=1 '" LANDKIT_BINARY
                          "' envelope --spec '" + spec.string() + "' --jobs 1 --no-plots --out '" +
                          part.string() + "' >/dev/null 2>&1 & echo $!";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  int pid = 0;
  ASSERT_EQ(std::fscanf(p, "%d", &pid), 1);
  pclose(p);
  int rows_at_kill = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline) {
    if (fs::exists(part / "results.csv")) rows_at_kill = DataRows(part / "results.csv");
    if (rows_at_kill >= 3) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  rows_at_kill = DataRows(part / "results.csv");
  ASSERT_GE(rows_at_kill, 3);
  ASSERT_LT(rows_at_kill, 12) << "the run finished before it could be killed";
  // A line cut short by the kill: resume must drop it.
  std::ofstream(part / "results.csv", std::ios::app) << "7,pd,0.5";

  const auto r = Run("envelope --spec '" + spec.string() + "' --jobs 1 --no-plots --resume --out '" + part.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find(std::to_string(rows_at_kill) + " already done"), std::string::npos) << r.err;
  EXPECT_EQ(DeterministicRows(part / "results.csv"), expected);

  // Resuming into a directory of another sweep is refused.
  const auto other = Run("envelope --spec '" + TinyGrid().string() + "' --resume --out '" + part.string() + "'");
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_NE(other.err.find("different sweep"), std::string::npos) << other.err;
}

TEST_F(EnvelopeCli, ShardsMergeToTheUnshardedRun) {
  const fs::path spec = RandomPd();
  const fs::path whole = dir_.path() / "whole", s0 = dir_.path() / "s0", s1 = dir_.path() / "s1",
                 merged = dir_.path() / "merged";
  ASSERT_EQ(Run("envelope --spec '" + spec.string() + "' --jobs 2 --no-plots --out '" + whole.string() + "'").exit_code, 0);
  ASSERT_EQ(Run("envelope --spec '" + spec.string() + "' --shard 0/2 --jobs 1 --no-plots --out '" + s0.string() + "'").exit_code, 0);
  ASSERT_EQ(Run("envelope --spec '" + spec.string() + "' --shard 1/2 --jobs 1 --no-plots --out '" + s1.string() + "'").exit_code, 0);
  EXPECT_EQ(DataRows(s0 / "results.csv"), 6);
  EXPECT_EQ(DataRows(s1 / "results.csv"), 6);
  const auto m = Run("envelope merge --no-plots --out '" + merged.string() + "' '" + s0.string() + "' '" + s1.string() + "'");
  ASSERT_EQ(m.exit_code, 0) << m.err;
  EXPECT_EQ(DeterministicRows(merged / "results.csv"), DeterministicRows(whole / "results.csv"));
  EXPECT_TRUE(fs::exists(merged / "summary.json"));

  const auto missing = Run("envelope merge --out '" + (dir_.path() / "m2").string() + "' '" + s0.string() + "'");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("missing"), std::string::npos) << missing.err;
  const auto doubled = Run("envelope merge --out '" + (dir_.path() / "m3").string() + "' '" + s0.string() +
                           "' '" + s1.string() + "' '" + s0.string() + "'");
  EXPECT_EQ(doubled.exit_code, 2);
  EXPECT_NE(doubled.err.find("more than once"), std::string::npos) << doubled.err;
}

#ifdef LANDKIT_TEST_MPI
TEST_F(EnvelopeCli, MpiTwoRanksGiveTheRowsOfOneJob) {
  const fs::path spec = RandomPd();
  const fs::path one = dir_.path() / "one", mpi = dir_.path() / "mpi";
  ASSERT_EQ(Run("envelope --spec '" + spec.string() + "' --jobs 1 --no-plots --out '" + one.string() + "'").exit_code, 0);
  const std::string cmd = "cd '" LANDKIT_SOURCE_DIR "' && mpirun --oversubscribe --allow-run-as-root -np 2 "
                          "-x OMP_NUM_THREADS=1 '" LANDKIT_BINARY "' envelope --mpi --spec '" +
                          spec.string() + "' --no-plots --out '" + mpi.string() + "' >'" +
                          (dir_.path() / "mpi.out").string() + "' 2>&1";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << ReadAll(dir_.path() / "mpi.out");
  EXPECT_EQ(DeterministicRows(mpi / "results.csv"), DeterministicRows(one / "results.csv"));
  const nlohmann::json s = nlohmann::json::parse(ReadAll(mpi / "summary.json"));
  EXPECT_EQ(s["workers"], 2);
  EXPECT_EQ(s["executor"], "mpi");
}
#endif

TEST_F(EnvelopeCli, MalformedSpecsExit2WithOneLineAndWriteNothing) {
  const std::string grid = "mode: grid\ncontrollers: [pd]\naxes:\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"unknown_axis", grid + "  - {name: altitude, min: 0.5, max: 1.0, count: 2}\n"},
      {"unknown_mode", "mode: sobol\ncontrollers: [pd]\nsamples: 2\n"},
      {"empty_range", grid + "  - {name: height, min: 1.0, max: 0.5, count: 2}\n"},
      {"count_zero", grid + "  - {name: height, min: 0.5, max: 1.0, count: 0}\n"},
      {"nan_bound", grid + "  - {name: height, min: .nan, max: 1.0, count: 2}\n"},
      {"three_axes", grid + "  - {name: height, min: 0.5, max: 1.0, count: 2}\n"
                            "  - {name: roll, min: 0, max: 0.1, count: 2}\n"
                            "  - {name: yaw, min: 0, max: 0.1, count: 2}\n"},
      {"singular_pitch", grid + "  - {name: pitch, min: 0, max: 1.6, count: 3}\n"},
      {"zero_samples", "mode: random\nsamples: 0\n"},
      {"unknown_key", grid + "  - {name: height, min: 0.5, max: 1.0, count: 2, step: 1}\n"},
  };
  for (const auto& [name, body] : cases) {
    const fs::path out = dir_.path() / ("out_" + name);
    const auto r = Run("envelope --spec '" + Spec(name, body).string() + "' --out '" + out.string() + "'");
    EXPECT_EQ(r.exit_code, 2) << name << ": " << r.err;
    EXPECT_EQ(landkit::testing::Lines(r.err), 1) << name << ": " << r.err;
    EXPECT_EQ(r.err.rfind("landkit: error: ", 0), 0u) << name << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << name;
  }
  const auto bad_shard = Run("envelope --spec '" + TinyGrid().string() + "' --shard 2/2 --out '" +
                             (dir_.path() / "bad_shard").string() + "'");
  EXPECT_EQ(bad_shard.exit_code, 2);
  EXPECT_FALSE(fs::exists(dir_.path() / "bad_shard"));
}

// ---------------------------------------------------------------- estimate error, in process

plant::ControllerInput Truth(double t) {
  plant::ControllerInput in;
  in.t = t;
  in.body.rpy = Eigen::Vector3d(0.1 * t, -0.2 * t, 0.05);
  in.body.R_WB = plant::RotationFromEulerZYX<double>(in.body.rpy);
  in.body.omega_B = Eigen::Vector3d(1.0, 2.0, 3.0) * t;
  in.body.v_W = Eigen::Vector3d(0.0, 0.0, -9.81 * t);
  in.body.p_W = Eigen::Vector3d(0.0, 0.0, 1.0 - 4.9 * t * t);
  return in;
}

TEST(EnvelopeSpec, EveryAxisAndModeHasOneSpelling) {
  using A = EnvelopeAxis;
  landkit::testing::ExpectCompleteSpellings(
      kEnvelopeAxisNames, {A::kHeight, A::kRoll, A::kPitch, A::kYaw, A::kWx, A::kWy, A::kWz, A::kVx,
                           A::kVy, A::kVz, A::kFriction, A::kEstimateError});
  // results.csv lists the axes in enum order.
  for (int k = 0; k < kNumEnvelopeAxes; ++k)
    EXPECT_EQ(kEnvelopeAxisNames[k].value, static_cast<A>(k)) << kEnvelopeAxisNames[k].name;
  landkit::testing::ExpectCompleteSpellings(kSweepModeNames, {SweepMode::kGrid, SweepMode::kRandom});
}

TEST(EstimateError, BiasWithoutNoiseShiftsEveryTickAndKeepsRConsistent) {
  EstimateErrorOptions o = EstimateErrorOptions::Reference();
  o.level = 2.0;
  o.rpy_noise = o.omega_noise = o.v_noise = 0.0;
  EstimateError e(o);
  plant::ControllerInput in = Truth(0.3);
  const plant::ControllerInput truth = in;
  e.Apply(&in, false);
  EXPECT_TRUE(in.body.rpy.isApprox(truth.body.rpy + Eigen::Vector3d::Constant(0.1)));
  EXPECT_TRUE(in.body.omega_B.isApprox(truth.body.omega_B + Eigen::Vector3d::Constant(0.2)));
  EXPECT_TRUE(in.body.v_W.isApprox(truth.body.v_W + Eigen::Vector3d::Constant(0.4)));
  EXPECT_TRUE(in.body.R_WB.isApprox(plant::RotationFromEulerZYX<double>(in.body.rpy)));
  EXPECT_EQ(in.body.p_W, truth.body.p_W);
  EXPECT_EQ(in.q, truth.q);
}

TEST(EstimateError, NoiseIsSeededAndHasTheGivenSpread) {
  EstimateErrorOptions o;
  o.level = 1.0;
  o.v_noise = 0.5;
  o.seed = 42;
  EstimateError a(o), b(o);
  o.seed = 43;
  EstimateError c(o);
  double sum2 = 0.0;
  bool differs = false;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    plant::ControllerInput x = Truth(0.0), y = Truth(0.0), z = Truth(0.0);
    a.Apply(&x, false);
    b.Apply(&y, false);
    c.Apply(&z, false);
    ASSERT_EQ(x.body.v_W, y.body.v_W);
    differs |= x.body.v_W != z.body.v_W;
    sum2 += x.body.v_W.squaredNorm();
    EXPECT_EQ(x.body.rpy, Truth(0.0).body.rpy);  // no rpy noise asked for
  }
  EXPECT_TRUE(differs);
  EXPECT_NEAR(std::sqrt(sum2 / (3.0 * n)), 0.5, 0.02);
}

TEST(EstimateError, FrozenWhileAirborneHoldsTheReleaseEstimateUntilContact) {
  EstimateErrorOptions o;
  o.freeze_airborne = true;
  ASSERT_TRUE(o.Active());
  EstimateError e(o);
  const plant::ControllerInput release = Truth(0.0);
  plant::ControllerInput in = release;
  e.Apply(&in, false);
  EXPECT_EQ(in.body.v_W, release.body.v_W);
  in = Truth(0.4);
  const plant::JointVector q = plant::JointVector::Constant(0.3);
  in.q = q;
  e.Apply(&in, false);
  EXPECT_EQ(in.body.v_W, release.body.v_W);  // still the release estimate while falling
  EXPECT_EQ(in.body.p_W, release.body.p_W);
  EXPECT_EQ(in.body.rpy, release.body.rpy);
  EXPECT_EQ(in.q, q);                        // joints stay live
  in = Truth(0.45);
  e.Apply(&in, true);                        // first foot contact: the estimate is live again
  EXPECT_EQ(in.body.v_W, Truth(0.45).body.v_W);
  in = Truth(0.5);
  e.Apply(&in, false);                       // and stays live (a bounce does not re-freeze)
  EXPECT_EQ(in.body.v_W, Truth(0.5).body.v_W);
}

TEST(EstimateError, ScenarioKeysAndValidation) {
  landkit::testing::TempDir dir;
  const std::string base = ReadAll(LANDKIT_SOURCE_DIR "/data/scenarios/drop_default.yaml");
  const fs::path p = dir.path() / "s.yaml";
  std::ofstream(p) << base << "estimate_error:\n  level: 1.5\n  v_noise: 0.2\n  freeze_airborne: true\n  seed: 7\n";
  const DropScenario s = LoadDropScenario(p.string());
  EXPECT_EQ(s.estimate_error.level, 1.5);
  EXPECT_EQ(s.estimate_error.v_noise, 0.2);
  EXPECT_EQ(s.estimate_error.rpy_bias, EstimateErrorOptions::Reference().rpy_bias);
  EXPECT_TRUE(s.estimate_error.freeze_airborne);
  EXPECT_EQ(s.estimate_error.seed, 7u);
  std::ofstream(p) << base << "estimate_error:\n  level: -1\n";
  EXPECT_THROW(LoadDropScenario(p.string()), common::ConfigError);
  std::ofstream(p) << base << "estimate_error:\n  level: 1\n  bias: 3\n";
  EXPECT_THROW(LoadDropScenario(p.string()), common::ConfigError);
}

// conditions: touchdown: each sampled condition is reached by a rigid ballistic flight from a
// release at rest vertically: the release height gives the sampled v_z, and the attitude turned
// by the sampled body rate over the flight gives the sampled attitude. Bad specs are refused.
TEST(EnvelopeSpec, TouchdownConditionsAreReachedBallistically) {
  landkit::testing::TempDir dir;
  const fs::path p = dir.path() / "td.yaml";
  const std::string head = std::string("description: td\nbase: ") + LANDKIT_SOURCE_DIR +
                           "/data/scenarios/drop_default.yaml\nmode: random\nsamples: 20\n"
                           "controllers: [pd]\n";
  std::ofstream(p) << head << "conditions: touchdown\naxes:\n"
                   << "  - {name: roll, min: -0.7, max: 0.7}\n  - {name: pitch, min: -1.0, max: 1.0}\n"
                   << "  - {name: wx, min: -1, max: 1}\n  - {name: wy, min: -1, max: 1}\n"
                   << "  - {name: wz, min: -1, max: 1}\n  - {name: vy, min: -1.5, max: 1.5}\n"
                   << "  - {name: vz, min: -6, max: -2}\n";
  const SweepSpec spec = LoadSweepSpec(p.string());
  ASSERT_TRUE(spec.at_touchdown);
  for (const EnvelopeCondition& c : ExpandConditions(spec, 3)) {
    const DropScenario s = ConditionScenario(spec, c, DropControllerType::kPd);
    const double vz = c[EnvelopeAxis::kVz];
    const double t = std::sqrt(2.0 * s.height / 9.81);
    EXPECT_NEAR(9.81 * t, -vz, 1e-9);
    EXPECT_EQ(s.v_W.z(), 0.0);
    EXPECT_EQ(s.v_W.y(), c[EnvelopeAxis::kVy]);
    const Eigen::Vector3d w(c[EnvelopeAxis::kWx], c[EnvelopeAxis::kWy], c[EnvelopeAxis::kWz]);
    EXPECT_EQ(s.omega_B, w);
    // Turning the release attitude by the constant body rate for t gives the sampled one.
    const Eigen::Matrix3d r_td =
        plant::RotationFromEulerZYX<double>(s.rpy) * plant::ExpSO3(t * w);
    const Eigen::Vector3d rpy_td(c[EnvelopeAxis::kRoll], c[EnvelopeAxis::kPitch], 0.0);
    EXPECT_LT((r_td - plant::RotationFromEulerZYX<double>(rpy_td)).cwiseAbs().maxCoeff(), 1e-9);
  }
  // height may not be an axis; v_z must be falling.
  std::ofstream(p) << head << "conditions: touchdown\naxes:\n  - {name: height, min: 0.5, max: 1}\n"
                   << "  - {name: vz, min: -6, max: -2}\n";
  EXPECT_THROW(LoadSweepSpec(p.string()), common::ConfigError);
  std::ofstream(p) << head << "conditions: touchdown\naxes:\n  - {name: vz, min: -2, max: 0}\n";
  EXPECT_THROW(LoadSweepSpec(p.string()), common::ConfigError);
  std::ofstream(p) << head << "conditions: landing\naxes:\n  - {name: vz, min: -6, max: -2}\n";
  EXPECT_THROW(LoadSweepSpec(p.string()), common::ConfigError);
  // The shipped spec loads.
  EXPECT_TRUE(LoadSweepSpec(LANDKIT_SOURCE_DIR "/data/envelope/table1_touchdown.yaml").at_touchdown);
}

}  // namespace
}  // namespace landkit::analyses

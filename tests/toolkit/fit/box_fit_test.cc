// Kinematic-box calibration fits (toolkit/fit/box_fit.h): synthetic foot tables generated from
// known parameters plus seeded Gaussian noise must be recovered within 3 standard errors, gross
// outliers must not move the robust fits beyond that, and degenerate tables must be rejected
// with ConfigError.
#include "toolkit/fit/box_fit.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "tests/common/enum_spelling_check.h"
#include "toolkit/common/csv_writer.h"
#include "toolkit/common/error.h"

namespace landkit::fit {
namespace {

struct Truth {
  double slope_front = 0.62, offset_front = 0.05, slope_hind = 0.48, offset_hind = -0.08;
  double base_x = 0.04, b_max_x = 0.17, base_y = 0.07, b_max_y = 0.21, v_max = 2.0;
};

// v_x, v_y swept on a grid at v_z = -3 m/s, one row per leg; noise sigma in rad and m.
std::vector<FootSample> MakeSamples(const Truth& t, double sigma_angle, double sigma_m,
                                    std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<FootSample> rows;
  int id = 0;
  for (double vx = -1.5; vx <= 1.5001; vx += 0.25) {
    for (double vy : {-1.0, 0.0, 1.0}) {
      for (int leg = 0; leg < 4; ++leg) {
        FootSample s;
        s.condition_id = id;
        s.v_x = vx;
        s.v_y = vy;
        s.v_z = -3.0;
        s.velocity_angle_x = std::atan(s.v_x / s.v_z);
        s.leg = leg;
        const bool front = leg < 2;
        s.foot_angle_x = (front ? t.slope_front : t.slope_hind) * s.velocity_angle_x +
                         (front ? t.offset_front : t.offset_hind) + sigma_angle * n01(rng);
        s.p_rel_z = -0.3;
        // p_rel_x carries the x reach with the sign of the foot angle (sign does not matter).
        s.p_rel_x = WideningModel(t.base_x, t.b_max_x, t.v_max, s.v_x) + sigma_m * n01(rng);
        const double side = (leg == 0 || leg == 2) ? -1.0 : 1.0;
        s.p_rel_y = side * (WideningModel(t.base_y, t.b_max_y, t.v_max, s.v_y) + sigma_m * n01(rng));
        rows.push_back(s);
      }
      ++id;
    }
  }
  return rows;
}

void ExpectWithin3Se(const FitResult& r, const std::string& name, double truth) {
  const FitParam& p = r.Param(name);
  EXPECT_GT(p.std_error, 0.0) << name;
  EXPECT_LE(std::abs(p.value - truth), 3.0 * p.std_error)
      << r.problem << " " << name << " = " << p.value << " +- " << p.std_error << ", truth "
      << truth;
}

TEST(BoxFit, EveryLossHasOneSpelling) {
  landkit::testing::ExpectCompleteSpellings(kLossNames, {LossKind::kNone, LossKind::kHuber, LossKind::kCauchy});
}

TEST(BoxFit, RecoversFootAngleAndWideningWithinThreeStandardErrors) {
  const Truth t;
  for (LossKind loss : {LossKind::kNone, LossKind::kHuber, LossKind::kCauchy}) {
    const std::vector<FootSample> rows = MakeSamples(t, 0.02, 0.008, 11);
    FitOptions o;
    o.loss = loss;
    const FitResult a = FitFootAngle(rows, o);
    EXPECT_TRUE(a.converged) << a.solver_message;
    ExpectWithin3Se(a, "slope_front", t.slope_front);
    ExpectWithin3Se(a, "offset_front", t.offset_front);
    ExpectWithin3Se(a, "slope_hind", t.slope_hind);
    ExpectWithin3Se(a, "offset_hind", t.offset_hind);
    // The noise level is recovered: RMS near sigma (208 samples).
    EXPECT_NEAR(a.rms, 0.02, 0.005) << LossName(loss);
    EXPECT_NEAR(a.sigma_hat, 0.02, 0.006) << LossName(loss);
    // Standard errors are informative, not huge.
    EXPECT_LT(a.Param("slope_front").std_error, 0.1);

    const FitResult bx = FitBoxWidening(rows, 'x', o);
    ExpectWithin3Se(bx, "base", t.base_x);
    ExpectWithin3Se(bx, "b_max", t.b_max_x);
    EXPECT_TRUE(bx.Param("v_max").fixed);
    EXPECT_EQ(bx.Param("v_max").std_error, 0.0);
    const FitResult by = FitBoxWidening(rows, 'y', o);
    ExpectWithin3Se(by, "base", t.base_y);
    ExpectWithin3Se(by, "b_max", t.b_max_y);
    EXPECT_EQ(a.residuals.size(), rows.size());
  }
}

// Across many seeds, a 3-SE interval should contain the truth nearly always (~99.7 %); a
// standard error that is too small (e.g. the unit-variance assumption left unscaled) fails.
TEST(BoxFit, StandardErrorsAreCalibratedAcrossSeeds) {
  const Truth t;
  int inside_1se = 0, total = 0;
  for (std::uint32_t seed = 1; seed <= 40; ++seed) {
    const FitResult a = FitFootAngle(MakeSamples(t, 0.03, 0.01, seed), FitOptions{LossKind::kNone});
    const FitParam& p = a.Param("slope_front");
    inside_1se += std::abs(p.value - t.slope_front) <= p.std_error ? 1 : 0;
    ++total;
  }
  // Expected 68 %: binomial(40, 0.68) lies in [18, 36] with probability > 0.999.
  EXPECT_GE(inside_1se, 18) << inside_1se << "/" << total;
  EXPECT_LE(inside_1se, 36) << inside_1se << "/" << total;
}

TEST(BoxFit, RobustLossResistsOutliers) {
  const Truth t;
  std::vector<FootSample> rows = MakeSamples(t, 0.02, 0.008, 5);
  const FitResult clean = FitFootAngle(rows, FitOptions{LossKind::kHuber});
  const FitResult clean_x = FitBoxWidening(rows, 'x', FitOptions{LossKind::kHuber});
  // 8 % gross outliers (a failed solve's foot thrown 0.6 rad / 0.25 m off), all one side, spread
  // over the legs.
  for (size_t i = 0; i < rows.size(); i += 13) {
    rows[i].foot_angle_x += 0.6;
    rows[i].p_rel_x += 0.25;
  }
  for (LossKind loss : {LossKind::kHuber, LossKind::kCauchy}) {
    const FitResult a = FitFootAngle(rows, FitOptions{loss});
    for (const char* name : {"slope_front", "offset_front", "slope_hind", "offset_hind"}) {
      EXPECT_LE(std::abs(a.Param(name).value - clean.Param(name).value),
                3.0 * clean.Param(name).std_error)
          << LossName(loss) << " " << name;
    }
    ExpectWithin3Se(a, "offset_front", t.offset_front);
    const FitResult bx = FitBoxWidening(rows, 'x', FitOptions{loss});
    EXPECT_LE(std::abs(bx.Param("base").value - clean_x.Param("base").value),
              3.0 * clean_x.Param("base").std_error)
        << LossName(loss);
  }
  // The plain least-squares fit is moved by them (this is what the robust loss is for).
  const FitResult plain = FitFootAngle(rows, FitOptions{LossKind::kNone});
  EXPECT_GT(std::abs(plain.Param("offset_front").value - clean.Param("offset_front").value),
            3.0 * clean.Param("offset_front").std_error);
}

TEST(BoxFit, FreeVmaxIsIdentifiedOnlyWithDataBeyondTheKink) {
  Truth t;
  t.v_max = 1.0;  // the sweep goes to 1.5 m/s: the kink is inside the data
  FitOptions o{LossKind::kNone};
  o.fit_v_max = true;
  o.v_max = 1.6;
  const FitResult bx = FitBoxWidening(MakeSamples(t, 0.02, 0.004, 3), 'x', o);
  ExpectWithin3Se(bx, "v_max", 1.0);
  ExpectWithin3Se(bx, "b_max", t.b_max_x);
}

// Cluster bootstrap: with independent noise it agrees with the covariance standard error; when
// the legs of one condition share their noise (the foot tables' case) the covariance standard
// error is too small by ~sqrt(legs per pair) = sqrt(2) and the bootstrap sees it.
TEST(BoxFit, ClusterBootstrapSeesNoiseSharedWithinAConditionAndAgreesOtherwise) {
  const Truth t;
  const auto fit = [](const std::vector<FootSample>& r) {
    return FitFootAngle(r, FitOptions{LossKind::kNone});
  };
  const std::vector<FootSample> indep = MakeSamples(t, 0.03, 0.01, 21);
  const FitResult a = fit(indep);
  const BootstrapResult bi = BootstrapFit(indep, fit, 400, 3);
  EXPECT_EQ(bi.replicates, 400);
  EXPECT_EQ(bi.clusters, 39);  // 13 v_x x 3 v_y conditions
  ASSERT_EQ(bi.std_error.size(), a.params.size());
  for (size_t k = 0; k < a.params.size(); ++k) {
    const double ratio = bi.std_error[k] / a.params[k].std_error;
    EXPECT_GT(ratio, 0.7) << a.params[k].name;
    EXPECT_LT(ratio, 1.35) << a.params[k].name;
  }
  // Same truth, but one noise draw per (condition, leg pair): both legs of a pair move together.
  std::vector<FootSample> shared = MakeSamples(t, 0.0, 0.01, 21);
  std::mt19937 rng(8);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (size_t i = 0; i < shared.size(); i += 2) {
    const double e = 0.03 * n01(rng);
    shared[i].foot_angle_x += e;      // legs 0, 1 (front) and 2, 3 (hind) are adjacent rows
    shared[i + 1].foot_angle_x += e;
  }
  const FitResult c = fit(shared);
  const BootstrapResult bs = BootstrapFit(shared, fit, 400, 3);
  for (const char* name : {"slope_front", "slope_hind"}) {
    size_t k = 0;
    while (c.params[k].name != name) ++k;
    EXPECT_GT(bs.std_error[k] / c.params[k].std_error, 1.2) << name;
  }
  // Deterministic for a seed.
  EXPECT_EQ(BootstrapFit(shared, fit, 50, 9).std_error, BootstrapFit(shared, fit, 50, 9).std_error);
  EXPECT_THROW(BootstrapFit(shared, fit, 1, 9), common::ConfigError);
}

TEST(BoxFit, DegenerateDataThrows) {
  const Truth t;
  std::vector<FootSample> one_velocity;
  for (const FootSample& s : MakeSamples(t, 0.02, 0.008, 1))
    if (s.v_x == 0.5 && s.v_y == 0.0) one_velocity.push_back(s);
  ASSERT_EQ(one_velocity.size(), 4u);
  EXPECT_THROW(FitFootAngle(one_velocity, FitOptions{}), common::ConfigError);
  EXPECT_THROW(FitBoxWidening(one_velocity, 'x', FitOptions{}), common::ConfigError);
  EXPECT_THROW(FitFootAngle({}, FitOptions{}), common::ConfigError);
  EXPECT_THROW(ParseLoss("l1"), common::ConfigError);
  FitOptions bad;
  bad.v_max = -1.0;
  EXPECT_THROW(FitBoxWidening(MakeSamples(t, 0.02, 0.008, 1), 'x', bad), common::ConfigError);
}

class FootTableFile : public ::testing::Test {
 protected:
  std::filesystem::path dir_ = std::filesystem::temp_directory_path() /
                               ("landkit_fit_test_" + std::to_string(::getpid()));
  void SetUp() override { std::filesystem::create_directories(dir_); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
};

TEST_F(FootTableFile, RoundTripThroughCsvWriter) {
  const Truth t;
  const std::vector<FootSample> rows = MakeSamples(t, 0.02, 0.008, 9);
  const std::filesystem::path path = dir_ / "feet.csv";
  {
    common::CsvWriter w(path, FootTableColumns());
    for (size_t i = 0; i < rows.size(); ++i) {
      const FootSample& s = rows[i];
      // Only converged and acceptable rows are used; other statuses and other words skip.
      const std::string status = i == 3   ? "infeasible"
                                 : i == 5 ? "acceptable"
                                 : i == 6 ? "no_touchdown"
                                 : i == 7 ? "Converged"
                                          : "converged";
      w.WriteRow(std::vector<common::CsvCell>{
          std::int64_t{s.condition_id}, std::string("vx"), 0.0, 0.0, 0.0, s.v_x, s.v_y, s.v_z,
          s.velocity_angle_x, std::atan(s.v_y / s.v_z), std::int64_t{s.leg}, s.p_rel_x,
          s.p_rel_y, s.p_rel_z, s.foot_angle_x, std::atan(s.p_rel_y / s.p_rel_z),
          std::int64_t{10}, 0.2, status});
    }
    w.Close();
  }
  const FootTable table = ReadFootTable(path);
  EXPECT_EQ(table.rows_read, static_cast<int>(rows.size()));
  ASSERT_GT(rows.size(), 8u);
  EXPECT_EQ(table.rows_skipped, 3);
  ASSERT_EQ(table.rows.size(), rows.size() - 3);
  EXPECT_EQ(table.rows[4].p_rel_x, rows[5].p_rel_x);  // the acceptable row is kept
  EXPECT_EQ(table.rows[3].p_rel_x, rows[4].p_rel_x);  // exact round trip
  EXPECT_EQ(table.rows[0].sweep, "vx");
}

TEST_F(FootTableFile, BadFilesThrowConfigError) {
  const std::string header =
      "v_x,v_y,v_z,velocity_angle_x,leg,p_rel_x,p_rel_y,p_rel_z,foot_angle_x,status\n";
  EXPECT_THROW(ReadFootTable(dir_ / "absent.csv"), common::ConfigError);
  EXPECT_THROW(ReadFootTable(Write("empty.csv", "")), common::ConfigError);
  EXPECT_THROW(ReadFootTable(Write("header_only.csv", header)), common::ConfigError);
  EXPECT_THROW(ReadFootTable(Write("missing.csv",
                                   "v_x,v_y,v_z,leg,p_rel_x,p_rel_y,p_rel_z,foot_angle_x,status\n"
                                   "0,0,-3,0,0.1,0.1,-0.3,0.3,converged\n")),
               common::ConfigError);
  EXPECT_THROW(ReadFootTable(Write("nan.csv", header + "nan,0,-3,0,0,0.1,0.1,-0.3,0.3,converged\n"
                                                       "0,nan,-3,0,1,0.1,0.1,-0.3,0.3,converged\n")),
               common::ConfigError);
  EXPECT_THROW(ReadFootTable(Write("leg.csv", header + "0,0,-3,0,7,0.1,0.1,-0.3,0.3,converged\n")),
               common::ConfigError);
  try {
    ReadFootTable(Write("missing2.csv", "v_x\n1\n"));
    FAIL() << "no throw";
  } catch (const common::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("v_y"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace landkit::fit

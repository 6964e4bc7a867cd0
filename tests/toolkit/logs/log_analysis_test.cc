// The landing analysis of LCM logs (analyses/log_analysis.h) on logs written from simulated
// drops (analyses/lcm_drop_log.h), against the simulator's ground truth:
// - the log holds the controller's view exactly (float precision) and round-trips the file;
// - touchdown per leg from the encoders and from tau_est within 5 ms of the true first contact;
// - the falling condition (estimate just before touchdown) within: height 2.5 cm, velocity
//   0.1 m/s per component, attitude 0.01 rad, body rates 0.15 rad/s of the true state at the last
//   physics step before the first contact (one 2 ms log sample of free fall moves the body by
//   |v| * 2 ms ~ 1 cm and changes v_z by g * 2 ms ~ 0.02 m/s);
// - forces from tau_est: once standing, the summed vertical force carries the robot's weight
//   (within 10 %); the peak torque ratios equal the simulator's applied-torque peaks;
// - the settle time and final height are those of the true motion.
// PD-baseline drops (no Ipopt) keep it fast; the landing controller's log goes through the CLI
// in log_cli_test.cc.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include <gtest/gtest.h>

#include "analyses/closed_loop.h"
#include "analyses/drop_config.h"
#include "analyses/lcm_drop_log.h"
#include "analyses/log_analysis.h"
#include "plant/leg_kinematics.h"
#include "plant/pd_controller.h"
#include "plant/robot_loader.h"
#include "plant/rotation.h"
#include "tests/toolkit/common/test_dir.h"
#include "toolkit/common/error.h"
#include "toolkit/sim/ode_world.h"

namespace landkit::analyses {
namespace {

const plant::RobotModel& Model() {
  static const plant::RobotModel model =
      plant::LoadRobotModel(LANDKIT_SOURCE_DIR "/data/robots/mini_cheetah");
  return model;
}

struct SimulatedDrop {
  ClosedLoopResult result;
  logs::MiniCheetahLog log;
  std::vector<TickRecorder::RecordedTick> ticks;
};

SimulatedDrop RunPdDrop(double height, const Eigen::Vector3d& rpy, const Eigen::Vector3d& v_W,
                        double duration) {
  sim::OdeWorld world(Model());
  DropScenario s;
  s.height = height;
  s.rpy = rpy;
  s.v_W = v_W;
  world.Reset(MakeInitialState(Model(), s));
  plant::PdHoldController pd(
      LoadPdLandingConfig(LANDKIT_SOURCE_DIR "/data/controllers/pd_landing.yaml"));
  ClosedLoopOptions o;
  o.control_divider = 2;
  o.duration = duration;
  TickRecorder rec(pd, static_cast<std::size_t>(duration / 0.002) + 2);
  SimulatedDrop d;
  d.result = RunClosedLoop(Model(), world, rec, nullptr, o);
  std::vector<plant::JointVector> applied;
  for (const sim::RunSample& x : d.result.record.samples) applied.push_back(x.tau_applied);
  d.log = MakeDropLcmLog(Model(), rec.ticks(), applied, o.control_divider);
  d.ticks = rec.ticks();
  return d;
}

// Index of the first physics sample with the leg's foot in contact; -1 if none.
long FirstContact(const ClosedLoopResult& r, int leg) {
  for (std::size_t i = 0; i < r.record.samples.size(); ++i)
    if (r.record.samples[i].foot_contact[static_cast<std::size_t>(leg)]) return static_cast<long>(i);
  return -1;
}

struct Case {
  const char* name;
  double height;
  Eigen::Vector3d rpy, v_W;
};

class PdDropLog : public ::testing::TestWithParam<Case> {};

TEST_P(PdDropLog, AnalysisMatchesTheSimulatorsTruth) {
  const Case& c = GetParam();
  const SimulatedDrop d = RunPdDrop(c.height, c.rpy, c.v_W, 1.5);
  ASSERT_FALSE(d.result.record.diverged);
  ASSERT_EQ(d.result.outcome.outcome, sim::OutcomeClass::kSuccess) << c.name << ": " << d.result.outcome.message;
  const logs::MiniCheetahLog& log = d.log;
  ASSERT_EQ(log.leg_data.size(), d.ticks.size());
  ASSERT_EQ(log.leg_data.size(), 750u);  // 1.5 s at 500 Hz

  // The log is the controller's view, to float precision, and survives the file.
  for (std::size_t k = 0; k < d.ticks.size(); k += 37) {
    const plant::ControllerInput& in = d.ticks[k].input;
    EXPECT_EQ(log.leg_data[k].timestamp_us, std::llround(in.t * 1e6));
    for (int j = 0; j < 12; ++j) {
      EXPECT_EQ(log.leg_data[k].msg.q[j], static_cast<float>(in.q(j)));
      EXPECT_EQ(log.leg_command[k].msg.kp_joint[j], static_cast<float>(d.ticks[k].command.kp(j)));
    }
    EXPECT_EQ(log.estimator[k].msg.p[2], static_cast<float>(in.body.p_W.z()));
  }
  landkit::testing::TempDir dir;
  logs::WriteMiniCheetahLog(dir.path() / "drop.lcmlog", log);
  const logs::MiniCheetahLog back = logs::ReadMiniCheetahLog(dir.path() / "drop.lcmlog");
  ASSERT_EQ(back.leg_data.size(), log.leg_data.size());
  EXPECT_EQ(back.report.Defects(), 0u);

  const LandingAnalysis a = AnalyzeLanding(Model(), back, LogAnalysisOptions{});
  // Touchdown per leg, both detectors, within 5 ms of the true first contact.
  long first = -1;
  int first_leg = -1;
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    const long i = FirstContact(d.result, leg);
    ASSERT_GE(i, 0) << leg;
    const double t_true = d.result.record.samples[static_cast<std::size_t>(i)].t;
    EXPECT_NEAR(a.touchdown_encoder[static_cast<std::size_t>(leg)], t_true, 0.005) << c.name << " leg " << leg;
    EXPECT_NEAR(a.touchdown_torque[static_cast<std::size_t>(leg)], t_true, 0.005) << c.name << " leg " << leg;
    if (first < 0 || i < first) first = i, first_leg = leg;
  }
  const double t_true = d.result.record.samples[static_cast<std::size_t>(first)].t;
  EXPECT_NEAR(a.touchdown, t_true, 0.005) << c.name;
  double worst_td = 0.0;  // the measured accuracy, printed for the record
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    const double tl = d.result.record.samples[static_cast<std::size_t>(FirstContact(d.result, leg))].t;
    worst_td = std::max({worst_td, std::abs(a.touchdown_encoder[static_cast<std::size_t>(leg)] - tl),
                         std::abs(a.touchdown_torque[static_cast<std::size_t>(leg)] - tl)});
  }
  // The falling condition against the true state at the last step before the first contact.
  ASSERT_GE(first, 1);
  const sim::RunSample& pre = d.result.record.samples[static_cast<std::size_t>(first - 1)];
  const FallingCondition& f = a.fall;
  EXPECT_NEAR(f.p_W.z(), pre.body.p_W.z(), 0.025) << c.name;
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(f.v_W(k), pre.body.v_W(k), 0.1) << c.name << " v " << k;
    EXPECT_NEAR(f.rpy(k), pre.body.rpy(k), 0.01) << c.name << " rpy " << k;
    EXPECT_NEAR(f.omega_B(k), pre.body.omega_B(k), 0.15) << c.name << " omega " << k;
  }
  const double true_clearance = pre.body.p_W.z() - pre.p_W_foot[static_cast<std::size_t>(first_leg)].z();
  EXPECT_NEAR(f.height_above_feet, true_clearance, 0.025) << c.name;
  std::printf("%s: touchdown error max %.4f s; falling condition errors: z %.4f m, |v| %.4f m/s, "
              "|rpy| %.5f rad, |omega| %.4f rad/s, height above feet %.4f m\n",
              c.name, worst_td, std::abs(f.p_W.z() - pre.body.p_W.z()), (f.v_W - pre.body.v_W).norm(),
              (f.rpy - pre.body.rpy).norm(), (f.omega_B - pre.body.omega_B).norm(),
              std::abs(f.height_above_feet - true_clearance));
  EXPECT_FALSE(f.estimate_frozen);

  // Standing at the end: the tau_est forces carry the weight; heights agree with the truth.
  const std::size_t last = a.series.size() - 1;
  double fz = 0.0;
  for (const Eigen::Vector3d& leg_f : a.series.grf_W[last]) fz += leg_f.z();
  const double weight = Model().TotalMass() * Model().gravity;
  EXPECT_NEAR(fz, weight, 0.1 * weight) << c.name;
  const sim::RunSample& end = d.result.record.samples.back();
  double feet_z = 0.0;
  for (const Eigen::Vector3d& p : end.p_W_foot) feet_z += p.z() / 4.0;
  EXPECT_NEAR(a.final_height_above_feet, end.body.p_W.z() - feet_z, 0.01) << c.name;
  EXPECT_NEAR(a.final_estimated_height, end.body.p_W.z(), 0.01) << c.name;
  // Peak torques: the log's tau_est are the applied torques of the physics steps ending at the
  // ticks (every other 1 kHz step), in float, so the peaks over those steps agree.
  for (int j = 0; j < plant::kNumJoints; ++j) {
    double peak = 0.0;
    const auto& samples = d.result.record.samples;
    for (std::size_t i = 1; i < samples.size(); i += 2) peak = std::max(peak, std::abs(samples[i].tau_applied(j)));
    const JointTorqueStats& js = a.joints[static_cast<std::size_t>(j)];
    EXPECT_NEAR(js.peak, peak, 1e-3 * std::max(1.0, peak)) << j;
    EXPECT_EQ(js.limit, Model().Joint(j).torque_limit);
    EXPECT_LE(js.time_saturated, 1.5);
  }
  // Settle time: the sim's classifier uses the same at-rest rule on the true state.
  if (std::isfinite(d.result.outcome.metrics.settle_time)) {
    EXPECT_NEAR(a.settle_time, d.result.outcome.metrics.settle_time, 0.02) << c.name;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Drops, PdDropLog,
    ::testing::Values(Case{"level_0p5m", 0.5, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()},
                      Case{"roll_pitch_vx", 0.5, Eigen::Vector3d(0.1, -0.08, 0.3),
                           Eigen::Vector3d(0.3, -0.2, 0.0)}),
    [](const ::testing::TestParamInfo<Case>& i) { return std::string(i.param.name); });

TEST(LogAnalysis, FootAngleRowsAreTheFootsPlacementAtTouchdown) {
  const SimulatedDrop d = RunPdDrop(0.5, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.5, 0, 0), 0.6);
  const LandingAnalysis a = AnalyzeLanding(Model(), d.log, LogAnalysisOptions{});
  const std::vector<FootAngleRow> rows = FootAngleRows(Model(), d.log, a);
  ASSERT_EQ(rows.size(), 4u);
  for (const FootAngleRow& r : rows) {
    // Below the hip, near the foot's crouch placement; the velocity the falling condition's.
    EXPECT_LT(r.p_rel.z(), -0.15);
    EXPECT_LT(std::abs(r.p_rel.x()), 0.1);
    EXPECT_EQ(r.v_B, a.fall.v_B);
    EXPECT_NEAR(r.v_B.x(), 0.5, 0.1);
    EXPECT_LT(r.v_B.z(), -2.5);
  }
}

TEST(LogAnalysis, WithoutEstimatorOrCommandsStillFindsTouchdown) {
  SimulatedDrop d = RunPdDrop(0.5, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.6);
  d.log.estimator.clear();
  d.log.leg_command.clear();
  const LandingAnalysis a = AnalyzeLanding(Model(), d.log, LogAnalysisOptions{});
  const long i = FirstContact(d.result, 0);
  EXPECT_NEAR(a.touchdown_encoder[0], d.result.record.samples[static_cast<std::size_t>(i)].t, 0.005);
  EXPECT_FALSE(a.has_commands);
  EXPECT_TRUE(std::isnan(a.fall.v_W.z()));
  EXPECT_TRUE(std::isnan(a.touchdown_torque[0]));  // world-frame forces need the attitude
  EXPECT_THROW(AnalyzeLanding(Model(), logs::MiniCheetahLog{}, LogAnalysisOptions{}), common::ConfigError);
  LogAnalysisOptions bad;
  bad.qd_threshold = -1.0;
  EXPECT_THROW(AnalyzeLanding(Model(), d.log, bad), common::ConfigError);
}

}  // namespace
}  // namespace landkit::analyses

// Outcome classification (toolkit/sim/outcome.h) on synthetic records whose answer is known.
#include "toolkit/sim/outcome.h"

#include <cmath>

#include <gtest/gtest.h>

#include "tests/common/enum_spelling_check.h"
#include "toolkit/common/error.h"

namespace landkit::sim {
namespace {

// A hand-made model: only the joint limits and torque clamps matter to the classifier.
plant::RobotModel TinyModel() {
  plant::RobotModel m;
  const double lo[3] = {-1.0, -1.5, 0.0}, hi[3] = {1.0, 1.5, 2.6}, clamp[3] = {17, 17, 26};
  for (int k = 0; k < 3; ++k) {
    m.joint_types[k].q_min = lo[k];
    m.joint_types[k].q_max = hi[k];
    m.joint_types[k].torque_limit = clamp[k];
  }
  return m;
}

// A clean landing: falls 0.1 s, touches down with all feet at t = 0.1, decelerates, rests at
// 0.27 m for 0.9 s.
RunRecord CleanLanding() {
  RunRecord r;
  for (int i = 1; i <= 1000; ++i) {
    RunSample s;
    s.t = 1e-3 * i;
    const bool stance = s.t >= 0.1;
    s.body.p_W = Eigen::Vector3d(0.0, 0.0, stance ? 0.27 : 0.4 - s.t);
    s.body.v_W = Eigen::Vector3d(0.0, 0.0, stance ? 0.0 : -1.0);
    s.trunk_clearance = s.body.p_W.z() - 0.05;
    s.q << 0, -0.8, 1.6, 0, -0.8, 1.6, 0, -0.8, 1.6, 0, -0.8, 1.6;
    for (int leg = 0; leg < kNumLegs; ++leg) {
      s.foot_contact[leg] = stance;
      s.foot_force_W[leg] = Eigen::Vector3d(0, 0, stance ? 22.0 : 0.0);
      s.p_W_foot[leg] = Eigen::Vector3d(leg < 2 ? 0.19 : -0.19, leg % 2 ? 0.11 : -0.11, 0.02);
    }
    s.tau_applied.setConstant(stance ? 8.5 : 0.0);
    r.samples.push_back(s);
  }
  return r;
}

TEST(Outcome, CleanLandingIsSuccessWithMetrics) {
  const Outcome o = ClassifyRun(TinyModel(), CleanLanding());
  EXPECT_EQ(o.outcome, OutcomeClass::kSuccess) << o.message;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    EXPECT_NEAR(o.metrics.touchdown_time[leg], 0.1, 1e-9);
    EXPECT_NEAR(o.metrics.peak_grf[leg], 22.0, 1e-12);
    EXPECT_EQ(o.metrics.max_slip[leg], 0.0);
  }
  EXPECT_NEAR(o.metrics.peak_total_grf_z, 88.0, 1e-9);
  EXPECT_NEAR(o.metrics.peak_total_grf_z_10ms, 88.0, 1e-9);
  EXPECT_NEAR(o.metrics.peak_torque_ratio(1), 0.5, 1e-12);
  EXPECT_NEAR(o.metrics.peak_torque_ratio(2), 8.5 / 26.0, 1e-12);
  EXPECT_NEAR(o.metrics.settle_time, 0.1, 1e-9);
  EXPECT_NEAR(o.metrics.min_body_height, 0.27, 1e-9);
  EXPECT_STREQ(OutcomeName(o.outcome), "success");
}

TEST(Outcome, EveryClassHasOneSpelling) {
  using C = OutcomeClass;
  landkit::testing::ExpectCompleteSpellings(
      kOutcomeNames, {C::kSuccess, C::kBodyContact, C::kKneeContact, C::kTipped, C::kNotSettled,
                      C::kSlipped, C::kNoPlan, C::kDiverged});
}

TEST(Outcome, EachFailureClass) {
  const plant::RobotModel model = TinyModel();
  {
    RunRecord r = CleanLanding();
    for (auto& s : r.samples)
      if (s.t > 0.5) s.body.rpy.x() = 1.0;  // rolled over 57 deg after touchdown
    EXPECT_EQ(ClassifyRun(model, r).outcome, OutcomeClass::kTipped);
  }
  {
    RunRecord r = CleanLanding();
    r.samples[300].trunk_contact = true;
    EXPECT_EQ(ClassifyRun(model, r).outcome, OutcomeClass::kBodyContact);
  }
  {
    // Bottomed out: knee at its stop, feet loaded, trunk 3 cm up, no contact.
    RunRecord r = CleanLanding();
    r.samples[200].q(2) = 2.595;
    r.samples[200].trunk_clearance = 0.03;
    const Outcome o = ClassifyRun(model, r);
    EXPECT_EQ(o.outcome, OutcomeClass::kBodyContact) << o.message;
    EXPECT_TRUE(o.metrics.joint_stop_loaded);
  }
  {
    RunRecord r = CleanLanding();
    r.samples[150].knee_contact[3] = true;
    EXPECT_EQ(ClassifyRun(model, r).outcome, OutcomeClass::kKneeContact);
  }
  {
    RunRecord r = CleanLanding();
    for (auto& s : r.samples)
      if (s.t > 0.2) s.p_W_foot[1].x() += 0.04 * std::min(1.0, (s.t - 0.2) / 0.1);
    const Outcome o = ClassifyRun(model, r);
    EXPECT_EQ(o.outcome, OutcomeClass::kSlipped);
    EXPECT_NEAR(o.metrics.max_slip[1], 0.04, 1e-9);
  }
  {
    RunRecord r = CleanLanding();
    r.samples.back().body.v_W.x() = 0.5;  // still moving at the end
    EXPECT_EQ(ClassifyRun(model, r).outcome, OutcomeClass::kNotSettled);
    RunRecord low = CleanLanding();
    for (auto& s : low.samples) s.body.p_W.z() = std::min(s.body.p_W.z(), 0.12);
    EXPECT_EQ(ClassifyRun(model, low).outcome, OutcomeClass::kNotSettled);
  }
  {
    RunRecord r = CleanLanding();
    r.no_plan = true;  // a flag: the clean landing is still a success, the flag is listed
    const Outcome o = ClassifyRun(model, r);
    EXPECT_EQ(o.outcome, OutcomeClass::kSuccess);
    EXPECT_TRUE(o.flags.no_plan);
    EXPECT_NE(o.message.find("no_plan"), std::string::npos) << o.message;
    r.diverged = true;
    EXPECT_EQ(ClassifyRun(model, r).outcome, OutcomeClass::kDiverged);
  }
}

// At rest but tilted: 0.3 rad of roll is far from tipping (40 deg) and the robot is still, yet
// it is not a landing; 0.05 rad is level enough.
TEST(Outcome, RestingTiltedIsNotSettled) {
  for (double roll : {0.3, -0.15, 0.05}) {
    RunRecord r = CleanLanding();
    for (auto& s : r.samples)
      if (s.t > 0.3) s.body.rpy.x() = roll;
    const Outcome o = ClassifyRun(TinyModel(), r);
    EXPECT_EQ(o.outcome, std::abs(roll) < 0.1 ? OutcomeClass::kSuccess : OutcomeClass::kNotSettled)
        << "roll " << roll << ": " << o.message;
  }
  RunRecord r = CleanLanding();
  for (auto& s : r.samples)
    if (s.t > 0.3) s.body.rpy.y() = 0.12;
  EXPECT_EQ(ClassifyRun(TinyModel(), r).outcome, OutcomeClass::kNotSettled);
  OutcomeOptions loose;
  loose.settle_tilt = 0.2;
  EXPECT_EQ(ClassifyRun(TinyModel(), r, loose).outcome, OutcomeClass::kSuccess);
}

TEST(Outcome, StartAttitudeBeyondTipAngleIsNotTipping) {
  RunRecord r = CleanLanding();
  for (auto& s : r.samples)
    if (s.t < 0.2) s.body.rpy.x() = 0.78;  // 45 deg roll while falling and at touchdown
  EXPECT_EQ(ClassifyRun(TinyModel(), r).outcome, OutcomeClass::kSuccess);
}

TEST(Outcome, SlipCountsPerContactPhase) {
  // Two contact phases 2 cm apart each: no single phase slides more than 3 cm.
  RunRecord r = CleanLanding();
  for (auto& s : r.samples) {
    if (s.t > 0.5 && s.t < 0.52) s.foot_contact[0] = false;
    if (s.t >= 0.5) s.p_W_foot[0].x() += 0.02;
  }
  const Outcome o = ClassifyRun(TinyModel(), r);
  EXPECT_EQ(o.outcome, OutcomeClass::kSuccess) << o.message;
  EXPECT_LT(o.metrics.max_slip[0], 0.03);
}

TEST(Outcome, WindowedGrfAveragesAnImpulse) {
  // A 1 ms spike of 5000 N on top of 88 N: the 10 ms mean sees 88 + 5000 / 10.
  RunRecord r = CleanLanding();
  r.samples[500].foot_force_W[0].z() += 5000.0;
  const Outcome o = ClassifyRun(TinyModel(), r);
  EXPECT_NEAR(o.metrics.peak_total_grf_z, 5088.0, 1e-9);
  EXPECT_NEAR(o.metrics.peak_total_grf_z_10ms, 88.0 + 500.0, 1e-6);
}

TEST(Outcome, OptionsValidated) {
  OutcomeOptions o;
  o.max_slip = -1.0;
  EXPECT_THROW(ClassifyRun(TinyModel(), CleanLanding(), o), common::ConfigError);
}

}  // namespace
}  // namespace landkit::sim

// Drops of the whole robot in ODE under the PD-hold baseline, classified by ClassifyRun:
// a level 0.5 m drop lands (`success`); with 0.6 rad of roll the baseline tips over, as
// measured earlier for plain joint PD (it flipped on every roll >= 0.3 rad).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "plant/leg_kinematics.h"
#include "plant/pd_controller.h"
#include "tests/common/mini_cheetah.h"
#include "tests/toolkit/sim/closed_loop.h"
#include "toolkit/sim/ode_world.h"
#include "toolkit/sim/outcome.h"

namespace landkit::sim {
namespace {

using Eigen::Vector3d;
using landkit::testing::MiniCheetahModel;

// Drop with the lowest foot sphere `height` above the ground, at rest, legs in the PD crouch.
// The controller ticks at 500 Hz whatever the physics step.
Outcome PdDrop(double height, const Vector3d& rpy, double duration,
               const OdeWorldOptions& options = OdeWorldOptions{}) {
  const plant::RobotModel& m = MiniCheetahModel();
  OdeWorld world(m, options);
  InitialState s;
  for (int leg = 0; leg < kNumLegs; ++leg) s.q.segment<3>(3 * leg) << 0.0, -0.8, 1.6;
  s.rpy = rpy;
  const Eigen::Matrix3d R = plant::RotationFromEulerZYX<double>(rpy);
  double lowest = 0.0;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vector3d q_leg = s.q.segment<3>(3 * leg);
    lowest = std::min(lowest, (R * plant::FootPositionInBody<double>(m.legs, leg, q_leg)).z());
  }
  s.p_W = Vector3d(0.0, 0.0, -lowest + m.contact.foot_radius + height);
  world.Reset(s);
  plant::PdHoldController pd;
  const int divider = std::max(1, static_cast<int>(0.002 / options.time_step + 0.5));
  const RunRecord r = testing::RunClosedLoop(world, pd, duration, divider);
  const Outcome o = ClassifyRun(m, r);
  std::printf("[ drop %.2f m, rpy (%.2f, %.2f, %.2f) ] %s\n", height, rpy.x(), rpy.y(), rpy.z(),
              o.message.c_str());
  return o;
}

TEST(OdeDrop, PdCrouchLevelDropFromHalfMetreLands) {
  const Outcome o = PdDrop(0.5, Vector3d::Zero(), 2.0);
  EXPECT_EQ(o.outcome, OutcomeClass::kSuccess) << o.message;
  // Touchdown of a 0.5 m free fall: t = sqrt(2 h / g) = 0.319 s, all four feet together.
  for (int leg = 0; leg < kNumLegs; ++leg)
    EXPECT_NEAR(o.metrics.touchdown_time[leg], std::sqrt(2.0 * 0.5 / 9.81), 0.005);
  // Contacts are found only once a foot is inside the ground, so the touchdown step can
  // penetrate up to v_td * h (3.1 mm here) before the soft contact pushes the foot out.
  EXPECT_LT(o.metrics.max_penetration, std::sqrt(2.0 * 9.81 * 0.5) * 1e-3 + 1e-3);
  EXPECT_GT(o.metrics.peak_total_grf_z, MiniCheetahModel().TotalMass() * 9.81);
}

// The outcome of a 1 m level drop does not hinge on the step size or the contact softness
// (measured: unchanged at 0.5 ms steps and CFM 1e-4 / 1e-6).
TEST(OdeDrop, OneMetreOutcomeRobustToStepAndContactSoftness) {
  OdeWorldOptions fine;
  fine.time_step = 5e-4;
  OdeWorldOptions soft;
  soft.contact_cfm = 1e-4;
  OdeWorldOptions stiff;
  stiff.contact_cfm = 1e-6;
  for (const OdeWorldOptions& o : {OdeWorldOptions{}, fine, soft, stiff}) {
    const Outcome out = PdDrop(1.0, Vector3d::Zero(), 2.0, o);
    EXPECT_EQ(out.outcome, OutcomeClass::kSuccess)
        << "h " << o.time_step << " cfm " << o.contact_cfm << ": " << out.message;
  }
}

TEST(OdeDrop, PdCrouchDropWithRollTips) {
  const Outcome o = PdDrop(0.5, Vector3d(0.6, 0.0, 0.0), 2.0);
  EXPECT_EQ(o.outcome, OutcomeClass::kTipped) << o.message;
}

}  // namespace
}  // namespace landkit::sim

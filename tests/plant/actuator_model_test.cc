// Torque-speed model (plant/actuator_model.h) with the Mini Cheetah numbers (the MIT simulator's),
// written out here so the test does not depend on the robot files.
#include "plant/actuator_model.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "plant/pd_controller.h"
#include "tests/common/enum_spelling_check.h"
#include "toolkit/common/error.h"

namespace landkit::plant {
namespace {

MotorParams MiniCheetahMotor() {
  MotorParams m;
  m.kt = 0.05;
  m.resistance = 0.173;
  m.battery_voltage = 24.0;
  m.max_torque = 3.0;
  return m;
}

JointTypeParams Joint(double gear_ratio, double clamp) {
  JointTypeParams j;
  j.gear_ratio = gear_ratio;
  j.torque_limit = clamp;
  j.motor_torque_limit = 3.0;
  j.damping = 0.01;
  j.dry_friction = 0.2;
  return j;
}

const JointTypeParams kHip = Joint(6.0, 17.0);
const JointTypeParams kKnee = Joint(9.33, 26.0);

TEST(ControllerStatus, EveryStatusHasOneSpelling) {
  landkit::testing::ExpectCompleteSpellings(
      kControllerStatusNames,
      {ControllerStatus::kOk, ControllerStatus::kFallback, ControllerStatus::kFault});
}

TEST(ActuatorModel, BoardClampAtRest) {
  const MotorParams m = MiniCheetahMotor();
  EXPECT_DOUBLE_EQ(ActuatorTorque(kHip, m, 100.0, 0.0), 17.0);
  EXPECT_DOUBLE_EQ(ActuatorTorque(kHip, m, -100.0, 0.0), -17.0);
  EXPECT_DOUBLE_EQ(ActuatorTorque(kKnee, m, 100.0, 0.0), 26.0);
  EXPECT_NEAR(ActuatorTorque(kKnee, m, 5.0, 0.0), 5.0, 1e-12);
  EXPECT_NEAR(ActuatorTorque(kHip, m, -3.0, 0.0), -3.0, 1e-12);
}

TEST(ActuatorModel, KneeFullTorqueBelowKneeSpeedReducedAbove) {
  const MotorParams m = MiniCheetahMotor();
  // The motor-limited knee torque (3 N m x 9.33) holds to ~18.3 rad/s.
  EXPECT_NEAR(FullTorqueSpeed(Joint(9.33, 28.0), m, 3.0 * 9.33 - 1e-9), 18.3, 0.05);
  JointTypeParams knee_unclamped = kKnee;
  knee_unclamped.torque_limit = 28.0;
  EXPECT_NEAR(ActuatorTorque(knee_unclamped, m, 27.99, 18.0), 27.99, 1e-9);
  EXPECT_LT(ActuatorTorque(knee_unclamped, m, 27.99, 18.6), 27.99 - 0.1);
  // With the 26 N m board clamp: full torque below 18.3 rad/s, less at 20 rad/s and beyond.
  EXPECT_NEAR(ActuatorTorque(kKnee, m, 26.0, 18.0), 26.0, 1e-9);
  EXPECT_NEAR(ActuatorTorque(kKnee, m, 26.0, 18.3), 26.0, 1e-9);
  const double at20 = ActuatorTorque(kKnee, m, 26.0, 20.0);
  const double at22 = ActuatorTorque(kKnee, m, 26.0, 22.0);
  EXPECT_LT(at20, 26.0 - 1.0);
  EXPECT_LT(at22, at20);
  EXPECT_GT(at22, 0.0);
  // Voltage limit: at the speed where back-EMF reaches 24 V no motoring torque is left.
  const double no_load = 24.0 / (9.33 * 0.05 * 2.0);
  EXPECT_NEAR(ActuatorTorque(kKnee, m, 26.0, no_load), 0.0, 1e-9);
  // Braking (torque against the motion) keeps the full torque at the same speed.
  EXPECT_NEAR(ActuatorTorque(kKnee, m, -26.0, 20.0), -26.0, 1e-9);
}

TEST(ActuatorModel, HipFullTorqueSpeed) {
  const MotorParams m = MiniCheetahMotor();
  // The motor-limited 3 N m x 6 = 18 N m holds to ~28.5 rad/s.
  EXPECT_NEAR(FullTorqueSpeed(Joint(6.0, 18.0), m, 17.99), 28.5, 0.05);
  EXPECT_NEAR(ActuatorTorque(kHip, m, 17.0, 28.0), 17.0, 1e-9);
  EXPECT_LT(ActuatorTorque(kHip, m, 17.0, 32.0), 16.0);
  EXPECT_EQ(FullTorqueSpeed(kHip, m, 17.5), 0.0);  // above the board clamp
}

TEST(ActuatorModel, NeverExceedsClampOrMotorLimitRandom) {
  const MotorParams m = MiniCheetahMotor();
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> tau(-200.0, 200.0), qd(-60.0, 60.0);
  for (int i = 0; i < 10000; ++i) {
    for (const JointTypeParams* j : {&kHip, &kKnee}) {
      const double t = tau(rng), w = qd(rng);
      const double out = ActuatorTorque(*j, m, t, w);
      ASSERT_TRUE(std::isfinite(out));
      EXPECT_LE(std::abs(out), j->torque_limit + 1e-12);
      EXPECT_LE(std::abs(out), m.max_torque * j->gear_ratio + 1e-12);
      // Below the no-load speed (back-EMF within the battery voltage): never more than asked
      // for, never reversed. Beyond it the MIT model brakes regardless of the command, as a
      // real drive does when the back-EMF exceeds the bus voltage.
      const double no_load = m.battery_voltage / (j->gear_ratio * m.kt * 2.0);
      if (std::abs(w) < no_load) {
        EXPECT_LE(std::abs(out), std::abs(t) + 1e-9);
        EXPECT_GE(out * t, -1e-12);
      }
    }
  }
}

TEST(ActuatorModel, FrictionOpposesMotion) {
  EXPECT_NEAR(JointFrictionTorque(kKnee, 2.0), -0.01 * 2.0 - 0.2, 1e-15);
  EXPECT_NEAR(JointFrictionTorque(kKnee, -2.0), 0.01 * 2.0 + 0.2, 1e-15);
  EXPECT_EQ(JointFrictionTorque(kKnee, 0.0), 0.0);
}

TEST(PdHoldController, CommandAndValidation) {
  PdHoldOptions o;
  PdHoldController pd(o);
  ControllerInput in;
  in.q.setConstant(0.1);
  const ControllerOutput out = pd.Tick(in);
  EXPECT_EQ(out.status, ControllerStatus::kOk);
  const JointVector tau = EvaluateJointCommand(out.command, in.q, in.qd);
  for (int j = 0; j < kNumJoints; ++j)
    EXPECT_NEAR(tau(j), o.kp[j % 3] * (o.q_target[j % 3] - 0.1), 1e-12);
  o.kd[1] = -1.0;
  EXPECT_THROW(PdHoldController bad(o), common::ConfigError);
  ZeroTorqueController zero;
  EXPECT_TRUE(EvaluateJointCommand(zero.Tick(in).command, in.q, in.qd).isZero(0.0));
}

}  // namespace
}  // namespace landkit::plant

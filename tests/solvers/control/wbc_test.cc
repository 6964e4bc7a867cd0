// Whole-body controller tests: consistency with the plant's forward dynamics, standing,
// friction/force bounds, NaN handling, task achievement in the kinematic step.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>
#include <algorithm>

#include "plant/multibody.h"
#include "solvers/control/wbc.h"
#include "tests/common/enum_spelling_check.h"
#include "tests/solvers/control/wbc_test_util.h"
#include "toolkit/common/error.h"

namespace landkit::solvers {
namespace {

using plant::ContactIndex;
using plant::ContactKind;
using plant::kNumLegs;
using plant::kNv;
using testing::RandomCommand;
using testing::RandomState;
using testing::StandingState;
using testing::WbcTestModel;

const plant::RobotModel& Model() {
  static const plant::RobotModel model = WbcTestModel();
  return model;
}

// A number for RecordProperty (shown in --gtest_output=xml), 3 significant digits.
std::string Sci(double x) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3g", x);
  return buf;
}

const StanceMask kAllStance{true, true, true, true};
const StanceMask kDiagonal{true, false, false, true};  // FR + HL in stance

void ExpectOutputFinite(const WbcOutput& out) {
  EXPECT_TRUE(out.tau.allFinite());
  EXPECT_TRUE(out.tau_unclamped.allFinite());
  EXPECT_TRUE(out.q_cmd.allFinite());
  EXPECT_TRUE(out.qd_cmd.allFinite());
  EXPECT_TRUE(out.kp.allFinite());
  EXPECT_TRUE(out.kd.allFinite());
  EXPECT_TRUE(out.vdot.allFinite());
  EXPECT_TRUE(out.vdot_cmd.allFinite());
  for (const auto& f : out.f_W) EXPECT_TRUE(f.allFinite());
}

plant::ContactForces ToContactForces(const WbcOutput& out) {
  plant::ContactForces f;
  for (auto& fc : f) fc.setZero();
  for (int leg = 0; leg < kNumLegs; ++leg) {
    f[ContactIndex(leg, ContactKind::kFoot)] = out.f_W[leg];
  }
  return f;
}

// (a) The plant, driven by the WBC's τ (unclamped, the model-consistent value) and its contact
// forces, reproduces the QP's generalized acceleration v̇ = v̇_cmd + [δ_fb; 0].
TEST(WbcTest, EveryStatusHasOneSpelling) {
  landkit::testing::ExpectCompleteSpellings(kWbcStatusNames, {WbcStatus::kOk, WbcStatus::kQpFailed,
                                                     WbcStatus::kInvalidInput, WbcStatus::kNumericalError});
}

TEST(WbcTest, ForwardDynamicsReproducesCommandedAcceleration) {
  const plant::RobotModel& model = Model();
  plant::RobotData data(model);
  WholeBodyController wbc(model, WbcOptions{});
  std::mt19937_64 rng(4242);
  const StanceMask masks[] = {kAllStance, kDiagonal, {true, true, false, false},
                              {false, true, true, true}, {false, false, false, false}};
  int cases = 0;
  double max_error = 0.0;
  for (const StanceMask& stance : masks) {
    for (int trial = 0; trial < 10; ++trial) {
      const plant::MultibodyState s = RandomState(model, data, rng);
      const WbcCommand c = RandomCommand(model, data, s, stance, rng);
      const WbcOutput out = wbc.Compute(s, stance, c);
      ASSERT_EQ(out.status, WbcStatus::kOk) << out.message << " qp " << QpStatusName(out.qp_status);
      ExpectOutputFinite(out);
      EXPECT_LT(out.floating_base_residual, 1e-8);
      const plant::ContactForces f = ToContactForces(out);
      const plant::VelocityVector vdot =
          plant::ForwardDynamics(model, data, s, out.tau_unclamped, &f);
      EXPECT_LT((vdot - out.vdot).cwiseAbs().maxCoeff(), 1e-8) << "trial " << trial;
      max_error = std::max(max_error, (vdot - out.vdot).cwiseAbs().maxCoeff());
      EXPECT_LT((vdot.head<6>() - (out.vdot_cmd.head<6>() + out.delta_fb)).cwiseAbs().maxCoeff(),
                1e-8);
      EXPECT_EQ((vdot.tail<12>() - out.vdot_cmd.tail<12>()).cwiseAbs().maxCoeff() < 1e-8, true);
      if (!out.torque_clamped) {
        EXPECT_EQ(out.tau, out.tau_unclamped);
      }
      ++cases;
    }
  }
  EXPECT_EQ(cases, 50);
  RecordProperty("max_vdot_error", Sci(max_error));
}

// (b) Standing still on four feet with f_plan = weight / 4.
TEST(WbcTest, StandingForcesCarryTheWeight) {
  const plant::RobotModel& model = Model();
  plant::RobotData data(model);
  WbcOptions options;
  WholeBodyController wbc(model, options);
  const plant::MultibodyState s = StandingState(model, data);
  WbcCommand c;
  c.p_W = s.p_W;
  c.R_WB = plant::RotationWB(s);
  const double weight = model.TotalMass() * model.gravity;
  for (int leg = 0; leg < kNumLegs; ++leg) c.f_plan_W[leg] = Eigen::Vector3d(0, 0, weight / 4);
  const WbcOutput out = wbc.Compute(s, kAllStance, c);
  ASSERT_EQ(out.status, WbcStatus::kOk) << out.message;
  ExpectOutputFinite(out);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  const double mu_p = options.mu / std::sqrt(2.0);
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Eigen::Vector3d& f = out.f_W[leg];
    sum += f;
    EXPECT_GE(f.z(), 0.0);
    EXPECT_LE(std::abs(f.x()), mu_p * f.z() + 1e-9);
    EXPECT_LE(std::abs(f.y()), mu_p * f.z() + 1e-9);
  }
  // Not exact: the plan forces balance the weight but not the moments about the COM at this
  // pose, and the QP shares that imbalance between δ_fb (body acceleration) and δ_f.
  EXPECT_NEAR(sum.z(), weight, 1e-2 * weight) << "weight " << weight;
  EXPECT_LT(out.floating_base_residual, 1e-8);
  RecordProperty("force_sum_minus_weight",
                 Sci((sum - Eigen::Vector3d(0, 0, weight)).norm()));
  EXPECT_NEAR(sum.x(), 0.0, 1e-2 * weight);
  EXPECT_NEAR(sum.y(), 0.0, 1e-2 * weight);
  EXPECT_FALSE(out.torque_clamped);
  for (int j = 0; j < plant::kNumJoints; ++j) {
    EXPECT_LE(std::abs(out.tau(j)), model.Joint(j).torque_limit);
  }
  // At rest with no error the kinematic step asks for (almost) nothing.
  EXPECT_LT(out.vdot_cmd.cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((out.q_cmd - s.q).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(out.qd_cmd.cwiseAbs().maxCoeff(), 1e-12);
  // The knee must push (hold the body up): nonzero torques of a plausible size.
  EXPECT_GT(out.tau.cwiseAbs().maxCoeff(), 0.5);
}

// (c) Plan forces outside the pyramid, negative or above fz_max are projected into the
// admissible set; the QP equality still holds.
TEST(WbcTest, FrictionAndForceBoundsRespected) {
  const plant::RobotModel& model = Model();
  plant::RobotData data(model);
  WbcOptions options;
  options.fz_max = 200.0;
  WholeBodyController wbc(model, options);
  const double mu_p = options.mu / std::sqrt(2.0);
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const plant::MultibodyState s = RandomState(model, data, rng);
    WbcCommand c = RandomCommand(model, data, s, kAllStance, rng);
    c.f_plan_W[0] = Eigen::Vector3d(60.0 * u(rng), 60.0, 20.0);   // far outside the cone
    c.f_plan_W[1] = Eigen::Vector3d(5.0, -5.0, -30.0);           // pulling on the ground
    c.f_plan_W[2] = Eigen::Vector3d(0.0, 0.0, 400.0);            // above fz_max
    c.f_plan_W[3] = Eigen::Vector3d(-80.0, 10.0 * u(rng), 10.0);  // outside the cone
    const WbcOutput out = wbc.Compute(s, kAllStance, c);
    ASSERT_EQ(out.status, WbcStatus::kOk) << out.message << " " << QpStatusName(out.qp_status);
    ExpectOutputFinite(out);
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const Eigen::Vector3d& f = out.f_W[leg];
      EXPECT_GE(f.z(), -1e-9) << "leg " << leg;
      EXPECT_LE(f.z(), options.fz_max + 1e-9) << "leg " << leg;
      EXPECT_LE(std::abs(f.x()), mu_p * f.z() + 1e-9) << "leg " << leg;
      EXPECT_LE(std::abs(f.y()), mu_p * f.z() + 1e-9) << "leg " << leg;
      // Inscribed pyramid: inside the true Coulomb cone too.
      EXPECT_LE(f.head<2>().norm(), options.mu * f.z() + 1e-9) << "leg " << leg;
    }
    EXPECT_LT(out.floating_base_residual, 1e-8);
    // The plan forces were infeasible, so the QP must have moved them.
    EXPECT_GT((out.f_W[0] - c.f_plan_W[0]).norm(), 1.0);
  }
}

// (d) NaN anywhere in the inputs → kInvalidInput, zero τ, PD hold at the measured angles.
TEST(WbcTest, NanInputGivesSafeOutput) {
  const plant::RobotModel& model = Model();
  plant::RobotData data(model);
  WholeBodyController wbc(model, WbcOptions{});
  std::mt19937_64 rng(5);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const plant::MultibodyState s0 = RandomState(model, data, rng);
  const WbcCommand c0 = RandomCommand(model, data, s0, kDiagonal, rng);
  for (int which = 0; which < 7; ++which) {
    plant::MultibodyState s = s0;
    WbcCommand c = c0;
    switch (which) {
      case 0: s.q(4) = nan; break;
      case 1: s.v(2) = nan; break;
      case 2: s.quat_WB.w() = nan; break;
      case 3: c.p_W.y() = nan; break;
      case 4: c.f_plan_W[0].z() = nan; break;  // a stance leg
      case 5: c.a_W_foot[1].x() = std::numeric_limits<double>::infinity(); break;
      case 6: c.R_WB(0, 1) = nan; break;
    }
    const WbcOutput out = wbc.Compute(s, kDiagonal, c);
    EXPECT_EQ(out.status, WbcStatus::kInvalidInput) << "case " << which;
    ExpectOutputFinite(out);
    EXPECT_EQ(out.tau, plant::JointVector::Zero()) << "case " << which;
    EXPECT_EQ(out.qd_cmd, plant::JointVector::Zero());
    EXPECT_GT(out.kp.minCoeff(), 0.0);
    if (which == 0) {
      EXPECT_EQ(out.q_cmd, model.nominal_q);
    } else {
      EXPECT_EQ(out.q_cmd, s.q) << "case " << which;
    }
  }
  // A non-rotation orientation command is invalid input too.
  WbcCommand c = c0;
  c.R_WB *= 2.0;
  EXPECT_EQ(wbc.Compute(s0, kDiagonal, c).status, WbcStatus::kInvalidInput);
  // And the controller recovers on the next valid input.
  EXPECT_EQ(wbc.Compute(s0, kDiagonal, c0).status, WbcStatus::kOk);
}

// (e) With two stance feet the 18 task rows (6 contact, 3 + 3 body, 6 swing) determine v̇_cmd:
// every task acceleration, including the lowest-priority swing feet, is met exactly.
TEST(WbcTest, KinematicStepAchievesSwingFootAcceleration) {
  const plant::RobotModel& model = Model();
  plant::RobotData data(model);
  const WbcOptions options;
  WholeBodyController wbc(model, options);
  std::mt19937_64 rng(99);
  for (int trial = 0; trial < 20; ++trial) {
    const plant::MultibodyState s = RandomState(model, data, rng);
    const WbcCommand c = RandomCommand(model, data, s, kDiagonal, rng);
    const WbcOutput out = wbc.Compute(s, kDiagonal, c);
    ASSERT_EQ(out.status, WbcStatus::kOk);
    plant::ForwardKinematics(model, data, s);
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const int ci = ContactIndex(leg, ContactKind::kFoot);
      const plant::ContactJacobianType J = plant::ContactJacobian(model, data, ci);
      const Eigen::Vector3d acc = J * out.vdot_cmd + plant::ContactJdotV(data, ci);
      if (kDiagonal[leg]) {
        EXPECT_LT(acc.cwiseAbs().maxCoeff(), 1e-7) << "stance leg " << leg;
      } else {
        const Eigen::Vector3d e = c.p_W_foot[leg] - plant::ContactPosition(data, ci);
        const Eigen::Vector3d expected = c.a_W_foot[leg] + options.swing_foot.kp * e +
                                         options.swing_foot.kd * (c.v_W_foot[leg] - J * s.v);
        EXPECT_LT((acc - expected).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + expected.norm()))
            << "swing leg " << leg << " trial " << trial;
      }
    }
    // Body position task: p̈_W = R (v̇_B + ω_B × v_B).
    const Eigen::Matrix3d R = plant::RotationWB(s);
    const Eigen::Vector3d v_B = s.v.head<3>(), w_B = s.v.segment<3>(3);
    const Eigen::Vector3d pdd = R * (out.vdot_cmd.head<3>() + w_B.cross(v_B));
    const Eigen::Vector3d pdd_expected = c.a_W + options.body_position.kp * (c.p_W - s.p_W) +
                                         options.body_position.kd * (c.v_W - R * v_B);
    EXPECT_LT((pdd - pdd_expected).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + pdd_expected.norm()));
  }
}

// Four stance feet: 12 contact rows + 6 body rows fix Δq and q̇_cmd. Moving the base by the body
// errors (in B: Rᵀ e_p, Rᵀ e_R) and the joints by q_cmd − q keeps the feet in place to first
// order; likewise the desired base velocity with q̇_cmd gives zero foot velocity.
TEST(WbcTest, JointCommandsKeepStanceFeetFixed) {
  const plant::RobotModel& model = Model();
  plant::RobotData data(model);
  WholeBodyController wbc(model, WbcOptions{});
  std::mt19937_64 rng(123);
  for (int trial = 0; trial < 10; ++trial) {
    const plant::MultibodyState s = RandomState(model, data, rng);
    const WbcCommand c = RandomCommand(model, data, s, kAllStance, rng);
    const WbcOutput out = wbc.Compute(s, kAllStance, c);
    ASSERT_EQ(out.status, WbcStatus::kOk);
    plant::ForwardKinematics(model, data, s);
    const Eigen::Matrix3d R = plant::RotationWB(s);
    const Eigen::AngleAxisd err(c.R_WB * R.transpose());
    plant::VelocityVector dq, v_cmd;
    dq << R.transpose() * (c.p_W - s.p_W), R.transpose() * (err.angle() * err.axis()),
        out.q_cmd - s.q;
    v_cmd << R.transpose() * c.v_W, R.transpose() * c.omega_W, out.qd_cmd;
    EXPECT_GT((out.q_cmd - s.q).norm(), 1e-3);
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const plant::ContactJacobianType J =
          plant::ContactJacobian(model, data, ContactIndex(leg, ContactKind::kFoot));
      EXPECT_LT((J * dq).cwiseAbs().maxCoeff(), 1e-9) << "leg " << leg;
      EXPECT_LT((J * v_cmd).cwiseAbs().maxCoeff(), 1e-9) << "leg " << leg;
    }
  }
}

TEST(WbcTest, TorqueClampingIsReported) {
  const plant::RobotModel& model = Model();
  plant::RobotData data(model);
  WholeBodyController wbc(model, WbcOptions{});
  const plant::MultibodyState s = StandingState(model, data);
  WbcCommand c;
  c.p_W = s.p_W;
  c.R_WB = plant::RotationWB(s);
  for (int leg = 0; leg < kNumLegs; ++leg) c.f_plan_W[leg] = Eigen::Vector3d(0, 0, 1000.0);
  const WbcOutput out = wbc.Compute(s, kAllStance, c);
  ASSERT_EQ(out.status, WbcStatus::kOk);
  EXPECT_TRUE(out.torque_clamped);
  EXPECT_GT(out.num_clamped, 0);
  for (int j = 0; j < plant::kNumJoints; ++j) {
    EXPECT_LE(std::abs(out.tau(j)), model.Joint(j).torque_limit);
  }
  EXPECT_GT(out.tau_unclamped.cwiseAbs().maxCoeff(), 26.0);
}

TEST(WbcTest, OutputsPdGainsAndJointCommand) {
  const plant::RobotModel& model = Model();
  plant::RobotData data(model);
  WholeBodyController wbc(model, WbcOptions{});
  const plant::MultibodyState s = StandingState(model, data);
  WbcCommand c;
  c.p_W = s.p_W;
  const WbcOutput out = wbc.Compute(s, kAllStance, c);
  for (int leg = 0; leg < kNumLegs; ++leg) {
    EXPECT_EQ(out.kp(3 * leg), 3.0);
    EXPECT_EQ(out.kd(3 * leg), 1.0);
    EXPECT_EQ(out.kd(3 * leg + 1), 0.2);
    EXPECT_EQ(out.kd(3 * leg + 2), 0.2);
  }
  const plant::JointCommand jc = out.ToJointCommand();
  EXPECT_EQ(jc.tau_ff, out.tau);
  EXPECT_EQ(jc.q_des, out.q_cmd);
  EXPECT_EQ(jc.kd, out.kd);
}

// A QP stopped early (max_iterations 1 < the 6 equalities) is reported; τ then comes from
// the plan forces and the kinematic accelerations, finite and clamped.
TEST(WbcTest, QpFailureIsReportedWithFiniteOutput) {
  const plant::RobotModel& model = Model();
  plant::RobotData data(model);
  WbcOptions options;
  options.qp.max_iterations = 1;
  WholeBodyController wbc(model, options);
  std::mt19937_64 rng(8);
  const plant::MultibodyState s = RandomState(model, data, rng);
  const WbcCommand c = RandomCommand(model, data, s, kAllStance, rng);
  const WbcOutput out = wbc.Compute(s, kAllStance, c);
  EXPECT_EQ(out.status, WbcStatus::kQpFailed);
  EXPECT_EQ(out.qp_status, QpStatus::kMaxIterations);
  ExpectOutputFinite(out);
  EXPECT_EQ(out.delta_fb, plant::Vector6d::Zero());
  for (int leg = 0; leg < kNumLegs; ++leg) EXPECT_EQ(out.f_W[leg], c.f_plan_W[leg]);
  for (int j = 0; j < plant::kNumJoints; ++j) {
    EXPECT_LE(std::abs(out.tau(j)), model.Joint(j).torque_limit);
  }
}

// The controller-interface sample converts to the multibody state (body-frame base velocity).
TEST(WbcTest, StateFromControllerInput) {
  plant::ControllerInput in;
  in.body.p_W = Eigen::Vector3d(0.1, -0.2, 0.3);
  in.body.R_WB = plant::RotationFromEulerZYX<double>(Eigen::Vector3d(0.2, -0.3, 1.0));
  in.body.v_W = Eigen::Vector3d(1.0, 2.0, -3.0);
  in.body.omega_B = Eigen::Vector3d(0.4, 0.5, 0.6);
  for (int j = 0; j < plant::kNumJoints; ++j) {
    in.q(j) = 0.1 * j;
    in.qd(j) = -0.2 * j;
  }
  plant::MultibodyState s;
  ASSERT_TRUE(MultibodyStateFromInput(in, &s));
  EXPECT_NEAR(s.quat_WB.norm(), 1.0, 1e-15);
  EXPECT_LT((plant::RotationWB(s) - in.body.R_WB).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((plant::RotationWB(s) * s.v.head<3>() - in.body.v_W).norm(), 1e-12);
  EXPECT_EQ(s.v.segment<3>(3), in.body.omega_B);
  EXPECT_EQ(s.v.tail<12>(), in.qd);
  EXPECT_EQ(s.q, in.q);
  EXPECT_EQ(s.p_W, in.body.p_W);
}

// A measured orientation that drifted off SO(3) (scaled by 3 %, plus a small shear) gives a
// unit quaternion, and the body-frame velocity uses that quaternion's rotation; non-finite,
// zero and non-rotation matrices are rejected with the identity orientation.
TEST(WbcTest, StateFromInputNormalizesAndRejectsTheOrientation) {
  plant::ControllerInput in;
  const Eigen::Matrix3d R = plant::RotationFromEulerZYX<double>(Eigen::Vector3d(0.4, 0.3, -0.7));
  in.body.R_WB = 1.03 * R;
  in.body.R_WB(0, 1) += 0.004;
  in.body.v_W = Eigen::Vector3d(0.5, -1.0, -3.0);
  plant::MultibodyState s;
  ASSERT_TRUE(MultibodyStateFromInput(in, &s));
  EXPECT_TRUE(OrientationUsable(in.body.R_WB));
  EXPECT_NEAR(s.quat_WB.norm(), 1.0, 1e-14);
  const Eigen::Matrix3d Rq = plant::RotationWB(s);
  EXPECT_LT((Rq.transpose() * Rq - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((Rq - R).cwiseAbs().maxCoeff(), 0.02);  // near the rotation, not the raw matrix
  EXPECT_LT((Rq * s.v.head<3>() - in.body.v_W).norm(), 1e-12);
  EXPECT_GT(Eigen::Quaterniond(in.body.R_WB).norm(), 1.01);  // the raw conversion is not unit

  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<Eigen::Matrix3d> bad(5, R);
  bad[0](1, 2) = nan;
  bad[1](2, 0) = inf;
  bad[2].setZero();
  bad[3] = 2.0 * R;                          // far from a rotation
  bad[4] = Eigen::Vector3d(1, 1, -1).asDiagonal();  // a reflection
  for (std::size_t k = 0; k < bad.size(); ++k) {
    in.body.R_WB = bad[k];
    plant::MultibodyState b;
    b.quat_WB = Eigen::Quaterniond(0.5, 0.5, 0.5, 0.5);
    EXPECT_FALSE(MultibodyStateFromInput(in, &b)) << "matrix " << k;
    EXPECT_FALSE(OrientationUsable(in.body.R_WB)) << "matrix " << k;
    EXPECT_TRUE(b.quat_WB.coeffs().isApprox(Eigen::Quaterniond::Identity().coeffs())) << k;
    EXPECT_TRUE(b.v.allFinite()) << k;
  }
}

TEST(WbcTest, InvalidOptionsThrow) {
  const plant::RobotModel& model = Model();
  WbcOptions o;
  o.mu = -0.1;
  EXPECT_THROW(WholeBodyController(model, o), common::ConfigError);
  o = WbcOptions{};
  o.pinv_threshold = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(WholeBodyController(model, o), common::ConfigError);
  o = WbcOptions{};
  o.weight_force = 0.0;
  EXPECT_THROW(o.Validate(), common::ConfigError);
}

// ---------------------------------------------------------------------------------------------
// DistributeWrench (the stand phase's f_plan): the forces reproduce the asked wrench exactly
// when the feet can (4 feet, 12 unknowns, 6 equations), an off-centre COM shifts load to the
// nearer feet (an even split would leave a moment), swing legs get nothing.
namespace wrench_test {

std::array<Eigen::Vector3d, plant::kNumLegs> Feet() {
  return {Eigen::Vector3d(0.19, -0.15, 0.0), Eigen::Vector3d(0.19, 0.15, 0.0),
          Eigen::Vector3d(-0.19, -0.15, 0.0), Eigen::Vector3d(-0.19, 0.15, 0.0)};
}

void Wrench(const Eigen::Vector3d& point, const std::array<Eigen::Vector3d, plant::kNumLegs>& p,
            const std::array<Eigen::Vector3d, plant::kNumLegs>& f, Eigen::Vector3d* force,
            Eigen::Vector3d* moment) {
  force->setZero();
  moment->setZero();
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    *force += f[leg];
    *moment += (p[leg] - point).cross(f[leg]);
  }
}

}  // namespace wrench_test

TEST(DistributeWrench, ReproducesTheWrenchAndShiftsLoadToTheNearerFeet) {
  using wrench_test::Feet;
  const auto feet = Feet();
  const StanceMask all{true, true, true, true};
  std::array<Eigen::Vector3d, plant::kNumLegs> f;
  // Centred COM, weight only: the even split.
  const Eigen::Vector3d weight(0.0, 0.0, 9.0 * 9.81);
  ASSERT_TRUE(DistributeWrench(Eigen::Vector3d(0.0, 0.0, 0.25), feet, all, weight,
                               Eigen::Vector3d::Zero(), &f));
  for (int leg = 0; leg < plant::kNumLegs; ++leg)
    EXPECT_NEAR((f[leg] - weight / 4).norm(), 0.0, 1e-6) << leg;
  // COM 3 cm ahead of the centre and a pitch moment: the wrench is met (to the Tikhonov
  // term's bias, < 0.1 %), the front feet carry more than the hind ones.
  const Eigen::Vector3d com(0.03, 0.0, 0.25);
  const Eigen::Vector3d moment(0.0, 2.0, 0.5);
  ASSERT_TRUE(DistributeWrench(com, feet, all, weight, moment, &f));
  Eigen::Vector3d fw, mw;
  wrench_test::Wrench(com, feet, f, &fw, &mw);
  EXPECT_LT((fw - weight).norm(), 1e-3 * weight.norm());
  EXPECT_LT((mw - moment).norm(), 1e-2);
  // Without the moment, the COM 3 cm ahead: the front feet carry more (by 2 m g 0.03 / 0.38).
  ASSERT_TRUE(DistributeWrench(com, feet, all, weight, Eigen::Vector3d::Zero(), &f));
  EXPECT_NEAR(f[0].z() + f[1].z() - f[2].z() - f[3].z(), 2.0 * weight.z() * 0.03 / 0.38, 0.1);
  // Three feet (one swing): still the wrench, zero on the swing leg.
  const StanceMask three{true, true, false, true};
  ASSERT_TRUE(DistributeWrench(com, feet, three, weight, Eigen::Vector3d::Zero(), &f));
  EXPECT_EQ(f[2].norm(), 0.0);
  wrench_test::Wrench(com, feet, f, &fw, &mw);
  EXPECT_LT((fw - weight).norm(), 1e-3 * weight.norm());
  EXPECT_LT(mw.norm(), 1e-2);
  // No stance foot or a non-finite input: false and zero forces.
  const StanceMask none{false, false, false, false};
  EXPECT_FALSE(DistributeWrench(com, feet, none, weight, moment, &f));
  EXPECT_FALSE(DistributeWrench(Eigen::Vector3d(std::nan(""), 0, 0), feet, all, weight, moment, &f));
  for (int leg = 0; leg < plant::kNumLegs; ++leg) EXPECT_EQ(f[leg].norm(), 0.0);
}

}  // namespace
}  // namespace landkit::solvers

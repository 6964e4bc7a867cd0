// OdeWorld against independent references: closed-form ballistic flight, the plant's leg
// forward kinematics, joint torque signs, and the robot standing under joint PD.
#include "toolkit/sim/ode_world.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "plant/leg_kinematics.h"
#include "plant/multibody.h"
#include "plant/pd_controller.h"
#include "plant/rotation.h"
#include "tests/common/mini_cheetah.h"
#include "tests/toolkit/sim/closed_loop.h"
#include "toolkit/common/error.h"

namespace landkit::sim {
namespace {

using Eigen::Vector3d;
using landkit::testing::MiniCheetahModel;

JointVector Crouch() {
  JointVector q;
  for (int leg = 0; leg < kNumLegs; ++leg) q.segment<3>(3 * leg) << 0.0, -0.8, 1.6;
  return q;
}

// B origin height at which the lowest foot sphere just touches the ground, level trunk.
double StandingHeight(const plant::RobotModel& m, const JointVector& q) {
  double lowest = 0.0;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vector3d q_leg = q.segment<3>(3 * leg);
    lowest = std::min(lowest, plant::FootPositionInBody<double>(m.legs, leg, q_leg).z());
  }
  return -lowest + m.contact.foot_radius;
}

// Free flight, limp robot at rest in its joints: every body moves ballistically. dWorldStep is
// semi-implicit Euler (v += g h, then x += v h), whose position lags the closed form by exactly
// g h t / 2 (first-order stepping): z_n = z0 + vz t - g t^2 / 2 - g h t / 2.
TEST(OdeWorld, FreeFlightMatchesBallisticToFirstOrderInStep) {
  const plant::RobotModel& m = MiniCheetahModel();
  double previous_error = 0.0;
  for (const double h : {1e-3, 5e-4}) {
    OdeWorldOptions o;
    o.time_step = h;
    OdeWorld world(m, o);
    InitialState s;
    s.p_W = Vector3d(0.1, -0.2, 2.0);
    s.v_W = Vector3d(1.0, -0.5, 2.0);
    s.q = Crouch();
    world.Reset(s);
    const int n = static_cast<int>(0.3 / h + 0.5);
    for (int i = 0; i < n; ++i) ASSERT_EQ(world.Step(JointVector::Zero()), StepStatus::kOk);
    const double t = world.Time();
    ASSERT_NEAR(t, 0.3, 1e-12);
    const double g = m.gravity;
    const Vector3d exact = s.p_W + s.v_W * t + Vector3d(0, 0, -0.5 * g * t * t);
    const Vector3d p = world.State().body.p_W;
    const double lag = 0.5 * g * h * t;  // 1.47 mm at 1 ms
    EXPECT_NEAR(p.x(), exact.x(), 1e-9);
    EXPECT_NEAR(p.y(), exact.y(), 1e-9);
    EXPECT_NEAR(exact.z() - p.z(), lag, 1e-6) << "h = " << h;
    EXPECT_NEAR(world.State().body.v_W.z(), s.v_W.z() - g * t, 1e-9);
    EXPECT_LT(world.State().body.rpy.norm(), 1e-9);
    EXPECT_LT((world.State().q - s.q).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_EQ(world.Contacts().num_contacts, 0);
    if (previous_error > 0.0) {
      EXPECT_NEAR((exact.z() - p.z()) / previous_error, 0.5, 1e-3);
    }
    previous_error = exact.z() - p.z();
  }
}

// A spinning, flexing robot in flight without joint friction conserves its energy up to the
// stepping error (the rotor rows only act on joint accelerations and do no net work here
// within O(h)).
TEST(OdeWorld, FreeFlightEnergyDriftSmall) {
  OdeWorldOptions o;
  o.joint_friction = false;
  o.rotor_inertia = false;
  OdeWorld world(MiniCheetahModel(), o);
  InitialState s;
  s.p_W = Vector3d(0, 0, 3.0);
  s.omega_B = Vector3d(1.0, -2.0, 0.5);
  s.q = Crouch();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int j = 0; j < kNumJoints; ++j) s.qd(j) = u(rng);
  world.Reset(s);
  const double e0 = world.MechanicalEnergy();
  for (int i = 0; i < 200; ++i) ASSERT_EQ(world.Step(JointVector::Zero()), StepStatus::kOk);
  const double e1 = world.MechanicalEnergy();
  EXPECT_NEAR(e1, e0, 0.01 * std::abs(e0) + 0.05) << "e0 " << e0 << " e1 " << e1;
}

// Hinge angles and rates read back from ODE equal the ones set, and the foot points ODE
// reports equal the plant's FootPositionInBody at random joint angles and base poses: the
// URDF sign convention is the one the rest of landkit uses.
TEST(OdeWorld, JointSignConventionMatchesPlantKinematics) {
  const plant::RobotModel& m = MiniCheetahModel();
  OdeWorld world(m);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0), sym(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    InitialState s;
    s.p_W = Vector3d(sym(rng), sym(rng), 1.5 + sym(rng) * 0.2);
    s.rpy = Vector3d(0.5 * sym(rng), 0.5 * sym(rng), 3.0 * sym(rng));
    s.v_W = Vector3d(sym(rng), sym(rng), sym(rng));
    s.omega_B = Vector3d(sym(rng), sym(rng), sym(rng));
    for (int j = 0; j < kNumJoints; ++j) {
      const plant::JointTypeParams& jt = m.Joint(j);
      const double lo = std::max(jt.q_min, -3.0), hi = std::min(jt.q_max, 3.0);
      s.q(j) = lo + (hi - lo) * u(rng);
      s.qd(j) = 3.0 * sym(rng);
    }
    world.Reset(s);
    const WorldState& st = world.State();
    EXPECT_LT((st.q - s.q).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((st.qd - s.qd).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((st.body.p_W - s.p_W).norm(), 1e-12);
    EXPECT_LT((st.body.v_W - s.v_W).norm(), 1e-12);
    EXPECT_LT((st.body.omega_B - s.omega_B).norm(), 1e-12);
    const Eigen::Matrix3d R = plant::RotationFromEulerZYX<double>(s.rpy);
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const Vector3d q_leg = s.q.segment<3>(3 * leg);
      const Vector3d foot = s.p_W + R * plant::FootPositionInBody<double>(m.legs, leg, q_leg);
      const Vector3d knee = s.p_W + R * plant::KneePositionInBody<double>(m.legs, leg, q_leg);
      EXPECT_LT((st.p_W_foot[leg] - foot).norm(), 1e-12) << "leg " << leg;
      EXPECT_LT((st.p_W_knee[leg] - knee).norm(), 1e-12) << "leg " << leg;
    }
    // And after one step the angles still agree with where the foot is, up to the joint
    // constraint drift of one linearised step (O(h^2 w^2 r), a few micrometres here).
    ASSERT_EQ(world.Step(JointVector::Zero()), StepStatus::kOk);
    const Eigen::Matrix3d R1 = world.State().body.R_WB;
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const Vector3d q_leg = world.State().q.segment<3>(3 * leg);
      const Vector3d foot = world.State().body.p_W +
                            R1 * plant::FootPositionInBody<double>(m.legs, leg, q_leg);
      EXPECT_LT((world.State().p_W_foot[leg] - foot).norm(), 1e-5) << "leg " << leg;
    }
  }
}

// ODE against the plant's independent multibody dynamics (CRBA + RNEA with the reflected rotor
// inertia on the joint diagonal): from rest (no velocity terms), one ODE step gives
// v_new = h * vdot exactly for semi-implicit Euler, so the joint and trunk accelerations must
// equal ForwardDynamics at random poses and torques. This checks the link frames, COM offsets,
// inertias, hinge axes and the rotor rows (lambda = -I_refl qdd) all at once.
TEST(OdeWorld, FirstStepAccelerationMatchesPlantForwardDynamics) {
  const plant::RobotModel& m = MiniCheetahModel();
  OdeWorldOptions o;
  o.joint_friction = false;
  o.actuator_limits = false;
  OdeWorld world(m, o);
  plant::RobotData data(m);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0), sym(-1.0, 1.0);
  const double h = o.time_step;
  for (int trial = 0; trial < 20; ++trial) {
    InitialState s;
    s.p_W = Vector3d(0.0, 0.0, 2.0);
    s.rpy = Vector3d(0.4 * sym(rng), 0.4 * sym(rng), 3.0 * sym(rng));
    for (int j = 0; j < kNumJoints; ++j) {
      const plant::JointTypeParams& jt = m.Joint(j);
      const double lo = std::max(jt.q_min, -2.5) + 0.2, hi = std::min(jt.q_max, 2.5) - 0.2;
      s.q(j) = lo + (hi - lo) * u(rng);
    }
    JointVector tau;
    for (int j = 0; j < kNumJoints; ++j) tau(j) = 2.0 * sym(rng);
    world.Reset(s);
    ASSERT_EQ(world.Step(tau), StepStatus::kOk);
    const WorldState& st = world.State();

    plant::MultibodyState ms;
    ms.p_W = s.p_W;
    const Eigen::Matrix3d R = plant::RotationFromEulerZYX<double>(s.rpy);
    ms.quat_WB = Eigen::Quaterniond(R);
    ms.q = s.q;
    const plant::VelocityVector& vdot = plant::ForwardDynamics(m, data, ms, tau);
    const JointVector qdd_plant = vdot.tail<12>();
    const JointVector qdd_ode = st.qd / h;
    const double scale = qdd_plant.cwiseAbs().maxCoeff();
    EXPECT_LT((qdd_ode - qdd_plant).cwiseAbs().maxCoeff(), 1e-6 * scale + 1e-6)
        << "trial " << trial << "\node " << qdd_ode.transpose() << "\nplant " << qdd_plant.transpose();
    const Vector3d wdot_plant = vdot.segment<3>(3);
    EXPECT_LT((st.body.omega_B / h - wdot_plant).norm(), 1e-6 * wdot_plant.norm() + 1e-6);
    const Vector3d a_plant = R * vdot.head<3>();  // classical acceleration at rest
    EXPECT_LT((st.body.v_W / h - a_plant).norm(), 1e-6 * a_plant.norm() + 1e-6);
  }
}

// A positive joint torque accelerates its joint positively (zero gravity, everything at rest).
TEST(OdeWorld, PositiveTorqueAcceleratesJointPositively) {
  plant::RobotModel m = MiniCheetahModel();
  m.gravity = 0.0;
  OdeWorld world(m);
  for (int j = 0; j < kNumJoints; ++j) {
    InitialState s;
    s.q = Crouch();
    world.Reset(s);
    JointVector tau = JointVector::Zero();
    tau(j) = 2.0;
    ASSERT_EQ(world.Step(tau), StepStatus::kOk);
    EXPECT_GT(world.State().qd(j), 1e-3) << "joint " << j;
    EXPECT_NEAR(world.AppliedTorque()(j), 2.0, 1e-12);
  }
}

// Reflected rotor inertia: a knee driven by a constant torque (zero gravity) spins up more
// slowly with the rotor rows than without, by about the ratio of inertias seen by the joint.
TEST(OdeWorld, RotorRowsSlowJointAcceleration) {
  plant::RobotModel m = MiniCheetahModel();
  m.gravity = 0.0;
  double rate[2];
  for (int with_rotor = 0; with_rotor < 2; ++with_rotor) {
    OdeWorldOptions o;
    o.rotor_inertia = with_rotor == 1;
    o.joint_friction = false;
    OdeWorld world(m, o);
    InitialState s;
    s.q = Crouch();
    world.Reset(s);
    JointVector tau = JointVector::Zero();
    tau(2) = 0.5;
    for (int i = 0; i < 10; ++i) ASSERT_EQ(world.Step(tau), StepStatus::kOk);
    rate[with_rotor] = world.State().qd(2);
  }
  // Shank inertia about the knee is ~1e-3 kg m^2 against 5.5e-3 reflected: several times slower.
  EXPECT_GT(rate[0] / rate[1], 3.0) << rate[0] << " vs " << rate[1];
}

// The URDF limits act as joint stops: a knee driven hard toward either limit (zero gravity)
// ends at the limit, not beyond it.
TEST(OdeWorld, JointStopsHoldTheUrdfLimits) {
  plant::RobotModel m = MiniCheetahModel();
  m.gravity = 0.0;
  OdeWorld world(m);
  const plant::JointTypeParams& knee = m.Joint(2);
  for (const double sign : {1.0, -1.0}) {
    InitialState s;
    s.q = Crouch();
    world.Reset(s);
    JointVector tau = JointVector::Zero();
    tau(2) = 5.0 * sign;
    for (int i = 0; i < 1500; ++i) ASSERT_EQ(world.Step(tau), StepStatus::kOk);
    const double q = world.State().q(2);
    const double limit = sign > 0 ? knee.q_max : knee.q_min;
    EXPECT_NEAR(q, limit, 0.01) << "sign " << sign;
    EXPECT_LE(sign * (q - limit), 0.005);
  }
}

// Dry friction: a joint torque below the 0.2 N m friction (zero gravity) holds the joint
// exactly with the implicit rows and lets it creep at the regularised rate otherwise
// (0.1 N m balances the explicit law at 0.05 rad/s, minus the 0.01 N m s/rad damping).
TEST(OdeWorld, DryFrictionModes) {
  plant::RobotModel m = MiniCheetahModel();
  m.gravity = 0.0;
  for (const bool implicit : {true, false}) {
    OdeWorldOptions o;
    o.implicit_dry_friction = implicit;
    OdeWorld world(m, o);
    InitialState s;
    s.q = Crouch();
    world.Reset(s);
    JointVector tau = JointVector::Zero();
    tau(2) = 0.1;
    for (int i = 0; i < 300; ++i) ASSERT_EQ(world.Step(tau), StepStatus::kOk);
    const double qd = world.State().qd(2);
    if (implicit) {
      EXPECT_LT(std::abs(qd), 1e-6);
      EXPECT_LT(std::abs(world.State().q(2) - s.q(2)), 1e-5);
    } else {
      const double expected = 0.1 / (0.2 / o.dry_friction_rate + m.Joint(2).damping);
      EXPECT_NEAR(qd, expected, 0.1 * expected);
    }
    // Above the friction level the joint accelerates in both modes.
    tau(2) = 1.0;
    for (int i = 0; i < 20; ++i) ASSERT_EQ(world.Step(tau), StepStatus::kOk);
    EXPECT_GT(world.State().qd(2), 0.5) << (implicit ? "implicit" : "explicit");
  }
}

// Standing under joint PD at the nominal crouch for 3 s: the body height stays steady, no drift.
TEST(OdeWorld, StandsUnderPdCrouch) {
  const plant::RobotModel& m = MiniCheetahModel();
  OdeWorld world(m);
  InitialState s;
  s.q = Crouch();
  s.p_W = Vector3d(0, 0, StandingHeight(m, s.q) + 0.002);
  world.Reset(s);
  plant::PdHoldController pd;
  const RunRecord r = testing::RunClosedLoop(world, pd, 3.0);
  ASSERT_FALSE(r.diverged);
  ASSERT_EQ(r.samples.size(), 3000u);
  double z_min = 1e9, z_max = -1e9;
  Eigen::Vector2d xy_at_1s = Eigen::Vector2d::Zero();
  for (const RunSample& x : r.samples) {
    if (x.t < 1.0) continue;
    if (xy_at_1s.isZero(0.0)) xy_at_1s = x.body.p_W.head<2>();
    z_min = std::min(z_min, x.body.p_W.z());
    z_max = std::max(z_max, x.body.p_W.z());
    for (int leg = 0; leg < kNumLegs; ++leg) ASSERT_TRUE(x.foot_contact[leg]) << x.t;
    ASSERT_FALSE(x.trunk_contact);
  }
  const RunSample& end = r.samples.back();
  EXPECT_GT(z_min, 0.2);
  EXPECT_LT(z_max - z_min, 0.002) << z_min << " .. " << z_max;
  // The trunk shifts while the crouch sags onto its feet (first 0.5 s), then stays put.
  EXPECT_LT(end.body.p_W.head<2>().norm(), 0.03);
  EXPECT_LT((end.body.p_W.head<2>() - xy_at_1s).norm(), 1e-3);
  EXPECT_LT(std::abs(end.body.rpy.x()), 0.02);
  EXPECT_LT(std::abs(end.body.rpy.y()), 0.02);
  EXPECT_LT(end.body.v_W.norm(), 1e-3);
  // Weight carried by the feet: total vertical GRF equals m g.
  double fz = 0.0;
  for (int leg = 0; leg < kNumLegs; ++leg) fz += end.foot_force_W[leg].z();
  EXPECT_NEAR(fz, m.TotalMass() * m.gravity, 0.01 * m.TotalMass() * m.gravity);
  EXPECT_LT(end.max_penetration, 1e-3);
}

TEST(OdeWorld, SensorNoiseIsSeededAndBiased) {
  OdeWorldOptions o;
  o.sensors.seed = 11;
  o.sensors.q_std = 0.01;
  o.sensors.omega_bias = Vector3d(0.1, 0.0, 0.0);
  OdeWorld a(MiniCheetahModel(), o), b(MiniCheetahModel(), o);
  InitialState s;
  s.q = Crouch();
  a.Reset(s);
  b.Reset(s);
  const plant::ControllerInput ia = a.Sense(), ib = b.Sense();
  EXPECT_EQ(ia.q, ib.q);
  EXPECT_GT((ia.q - s.q).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_NEAR(ia.body.omega_B.x(), 0.1, 1e-12);
  OdeWorld exact(MiniCheetahModel());
  exact.Reset(s);
  EXPECT_LT((exact.Sense().q - s.q).cwiseAbs().maxCoeff(), 1e-12);  // exact up to round-off
}

TEST(OdeWorld, RejectsBadOptionsAndStates) {
  OdeWorldOptions o;
  o.time_step = 0.0;
  EXPECT_THROW(OdeWorld(MiniCheetahModel(), o), common::ConfigError);
  o = OdeWorldOptions{};
  o.contact_cfm = -1.0;
  EXPECT_THROW(OdeWorld(MiniCheetahModel(), o), common::ConfigError);
  OdeWorld world(MiniCheetahModel());
  InitialState s;
  s.v_W.x() = std::nan("");
  EXPECT_THROW(world.Reset(s), common::ConfigError);
}

}  // namespace
}  // namespace landkit::sim

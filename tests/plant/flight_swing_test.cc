// FlightSwingRotation against the full floating-base dynamics: the joints are driven along the
// same straight joint-space path (smoothstep timing) with the base free and no gravity, the base
// acceleration solved from the base rows of M v̇ + b = [0; τ] (RNEA bias, CRBA mass matrix),
// and the base integrated with RK4. Momentum conservation is not used by the reference, so
// agreement checks the momentum map, its integration and the sign convention.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include "plant/flight_swing.h"
#include "plant/rotation.h"
#include "tests/plant/dynamics_test_util.h"

namespace landkit::plant {
namespace {

struct BaseState {
  Eigen::Quaterniond quat = Eigen::Quaterniond::Identity();
  Eigen::Matrix<double, 6, 1> v = Eigen::Matrix<double, 6, 1>::Zero();  // [v_B, ω_B]
};

// d/dt of the base state at time t of a motion q(t) = q0 + s(t) dq over [0, 1].
void Derivative(const RobotModel& model, RobotData& data, const JointVector& q0,
                const JointVector& dq, double t, const BaseState& x, Eigen::Vector4d* dquat,
                Eigen::Matrix<double, 6, 1>* dv) {
  const double s = 3 * t * t - 2 * t * t * t, sd = 6 * t - 6 * t * t, sdd = 6 - 12 * t;
  MultibodyState ms;
  ms.quat_WB = x.quat;
  ms.q = q0 + s * dq;
  ms.v.head<6>() = x.v;
  ms.v.tail<kNumJoints>() = sd * dq;
  ForwardKinematics(model, data, ms);
  const MassMatrixType& m = MassMatrix(model, data);
  const VelocityVector& b = BiasForces(model, data);
  const Eigen::Matrix<double, 6, 6> m_bb = m.topLeftCorner<6, 6>();
  *dv = m_bb.ldlt().solve(-(m.topRightCorner<6, kNumJoints>() * (sdd * dq)) - b.head<6>());
  // q̇uat = ½ quat ⊗ (0, ω_B)
  const Eigen::Quaterniond w(0.0, x.v(3), x.v(4), x.v(5));
  const Eigen::Quaterniond d = x.quat * w;
  *dquat = 0.5 * Eigen::Vector4d(d.w(), d.x(), d.y(), d.z());
}

Eigen::Matrix3d Reference(const RobotModel& model, const JointVector& q0, const JointVector& q1) {
  RobotData data(model);
  const JointVector dq = q1 - q0;
  BaseState x;
  const int n = 2000;
  const double h = 1.0 / n;
  auto add = [](const BaseState& a, const Eigen::Vector4d& dq4, const Eigen::Matrix<double, 6, 1>& dv,
                double k) {
    BaseState y;
    y.quat = Eigen::Quaterniond(a.quat.w() + k * dq4(0), a.quat.x() + k * dq4(1),
                                a.quat.y() + k * dq4(2), a.quat.z() + k * dq4(3));
    y.v = a.v + k * dv;
    return y;
  };
  for (int i = 0; i < n; ++i) {
    const double t = i * h;
    Eigen::Vector4d k1q, k2q, k3q, k4q;
    Eigen::Matrix<double, 6, 1> k1v, k2v, k3v, k4v;
    Derivative(model, data, q0, dq, t, x, &k1q, &k1v);
    Derivative(model, data, q0, dq, t + h / 2, add(x, k1q, k1v, h / 2), &k2q, &k2v);
    Derivative(model, data, q0, dq, t + h / 2, add(x, k2q, k2v, h / 2), &k3q, &k3v);
    Derivative(model, data, q0, dq, t + h, add(x, k3q, k3v, h), &k4q, &k4v);
    x = add(x, (k1q + 2 * k2q + 2 * k3q + k4q) / 6, (k1v + 2 * k2v + 2 * k3v + k4v) / 6, h);
    x.quat.normalize();
  }
  return x.quat.toRotationMatrix();
}

double AngleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

JointVector Pose(double abad_r, double abad_l, double hip, double knee) {
  JointVector q;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const bool left = SideSign(leg) > 0;
    q.segment<3>(3 * leg) = Eigen::Vector3d(left ? abad_l : abad_r, hip, knee);
  }
  return q;
}

class FlightSwingTest : public ::testing::Test {
 protected:
  RobotModel model_ = [] {
    RobotModel m = testing::TestModel();
    m.gravity = 0.0;  // the reference has no gravity; the prediction does not use it
    return m;
  }();
};

TEST_F(FlightSwingTest, AbadSwingRollsTheTrunkTheOtherWay) {
  // Every ab/ad joint from 0 to -0.4 rad (feet toward -y in B): the trunk turns about +x.
  const JointVector q0 = Pose(0.0, 0.0, -0.8, 1.6);
  const JointVector q1 = Pose(-0.4, -0.4, -0.8, 1.6);
  RobotData data(model_);
  const Eigen::Matrix3d r = FlightSwingRotation(model_, data, q0, q1, 64);
  const Eigen::Vector3d rpy = EulerZYXFromRotation(r);
  EXPECT_GT(rpy.x(), 0.05);
  EXPECT_LT(rpy.x(), 0.4);
  EXPECT_LT(std::abs(rpy.y()), 0.02);
  EXPECT_LT(AngleBetween(r, Reference(model_, q0, q1)), 1e-5);
}

TEST_F(FlightSwingTest, GeneralMotionMatchesTheDynamics) {
  // A motion of every joint type, different per side: the rotation has every component, and
  // the path dependence is in both (same path).
  const JointVector q0 = Pose(0.1, -0.05, -0.8, 1.6);
  JointVector q1 = Pose(-0.45, -0.25, -1.2, 2.0);
  q1(4) = -0.4;  // one hip differs: a yaw-and-pitch component
  RobotData data(model_);
  const Eigen::Matrix3d ref = Reference(model_, q0, q1);
  EXPECT_GT(Eigen::AngleAxisd(ref).angle(), 0.05);
  EXPECT_LT(AngleBetween(FlightSwingRotation(model_, data, q0, q1, 64), ref), 1e-5);
  // The controller's default resolution: 4 midpoint pieces.
  EXPECT_LT(AngleBetween(FlightSwingRotation(model_, data, q0, q1), ref), 3e-3);
}

TEST_F(FlightSwingTest, StillJointsRateRemovesTheSwingInducedRate) {
  // Halfway along a swing started from zero momentum, the trunk turns only because of the swing:
  // the rate with still joints is zero. Added to an own rate (the momentum of a trunk spinning
  // with still joints), that rate comes back.
  const JointVector q0 = Pose(0.1, -0.05, -0.8, 1.6);
  const JointVector q1 = Pose(-0.45, -0.25, -1.2, 2.0);
  const JointVector q = 0.5 * (q0 + q1), qd = 3.0 * (q1 - q0);
  RobotData data(model_);
  MultibodyState ms;
  ms.q = q;
  ForwardKinematics(model_, data, ms);
  const MassMatrixType m = MassMatrix(model_, data);
  const Eigen::Matrix<double, 6, 6> m_bb = m.topLeftCorner<6, 6>();
  const Eigen::Matrix<double, 6, 1> induced =
      -m_bb.ldlt().solve(m.topRightCorner<6, kNumJoints>() * qd);
  EXPECT_GT(induced.tail<3>().norm(), 0.1);
  EXPECT_LT(StillJointsAngularVelocity(model_, data, q, induced, qd).norm(), 1e-12);
  Eigen::Matrix<double, 6, 1> own = Eigen::Matrix<double, 6, 1>::Zero();
  own.tail<3>() = Eigen::Vector3d(0.3, -0.2, 0.5);
  EXPECT_LT((StillJointsAngularVelocity(model_, data, q, own + induced, qd) - own.tail<3>()).norm(),
            1e-12);
}

TEST_F(FlightSwingTest, NoMotionNoRotation) {
  const JointVector q = Pose(-0.2, 0.1, -0.9, 1.7);
  RobotData data(model_);
  EXPECT_LT(AngleBetween(FlightSwingRotation(model_, data, q, q), Eigen::Matrix3d::Identity()), 1e-15);
}

}  // namespace
}  // namespace landkit::plant

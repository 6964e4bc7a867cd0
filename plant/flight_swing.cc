#include "plant/flight_swing.h"

#include <algorithm>

#include <Eigen/Cholesky>

#include "plant/rotation.h"

namespace landkit::plant {

Eigen::Vector3d StillJointsAngularVelocity(const RobotModel& model, RobotData& data,
                                           const JointVector& q,
                                           const Eigen::Matrix<double, 6, 1>& v_base,
                                           const JointVector& qd) {
  MultibodyState ms;
  ms.q = q;
  ForwardKinematics(model, data, ms);
  return StillJointsAngularVelocity(MassMatrix(model, data), v_base, qd);
}

Eigen::Vector3d StillJointsAngularVelocity(const MassMatrixType& m,
                                           const Eigen::Matrix<double, 6, 1>& v_base,
                                           const JointVector& qd) {
  const Eigen::Matrix<double, 6, 6> m_bb = m.topLeftCorner<6, 6>();
  const Eigen::Matrix<double, 6, 1> rhs = m.topRightCorner<6, kNumJoints>() * qd;
  return (v_base + m_bb.ldlt().solve(rhs)).tail<3>();
}

Eigen::Matrix3d FlightSwingRotation(const RobotModel& model, RobotData& data, const JointVector& q0,
                                    const JointVector& q1, int steps) {
  steps = std::max(1, steps);
  const JointVector dq = q1 - q0;
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  MultibodyState ms;  // identity base pose, zero velocity: M depends on q only
  for (int i = 0; i < steps; ++i) {
    const double s = (i + 0.5) / steps;
    ms.q = q0 + s * dq;
    ForwardKinematics(model, data, ms);
    const MassMatrixType& m = MassMatrix(model, data);
    const Eigen::Matrix<double, 6, 6> m_bb = m.topLeftCorner<6, 6>();
    const Eigen::Matrix<double, 6, 1> rhs = m.topRightCorner<6, kNumJoints>() * dq;
    const Eigen::Matrix<double, 6, 1> v_base = -m_bb.ldlt().solve(rhs);
    r = r * ExpSO3(Eigen::Vector3d(v_base.tail<3>() / steps));
  }
  return r;
}

}  // namespace landkit::plant

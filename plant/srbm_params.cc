#include "plant/srbm_params.h"

#include <Eigen/Eigenvalues>

#include "plant/multibody.h"
#include "toolkit/common/error.h"

namespace landkit::plant {

SrbmParams MakeSrbmParams(const RobotModel& model) {
  RobotData data(model);
  const CompositeInertiaResult ci = CompositeInertia(model, data, model.nominal_q);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(ci.inertia_com_B);
  if (!(ci.mass > 0.0) || !(eig.eigenvalues().minCoeff() > 0.0)) {
    throw common::ConfigError(model.urdf_path, "inertial",
                              "composite mass and inertia of the robot must be positive definite");
  }
  SrbmParams prm;
  prm.mass = ci.mass;
  prm.inertia_B = ci.inertia_com_B;
  prm.inertia_B_inv = ci.inertia_com_B.inverse();
  prm.gravity = model.gravity;
  prm.hip_in_body = model.srbm_hip_in_body;
  return prm;
}

Eigen::Vector3d SrbmComOffset(const RobotModel& model) {
  RobotData data(model);
  return CompositeInertia(model, data, model.nominal_q).com_B;
}

}  // namespace landkit::plant

// Test fixture for the landing NLP tests: the Mini Cheetah fields the NLP reads, filled from the
// published Mini Cheetah facts (leg geometry, SRBM hips, optimizer joint limits, board torque limits),
// so these tests do not depend on the URDF loader. SRBM: total mass 8.91 kg and MIT's convex-MPC
// inertia diag(0.07, 0.26, 0.242) kg m^2 (any positive-definite inertia exercises the code).
#pragma once

#include <cmath>

#include "plant/robot_model.h"
#include "plant/srbm.h"

namespace landkit::solvers::testing {

inline plant::RobotModel MakeTestRobotModel() {
  plant::RobotModel m;
  m.name = "mini_cheetah_test";
  for (int l = 0; l < 4; ++l) {
    const double side = plant::SideSign(l);
    const double front = (l < 2) ? 1.0 : -1.0;
    m.legs.abad_in_body[l] = Eigen::Vector3d(front * 0.19, side * 0.049, 0.0);
    m.legs.hip_in_abad[l] = Eigen::Vector3d(0.0, side * 0.062, 0.0);
    m.legs.knee_in_hip[l] = Eigen::Vector3d(0.0, 0.0, -0.209);
    m.legs.foot_in_knee[l] = Eigen::Vector3d(0.0, side * 0.004, -0.195);
    m.srbm_hip_in_body[l] = Eigen::Vector3d(front * 0.19, side * 0.1, 0.0);
  }
  const double tau[3] = {17.0, 17.0, 26.0};
  for (int j = 0; j < 3; ++j) m.joint_types[j].torque_limit = tau[j];
  m.nlp_q_min = {-M_PI / 3, -M_PI / 2, 0.0};
  m.nlp_q_max = {M_PI / 3, M_PI / 2, 3 * M_PI / 4};
  m.gravity = 9.81;
  return m;
}

inline plant::SrbmParams MakeTestSrbmParams(const plant::RobotModel& m) {
  plant::SrbmParams p;
  p.mass = 8.91;
  p.inertia_B = Eigen::Vector3d(0.07, 0.26, 0.242).asDiagonal();
  p.inertia_B_inv = p.inertia_B.inverse();
  p.gravity = m.gravity;
  p.hip_in_body = m.srbm_hip_in_body;
  return p;
}

}  // namespace landkit::solvers::testing

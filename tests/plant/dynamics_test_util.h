// Helpers shared by the multibody / SRBM / MuJoCo tests: the robot model under test and seeded
// random states.
#pragma once

#include <random>
#include <string>

#include "plant/multibody.h"
#include "plant/robot_loader.h"
#include "plant/robot_model.h"
#include "plant/rotation.h"

namespace landkit::plant::testing {

inline std::string RobotDir() { return LANDKIT_SOURCE_DIR "/data/robots/mini_cheetah"; }

// The repository's Mini Cheetah (URDF + YAML), loaded once per call.
inline RobotModel TestModel() { return LoadRobotModel(RobotDir()); }

// A Mini Cheetah built by hand from the MIT numbers (data/robots/mini_cheetah/README.md; independent of the URDF
// loader; hip and knee turn about -y as in robot_model.h; the hip-link inertia's z moment is raised to 1.0e-3 kg m^2 so that it satisfies the
// triangle inequality). Rotor masses are lumped into the link carrying the joint.
inline RobotModel HandBuiltModel() {
  RobotModel m;
  m.name = "hand_built_mini_cheetah";
  m.gravity = 9.81;
  Link& trunk = m.links[0];
  trunk.name = "trunk";
  trunk.parent = -1;
  trunk.inertia.mass = 3.3;
  trunk.inertia.inertia_com = Eigen::Vector3d(11253e-6, 36203e-6, 42673e-6).asDiagonal();
  const Eigen::Matrix3d mirror = Eigen::Vector3d(1.0, -1.0, 1.0).asDiagonal();
  Eigen::Matrix3d i_abad, i_hip, i_knee;
  i_abad << 381, 58, 0.45, 58, 560, 0.95, 0.45, 0.95, 444;
  i_hip << 1983, 245, 13, 245, 2103, 1.5, 13, 1.5, 1000;
  i_knee = RotY(M_PI / 2) * Eigen::Vector3d(6, 248, 245).asDiagonal() * RotY(M_PI / 2).transpose();
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const double s = SideSign(leg);
    const double fx = (leg < 2) ? 1.0 : -1.0;
    const Eigen::Matrix3d mir = (s > 0) ? Eigen::Matrix3d::Identity() : mirror;
    m.legs.abad_in_body[leg] = Eigen::Vector3d(fx * 0.19, s * 0.049, 0.0);
    m.legs.hip_in_abad[leg] = Eigen::Vector3d(0.0, s * 0.062, 0.0);
    m.legs.knee_in_hip[leg] = Eigen::Vector3d(0.0, 0.0, -0.209);
    m.legs.foot_in_knee[leg] = Eigen::Vector3d(0.0, s * 0.004, -0.195);
    m.srbm_hip_in_body[leg] = Eigen::Vector3d(fx * 0.19, s * 0.1, 0.0);
    const int a = 1 + 3 * leg;
    Link& abad = m.links[a];
    abad.name = "abad_" + std::to_string(leg);
    abad.parent = 0;
    abad.joint_origin = m.legs.abad_in_body[leg];
    abad.joint_axis = Eigen::Vector3d::UnitX();
    abad.inertia.mass = 0.54 + 0.055;
    abad.inertia.com = Eigen::Vector3d(0.0, s * 0.036, 0.0);
    abad.inertia.inertia_com = mir * i_abad * 1e-6 * mir;
    Link& hip = m.links[a + 1];
    hip.name = "hip_" + std::to_string(leg);
    hip.parent = a;
    hip.joint_origin = m.legs.hip_in_abad[leg];
    hip.joint_axis = -Eigen::Vector3d::UnitY();
    hip.inertia.mass = 0.634 + 0.055;
    hip.inertia.com = Eigen::Vector3d(0.0, s * 0.016, -0.02);
    hip.inertia.inertia_com = mir * i_hip * 1e-6 * mir;
    Link& knee = m.links[a + 2];
    knee.name = "knee_" + std::to_string(leg);
    knee.parent = a + 1;
    knee.joint_origin = m.legs.knee_in_hip[leg];
    knee.joint_axis = -Eigen::Vector3d::UnitY();
    knee.inertia.mass = 0.064 + 0.055;
    knee.inertia.com = Eigen::Vector3d(0.0, 0.0, -0.061);
    knee.inertia.inertia_com = i_knee * 1e-6;
    m.nominal_q.segment<3>(3 * leg) = Eigen::Vector3d(0.0, -1.45, 2.65);
  }
  const double gr[3] = {6.0, 6.0, 9.33};
  for (int t = 0; t < kJointsPerLeg; ++t) {
    m.joint_types[t].gear_ratio = gr[t];
    m.joint_types[t].rotor_inertia = 63e-6;
  }
  return m;
}

// A random state: unit quaternion uniform on SO(3), joints within +-1.5 rad around the
// nominal pose, velocities up to the given magnitudes (m/s, rad/s).
inline MultibodyState RandomState(const RobotModel& model, std::mt19937_64& rng,
                                  double base_speed = 1.0, double joint_speed = 5.0) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> n(0.0, 1.0);
  MultibodyState s;
  s.p_W = Eigen::Vector3d(u(rng), u(rng), 0.5 + u(rng));
  s.quat_WB = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
  for (int j = 0; j < kNumJoints; ++j) s.q(j) = model.nominal_q(j) + 1.5 * u(rng);
  for (int i = 0; i < 6; ++i) s.v(i) = base_speed * u(rng);
  for (int j = 0; j < kNumJoints; ++j) s.v(6 + j) = joint_speed * u(rng);
  return s;
}

// The configuration moved by dt along the tangent direction `dv` (18): p += R_WB dv_lin dt,
// R_WB <- R_WB Exp(dv_ang dt), q += dv_joint dt. Velocities are kept.
inline MultibodyState Retract(const MultibodyState& s, const VelocityVector& dv, double dt) {
  MultibodyState out = s;
  const Eigen::Matrix3d r = RotationWB(s);
  out.p_W = s.p_W + r * dv.head<3>() * dt;
  out.quat_WB = Eigen::Quaterniond(r * ExpSO3(dv.segment<3>(3) * dt));
  out.q = s.q + dv.tail<kNumJoints>() * dt;
  return out;
}

}  // namespace landkit::plant::testing

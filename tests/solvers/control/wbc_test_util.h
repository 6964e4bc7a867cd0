// Shared by the WBC tests and benchmark: the repository's robot, a standing state and seeded
// random states/commands near it.
#pragma once

#include <random>
#include <string>

#include <Eigen/Geometry>

#include "plant/multibody.h"
#include "plant/robot_loader.h"
#include "plant/robot_model.h"
#include "plant/rotation.h"
#include "solvers/control/wbc.h"

namespace landkit::solvers::testing {

inline plant::RobotModel WbcTestModel() {
  return plant::LoadRobotModel(LANDKIT_SOURCE_DIR "/data/robots/mini_cheetah");
}

// Crouch (0, -0.8, 1.6) per leg (robot_model.h: foot roughly under the hip), level trunk, at
// rest, raised so that the lowest foot point is at z = 0.
inline plant::MultibodyState StandingState(const plant::RobotModel& model,
                                           plant::RobotData& data) {
  plant::MultibodyState s;
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    s.q.segment<3>(3 * leg) << 0.0, -0.8, 1.6;
  }
  plant::ForwardKinematics(model, data, s);
  double z_min = 1e9;
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    z_min = std::min(z_min, plant::ContactPosition(
                                data, plant::ContactIndex(leg, plant::ContactKind::kFoot))
                                .z());
  }
  s.p_W.z() = -z_min;
  return s;
}

// Standing state perturbed: joint angles ±0.2 rad, attitude ±0.2 rad, velocities ±0.5 (m/s,
// rad/s) on the base and ±2 rad/s on the joints.
inline plant::MultibodyState RandomState(const plant::RobotModel& model, plant::RobotData& data,
                                         std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  plant::MultibodyState s = StandingState(model, data);
  for (int j = 0; j < plant::kNumJoints; ++j) s.q(j) += 0.2 * u(rng);
  const Eigen::Vector3d rpy(0.2 * u(rng), 0.2 * u(rng), u(rng));
  s.quat_WB = Eigen::Quaterniond(plant::RotationFromEulerZYX<double>(rpy));
  s.p_W += Eigen::Vector3d(0.05 * u(rng), 0.05 * u(rng), 0.02 * u(rng));
  for (int i = 0; i < 6; ++i) s.v(i) = 0.5 * u(rng);
  for (int i = 6; i < plant::kNv; ++i) s.v(i) = 2.0 * u(rng);
  return s;
}

// A command near the state: body targets a few cm / 0.1 rad away with small velocities and
// accelerations, feet targets a few cm from the current feet, plan forces ≈ weight / stance
// count with some tangential part inside the cone.
inline WbcCommand RandomCommand(const plant::RobotModel& model, plant::RobotData& data,
                                const plant::MultibodyState& s, const StanceMask& stance,
                                std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto rv = [&](double scale) -> Eigen::Vector3d { return Eigen::Vector3d(u(rng), u(rng), u(rng)) * scale; };
  plant::ForwardKinematics(model, data, s);
  WbcCommand c;
  c.p_W = s.p_W + rv(0.03);
  c.v_W = rv(0.3);
  c.a_W = rv(1.0);
  c.R_WB = plant::ExpSO3(rv(0.1)) * plant::RotationWB(s);
  c.omega_W = rv(0.3);
  c.omegadot_W = rv(2.0);
  int n_stance = 0;
  for (bool b : stance) n_stance += b ? 1 : 0;
  const double weight = model.TotalMass() * model.gravity;
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    const int ci = plant::ContactIndex(leg, plant::ContactKind::kFoot);
    c.p_W_foot[leg] = plant::ContactPosition(data, ci) + rv(0.03);
    c.v_W_foot[leg] = rv(0.3);
    c.a_W_foot[leg] = rv(3.0);
    const double fz = n_stance > 0 ? weight / n_stance : 0.0;
    c.f_plan_W[leg] = Eigen::Vector3d(0.1 * fz * u(rng), 0.1 * fz * u(rng), fz);
  }
  return c;
}

}  // namespace landkit::solvers::testing

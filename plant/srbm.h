// Single-rigid-body model (SRBM) of the Mini Cheetah: the continuous dynamics the landing NLP
// discretizes (solvers/planning/landing_nlp.h). Templated on the scalar type; header-only; no allocation.
//
// State x (12) = [p_W (3), Theta = (roll, pitch, yaw) ZYX (3), omega_B (3), pdot_W (3)].
// Inputs: foot positions c_W (12, leg-major) and ground reaction forces f_W (12, leg-major).
//   m pddot        = sum_i f_i + m g
//   I omegadot_B   = R^T sum_i (c_i - p) x f_i - omega_B x (I omega_B)
//   Thetadot       = T(Theta) omega_B            (rotation.h; singular at pitch = +-pi/2)
// The legs are massless in this model; SrbmParams come from the full model's composite inertia
// at the nominal pose (MakeSrbmParams in srbm_params.h), so the two cannot drift apart.
#pragma once

#include <array>

#include <Eigen/Core>

#include "plant/robot_model.h"
#include "plant/rotation.h"

namespace landkit::plant {

struct SrbmParams {
  double mass = 0.0;                                         // kg
  Eigen::Matrix3d inertia_B = Eigen::Matrix3d::Identity();   // about the COM, body axes
  Eigen::Matrix3d inertia_B_inv = Eigen::Matrix3d::Identity();
  double gravity = 9.81;                                     // m/s^2 along -z
  std::array<Eigen::Vector3d, kNumLegs> hip_in_body;         // SRBM hip locations in B
};

template <typename T>
using SrbmState = Eigen::Matrix<T, 12, 1>;
template <typename T>
using SrbmLegVector = Eigen::Matrix<T, 12, 1>;

// xdot = f(x, c, f). Frames and units as in the file comment.
template <typename T>
SrbmState<T> SrbmDynamics(const SrbmParams& prm, const SrbmState<T>& x,
                          const SrbmLegVector<T>& c_W, const SrbmLegVector<T>& f_W) {
  const Vec3<T> p = x.template segment<3>(0);
  const Vec3<T> rpy = x.template segment<3>(3);
  const Vec3<T> w = x.template segment<3>(6);
  const Vec3<T> v = x.template segment<3>(9);
  const Mat3<T> r = RotationFromEulerZYX(rpy);
  Vec3<T> force = Vec3<T>::Zero();
  Vec3<T> moment_W = Vec3<T>::Zero();
  for (int i = 0; i < kNumLegs; ++i) {
    const Vec3<T> fi = f_W.template segment<3>(3 * i);
    const Vec3<T> ci = c_W.template segment<3>(3 * i);
    force += fi;
    moment_W += (ci - p).cross(fi);
  }
  const Mat3<T> inertia = prm.inertia_B.template cast<T>();
  const Mat3<T> inertia_inv = prm.inertia_B_inv.template cast<T>();
  SrbmState<T> xdot;
  xdot.template segment<3>(0) = v;
  xdot.template segment<3>(3) = EulerRateFromBodyRate(rpy) * w;
  xdot.template segment<3>(6) = inertia_inv * (r.transpose() * moment_W - w.cross(inertia * w));
  xdot.template segment<3>(9) = force / T(prm.mass);
  xdot(11) -= T(prm.gravity);
  return xdot;
}

}  // namespace landkit::plant

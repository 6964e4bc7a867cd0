// Orientation helpers shared by the SRBM, the NLP and the analyses, templated on the scalar so
// that the same code runs on double and on automatic-differentiation types.
//
// Euler convention (used everywhere in landkit): Theta = (roll, pitch, yaw) = (phi, theta, psi),
// intrinsic Z-Y-X, R_WB = Rz(yaw) * Ry(pitch) * Rx(roll). omega_B is the body angular velocity in
// the body frame. The rate map Theta_dot = T(Theta) * omega_B is singular at pitch = +-pi/2
// (cos(pitch) = 0, "gimbal lock"): T's first and last rows blow up as 1/cos(pitch). Callers that
// integrate Euler angles must keep |pitch| < pi/2; the landing NLP bounds |pitch| <= 1.45 rad.
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace landkit::plant {

template <typename T>
using Vec3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Mat3 = Eigen::Matrix<T, 3, 3>;

template <typename T>
Mat3<T> RotX(const T& a) {
  using std::cos;
  using std::sin;
  const T c = cos(a), s = sin(a);
  Mat3<T> r;
  r << T(1), T(0), T(0), T(0), c, -s, T(0), s, c;
  return r;
}

template <typename T>
Mat3<T> RotY(const T& a) {
  using std::cos;
  using std::sin;
  const T c = cos(a), s = sin(a);
  Mat3<T> r;
  r << c, T(0), s, T(0), T(1), T(0), -s, T(0), c;
  return r;
}

template <typename T>
Mat3<T> RotZ(const T& a) {
  using std::cos;
  using std::sin;
  const T c = cos(a), s = sin(a);
  Mat3<T> r;
  r << c, -s, T(0), s, c, T(0), T(0), T(0), T(1);
  return r;
}

// R_WB from (roll, pitch, yaw), ZYX.
template <typename T>
Mat3<T> RotationFromEulerZYX(const Vec3<T>& rpy) {
  return RotZ(rpy(2)) * RotY(rpy(1)) * RotX(rpy(0));
}

// T(Theta) with Theta_dot = T(Theta) * omega_B (ZYX). Singular at cos(pitch) = 0.
template <typename T>
Mat3<T> EulerRateFromBodyRate(const Vec3<T>& rpy) {
  using std::cos;
  using std::sin;
  const T sr = sin(rpy(0)), cr = cos(rpy(0));
  const T cp = cos(rpy(1)), tp = sin(rpy(1)) / cp;
  Mat3<T> m;
  m << T(1), sr * tp, cr * tp,  //
      T(0), cr, -sr,           //
      T(0), sr / cp, cr / cp;
  return m;
}

// (roll, pitch, yaw) from a rotation matrix, ZYX; pitch in [-pi/2, pi/2].
inline Eigen::Vector3d EulerZYXFromRotation(const Eigen::Matrix3d& r) {
  const double pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  const double roll = std::atan2(r(2, 1), r(2, 2));
  const double yaw = std::atan2(r(1, 0), r(0, 0));
  return {roll, pitch, yaw};
}

template <typename T>
Mat3<T> Skew(const Vec3<T>& v) {
  Mat3<T> s;
  s << T(0), -v(2), v(1), v(2), T(0), -v(0), -v(1), v(0), T(0);
  return s;
}

// Rotation angle of a rotation matrix (angle of its axis-angle form), in [0, pi].
inline double RotationAngle(const Eigen::Matrix3d& r) {
  const double c = std::clamp(0.5 * (r.trace() - 1.0), -1.0, 1.0);
  return std::acos(c);
}

// Exponential map so(3) -> SO(3) (Rodrigues), for perturbations on the rotation manifold.
inline Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& w) {
  const double th = w.norm();
  const Eigen::Matrix3d k = Skew<double>(w);
  if (th < 1e-12) return Eigen::Matrix3d::Identity() + k;
  return Eigen::Matrix3d::Identity() + std::sin(th) / th * k +
         (1.0 - std::cos(th)) / (th * th) * k * k;
}

}  // namespace landkit::plant

// Leg kinematics of the Mini Cheetah in the body frame, templated on the scalar type (double,
// Eigen::AutoDiffScalar, ceres::Jet). Header-only; no allocation.
//
// Chain for leg l with joint angles q = (ab/ad, hip, knee):
//   p_B_foot = a + Rx(q0) * (h + Ry(-q1) * (k + Ry(-q2) * f))
// with a = abad_in_body, h = hip_in_abad, k = knee_in_hip, f = foot_in_knee (LegGeometry).
// The hip and knee turn about -y of their (unrotated) frames, which reproduces the MIT
// Cheetah-Software convention (its hip frame is rotated by pi about z and turns about +y):
// hip < 0 swings the thigh backward, knee > 0 swings the shank forward, so the knee points
// backward as on the real robot. The loader checks the URDF axes match (robot_model.h).
#pragma once

#include <cmath>

#include "plant/robot_model.h"
#include "plant/rotation.h"

namespace landkit::plant {

template <typename T>
Vec3<T> KneePositionInBody(const LegGeometry& g, int leg, const Vec3<T>& q) {
  const Vec3<T> k = g.knee_in_hip[leg].template cast<T>();
  const Vec3<T> h = g.hip_in_abad[leg].template cast<T>();
  const Vec3<T> a = g.abad_in_body[leg].template cast<T>();
  return a + RotX(q(0)) * (h + RotY(T(-q(1))) * k);
}

template <typename T>
Vec3<T> FootPositionInBody(const LegGeometry& g, int leg, const Vec3<T>& q) {
  const Vec3<T> f = g.foot_in_knee[leg].template cast<T>();
  const Vec3<T> k = g.knee_in_hip[leg].template cast<T>();
  const Vec3<T> h = g.hip_in_abad[leg].template cast<T>();
  const Vec3<T> a = g.abad_in_body[leg].template cast<T>();
  return a + RotX(q(0)) * (h + RotY(T(-q(1))) * (k + RotY(T(-q(2))) * f));
}

// d p_B_foot / d q (3x3), analytic.
template <typename T>
Mat3<T> FootJacobianInBody(const LegGeometry& g, int leg, const Vec3<T>& q) {
  const Vec3<T> f = g.foot_in_knee[leg].template cast<T>();
  const Vec3<T> k = g.knee_in_hip[leg].template cast<T>();
  const Vec3<T> h = g.hip_in_abad[leg].template cast<T>();
  const Mat3<T> rx = RotX(q(0)), ry1 = RotY(T(-q(1))), ry2 = RotY(T(-q(2)));
  const Vec3<T> ex(T(1), T(0), T(0)), ey(T(0), T(-1), T(0));  // ey: the hip/knee axis, -y
  const Vec3<T> shank = ry2 * f;              // knee -> foot, in the thigh frame
  const Vec3<T> thigh = ry1 * (k + shank);    // hip -> foot, in the ab/ad frame
  Mat3<T> j;
  j.col(0) = ex.cross(rx * (h + thigh));
  j.col(1) = rx * ey.cross(thigh);
  j.col(2) = rx * (ry1 * ey.cross(shank));
  return j;
}

enum class IkStatus { kOk, kOutOfReach };

struct IkResult {
  IkStatus status = IkStatus::kOk;
  Eigen::Vector3d q = Eigen::Vector3d::Zero();  // best effort (clamped) when out of reach
};

// Analytic inverse kinematics for a foot target in the body frame. Picks the branch with the
// foot below the hip and the knee bent backwards (q2 >= 0). Assumes the Mini Cheetah structure:
// hip offset along y, thigh and shank along -z of their frames (x components zero), which the
// loader checks. Out-of-reach targets return kOutOfReach and the angles of the nearest
// reachable point along the same direction. Joint limits are not checked here.
// Branch: q2 in [0, pi], i.e. the knee behind the hip-foot line.
inline IkResult FootInverseKinematics(const LegGeometry& g, int leg,
                                      const Eigen::Vector3d& p_B_foot) {
  IkResult out;
  const double d = g.hip_in_abad[leg].y() + g.knee_in_hip[leg].y() + g.foot_in_knee[leg].y();
  const double l1 = -g.knee_in_hip[leg].z();
  const double l2 = -g.foot_in_knee[leg].z();
  const Eigen::Vector3d r = p_B_foot - g.abad_in_body[leg];
  // Ab/ad: in the y-z plane, (r_y, r_z) = Rot(q0) * (d, zr) with zr < 0 the sagittal height.
  double yz2 = r.y() * r.y() + r.z() * r.z() - d * d;
  if (yz2 < 0.0) {
    out.status = IkStatus::kOutOfReach;
    yz2 = 0.0;
  }
  const double zr = -std::sqrt(yz2);
  out.q(0) = std::atan2(r.z(), r.y()) - std::atan2(zr, d);
  out.q(0) = std::remainder(out.q(0), 2.0 * M_PI);
  // Sagittal two-link problem: (x, zr) = (l1 sin q1 + l2 sin(q1+q2), -l1 cos q1 - l2 cos(q1+q2)).
  const double x = r.x();
  double len = std::hypot(x, zr);
  const double len_max = l1 + l2, len_min = std::abs(l1 - l2);
  double cx = x, cz = zr;
  if (len > len_max || len < len_min) {
    out.status = IkStatus::kOutOfReach;
    const double target = std::clamp(len, len_min + 1e-12, len_max);
    if (len < 1e-12) {
      cx = 0.0;
      cz = -target;
    } else {
      cx = x * target / len;
      cz = zr * target / len;
    }
    len = target;
  }
  const double c2 = std::clamp((len * len - l1 * l1 - l2 * l2) / (2.0 * l1 * l2), -1.0, 1.0);
  out.q(2) = std::acos(c2);
  out.q(1) = std::atan2(cx, -cz) - std::atan2(l2 * std::sin(out.q(2)), l1 + l2 * c2);
  return out;
}

}  // namespace landkit::plant

// What the SRBM integration test and the integration benchmark integrate: hand-built SRBM
// parameters (MIT's convex-MPC values m = 9 kg, I = diag(0.07, 0.26, 0.242) kg m^2, hips at
// (+-0.19, +-0.1, 0) m; header-only, no robot loader), the author's knot spacing of a landing
// plan, and seeded stance-like inputs of one plan segment.
#pragma once

#include <random>
#include <vector>

#include <Eigen/Core>

#include "plant/rotation.h"
#include "plant/srbm.h"

namespace landkit::integrate::testing {

inline plant::SrbmParams HandSrbmParams() {
  plant::SrbmParams p;
  p.mass = 9.0;
  p.inertia_B = Eigen::Vector3d(0.07, 0.26, 0.242).asDiagonal();
  p.inertia_B_inv = p.inertia_B.inverse();
  p.gravity = 9.81;
  p.hip_in_body = {Eigen::Vector3d(0.19, -0.1, 0.0), Eigen::Vector3d(0.19, 0.1, 0.0),
                   Eigen::Vector3d(-0.19, -0.1, 0.0), Eigen::Vector3d(-0.19, 0.1, 0.0)};
  return p;
}

// The author's knot times: dt = [0.05, 0.02 x 15, 0.05, 0.05, 0.1, 0.2] s (21 knots, 0.75 s).
inline std::vector<double> PlanKnots() {
  std::vector<double> dt = {0.05};
  for (int i = 0; i < 15; ++i) dt.push_back(0.02);
  for (double d : {0.05, 0.05, 0.1, 0.2}) dt.push_back(d);
  std::vector<double> t = {0.0};
  for (double d : dt) t.push_back(t.back() + d);
  return t;
}

// One segment's inputs, world frame: every foot at its hip's ground projection at the pose x0
// (moved by up to `foot_jitter` m in x and y when foot_jitter > 0), forces within 5 % of
// m g / 4 per leg with lateral parts up to 2 % of the normal force; zero force in `flight`.
// Draws from `rng` in a fixed order (per leg: jitter x, y; then f_z unless flight; f_x, f_y).
inline void SeededSegmentInputs(const plant::SrbmParams& prm, const Eigen::Ref<const Eigen::VectorXd>& x0,
                                bool flight, double foot_jitter, std::mt19937& rng,
                                plant::SrbmLegVector<double>* c, plant::SrbmLegVector<double>* f) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const Eigen::Matrix3d r = plant::RotationFromEulerZYX<double>(x0.segment<3>(3));
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    Eigen::Vector3d foot = x0.head<3>() + r * prm.hip_in_body[leg];
    if (foot_jitter > 0.0) {
      foot.x() += foot_jitter * unit(rng);
      foot.y() += foot_jitter * unit(rng);
    }
    foot.z() = 0.0;
    const double fz = flight ? 0.0 : prm.mass * prm.gravity / 4.0 * (1.0 + 0.05 * unit(rng));
    c->segment<3>(3 * leg) = foot;
    f->segment<3>(3 * leg) = Eigen::Vector3d(0.02 * fz * unit(rng), 0.02 * fz * unit(rng), fz);
  }
}

}  // namespace landkit::integrate::testing

// State-estimate error: a perturbation of what a controller sees of the trunk, applied between
// World::Sense() and Controller::Tick() by the closed loop. The world and every recorded metric
// keep the true state; only the controller's view is wrong. Joint encoders are never perturbed
// (the robot's encoders are accurate; the body estimate is what a real estimator gets wrong).
//
// The model, per control tick, with scale s = `level`:
//   rpy_seen     = rpy     + s * (rpy_bias     + rpy_noise     * n1)    (rad, ZYX)
//   omega_B_seen = omega_B + s * (omega_bias   + omega_noise   * n2)    (rad/s, body frame)
//   v_W_seen     = v_W     + s * (v_bias       + v_noise       * n3)    (m/s, world frame)
// n1..n3 are independent standard normal 3-vectors drawn fresh at every tick from one
// std::mt19937_64 seeded with `seed` (so a drop with the same seed sees the same noise). R_WB is
// rebuilt from the perturbed rpy so the two stay consistent; p_W is not perturbed.
//
// "Frozen while airborne" (the hardware situation of a robot whose estimator cannot follow a
// free fall): from the first tick until the first ground-truth foot contact of the run, the
// controller sees the body estimate of the FIRST tick (the robot at release: p_W, R_WB, rpy,
// omega_B and v_W exactly as they were then, plus the bias/noise above, noise redrawn each
// tick). From the first true foot contact on, the estimate tracks the (perturbed) truth again.
// Joint angles and rates are live throughout. For a release at rest this means the controller
// plans its landing for a robot it believes is hovering at its release attitude.
//
// The reference unit, level = 1 (`Reference()`): biases 0.05 rad on roll, pitch and yaw, 0.1 rad/s
// on each body rate, 0.2 m/s on each velocity component (all positive); noise standard
// deviations 0.01 rad, 0.05 rad/s, 0.05 m/s per component. A sweep axis `estimate_error` scales it.
#pragma once

#include <cstdint>
#include <random>
#include <string>

#include <Eigen/Core>

#include "plant/controller_interface.h"

namespace landkit::analyses {

struct EstimateErrorOptions {
  double level = 0.0;  // scale of everything below; 0 with freeze_airborne false = no error
  Eigen::Vector3d rpy_bias = Eigen::Vector3d::Zero();    // rad
  Eigen::Vector3d omega_bias = Eigen::Vector3d::Zero();  // rad/s
  Eigen::Vector3d v_bias = Eigen::Vector3d::Zero();      // m/s
  double rpy_noise = 0.0;    // rad, standard deviation per component
  double omega_noise = 0.0;  // rad/s
  double v_noise = 0.0;      // m/s
  bool freeze_airborne = false;
  std::uint64_t seed = 1;

  // The level-1 model described above (freeze off, seed 1).
  static EstimateErrorOptions Reference();
  // True when the perturbation changes anything.
  bool Active() const;
  // Throws common::ConfigError(source, field, why) for non-finite values, level < 0, noise < 0.
  void Validate(const std::string& source) const;
};

// Applies EstimateErrorOptions tick by tick. Allocation-free after construction.
class EstimateError {
 public:
  explicit EstimateError(const EstimateErrorOptions& options);
  // Perturbs in->body. `foot_touched` = a foot has touched the ground (ground truth) at or before
  // this tick; it ends the frozen phase for good.
  void Apply(plant::ControllerInput* in, bool foot_touched);

 private:
  EstimateErrorOptions o_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  bool have_frozen_ = false, released_ = false;
  plant::BodyState frozen_;
};

}  // namespace landkit::analyses

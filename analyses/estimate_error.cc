#include "analyses/estimate_error.h"

#include <cmath>

#include "plant/rotation.h"
#include "toolkit/common/error.h"

namespace landkit::analyses {

EstimateErrorOptions EstimateErrorOptions::Reference() {
  EstimateErrorOptions o;
  o.level = 1.0;
  o.rpy_bias = Eigen::Vector3d::Constant(0.05);
  o.omega_bias = Eigen::Vector3d::Constant(0.1);
  o.v_bias = Eigen::Vector3d::Constant(0.2);
  o.rpy_noise = 0.01;
  o.omega_noise = 0.05;
  o.v_noise = 0.05;
  return o;
}

bool EstimateErrorOptions::Active() const {
  if (freeze_airborne) return true;
  if (level == 0.0) return false;
  return !rpy_bias.isZero(0.0) || !omega_bias.isZero(0.0) || !v_bias.isZero(0.0) ||
         rpy_noise > 0.0 || omega_noise > 0.0 || v_noise > 0.0;
}

void EstimateErrorOptions::Validate(const std::string& source) const {
  auto fail = [&](const std::string& key, const std::string& why) {
    throw common::ConfigError(source, "estimate_error." + key, why);
  };
  if (!std::isfinite(level) || level < 0.0) fail("level", "must be finite and >= 0");
  if (!rpy_bias.allFinite()) fail("rpy_bias", "must be finite");
  if (!omega_bias.allFinite()) fail("omega_bias", "must be finite");
  if (!v_bias.allFinite()) fail("v_bias", "must be finite");
  if (!std::isfinite(rpy_noise) || rpy_noise < 0.0) fail("rpy_noise", "must be finite and >= 0");
  if (!std::isfinite(omega_noise) || omega_noise < 0.0)
    fail("omega_noise", "must be finite and >= 0");
  if (!std::isfinite(v_noise) || v_noise < 0.0) fail("v_noise", "must be finite and >= 0");
}

EstimateError::EstimateError(const EstimateErrorOptions& options) : o_(options), rng_(options.seed) {}

void EstimateError::Apply(plant::ControllerInput* in, bool foot_touched) {
  if (o_.freeze_airborne) {
    if (!have_frozen_) {
      frozen_ = in->body;
      have_frozen_ = true;
    }
    if (foot_touched) released_ = true;
    if (!released_) in->body = frozen_;
  }
  if (o_.level == 0.0) return;
  auto noise3 = [&](double sigma) {
    Eigen::Vector3d n;
    for (int k = 0; k < 3; ++k) n(k) = normal_(rng_);
    return Eigen::Vector3d(sigma * n);
  };
  // Always draw all nine numbers so the stream does not depend on which sigmas are zero.
  const Eigen::Vector3d n_rpy = noise3(o_.rpy_noise);
  const Eigen::Vector3d n_w = noise3(o_.omega_noise);
  const Eigen::Vector3d n_v = noise3(o_.v_noise);
  plant::BodyState& b = in->body;
  b.rpy += o_.level * (o_.rpy_bias + n_rpy);
  b.R_WB = plant::RotationFromEulerZYX<double>(b.rpy);
  b.omega_B += o_.level * (o_.omega_bias + n_w);
  b.v_W += o_.level * (o_.v_bias + n_v);
}

}  // namespace landkit::analyses

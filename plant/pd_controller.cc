#include "plant/pd_controller.h"

#include <cmath>
#include <string>

#include "toolkit/common/error.h"

namespace landkit::plant {

ControllerOutput ZeroTorqueController::Tick(const ControllerInput&) noexcept {
  ControllerOutput out;
  out.status = ControllerStatus::kOk;
  out.message = "zero torque";
  return out;
}

void PdHoldOptions::Validate() const {
  for (int i = 0; i < kJointsPerLeg; ++i) {
    // Key suffix "[i]" built by appending (a "[" + string concatenation trips a GCC 12
    // -Wrestrict false positive).
    std::string idx(1, '[');
    idx += static_cast<char>('0' + i);
    idx += ']';
    if (!std::isfinite(q_target[i]))
      throw common::ConfigError("PdHoldOptions", "q_target" + idx, "must be finite");
    if (!std::isfinite(kp[i]) || kp[i] < 0.0)
      throw common::ConfigError("PdHoldOptions", "kp" + idx, "must be finite and >= 0");
    if (!std::isfinite(kd[i]) || kd[i] < 0.0)
      throw common::ConfigError("PdHoldOptions", "kd" + idx, "must be finite and >= 0");
  }
}

PdHoldController::PdHoldController(const PdHoldOptions& options) {
  options.Validate();
  for (int j = 0; j < kNumJoints; ++j) {
    command_.q_des(j) = options.q_target[j % 3];
    command_.kp(j) = options.kp[j % 3];
    command_.kd(j) = options.kd[j % 3];
  }
}

PdHoldController::PdHoldController(const JointVector& q_target, const JointVector& kp,
                                   const JointVector& kd) {
  if (!q_target.allFinite())
    throw common::ConfigError("PdHoldController", "q_target", "must be finite");
  if (!kp.allFinite() || (kp.array() < 0.0).any())
    throw common::ConfigError("PdHoldController", "kp", "must be finite and >= 0");
  if (!kd.allFinite() || (kd.array() < 0.0).any())
    throw common::ConfigError("PdHoldController", "kd", "must be finite and >= 0");
  command_.q_des = q_target;
  command_.kp = kp;
  command_.kd = kd;
}

ControllerOutput PdHoldController::Tick(const ControllerInput&) noexcept {
  ControllerOutput out;
  out.command = command_;
  out.status = ControllerStatus::kOk;
  out.message = "pd hold";
  return out;
}

}  // namespace landkit::plant

// Baseline controllers implementing plant::Controller, for tests and as the baseline every
// landing is compared with (a plain joint-PD landing: the robot held in a crouch by joint PD).
//
// - ZeroTorqueController: limp robot, zero command; status kOk.
// - PdHoldController: joint PD holding fixed target angles (a landing crouch), zero feedforward.
//   The PD is evaluated by the motor board at the physics rate (controller_interface.h).
#pragma once

#include <array>
#include <string_view>

#include "plant/controller_interface.h"
#include "plant/robot_model.h"

namespace landkit::plant {

class ZeroTorqueController final : public Controller {
 public:
  void Reset(const ControllerInput&) override {}
  ControllerOutput Tick(const ControllerInput& in) noexcept override;
  std::string_view Name() const noexcept override { return "zero_torque"; }
};

struct PdHoldOptions {
  // Target angles per joint type (ab/ad, hip, knee), applied to all four legs. Default: the
  // crouch the landing NLP's initial guess uses (solvers/planning/initial_guess.h).
  std::array<double, kJointsPerLeg> q_target{0.0, -0.8, 1.6};
  // Gains per joint type. Defaults chosen on ODE drops of the PD crouch (feet 0.5 m above the
  // ground, 1 kHz, tests/toolkit/sim): Kp 25-80 with Kd 1-2 bounced and pitched (up to 38 deg,
  // slips > 3 cm at Kp 80 / Kd 1-2, the MIT recovery gains); Kd 4 damped the touchdown
  // (tilt < 1 deg at 0.5 and 1.0 m for Kp 40). Kp 40 sits between the MIT landing (25) and
  // recovery (80) stiffness.
  std::array<double, kJointsPerLeg> kp{40.0, 40.0, 40.0};  // N m / rad
  std::array<double, kJointsPerLeg> kd{4.0, 4.0, 4.0};     // N m s / rad
  // Throws common::ConfigError naming the field if a value is non-finite or a gain negative.
  void Validate() const;
};

class PdHoldController final : public Controller {
 public:
  explicit PdHoldController(const PdHoldOptions& options = PdHoldOptions{});
  // Holds arbitrary per-joint targets with per-joint gains (gains must be >= 0 and finite).
  PdHoldController(const JointVector& q_target, const JointVector& kp, const JointVector& kd);

  void Reset(const ControllerInput&) override {}
  ControllerOutput Tick(const ControllerInput& in) noexcept override;
  std::string_view Name() const noexcept override { return "pd_hold"; }

  const JointCommand& Command() const { return command_; }

 private:
  JointCommand command_;
};

}  // namespace landkit::plant

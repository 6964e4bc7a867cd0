// The one interface where a world (toolkit/sim) and a controller (solvers/, or the baselines in
// plant/pd_controller.h) meet. It lives in plant/ so that neither side includes the other: the
// controller can be deployed without the simulation, and the world can run any controller.
//
// Data flow per control tick:
//   world sensors -> ControllerInput {t, q, qd (encoders), body state estimate}
//   controller    -> ControllerOutput {JointCommand, status}
//   the motor board (the closed loop, at the physics rate) turns the JointCommand into a desired
//   joint torque with EvaluateJointCommand(), then the actuator model (actuator_model.h) clamps it.
// The PD part is evaluated at the physics rate on the latest q, qd, as the Mini Cheetah's motor
// boards do; a controller ticking at 500 Hz therefore still gets a stiff, stable joint PD.
//
// All vectors are joint-ordered (index 3 * leg + {ab/ad, hip, knee}, leg order FR, FL, HR, HL),
// in the URDF sign convention of robot_model.h. SI units.
#pragma once

#include <string_view>

#include <Eigen/Core>

#include "plant/robot_model.h"
#include "toolkit/common/enum_names.h"

namespace landkit::plant {

using JointVector = Eigen::Matrix<double, kNumJoints, 1>;

// Estimated (or true) state of the trunk frame B (origin at the trunk COM, robot_model.h).
struct BodyState {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();          // B origin in the world, m
  Eigen::Matrix3d R_WB = Eigen::Matrix3d::Identity();     // orientation of B in the world
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();          // ZYX Euler angles of R_WB, rad
  Eigen::Vector3d omega_B = Eigen::Vector3d::Zero();      // angular velocity, body frame, rad/s
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();          // velocity of the B origin, world, m/s
};

struct ControllerInput {
  double t = 0.0;                          // s, world time of the sample
  JointVector q = JointVector::Zero();     // joint encoder angles, rad
  JointVector qd = JointVector::Zero();    // joint encoder rates, rad/s
  BodyState body;                          // body state estimate
};

// What the controller asks of the motor boards:
//   tau_des = tau_ff + kp .* (q_des - q) + kd .* (qd_des - qd)
// kp = kd = 0 disables the PD part of a joint.
struct JointCommand {
  JointVector tau_ff = JointVector::Zero();  // N m
  JointVector q_des = JointVector::Zero();   // rad
  JointVector qd_des = JointVector::Zero();  // rad/s
  JointVector kp = JointVector::Zero();      // N m / rad
  JointVector kd = JointVector::Zero();      // N m s / rad
};

// Desired joint torque of a command at the current encoder readings. No allocation.
inline JointVector EvaluateJointCommand(const JointCommand& cmd, const JointVector& q,
                                        const JointVector& qd) {
  return cmd.tau_ff + cmd.kp.cwiseProduct(cmd.q_des - q) + cmd.kd.cwiseProduct(cmd.qd_des - qd);
}

enum class ControllerStatus {
  kOk,        // nominal operation
  kFallback,  // running a safe fallback (e.g. no feasible plan): command is still valid
  kFault,     // the controller could not compute a command (non-finite input or result); the
              // output is a safe hold of the controller's choosing, e.g. joint damping
};
inline constexpr common::EnumSpelling<ControllerStatus> kControllerStatusNames[] = {
    {ControllerStatus::kOk, "ok"},
    {ControllerStatus::kFallback, "fallback"},
    {ControllerStatus::kFault, "fault"},
};
// "ok", "fallback", "fault" (a string literal: no allocation).
inline const char* ControllerStatusName(ControllerStatus s) {
  return common::EnumName(kControllerStatusNames, s);
}

struct ControllerOutput {
  JointCommand command;
  ControllerStatus status = ControllerStatus::kOk;
  // A static description of the status (points to a string literal: no allocation per tick).
  std::string_view message;
  double compute_time = 0.0;  // s of wall time spent in the tick, 0 if not measured
};

// A controller ticked by a closed loop. Reset() is setup: it may allocate and may throw
// common::ConfigError. Tick() is the real-time path: it must not allocate, throw or block, and
// it must return finite, bounded commands for any finite input.
class Controller {
 public:
  virtual ~Controller() = default;
  // Called once before the first tick of a run, with the first sensor sample.
  virtual void Reset(const ControllerInput& first) = 0;
  virtual ControllerOutput Tick(const ControllerInput& in) noexcept = 0;
  virtual std::string_view Name() const noexcept = 0;
};

}  // namespace landkit::plant

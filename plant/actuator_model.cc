#include "plant/actuator_model.h"

#include <algorithm>
#include <cmath>

namespace landkit::plant {
namespace {
// Phase-current factor of the MIT model: torque = 1.5 * K_t * i (q-axis current convention).
constexpr double kCurrentFactor = 1.5;
// Back-EMF factor of the MIT model: bemf = 2 * K_t * motor rate.
constexpr double kBemfFactor = 2.0;
}  // namespace

double ActuatorTorque(const JointTypeParams& joint, const MotorParams& motor, double tau_des,
                      double qd) {
  const double gr = joint.gear_ratio;
  const double tau = std::clamp(tau_des, -joint.torque_limit, joint.torque_limit);
  const double tau_motor = tau / gr;
  const double current = tau_motor / (kCurrentFactor * motor.kt);
  const double bemf = qd * gr * motor.kt * kBemfFactor;
  const double voltage = std::clamp(current * motor.resistance + bemf, -motor.battery_voltage,
                                    motor.battery_voltage);
  const double tau_motor_out =
      std::clamp(kCurrentFactor * motor.kt * (voltage - bemf) / motor.resistance,
                 -motor.max_torque, motor.max_torque);
  // The board clamp also bounds the output. It only binds beyond the no-load speed, where the
  // back-EMF exceeds the battery voltage and the MIT formula brakes with up to the motor limit
  // whatever the command; landkit keeps the applied torque within the published clamp.
  return std::clamp(tau_motor_out * gr, -joint.torque_limit, joint.torque_limit);
}

JointVector ActuatorTorques(const RobotModel& model, const JointVector& tau_des,
                            const JointVector& qd) {
  JointVector out;
  for (int j = 0; j < kNumJoints; ++j)
    out(j) = ActuatorTorque(model.Joint(j), model.motor, tau_des(j), qd(j));
  return out;
}

double FullTorqueSpeed(const JointTypeParams& joint, const MotorParams& motor, double tau) {
  const double gr = joint.gear_ratio;
  const double tau_abs = std::abs(tau);
  if (tau_abs > joint.torque_limit || tau_abs / gr > motor.max_torque) return 0.0;
  const double ir = tau_abs / gr / (kCurrentFactor * motor.kt) * motor.resistance;
  return std::max(0.0, (motor.battery_voltage - ir) / (gr * motor.kt * kBemfFactor));
}

double JointFrictionTorque(const JointTypeParams& joint, double qd) {
  const double sign = (qd > 0.0) ? 1.0 : (qd < 0.0 ? -1.0 : 0.0);
  return -joint.damping * qd - joint.dry_friction * sign;
}

}  // namespace landkit::plant

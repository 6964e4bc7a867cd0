// Torque–speed model of the Mini Cheetah actuators (its numbers are in
// data/robots/mini_cheetah/robot.yaml), the one the MIT simulator uses, plus the joint's
// passive friction. Pure functions of (model, inputs); no allocation.
//
// Per joint, from a desired joint torque tau_des at joint rate qd:
//   1. board clamp:   tau = clamp(tau_des, +-torque_limit)         (17 / 17 / 26 N m)
//   2. motor torque:  tau_m = tau / gr;  current i = tau_m / (1.5 K_t)
//   3. voltage:       V = i R + bemf,  bemf = qd gr K_t * 2;  V = clamp(V, +-V_battery)
//   4. back:          tau_m = 1.5 K_t (V - bemf) / R, clamped to +-max motor torque
//   5. joint torque:  tau_applied = clamp(tau_m * gr, +-torque_limit)
// Step 5's clamp departs from the MIT model only beyond the no-load speed (|bemf| > V_battery,
// knee ~25.7 rad/s, ab/ad and hip 40 rad/s), where that model brakes with the full motor limit
// (28 N m at the knee) regardless of the command.
// The result is what the gearbox delivers; it does not include damping and dry friction.
// Damping and dry friction are separate (JointFrictionTorque) because a simulator may model them
// better than explicitly: OdeWorld applies the viscous part explicitly and the dry friction as
// an implicit, force-bounded joint motor row (no chatter at qd = 0), see ode_world.h.
// With the Mini Cheetah numbers the clamp-limited torque holds up to about 29 rad/s (ab/ad,
// hip) and 18.8 rad/s (knee, 26 N m); the motor-limited 3 N m (28 N m at the knee) to 18.3 rad/s.
#pragma once

#include "plant/controller_interface.h"
#include "plant/robot_model.h"

namespace landkit::plant {

// Applied joint torque (N m) for a desired joint torque (N m) at joint rate qd (rad/s).
double ActuatorTorque(const JointTypeParams& joint, const MotorParams& motor, double tau_des,
                      double qd);

// All 12 joints (joint type from the index, robot_model.h).
JointVector ActuatorTorques(const RobotModel& model, const JointVector& tau_des,
                            const JointVector& qd);

// Largest joint rate (rad/s, >= 0) at which |tau| (N m) is still delivered in the motoring
// direction (torque and rate of the same sign). Returns 0 if |tau| exceeds the static limit.
double FullTorqueSpeed(const JointTypeParams& joint, const MotorParams& motor, double tau);

// Explicit passive joint torque: -damping * qd - dry_friction * sign(qd) (N m).
// For integrators that take the friction explicitly; sign(0) = 0.
double JointFrictionTorque(const JointTypeParams& joint, double qd);

}  // namespace landkit::plant

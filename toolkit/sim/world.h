// The simulation world interface: reset to a state, step
// with a desired joint-torque command, report time, ground-truth state, sensors and contacts.
// Engine-independent; OdeWorld (ode_world.h) implements it with the Open Dynamics Engine.
//
// Frames and units: world frame W with z up and the ground plane at z = 0; trunk frame B as in
// plant/robot_model.h (origin at the trunk COM); joint vectors in the URDF sign convention,
// index 3 * leg + {ab/ad, hip, knee}. SI units.
#pragma once

#include <array>

#include <Eigen/Core>

#include "plant/controller_interface.h"
#include "plant/robot_model.h"

namespace landkit::sim {

using plant::JointVector;
using plant::kNumJoints;
using plant::kNumLegs;

// Initial condition of a run. The twist is that of the B origin.
struct InitialState {
  Eigen::Vector3d p_W{0.0, 0.0, 0.5};                  // B origin, m
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();       // ZYX Euler angles of R_WB, rad
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();       // linear velocity of B origin, world, m/s
  Eigen::Vector3d omega_B = Eigen::Vector3d::Zero();   // angular velocity, body frame, rad/s
  JointVector q = JointVector::Zero();                 // rad
  JointVector qd = JointVector::Zero();                // rad/s
};

// Ground-truth state after the last step (or reset).
struct WorldState {
  double t = 0.0;          // s
  plant::BodyState body;   // exact trunk state
  JointVector q = JointVector::Zero();
  JointVector qd = JointVector::Zero();
  std::array<Eigen::Vector3d, kNumLegs> p_W_foot{};  // foot points (FK foot point), world, m
  std::array<Eigen::Vector3d, kNumLegs> p_W_knee{};  // knee joint centres, world, m
  double trunk_clearance = 0.0;  // lowest corner of the trunk collision box above z = 0, m
};

// Contacts of the last step. Forces are those the ground applied to the robot during the step
// (constraint forces of the contact joints), world frame.
struct ContactReport {
  std::array<Eigen::Vector3d, kNumLegs> foot_force_W{};  // N, summed over a foot's contacts
  std::array<bool, kNumLegs> foot_contact{};
  std::array<bool, kNumLegs> knee_contact{};
  bool trunk_contact = false;
  double max_penetration = 0.0;  // deepest contact of the step, m (0 without contacts)
  int num_contacts = 0;
};

enum class StepStatus {
  kOk,
  kDiverged,  // the state became non-finite (or absurdly large); the world must be Reset
};

class World {
 public:
  virtual ~World() = default;
  // Places the robot exactly at the given state and sets the time to 0. Throws
  // common::ConfigError on non-finite values. May allocate.
  virtual void Reset(const InitialState& initial) = 0;
  // Advances one time step with the given desired joint torques (N m); the actuator model,
  // joint friction and rotor inertia are applied inside. Does not allocate.
  virtual StepStatus Step(const JointVector& tau_desired) = 0;
  virtual double Time() const = 0;
  virtual double TimeStep() const = 0;
  virtual const WorldState& State() const = 0;
  // What the controller sees: encoders and a body state estimate (ground truth unless the
  // world was configured with sensor noise or bias). Advances the sensor noise generator.
  virtual plant::ControllerInput Sense() = 0;
  virtual const ContactReport& Contacts() const = 0;
  // Joint torques the actuators delivered in the last step (after the torque-speed model and
  // the board clamp, before damping and dry friction), N m.
  virtual const JointVector& AppliedTorque() const = 0;
  // Steps since Reset whose desired torque had a non-finite entry. Such an entry is applied as
  // zero torque on its joint (the world cannot integrate it); a controller that produced it has
  // a fault, and the closed loop reports the count.
  virtual long NonFiniteTorqueSteps() const = 0;
};

}  // namespace landkit::sim

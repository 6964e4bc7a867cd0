// The Mini Cheetah in the Open Dynamics Engine (ODE 0.16, double precision), built from a
// plant::RobotModel (never from files). ODE headers appear only in ode_world.cc.
//
// What is modelled:
// - 13 rigid bodies (trunk + 12 leg links, rotor masses lumped as in the model). ODE needs the
//   COM at the body origin, so each ODE body sits at its link's COM with the link's axes; link
//   frames, geometry offsets and sensors are converted with the model's COM offsets.
// - 12 hinge joints with the model's axes; the URDF position limits as joint stops.
// - Collision: trunk box, one sphere per knee (at the knee joint, on the thigh), one sphere per
//   foot centred at the FK foot point, against a ground plane z = 0. Robot geoms never collide
//   with each other. Contacts: friction pyramid with dContactApprox1 (so mu is a coefficient,
//   not a force bound), no restitution, soft contact ERP 0.8 / CFM 1e-5 by default (below), at most
//   4 contacts per geom pair. With these settings we measured <= 1 mm penetration for
//   drops up to 1.5 m.
// - Stepping: dWorldStep (the direct solver; QuickStep is unreliable here), 1 kHz by default.
// - Actuators: each step, the desired torque goes through plant::ActuatorTorque (board clamp
//   17/17/26 N m, torque-speed limit at the current joint rate) and is applied as a hinge
//   torque, together with the explicit viscous damping -b qd.
// - Dry friction, two modes. Default: explicit and regularised,
//   -dry_friction * clamp(qd / dry_friction_rate, -1, 1), i.e. Coulomb friction above
//   dry_friction_rate (0.1 rad/s) and a stiff viscous law below it (slope 2 N m s / rad, stable
//   at 1 kHz with the rotor rows). Optional (implicit_dry_friction): the hinge's own motor row
//   with target rate 0 and force bound dry_friction, exact sticking without chatter; its
//   bounded rows make ODE's LCP pivot and cost ~4x per step when standing (bench_world:
//   ~180 vs ~45 us CPU), too slow for the drop sweeps.
// - Reflected rotor inertia gr^2 I_rotor: one extra implicit row per joint, a dAMotor about the
//   joint axis whose velocity target is the current joint rate and whose CFM is h / I_refl.
//   That row produces the torque -I_refl * (qd_new - qd_old) / h, i.e. the rotor's inertial
//   reaction on the joint coordinate, solved together with the contacts. Approximation: the
//   rotor's own spin about axes other than the joint axis and its gyroscopic coupling with the
//   carrying link are neglected (as in the plant's M + diag(I_refl)); adding I_refl to the link
//   inertia instead would put it on the wrong coordinate (it would also resist trunk rotation).
// - Sensors: q, qd from the hinge angle and rate (URDF sign convention); body state exact by
//   default, with optional seeded Gaussian noise and constant bias.
//
// Allocation: construction and Reset allocate; Step and Sense do not (contact buffers are
// preallocated). Not thread-safe; one world per thread. Several worlds may coexist (ODE's
// global initialisation is reference-counted by the RAII guard each world holds).
#pragma once

#include <cstdint>
#include <memory>
#include <random>

#include "plant/robot_model.h"
#include "toolkit/sim/world.h"

namespace landkit::sim {

struct SensorNoiseOptions {
  std::uint64_t seed = 1;
  // Standard deviations of white Gaussian noise (0 = exact).
  double q_std = 0.0;          // rad
  double qd_std = 0.0;         // rad/s
  double position_std = 0.0;   // m, per axis of p_W
  double rpy_std = 0.0;        // rad, per Euler angle (R_WB is rebuilt from the noisy angles)
  double omega_std = 0.0;      // rad/s, per axis of omega_B
  double velocity_std = 0.0;   // m/s, per axis of v_W
  // Constant biases added to the estimate.
  Eigen::Vector3d position_bias = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy_bias = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_bias = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_bias = Eigen::Vector3d::Zero();
};

struct OdeWorldOptions {
  double time_step = 1e-3;          // s (dWorldStep); 1 kHz is the documented stable rate
  double friction = 0.75;           // ground Coulomb coefficient (the paper's value)
  // Soft contact, in ODE's spring-damper reading at the 1 ms step: k = ERP / (h CFM), c = (1 - ERP)
  // / CFM. 0.8 / 1e-5: 8e7 N/m, 2e4 N s/m (about critical for a 1 kg shank). ODE's usual 0.2 gave
  // 2e7 N/m with 8e4 N s/m, nine times over-damped, and then let a landing foot slide sideways at
  // |f_t| / f_z = 0.32-0.47 while mu = 0.75 (a 1 m drop at v_y 1 m/s slid 9.3 cm; 2.7 cm at 0.8):
  // a contact sliding inside its friction cone, which fails drops for the world's sake.
  double contact_erp = 0.8;         // soft-contact error reduction parameter, (0, 1]
  double contact_cfm = 1e-5;        // soft-contact constraint force mixing, > 0
  int max_contacts_per_pair = 4;    // contact points generated per geom pair, 1..16
  bool rotor_inertia = true;        // the implicit reflected-rotor-inertia rows
  bool joint_friction = true;       // viscous damping and dry friction
  bool implicit_dry_friction = false;  // dry friction as a bounded hinge-motor row (see above)
  double dry_friction_rate = 0.1;   // rad/s, regularisation of the explicit dry friction
  bool actuator_limits = true;      // false: apply desired torques unclamped (for tests only)
  bool joint_stops = true;          // URDF position limits as hinge stops
  double stop_erp = 0.2;            // joint-stop error reduction parameter
  double stop_cfm = 1e-6;           // joint-stop constraint force mixing
  SensorNoiseOptions sensors;
  // Throws common::ConfigError naming the field when a value is out of range.
  void Validate() const;
};

class OdeWorld final : public World {
 public:
  // Builds the robot at q = 0 (hinge angles are measured from there), standing above the
  // ground; call Reset before stepping. Throws common::ConfigError on invalid options.
  OdeWorld(const plant::RobotModel& model, const OdeWorldOptions& options = OdeWorldOptions{});
  ~OdeWorld() override;
  OdeWorld(const OdeWorld&) = delete;
  OdeWorld& operator=(const OdeWorld&) = delete;

  void Reset(const InitialState& initial) override;
  StepStatus Step(const JointVector& tau_desired) override;
  double Time() const override;
  double TimeStep() const override;
  const WorldState& State() const override;
  plant::ControllerInput Sense() override;
  const ContactReport& Contacts() const override;
  const JointVector& AppliedTorque() const override;
  long NonFiniteTorqueSteps() const override;

  const plant::RobotModel& Model() const;
  const OdeWorldOptions& Options() const;
  // Total mechanical energy (kinetic + potential of the 13 bodies; rotors' spin excluded), J.
  double MechanicalEnergy() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace landkit::sim

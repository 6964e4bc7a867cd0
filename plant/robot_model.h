// The const description of the Mini Cheetah: links, joints, inertias, limits and actuator
// parameters. Built once at setup by LoadRobotModel() (robot_loader.h) from a URDF + YAML pair;
// every algorithm in plant/ and solvers/ reads it and never modifies it.
//
// Conventions (all SI, all frames right-handed):
// - Leg order FR, FL, HR, HL (index 0..3); side sign -1, +1, -1, +1 (y of right legs mirrored).
// - Joint index j = 3 * leg + {0: ab/ad, 1: hip, 2: knee}.
// - Body frame B: origin at the trunk COM, x forward, y left, z up.
// - Joint axes: ab/ad about +x, hip about -y, knee about -y of their frames (all link frames
//   parallel to B at q = 0). With q = 0 the leg hangs straight down; hip < 0 swings the thigh
//   backward, knee > 0 swings the shank forward, so the knee points backward (the MIT
//   Cheetah-Software convention, whose hip frame is rotated by pi about z and turns about +y:
//   home pose (0, -1.45, 2.65) lies folded, crouch (0, -0.8, 1.6) has the foot under the hip).
#pragma once

#include <array>
#include <string>

#include <Eigen/Core>

namespace landkit::plant {

inline constexpr int kNumLegs = 4;
inline constexpr int kJointsPerLeg = 3;
inline constexpr int kNumJoints = kNumLegs * kJointsPerLeg;  // 12
inline constexpr int kNumLinks = 1 + kNumJoints;              // trunk + 12
inline constexpr int kNv = 6 + kNumJoints;                    // floating-base velocity dim (18)

enum class Leg : int { kFR = 0, kFL = 1, kHR = 2, kHL = 3 };

// The legs' names in that order, as column names, JSON keys and CSV cells spell them
// ("fr_force_z", "touchdown_s": {"fr": ...}); the URDF's link names use the upper-case form.
inline constexpr const char* kLegNames[kNumLegs] = {"fr", "fl", "hr", "hl"};

// -1 for right legs (FR, HR), +1 for left legs (FL, HL).
constexpr double SideSign(int leg) { return (leg == 0 || leg == 2) ? -1.0 : 1.0; }

// Rigid-body inertia of one link, expressed in the link frame.
struct LinkInertia {
  double mass = 0.0;                                     // kg
  Eigen::Vector3d com = Eigen::Vector3d::Zero();          // COM in the link frame, m
  Eigen::Matrix3d inertia_com = Eigen::Matrix3d::Zero();  // about the COM, link-frame axes, kg m^2
};

// One link of the tree. Link 0 is the trunk (floating base); links 1..12 follow joint order
// (link i is moved by joint i-1).
struct Link {
  std::string name;
  int parent = -1;  // index of the parent link; -1 for the trunk
  LinkInertia inertia;
  // Pose of this link's joint frame in the parent link frame at q = 0 (URDF <origin>).
  Eigen::Vector3d joint_origin = Eigen::Vector3d::Zero();
  Eigen::Matrix3d joint_rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d joint_axis = Eigen::Vector3d::UnitX();  // unit axis in this link's frame
  std::string joint_name;
};

// Per-joint data that URDF cannot hold, plus the URDF limits, indexed by joint type
// (0 ab/ad, 1 hip, 2 knee): identical for the four legs.
struct JointTypeParams {
  double gear_ratio = 1.0;
  double rotor_inertia = 0.0;      // rotor inertia about its own spin axis, kg m^2
  double torque_limit = 0.0;       // joint torque clamp of the motor board, N m
  double motor_torque_limit = 0.0; // motor-side limit x gear ratio is the physical joint limit
  double damping = 0.0;            // viscous joint damping, N m s / rad
  double dry_friction = 0.0;       // Coulomb friction, N m
  double q_min = 0.0, q_max = 0.0; // URDF position limits, rad
  double velocity_limit = 0.0;     // URDF velocity limit, rad/s
  // Reflected rotor inertia gr^2 * I_rotor, the term added on the joint diagonal of M.
  double ReflectedInertia() const { return gear_ratio * gear_ratio * rotor_inertia; }
};

struct MotorParams {
  double kt = 0.0;              // torque constant, N m / A
  double resistance = 0.0;      // winding resistance, ohm
  double battery_voltage = 0.0; // V
  double max_torque = 0.0;      // motor-side torque limit, N m
};

// Collision geometry used by worlds and by validity checks.
struct ContactGeometry {
  Eigen::Vector3d trunk_box = Eigen::Vector3d::Zero();  // full side lengths, m
  double foot_radius = 0.0;                             // m
  double knee_radius = 0.0;                             // m
};

// Leg geometry used by kinematics (derived from the URDF joint origins at load time).
struct LegGeometry {
  std::array<Eigen::Vector3d, kNumLegs> abad_in_body;  // ab/ad joint in B
  std::array<Eigen::Vector3d, kNumLegs> hip_in_abad;   // hip joint in the ab/ad frame
  std::array<Eigen::Vector3d, kNumLegs> knee_in_hip;   // knee joint in the hip (thigh) frame
  std::array<Eigen::Vector3d, kNumLegs> foot_in_knee;  // foot point in the knee (shank) frame
};

struct RobotModel {
  std::string name;
  std::string urdf_path, actuator_path;  // where it was loaded from (for manifests)
  std::array<Link, kNumLinks> links;
  std::array<JointTypeParams, kJointsPerLeg> joint_types;
  MotorParams motor;
  ContactGeometry contact;
  LegGeometry legs;
  double gravity = 9.81;  // m/s^2, magnitude along -z of the world frame
  // Nominal joint angles (leg-major): the pose at which the SRBM composite inertia is taken.
  Eigen::Matrix<double, kNumJoints, 1> nominal_q = Eigen::Matrix<double, kNumJoints, 1>::Zero();
  // Hip locations the SRBM/NLP uses for its kinematic box, in B (author: (+-0.19, +-0.1, 0)).
  std::array<Eigen::Vector3d, kNumLegs> srbm_hip_in_body;
  // Joint limits the landing optimizer uses (tighter than the URDF's), per joint type.
  std::array<double, kJointsPerLeg> nlp_q_min{}, nlp_q_max{};

  // Rotor masses are lumped into the link that carries the motor in the URDF; their spin
  // inertia enters only through the reflected inertia on the joint diagonal (see multibody.h).
  double TotalMass() const {
    double m = 0.0;
    for (const Link& l : links) m += l.inertia.mass;
    return m;
  }
  const JointTypeParams& Joint(int joint_index) const { return joint_types[joint_index % 3]; }
};

}  // namespace landkit::plant

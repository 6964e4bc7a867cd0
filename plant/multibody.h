// Full floating-base multibody dynamics of the Mini Cheetah (18 DoF), Featherstone style on
// Eigen: composite-rigid-body algorithm (CRBA) for the mass matrix, recursive Newton-Euler
// (RNEA, zero joint acceleration) for the bias forces, Cholesky forward dynamics, contact-point
// kinematics and the composite inertia of the whole robot.
//
// Model / data split (as in Pinocchio): the const RobotModel describes the robot; a RobotData made
// from it holds every intermediate result as fixed-size Eigen objects. Only the RobotData
// constructor allocates (nothing else in this file does), and nothing here throws after setup.
//
// Floating-base convention (the same as Pinocchio's free flyer):
//   configuration  p_W    position of the trunk frame origin in the world frame W, m
//                  quat_WB orientation of the trunk frame B in W (unit quaternion; R_WB maps B
//                          coordinates to W coordinates). It is normalized before use.
//                  q      12 joint angles, rad, leg-major (robot_model.h: FR, FL, HR, HL; per leg
//                          ab/ad about +x, hip about +y, knee about +y of their joint frames;
//                          hip < 0 swings the thigh forward, knee > 0 folds the shank back).
//   velocity v (18) = [v_B (3), omega_B (3), qdot (12)]
//                  v_B    linear velocity of the trunk origin, expressed in B (pdot_W = R_WB v_B)
//                  omega_B angular velocity of the trunk, expressed in B (R_WB' = R_WB [omega_B]x)
//   vdot is the time derivative of that vector: [d/dt v_B, d/dt omega_B, qddot]. Its first six
//   entries are the trunk's spatial acceleration in B; the classical acceleration of the trunk
//   origin is pddot_W = R_WB (d/dt v_B + omega_B x v_B).
// Generalized forces are dual to v: [force on the trunk in B (3), moment about the trunk origin
// in B (3), joint torques (12)]. The equations of motion are
//   M(q) vdot + b(q, v) = [0; tau] + sum_c J_c(q)^T f_c
// with b = Coriolis + centrifugal + gravity (gravity -model.gravity along z of W), and f_c world
// frame forces at the contact points. MuJoCo's free joint uses [pdot_W, omega_B] instead; the
// cross-check test converts (tests/plant/mujoco_crosscheck_test.cc).
//
// Reflected rotor inertia: gr^2 I_rotor (JointTypeParams::ReflectedInertia) is added on the joint
// diagonal of M, as the MIT simulator and MuJoCo's armature do. This neglects (a) the gyroscopic
// coupling between the spinning rotor and the motion of the link that carries it (the cross term
// gr I_rotor qdot (omega_carrier . axis) of the rotor kinetic energy and the precession torques),
// (b) the rotor's own inertia with respect to the carrier's rotation (its axial 63e-6 and
// transverse 33e-6 kg m^2 about other axes); its mass is lumped into the URDF links. With gear
// ratios 6-9.33 the reflected term dominates the rotor's other contributions by gr^2 = 36-87.
//
// Spatial vectors inside this module use the [linear; angular] order (motion [v; omega] with v
// the velocity of the frame origin, force [f; n] with n the moment about the frame origin),
// expressed in the frame named by the variable.
#pragma once

#include <array>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "plant/robot_model.h"

namespace landkit::plant {

using JointVector = Eigen::Matrix<double, kNumJoints, 1>;
using VelocityVector = Eigen::Matrix<double, kNv, 1>;
using MassMatrixType = Eigen::Matrix<double, kNv, kNv>;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using ContactJacobianType = Eigen::Matrix<double, 3, kNv>;

inline constexpr int kNumContactPoints = 2 * kNumLegs;  // foot and knee of every leg

// Contact point index c = 2 * leg + kind (kind 0 foot, 1 knee). The foot point is
// LegGeometry::foot_in_knee in the shank (knee link) frame; the knee point is the knee joint
// (origin of the shank frame). Both ride on the shank link; the URDF's knee collision sphere
// sits on the thigh at the same point, which has the same velocity on either link (it lies on
// the knee axis), so the Jacobians agree.
enum class ContactKind : int { kFoot = 0, kKnee = 1 };
constexpr int ContactIndex(int leg, ContactKind kind) { return 2 * leg + static_cast<int>(kind); }

struct MultibodyState {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  Eigen::Quaterniond quat_WB = Eigen::Quaterniond::Identity();
  JointVector q = JointVector::Zero();
  VelocityVector v = VelocityVector::Zero();
};

// World-frame forces acting at the 8 contact points (index ContactIndex), N.
using ContactForces = std::array<Eigen::Vector3d, kNumContactPoints>;

// Rigid-body inertia in a frame: mass m, first moment h = m c (c the COM in that frame) and the
// rotational inertia about the frame origin. Cheaper to transform than a 6x6 matrix.
struct SpatialInertia {
  double m = 0.0;
  Eigen::Vector3d h = Eigen::Vector3d::Zero();
  Eigen::Matrix3d i_o = Eigen::Matrix3d::Zero();
};

// Whole-robot mass properties (CompositeInertia).
struct CompositeInertiaResult {
  double mass = 0.0;                                        // kg
  Eigen::Vector3d com_B = Eigen::Vector3d::Zero();          // COM in B, m
  Eigen::Matrix3d inertia_com_B = Eigen::Matrix3d::Zero();  // about the COM, B axes, kg m^2
};

// Workspace for one user of the algorithms. Constructing it reads the model (link inertias,
// axes, parents, armature) and checks that the tree is ordered parent-before-child with
// revolute joints on links 1..12; it throws common::ConfigError otherwise. Everything after
// construction is allocation-free. A RobotData belongs to one model and one thread.
struct RobotData {
  explicit RobotData(const RobotModel& model);

  // Constant per-link data copied from the model.
  std::array<int, kNumLinks> parent{};
  std::array<SpatialInertia, kNumLinks> inertia{};  // link inertia in the link frame
  std::array<Eigen::Vector3d, kNumLinks> axis{};    // joint axis in the link frame (unit)
  std::array<int, kNumContactPoints> contact_link{};
  std::array<Eigen::Vector3d, kNumContactPoints> contact_offset{};  // in the contact link frame
  JointVector armature = JointVector::Zero();  // reflected rotor inertia per joint, kg m^2

  // Kinematics of the last ForwardKinematics call.
  std::array<Eigen::Matrix3d, kNumLinks> r_parent{};  // link axes in the parent link frame
  std::array<Eigen::Vector3d, kNumLinks> p_parent{};  // link origin in the parent link frame
  std::array<Eigen::Matrix3d, kNumLinks> r_world{};   // R_W,link
  std::array<Eigen::Vector3d, kNumLinks> p_world{};   // link origin in W
  std::array<Vector6d, kNumLinks> vel{};              // spatial velocity, link frame
  std::array<Vector6d, kNumLinks> acc_vp{};  // velocity-product acceleration (vdot = 0, no g)
  double gravity = 9.81;

  // Results.
  std::array<SpatialInertia, kNumLinks> composite{};  // subtree inertia in the link frame
  std::array<Vector6d, kNumLinks> force{};            // RNEA scratch
  MassMatrixType mass_matrix = MassMatrixType::Zero();
  VelocityVector bias = VelocityVector::Zero();
  VelocityVector generalized_force = VelocityVector::Zero();
  VelocityVector vdot = VelocityVector::Zero();
  Eigen::LLT<MassMatrixType> llt;
};

// R_WB of a state (normalized quaternion).
Eigen::Matrix3d RotationWB(const MultibodyState& state);

// Link poses, spatial velocities and velocity-product accelerations for `state`. Every function
// below that takes no state reads these cached kinematics: call this first.
void ForwardKinematics(const RobotModel& model, RobotData& data, const MultibodyState& state);

// CRBA mass matrix (18x18, symmetric positive definite, joint diagonal + armature) at the
// configuration of the last ForwardKinematics call. Returns data.mass_matrix.
const MassMatrixType& MassMatrix(const RobotModel& model, RobotData& data);
// Same after running ForwardKinematics(state).
const MassMatrixType& MassMatrix(const RobotModel& model, RobotData& data,
                                 const MultibodyState& state);

// b(q, v) = C(q, v) v + g(q) by RNEA with vdot = 0, at the last ForwardKinematics state.
// Returns data.bias.
const VelocityVector& BiasForces(const RobotModel& model, RobotData& data);
const VelocityVector& BiasForces(const RobotModel& model, RobotData& data,
                                 const MultibodyState& state);

// Contact point c in W, its translational Jacobian (pdot_W,c = J v) and J-dot v (the point's
// world acceleration is J vdot + Jdot v), at the last ForwardKinematics state.
Eigen::Vector3d ContactPosition(const RobotData& data, int contact);
ContactJacobianType ContactJacobian(const RobotModel& model, const RobotData& data, int contact);
Eigen::Vector3d ContactJdotV(const RobotData& data, int contact);

// vdot = M^-1 ([0; tau] + sum_c J_c^T f_c - b), Cholesky of M. Runs ForwardKinematics(state);
// `contact_forces` may be null (no contact). Returns data.vdot.
const VelocityVector& ForwardDynamics(const RobotModel& model, RobotData& data,
                                      const MultibodyState& state, const JointVector& tau,
                                      const ContactForces* contact_forces = nullptr);

// Kinetic energy 1/2 v^T M v (armature included) at the configuration of the last
// ForwardKinematics call; recomputes data.mass_matrix.
double KineticEnergy(const RobotModel& model, RobotData& data, const VelocityVector& v);

// Total mass, COM and inertia about the COM of the whole robot (all 13 links, rotor masses as
// lumped in the links, rotor spin inertia not included) for joint angles q, expressed in B.
// Overwrites the data's kinematics.
CompositeInertiaResult CompositeInertia(const RobotModel& model, RobotData& data,
                                        const JointVector& q);

}  // namespace landkit::plant

// The trunk rotation a joint motion causes in flight.
//
// In the air no external moment acts about the robot's centre of mass, so moving the legs turns
// the trunk the other way: swinging all four ab/ad joints outward by 0.4 rad rolls a Mini
// Cheetah trunk by about 0.15 rad (the legs are a quarter of the mass, far from the roll axis).
// A single-rigid-body plan does not see this: it assumes the trunk keeps the attitude it had,
// whatever the legs do before touchdown.
//
// FlightSwingRotation integrates that effect for a straight joint-space path q(s) = q0 + s (q1 - q0),
// s in [0, 1], starting from zero spatial momentum. With the body-frame base velocity of
// multibody.h, the base rows of the generalized momentum M(q) v are the whole robot's spatial
// momentum in B; keeping them at zero gives the base velocity the joints' motion induces,
//   v_base = -M_bb(q)⁻¹ M_bj(q) q̇,
// whose angular part ω_B is integrated (midpoint rule, `steps` pieces, R ← R Exp(ω_B Δs)). M does
// not depend on the base pose, so the result is a body-frame rotation ΔR_B: a trunk at R_WB
// before the motion is at R_WB ΔR_B after it (plus whatever rotation its own angular momentum
// gives over the same time, which superposes to first order). The rotation depends on the path
// (leg motions are non-holonomic), not on its speed.
//
// Uses `data` as scratch (its kinematics are overwritten); no allocation, no throw.
#pragma once

#include <Eigen/Core>

#include "plant/multibody.h"
#include "plant/robot_model.h"

namespace landkit::plant {

// The trunk's angular velocity once the joints stop, in flight: the base velocity that carries
// the same spatial momentum with q̇ = 0, v_base + M_bb(q)⁻¹ M_bj(q) q̇, angular part (B). What a
// trunk rate measured while the legs swing owes to the robot's own angular momentum, as
// opposed to the swing (which stops with it). v_base = [v_B, ω_B] (multibody.h).
Eigen::Vector3d StillJointsAngularVelocity(const RobotModel& model, RobotData& data,
                                           const JointVector& q,
                                           const Eigen::Matrix<double, 6, 1>& v_base,
                                           const JointVector& qd);
// The same from the mass matrix at q (e.g. one already computed for this state).
Eigen::Vector3d StillJointsAngularVelocity(const MassMatrixType& m,
                                           const Eigen::Matrix<double, 6, 1>& v_base,
                                           const JointVector& qd);

Eigen::Matrix3d FlightSwingRotation(const RobotModel& model, RobotData& data, const JointVector& q0,
                                    const JointVector& q1, int steps = 4);

}  // namespace landkit::plant

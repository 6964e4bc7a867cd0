// SRBM parameters derived from the full multibody model, so that the single-rigid-body model the
// landing NLP uses and the full plant cannot drift apart (PATTERNS.md).
//
// Approximation made (the author's approach): the SRBM body is the whole robot frozen at
// model.nominal_q. Its mass is the total mass and its inertia the composite inertia of all 13
// links about the whole-robot COM, in body axes. The SRBM however places that COM at the trunk
// origin (p in plant/srbm.h is the trunk origin and the hips are given relative to it): the
// offset of the whole-robot COM from the trunk origin at the nominal pose is neglected.
// SrbmComOffset() returns it; for the Mini Cheetah URDF at the home pose it is reported in the
// plant tests and in `landkit model` (a few millimetres, below the leg-placement tolerances).
// Rotor spin inertia is not part of the composite inertia (multibody.h).
#pragma once

#include <Eigen/Core>

#include "plant/robot_model.h"
#include "plant/srbm.h"

namespace landkit::plant {

// mass = total mass, inertia_B = composite inertia about the whole-robot COM at nominal_q (body
// axes) and its inverse, gravity = model.gravity, hip_in_body = model.srbm_hip_in_body.
// Allocates a temporary RobotData; throws common::ConfigError if the model's tree is invalid or
// the composite inertia is not positive definite.
SrbmParams MakeSrbmParams(const RobotModel& model);

// Whole-robot COM at nominal_q relative to the trunk origin, in B, m: what the SRBM neglects.
Eigen::Vector3d SrbmComOffset(const RobotModel& model);

}  // namespace landkit::plant

// SRBM parameters derived from the full multibody model, so that the single-rigid-body model the
// landing NLP uses and the full plant cannot drift apart (one source of mass and inertia).
//
// Approximation made (the author's approach): the SRBM body is the whole robot frozen at
// model.nominal_q. Its mass is the total mass and its inertia the composite inertia of all 13
// links about the whole-robot COM, in body axes. The SRBM however places that COM at the trunk
// origin (p in plant/srbm.h is the trunk origin and the hips are given relative to it): the
// offset of the whole-robot COM from the trunk origin at the nominal pose is neglected.
// SrbmComOffset() returns it. For data/robots/mini_cheetah at the home pose (0, -1.45, 2.65) it
// is (-10.0, 0, -2.0) mm, |.| = 1.0 cm (printed by plant_srbm_test): the folded legs sit behind
// and below the trunk origin. The composite inertia also has a small x-z product (2.1e-3
// kg m^2 against diagonal moments 0.062 / 0.253 / 0.304) that the SRBM keeps.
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

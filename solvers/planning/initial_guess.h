// The physical initial guess of the landing NLP (flight, then a deceleration easing to rest) and joint-angle lifting for the
// two-stage start. Free functions of (model, options, condition); allocate their outputs.
//
// The guess: flight with the NLP's own discrete dynamics (zero force) until the expected
// touchdown (the first knot where a SRBM hip is within l_td of the ground; knot 1 by the
// initial-height construction), then per-leg stance from the knot its hip comes within l_td;
// the COM decelerates at a constant rate over a stroke of max(z_td - z_ref, 0.15) m and then
// eases to z = z_ref by the horizon end; horizontal velocity decays to zero over the same
// stopping time; the attitude goes linearly to level (yaw kept) from touchdown to the horizon
// end, with omega consistent with the discrete Euler-angle update; stance feet stay at their
// hip's ground projection at the knot they land; positions follow from the velocities through
// the selected transcription; forces match the translational dynamics exactly (split equally
// over the stance legs, f_z clamped at >= 0); joint angles the crouch or IK of the feet.
#pragma once

#include "plant/robot_model.h"
#include "plant/srbm.h"
#include "solvers/planning/landing_nlp.h"

namespace landkit::solvers {

// A plan in physical units (tau filled when options.kinematics). Throws common::ConfigError
// for an invalid condition or options.
LandingPlan MakePhysicalGuess(const plant::RobotModel& model, const plant::SrbmParams& srbm,
                              const LandingNlpOptions& options, const FallCondition& condition);

// Joint angles by analytic IK of each foot in the body frame (p_B = R^T (c - p)), clamped to the
// optimizer's joint limits (model.nlp_q_min/max): lifts a stage-1 plan into stage 2. Returns
// the number of (interval, leg) targets that were out of reach. Also recomputes plan.tau.
int FillJointAnglesByIk(const plant::RobotModel& model, LandingPlan& plan);

// tau = J(q)^T (-R^T f) per leg and interval from plan.x, plan.q, plan.f.
void ComputeJointTorques(const plant::RobotModel& model, LandingPlan& plan);

}  // namespace landkit::solvers

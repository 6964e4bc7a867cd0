// A tiny closed loop for the world tests (not a library: analyses/ composes the real one):
// a controller ticked every `control_divider` physics steps, its JointCommand evaluated by the
// "motor board" at every physics step on the true encoder readings, the world stepped, and a
// sample recorded after each step.
#pragma once

#include "plant/controller_interface.h"
#include "toolkit/sim/outcome.h"
#include "toolkit/sim/world.h"

namespace landkit::sim::testing {

inline RunRecord RunClosedLoop(World& world, plant::Controller& controller, double duration,
                               int control_divider = 2) {
  RunRecord record;
  const int steps = static_cast<int>(duration / world.TimeStep() + 0.5);
  record.samples.reserve(steps);
  plant::ControllerInput first = world.Sense();
  controller.Reset(first);
  plant::JointCommand command = controller.Tick(first).command;
  for (int i = 0; i < steps; ++i) {
    if (i > 0 && i % control_divider == 0) command = controller.Tick(world.Sense()).command;
    const WorldState& s = world.State();
    const JointVector tau = plant::EvaluateJointCommand(command, s.q, s.qd);
    if (world.Step(tau) != StepStatus::kOk) {
      record.diverged = true;
      break;
    }
    record.samples.push_back(MakeSample(world.State(), world.Contacts(), world.AppliedTorque()));
  }
  return record;
}

}  // namespace landkit::sim::testing

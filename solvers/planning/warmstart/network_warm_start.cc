// The learned warm start (network_warm_start.h).
#include "solvers/planning/warmstart/network_warm_start.h"

#include "solvers/planning/warmstart/plan_vector.h"
#include "toolkit/common/error.h"

namespace landkit::solvers {

NetworkWarmStart::NetworkWarmStart(const std::string& path, const LandingNlpOptions& options)
    : path_(path), options_(options), mlp_(Mlp::Load(path)) {
  if (!options.heading_frame) {
    throw common::ConfigError(path, "heading_frame",
                              "a learned warm start predicts heading-frame plans; the NLP "
                              "options must have heading_frame: true");
  }
  CheckPlanVectorGrid(mlp_.Meta(), options, path);
  differences_ = solvers::FormulationDifferences(mlp_.Meta(), options);
  if (mlp_.NumInputs() != kNetworkInputs || mlp_.NumOutputs() != PlanVectorSize(options)) {
    throw common::ConfigError(path, "sizes",
                              "network maps " + std::to_string(mlp_.NumInputs()) + " -> " +
                                  std::to_string(mlp_.NumOutputs()) + ", the NLP needs " +
                                  std::to_string(kNetworkInputs) + " -> " +
                                  std::to_string(PlanVectorSize(options)));
  }
  y_.assign(mlp_.NumOutputs(), 0.0);
}

LandingPlan NetworkWarmStart::Predict(const FallCondition& world) const {
  ValidateCondition(world);
  const std::array<double, kNetworkInputs> z = NetworkInput(world);
  mlp_.Predict(z, y_);
  const LandingPlan heading_plan = UnflattenPlan(y_, options_);
  const double yaw = world.rpy.z();
  return yaw != 0.0 ? RotatePlanYaw(heading_plan, yaw) : heading_plan;
}

LandingWarmStart NetworkWarmStart::MakeWarmStart(const FallCondition& world) const {
  LandingWarmStart w;
  w.plan = Predict(world);
  w.clip_to_bounds = true;
  w.central_multipliers = central_multipliers_;
  if (central_multipliers_) w.mu_init = mu_init_;
  return w;
}

}  // namespace landkit::solvers

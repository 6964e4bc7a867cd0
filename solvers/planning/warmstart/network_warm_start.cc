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
  const nlohmann::json& meta = mlp_.Meta();
  if (meta.contains("generation") && meta["generation"].is_object() &&
      meta["generation"].contains("ranges")) {
    try {
      const nlohmann::json& r = meta["generation"]["ranges"];
      roll_max_ = r.at("rpy_max").at(0).get<double>();
      pitch_max_ = r.at("rpy_max").at(1).get<double>();
      omega_max_ = r.at("omega_max").get<double>();
      v_xy_max_ = r.at("v_xy_max").get<double>();
      v_z_min_ = r.at("v_z").at(0).get<double>();
      v_z_max_ = r.at("v_z").at(1).get<double>();
      has_ranges_ = true;
    } catch (const nlohmann::json::exception& e) {
      throw common::ConfigError(path, "meta.generation.ranges", e.what());
    }
  }
}

bool NetworkWarmStart::Covers(const FallCondition& world) const {
  if (!has_ranges_) return true;
  const FallCondition c = HeadingFrameCondition(world);
  const double m = 1.0 + kRangeMargin;
  // The dataset draws v_x, v_y in the world frame at a random yaw; in the heading frame each
  // component can reach sqrt(2) v_xy_max.
  const double v_h = std::sqrt(2.0) * v_xy_max_ * m;
  const double vz_pad = kRangeMargin * (v_z_max_ - v_z_min_);
  return std::abs(c.rpy.x()) <= roll_max_ * m && std::abs(c.rpy.y()) <= pitch_max_ * m &&
         c.omega_B.cwiseAbs().maxCoeff() <= omega_max_ * m && std::abs(c.v_W.x()) <= v_h &&
         std::abs(c.v_W.y()) <= v_h && c.v_W.z() >= v_z_min_ - vz_pad &&
         c.v_W.z() <= v_z_max_ + vz_pad;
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

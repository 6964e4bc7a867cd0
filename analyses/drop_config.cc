#include "analyses/drop_config.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "analyses/solve_command.h"
#include "plant/leg_kinematics.h"
#include "plant/rotation.h"
#include "toolkit/common/error.h"
#include "toolkit/common/yaml_config.h"

namespace landkit::analyses {

const char* DropControllerName(DropControllerType type) {
  return common::EnumName(kDropControllerNames, type);
}

DropControllerType ParseDropController(const std::string& name, const std::string& source) {
  if (const auto v = common::FindEnum(kDropControllerNames, name, source)) return *v;
  throw common::ConfigError(source, "controller",
                            "expected " + common::EnumNameList(kDropControllerNames) + ", got '" +
                                name + "'");
}

void DropScenario::Validate(const std::string& source) const {
  auto fail = [&](const std::string& key, const std::string& why) {
    throw common::ConfigError(source, key, why);
  };
  if (!std::isfinite(height) || height < 0.0) fail("height", "must be finite and >= 0 m");
  if (!rpy.allFinite()) fail("rpy", "must be finite");
  if (std::abs(rpy.y()) >= M_PI / 2.0)
    fail("pitch", "|pitch| must be < pi/2 (ZYX Euler singularity)");
  if (!omega_B.allFinite()) fail("omega_B", "must be finite");
  if (!v_W.allFinite()) fail("v_W", "must be finite");
  for (double q : joint_angles)
    if (!std::isfinite(q)) fail("joint_angles", "must be finite");
  if (!std::isfinite(friction) || friction <= 0.0) fail("friction", "must be finite and > 0");
  if (!std::isfinite(time_step) || time_step <= 0.0 || time_step > 0.01)
    fail("time_step", "must be in (0, 0.01] s");
  if (!std::isfinite(contact_erp) || contact_erp <= 0.0 || contact_erp > 1.0)
    fail("contact_erp", "must be in (0, 1]");
  if (!std::isfinite(contact_cfm) || contact_cfm <= 0.0) fail("contact_cfm", "must be finite and > 0");
  if (!std::isfinite(control_rate) || control_rate <= 0.0)
    fail("control_rate", "must be finite and > 0 Hz");
  const double ratio = 1.0 / (time_step * control_rate);
  if (ratio < 1.0 - 1e-9 || std::abs(ratio - std::round(ratio)) > 1e-6) {
    fail("control_rate", "the world rate (" + std::to_string(1.0 / time_step) +
                             " Hz) must be a whole multiple of the control rate");
  }
  if (!std::isfinite(duration) || duration <= 0.0 || duration > 60.0)
    fail("duration", "must be in (0, 60] s");
  if (std::isnan(settle_deadline) || settle_deadline < 0.0)
    fail("settle_deadline", "must be >= 0 s");
  estimate_error.Validate(source);
  plan_latency.Validate(source);
}

int DropScenario::ControlDivider() const {
  return std::max(1, static_cast<int>(std::lround(1.0 / (time_step * control_rate))));
}

DropScenario LoadDropScenario(const std::string& path) {
  common::YamlReader r = common::YamlReader::FromFile(path);
  DropScenario s;
  s.description = r.String("description");
  {
    common::YamlReader i = r.Child("initial");
    s.height = i.Double("height");
    s.rpy = i.Vector3("rpy");
    s.omega_B = i.Vector3("omega_B");
    s.v_W = i.Vector3("v_W");
    s.joint_angles = i.DoubleArray<3>("joint_angles");
  }
  {
    common::YamlReader w = r.Child("world");
    s.friction = w.Double("friction");
    s.time_step = w.Double("time_step");
    if (w.Has("contact_erp")) s.contact_erp = w.Double("contact_erp");
    if (w.Has("contact_cfm")) s.contact_cfm = w.Double("contact_cfm");
  }
  {
    common::YamlReader c = r.Child("controller");
    s.controller = ParseDropController(c.String("type"), path + ": controller.type");
    s.control_rate = c.Double("rate");
    if (c.Has("latency_mode"))
      s.plan_latency.mode = ParsePlanLatencyMode(c.String("latency_mode"), path + ": controller");
    s.plan_latency.latency = c.DoubleOr("latency", s.plan_latency.latency);
    if (c.Has("config")) {
      const std::filesystem::path rel(c.String("config"));
      s.controller_config =
          rel.is_absolute() ? rel.string()
                            : (std::filesystem::path(path).parent_path() / rel).lexically_normal().string();
    }
  }
  s.duration = r.Double("duration");
  s.settle_deadline = r.DoubleOr("settle_deadline", s.settle_deadline);
  if (r.Has("estimate_error")) {
    common::YamlReader e = r.Child("estimate_error");
    EstimateErrorOptions o = EstimateErrorOptions::Reference();
    o.level = e.Double("level");
    if (e.Has("rpy_bias")) o.rpy_bias = e.Vector3("rpy_bias");
    if (e.Has("omega_bias")) o.omega_bias = e.Vector3("omega_bias");
    if (e.Has("v_bias")) o.v_bias = e.Vector3("v_bias");
    o.rpy_noise = e.DoubleOr("rpy_noise", o.rpy_noise);
    o.omega_noise = e.DoubleOr("omega_noise", o.omega_noise);
    o.v_noise = e.DoubleOr("v_noise", o.v_noise);
    o.freeze_airborne = e.BoolOr("freeze_airborne", false);
    o.seed = static_cast<std::uint64_t>(e.IntOr("seed", 1));
    s.estimate_error = o;
  }
  r.Finish();
  s.Validate(path);
  return s;
}

sim::InitialState MakeInitialState(const plant::RobotModel& model, const DropScenario& s) {
  sim::InitialState init;
  for (int leg = 0; leg < plant::kNumLegs; ++leg)
    for (int j = 0; j < plant::kJointsPerLeg; ++j) init.q(3 * leg + j) = s.joint_angles[j];
  init.qd.setZero();
  init.rpy = s.rpy;
  init.omega_B = s.omega_B;
  init.v_W = s.v_W;
  const Eigen::Matrix3d R = plant::RotationFromEulerZYX<double>(s.rpy);
  double lowest = std::numeric_limits<double>::infinity();
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    const Eigen::Vector3d q_leg = init.q.segment<3>(3 * leg);
    lowest = std::min(lowest, (R * plant::FootPositionInBody<double>(model.legs, leg, q_leg)).z());
  }
  init.p_W = Eigen::Vector3d(0.0, 0.0, -lowest + model.contact.foot_radius + s.height);
  return init;
}

plant::PdHoldOptions LoadPdLandingConfig(const std::string& path) {
  common::YamlReader r = common::YamlReader::FromFile(path);
  plant::PdHoldOptions o;
  o.q_target = r.DoubleArray<3>("q_target");
  o.kp = r.DoubleArray<3>("kp");
  o.kd = r.DoubleArray<3>("kd");
  r.Finish();
  try {
    o.Validate();
  } catch (const common::ConfigError& e) {
    throw common::ConfigError(path + ": " + e.what());
  }
  return o;
}

sim::OdeWorldOptions DropWorldOptions(const DropScenario& s) {
  sim::OdeWorldOptions w;
  w.friction = s.friction;
  w.time_step = s.time_step;
  w.contact_erp = s.contact_erp;
  w.contact_cfm = s.contact_cfm;
  w.Validate();
  return w;
}

ClosedLoopOptions DropLoopOptions(const DropScenario& s) {
  ClosedLoopOptions loop;
  loop.control_divider = s.ControlDivider();
  loop.duration = s.duration;
  loop.outcome.settle_deadline = s.settle_deadline;
  loop.estimate_error = s.estimate_error;
  loop.Validate();
  return loop;
}

solvers::LandingControllerConfig DropLandingConfig(const DropScenario& s,
                                                   int inject_failure_after) {
  solvers::LandingControllerConfig cfg = solvers::LoadLandingControllerConfig(s.controller_config);
  // The loop's rate is the scenario's; the controller must tick at the rate it is told.
  cfg.controller.control_rate = s.control_rate;
  if (inject_failure_after != -2) cfg.controller.worker.inject_failure_after = inject_failure_after;
  cfg.controller.Validate();
  cfg.planner.Validate();
  return cfg;
}

namespace {

nlohmann::json GainsJson(const solvers::WbcTaskGains& g) { return {{"kp", g.kp}, {"kd", g.kd}}; }

nlohmann::json QpOptionsJson(const solvers::QpOptions& q) {
  return {{"max_iterations", q.max_iterations},
          {"feasibility_tolerance", q.feasibility_tolerance},
          {"dependency_tolerance", q.dependency_tolerance},
          {"pd_tolerance", q.pd_tolerance},
          {"zero_row_tolerance", q.zero_row_tolerance}};
}

}  // namespace

nlohmann::json LandingConfigToJson(const solvers::LandingControllerConfig& cfg) {
  const solvers::LandingControllerOptions& c = cfg.controller;
  const solvers::WbcOptions& w = c.wbc;
  const solvers::IpoptPlanSourceOptions& p = cfg.planner;
  nlohmann::json nlp = NlpOptionsToJson(p.nlp);
  nlp["knee_min_height_override"] = {{"nlp_file", cfg.nlp_file},
                                     {"nlp_file_value", cfg.nlp_file_knee_min_height},
                                     {"controller_value", p.nlp.knee_min_height}};
  nlp["mu_override"] = {{"nlp_file_value", cfg.nlp_file_mu}, {"controller_value", p.nlp.mu}};
  nlp["knee_angle_min"] = p.knee_angle_min;
  const solvers::LandingWarmStart ws;  // the pushes MakeReplanWarmStart leaves at their defaults
  return {
      {"control_rate", c.control_rate},
      {"airborne",
       {{"kp", c.airborne_kp},
        {"kd", c.airborne_kd},
        {"q", c.airborne_q},
        {"plan_pose_blend", c.plan_pose_blend},
        {"roll_compensation", c.roll_compensation},
        {"pitch_compensation", c.pitch_compensation},
        {"target_max_velocity", c.target_max_velocity},
        {"target_max_acceleration", c.target_max_acceleration}}},
      {"planning",
       {{"replan_period", c.replan_period},
        {"predict_touchdown", c.predict_touchdown},
        {"replan_tolerance", c.replan_tolerance},
        {"skip_late_replans", c.skip_late_replans},
        {"predict_leg_swing", c.predict_leg_swing},
        {"request_timeout", c.request_timeout},
        {"inject_failure_after", c.worker.inject_failure_after}}},
      {"touchdown",
       {{"detection", solvers::TouchdownDetectionName(c.touchdown_detection)},
        {"force_threshold", c.touchdown_force_threshold},
        {"observer_gain", c.observer_gain},
        {"qd_threshold", c.touchdown_qd_threshold},
        {"foot_height", c.touchdown_foot_height},
        {"ground_height", c.ground_height},
        {"arm_time", c.touchdown_arm_time},
        {"detection_delay", c.detection_delay}}},
      {"stance",
       {{"stand_height", c.stand_height},
        {"force_feedback", c.stance_force_feedback},
        {"early_contact", c.stance_early_contact},
        {"stand_over_feet", c.stand_over_feet},
        {"stand_shift_time", c.stand_shift_time},
        {"plan_over_feet", c.stance_plan_over_feet},
        {"reacquire_contact", c.stance_reacquire},
        {"reacquire_height", c.reacquire_height},
        {"stand_ramp_time", c.stand_ramp_time},
        {"max_wbc_failures", c.max_wbc_failures},
        {"no_plan_action", solvers::NoPlanActionName(c.no_plan_action)},
        {"stop_height", c.stop_height},
        {"stop_min_time", c.stop_min_time},
        {"ignore_plan_at_touchdown", c.ignore_plan_at_touchdown},
        {"mpc",
         {{"enabled", c.stance_mpc},
          {"during_plan", c.stance_mpc_during_plan},
          {"period", c.stance_mpc_period},
          {"horizon_steps", c.mpc.horizon_steps},
          {"dt", c.mpc.dt},
          {"blocks", c.mpc.blocks},
          {"weights", c.mpc.weights},
          {"force_weight", c.mpc.force_weight},
          {"mu", c.mpc.mu},
          {"fz_min", c.mpc.fz_min},
          {"fz_max", c.mpc.fz_max},
          {"impact",
           {{"time", c.mpc_impact_time},
            {"min_sink_speed", c.mpc_impact_min_speed},
            {"horizon_steps", c.mpc_impact.horizon_steps},
            {"first_steps", c.mpc_impact.first_steps},
            {"first_dt", c.mpc_impact.first_dt}}}}}}},
      {"wbc",
       {{"body_position", GainsJson(w.body_position)},
        {"body_orientation", GainsJson(w.body_orientation)},
        {"swing_foot", GainsJson(w.swing_foot)},
        {"weight_floating_base", w.weight_floating_base},
        {"weight_force", w.weight_force},
        {"mu", w.mu},
        {"fz_max", w.fz_max},
        {"pinv_threshold", w.pinv_threshold},
        {"joint_kp", w.joint_kp},
        {"joint_kd", w.joint_kd},
        {"qp", QpOptionsJson(w.qp)}}},
      {"fallback", {{"q", c.fallback_q}, {"kp", c.fallback_kp}, {"kd", c.fallback_kd}}},
      {"event_capacity", c.event_capacity},
      {"planner",
       {{"cold_start", solvers::StartKindName(p.cold_start)},
        {"warm_start", p.warm_start},
        {"cold_retry_after_warm_failure", p.cold_retry_after_warm_failure},
        {"warm_start_network", p.warm_start_network},
        {"warm_start_network_use", p.network_after_cold_failure ? "after_cold_failure" : "first"},
        {"first_attempt_max_iter", p.first_attempt_max_iter},
        {"cold_after_network", p.cold_after_network},
        {"replan_warm_start",
         {{"source", "MakeReplanWarmStart, shift 0 (previous plan re-anchored, its multipliers)"},
          {"warm_start_bound_push", ws.bound_push},
          {"warm_start_mult_bound_push", ws.mult_bound_push},
          {"mu_init", ws.mu_init},
          {"mu_strategy", ws.monotone_mu ? "monotone" : "as ipopt.mu_strategy"}}},
        {"check",
         {{"tolerance", p.check.tolerance},
          {"ground_clearance", p.check.ground_clearance},
          {"restep_force", p.check.restep_force},
          {"rk4_steps_per_interval", p.check.rk4_steps_per_interval}}},
        {"nlp", nlp},
        {"ipopt", IpoptOptionsToJson(p.ipopt)}}}};
}

}  // namespace landkit::analyses

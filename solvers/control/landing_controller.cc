#include "solvers/control/landing_controller.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <utility>

#include <Eigen/Geometry>

#include "plant/actuator_model.h"
#include "plant/flight_swing.h"
#include "plant/leg_kinematics.h"
#include "plant/rotation.h"
#include "plant/srbm_params.h"
#include "toolkit/common/error.h"
#include "toolkit/common/yaml_config.h"

namespace landkit::solvers {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kPi = 3.14159265358979323846;

double WrapAngle(double a) { return std::remainder(a, 2.0 * kPi); }

// A usable body estimate: every entry finite and R_WB a rotation up to drift (wbc.h).
bool BodyFinite(const plant::BodyState& b) {
  return b.p_W.allFinite() && b.rpy.allFinite() && b.omega_B.allFinite() && b.v_W.allFinite() &&
         OrientationUsable(b.R_WB);
}

void RequireFinite(const char* key, double v) {
  if (!std::isfinite(v)) throw common::ConfigError("LandingControllerOptions", key, "must be finite");
}
void RequirePositive(const char* key, double v) {
  if (!std::isfinite(v) || !(v > 0.0)) {
    throw common::ConfigError("LandingControllerOptions", key, "must be finite and > 0");
  }
}
void RequireNonNegative(const char* key, double v) {
  if (!std::isfinite(v) || v < 0.0) {
    throw common::ConfigError("LandingControllerOptions", key, "must be finite and >= 0");
  }
}
void RequireGains(const char* key, const JointTypeArray& g) {
  for (double v : g) RequireNonNegative(key, v);
}
void RequireFiniteArray(const char* key, const JointTypeArray& a) {
  for (double v : a) RequireFinite(key, v);
}

// The floating-base state of the estimate and encoders (wbc.h), with a unit quaternion. Called
// only with a usable body estimate (BodyFinite); otherwise the orientation is the identity.
plant::MultibodyState MultibodyStateOf(const plant::ControllerInput& in) noexcept {
  plant::MultibodyState ms;
  MultibodyStateFromInput(in, &ms);
  return ms;
}

plant::JointVector PerJoint(const JointTypeArray& a) {
  plant::JointVector v;
  for (int j = 0; j < plant::kNumJoints; ++j) v(j) = a[j % 3];
  return v;
}

WbcTaskGains ReadGains(common::YamlReader r) {
  WbcTaskGains g;
  g.kp = r.Double("kp");
  g.kd = r.Double("kd");
  return g;
}

}  // namespace

const char* LandingPhaseName(LandingPhase phase) {
  return common::EnumName(kLandingPhaseNames, phase);
}

const char* TouchdownDetectionName(TouchdownDetection d) {
  return common::EnumName(kTouchdownDetectionNames, d);
}

TouchdownDetection ParseTouchdownDetection(const std::string& name, const std::string& what) {
  return common::ParseEnum(kTouchdownDetectionNames, name, what);
}

const char* NoPlanActionName(NoPlanAction a) { return common::EnumName(kNoPlanActionNames, a); }

NoPlanAction ParseNoPlanAction(const std::string& name, const std::string& what) {
  return common::ParseEnum(kNoPlanActionNames, name, what);
}

const char* ControllerEventTypeName(ControllerEventType type) {
  return common::EnumName(kControllerEventTypeNames, type);
}

void LandingControllerOptions::Validate() const {
  RequirePositive("control_rate", control_rate);
  RequireGains("airborne_kp", airborne_kp);
  RequireGains("airborne_kd", airborne_kd);
  RequireFiniteArray("airborne_q", airborne_q);
  for (double b : plan_pose_blend)
    if (!(b >= 0.0 && b <= 2.0))
      throw common::ConfigError("LandingControllerOptions", "plan_pose_blend", "must be in [0, 2]");
  for (double g : {roll_compensation, pitch_compensation})
    if (!(g >= 0.0 && g <= 2.0))
      throw common::ConfigError("LandingControllerOptions", "roll/pitch_compensation",
                                "must be in [0, 2]");
  RequirePositive("target_max_velocity", target_max_velocity);
  RequirePositive("target_max_acceleration", target_max_acceleration);
  RequirePositive("replan_period", replan_period);
  RequirePositive("request_timeout", request_timeout);
  RequireNonNegative("replan_tolerance", replan_tolerance);
  worker.Validate();
  RequirePositive("touchdown_qd_threshold", touchdown_qd_threshold);
  RequirePositive("touchdown_force_threshold", touchdown_force_threshold);
  RequirePositive("observer_gain", observer_gain);
  RequireFinite("touchdown_foot_height", touchdown_foot_height);
  RequireFinite("ground_height", ground_height);
  RequireNonNegative("touchdown_arm_time", touchdown_arm_time);
  RequireNonNegative("detection_delay", detection_delay);
  wbc.Validate();
  mpc.Validate();
  RequirePositive("stance_mpc_period", stance_mpc_period);
  RequireNonNegative("mpc_impact_time", mpc_impact_time);
  RequireNonNegative("mpc_impact_min_speed", mpc_impact_min_speed);
  mpc_impact.Validate();
  RequirePositive("reacquire_height", reacquire_height);
  RequireNonNegative("stand_shift_time", stand_shift_time);
  RequirePositive("stand_height", stand_height);
  RequireNonNegative("stand_ramp_time", stand_ramp_time);
  RequirePositive("stop_height", stop_height);
  RequirePositive("stop_min_time", stop_min_time);
  if (max_wbc_failures < 1) {
    throw common::ConfigError("LandingControllerOptions", "max_wbc_failures", "must be >= 1");
  }
  RequireFiniteArray("fallback_q", fallback_q);
  RequireGains("fallback_kp", fallback_kp);
  RequireGains("fallback_kd", fallback_kd);
  if (event_capacity < 16) {
    throw common::ConfigError("LandingControllerOptions", "event_capacity", "must be >= 16");
  }
}

LandingControllerConfig LoadLandingControllerConfig(const std::string& yaml_path) {
  LandingControllerConfig cfg;
  LandingControllerOptions& o = cfg.controller;
  common::YamlReader r = common::YamlReader::FromFile(yaml_path);
  o.control_rate = r.PositiveDouble("control_rate");
  {
    common::YamlReader a = r.Child("airborne");
    o.airborne_kp = a.DoubleArray<3>("kp");
    o.airborne_kd = a.DoubleArray<3>("kd");
    o.airborne_q = a.DoubleArray<3>("q");
    o.plan_pose_blend = a.DoubleArray<3>("plan_pose_blend");
    o.roll_compensation = a.DoubleInRange("roll_compensation", 0.0, 2.0);
    o.pitch_compensation = a.DoubleInRange("pitch_compensation", 0.0, 2.0);
    o.target_max_velocity = a.PositiveDouble("target_max_velocity");
    o.target_max_acceleration = a.PositiveDouble("target_max_acceleration");
  }
  {
    common::YamlReader p = r.Child("planning");
    o.replan_period = p.PositiveDouble("replan_period");
    o.request_timeout = p.PositiveDouble("request_timeout");
    o.predict_touchdown = p.Bool("predict_touchdown");
    o.replan_tolerance = p.DoubleInRange("replan_tolerance", 0.0, 10.0);
    o.skip_late_replans = p.Bool("skip_late_replans");
    o.predict_leg_swing = p.Bool("predict_leg_swing");
    o.worker.inject_failure_after = p.Int("inject_failure_after");
  }
  {
    common::YamlReader t = r.Child("touchdown");
    o.touchdown_detection =
        ParseTouchdownDetection(t.String("detection"), yaml_path + ": touchdown.detection");
    o.touchdown_force_threshold = t.PositiveDouble("force_threshold");
    o.observer_gain = t.PositiveDouble("observer_gain");
    o.touchdown_qd_threshold = t.PositiveDouble("qd_threshold");
    o.touchdown_foot_height = t.Double("foot_height");
    o.ground_height = t.Double("ground_height");
    o.touchdown_arm_time = t.DoubleInRange("arm_time", 0.0, 10.0);
    o.detection_delay = t.DoubleInRange("detection_delay", 0.0, 1.0);
  }
  {
    common::YamlReader s = r.Child("stance");
    o.stand_height = s.PositiveDouble("stand_height");
    o.stance_force_feedback = s.Bool("force_feedback");
    o.stance_early_contact = s.Bool("early_contact");
    o.stand_over_feet = s.Bool("stand_over_feet");
    o.stand_shift_time = s.DoubleInRange("stand_shift_time", 0.0, 10.0);
    o.stance_plan_over_feet = s.Bool("plan_over_feet");
    o.stance_reacquire = s.Bool("reacquire_contact");
    o.reacquire_height = s.DoubleInRange("reacquire_height", 0.001, 0.5);
    o.stand_ramp_time = s.DoubleInRange("stand_ramp_time", 0.0, 10.0);
    o.max_wbc_failures = s.IntInRange("max_wbc_failures", 1, 1000000);
    o.no_plan_action =
        ParseNoPlanAction(s.String("no_plan_action"), yaml_path + ": stance.no_plan_action");
    o.stop_height = s.DoubleInRange("stop_height", 0.01, 1.0);
    o.stop_min_time = s.DoubleInRange("stop_min_time", 0.001, 2.0);
    o.ignore_plan_at_touchdown = s.Bool("ignore_plan_at_touchdown");
    common::YamlReader m = s.Child("mpc");
    o.stance_mpc = m.Bool("enabled");
    o.stance_mpc_during_plan = m.Bool("during_plan");
    o.stance_mpc_period = m.PositiveDouble("period");
    o.mpc.horizon_steps = m.IntInRange("horizon_steps", 1, StanceMpc::kMaxSteps);
    o.mpc.dt = m.PositiveDouble("dt");
    o.mpc.blocks = m.IntInRange("blocks", 1, StanceMpc::kMaxBlocks);
    const std::array<double, 3> wt = m.DoubleArray<3>("weight_attitude"),
                                wp = m.DoubleArray<3>("weight_position"),
                                ww = m.DoubleArray<3>("weight_angular_velocity"),
                                wv = m.DoubleArray<3>("weight_velocity");
    for (int j = 0; j < 3; ++j) {
      o.mpc.weights[j] = wt[j];
      o.mpc.weights[3 + j] = wp[j];
      o.mpc.weights[6 + j] = ww[j];
      o.mpc.weights[9 + j] = wv[j];
    }
    o.mpc.force_weight = m.PositiveDouble("force_weight");
    o.mpc.mu = m.PositiveDouble("mu");
    o.mpc.fz_min = m.DoubleInRange("fz_min", 0.0, 1e6);
    o.mpc.fz_max = m.PositiveDouble("fz_max");
    // The impact MPC: the same options, with its own horizon.
    common::YamlReader im = m.Child("impact");
    o.mpc_impact_time = im.DoubleInRange("time", 0.0, 10.0);
    o.mpc_impact_min_speed = im.DoubleInRange("min_sink_speed", 0.0, 100.0);
    o.mpc_impact = o.mpc;
    o.mpc_impact.horizon_steps = im.IntInRange("horizon_steps", 1, StanceMpc::kMaxSteps);
    o.mpc_impact.first_steps = im.IntInRange("first_steps", 0, StanceMpc::kMaxSteps);
    o.mpc_impact.first_dt = im.PositiveDouble("first_dt");
  }
  {
    common::YamlReader w = r.Child("wbc");
    o.wbc.body_position = ReadGains(w.Child("body_position"));
    o.wbc.body_orientation = ReadGains(w.Child("body_orientation"));
    o.wbc.swing_foot = ReadGains(w.Child("swing_foot"));
    o.wbc.weight_floating_base = w.PositiveDouble("weight_floating_base");
    o.wbc.weight_force = w.PositiveDouble("weight_force");
    o.wbc.mu = w.PositiveDouble("mu");
    o.wbc.fz_max = w.PositiveDouble("fz_max");
    o.wbc.pinv_threshold = w.PositiveDouble("pinv_threshold");
    o.wbc.joint_kp = w.DoubleArray<3>("joint_kp");
    o.wbc.joint_kd = w.DoubleArray<3>("joint_kd");
  }
  {
    common::YamlReader f = r.Child("fallback");
    o.fallback_q = f.DoubleArray<3>("q");
    o.fallback_kp = f.DoubleArray<3>("kp");
    o.fallback_kd = f.DoubleArray<3>("kd");
  }
  o.event_capacity = r.IntInRange("event_capacity", 16, 10000000);
  {
    common::YamlReader p = r.Child("planner");
    const std::filesystem::path dir = std::filesystem::path(yaml_path).parent_path();
    cfg.nlp_file = (dir / p.String("nlp")).string();
    cfg.planner.nlp = LoadLandingNlpOptions(cfg.nlp_file);
    cfg.nlp_file_knee_min_height = cfg.planner.nlp.knee_min_height;
    // The knee bound of the controller's plans (the NLP file's bounds the knee joint centre;
    // the world's knee is a sphere, so the controller asks for its radius plus a margin).
    cfg.planner.nlp.knee_min_height = p.DoubleInRange("knee_min_height", -1.0, 1.0);
    // The friction coefficient the plans use (the NLP file's is the ground's).
    cfg.nlp_file_mu = cfg.planner.nlp.mu;
    cfg.planner.nlp.mu = p.DoubleInRange("mu", 0.05, 2.0);
    cfg.planner.knee_angle_min = p.DoubleInRange("knee_angle_min", 0.0, 2.0);
    cfg.planner.cold_start = ParseStartKind(p.String("cold_start"));
    cfg.planner.warm_start = p.Bool("warm_start");
    cfg.planner.cold_retry_after_warm_failure = p.Bool("cold_retry_after_warm_failure");
    // The first plan of a fall from the warm-start network's prediction ("" = none): a path
    // relative to this file.
    {
      const std::string net = p.String("warm_start_network");
      cfg.planner.warm_start_network = net.empty() ? "" : (dir / net).string();
      const std::string use = p.String("warm_start_network_use");
      if (use != "first" && use != "after_cold_failure")
        throw common::ConfigError(yaml_path, "planner.warm_start_network_use",
                                  "'" + use + "' is not one of first, after_cold_failure");
      cfg.planner.network_after_cold_failure = use == "after_cold_failure";
      cfg.planner.first_attempt_max_iter = p.IntInRange("first_attempt_max_iter", 0, 100000);
      cfg.planner.cold_after_network = p.Bool("cold_after_network");
    }
    cfg.planner.ipopt = LandingIpoptDefaults();
    cfg.planner.ipopt.wall_time_budget = p.PositiveDouble("wall_time_budget");
    cfg.planner.ipopt.max_iter = p.IntInRange("max_iter", 1, 100000);
    cfg.planner.ipopt.nlp_solver = p.String("nlp_solver");  // checked by Validate() below
    {
      const std::string mu = p.String("mu_strategy");
      if (mu != "adaptive" && mu != "monotone")
        throw common::ConfigError(yaml_path, "planner.mu_strategy",
                                  "'" + mu + "' is not one of adaptive, monotone");
      cfg.planner.ipopt.mu_adaptive = mu == "adaptive";
    }
  }
  r.Finish();
  try {
    o.Validate();
    cfg.planner.Validate();
  } catch (const common::ConfigError& e) {
    throw common::ConfigError(yaml_path + ": " + e.what());
  }
  return cfg;
}

PlanSample::PlanSample() {
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    foot[leg].setZero();
    foot_v[leg].setZero();
    force[leg].setZero();
  }
}

void SamplePlan(const LandingPlan& plan, double t, PlanSample* out) noexcept {
  const int n = static_cast<int>(plan.x.cols());
  const int ni = n - 1;
  if (n < 2 || static_cast<int>(plan.t.size()) != n || plan.c.cols() != ni ||
      plan.f.cols() != ni || plan.q.cols() != ni) {
    *out = PlanSample();
    return;
  }
  if (!std::isfinite(t)) t = plan.t[0];
  t = std::clamp(t, plan.t[0], plan.t[n - 1]);
  int k = 0;
  while (k < ni - 1 && t >= plan.t[k + 1]) ++k;
  const double dt = plan.t[k + 1] - plan.t[k];
  const double s = dt > 0.0 ? std::clamp((t - plan.t[k]) / dt, 0.0, 1.0) : 0.0;
  const double inv_dt = dt > 0.0 ? 1.0 / dt : 0.0;
  out->interval = k;
  out->s = s;
  const auto x0 = plan.x.col(k);
  const auto x1 = plan.x.col(k + 1);
  out->p = (1.0 - s) * x0.segment<3>(0) + s * x1.segment<3>(0);
  out->rpy = (1.0 - s) * x0.segment<3>(3) + s * x1.segment<3>(3);
  out->omega_B = (1.0 - s) * x0.segment<3>(6) + s * x1.segment<3>(6);
  out->v = (1.0 - s) * x0.segment<3>(9) + s * x1.segment<3>(9);
  out->a = (x1.segment<3>(9) - x0.segment<3>(9)) * inv_dt;
  out->omegadot_B = (x1.segment<3>(6) - x0.segment<3>(6)) * inv_dt;
  const bool next_foot = k + 1 < ni;
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    const Eigen::Vector3d c0 = plan.c.col(k).segment<3>(3 * leg);
    out->force[leg] = plan.f.col(k).segment<3>(3 * leg);
    if (next_foot) {
      const Eigen::Vector3d c1 = plan.c.col(k + 1).segment<3>(3 * leg);
      out->foot[leg] = (1.0 - s) * c0 + s * c1;
      out->foot_v[leg] = (c1 - c0) * inv_dt;
    } else {
      out->foot[leg] = c0;
      out->foot_v[leg].setZero();
    }
  }
  out->q = plan.q.col(k);
}

void PlanSampleToWbcCommand(const PlanSample& sample, const PlanAlignment& alignment,
                            WbcCommand* command) noexcept {
  const Eigen::Matrix3d rz = plant::RotZ<double>(alignment.yaw);
  command->p_W = rz * sample.p + alignment.offset;
  command->v_W = rz * sample.v;
  command->a_W = rz * sample.a;
  const Eigen::Vector3d rpy(sample.rpy.x(), sample.rpy.y(), sample.rpy.z() + alignment.yaw);
  command->R_WB = plant::RotationFromEulerZYX<double>(rpy);
  // d/dt (R ω_B) = R ω̇_B + R (ω_B × ω_B) = R ω̇_B.
  command->omega_W = command->R_WB * sample.omega_B;
  command->omegadot_W = command->R_WB * sample.omegadot_B;
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    command->p_W_foot[leg] = rz * sample.foot[leg] + alignment.offset;
    command->v_W_foot[leg] = rz * sample.foot_v[leg];
    command->a_W_foot[leg].setZero();
    command->f_plan_W[leg] = rz * sample.force[leg];
  }
}

LandingController::LandingController(const plant::RobotModel& model,
                                     const LandingControllerOptions& options,
                                     const IpoptPlanSourceOptions& planner)
    : LandingController(model, options, std::make_unique<IpoptPlanSource>(model, planner)) {}

LandingController::LandingController(const plant::RobotModel& model,
                                     const LandingControllerOptions& options,
                                     std::unique_ptr<PlanSource> source)
    : LandingController(model, options,
                        std::unique_ptr<PlanChannel>(std::make_unique<PlanWorker>(
                            std::move(source), (options.Validate(), options.worker)))) {}

LandingController::LandingController(const plant::RobotModel& model,
                                     const LandingControllerOptions& options,
                                     std::unique_ptr<PlanChannel> channel)
    : model_(model),
      options_((options.Validate(), options)),
      mass_(model.TotalMass()),
      srbm_inertia_B_(plant::MakeSrbmParams(model).inertia_B),
      planner_(std::move(channel)),
      wbc_(model_, options.wbc),
      swing_data_(model_),
      mpc_(mass_, srbm_inertia_B_, model_.gravity, options_.mpc),
      mpc_impact_(mass_, srbm_inertia_B_, model_.gravity, options_.mpc_impact) {
  if (!planner_) throw common::ConfigError("LandingController", "channel", "must not be null");
  for (int j = 0; j < plant::kNumJoints; ++j) {
    const plant::JointTypeParams& jt = model_.Joint(j);
    if (jt.q_min < jt.q_max && std::isfinite(jt.q_min) && std::isfinite(jt.q_max)) {
      q_lo_(j) = jt.q_min;
      q_hi_(j) = jt.q_max;
    } else {
      q_lo_(j) = -kPi;
      q_hi_(j) = kPi;
    }
    tau_limit_(j) = jt.torque_limit;
  }
  airborne_kp_ = PerJoint(options_.airborne_kp);
  airborne_kd_ = PerJoint(options_.airborne_kd);
  airborne_goal_ = PerJoint(options_.airborne_q).cwiseMax(q_lo_).cwiseMin(q_hi_);
  fallback_q_ = PerJoint(options_.fallback_q).cwiseMax(q_lo_).cwiseMin(q_hi_);
  fallback_kp_ = PerJoint(options_.fallback_kp);
  fallback_kd_ = PerJoint(options_.fallback_kd);
  incoming_.result.plan = MakePlanBuffer(planner_->NumKnots());
  active_.result.plan = MakePlanBuffer(planner_->NumKnots());
  events_.resize(options_.event_capacity);
  target_q_ = airborne_goal_;
  target_qd_.setZero();
  last_qd_des_.setZero();
}

LandingController::~LandingController() = default;

void LandingController::Push(const ControllerEvent& e) noexcept {
  const int cap = static_cast<int>(events_.size());
  const int idx = (event_head_ + event_count_) % cap;
  events_[idx] = e;
  if (event_count_ < cap) {
    ++event_count_;
  } else {
    event_head_ = (event_head_ + 1) % cap;
    ++events_dropped_;
  }
}

long LandingController::DrainEvents(std::vector<ControllerEvent>* out) {
  const int cap = static_cast<int>(events_.size());
  for (int i = 0; i < event_count_; ++i) out->push_back(events_[(event_head_ + i) % cap]);
  event_head_ = 0;
  event_count_ = 0;
  return events_dropped_;
}

void LandingController::SetPhase(double t, LandingPhase to, const char* why) noexcept {
  if (to == phase_) return;
  mpc_valid_ = false;  // a new phase has a new reference: the next MPC tick solves
  ControllerEvent e;
  e.type = ControllerEventType::kPhaseChange;
  e.t = t;
  e.from = phase_;
  e.to = to;
  e.message = why;
  Push(e);
  phase_ = to;
}

void LandingController::Reset(const plant::ControllerInput& first) {
  planner_->Reset();
  event_head_ = 0;
  event_count_ = 0;
  events_dropped_ = 0;
  phase_ = LandingPhase::kAirborne;
  t_reset_ = std::isfinite(first.t) ? first.t : 0.0;
  t_prev_ = t_reset_;
  next_request_t_ = t_reset_;
  has_plan_ = false;
  plan_first_contact_ = -1;
  target_q_ = first.q.allFinite() ? first.q.cwiseMax(q_lo_).cwiseMin(q_hi_) : airborne_goal_;
  target_qd_.setZero();
  last_qd_des_.setZero();
  leg_touched_.fill(false);
  t_touchdown_ = -1.0;
  touchdown_sink_speed_ = 0.0;
  airborne_sink_speed_ = 0.0;
  no_plan_at_touchdown_ = false;
  plan_free_ = false;
  final_t_stop_ = 0.0;
  final_p0_.setZero();
  final_v0_.setZero();
  plan_t_touchdown_ = 0.0;
  alignment_ = PlanAlignment();
  ground_z_ = 0.0;
  wbc_failures_ = 0;
  wbc_failures_total_ = 0;
  faults_total_ = 0;
  mpc_valid_ = false;
  mpc_impact_active_ = false;
  lifted_.fill(false);
  mpc_solves_ = 0;
  mpc_failures_ = 0;
  last_latency_ = 0.0;
  has_requested_ = false;
  invalid_streak_ = false;
  stance_.fill(false);
  obs_ready_ = false;
  obs_cmd_valid_ = false;
  for (Eigen::Vector3d& f : obs_force_) f.setZero();
  reset_done_ = true;
  ControllerEvent e;
  e.type = ControllerEventType::kPhaseChange;
  e.t = t_reset_;
  e.from = LandingPhase::kAirborne;
  e.to = LandingPhase::kAirborne;
  e.message = "reset";
  Push(e);
}

Eigen::Vector3d LandingController::FootWorld(const plant::ControllerInput& in,
                                             int leg) const noexcept {
  const Eigen::Vector3d q_leg = in.q.segment<3>(3 * leg);
  return in.body.p_W + in.body.R_WB * plant::FootPositionInBody<double>(model_.legs, leg, q_leg);
}

void LandingController::HandleRelease(double t) noexcept {
  if (!planner_->Poll(t, &incoming_)) return;
  const PlanSourceResult& r = incoming_.result;
  int first = -1;
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    const int k = r.first_contact_knot[leg];
    if (k >= 0 && (first < 0 || k < first)) first = k;
  }
  const bool usable = r.ok && first >= 0 && first < planner_->NumKnots() - 1 &&
                      r.plan.x.allFinite() && r.plan.f.allFinite() && r.plan.c.allFinite() &&
                      r.plan.q.allFinite();
  const bool used = usable && phase_ == LandingPhase::kAirborne;
  last_latency_ = incoming_.t_release - incoming_.t_request;
  ControllerEvent e;
  e.type = ControllerEventType::kPlanReleased;
  e.t = t;
  e.request_id = incoming_.request_id;
  e.t_request = incoming_.t_request;
  e.latency = incoming_.t_release - incoming_.t_request;
  e.solve_wall_time = incoming_.solve_wall_time;
  e.solve_cpu_time = incoming_.solve_cpu_time;
  e.status = r.status;
  e.iterations = r.iterations;
  e.plan_ok = usable;
  e.plan_used = used;
  e.warm_started = r.warm_started;
  e.start = r.start;
  e.warm_iterations = r.warm_iterations;
  e.injected_failure = incoming_.injected_failure;
  e.message = used ? r.message : (usable ? "feasible, arrived after touchdown" : r.message);
  if (used && has_plan_) {
    // A re-plan: how far the airborne joint goal moves from the previous plan's pose.
    for (int j = 0; j < plant::kNumJoints; ++j) {
      const double before = active_.result.plan.q(j, plan_first_contact_);
      const double after = r.plan.q(j, first);
      e.joint_jump = std::max(e.joint_jump, std::abs(std::clamp(after, q_lo_(j), q_hi_(j)) -
                                                     std::clamp(before, q_lo_(j), q_hi_(j))));
    }
  }
  Push(e);
  if (used) {
    std::swap(active_, incoming_);  // moves: no allocation
    has_plan_ = true;
    plan_first_contact_ = first;
  }
}

Eigen::Matrix3d LandingController::PredictSwingAttitude(const plant::ControllerInput& in,
                                                        const Eigen::Matrix3d& r_wb) noexcept {
  // The pose the legs are heading for, and the trunk roll / pitch it was chosen for.
  plant::JointVector base = airborne_goal_;
  double roll_base = 0.0, pitch_base = 0.0;
  if (has_plan_) {
    base = active_.result.plan.q.col(plan_first_contact_);
    roll_base = active_.result.plan.x(3, plan_first_contact_);
    pitch_base = active_.result.plan.x(4, plan_first_contact_);
  }
  Eigen::Matrix3d r = r_wb;
  for (int pass = 0; pass < 3; ++pass) {
    const Eigen::Vector3d rpy = plant::EulerZYXFromRotation(r);
    const double d_roll = std::clamp(WrapAngle(rpy.x() - roll_base), -0.6, 0.6);
    const double d_pitch = std::clamp(WrapAngle(rpy.y() - pitch_base), -0.6, 0.6);
    plant::JointVector goal = base;
    for (int leg = 0; leg < plant::kNumLegs; ++leg) {
      goal(3 * leg) -= d_roll;       // ab/ad turns about +x like roll
      goal(3 * leg + 1) += d_pitch;  // the hip about -y, against pitch
    }
    goal = goal.cwiseMax(q_lo_).cwiseMin(q_hi_);
    r = r_wb * plant::FlightSwingRotation(model_, swing_data_, in.q, goal);
  }
  return r;
}

void LandingController::MaybeRequest(const plant::ControllerInput& in) noexcept {
  if (planner_->Outstanding() || in.t < next_request_t_) return;
  FallCondition c;
  c.rpy = in.body.rpy;
  c.omega_B = in.body.omega_B;
  c.v_W = in.body.v_W;
  if (options_.predict_leg_swing) {
    // The rate the trunk keeps once the legs stop: a rate the current swing induces ends with it.
    // M(q) is the one this tick's observer update already had the WBC compute (cached).
    Eigen::Matrix<double, 6, 1> v_base;
    v_base << in.body.R_WB.transpose() * in.body.v_W, in.body.omega_B;
    const plant::MassMatrixType& m = wbc_.Dynamics(MultibodyStateOf(in)).mass_matrix;
    c.omega_B = plant::StillJointsAngularVelocity(m, v_base, in.qd);
  }
  // Lowest foot sphere above the ground; time until it reaches it in free fall.
  double h = std::numeric_limits<double>::infinity();
  for (int leg = 0; leg < plant::kNumLegs; ++leg)
    h = std::min(h, FootWorld(in, leg).z() - model_.contact.foot_radius);
  h = std::max(0.0, h - options_.ground_height);
  const double g = model_.gravity;
  const double vz = in.body.v_W.z();
  const double t_td = (vz + std::sqrt(vz * vz + 2.0 * g * h)) / g;
  if (options_.skip_late_replans && has_plan_ && t_td < last_latency_) {
    next_request_t_ = in.t + options_.replan_period;
    return;  // released after touchdown: never used
  }
  if (options_.predict_touchdown) {
    c.v_W.z() = vz - g * t_td;
    c.rpy = plant::EulerZYXFromRotation(in.body.R_WB * plant::ExpSO3(c.omega_B * t_td));
  }
  if (options_.predict_leg_swing) {
    const Eigen::Matrix3d r = PredictSwingAttitude(in, plant::RotationFromEulerZYX<double>(c.rpy));
    c.rpy = plant::EulerZYXFromRotation(r);
  }
  c.v_W.z() = std::min(c.v_W.z(), 0.0);  // the NLP takes falling conditions only
  if (!(std::abs(c.rpy.y()) < 0.5 * kPi - 1e-6)) return;  // ZYX singularity: not representable
  if (options_.predict_touchdown && has_requested_) {
    const double tol = options_.replan_tolerance;
    const bool same = (c.v_W - last_condition_.v_W).cwiseAbs().maxCoeff() <= tol &&
                      (c.rpy - last_condition_.rpy).cwiseAbs().maxCoeff() <= tol &&
                      (c.omega_B - last_condition_.omega_B).cwiseAbs().maxCoeff() <= tol;
    if (same) {
      next_request_t_ = in.t + options_.replan_period;
      return;  // the last request's prediction still holds
    }
  }
  has_requested_ = true;
  last_condition_ = c;
  const int id = planner_->Request(in.t, c);
  next_request_t_ = in.t + options_.replan_period;
  ControllerEvent e;
  e.type = ControllerEventType::kPlanRequest;
  e.t = in.t;
  e.request_id = id;
  e.t_request = in.t;
  e.rpy = c.rpy;
  e.omega_B = c.omega_B;
  e.v_W = c.v_W;
  e.message = has_plan_ ? "replan" : "first plan";
  Push(e);
}

void LandingController::DetectTouchdown(const plant::ControllerInput& in) noexcept {
  if (in.t - t_reset_ < options_.touchdown_arm_time) return;
  const bool body_ok = BodyFinite(in.body);
  const TouchdownDetection mode = options_.touchdown_detection;
  const bool use_qd = mode == TouchdownDetection::kJointVelocity || mode == TouchdownDetection::kEither;
  const bool use_height =
      (mode == TouchdownDetection::kFootHeight || mode == TouchdownDetection::kEither) && body_ok;
  const bool use_obs = mode == TouchdownDetection::kMomentum && obs_ready_ && body_ok;
  bool any_new = false;
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    if (leg_touched_[leg]) continue;
    bool hit = false;
    const char* why = "";
    if (use_qd) {
      const double err = (in.qd.segment<3>(3 * leg) - last_qd_des_.segment<3>(3 * leg))
                             .cwiseAbs()
                             .maxCoeff();
      if (err > options_.touchdown_qd_threshold) {
        hit = true;
        why = "joint velocity threshold";
      }
    }
    if (use_obs && obs_force_[leg].z() > options_.touchdown_force_threshold) {
      hit = true;
      why = "momentum observer foot force";
    }
    if (!hit && use_height &&
        FootWorld(in, leg).z() < options_.ground_height + options_.touchdown_foot_height) {
      hit = true;
      why = "foot height";
    }
    if (!hit) continue;
    leg_touched_[leg] = true;
    any_new = true;
    ControllerEvent e;
    e.type = ControllerEventType::kTouchdown;
    e.t = in.t;
    e.leg = leg;
    e.message = why;
    Push(e);
  }
  // The sink speed the robot hits the ground with: the first contact's impulse can already have
  // slowed the trunk in this tick's state (by 2.7 m/s in a 7 m/s drop), so the last airborne
  // tick's counts too.
  const double sink_before = airborne_sink_speed_;
  if (phase_ == LandingPhase::kAirborne) airborne_sink_speed_ = -in.body.v_W.z();
  if (!any_new || phase_ != LandingPhase::kAirborne) return;
  t_touchdown_ = in.t;
  touchdown_sink_speed_ = std::max(sink_before, -in.body.v_W.z());
  planner_->Abandon();  // a plan released from now on could not be used
  no_plan_at_touchdown_ = !has_plan_;
  if (!body_ok) {
    SetPhase(in.t, LandingPhase::kFallback, "touchdown with an invalid body estimate");
  } else if (has_plan_ && !options_.ignore_plan_at_touchdown) {
    StartStance(in);
  } else if (options_.no_plan_action == NoPlanAction::kStand) {
    StartPlanFreeLanding(in, has_plan_ ? "touchdown, plan ignored (ignore_plan_at_touchdown)"
                                       : "touchdown without a feasible plan: plan-free landing");
  } else {
    ControllerEvent e;
    e.type = ControllerEventType::kNoPlanLanding;
    e.t = in.t;
    e.message = "touchdown without a feasible plan: fallback PD";
    Push(e);
    SetPhase(in.t, LandingPhase::kFallback, "touchdown without a feasible plan");
  }
}

void LandingController::StartPlanFreeLanding(const plant::ControllerInput& in,
                                             const char* why) noexcept {
  plan_free_ = true;
  ControllerEvent e;
  e.type = ControllerEventType::kNoPlanLanding;
  e.t = in.t;
  e.message = why;
  Push(e);
  // Ground estimate as in StartStance (foot-point height of the feet detected down; the
  // detector fired, so there is at least one).
  double z_sum = 0.0;
  int n = 0;
  double z_min = std::numeric_limits<double>::infinity();
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    const double z = FootWorld(in, leg).z();
    z_min = std::min(z_min, z);
    if (leg_touched_[leg]) {
      z_sum += z;
      ++n;
    }
  }
  ground_z_ = n > 0 ? z_sum / n : z_min;
  // Stop profile: constant deceleration from the touchdown velocity to rest, ending
  // stop_height above the ground (the crouch a plan would reach), never shorter than
  // stop_min_time. An upward or zero vertical velocity stops in stop_min_time.
  final_p0_ = in.body.p_W;
  final_v0_ = in.body.v_W;
  final_v0_.z() = std::min(final_v0_.z(), 0.0);
  const double room = std::max(0.02, final_p0_.z() - ground_z_ - options_.stop_height);
  const double vz = -final_v0_.z();
  final_t_stop_ = std::max(options_.stop_min_time, vz > 0.0 ? 2.0 * room / vz : 0.0);
  const Eigen::Vector3d p_stop = final_p0_ + 0.5 * final_t_stop_ * final_v0_;
  t_final_ = in.t;
  final_z_start_ = p_stop.z();
  final_xy_ = p_stop;
  final_feet_xy_ = p_stop.head<2>();
  final_yaw_ = WrapAngle(in.body.rpy.z());
  SetPhase(in.t, LandingPhase::kFinal, why);
}

void LandingController::StartStance(const plant::ControllerInput& in) noexcept {
  const LandingPlan& plan = active_.result.plan;
  plan_t_touchdown_ = plan.t[plan_first_contact_] + options_.detection_delay;
  SamplePlan(plan, plan_t_touchdown_, &sample_);
  alignment_.yaw = WrapAngle(in.body.rpy.z() - sample_.rpy.z());
  // Ground estimate: the feet the plan has down at the aligned time (else the detected ones).
  double z_sum = 0.0;
  int n = 0;
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    const int k = active_.result.first_contact_knot[leg];
    if (k >= 0 && k <= sample_.interval) {
      z_sum += FootWorld(in, leg).z();
      ++n;
    }
  }
  if (n == 0) {
    for (int leg = 0; leg < plant::kNumLegs; ++leg) {
      if (leg_touched_[leg]) {
        z_sum += FootWorld(in, leg).z();
        ++n;
      }
    }
  }
  ground_z_ = n > 0 ? z_sum / n : in.body.p_W.z() - sample_.p.z();
  const Eigen::Vector3d p_rot = plant::RotZ<double>(alignment_.yaw) * sample_.p;
  alignment_.offset = Eigen::Vector3d(in.body.p_W.x() - p_rot.x(), in.body.p_W.y() - p_rot.y(),
                                      ground_z_);
  SetPhase(in.t, LandingPhase::kStance, "touchdown with a feasible plan");
}

plant::JointVector LandingController::NetJointTorque(const plant::JointCommand& cmd,
                                                    const plant::JointVector& q,
                                                    const plant::JointVector& qd) const noexcept {
  // What the joints receive from this command at (q, qd): the motor-board law, the actuator
  // torque-speed model and the passive friction (the regularised Coulomb law the ODE world uses).
  const plant::JointVector tau_des = plant::EvaluateJointCommand(cmd, q, qd);
  plant::JointVector tau;
  for (int j = 0; j < plant::kNumJoints; ++j) {
    const plant::JointTypeParams& jt = model_.Joint(j);
    tau(j) = plant::ActuatorTorque(jt, model_.motor, tau_des(j), qd(j)) - jt.damping * qd(j) -
             jt.dry_friction * std::clamp(qd(j) / 0.1, -1.0, 1.0);
  }
  return tau;
}

void LandingController::ObserverUpdate(const plant::ControllerInput& in) noexcept {
  if (!BodyFinite(in.body)) {
    obs_ready_ = false;
    for (Eigen::Vector3d& f : obs_force_) f.setZero();
    return;
  }
  const plant::MultibodyState ms = MultibodyStateOf(in);
  // The WBC keeps these terms for this state: its Compute in this tick reuses them.
  const plant::RobotData& d = wbc_.Dynamics(ms);
  const plant::MassMatrixType& m = d.mass_matrix;
  const plant::VelocityVector& b = d.bias;
  const plant::VelocityVector p = m * ms.v;
  const double dt = in.t - t_prev_;
  if (!obs_ready_ || !obs_cmd_valid_ || !(dt > 0.0) || dt > 0.05) {
    obs_p_hat_ = p;
    obs_r_.setZero();
  } else {
    // p̂ += ∫ (S τ − b + r) dt + ΔM v̄ over the tick (trapezoid).
    plant::VelocityVector gen = plant::VelocityVector::Zero();
    gen.segment<plant::kNumJoints>(6) =
        0.5 * (obs_tau_start_ + NetJointTorque(obs_cmd_, in.q, in.qd));
    obs_p_hat_ += dt * (gen - 0.5 * (b + obs_b_prev_) + obs_r_) +
                  (m - obs_m_prev_) * (0.5 * (ms.v + obs_v_prev_));
    obs_r_ = options_.observer_gain * (p - obs_p_hat_);
  }
  obs_ready_ = true;
  obs_v_prev_ = ms.v;
  obs_b_prev_ = b;
  obs_m_prev_ = m;
  // Foot force per leg from the leg's joint rows: r_leg = J_legᵀ f (J_leg: the foot point's
  // world Jacobian w.r.t. the leg's joints), damped least squares near a straight leg.
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    const plant::ContactJacobianType jc = plant::ContactJacobian(
        model_, d, plant::ContactIndex(leg, plant::ContactKind::kFoot));
    const Eigen::Matrix3d j = jc.block<3, 3>(0, 6 + 3 * leg);
    const Eigen::Vector3d r = obs_r_.segment<3>(6 + 3 * leg);
    // f = (J Jᵀ + λ I)⁻¹ J r  (= J⁻ᵀ r for a well-conditioned J).
    const Eigen::Matrix3d a = j * j.transpose() + 1e-4 * Eigen::Matrix3d::Identity();
    obs_force_[leg] = a.ldlt().solve(j * r);
  }
}

void LandingController::ObserverCommand(const plant::ControllerInput& in,
                                        const plant::JointCommand& cmd) noexcept {
  obs_cmd_ = cmd;
  obs_tau_start_ = NetJointTorque(cmd, in.q, in.qd);
  obs_cmd_valid_ = obs_tau_start_.allFinite();
}

void LandingController::AirborneCommand(const plant::ControllerInput& in,
                                        plant::JointCommand* cmd) noexcept {
  const double dt = std::clamp(in.t - t_prev_, 0.0, 0.02);
  const double vmax = options_.target_max_velocity;
  const double amax = options_.target_max_acceleration;
  double d_roll = 0.0, d_pitch = 0.0;  // plan touchdown attitude - measured (attitude_compensation)
  if (has_plan_ && BodyFinite(in.body)) {
    const auto x = active_.result.plan.x.col(plan_first_contact_);
    d_roll = options_.roll_compensation * std::clamp(WrapAngle(x(3) - in.body.rpy.x()), -0.6, 0.6);
    d_pitch =
        options_.pitch_compensation * std::clamp(WrapAngle(x(4) - in.body.rpy.y()), -0.6, 0.6);
  }
  for (int j = 0; j < plant::kNumJoints; ++j) {
    double goal = airborne_goal_(j);
    if (has_plan_) {
      goal += options_.plan_pose_blend[j % 3] * (active_.result.plan.q(j, plan_first_contact_) - goal);
      // ab/ad turns about +x like roll; the hip about -y, against pitch (leg_kinematics.h).
      if (j % 3 == 0) goal += d_roll;
      if (j % 3 == 1) goal -= d_pitch;
    }
    goal = std::clamp(goal, q_lo_(j), q_hi_(j));
    const double e = goal - target_q_(j);
    // Velocity that can still stop at the goal with amax, capped at vmax.
    const double v_want = std::copysign(std::min(vmax, std::sqrt(2.0 * amax * std::abs(e))), e);
    const double dv = std::clamp(v_want - target_qd_(j), -amax * dt, amax * dt);
    target_qd_(j) += dv;
    const double step = target_qd_(j) * dt;
    if ((e >= 0.0 && step >= e) || (e <= 0.0 && step <= e)) {
      target_q_(j) = goal;  // reached (or would pass) the goal this tick
      if (std::abs(e) <= std::abs(step)) target_qd_(j) = 0.0;
    } else {
      target_q_(j) += step;
    }
  }
  cmd->tau_ff.setZero();
  cmd->q_des = target_q_;
  cmd->qd_des = target_qd_;
  cmd->kp = airborne_kp_;
  cmd->kd = airborne_kd_;
}

void LandingController::DampingCommand(plant::JointCommand* cmd) const noexcept {
  cmd->tau_ff.setZero();
  cmd->q_des = fallback_q_;
  cmd->qd_des.setZero();
  cmd->kp.setZero();
  cmd->kd = fallback_kd_;
}

void LandingController::FallbackCommand(plant::JointCommand* cmd) const noexcept {
  cmd->tau_ff.setZero();
  cmd->q_des = fallback_q_;
  cmd->qd_des.setZero();
  cmd->kp = fallback_kp_;
  cmd->kd = fallback_kd_;
}

bool LandingController::RunWbc(const plant::ControllerInput& in,
                               plant::JointCommand* cmd) noexcept {
  const plant::MultibodyState ms = MultibodyStateOf(in);
  wbc_out_ = wbc_.Compute(ms, stance_, wbc_cmd_);
  if (wbc_out_.status == WbcStatus::kInvalidInput ||
      wbc_out_.status == WbcStatus::kNumericalError) {
    ++wbc_failures_;
    ++wbc_failures_total_;
    ControllerEvent e;
    e.type = ControllerEventType::kWbcFailure;
    e.t = in.t;
    e.message = wbc_out_.message;
    Push(e);
    FallbackCommand(cmd);
    if (wbc_failures_ >= options_.max_wbc_failures) {
      SetPhase(in.t, LandingPhase::kFallback, "whole-body controller failed repeatedly");
    }
    return false;
  }
  if (wbc_out_.status == WbcStatus::kQpFailed) {
    // Defined safe action: the WBC's own output without the QP's corrections (the plan's forces
    // and the kinematic accelerations, wbc.h), reported as a fallback tick and counted like any
    // other WBC failure, so that repeated failures end in the fallback PD.
    ++wbc_failures_;
    ++wbc_failures_total_;
    ControllerEvent e;
    e.type = ControllerEventType::kWbcFailure;
    e.t = in.t;
    e.message = "QP failed: plan forces without QP corrections";
    Push(e);
    *cmd = wbc_out_.ToJointCommand();
    if (wbc_failures_ >= options_.max_wbc_failures) {
      SetPhase(in.t, LandingPhase::kFallback, "whole-body controller failed repeatedly");
      FallbackCommand(cmd);
    }
    return false;
  }
  wbc_failures_ = 0;
  *cmd = wbc_out_.ToJointCommand();
  return true;
}

bool LandingController::StanceCommand(const plant::ControllerInput& in,
                                      plant::JointCommand* cmd) noexcept {
  const LandingPlan& plan = active_.result.plan;
  const double tau = plan_t_touchdown_ + (in.t - t_touchdown_);
  if (tau >= plan.t.back()) {
    // Horizon over: stand. Start the height ramp from the plan's final height.
    SamplePlan(plan, plan.t.back(), &sample_);
    PlanSampleToWbcCommand(sample_, alignment_, &wbc_cmd_);
    t_final_ = in.t;
    final_z_start_ = wbc_cmd_.p_W.z();
    final_xy_ = wbc_cmd_.p_W;
    final_feet_xy_ = final_xy_.head<2>();
    final_yaw_ = WrapAngle(sample_.rpy.z() + alignment_.yaw);
    SetPhase(in.t, LandingPhase::kFinal, "plan horizon ended");
    return FinalCommand(in, cmd);
  }
  SamplePlan(plan, tau, &sample_);
  PlanSampleToWbcCommand(sample_, alignment_, &wbc_cmd_);
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    const int k = active_.result.first_contact_knot[leg];
    stance_[leg] = (k >= 0 && sample_.interval >= k) ||
                   (options_.stance_early_contact && leg_touched_[leg]);
  }
  ReacquireContacts(in);
  // stance_plan_over_feet: the plan's horizontal body path shifted by how far the measured
  // stance feet lie from the plan's feet for the same legs (their mean), so the body keeps
  // the plan's place relative to the feet it actually stands on.
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();
  if (options_.stance_plan_over_feet) {
    int n = 0;
    for (int leg = 0; leg < plant::kNumLegs; ++leg) {
      if (!stance_[leg]) continue;
      shift.head<2>() += (FootWorld(in, leg) - wbc_cmd_.p_W_foot[leg]).head<2>();
      ++n;
    }
    if (n > 0) shift /= n;
    wbc_cmd_.p_W += shift;
  }
  ReachTargets(in);
  if (options_.stance_mpc && options_.stance_mpc_during_plan &&
      MpcForces(in, [&](int n, const double* t_end) {
        for (int k = 0; k < n; ++k) {
          SamplePlan(plan, tau + t_end[k], &mpc_sample_);
          PlanSampleToWbcCommand(mpc_sample_, alignment_, &mpc_cmd_);
          StanceMpcState& r = mpc_ref_[k];
          r.R_WB = mpc_cmd_.R_WB;
          r.p_W = mpc_cmd_.p_W + shift;
          r.omega_W = mpc_cmd_.omega_W;
          r.v_W = mpc_cmd_.v_W;
          mpc_f_ref_[k] = mpc_cmd_.f_plan_W;
        }
      })) {
    return RunWbc(in, cmd);
  }
  if (options_.stance_force_feedback) {
    Eigen::Vector3d force, moment;
    TaskWrench(in, false, &force, &moment);
    std::array<Eigen::Vector3d, plant::kNumLegs> feet, df;
    for (int leg = 0; leg < plant::kNumLegs; ++leg) feet[leg] = FootWorld(in, leg);
    if (DistributeWrench(in.body.p_W, feet, stance_, force, moment, &df, 0.2, 1e-3, false)) {
      for (int leg = 0; leg < plant::kNumLegs; ++leg)
        if (stance_[leg]) wbc_cmd_.f_plan_W[leg] += df[leg];
    }
  }
  return RunWbc(in, cmd);
}

bool LandingController::FinalCommand(const plant::ControllerInput& in,
                                     plant::JointCommand* cmd) noexcept {
  int n = 0;
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    stance_[leg] = plan_free_ ? leg_touched_[leg]
                              : active_.result.first_contact_knot[leg] >= 0 ||
                                    (options_.stance_early_contact && leg_touched_[leg]);
    n += stance_[leg] ? 1 : 0;
  }
  if (n == 0) {
    stance_.fill(true);
    n = plant::kNumLegs;
  }
  ReacquireContacts(in);
  n = 0;
  for (int leg = 0; leg < plant::kNumLegs; ++leg) n += stance_[leg] ? 1 : 0;
  if (n > 0) {
    final_feet_xy_.setZero();
    for (int leg = 0; leg < plant::kNumLegs; ++leg)
      if (stance_[leg]) final_feet_xy_ += FootWorld(in, leg).head<2>() / n;
  }
  FinalTarget(in.t - t_final_, &wbc_cmd_.p_W, &wbc_cmd_.v_W, &wbc_cmd_.a_W);
  wbc_cmd_.SetOrientationRpy(Eigen::Vector3d(0.0, 0.0, final_yaw_));
  wbc_cmd_.omega_W.setZero();
  wbc_cmd_.omegadot_W.setZero();
  // f_plan: the forces that produce the body wrench the WBC's body tasks ask for (their PD on
  // the measured pose), distributed over the measured stance feet. An even split of m g (the
  // earlier choice) ignores where the COM is over the feet: its moment error then goes into
  // the QP, which (δ_fb weighted 10× cheaper than δ_f) absorbs it as floating-base
  // acceleration error instead of correcting the forces, and the body drifted in pitch.
  std::array<Eigen::Vector3d, plant::kNumLegs> feet;
  const Eigen::Matrix3d rz = plant::RotZ<double>(final_yaw_);
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    feet[leg] = FootWorld(in, leg);
    if (!stance_[leg]) {
      if (plan_free_) {
        // Reach for the ground under the hip: the crouch foot of a level body at the touchdown
        // yaw, on the ground estimate.
        Eigen::Vector3d p = in.body.p_W + rz * plant::FootPositionInBody<double>(
                                                   model_.legs, leg, airborne_goal_.segment<3>(3 * leg));
        p.z() = ground_z_;
        wbc_cmd_.p_W_foot[leg] = p;
      } else {
        wbc_cmd_.p_W_foot[leg] = feet[leg];
      }
      wbc_cmd_.v_W_foot[leg].setZero();
      wbc_cmd_.a_W_foot[leg].setZero();
    }
  }
  ReachTargets(in);
  if (options_.stance_mpc &&
      MpcForces(in, [&](int steps, const double* t_end) {
        const double fz = n > 0 ? mass_ * model_.gravity / n : 0.0;
        for (int k = 0; k < steps; ++k) {
          StanceMpcState& r = mpc_ref_[k];
          Eigen::Vector3d a;
          FinalTarget(in.t - t_final_ + t_end[k], &r.p_W, &r.v_W, &a);
          r.R_WB = wbc_cmd_.R_WB;
          r.omega_W.setZero();
          for (int leg = 0; leg < plant::kNumLegs; ++leg)
            mpc_f_ref_[k][leg] = Eigen::Vector3d(0.0, 0.0, stance_[leg] ? fz : 0.0);
        }
      })) {
    return RunWbc(in, cmd);
  }
  Eigen::Vector3d force, moment;
  TaskWrench(in, true, &force, &moment);
  if (!DistributeWrench(in.body.p_W, feet, stance_, force, moment, &wbc_cmd_.f_plan_W)) {
    const double fz = n > 0 ? mass_ * model_.gravity / n : 0.0;
    for (int leg = 0; leg < plant::kNumLegs; ++leg)
      wbc_cmd_.f_plan_W[leg] = Eigen::Vector3d(0.0, 0.0, stance_[leg] ? fz : 0.0);
  }
  return RunWbc(in, cmd);
}

void LandingController::FinalTarget(double t_rel, Eigen::Vector3d* p, Eigen::Vector3d* v,
                                    Eigen::Vector3d* a) const noexcept {
  if (t_rel < final_t_stop_) {
    // Plan-free landing: stopping the fall (final_t_stop_ > 0 only there).
    *a = -final_v0_ / final_t_stop_;
    *p = final_p0_ + t_rel * final_v0_ + 0.5 * t_rel * t_rel * *a;
    *v = final_v0_ + t_rel * *a;
    return;
  }
  const double z_goal = ground_z_ + options_.stand_height;
  const double ramp = options_.stand_ramp_time;
  const double t_ramp = t_rel - final_t_stop_;
  const double r = ramp > 0.0 ? std::clamp(t_ramp / ramp, 0.0, 1.0) : 1.0;
  const double rate = r < 1.0 && ramp > 0.0 ? 1.0 / ramp : 0.0;
  // Horizontal: where the phase started, or (stand_over_feet) moving in stand_shift_time, on a
  // smoothstep (zero velocity at both ends), to above the measured stance feet's centroid.
  Eigen::Vector2d xy = final_xy_.head<2>(), vxy = Eigen::Vector2d::Zero();
  if (options_.stand_over_feet) {
    const double ts = options_.stand_shift_time;
    const double u = ts > 0.0 ? std::clamp(t_ramp / ts, 0.0, 1.0) : 1.0;
    const Eigen::Vector2d d = final_feet_xy_ - final_xy_.head<2>();
    xy += (u * u * (3.0 - 2.0 * u)) * d;
    if (ts > 0.0) vxy = (6.0 * u * (1.0 - u) / ts) * d;
  }
  *p = Eigen::Vector3d(xy.x(), xy.y(), final_z_start_ + r * (z_goal - final_z_start_));
  *v = Eigen::Vector3d(vxy.x(), vxy.y(), rate * (z_goal - final_z_start_));
  a->setZero();
}

template <typename Fill>
bool LandingController::MpcForces(const plant::ControllerInput& in, Fill fill) noexcept {
  const bool impact = options_.mpc_impact_time > 0.0 && t_touchdown_ >= 0.0 &&
                      touchdown_sink_speed_ > options_.mpc_impact_min_speed &&
                      in.t - t_touchdown_ < options_.mpc_impact_time - 1e-9;
  const bool due = !mpc_valid_ || mpc_stance_ != stance_ || impact != mpc_impact_active_ ||
                   in.t - mpc_t_ >= options_.stance_mpc_period - 1e-9;
  if (due) {
    StanceMpc& mpc = impact ? mpc_impact_ : mpc_;
    mpc_impact_active_ = impact;
    fill(mpc.options().horizon_steps, mpc.StepEndTimes());
    StanceMpcState x0;
    x0.R_WB = in.body.R_WB;
    x0.p_W = in.body.p_W;
    x0.omega_W = in.body.R_WB * in.body.omega_B;
    x0.v_W = in.body.v_W;
    std::array<Eigen::Vector3d, plant::kNumLegs> feet;
    for (int leg = 0; leg < plant::kNumLegs; ++leg) feet[leg] = FootWorld(in, leg);
    ++mpc_solves_;
    const StanceMpcStatus st =
        mpc.Solve(x0, feet, stance_, mpc_ref_.data(), mpc_f_ref_.data(), &mpc_forces_);
    mpc_valid_ = st == StanceMpcStatus::kOk || st == StanceMpcStatus::kNoContact;
    mpc_t_ = in.t;
    mpc_stance_ = stance_;
    if (!mpc_valid_) {
      ++mpc_failures_;
      ControllerEvent e;
      e.type = ControllerEventType::kMpcFailure;
      e.t = in.t;
      e.message = st == StanceMpcStatus::kInvalidInput ? "stance MPC: non-finite input"
                                                       : "stance MPC: QP failed";
      Push(e);
      return false;
    }
  }
  for (int leg = 0; leg < plant::kNumLegs; ++leg)
    wbc_cmd_.f_plan_W[leg] = stance_[leg] ? mpc_forces_[leg] : Eigen::Vector3d::Zero();
  return true;
}

void LandingController::ReacquireContacts(const plant::ControllerInput& in) noexcept {
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    if (!options_.stance_reacquire || !stance_[leg]) {
      lifted_[leg] = false;
      continue;
    }
    const double h = FootWorld(in, leg).z() - ground_z_;
    const bool loaded = obs_force_[leg].z() > options_.touchdown_force_threshold;
    if (lifted_[leg]) {
      lifted_[leg] = !(h < 0.005 || loaded);
    } else {
      lifted_[leg] = h > options_.reacquire_height && !loaded;
    }
    if (lifted_[leg]) stance_[leg] = false;
  }
}

void LandingController::ReachTargets(const plant::ControllerInput& in) noexcept {
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    if (!lifted_[leg]) continue;
    // Straight down to 2 cm below the ground estimate, so that the swing task keeps pressing
    // until the contact is seen.
    const Eigen::Vector3d foot = FootWorld(in, leg);
    wbc_cmd_.p_W_foot[leg] = Eigen::Vector3d(foot.x(), foot.y(), ground_z_ - 0.02);
    wbc_cmd_.v_W_foot[leg].setZero();
    wbc_cmd_.a_W_foot[leg].setZero();
  }
}

void LandingController::TaskWrench(const plant::ControllerInput& in, bool with_feedforward,
                                   Eigen::Vector3d* force, Eigen::Vector3d* moment) const noexcept {
  const WbcTaskGains& gp = options_.wbc.body_position;
  const WbcTaskGains& gr = options_.wbc.body_orientation;
  Eigen::Vector3d a_des =
      gp.kp * (wbc_cmd_.p_W - in.body.p_W) + gp.kd * (wbc_cmd_.v_W - in.body.v_W);
  const Eigen::AngleAxisd err(wbc_cmd_.R_WB * in.body.R_WB.transpose());
  const Eigen::Vector3d omega_W = in.body.R_WB * in.body.omega_B;
  Eigen::Vector3d alpha_des =
      gr.kp * (err.angle() * err.axis()) + gr.kd * (wbc_cmd_.omega_W - omega_W);
  if (with_feedforward) {
    a_des += wbc_cmd_.a_W + Eigen::Vector3d(0.0, 0.0, model_.gravity);
    alpha_des += wbc_cmd_.omegadot_W;
  }
  *force = mass_ * a_des;
  *moment = in.body.R_WB * (srbm_inertia_B_ * (in.body.R_WB.transpose() * alpha_des));
}

bool LandingController::DesiredForces(
    std::array<Eigen::Vector3d, plant::kNumLegs>* f) const noexcept {
  const bool active = phase_ == LandingPhase::kStance || phase_ == LandingPhase::kFinal;
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    if (active && stance_[leg]) {
      (*f)[leg] = wbc_cmd_.f_plan_W[leg];
    } else {
      (*f)[leg].setZero();
    }
  }
  return active;
}

void LandingController::Sanitize(plant::JointCommand* cmd) const noexcept {
  cmd->tau_ff = cmd->tau_ff.cwiseMax(-tau_limit_).cwiseMin(tau_limit_);
  cmd->q_des = cmd->q_des.cwiseMax(q_lo_).cwiseMin(q_hi_);
  cmd->kp = cmd->kp.cwiseMax(0.0);
  cmd->kd = cmd->kd.cwiseMax(0.0);
}

plant::ControllerOutput LandingController::Tick(const plant::ControllerInput& in) noexcept {
  const Clock::time_point t0 = Clock::now();
  plant::ControllerOutput out;
  if (!reset_done_) {
    DampingCommand(&out.command);
    out.status = plant::ControllerStatus::kFault;
    out.message = "tick before reset";
    return out;
  }
  if (!std::isfinite(in.t) || !in.q.allFinite() || !in.qd.allFinite()) {
    if (!invalid_streak_) {
      ControllerEvent e;
      e.type = ControllerEventType::kInvalidEstimate;
      e.t = std::isfinite(in.t) ? in.t : t_prev_;
      e.message = "non-finite time or joint encoders: damping hold";
      Push(e);
    }
    invalid_streak_ = true;
    obs_cmd_valid_ = false;  // the observer restarts from the next valid sample
    ++faults_total_;
    DampingCommand(&out.command);
    out.status = plant::ControllerStatus::kFault;
    out.message = "non-finite time or joint encoders: damping hold";
    out.compute_time = std::chrono::duration<double>(Clock::now() - t0).count();
    return out;
  }
  const double t = in.t;
  const bool body_ok = BodyFinite(in.body);
  if (!body_ok && !invalid_streak_) {
    ControllerEvent e;
    e.type = ControllerEventType::kInvalidEstimate;
    e.t = t;
    e.message = "invalid body estimate (non-finite or not a rotation): fallback PD";
    Push(e);
  }
  invalid_streak_ = !body_ok;

  HandleRelease(t);
  ObserverUpdate(in);
  if (phase_ == LandingPhase::kAirborne) {
    if (planner_->Outstanding() &&
        t - planner_->OutstandingRequestTime() > options_.request_timeout) {
      ControllerEvent e;
      e.type = ControllerEventType::kPlanAbandoned;
      e.t = t;
      e.request_id = planner_->OutstandingId();
      e.t_request = planner_->OutstandingRequestTime();
      e.latency = t - e.t_request;
      e.message = "request timeout";
      Push(e);
      planner_->Abandon();
    }
    if (body_ok) MaybeRequest(in);
  }
  DetectTouchdown(in);  // after the first touchdown: per-leg events only

  plant::JointCommand& cmd = out.command;
  out.status = plant::ControllerStatus::kOk;
  switch (phase_) {
    case LandingPhase::kAirborne:
      AirborneCommand(in, &cmd);
      out.message = has_plan_ ? "airborne: plan touchdown pose" : "airborne: landing crouch";
      break;
    case LandingPhase::kStance:
      if (!body_ok) {
        FallbackCommand(&cmd);
        out.status = plant::ControllerStatus::kFallback;
        out.message = "stance: invalid body estimate, fallback PD";
      } else if (StanceCommand(in, &cmd)) {
        out.message = phase_ == LandingPhase::kFinal ? "final: stand" : "stance: tracking plan";
      } else {
        out.status = plant::ControllerStatus::kFallback;
        out.message = "stance: whole-body controller failed, fallback PD";
      }
      break;
    case LandingPhase::kFinal:
      if (!body_ok) {
        FallbackCommand(&cmd);
        out.status = plant::ControllerStatus::kFallback;
        out.message = "final: invalid body estimate, fallback PD";
      } else if (FinalCommand(in, &cmd)) {
        out.message = "final: stand";
      } else {
        out.status = plant::ControllerStatus::kFallback;
        out.message = "final: whole-body controller failed, fallback PD";
      }
      break;
    case LandingPhase::kFallback:
      FallbackCommand(&cmd);
      out.status = plant::ControllerStatus::kFallback;
      out.message = "fallback: PD landing pose";
      break;
  }
  const bool finite = cmd.tau_ff.allFinite() && cmd.q_des.allFinite() && cmd.qd_des.allFinite() &&
                      cmd.kp.allFinite() && cmd.kd.allFinite();
  if (!finite) {
    ControllerEvent e;
    e.type = ControllerEventType::kFault;
    e.t = t;
    e.message = "non-finite command replaced by the damping hold";
    Push(e);
    ++faults_total_;
    DampingCommand(&cmd);
    out.status = plant::ControllerStatus::kFault;
    out.message = "non-finite command replaced by the damping hold";
  }
  Sanitize(&cmd);
  ObserverCommand(in, cmd);
  last_qd_des_ = cmd.qd_des;
  t_prev_ = t;
  out.compute_time = std::chrono::duration<double>(Clock::now() - t0).count();
  return out;
}

}  // namespace landkit::solvers

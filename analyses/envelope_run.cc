#include "analyses/envelope_run.h"

#include "analyses/plan_latency.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <map>
#include <memory>

#include "analyses/closed_loop.h"
#include "analyses/drop_config.h"
#include "plant/leg_kinematics.h"
#include "plant/pd_controller.h"
#include "solvers/control/landing_controller.h"
#include "toolkit/common/csv_writer.h"
#include "toolkit/common/error.h"
#include "toolkit/sim/ode_world.h"

namespace landkit::analyses {
namespace {

constexpr const auto& kLegs = plant::kLegNames;  // fr, fl, hr, hl

double ProcessCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::string FlagsText(const sim::OutcomeFlags& f) {
  std::string s;
  auto add = [&](bool on, const char* name) {
    if (on) s += std::string(s.empty() ? "" : "|") + name;
  };
  add(f.diverged, "diverged");
  add(f.no_plan, "no_plan");
  add(f.tipped, "tipped");
  add(f.body_contact, "body_contact");
  add(f.knee_contact, "knee_contact");
  add(f.slipped, "slipped");
  add(f.not_settled, "not_settled");
  return s.empty() ? "none" : s;
}

double Median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

const std::vector<std::string>& EnvelopeColumns() {
  static const std::vector<std::string> cols = [] {
    std::vector<std::string> c = {"condition", "controller"};
    for (int k = 0; k < kNumEnvelopeAxes; ++k)
      c.push_back(EnvelopeAxisName(static_cast<EnvelopeAxis>(k)));
    c.insert(c.end(), {"latency_mode", "outcome", "flags", "peak_torque_ratio_abad",
                       "peak_torque_ratio_hip", "peak_torque_ratio_knee", "peak_grf_n",
                       "peak_total_grf_z_10ms_n", "min_body_height_m", "min_knee_height_m",
                       "min_trunk_clearance_m", "max_tilt_rad", "final_roll_rad",
                       "final_pitch_rad", "final_yaw_rad", "final_height_m", "settle_time_s"});
    for (const char* l : kLegs) c.push_back(std::string("td_true_") + l + "_s");
    for (const char* l : kLegs) c.push_back(std::string("td_detected_") + l + "_s");
    c.insert(c.end(), {"plans_requested", "plans_released", "plans_feasible", "plans_used",
                       "ticks_fallback", "solver_statuses", "first_ground_contact_s",
                       "td_false_in_flight", "max_goal_change_at_switch_rad",
                       "max_q_des_step_at_switch_rad", "solve_wall_median_s",
                       "solve_wall_max_s", "drop_cpu_s"});
    return c;
  }();
  return cols;
}

EnvelopeRow RunEnvelopeDrop(const plant::RobotModel& model, const SweepSpec& spec,
                            const EnvelopeCondition& c, DropControllerType controller_type,
                            const std::string& latency_mode_flag) {
  const double cpu0 = ProcessCpuSeconds();
  const DropScenario scenario = ConditionScenario(spec, c, controller_type);
  const sim::OdeWorldOptions world_options = DropWorldOptions(scenario);
  const ClosedLoopOptions loop = DropLoopOptions(scenario);

  std::unique_ptr<plant::Controller> controller;
  std::unique_ptr<ControllerProbe> probe;
  std::string latency_mode = "none";
  if (controller_type == DropControllerType::kPd) {
    controller = std::make_unique<plant::PdHoldController>(LoadPdLandingConfig(scenario.controller_config));
    probe = std::make_unique<SinglePhaseProbe>("pd_hold");
  } else {
    const solvers::LandingControllerConfig cfg = DropLandingConfig(scenario);
    const std::string mode = latency_mode_flag.empty() ? spec.latency_mode : latency_mode_flag;
    PlanLatencyOptions plan_latency = scenario.plan_latency;
    if (!mode.empty()) plan_latency.mode = ParsePlanLatencyMode(mode, "latency_mode");
    latency_mode = PlanLatencyModeName(plan_latency.mode);
    SimulatedLandingController landing = MakeSimulatedLandingController(model, cfg, plan_latency);
    probe = std::make_unique<LandingControllerProbe>(*landing.controller, landing.latency);
    controller = std::move(landing.controller);
  }
  sim::OdeWorld world(model, world_options);
  world.Reset(MakeInitialState(model, scenario));
  const ClosedLoopResult r = RunClosedLoop(model, world, *controller, probe.get(), loop);
  controller.reset();  // joins the landing controller's plan thread before the CPU reading

  const sim::OutcomeMetrics& m = r.outcome.metrics;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  double min_knee = std::numeric_limits<double>::infinity();
  for (const sim::RunSample& s : r.record.samples) {
    for (int leg = 0; leg < plant::kNumLegs; ++leg) {
      const Eigen::Vector3d q = s.q.segment<3>(3 * leg);
      const double z =
          s.body.p_W.z() + (s.body.R_WB * plant::KneePositionInBody<double>(model.legs, leg, q)).z();
      min_knee = std::min(min_knee, z);
    }
  }
  if (!std::isfinite(min_knee)) min_knee = nan;
  std::array<double, 4> td_detected{nan, nan, nan, nan};
  int requested = 0, released = 0, feasible = 0, used = 0;
  std::map<std::string, int> statuses;
  std::vector<double> solve_walls;
  for (const LoopEvent& e : r.events) {
    if (e.type == "plan_request") ++requested;
    if (e.type == "plan_released") {
      ++released;
      feasible += e.plan_ok == 1;
      used += e.plan_used == 1;
      ++statuses[e.status];
      if (std::isfinite(e.solve_wall_time)) solve_walls.push_back(e.solve_wall_time);
    }
    if (e.type == "touchdown_detected" && e.leg >= 0 && e.leg < 4 && std::isnan(td_detected[e.leg]))
      td_detected[e.leg] = e.t;
  }
  std::string status_text;
  for (const auto& [name, n] : statuses)
    status_text += (status_text.empty() ? "" : ";") + name + ":" + std::to_string(n);
  if (status_text.empty()) status_text = "none";

  std::string line;
  auto cell = [&](const std::string& v) {
    if (!line.empty()) line += ',';
    line += v;
  };
  auto num = [&](double v) { cell(common::FormatDouble(v)); };
  cell(std::to_string(c.index));
  cell(DropControllerName(controller_type));
  for (double v : c.value) num(v);
  cell(latency_mode);
  cell(sim::OutcomeName(r.outcome.outcome));
  cell(FlagsText(r.outcome.flags));
  for (int j = 0; j < 3; ++j) {
    double peak = 0.0;
    for (int leg = 0; leg < plant::kNumLegs; ++leg) peak = std::max(peak, m.peak_torque_ratio(3 * leg + j));
    num(peak);
  }
  num(*std::max_element(m.peak_grf.begin(), m.peak_grf.end()));
  num(m.peak_total_grf_z_10ms);
  num(m.min_body_height);
  num(min_knee);
  num(m.min_trunk_clearance);
  num(m.max_tilt);
  num(m.final_rpy.x());
  num(m.final_rpy.y());
  num(m.final_rpy.z());
  num(m.final_height);
  num(m.settle_time);
  for (double t : m.touchdown_time) num(t);
  for (double t : td_detected) num(t);
  for (int v : {requested, released, feasible, used, r.ticks_fallback}) cell(std::to_string(v));
  cell(status_text);
  // Touchdown detections in flight: before the first ground contact of any part (a detection
  // at the step of that contact saw it); the plan-switch figures of the landing controller.
  const double t_ground = FirstGroundContactTime(r);
  int false_in_flight = 0;
  for (double t : td_detected)
    false_in_flight += std::isfinite(t) && (!std::isfinite(t_ground) || t < t_ground - 1e-9);
  num(t_ground);
  cell(std::to_string(false_in_flight));
  if (controller_type == DropControllerType::kPd) {
    num(nan);
    num(nan);
  } else {
    num(AnalyzeTouchdownDetection(r.events).max_plan_switch_jump);
    num(MaxQDesStepAtPlanSwitch(r));
  }

  num(Median(solve_walls));
  num(solve_walls.empty() ? nan : *std::max_element(solve_walls.begin(), solve_walls.end()));
  num(ProcessCpuSeconds() - cpu0);

  EnvelopeRow row;
  row.condition = c.index;
  row.controller = controller_type;
  row.success = r.outcome.outcome == sim::OutcomeClass::kSuccess;
  row.outcome = sim::OutcomeName(r.outcome.outcome);
  row.line = std::move(line);
  return row;
}

nlohmann::json EnvelopeControllersJson(const SweepSpec& spec, std::uint64_t seed,
                                       const std::string& latency_mode_flag) {
  nlohmann::json out = nlohmann::json::object();
  const std::vector<EnvelopeCondition> conditions = ExpandConditions(spec, seed);
  if (conditions.empty()) return out;
  for (DropControllerType type : spec.controllers) {
    const DropScenario s = ConditionScenario(spec, conditions.front(), type);
    nlohmann::json j;
    if (type == DropControllerType::kPd) {
      const plant::PdHoldOptions pd = LoadPdLandingConfig(s.controller_config);
      j = {{"q_target", pd.q_target}, {"kp", pd.kp}, {"kd", pd.kd}};
    } else {
      j = LandingConfigToJson(DropLandingConfig(s));
      const std::string mode = latency_mode_flag.empty() ? spec.latency_mode : latency_mode_flag;
      PlanLatencyOptions latency = s.plan_latency;
      if (!mode.empty()) latency.mode = ParsePlanLatencyMode(mode, "latency_mode");
      j["latency_mode"] = PlanLatencyModeName(latency.mode);
      j["latency"] = latency.latency;
    }
    j["file"] = s.controller_config;
    out[DropControllerName(type)] = j;
  }
  return out;
}

std::vector<std::string> SplitEnvelopeLine(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char ch : line) {
    if (ch == ',') {
      out.push_back(cur);
      cur.clear();
    } else if (ch != '\r' && ch != '\n') {
      cur += ch;
    }
  }
  out.push_back(cur);
  return out;
}

}  // namespace landkit::analyses

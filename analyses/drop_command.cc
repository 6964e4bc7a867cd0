#include "analyses/drop_command.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include "analyses/commands.h"
#include "analyses/lcm_drop_log.h"
#include "analyses/solve_command.h"
#include "plant/leg_kinematics.h"
#include "plant/pd_controller.h"
#include "plant/robot_loader.h"
#include "plant/robot_model.h"
#include "solvers/control/landing_controller.h"
#include "toolkit/common/csv_writer.h"
#include "toolkit/report/gnuplot.h"
#include "toolkit/sim/ode_world.h"

namespace landkit::analyses {
namespace {

constexpr const char* kDefaultScenario = "data/scenarios/drop_default.yaml";
constexpr const char* kDefaultRobotDir = "data/robots/mini_cheetah";
constexpr const char* kDefaultPdConfig = "data/controllers/pd_landing.yaml";
constexpr const char* kDefaultLandingConfig = "data/controllers/landing.yaml";
using plant::kLegNames;  // fr, fl, hr, hl
constexpr const char* kAxis[3] = {"x", "y", "z"};
constexpr const char* kJoint[3] = {"abad", "hip", "knee"};

std::vector<std::string> TimeseriesColumns() {
  std::vector<std::string> c = {"t",  "px", "py",    "pz",  "roll", "pitch", "yaw",
                                "wx", "wy", "wz",    "vx",  "vy",   "vz"};
  auto per_joint = [&](const std::string& what) {
    for (const char* l : kLegNames)
      for (const char* j : kJoint) c.push_back(std::string(l) + "_" + what + j);
  };
  auto per_foot = [&](const std::string& what) {
    for (const char* l : kLegNames)
      for (const char* a : kAxis) c.push_back(std::string(l) + "_" + what + a);
  };
  per_joint("q_");
  per_joint("qd_");
  per_joint("q_des_");
  per_joint("tau_ff_");
  per_joint("tau_cmd_");
  per_joint("tau_");  // applied by the actuators
  per_foot("force_");
  per_foot("force_des_");
  per_foot("force_qp_");  // the WBC QP's contact forces (landing controller; NaN otherwise)
  for (const char* l : kLegNames) c.push_back(std::string(l) + "_contact");
  for (const char* l : kLegNames) c.push_back(std::string(l) + "_knee_contact");
  for (const char* l : kLegNames) c.push_back(std::string(l) + "_knee_z");  // knee joint centre, m
  c.insert(c.end(), {"knee_contact", "trunk_contact", "trunk_clearance", "ticked", "phase_id",
                     "phase", "status"});
  return c;
}

// Largest 10 ms moving average of f_z over the legs (or of the desired f_z), N.
double SmoothedPeakFz(const ClosedLoopResult& r, double dt) {
  const int w = std::max(1, static_cast<int>(std::lround(0.01 / dt)));
  double peak = 0.0;
  const auto& s = r.record.samples;
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    double sum = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i) {
      sum += s[i].foot_force_W[leg].z();
      if (i >= static_cast<std::size_t>(w)) sum -= s[i - w].foot_force_W[leg].z();
      peak = std::max(peak, sum / w);
    }
  }
  for (const StepLog& st : r.steps)
    for (int leg = 0; leg < plant::kNumLegs; ++leg)
      if (std::isfinite(st.f_des[leg].z())) peak = std::max(peak, st.f_des[leg].z());
  return peak;
}

std::string Num(double v) { return common::FormatDouble(v); }

double MedianOf(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The landing controller's plans of a run: the first answer and the re-plans (every later
// release), how their solves started, and what a plan switch did to the command.
struct PlanStats {
  int replans = 0;                  // releases after the first
  double replan_iterations_median = std::numeric_limits<double>::quiet_NaN();
  double replan_cpu_median = std::numeric_limits<double>::quiet_NaN();  // s
  double replan_cpu_max = std::numeric_limits<double>::quiet_NaN();     // s
  int first_iterations = -1;
  double first_cpu = std::numeric_limits<double>::quiet_NaN();          // s
  std::map<std::string, int> starts;  // start name -> releases (all)
  // Largest |Δq_des| of one joint between the tick that switched to a re-plan and the tick
  // before (the command itself, not the goal), and the largest such step of any airborne tick.
  double max_q_des_step_at_switch = 0.0;  // rad
  double max_q_des_step_airborne = 0.0;   // rad
};

PlanStats AnalyzePlans(const ClosedLoopResult& r) {
  PlanStats st;
  std::vector<double> it, cpu;
  bool first = true;
  for (const LoopEvent& e : r.events) {
    if (e.type != "plan_released") continue;
    if (!e.start.empty()) ++st.starts[e.start];
    if (first) {
      st.first_iterations = e.iterations;
      st.first_cpu = e.solve_cpu_time;
      first = false;
    } else {
      ++st.replans;
      it.push_back(e.iterations);
      if (std::isfinite(e.solve_cpu_time)) cpu.push_back(e.solve_cpu_time);
    }
  }
  st.replan_iterations_median = MedianOf(it);
  st.replan_cpu_median = MedianOf(cpu);
  if (!cpu.empty()) st.replan_cpu_max = *std::max_element(cpu.begin(), cpu.end());
  const QDesSteps steps = CommandedQDesSteps(r);
  st.max_q_des_step_at_switch = steps.at_switch;
  st.max_q_des_step_airborne = steps.airborne;
  return st;
}

void RenderPlots(const plant::RobotModel& model, const DropScenario& scenario,
                 const ClosedLoopResult& r, const sim::OutcomeOptions& outcome_options,
                 common::RunContext& ctx) {
  report::GnuplotOptions go;
  go.width = 1400;
  go.height = 900;
  report::GnuplotRenderer gp(go);
  const double dt = r.record.samples.size() > 1
                        ? r.record.samples[1].t - r.record.samples[0].t
                        : scenario.time_step;
  const double grf_max =
      1.5 * std::max(SmoothedPeakFz(r, dt), model.TotalMass() * model.gravity);
  std::string title = scenario.description + " (" + DropControllerName(scenario.controller) +
                      "): " + sim::OutcomeName(r.outcome.outcome);
  for (char& ch : title)
    if (ch == '\'' || ch == '\n') ch = ' ';
  const std::string common_vars = "data = 'timeseries.csv'\ntitle_text = '" + title + "'\n";
  struct Plot {
    const char* name;
    std::string vars;
  };
  const Plot plots[] = {
      {"body", "nominal_height = " + Num(outcome_options.nominal_height) +
                   "\ntip_angle = " + Num(outcome_options.tip_angle) + "\n"},
      {"grf", "has_desired = " + std::string(r.has_desired_forces ? "1" : "0") +
                  "\ngrf_ymin = " + Num(-0.3 * grf_max) + "\ngrf_ymax = " + Num(grf_max) + "\n"},
      {"torques", "tau_lim_abad = " + Num(model.joint_types[0].torque_limit) +
                      "\ntau_lim_hip = " + Num(model.joint_types[1].torque_limit) +
                      "\ntau_lim_knee = " + Num(model.joint_types[2].torque_limit) + "\n"},
  };
  for (const Plot& p : plots) {
    RenderPlotTemplate(ctx, gp, std::string("reports/drop_") + p.name + ".gp",
                       std::string(p.name) + ".png", common_vars + p.vars);
  }
}

nlohmann::json Vec3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// NaN/inf are not JSON numbers: written as null.
nlohmann::json Finite(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

nlohmann::json ScenarioToJson(const DropScenario& s) {
  return {{"description", s.description},
          {"height", s.height},
          {"rpy", Vec3(s.rpy)},
          {"omega_B", Vec3(s.omega_B)},
          {"v_W", Vec3(s.v_W)},
          {"joint_angles", s.joint_angles},
          {"friction", s.friction},
          {"time_step", s.time_step},
          {"controller", DropControllerName(s.controller)},
          {"control_rate", s.control_rate},
          {"controller_config", s.controller_config},
          {"latency_mode", PlanLatencyModeName(s.plan_latency.mode)},
          {"latency", s.plan_latency.latency},
          {"duration", s.duration},
          {"settle_deadline", Finite(s.settle_deadline)},
          {"estimate_error",
           {{"level", s.estimate_error.level},
            {"rpy_bias", Vec3(s.estimate_error.rpy_bias)},
            {"omega_bias", Vec3(s.estimate_error.omega_bias)},
            {"v_bias", Vec3(s.estimate_error.v_bias)},
            {"rpy_noise", s.estimate_error.rpy_noise},
            {"omega_noise", s.estimate_error.omega_noise},
            {"v_noise", s.estimate_error.v_noise},
            {"freeze_airborne", s.estimate_error.freeze_airborne},
            {"seed", s.estimate_error.seed}}}};
}

}  // namespace

DropCommandOptions::DropCommandOptions() {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  height = roll = pitch = yaw = wx = wy = wz = vx = vy = vz = friction = duration = latency = nan;
  estimate_error_level = nan;
}

DropScenario ResolveDropScenario(const DropCommandOptions& o) {
  const std::string path = o.scenario_path.empty()
                               ? ResolveDefaultDataPath(kDefaultScenario).string()
                               : o.scenario_path;
  DropScenario s = LoadDropScenario(path);
  auto set = [](double flag, double& slot) {
    if (!std::isnan(flag)) slot = flag;
  };
  set(o.height, s.height);
  set(o.roll, s.rpy.x());
  set(o.pitch, s.rpy.y());
  set(o.yaw, s.rpy.z());
  set(o.wx, s.omega_B.x());
  set(o.wy, s.omega_B.y());
  set(o.wz, s.omega_B.z());
  set(o.vx, s.v_W.x());
  set(o.vy, s.v_W.y());
  set(o.vz, s.v_W.z());
  set(o.friction, s.friction);
  set(o.duration, s.duration);
  if (!o.latency_mode.empty())
    s.plan_latency.mode = ParsePlanLatencyMode(o.latency_mode, "--latency-mode");
  set(o.latency, s.plan_latency.latency);
  if (!o.controller.empty()) {
    s.controller = ParseDropController(o.controller, "--controller");
    if (o.common.config_path.empty()) s.controller_config.clear();
  }
  if (!o.common.config_path.empty()) s.controller_config = o.common.config_path;
  if (!std::isnan(o.estimate_error_level) || o.estimate_freeze || o.estimate_seed >= 0) {
    EstimateErrorOptions& e = s.estimate_error;
    const bool empty_model = e.rpy_bias.isZero(0.0) && e.omega_bias.isZero(0.0) &&
                             e.v_bias.isZero(0.0) && e.rpy_noise == 0.0 &&
                             e.omega_noise == 0.0 && e.v_noise == 0.0;
    if (empty_model) {  // no estimate_error block in the scenario: the reference model
      const EstimateErrorOptions given = e;
      e = EstimateErrorOptions::Reference();
      e.level = given.level;
      e.freeze_airborne = given.freeze_airborne;
      e.seed = given.seed;
    }
    if (!std::isnan(o.estimate_error_level)) e.level = o.estimate_error_level;
    if (o.estimate_freeze) e.freeze_airborne = true;
    if (o.estimate_seed >= 0) e.seed = static_cast<std::uint64_t>(o.estimate_seed);
  }
  if (s.controller_config.empty()) {
    s.controller_config =
        ResolveDefaultDataPath(s.controller == DropControllerType::kPd ? kDefaultPdConfig
                                                                       : kDefaultLandingConfig)
            .string();
  }
  s.Validate(path + " with the command-line overrides");
  return s;
}

void WriteTimeseriesCsv(const std::filesystem::path& path, const plant::RobotModel& model,
                        const ClosedLoopResult& r) {
  const std::vector<std::string> cols = TimeseriesColumns();
  common::CsvWriter csv(path, cols, common::CsvKind::kTimeSeries);
  std::vector<common::CsvCell> row;
  row.reserve(cols.size());
  for (std::size_t i = 0; i < r.record.samples.size(); ++i) {
    const sim::RunSample& s = r.record.samples[i];
    const StepLog& st = r.steps[i];
    row.clear();
    auto d = [&](double v) { row.emplace_back(v); };
    auto v3 = [&](const Eigen::Vector3d& v) {
      d(v.x());
      d(v.y());
      d(v.z());
    };
    auto j12 = [&](const plant::JointVector& v) {
      for (int k = 0; k < plant::kNumJoints; ++k) d(v(k));
    };
    d(s.t);
    v3(s.body.p_W);
    v3(s.body.rpy);
    v3(s.body.omega_B);
    v3(s.body.v_W);
    j12(s.q);
    j12(s.qd);
    j12(st.q_des);
    j12(st.tau_ff);
    j12(st.tau_cmd);
    j12(s.tau_applied);
    for (int leg = 0; leg < plant::kNumLegs; ++leg) v3(s.foot_force_W[leg]);
    for (int leg = 0; leg < plant::kNumLegs; ++leg) v3(st.f_des[leg]);
    for (int leg = 0; leg < plant::kNumLegs; ++leg) v3(st.f_qp[leg]);
    int knees = 0;
    for (int leg = 0; leg < plant::kNumLegs; ++leg) {
      row.emplace_back(std::int64_t{s.foot_contact[leg] ? 1 : 0});
      knees += s.knee_contact[leg] ? 1 : 0;
    }
    for (int leg = 0; leg < plant::kNumLegs; ++leg)
      row.emplace_back(std::int64_t{s.knee_contact[leg] ? 1 : 0});
    for (int leg = 0; leg < plant::kNumLegs; ++leg) {
      const Eigen::Vector3d q = s.q.segment<3>(3 * leg);
      d(s.body.p_W.z() +
        (s.body.R_WB * plant::KneePositionInBody<double>(model.legs, leg, q)).z());
    }
    row.emplace_back(std::int64_t{knees});
    row.emplace_back(std::int64_t{s.trunk_contact ? 1 : 0});
    d(s.trunk_clearance);
    row.emplace_back(std::int64_t{st.ticked ? 1 : 0});
    row.emplace_back(std::int64_t{st.phase});
    row.emplace_back(st.phase >= 0 && st.phase < static_cast<int>(r.phase_names.size())
                         ? r.phase_names[st.phase]
                         : std::string("unknown"));
    row.emplace_back(std::string(plant::ControllerStatusName(st.status)));
    csv.WriteRow(row);
  }
  csv.Close();
}

void WriteEventsCsv(const std::filesystem::path& path, const ClosedLoopResult& r) {
  common::CsvWriter csv(path,
                        {"t", "type", "source", "leg", "request_id", "t_request", "latency",
                         "solve_wall_time", "solve_cpu_time", "joint_jump", "status", "iterations",
                         "plan_ok", "plan_used", "start", "warm_iterations",
                         "from", "to", "message"},
                        common::CsvKind::kTable);
  for (const LoopEvent& e : r.events) {
    csv.WriteRow(std::vector<common::CsvCell>{
        e.t, e.type, e.source, std::int64_t{e.leg}, std::int64_t{e.request_id}, e.t_request,
        e.latency, e.solve_wall_time, e.solve_cpu_time, e.joint_jump, e.status, std::int64_t{e.iterations},
        std::int64_t{e.plan_ok}, std::int64_t{e.plan_used}, e.start,
        std::int64_t{e.warm_iterations}, e.from, e.to, e.message});
  }
  csv.Close();
}

nlohmann::json OutcomeToJson(const plant::RobotModel& model, const sim::Outcome& o) {
  const sim::OutcomeMetrics& m = o.metrics;
  nlohmann::json peak_ratio = nlohmann::json::object();
  nlohmann::json peak_grf = nlohmann::json::object();
  nlohmann::json td = nlohmann::json::object();
  nlohmann::json slip = nlohmann::json::object();
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    for (int j = 0; j < 3; ++j)
      peak_ratio[std::string(kLegNames[leg]) + "_" + kJoint[j]] = m.peak_torque_ratio(3 * leg + j);
    peak_grf[kLegNames[leg]] = m.peak_grf[leg];
    td[kLegNames[leg]] = Finite(m.touchdown_time[leg]);
    slip[kLegNames[leg]] = m.max_slip[leg];
  }
  const sim::OutcomeFlags& f = o.flags;
  return {{"class", sim::OutcomeName(o.outcome)},
          {"message", o.message},
          {"flags",
           {{"diverged", f.diverged},
            {"no_plan", f.no_plan},
            {"tipped", f.tipped},
            {"body_contact", f.body_contact},
            {"knee_contact", f.knee_contact},
            {"slipped", f.slipped},
            {"not_settled", f.not_settled}}},
          {"metrics",
           {{"duration_s", m.duration},
            {"peak_torque_over_limit", peak_ratio},
            {"torque_limits_nm",
             {model.joint_types[0].torque_limit, model.joint_types[1].torque_limit,
              model.joint_types[2].torque_limit}},
            {"peak_grf_n", peak_grf},
            {"peak_total_grf_z_n", m.peak_total_grf_z},
            {"peak_total_grf_z_10ms_n", m.peak_total_grf_z_10ms},
            {"min_body_height_m", m.min_body_height},
            {"min_trunk_clearance_m", m.min_trunk_clearance},
            {"max_penetration_m", m.max_penetration},
            {"max_tilt_rad", m.max_tilt},
            {"touchdown_time_s", td},
            {"max_slip_m", slip},
            {"settle_time_s", Finite(m.settle_time)},
            {"joint_stop_loaded", m.joint_stop_loaded},
            {"final_rpy_rad", Vec3(m.final_rpy)},
            {"final_height_m", m.final_height}}}};
}

int RunDropCommand(const DropCommandOptions& opt, const CliSession& session) {
  common::RunContext ctx = MakeRunContext("drop", opt.common, session);
  const DropScenario scenario = ResolveDropScenario(opt);
  if (opt.latency_mode.size() || !std::isnan(opt.latency) || opt.inject_failure_after != -2) {
    if (scenario.controller != DropControllerType::kLanding) {
      throw common::ConfigError("--latency-mode/--latency/--inject-failure-after", "controller",
                                "apply to --controller landing only");
    }
  }

  const std::filesystem::path robot_dir = opt.robot_dir.empty()
                                              ? ResolveDefaultDataPath(kDefaultRobotDir)
                                              : std::filesystem::path(opt.robot_dir);
  const plant::RobotModel model = plant::LoadRobotModel(robot_dir.string());

  const sim::OdeWorldOptions world_options = DropWorldOptions(scenario);
  const ClosedLoopOptions loop = DropLoopOptions(scenario);

  std::unique_ptr<plant::Controller> controller;
  std::unique_ptr<ControllerProbe> probe;
  nlohmann::json controller_json;
  if (scenario.controller == DropControllerType::kPd) {
    const plant::PdHoldOptions pd = LoadPdLandingConfig(scenario.controller_config);
    controller = std::make_unique<plant::PdHoldController>(pd);
    probe = std::make_unique<SinglePhaseProbe>("pd_hold");
    controller_json = {{"type", "pd"},
                       {"file", scenario.controller_config},
                       {"q_target", pd.q_target},
                       {"kp", pd.kp},
                       {"kd", pd.kd}};
  } else {
    // Debian's MUMPS uses OpenMP; on a small machine its threads compete with the simulation
    // and the solver thread (measured: half the time in the kernel). One thread unless the
    // user chose otherwise; recorded in the manifest.
    ::setenv("OMP_NUM_THREADS", "1", 0);
    const solvers::LandingControllerConfig cfg =
        DropLandingConfig(scenario, opt.inject_failure_after);
    // The plan latency is the simulation's (plan_latency.h): the real Ipopt worker inside a
    // channel that releases its answers in simulated time.
    SimulatedLandingController landing =
        MakeSimulatedLandingController(model, cfg, scenario.plan_latency);
    probe = std::make_unique<LandingControllerProbe>(*landing.controller, landing.latency);
    controller = std::move(landing.controller);
    // Every option in effect (the file's, with the scenario's rate and the command line's
    // failure injection applied), so that a manifest reproduces the run on its own.
    controller_json = LandingConfigToJson(cfg);
    controller_json["type"] = "landing";
    controller_json["file"] = scenario.controller_config;
    controller_json["latency_mode"] = PlanLatencyModeName(scenario.plan_latency.mode);
    controller_json["latency"] = scenario.plan_latency.latency;
    controller_json["omp_num_threads"] = OmpNumThreadsText();
  }

  sim::OdeWorld world(model, world_options);
  world.Reset(MakeInitialState(model, scenario));
  ctx.EnsureOutDir();
  const double t_setup = ctx.ElapsedSeconds();
  // --lcm-log: record every tick (what the controller saw and commanded) around the controller.
  std::unique_ptr<TickRecorder> recorder;
  if (!opt.lcm_log.empty()) {
    CheckLcmLogWritable(opt.lcm_log);
    recorder = std::make_unique<TickRecorder>(
        *controller, static_cast<std::size_t>(loop.duration / scenario.time_step) / loop.control_divider + 2);
  }
  plant::Controller& ticked = recorder ? static_cast<plant::Controller&>(*recorder) : *controller;
  const ClosedLoopResult r = RunClosedLoop(model, world, ticked, probe.get(), loop);
  ctx.AddTiming("setup", t_setup);
  ctx.AddTiming("loop", r.loop_wall_time);

  WriteTimeseriesCsv(ctx.OutputPath("timeseries.csv"), model, r);
  WriteEventsCsv(ctx.OutputPath("events.csv"), r);
  nlohmann::json outcome = OutcomeToJson(model, r.outcome);
  outcome["phases"] = r.phase_names;
  outcome["loop"] = {{"ticks", r.ticks},
                     {"ticks_fallback", r.ticks_fallback},
                     {"ticks_fault", r.ticks_fault},
                     {"control_rate_hz", scenario.control_rate},
                     {"world_rate_hz", 1.0 / scenario.time_step},
                     {"simulated_s", r.record.samples.empty() ? 0.0 : r.record.samples.back().t},
                     {"loop_wall_time_s", r.loop_wall_time},
                     {"tick_wall_time_s", r.tick_wall_time},
                     {"max_tick_wall_time_s", r.max_tick_wall_time},
                     {"plan_wait_wall_time_s", r.plan_wait_wall_time},
                     {"non_finite_torque_steps", r.non_finite_torque_steps},
                     {"real_time_factor", r.RealTimeFactor()}};
  const TouchdownDetectionStats td = AnalyzeTouchdownDetection(r.events);
  if (scenario.controller == DropControllerType::kLanding) {
    nlohmann::json per_leg = nlohmann::json::object();
    for (int leg = 0; leg < plant::kNumLegs; ++leg)
      per_leg[kLegNames[leg]] = {{"world_contact_s", Finite(td.t_contact[leg])},
                            {"detected_s", Finite(td.t_detected[leg])},
                            {"delay_s", Finite(td.delay[leg])}};
    outcome["touchdown_detection"] = {{"legs", per_leg},
                                      {"false_detections", td.false_detections},
                                      {"missed", td.missed},
                                      {"max_plan_switch_jump_rad", td.max_plan_switch_jump}};
    const PlanStats ps = AnalyzePlans(r);
    outcome["plans"] = {{"first_iterations", ps.first_iterations},
                        {"first_solve_cpu_s", Finite(ps.first_cpu)},
                        {"replans", ps.replans},
                        {"replan_iterations_median", Finite(ps.replan_iterations_median)},
                        {"replan_solve_cpu_median_s", Finite(ps.replan_cpu_median)},
                        {"replan_solve_cpu_max_s", Finite(ps.replan_cpu_max)},
                        {"starts", ps.starts},
                        {"max_plan_switch_goal_jump_rad", td.max_plan_switch_jump},
                        {"max_q_des_step_at_switch_rad", ps.max_q_des_step_at_switch},
                        {"max_q_des_step_airborne_rad", ps.max_q_des_step_airborne}};
  }
  {
    std::ofstream out(ctx.OutputPath("outcome.json"));
    out << outcome.dump(2) << "\n";
    if (!out) throw common::ConfigError("outcome.json", "write", "I/O error");
  }
  if (opt.plots) RenderPlots(model, scenario, r, loop.outcome, ctx);

  const nlohmann::json config = {{"scenario_file", opt.scenario_path.empty()
                                                       ? ResolveDefaultDataPath(kDefaultScenario).string()
                                                       : opt.scenario_path},
                                 {"scenario", ScenarioToJson(scenario)},
                                 {"robot_dir", robot_dir.string()},
                                 {"controller", controller_json},
                                 {"world",
                                  {{"engine", "ode"},
                                   {"time_step", world_options.time_step},
                                   {"friction", world_options.friction},
                                   {"contact_erp", world_options.contact_erp},
                                   {"contact_cfm", world_options.contact_cfm},
                                   {"rotor_inertia", world_options.rotor_inertia},
                                   {"joint_friction", world_options.joint_friction}}},
                                 {"control_divider", loop.control_divider}};
  ctx.manifest().results = {{"outcome", sim::OutcomeName(r.outcome.outcome)},
                            {"real_time_factor", r.RealTimeFactor()},
                            {"ticks", r.ticks}};
  ctx.WriteManifestFile(config);

  char line[256];
  std::printf("outcome %s\n  %s\n", sim::OutcomeName(r.outcome.outcome),
              r.outcome.message.c_str());
  std::snprintf(line, sizeof(line),
                "  real-time factor %.1fx (%.3f s simulated in %.3f s wall, %d ticks at %.0f Hz)",
                r.RealTimeFactor(), r.record.samples.empty() ? 0.0 : r.record.samples.back().t,
                r.loop_wall_time, r.ticks, scenario.control_rate);
  std::cout << line << "\n";
  if (scenario.controller == DropControllerType::kLanding) {
    int requests = 0, released = 0, ok = 0, used = 0;
    std::string phases = r.phase_names.empty() ? "" : r.phase_names[0];
    double t_detect = -1.0;
    for (const LoopEvent& e : r.events) {
      requests += e.type == "plan_request";
      released += e.type == "plan_released";
      ok += e.type == "plan_released" && e.plan_ok == 1;
      used += e.type == "plan_released" && e.plan_used == 1;
      if (e.type == "phase_change" && e.from != e.to) phases += " -> " + e.to;
      if (e.type == "touchdown_detected" && t_detect < 0.0) t_detect = e.t;
    }
    std::snprintf(line, sizeof(line),
                  "  plans: %d requested, %d released, %d feasible, %d used; touchdown detected "
                  "at %.3f s; phases %s",
                  requests, released, ok, used, t_detect, phases.c_str());
    std::cout << line << "\n";
    double worst_delay = 0.0;
    for (double d : td.delay)
      if (std::isfinite(d)) worst_delay = std::max(worst_delay, d);
    std::snprintf(line, sizeof(line),
                  "  touchdown detection: %d false (in the air), %d missed, max delay %.1f ms; "
                  "largest joint-goal change at a plan switch %.3f rad",
                  td.false_detections, td.missed, 1e3 * worst_delay, td.max_plan_switch_jump);
    std::cout << line << "\n";
    const PlanStats ps = AnalyzePlans(r);
    std::string starts;
    for (const auto& [name, n] : ps.starts)
      starts += (starts.empty() ? "" : ", ") + name + " " + std::to_string(n);
    std::snprintf(line, sizeof(line),
                  "  first plan %d iterations, %.3f s CPU; %d re-plans: median %.1f iterations, "
                  "%.3f s CPU (max %.3f s); starts: %s",
                  ps.first_iterations, ps.first_cpu, ps.replans, ps.replan_iterations_median,
                  ps.replan_cpu_median, ps.replan_cpu_max, starts.empty() ? "none" : starts.c_str());
    std::cout << line << "\n";
    std::snprintf(line, sizeof(line),
                  "  commanded q_des step at a plan switch: max %.4f rad (any airborne tick: "
                  "%.4f rad)",
                  ps.max_q_des_step_at_switch, ps.max_q_des_step_airborne);
    std::cout << line << "\n";
  }
  std::cout << "  wrote " << ctx.out_dir().string() << "\n";
  if (recorder) {
    const std::size_t events = WriteDropLcmLog(opt.lcm_log, model, *recorder, r, loop.control_divider);
    std::cout << "  wrote LCM log " << opt.lcm_log << " (" << events << " events)\n";
  }
  return common::kExitOk;
}

void RegisterDropCommand(CLI::App& app, CliSession& session) {
  auto opt = std::make_shared<DropCommandOptions>();
  CLI::App* sub = app.add_subcommand(
      "drop", "Drop the Mini Cheetah in the ODE world under a controller; classify the landing.");
  AddCommonOptions(*sub, opt->common);
  auto finite = CLI::Validator(
      [](std::string& s) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        return std::isfinite(v) ? std::string() : "must be a finite number";
      },
      "FINITE");
  sub->add_option("--scenario", opt->scenario_path,
                  "drop scenario YAML (default data/scenarios/drop_default.yaml)");
  sub->add_option("--height", opt->height, "lowest foot above the ground at release, m")
      ->check(finite);
  sub->add_option("--roll", opt->roll, "initial roll, rad")->check(finite);
  sub->add_option("--pitch", opt->pitch, "initial pitch (ZYX, + = nose down), rad")->check(finite);
  sub->add_option("--yaw", opt->yaw, "initial yaw, rad")->check(finite);
  sub->add_option("--wx", opt->wx, "initial body angular velocity x, rad/s")->check(finite);
  sub->add_option("--wy", opt->wy, "initial body angular velocity y, rad/s")->check(finite);
  sub->add_option("--wz", opt->wz, "initial body angular velocity z, rad/s")->check(finite);
  sub->add_option("--vx", opt->vx, "initial velocity x (world), m/s")->check(finite);
  sub->add_option("--vy", opt->vy, "initial velocity y (world), m/s")->check(finite);
  sub->add_option("--vz", opt->vz, "initial velocity z (world, < 0 down), m/s")->check(finite);
  sub->add_option("--friction", opt->friction, "ground friction coefficient (> 0)")
      ->check(finite);
  sub->add_option("--controller", opt->controller, "landing | pd (default: the scenario's)");
  sub->add_option("--duration", opt->duration, "simulated time, s")->check(finite);
  sub->add_option("--latency-mode", opt->latency_mode,
                  "landing: plan latency in simulated time: fixed | solve_cpu (each plan "
                  "after its solve's CPU time) | measured (wall time)");
  sub->add_option("--latency", opt->latency, "landing: fixed plan latency, s")
      ->check(finite);
  sub->add_option("--inject-failure-after", opt->inject_failure_after,
                  "landing (test hook): plan requests from this index on fail; -1 never");
  sub->add_option("--estimate-error", opt->estimate_error_level,
                  "state-estimate error level (scale of the bias/noise model), >= 0")
      ->check(finite);
  sub->add_flag("--estimate-freeze", opt->estimate_freeze,
                "controller sees the release estimate until the first foot contact");
  sub->add_option("--estimate-seed", opt->estimate_seed, "seed of the estimate noise, >= 0");
  sub->add_option("--robot", opt->robot_dir, "robot directory (URDF + robot.yaml)");
  sub->add_flag("!--no-plots", opt->plots, "skip the PNG plots");
  sub->add_option("--lcm-log", opt->lcm_log,
                  "also write the run as a Mini Cheetah LCM log (500 Hz: leg_control_data, "
                  "leg_control_command, state_estimator)");
  sub->callback([opt, &session]() { session.exit_code = RunDropCommand(*opt, session); });
}

}  // namespace landkit::analyses

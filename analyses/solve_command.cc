#include "analyses/solve_command.h"

#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>

#include "analyses/commands.h"
#include "plant/robot_loader.h"
#include "plant/robot_model.h"
#include "plant/srbm_params.h"
#include "solvers/planning/warmstart/network_warm_start.h"
#include "toolkit/common/csv_writer.h"
#include "toolkit/common/yaml_config.h"
#include "toolkit/report/gnuplot.h"

namespace landkit::analyses {
namespace {

constexpr const char* kDefaultRobotDir = "data/robots/mini_cheetah";
constexpr const char* kDefaultNlpConfig = "data/nlp/default.yaml";
using plant::kLegNames;  // fr, fl, hr, hl
constexpr const char* kAxis[3] = {"x", "y", "z"};
constexpr const char* kJoint[3] = {"abad", "hip", "knee"};
constexpr const char* kState[12] = {"px", "py", "pz", "roll", "pitch", "yaw",
                                    "wx", "wy", "wz", "vx", "vy", "vz"};

nlohmann::json Vec3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

std::vector<std::string> KnotColumns() {
  std::vector<std::string> cols = {"t"};
  for (const char* s : kState) cols.push_back(s);
  for (int l = 0; l < 4; ++l)
    for (int a = 0; a < 3; ++a) cols.push_back(std::string(kLegNames[l]) + "_foot_" + kAxis[a]);
  for (int l = 0; l < 4; ++l)
    for (int a = 0; a < 3; ++a) cols.push_back(std::string(kLegNames[l]) + "_force_" + kAxis[a]);
  for (int l = 0; l < 4; ++l)
    for (int j = 0; j < 3; ++j) cols.push_back(std::string(kLegNames[l]) + "_q_" + kJoint[j]);
  for (int l = 0; l < 4; ++l)
    for (int j = 0; j < 3; ++j) cols.push_back(std::string(kLegNames[l]) + "_tau_" + kJoint[j]);
  cols.push_back("force_z_total");
  return cols;
}

}  // namespace

SolveCommandOptions::SolveCommandOptions() {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  roll = pitch = yaw = wx = wy = wz = vx = vy = vz = nan;
}

Scenario LoadScenario(const std::string& path) {
  common::YamlReader r = common::YamlReader::FromFile(path);
  Scenario s;
  s.description = r.String("description");
  common::YamlReader c = r.Child("condition");
  s.condition.rpy = c.Vector3("rpy");
  s.condition.omega_B = c.Vector3("omega_B");
  s.condition.v_W = c.Vector3("v_W");
  s.start = r.StringOr("start", "");
  r.Finish();
  if (!s.start.empty()) {
    try {
      solvers::ParseStartKind(s.start);
    } catch (const common::ConfigError&) {
      throw common::ConfigError(path, "start", "expected cold, two_stage or warm, got '" +
                                                   s.start + "'");
    }
  }
  try {
    solvers::ValidateCondition(s.condition);
  } catch (const common::ConfigError& e) {
    throw common::ConfigError(path, "condition", e.what());
  }
  return s;
}

solvers::LandingNlpOptions ResolveNlpOptions(const std::string& config_path,
                                             const std::string& box_params_path,
                                             const std::string& transcription,
                                             std::string* source) {
  solvers::LandingNlpOptions o;
  std::string src;
  if (!config_path.empty()) {
    o = solvers::LoadLandingNlpOptions(config_path);
    src = config_path;
  } else {
    const std::filesystem::path def = ResolveDefaultDataPath(kDefaultNlpConfig);
    std::error_code ec;
    if (std::filesystem::is_regular_file(def, ec)) {
      o = solvers::LoadLandingNlpOptions(def.string());
      src = def.string();
    } else {
      src = "built-in defaults (" + std::string(kDefaultNlpConfig) + " not found)";
    }
  }
  if (!box_params_path.empty()) {
    o.box = solvers::LoadBoxParams(box_params_path);
    src += " + box " + box_params_path;
  }
  if (!transcription.empty()) o.transcription = solvers::ParseTranscription(transcription);
  o.Validate();
  if (source) *source = src;
  return o;
}

nlohmann::json ConditionToJson(const solvers::FallCondition& c) {
  return {{"rpy", Vec3(c.rpy)}, {"omega_B", Vec3(c.omega_B)}, {"v_W", Vec3(c.v_W)}};
}

nlohmann::json NlpOptionsToJson(const solvers::LandingNlpOptions& o) {
  return {{"dt", o.dt},
          {"transcription", solvers::TranscriptionName(o.transcription)},
          {"kinematics", o.kinematics},
          {"scale_forces", o.scale_forces},
          {"complementarity_eps", o.complementarity_eps},
          {"no_slip_eps", o.no_slip_eps},
          {"mu", o.mu},
          {"pyramid_factor", o.pyramid_factor},
          {"l_max", o.l_max},
          {"l_td", o.l_td},
          {"fk_tolerance", o.fk_tolerance},
          {"z_min", o.z_min},
          {"pitch_max", o.pitch_max},
          {"terminal_z_min", o.terminal_z_min},
          {"terminal_roll_pitch_max", o.terminal_roll_pitch_max},
          {"terminal_omega_max", o.terminal_omega_max},
          {"z_ref", o.z_ref},
          {"weights",
           {{"z", o.weight_z},
            {"roll_pitch", o.weight_roll_pitch},
            {"omega", o.weight_omega},
            {"velocity", o.weight_velocity},
            {"omega_running", o.weight_omega_running},
            {"force_rate", o.weight_force_rate},
            {"foot", o.weight_foot},
            {"force_effort", o.weight_force_effort},
            {"joint", o.weight_joint},
            {"load_share", o.weight_load_share}}},
          {"force_effort_fz_share", o.force_effort_fz_share},
          {"objective", solvers::ObjectiveName(o.objective)},
          {"foot_slope_front", o.foot_slope_front},
          {"foot_slope_hind", o.foot_slope_hind},
          {"initial_feet", solvers::InitialFeetName(o.initial_feet)},
          {"heading_frame", o.heading_frame},
          {"free_initial_feet", o.free_initial_feet},
          {"stage1_complementarity_eps", o.stage1_complementarity_eps},
          {"knee_constraint", o.knee_constraint},
          {"knee_min_height", o.knee_min_height},
          {"box",
           {{"b_max_x", o.box.b_max_x},
            {"b_max_y", o.box.b_max_y},
            {"v_max", o.box.v_max},
            {"velocity_adaptive", o.box.velocity_adaptive},
            {"x_half", o.box.x_half},
            {"y_outboard", o.box.y_outboard},
            {"y_inboard", o.box.y_inboard},
            {"z_min", o.box.z_min},
            {"z_max", o.box.z_max}}}};
}

nlohmann::json IpoptOptionsToJson(const solvers::IpoptOptions& o) {
  return {{"tol", o.tol},
          {"acceptable_tol", o.acceptable_tol},
          {"acceptable_iter", o.acceptable_iter},
          {"constr_viol_tol", o.constr_viol_tol},
          {"wall_time_budget", o.wall_time_budget},
          {"budget_on_cpu_time", o.budget_on_cpu_time},
          {"max_iter", o.max_iter},
          {"mu_strategy", o.mu_adaptive ? "adaptive" : "monotone"},
          {"mu_init", o.mu_init},
          {"linear_solver", o.linear_solver},
          {"nlp_solver", o.nlp_solver},
          {"nlp_scaling", "gradient-based"},
          {"nlp_scaling_max_gradient", o.nlp_scaling_max_gradient},
          {"print_level", o.print_level},
          {"derivative_test", o.derivative_test},
          {"option_file_name", ""},  // IpoptSolver never reads an ipopt.opt
          {"extra", o.extra}};
}

nlohmann::json SolveResultToJson(const solvers::LandingSolveResult& r) {
  nlohmann::json j;
  j["status"] = solvers::SolveStatusName(r.status);
  j["message"] = r.message;
  j["ok"] = r.Ok();
  j["start"] = solvers::StartKindName(r.start);
  j["iterations"] = r.iterations;
  j["solve_time_s"] = r.solve_time;
  j["wall_time_s"] = r.wall_time;
  j["time_linear_solver_s"] = r.time_linear_solver;
  j["time_function_evals_s"] = r.time_function_evals;
  j["cost"] = r.stages.empty() ? 0.0 : r.stages.back().cost;
  j["max_violation_nlp"] = r.stages.empty() ? 0.0 : r.stages.back().max_violation;
  j["ik_out_of_reach"] = r.ik_out_of_reach;
  nlohmann::json stages = nlohmann::json::array();
  for (const solvers::SolveResult& s : r.stages) {
    stages.push_back({{"status", solvers::SolveStatusName(s.status)},
                      {"message", s.message},
                      {"iterations", s.iterations},
                      {"wall_time_s", s.wall_time},
                      {"time_linear_solver_s", s.time_linear_solver},
                      {"time_function_evals_s", s.time_function_evals},
                      {"time_jacobian_s", s.time_jacobian},
                      {"time_hessian_s", s.time_hessian},
                      {"hessian_evals", s.num_hessian_evals},
                      {"jacobian_evals", s.num_jacobian_evals},
                      {"cost", s.cost},
                      {"max_violation", s.max_violation},
                      {"reoptimized", s.reoptimized}});
  }
  j["stages"] = stages;
  nlohmann::json fam_nlp = nlohmann::json::object();
  for (size_t f = 0; f < r.nlp_family_violation.size(); ++f)
    fam_nlp[solvers::NlpFamilyName(static_cast<int>(f))] = r.nlp_family_violation[f];
  j["max_violation_per_family_nlp"] = fam_nlp;
  const solvers::PlanCheck& c = r.check;
  nlohmann::json fam = nlohmann::json::object();
  for (const solvers::FamilyViolation& f : c.families) {
    fam[f.name] = {{"max_violation", f.max_violation},
                   {"worst_knot", f.worst_knot},
                   {"worst_leg", f.worst_leg}};
  }
  nlohmann::json contact = nlohmann::json::object();
  for (int l = 0; l < 4; ++l) {
    contact[kLegNames[l]] = {{"knot", c.first_contact_knot[l]}, {"time_s", c.first_contact_time[l]}};
  }
  j["check"] = {{"ok", c.ok},
                {"message", c.message},
                {"max_violation", c.max_violation},
                {"max_violation_per_family", fam},
                {"min_foot_height", c.min_foot_height},
                {"min_knee_height", c.min_knee_height},
                {"below_ground", c.below_ground},
                {"restep", c.restep},
                {"max_interval_position_error", c.max_interval_position_error},
                {"max_interval_orientation_error", c.max_interval_orientation_error},
                {"worst_orientation_interval", c.worst_orientation_interval},
                {"open_loop_position_error", c.open_loop_position_error},
                {"open_loop_orientation_error", c.open_loop_orientation_error},
                {"peak_total_normal_force", c.peak_total_normal_force},
                {"peak_omega", c.peak_omega}};
  j["first_contact"] = contact;
  return j;
}

void WriteKnotsCsv(const std::filesystem::path& path, const solvers::LandingPlan& plan) {
  const std::vector<std::string> cols = KnotColumns();
  common::CsvWriter csv(path, cols, common::CsvKind::kTimeSeries);
  const int n = static_cast<int>(plan.x.cols());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> row(cols.size());
  for (int k = 0; k < n; ++k) {
    size_t i = 0;
    row[i++] = plan.t[k];
    for (int s = 0; s < 12; ++s) row[i++] = plan.x(s, k);
    const bool has = k < plan.c.cols();
    double fz = 0.0;
    for (const auto* m : {&plan.c, &plan.f, &plan.q, &plan.tau}) {
      for (int e = 0; e < 12; ++e) row[i++] = (has && k < m->cols()) ? (*m)(e, k) : nan;
    }
    for (int l = 0; l < 4; ++l) fz += has ? plan.f(3 * l + 2, k) : nan;
    row[i++] = fz;
    csv.WriteRow(row);
  }
  csv.Close();
}

solvers::LandingPlan ReadKnotsCsv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw common::ConfigError(path.string(), "file", "cannot open");
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  {
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) header.push_back(cell);
  }
  if (header != KnotColumns()) {
    throw common::ConfigError(path.string(), "header",
                              "not a knots.csv written by `landkit solve`");
  }
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<double> v;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) v.push_back(std::strtod(cell.c_str(), nullptr));
    if (v.size() != header.size()) {
      throw common::ConfigError(path.string(), "row " + std::to_string(rows.size() + 2),
                                "wrong number of cells");
    }
    rows.push_back(std::move(v));
  }
  const int n = static_cast<int>(rows.size());
  if (n < 2) throw common::ConfigError(path.string(), "rows", "need at least 2 knots");
  solvers::LandingPlan p;
  p.t.resize(n);
  p.x.resize(12, n);
  p.c.resize(12, n - 1);
  p.f.resize(12, n - 1);
  p.q.resize(12, n - 1);
  p.tau.resize(12, n - 1);
  for (int k = 0; k < n; ++k) {
    p.t[k] = rows[k][0];
    for (int s = 0; s < 12; ++s) p.x(s, k) = rows[k][1 + s];
    if (k == n - 1) break;
    for (int e = 0; e < 12; ++e) {
      p.c(e, k) = rows[k][13 + e];
      p.f(e, k) = rows[k][25 + e];
      p.q(e, k) = rows[k][37 + e];
      p.tau(e, k) = rows[k][49 + e];
    }
  }
  return p;
}

void WriteMultipliersCsv(const std::filesystem::path& path, const std::vector<double>& lambda,
                         const std::vector<double>& z_l, const std::vector<double>& z_u) {
  common::CsvWriter csv(path, {"index", "lambda", "z_l", "z_u"});
  const size_t rows = std::max(lambda.size(), z_l.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (size_t i = 0; i < rows; ++i) {
    csv.WriteRow({static_cast<double>(i), i < lambda.size() ? lambda[i] : nan,
                  i < z_l.size() ? z_l[i] : nan, i < z_u.size() ? z_u[i] : nan});
  }
  csv.Close();
}

void ReadMultipliersCsv(const std::filesystem::path& path, int n, int m,
                        solvers::LandingWarmStart& warm) {
  std::ifstream in(path);
  if (!in) throw common::ConfigError(path.string(), "file", "cannot open");
  std::string line;
  std::getline(in, line);
  if (line != "index,lambda,z_l,z_u")
    throw common::ConfigError(path.string(), "header", "not a multipliers.csv of `landkit solve`");
  warm.lambda.clear();
  warm.z_l.clear();
  warm.z_u.clear();
  int row = 0;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::string cell;
    double v[4];
    int c = 0;
    while (c < 4 && std::getline(ss, cell, ',')) {
      char* end = nullptr;
      v[c] = std::strtod(cell.c_str(), &end);
      if (end == cell.c_str()) c = 99;  // not a number
      ++c;
    }
    if (c != 4 || static_cast<int>(v[0]) != row || !std::isfinite(v[0]))
      throw common::ConfigError(path.string(), "row " + std::to_string(row + 2),
                                "expected index,lambda,z_l,z_u numbers in order");
    auto need = [&](bool finite, const char* what) {
      if (!finite)
        throw common::ConfigError(path.string(), "row " + std::to_string(row + 2),
                                  std::string(what) + " must be finite");
    };
    if (row < m) {
      need(std::isfinite(v[1]), "lambda");
      warm.lambda.push_back(v[1]);
    }
    if (row < n) {
      need(std::isfinite(v[2]) && std::isfinite(v[3]), "z_l and z_u");
      warm.z_l.push_back(v[2]);
      warm.z_u.push_back(v[3]);
    }
    ++row;
  }
  if (row != std::max(n, m))
    throw common::ConfigError(path.string(), "rows",
                              "expected " + std::to_string(std::max(n, m)) +
                                  " rows (multipliers of a different NLP?)");
}

int RunSolveCommand(const SolveCommandOptions& opt, const CliSession& session) {
  common::RunContext ctx = MakeRunContext("solve", opt.common, session);

  // Condition: scenario, then single-value flag overrides.
  solvers::FallCondition cond;
  std::string start_name = opt.start;
  bool start_from_scenario = false;
  if (!opt.scenario_path.empty()) {
    const Scenario s = LoadScenario(opt.scenario_path);
    cond = s.condition;
    if (!s.start.empty()) {
      start_name = s.start;
      start_from_scenario = true;
    }
  }
  auto set = [](double flag, double& slot) {
    if (!std::isnan(flag)) slot = flag;
  };
  // NaN cannot be told apart from "not given", so an explicit nan on the command line is
  // caught by CLI11's check on the option (see the registration).
  set(opt.roll, cond.rpy.x());
  set(opt.pitch, cond.rpy.y());
  set(opt.yaw, cond.rpy.z());
  set(opt.wx, cond.omega_B.x());
  set(opt.wy, cond.omega_B.y());
  set(opt.wz, cond.omega_B.z());
  set(opt.vx, cond.v_W.x());
  set(opt.vy, cond.v_W.y());
  set(opt.vz, cond.v_W.z());
  solvers::ValidateCondition(cond);
  if (!opt.warm_from.empty() && !start_from_scenario) start_name = "warm";
  // nn: a primal warm start from the warm-start network's prediction (--network).
  const bool network_start = start_name == "nn";
  const solvers::StartKind start =
      network_start ? solvers::StartKind::kWarm : solvers::ParseStartKind(start_name);
  if (start == solvers::StartKind::kWarm && !network_start && opt.warm_from.empty()) {
    throw common::ConfigError("--start", "warm", "needs --warm-from <knots.csv of a solve>");
  }

  std::string nlp_source;
  solvers::LandingNlpOptions nlp_options =
      ResolveNlpOptions(opt.common.config_path, opt.box_params_path, opt.transcription,
                        &nlp_source);
  if (!opt.objective.empty()) nlp_options.objective = solvers::ParseObjective(opt.objective);
  solvers::IpoptOptions ipopt = solvers::LandingIpoptDefaults();
  ipopt.wall_time_budget = opt.budget;
  ipopt.print_level = opt.print_level;
  ipopt.linear_solver = opt.linear_solver;
  ipopt.nlp_solver = opt.nlp_solver;
  ipopt.Validate();

  std::filesystem::path robot_dir =
      opt.robot_dir.empty() ? ResolveDefaultDataPath(kDefaultRobotDir) : std::filesystem::path(opt.robot_dir);
  const plant::RobotModel model = plant::LoadRobotModel(robot_dir.string());
  const plant::SrbmParams srbm = plant::MakeSrbmParams(model);

  ctx.EnsureOutDir();
  const double t_setup = ctx.ElapsedSeconds();
  solvers::LandingSolver solver(model, srbm, nlp_options, ipopt);
  solvers::LandingWarmStart warm;
  std::string warm_multipliers;  // path of the multipliers used, empty if primal only
  std::string network_path;
  if (network_start) {
    network_path = opt.network.empty() ? ResolveDefaultDataPath(kDefaultWarmStartNetwork).string()
                                       : opt.network;
    const solvers::NetworkWarmStart net(network_path, nlp_options);
    for (const std::string& d : net.FormulationDifferences()) {
      std::cerr << "landkit solve: warning: the network was trained with another " << d
                << "; its prediction is still used as the start\n";
    }
    warm = net.MakeWarmStart(cond);
  } else if (start == solvers::StartKind::kWarm) {
    warm.plan = ReadKnotsCsv(opt.warm_from);
    // multipliers.csv beside the knots (written by every solve) makes it a primal-dual start.
    const std::filesystem::path mult =
        std::filesystem::path(opt.warm_from).parent_path() / "multipliers.csv";
    if (!opt.warm_primal_only && std::filesystem::exists(mult)) {
      const solvers::NlpSizes sz = solver.FullNlp().Sizes();
      ReadMultipliersCsv(mult, sz.n, sz.m, warm);
      warm_multipliers = mult.string();
    }
  }
  const solvers::LandingSolveResult r =
      solver.Solve(cond, start, start == solvers::StartKind::kWarm ? &warm : nullptr);
  ctx.AddTiming("setup", t_setup);
  ctx.AddTiming("solve", r.wall_time);

  const std::filesystem::path knots = ctx.OutputPath("knots.csv");
  WriteKnotsCsv(knots, r.plan);
  WriteMultipliersCsv(ctx.OutputPath("multipliers.csv"), r.lambda, r.z_l, r.z_u);

  nlohmann::json summary = SolveResultToJson(r);
  summary["condition"] = ConditionToJson(cond);
  {
    std::ofstream out(ctx.OutputPath("summary.json"));
    out << summary.dump(2) << "\n";
    if (!out) throw common::ConfigError("summary.json", "write", "I/O error");
  }

  // Plots.
  report::GnuplotRenderer gp;
  auto plot = [&](const std::string& name, report::TimePlotSpec spec) {
    const report::PlotResult pr = gp.PlotTimeSeries(knots, ctx.OutputPath(name + ".png"), spec);
    if (pr.status == report::PlotStatus::kRendered) ctx.manifest().outputs.push_back(name + ".gp");
    if (pr.status == report::PlotStatus::kFailed) {
      std::cerr << "landkit solve: warning: plot " << name << " failed: " << pr.message << "\n";
    }
  };
  {
    report::TimePlotSpec s;
    s.title = "Ground reaction force (normal) per leg";
    s.y_label = "f_z [N]";
    for (const char* l : kLegNames) s.y_columns.push_back(std::string(l) + "_force_z");
    plot("grf", s);
  }
  {
    report::TimePlotSpec s;
    s.title = "Body (COM) height";
    s.y_label = "z [m]";
    s.y_columns = {"pz"};
    s.limits = {{nlp_options.terminal_z_min, "terminal z min", false},
                {nlp_options.z_ref, "z ref", false}};
    plot("body_height", s);
  }
  {
    report::TimePlotSpec s;
    s.title = "Body roll and pitch (ZYX)";
    s.y_label = "angle [rad]";
    s.y_columns = {"roll", "pitch"};
    s.limits = {{nlp_options.terminal_roll_pitch_max, "terminal bound", true}};
    plot("pitch_roll", s);
  }
  {
    report::TimePlotSpec s;
    s.title = "Foot heights";
    s.y_label = "c_z [m]";
    for (const char* l : kLegNames) s.y_columns.push_back(std::string(l) + "_foot_z");
    plot("foot_heights", s);
  }
  {
    report::TimePlotSpec s;
    s.title = "Joint torques (limits dashed)";
    s.y_label = "tau [N m]";
    for (const char* l : kLegNames)
      for (const char* j : kJoint) s.y_columns.push_back(std::string(l) + "_tau_" + j);
    for (int j = 0; j < 3; ++j) {
      s.limits.push_back({model.joint_types[j].torque_limit,
                          std::string(kJoint[j]) + " limit", true});
    }
    plot("joint_torques", s);
  }

  nlohmann::json config = {{"condition", ConditionToJson(cond)},
                           {"start", solvers::StartKindName(start)},
                           {"warm_from", opt.warm_from},
                           {"network", network_path},
                           {"warm_multipliers", warm_multipliers},
                           {"scenario", opt.scenario_path},
                           {"robot_dir", robot_dir.string()},
                           {"nlp_source", nlp_source},
                           {"nlp", NlpOptionsToJson(nlp_options)},
                           {"ipopt", IpoptOptionsToJson(ipopt)}};
  ctx.manifest().results = {{"status", solvers::SolveStatusName(r.status)},
                            {"ok", r.Ok()},
                            {"iterations", r.iterations},
                            {"solve_time_s", r.solve_time}};
  ctx.WriteManifestFile(config);

  // Short summary on stdout.
  char line[256];
  std::snprintf(line, sizeof(line), "status %s (%s), %d iterations, %.3f s solve",
                solvers::SolveStatusName(r.status), r.check.ok ? "checker ok" : "checker FAILED",
                r.iterations, r.solve_time);
  std::cout << line << "\n";
  std::cout << "  " << r.message << "\n";
  if (!r.check.ok) std::cout << "  checker: " << r.check.message << "\n";
  std::cout << "  first contact knot FR FL HR HL: " << r.check.first_contact_knot[0] << " "
            << r.check.first_contact_knot[1] << " " << r.check.first_contact_knot[2] << " "
            << r.check.first_contact_knot[3] << "\n";
  std::snprintf(line, sizeof(line),
                "  max violation %.3g, max interval orientation error %.3g rad, position %.3g m",
                r.check.max_violation, r.check.max_interval_orientation_error,
                r.check.max_interval_position_error);
  std::cout << line << "\n  wrote " << ctx.out_dir().string() << "\n";
  return r.Ok() ? common::kExitOk : common::kExitCheckFailed;
}

void RegisterSolveCommand(CLI::App& app, CliSession& session) {
  auto opt = std::make_shared<SolveCommandOptions>();
  CLI::App* sub = app.add_subcommand(
      "solve", "Solve the landing trajectory optimization for one falling condition.");
  AddCommonOptions(*sub, opt->common);
  auto finite = CLI::Validator(
      [](std::string& s) -> std::string {
        const double v = std::strtod(s.c_str(), nullptr);
        return std::isfinite(v) ? std::string() : "must be a finite number";
      },
      "FINITE");
  sub->add_option("--roll", opt->roll, "initial roll, rad")->check(finite);
  sub->add_option("--pitch", opt->pitch, "initial pitch (ZYX, + = nose down), rad")->check(finite);
  sub->add_option("--yaw", opt->yaw, "initial yaw, rad")->check(finite);
  sub->add_option("--wx", opt->wx, "body angular velocity x, rad/s")->check(finite);
  sub->add_option("--wy", opt->wy, "body angular velocity y, rad/s")->check(finite);
  sub->add_option("--wz", opt->wz, "body angular velocity z, rad/s")->check(finite);
  sub->add_option("--vx", opt->vx, "COM velocity x (world), m/s")->check(finite);
  sub->add_option("--vy", opt->vy, "COM velocity y (world), m/s")->check(finite);
  sub->add_option("--vz", opt->vz, "COM velocity z (world, < 0 falling), m/s; default -3")
      ->check(finite);
  sub->add_option("--start", opt->start,
                  "cold | two_stage | warm | nn (primal start from the warm-start network)")
      ->capture_default_str();
  sub->add_option("--network", opt->network,
                  "weights file of --start nn (default data/warmstart/warmstart.mlp)");
  sub->add_option("--warm-from", opt->warm_from,
                  "knots.csv of an earlier solve (implies warm; its multipliers.csv, if beside "
                  "it, makes the start primal-dual)");
  sub->add_flag("--warm-primal-only", opt->warm_primal_only,
                "ignore the multipliers.csv beside --warm-from");
  sub->add_option("--objective", opt->objective,
                  "regularized | terminal (default: the config's)");
  sub->add_option("--scenario", opt->scenario_path, "scenario YAML (data/scenarios/)");
  sub->add_option("--box-params", opt->box_params_path, "kinematic-box parameters YAML");
  sub->add_option("--transcription", opt->transcription,
                  "forward_euler | trapezoidal | ... (default: the config's)");
  sub->add_option("--budget", opt->budget, "wall-clock budget of the whole solve, s")
      ->capture_default_str();
  sub->add_option("--print-level", opt->print_level, "Ipopt console output 0..12");
  sub->add_option("--linear-solver", opt->linear_solver,
                  "structured (stage-wise KKT factorization, the default) | mumps (the reference)")
      ->capture_default_str();
  sub->add_option("--nlp-solver", opt->nlp_solver,
                  "ipopt (Ipopt 3.11, the default and reference) | ipm (landkit's own "
                  "interior-point method, solvers/planning/ipm/)")
      ->capture_default_str();
  sub->add_option("--robot", opt->robot_dir, "robot directory (URDF + robot.yaml)");
  sub->callback([opt, &session]() { session.exit_code = RunSolveCommand(*opt, session); });
}

}  // namespace landkit::analyses

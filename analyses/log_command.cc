#include "analyses/log_command.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "analyses/commands.h"
#include "analyses/solve_command.h"
#include "plant/robot_loader.h"
#include "plant/robot_model.h"
#include "toolkit/common/csv_writer.h"
#include "toolkit/common/solve_status.h"
#include "toolkit/fit/box_fit.h"
#include "toolkit/logs/csv_export.h"
#include "toolkit/logs/mini_cheetah_log.h"
#include "toolkit/logs/report_json.h"
#include "toolkit/report/gnuplot.h"

namespace landkit::analyses {

// The analysis options as the manifest records them (member names as keys).
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(LogAnalysisOptions, qd_threshold, accel_threshold, arm_time,
                                   force_threshold, saturation_fraction, settle_speed,
                                   settle_rate, settle_hold, final_window, plan_contact_force)

namespace {

constexpr const char* kDefaultRobotDir = "data/robots/mini_cheetah";
using plant::kLegNames;  // fr, fl, hr, hl
constexpr const char* kJoint[3] = {"abad", "hip", "knee"};
constexpr const char* kAxis[3] = {"x", "y", "z"};

nlohmann::json Finite(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }
nlohmann::json Vec3(const Eigen::Vector3d& v) { return {Finite(v.x()), Finite(v.y()), Finite(v.z())}; }

// Reads a log; prints the reader's warning (defects, other channels) on stderr.
logs::MiniCheetahLog ReadLog(const std::string& command, const std::string& path) {
  logs::MiniCheetahLog log = logs::ReadMiniCheetahLog(path);
  const std::string w = log.report.Warning();
  if (!w.empty()) std::cerr << "landkit " << command << ": warning: " << path << ": " << w << "\n";
  return log;
}

plant::RobotModel LoadModel(const LogCommandOptions& o) {
  const std::filesystem::path dir = o.robot_dir.empty() ? ResolveDefaultDataPath(kDefaultRobotDir)
                                                        : std::filesystem::path(o.robot_dir);
  return plant::LoadRobotModel(dir.string());
}

void WriteLandingCsv(const std::filesystem::path& path, const LandingAnalysis& a) {
  std::vector<std::string> cols = {"t", "pz_est", "height_above_feet", "roll", "pitch", "yaw",
                                   "vx", "vy", "vz", "wx", "wy", "wz"};
  for (const char* l : kLegNames)
    for (const char* ax : kAxis) cols.push_back(std::string(l) + "_grf_" + ax);
  cols.push_back("grf_z_total");
  for (const char* l : kLegNames) cols.push_back(std::string(l) + "_touched");
  for (const char* l : kLegNames)
    for (const char* j : kJoint) cols.push_back(std::string("tau_est_") + l + "_" + j);
  for (const char* l : kLegNames)
    for (const char* j : kJoint) cols.push_back(std::string("qd_error_") + l + "_" + j);
  common::CsvWriter w(path, cols, common::CsvKind::kTimeSeries);
  const LogSeries& s = a.series;
  std::vector<double> row;
  for (std::size_t i = 0; i < s.size(); ++i) {
    row.clear();
    row.push_back(s.t[i]);
    row.push_back(s.p_W[i].z());
    row.push_back(s.height_above_feet[i]);
    for (int k = 0; k < 3; ++k) row.push_back(s.rpy[i](k));
    for (int k = 0; k < 3; ++k) row.push_back(s.v_W[i](k));
    for (int k = 0; k < 3; ++k) row.push_back(s.omega_B[i](k));
    double fz = 0.0;
    for (int leg = 0; leg < plant::kNumLegs; ++leg) {
      const Eigen::Vector3d& f = s.grf_W[i][static_cast<std::size_t>(leg)];
      for (int k = 0; k < 3; ++k) row.push_back(f(k));
      if (std::isfinite(f.z())) fz += f.z();
    }
    row.push_back(fz);
    for (int leg = 0; leg < plant::kNumLegs; ++leg) {
      const std::size_t l = static_cast<std::size_t>(leg);
      const bool te = std::isfinite(a.touchdown_encoder[l]) && s.t[i] >= a.touchdown_encoder[l];
      const bool tt = std::isfinite(a.touchdown_torque[l]) && s.t[i] >= a.touchdown_torque[l];
      row.push_back(te || tt ? 1.0 : 0.0);
    }
    for (int j = 0; j < plant::kNumJoints; ++j) row.push_back(s.tau_est[i](j));
    for (int j = 0; j < plant::kNumJoints; ++j) row.push_back(s.qd_error[i](j));
    w.WriteRow(row);
  }
  w.Close();
}

void WriteJointsCsv(const std::filesystem::path& path, const LandingAnalysis& a) {
  common::CsvWriter w(path, {"joint", "leg", "type", "peak_torque", "torque_limit",
                             "peak_over_limit", "time_saturated"});
  for (int j = 0; j < plant::kNumJoints; ++j) {
    const JointTorqueStats& js = a.joints[static_cast<std::size_t>(j)];
    w.WriteRow(std::vector<common::CsvCell>{std::int64_t{j}, std::string(kLegNames[j / 3]),
                                            std::string(kJoint[j % 3]), js.peak, js.limit,
                                            js.peak / js.limit, js.time_saturated});
  }
  w.Close();
}

void WritePlanCsv(const std::filesystem::path& path, const PlanTracking& p) {
  common::CsvWriter w(path, {"t", "z_des", "z", "vx_des", "vx", "vy_des", "vy", "vz_des", "vz",
                             "roll_des", "roll", "pitch_des", "pitch", "fz_des", "fz"},
                      common::CsvKind::kTimeSeries);
  double last = -std::numeric_limits<double>::infinity();
  for (const auto& r : p.rows) {
    if (!(r[0] > last)) continue;  // two knots mapped onto one log sample time
    last = r[0];
    w.WriteRow(std::span<const double>(r.data(), r.size()));
  }
  w.Close();
}

nlohmann::json AnalysisToJson(const LandingAnalysis& a) {
  nlohmann::json td_e = nlohmann::json::object(), td_t = nlohmann::json::object(),
                 grf = nlohmann::json::object(), joints = nlohmann::json::object();
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    const std::size_t l = static_cast<std::size_t>(leg);
    td_e[kLegNames[leg]] = Finite(a.touchdown_encoder[l]);
    td_t[kLegNames[leg]] = Finite(a.touchdown_torque[l]);
    grf[kLegNames[leg]] = a.peak_grf[l];
  }
  for (int j = 0; j < plant::kNumJoints; ++j) {
    const JointTorqueStats& js = a.joints[static_cast<std::size_t>(j)];
    joints[std::string(kLegNames[j / 3]) + "_" + kJoint[j % 3]] = {
        {"peak_nm", js.peak}, {"limit_nm", js.limit}, {"peak_over_limit", js.peak / js.limit},
        {"time_saturated_s", js.time_saturated}};
  }
  const FallingCondition& f = a.fall;
  nlohmann::json j = {
      {"duration_s", a.duration},
      {"has_commands", a.has_commands},
      {"touchdown_s", Finite(a.touchdown)},
      {"first_leg", a.first_leg >= 0 ? nlohmann::json(kLegNames[a.first_leg]) : nlohmann::json()},
      {"touchdown_encoder_s", td_e},
      {"touchdown_torque_s", td_t},
      {"falling_condition",
       {{"t_s", Finite(f.t)},
        {"p_w_m", Vec3(f.p_W)},
        {"rpy_rad", Vec3(f.rpy)},
        {"v_w_mps", Vec3(f.v_W)},
        {"v_b_mps", Vec3(f.v_B)},
        {"omega_b_radps", Vec3(f.omega_B)},
        {"height_above_feet_m", Finite(f.height_above_feet)},
        {"estimate_frozen", f.estimate_frozen}}},
      {"joints", joints},
      {"peak_grf_n", grf},
      {"peak_total_grf_z_n", a.peak_total_grf_z},
      {"min_height_above_feet_m", Finite(a.min_height_above_feet)},
      {"min_estimated_height_m", Finite(a.min_estimated_height)},
      {"max_tilt_rad", Finite(a.max_tilt)},
      {"settle_time_s", Finite(a.settle_time)},
      {"final_height_above_feet_m", Finite(a.final_height_above_feet)},
      {"final_estimated_height_m", Finite(a.final_estimated_height)},
      {"final_rpy_rad", Vec3(a.final_rpy)}};
  if (a.plan.available) {
    const PlanTracking& p = a.plan;
    j["plan_tracking"] = {{"knots_compared", p.knots_compared},
                          {"t_plan_touchdown_s", p.t_plan_touchdown},
                          {"rms_height_m", p.rms_height},
                          {"max_height_m", p.max_height},
                          {"rms_velocity_mps", p.rms_velocity},
                          {"max_velocity_mps", p.max_velocity},
                          {"rms_attitude_rad", p.rms_attitude},
                          {"max_attitude_rad", p.max_attitude},
                          {"rms_force_z_n", p.rms_force_z},
                          {"max_force_z_n", p.max_force_z},
                          {"rms_leg_force_n", p.rms_force}};
  }
  return j;
}

void RenderPlots(const plant::RobotModel& model, const LandingAnalysis& a, const std::string& title_in,
                 common::RunContext& ctx) {
  report::GnuplotOptions go;
  go.width = 1400;
  go.height = 900;
  report::GnuplotRenderer gp(go);
  std::string title = title_in;
  for (char& ch : title)
    if (ch == '\'' || ch == '\n') ch = ' ';
  const std::string common_vars =
      "data = 'landing.csv'\nplan_data = 'plan_tracking.csv'\nhas_plan = " +
      std::string(a.plan.available ? "1" : "0") + "\nt_touchdown = " +
      common::FormatDouble(std::isfinite(a.touchdown) ? a.touchdown : 0.0) + "\ntitle_text = '" +
      title + "'\n";
  const std::string limits = "tau_lim_abad = " + common::FormatDouble(model.joint_types[0].torque_limit) +
                             "\ntau_lim_hip = " + common::FormatDouble(model.joint_types[1].torque_limit) +
                             "\ntau_lim_knee = " + common::FormatDouble(model.joint_types[2].torque_limit) +
                             "\n";
  for (const std::string name : {"body", "grf", "torques"}) {
    RenderPlotTemplate(ctx, gp, "reports/log_" + name + ".gp", name + ".png",
                       common_vars + (name == "torques" ? limits : ""));
  }
}

std::string Fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof(b), f, v);
  return b;
}

void AddLeaf(CLI::App& log_app, const char* name, const char* help, CliSession& session,
             int (*run)(const LogCommandOptions&, const CliSession&), bool analysis_flags) {
  auto opt = std::make_shared<LogCommandOptions>();
  CLI::App* sub = log_app.add_subcommand(name, help);
  AddCommonOptions(*sub, opt->common);
  sub->add_option("log", opt->logs, "LCM log file(s)")->required()->check(CLI::ExistingFile);
  sub->add_option("--robot", opt->robot_dir, "robot directory (URDF + robot.yaml)");
  if (analysis_flags) {
    sub->add_option("--plan", opt->plan_path, "knots.csv of `landkit solve`: tracking errors")
        ->check(CLI::ExistingFile);
    sub->add_option("--qd-threshold", opt->analysis.qd_threshold,
                    "touchdown: joint velocity error threshold, rad/s")
        ->capture_default_str();
    sub->add_option("--force-threshold", opt->analysis.force_threshold,
                    "touchdown from tau_est: foot force threshold, N")
        ->capture_default_str();
    sub->add_flag("!--no-plots", opt->plots, "skip the PNG plots");
  }
  sub->callback([opt, &session, run, name]() {
    if (opt->logs.size() != 1 && std::string(name) != "foot-angles")
      throw common::ConfigError("log", std::to_string(opt->logs.size()) + " files",
                                "`landkit log " + std::string(name) + "` takes one LOG");
    session.exit_code = run(*opt, session);
  });
}

}  // namespace

int RunLogExport(const LogCommandOptions& o, const CliSession& session) {
  RejectConfigFile("log export", o.common);
  common::RunContext ctx = MakeRunContext("log-export", o.common, session);
  const logs::MiniCheetahLog log = ReadLog("log export", o.logs.front());
  ctx.EnsureOutDir();
  nlohmann::json rows = nlohmann::json::object();
  std::string line;
  for (int c = 0; c < logs::kNumChannels; ++c) {
    const logs::Channel ch = static_cast<logs::Channel>(c);
    const std::string name = logs::ChannelName(ch);
    const std::size_t decoded = log.report.channels[static_cast<std::size_t>(c)].decoded;
    if (decoded == 0) continue;
    const std::size_t n = logs::WriteChannelCsv(ctx.OutputPath(name + ".csv"), log, ch);
    rows[name] = n;
    line += " " + name + ".csv (" + std::to_string(n) + " rows)";
  }
  ctx.manifest().results = {{"rows", rows}, {"read", logs::ReportToJson(log.report)}};
  ctx.WriteManifestFile({{"log", o.logs.front()}});
  std::cout << "log export: wrote" << line << " to " << ctx.out_dir().string() << "\n";
  return common::kExitOk;
}

int RunLogAnalyze(const LogCommandOptions& o, const CliSession& session) {
  RejectConfigFile("log analyze", o.common);
  o.analysis.Validate();
  common::RunContext ctx = MakeRunContext("log-analyze", o.common, session);
  const plant::RobotModel model = LoadModel(o);
  solvers::LandingPlan plan;
  if (!o.plan_path.empty()) plan = ReadKnotsCsv(o.plan_path);
  const logs::MiniCheetahLog log = ReadLog("log analyze", o.logs.front());
  const LandingAnalysis a =
      AnalyzeLanding(model, log, o.analysis, o.plan_path.empty() ? nullptr : &plan);
  ctx.EnsureOutDir();
  WriteLandingCsv(ctx.OutputPath("landing.csv"), a);
  WriteJointsCsv(ctx.OutputPath("joints.csv"), a);
  if (a.plan.available) WritePlanCsv(ctx.OutputPath("plan_tracking.csv"), a.plan);
  nlohmann::json summary = AnalysisToJson(a);
  summary["read"] = logs::ReportToJson(log.report);
  summary["log"] = o.logs.front();
  {
    std::ofstream out(ctx.OutputPath("summary.json"));
    out << summary.dump(2) << "\n";
    if (!out) throw common::ConfigError("summary.json", "write", "I/O error");
  }
  if (o.plots) RenderPlots(model, a, "LCM log " + std::filesystem::path(o.logs.front()).filename().string(), ctx);
  ctx.manifest().results = {{"touchdown_s", Finite(a.touchdown)},
                            {"settle_time_s", Finite(a.settle_time)},
                            {"defects", log.report.Defects()}};
  nlohmann::json config = o.analysis;
  config["log"] = o.logs.front();
  config["plan"] = o.plan_path;
  ctx.WriteManifestFile(config);

  const FallingCondition& f = a.fall;
  std::cout << "log analyze: " << a.series.size() << " samples over " << Fmt("%.3f", a.duration) << " s\n";
  if (std::isfinite(a.touchdown)) {
    std::cout << "  touchdown " << Fmt("%.4f", a.touchdown) << " s (first leg " << kLegNames[a.first_leg]
              << "); falling condition: height above the feet " << Fmt("%.3f", f.height_above_feet)
              << " m, v_W (" << Fmt("%.2f", f.v_W.x()) << ", " << Fmt("%.2f", f.v_W.y()) << ", "
              << Fmt("%.2f", f.v_W.z()) << ") m/s, rpy (" << Fmt("%.3f", f.rpy.x()) << ", "
              << Fmt("%.3f", f.rpy.y()) << ", " << Fmt("%.3f", f.rpy.z()) << ") rad"
              << (f.estimate_frozen ? " [estimate frozen before touchdown: not the real state]" : "")
              << "\n";
  } else {
    std::cout << "  no touchdown found\n";
  }
  double worst = 0.0;
  int worst_j = 0;
  for (int j = 0; j < plant::kNumJoints; ++j) {
    const double r = a.joints[static_cast<std::size_t>(j)].peak / a.joints[static_cast<std::size_t>(j)].limit;
    if (r > worst) worst = r, worst_j = j;
  }
  std::cout << "  peak torque/limit " << Fmt("%.2f", worst) << " (" << kLegNames[worst_j / 3] << " "
            << kJoint[worst_j % 3] << "); settle time "
            << (std::isfinite(a.settle_time) ? Fmt("%.3f", a.settle_time) + " s" : std::string("none"))
            << "; final height above the feet " << Fmt("%.3f", a.final_height_above_feet) << " m\n";
  if (a.plan.available)
    std::cout << "  plan tracking over " << a.plan.knots_compared << " knots: height RMS "
              << Fmt("%.3f", a.plan.rms_height) << " m, velocity RMS " << Fmt("%.3f", a.plan.rms_velocity)
              << " m/s, total f_z RMS " << Fmt("%.1f", a.plan.rms_force_z) << " N\n";
  std::cout << "  wrote " << ctx.out_dir().string() << "\n";
  return common::kExitOk;
}

int RunLogFootAngles(const LogCommandOptions& o, const CliSession& session) {
  RejectConfigFile("log foot-angles", o.common);
  common::RunContext ctx = MakeRunContext("log-foot-angles", o.common, session);
  const plant::RobotModel model = LoadModel(o);
  LogAnalysisOptions ao;
  ctx.EnsureOutDir();
  common::CsvWriter w(ctx.OutputPath("foot_table.csv"), fit::FootTableColumns());
  int rows = 0;
  for (std::size_t li = 0; li < o.logs.size(); ++li) {
    const logs::MiniCheetahLog log = ReadLog("log foot-angles", o.logs[li]);
    const LandingAnalysis a = AnalyzeLanding(model, log, ao);
    const std::vector<FootAngleRow> fr = FootAngleRows(model, log, a);
    if (fr.empty())
      std::cerr << "landkit log foot-angles: warning: " << o.logs[li]
                << ": no touchdown with a body estimate; no rows\n";
    if (a.fall.estimate_frozen)
      std::cerr << "landkit log foot-angles: warning: " << o.logs[li]
                << ": the estimate was frozen before touchdown; its velocities are not the real ones\n";
    for (const FootAngleRow& r : fr) {
      const double vax = std::atan(r.v_B.x() / r.v_B.z()), vay = std::atan(r.v_B.y() / r.v_B.z());
      w.WriteRow(std::vector<common::CsvCell>{
          static_cast<std::int64_t>(li), std::string("log"), r.rpy.x(), r.rpy.y(), r.rpy.z(),
          r.v_B.x(), r.v_B.y(), r.v_B.z(), vax, vay, std::int64_t{r.leg}, r.p_rel.x(), r.p_rel.y(),
          r.p_rel.z(), std::atan(r.p_rel.x() / r.p_rel.z()), std::atan(r.p_rel.y() / r.p_rel.z()),
          std::int64_t{-1}, r.touchdown_t,
          // A frozen estimate is no usable fall condition: a word fit-box skips.
          std::string(a.fall.estimate_frozen
                          ? "estimate_frozen"
                          : common::SolveStatusName(common::SolveStatus::kConverged))});
      ++rows;
    }
  }
  w.Close();
  ctx.manifest().results = {{"rows", rows}};
  ctx.WriteManifestFile({{"logs", o.logs}});
  std::cout << "log foot-angles: " << rows << " rows from " << o.logs.size() << " log(s); wrote "
            << (ctx.out_dir() / "foot_table.csv").string() << "\n";
  return rows > 0 ? common::kExitOk : common::kExitCheckFailed;
}

void RegisterLogCommand(CLI::App& app, CliSession& session) {
  CLI::App* log_app = app.add_subcommand(
      "log", "Mini Cheetah LCM logs (hardware or `drop --lcm-log`): export, analyze, foot-angles");
  log_app->require_subcommand(1);
  AddLeaf(*log_app, "export", "every known channel of an LCM log to CSV (one file per channel)",
          session, &RunLogExport, false);
  AddLeaf(*log_app, "analyze",
          "the landing in an LCM log: touchdowns, falling condition, torques, GRFs, settling",
          session, &RunLogAnalyze, true);
  AddLeaf(*log_app, "foot-angles",
          "foot placement vs velocity at touchdown, as the foot table `landkit fit-box` reads",
          session, &RunLogFootAngles, false);
}

}  // namespace landkit::analyses

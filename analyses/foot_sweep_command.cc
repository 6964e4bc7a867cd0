#include "analyses/foot_sweep_command.h"

#include <cmath>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "analyses/commands.h"
#include "analyses/solve_command.h"
#include "plant/robot_loader.h"
#include "plant/rotation.h"
#include "plant/srbm_params.h"
#include "solvers/planning/landing_solver.h"
#include "toolkit/common/csv_writer.h"
#include "toolkit/common/progress.h"
#include "toolkit/fit/box_fit.h"

namespace landkit::analyses {
namespace {

constexpr const char* kDefaultRobotDir = "data/robots/mini_cheetah";
constexpr double kContactForce = 5.0;  // N, the author's re-step threshold
constexpr double kDeg = M_PI / 180.0;

struct SweepCase {
  std::string sweep;
  solvers::FallCondition condition;
};

std::vector<SweepCase> MakeCases(const FootSweepOptions& o) {
  std::vector<SweepCase> cases;
  auto add = [&](const std::string& sweep, double roll, double pitch, double vx, double vy) {
    SweepCase c;
    c.sweep = sweep;
    c.condition.rpy = Eigen::Vector3d(roll, pitch, 0.0);
    c.condition.v_W = Eigen::Vector3d(vx, vy, -3.0);
    cases.push_back(c);
  };
  if (o.quick) {
    for (double vx : {-1.0, 0.0, 1.0}) add("pitch", 0.0, 0.0, vx, 0.0);
    for (double vy : {-1.0, 1.0}) add("vy", 0.0, 0.0, 0.0, vy);
    return cases;
  }
  for (double p = 0.0; p <= 60.0 + 1e-9; p += o.pitch_step_deg)
    for (int i = -6; i <= 6; ++i) add("pitch", 0.0, p * kDeg, 0.25 * i, 0.0);
  for (int i = -6; i <= 6; ++i) add("vy", 0.0, 0.0, 0.0, 0.25 * i);
  for (double r = 0.0; r <= 30.0 + 1e-9; r += 10.0)
    for (int i = -3; i <= 3; ++i) add("roll", r * kDeg, 0.0, 0.0, 0.5 * i);
  return cases;
}

}  // namespace

int RunFootSweepCommand(const FootSweepOptions& opt, const CliSession& session) {
  if (!(opt.pitch_step_deg > 0.0) || opt.pitch_step_deg > 60.0)
    throw common::ConfigError("--pitch-step", std::to_string(opt.pitch_step_deg), "must be in (0, 60]");
  if (!(opt.budget > 0.0)) throw common::ConfigError("--budget", std::to_string(opt.budget), "must be > 0");
  common::RunContext ctx = MakeRunContext("foot-sweep", opt.common, session);
  const std::filesystem::path robot_dir = opt.robot_dir.empty()
                                              ? ResolveDefaultDataPath(kDefaultRobotDir)
                                              : std::filesystem::path(opt.robot_dir);
  const plant::RobotModel model = plant::LoadRobotModel(robot_dir.string());
  const plant::SrbmParams srbm = plant::MakeSrbmParams(model);
  std::string nlp_source;
  solvers::LandingNlpOptions nlp = ResolveNlpOptions(opt.common.config_path, "", "", &nlp_source);
  // Wide box: the optimizer, not the heuristic, chooses the touchdown placement.
  nlp.box.velocity_adaptive = false;
  nlp.box.x_half = 0.4;
  nlp.box.y_outboard = 0.4;
  nlp.box.y_inboard = 0.4;
  solvers::IpoptOptions ipopt = solvers::LandingIpoptDefaults();
  ipopt.wall_time_budget = opt.budget;
  ipopt.budget_on_cpu_time = opt.cpu_budget;
  ipopt.Validate();
  solvers::LandingSolver solver(model, srbm, nlp, ipopt);

  const std::vector<SweepCase> cases = MakeCases(opt);
  ctx.EnsureOutDir();
  common::CsvWriter w(ctx.OutputPath("foot_table.csv"), fit::FootTableColumns());
  common::Progress progress("foot-sweep", cases.size());
  int usable = 0;
  for (size_t i = 0; i < cases.size(); ++i) {
    const solvers::FallCondition& c = cases[i].condition;
    const solvers::LandingSolveResult r = solver.Solve(c, solvers::StartKind::kTwoStage);
    const std::string status = solvers::SolveStatusName(r.status);
    const bool ok = r.status == solvers::SolveStatus::kConverged ||
                    r.status == solvers::SolveStatus::kAcceptable;
    usable += ok ? 1 : 0;
    const Eigen::Matrix3d R0 = plant::RotationFromEulerZYX<double>(c.rpy);
    const Eigen::Vector3d v_B = R0.transpose() * c.v_W;
    const solvers::LandingPlan& p = r.plan;
    for (int leg = 0; leg < plant::kNumLegs; ++leg) {
      int k_td = -1;
      for (int k = 1; k < p.f.cols(); ++k) {
        if (p.f(3 * leg + 2, k) > kContactForce) {
          k_td = k;
          break;
        }
      }
      Eigen::Vector3d p_rel = Eigen::Vector3d::Constant(std::nan(""));
      double t_td = std::nan("");
      if (k_td >= 0) {
        const Eigen::Vector3d pos = p.x.col(k_td).segment<3>(0);
        const Eigen::Matrix3d R =
            plant::RotationFromEulerZYX<double>(Eigen::Vector3d(p.x.col(k_td).segment<3>(3)));
        p_rel = p.c.col(k_td).segment<3>(3 * leg) - (pos + R * srbm.hip_in_body[leg]);
        t_td = p.t[static_cast<size_t>(k_td)];
      }
      w.WriteRow(std::vector<common::CsvCell>{
          static_cast<std::int64_t>(i), cases[i].sweep, c.rpy.x(), c.rpy.y(), c.rpy.z(),
          v_B.x(), v_B.y(), v_B.z(), std::atan(v_B.x() / v_B.z()), std::atan(v_B.y() / v_B.z()),
          std::int64_t{leg}, p_rel.x(), p_rel.y(), p_rel.z(), std::atan(p_rel.x() / p_rel.z()),
          std::atan(p_rel.y() / p_rel.z()), std::int64_t{k_td}, t_td,
          k_td >= 0 ? status : std::string("no_touchdown")});
    }
    progress.Update(i + 1);
  }
  w.Close();
  ctx.WriteManifestFile({{"pitch_step_deg", opt.pitch_step_deg},
                         {"quick", opt.quick},
                         {"budget", opt.budget},
                         {"cpu_budget", opt.cpu_budget},
                         {"robot_dir", robot_dir.string()},
                         {"nlp_source", nlp_source},
                         {"nlp", NlpOptionsToJson(nlp)}});
  std::cout << "foot-sweep: " << usable << "/" << cases.size() << " solves usable; wrote "
            << (ctx.out_dir() / "foot_table.csv").string() << "\n";
  return usable > 0 ? common::kExitOk : common::kExitCheckFailed;
}

void RegisterFootSweepCommand(CLI::App& app, CliSession& session) {
  auto opt = std::make_shared<FootSweepOptions>();
  CLI::App* sub = app.add_subcommand(
      "foot-sweep", "NLP sweeps with a wide box: touchdown foot placements for fit-box");
  sub->add_option("--pitch-step", opt->pitch_step_deg, "pitch step of the v_x sweep, deg")
      ->capture_default_str();
  sub->add_flag("--quick", opt->quick, "5 solves only (tests)");
  sub->add_option("--budget", opt->budget, "wall-clock budget per solve, s")->capture_default_str();
  sub->add_flag("--cpu-budget", opt->cpu_budget,
                "count the budget in solver-thread CPU time (reproducible on a loaded machine)");
  sub->add_option("--robot", opt->robot_dir, "robot directory (URDF + robot.yaml)");
  AddCommonOptions(*sub, opt->common);
  sub->callback([opt, &session] { session.exit_code = RunFootSweepCommand(*opt, session); });
}

}  // namespace landkit::analyses

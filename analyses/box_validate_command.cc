#include "analyses/box_validate_command.h"

#include <time.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <tuple>

#include <nlohmann/json.hpp>

#include "analyses/bench_solve_command.h"
#include "analyses/commands.h"
#include "analyses/solve_command.h"
#include "plant/robot_loader.h"
#include "plant/rotation.h"
#include "plant/srbm_params.h"
#include "solvers/landing_solver.h"
#include "toolkit/common/csv_writer.h"
#include "toolkit/common/progress.h"
#include "toolkit/report/gnuplot.h"

namespace landkit::analyses {
namespace {

constexpr const char* kDefaultRobotDir = "data/robots/mini_cheetah";
constexpr const char* kDefaultHandBox = "data/nlp/box_hand_tuned.yaml";
constexpr const char* kDefaultFittedBox = "data/nlp/box_fitted.yaml";
constexpr double kActiveSlack = 1e-3;  // m: a foot this close to a box face = box active

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct BoxCase {
  std::string name;
  std::string source;
  solvers::BoxParams box;
};

// One solve of one condition with one box.
struct Outcome {
  std::string status;
  bool converged = false, checker_ok = false, ok = false;
  int iterations = 0;
  double wall = 0.0, cpu = 0.0;
  double slack_x = std::nan(""), slack_y = std::nan("");
};

// Smallest slack of any foot to the x half-width and to the outboard y limit over the intervals
// the box constrains (k >= 1), p_rel = c_k - (p_k + R_k p_hip) in the world frame as the NLP.
std::pair<double, double> BoxSlack(const solvers::LandingPlan& p, const plant::SrbmParams& srbm,
                                   const solvers::BoxParams& box, const Eigen::Vector2d& b) {
  double sx = std::numeric_limits<double>::infinity(), sy = sx;
  for (int k = 1; k < p.c.cols(); ++k) {
    const Eigen::Vector3d pos = p.x.col(k).segment<3>(0);
    const Eigen::Matrix3d R =
        plant::RotationFromEulerZYX<double>(Eigen::Vector3d(p.x.col(k).segment<3>(3)));
    for (int leg = 0; leg < plant::kNumLegs; ++leg) {
      const Eigen::Vector3d rel = p.c.col(k).segment<3>(3 * leg) - (pos + R * srbm.hip_in_body[leg]);
      sx = std::min(sx, box.x_half + b.x() - std::abs(rel.x()));
      sy = std::min(sy, box.y_outboard + b.y() - plant::SideSign(leg) * rel.y());
    }
  }
  return {sx, sy};
}

// 95 % Wilson score interval of k successes in n.
std::pair<double, double> Wilson(int k, int n) {
  if (n <= 0) return {std::nan(""), std::nan("")};
  const double z = 1.959963984540054, p = static_cast<double>(k) / n, z2n = z * z / n;
  const double centre = (p + z2n / 2) / (1 + z2n);
  const double half = z * std::sqrt(p * (1 - p) / n + z2n / (4.0 * n)) / (1 + z2n);
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

// Exact two-sided McNemar test: discordant counts a, b ~ Binomial(a + b, 1/2) under H0.
double McNemarExactP(int a, int b) {
  const int n = a + b;
  if (n == 0) return 1.0;
  const int m = std::min(a, b);
  double tail = 0.0;
  for (int k = 0; k <= m; ++k) {
    tail += std::exp(std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0) -
                     n * std::log(2.0));
  }
  return std::min(1.0, 2.0 * tail);
}

double Median(const std::vector<double>& v) { return Percentile(v, 50); }

}  // namespace

int RunBoxValidateCommand(const BoxValidateOptions& opt, const CliSession& session) {
  if (opt.sample < 1) throw common::ConfigError("--sample", std::to_string(opt.sample), "must be >= 1");
  if (!(opt.budget > 0.0) || !std::isfinite(opt.budget))
    throw common::ConfigError("--budget", std::to_string(opt.budget), "must be > 0");
  const solvers::StartKind start = solvers::ParseStartKind(opt.start);
  if (start == solvers::StartKind::kWarm)
    throw common::ConfigError("--start", opt.start, "warm needs a plan per condition; use cold, two-stage");

  std::string nlp_source;
  const solvers::LandingNlpOptions base = ResolveNlpOptions(opt.common.config_path, "", "", &nlp_source);
  const std::filesystem::path hand_path =
      opt.hand_box.empty() ? ResolveDefaultDataPath(kDefaultHandBox) : std::filesystem::path(opt.hand_box);
  const std::filesystem::path fitted_path = opt.fitted_box.empty()
                                                ? ResolveDefaultDataPath(kDefaultFittedBox)
                                                : std::filesystem::path(opt.fitted_box);
  std::vector<BoxCase> boxes;
  boxes.push_back({"hand", hand_path.string(), solvers::LoadBoxParams(hand_path.string())});
  boxes.push_back({"fitted", fitted_path.string(), solvers::LoadBoxParams(fitted_path.string())});
  {
    BoxCase none{"none", hand_path.string() + " with velocity_adaptive false", boxes[0].box};
    none.box.velocity_adaptive = false;
    boxes.push_back(none);
  }

  solvers::IpoptOptions ipopt = solvers::LandingIpoptDefaults();
  ipopt.wall_time_budget = opt.budget;
  ipopt.budget_on_cpu_time = opt.cpu_budget;
  ipopt.Validate();

  const std::filesystem::path robot_dir =
      opt.robot_dir.empty() ? ResolveDefaultDataPath(kDefaultRobotDir) : std::filesystem::path(opt.robot_dir);
  const plant::RobotModel model = plant::LoadRobotModel(robot_dir.string());
  const plant::SrbmParams srbm = plant::MakeSrbmParams(model);

  common::RunContext ctx = MakeRunContext("box-validate", opt.common, session);
  // Stream 0 of the seed: the Table 1 sample of `bench-solve` with the same --sample / --seed.
  const std::vector<solvers::FallCondition> conditions =
      SampleConditions(Table1Ranges(), opt.sample, ctx.MakeRng(0)());

  std::vector<std::unique_ptr<solvers::LandingSolver>> solvers_by_box;
  for (const BoxCase& bc : boxes) {
    solvers::LandingNlpOptions o = base;
    o.box = bc.box;
    solvers_by_box.push_back(std::make_unique<solvers::LandingSolver>(model, srbm, o, ipopt));
  }

  ctx.EnsureOutDir();
  common::CsvWriter csv(
      ctx.OutputPath("validate.csv"),
      {"index", "box", "order", "roll", "pitch", "yaw", "wx", "wy", "wz", "vx", "vy", "vz",
       "v_body_x", "v_body_y", "b_x", "b_y", "status", "converged", "checker_ok", "ok",
       "checker_message", "iterations", "stage1_iterations", "solve_time", "solve_cpu_time",
       "wall_time", "cpu_time", "max_violation", "box_slack_x", "box_slack_y", "box_active",
       "first_contact_fr", "first_contact_fl", "first_contact_hr", "first_contact_hl"});

  const size_t nb = boxes.size();
  std::vector<std::vector<Outcome>> out(nb, std::vector<Outcome>(conditions.size()));
  common::Progress progress("box-validate", conditions.size() * nb);
  for (size_t i = 0; i < conditions.size(); ++i) {
    const solvers::FallCondition& c = conditions[i];
    const Eigen::Matrix3d R0 = plant::RotationFromEulerZYX<double>(c.rpy);
    const Eigen::Vector3d v_B = R0.transpose() * c.v_W;
    for (size_t j = 0; j < nb; ++j) {
      const size_t b = (i + j) % nb;  // rotate the order: no box always runs first
      const solvers::BoxParams& box = boxes[b].box;
      const Eigen::Vector2d widening = box.Widening(v_B);
      const double cpu0 = ThreadCpuSeconds();
      const solvers::LandingSolveResult r = solvers_by_box[b]->Solve(c, start);
      Outcome& o = out[b][i];
      o.cpu = ThreadCpuSeconds() - cpu0;
      o.wall = r.wall_time;
      o.status = solvers::SolveStatusName(r.status);
      o.converged = r.status == solvers::SolveStatus::kConverged;
      o.checker_ok = r.check.ok;
      o.ok = r.Ok();
      o.iterations = r.iterations;
      if (r.plan.c.cols() > 1) std::tie(o.slack_x, o.slack_y) = BoxSlack(r.plan, srbm, box, widening);
      const bool active = o.converged && std::min(o.slack_x, o.slack_y) < kActiveSlack;
      const int stage1 = r.stages.size() > 1 ? r.stages.front().iterations : 0;
      const auto& k = r.check.first_contact_knot;
      csv.WriteRow(std::vector<common::CsvCell>{
          std::int64_t(i), boxes[b].name, std::int64_t(j), c.rpy.x(), c.rpy.y(), c.rpy.z(),
          c.omega_B.x(), c.omega_B.y(), c.omega_B.z(), c.v_W.x(), c.v_W.y(), c.v_W.z(), v_B.x(),
          v_B.y(), widening.x(), widening.y(), o.status, std::int64_t(o.converged),
          std::int64_t(o.checker_ok), std::int64_t(o.ok), r.check.message,
          std::int64_t(r.iterations), std::int64_t(stage1), r.solve_time, r.solve_cpu_time,
          r.wall_time, o.cpu, r.check.max_violation, o.slack_x, o.slack_y, std::int64_t(active),
          std::int64_t(k[0]), std::int64_t(k[1]), std::int64_t(k[2]), std::int64_t(k[3])});
      progress.Increment();
    }
  }
  progress.Finish();
  csv.Close();

  // Per-box summary.
  const int n = static_cast<int>(conditions.size());
  common::CsvWriter sum(
      ctx.OutputPath("summary.csv"),
      {"box", "n", "converged", "acceptable", "budget_exceeded", "infeasible", "failed",
       "checker_ok", "ok", "converged_rate", "converged_lo", "converged_hi", "ok_rate", "ok_lo",
       "ok_hi", "iterations_median", "iterations_p95", "iterations_median_ok", "wall_time_median",
       "wall_time_p95", "cpu_time_median", "cpu_time_p95", "cpu_time_median_ok",
       "box_active_share"});
  nlohmann::json results = nlohmann::json::object();
  std::printf("box-validate: %d Table 1 conditions (seed %llu), start %s, budget %g s (%s)\n", n,
              static_cast<unsigned long long>(ctx.seed()), solvers::StartKindName(start), opt.budget,
              opt.cpu_budget ? "CPU" : "wall");
  std::printf("%-7s %4s %5s %4s %4s %4s %4s %6s %15s %15s %6s %6s %8s %8s %8s %8s %7s\n", "box",
              "n", "conv", "acc", "budg", "inf", "fail", "ok", "conv% [95% CI]", "ok% [95% CI]",
              "it_med", "it_p95", "wall_med", "wall_p95", "cpu_med", "cpu_p95", "active");
  for (size_t b = 0; b < nb; ++b) {
    int conv = 0, acc = 0, budg = 0, inf = 0, fail = 0, chk = 0, ok = 0, active = 0;
    std::vector<double> it, it_ok, wall, cpu, cpu_ok;
    for (const Outcome& o : out[b]) {
      conv += o.status == "converged";
      acc += o.status == "acceptable";
      budg += o.status == "budget_exceeded";
      inf += o.status == "infeasible";
      fail += o.status == "failed";
      chk += o.checker_ok;
      ok += o.ok;
      active += o.converged && std::min(o.slack_x, o.slack_y) < kActiveSlack;
      it.push_back(o.iterations);
      wall.push_back(o.wall);
      cpu.push_back(o.cpu);
      if (o.ok) {
        it_ok.push_back(o.iterations);
        cpu_ok.push_back(o.cpu);
      }
    }
    const auto [clo, chi] = Wilson(conv, n);
    const auto [olo, ohi] = Wilson(ok, n);
    const double active_share = conv > 0 ? static_cast<double>(active) / conv : std::nan("");
    sum.WriteRow(std::vector<common::CsvCell>{
        boxes[b].name, std::int64_t(n), std::int64_t(conv), std::int64_t(acc), std::int64_t(budg),
        std::int64_t(inf), std::int64_t(fail), std::int64_t(chk), std::int64_t(ok),
        static_cast<double>(conv) / n, clo, chi, static_cast<double>(ok) / n, olo, ohi,
        Median(it), Percentile(it, 95), Median(it_ok), Median(wall), Percentile(wall, 95),
        Median(cpu), Percentile(cpu, 95), Median(cpu_ok), active_share});
    char conv_txt[32], ok_txt[32];
    std::snprintf(conv_txt, sizeof conv_txt, "%.1f [%.0f,%.0f]", 100.0 * conv / n, 100 * clo, 100 * chi);
    std::snprintf(ok_txt, sizeof ok_txt, "%.1f [%.0f,%.0f]", 100.0 * ok / n, 100 * olo, 100 * ohi);
    std::printf("%-7s %4d %5d %4d %4d %4d %4d %6d %15s %15s %6.0f %6.0f %8.3f %8.3f %8.3f %8.3f %6.0f%%\n",
                boxes[b].name.c_str(), n, conv, acc, budg, inf, fail, ok, conv_txt, ok_txt,
                Median(it), Percentile(it, 95), Median(wall), Percentile(wall, 95), Median(cpu),
                Percentile(cpu, 95), 100.0 * active_share);
    results[boxes[b].name] = {{"n", n},
                              {"converged", conv},
                              {"ok", ok},
                              {"converged_rate", static_cast<double>(conv) / n},
                              {"ok_rate", static_cast<double>(ok) / n},
                              {"iterations_median", Median(it)},
                              {"iterations_p95", Percentile(it, 95)},
                              {"wall_time_median_s", Median(wall)},
                              {"wall_time_p95_s", Percentile(wall, 95)},
                              {"cpu_time_median_s", Median(cpu)},
                              {"cpu_time_p95_s", Percentile(cpu, 95)},
                              {"box_active_share", active_share}};
  }
  sum.Close();

  // Paired comparisons on the same conditions.
  common::CsvWriter paired(ctx.OutputPath("paired.csv"),
                           {"a", "b", "both_ok", "only_a_ok", "only_b_ok", "neither_ok",
                            "mcnemar_p", "iterations_ratio_median", "cpu_ratio_median",
                            "cpu_ratio_median_all"});
  std::printf("paired (same conditions): a vs b: ok only a / only b (exact McNemar p); median "
              "a/b ratio where both ok: iterations, CPU; CPU ratio over all conditions\n");
  for (const auto& [a, b] : std::vector<std::pair<size_t, size_t>>{{1, 0}, {2, 0}, {1, 2}}) {
    int both = 0, only_a = 0, only_b = 0, neither = 0;
    std::vector<double> it_ratio, cpu_ratio, cpu_ratio_all;
    for (int i = 0; i < n; ++i) {
      const Outcome& oa = out[a][static_cast<size_t>(i)];
      const Outcome& ob = out[b][static_cast<size_t>(i)];
      if (oa.ok && ob.ok) {
        ++both;
        if (ob.iterations > 0) it_ratio.push_back(static_cast<double>(oa.iterations) / ob.iterations);
        if (ob.cpu > 0) cpu_ratio.push_back(oa.cpu / ob.cpu);
      } else if (oa.ok) {
        ++only_a;
      } else if (ob.ok) {
        ++only_b;
      } else {
        ++neither;
      }
      if (ob.cpu > 0) cpu_ratio_all.push_back(oa.cpu / ob.cpu);
    }
    const double p = McNemarExactP(only_a, only_b);
    paired.WriteRow(std::vector<common::CsvCell>{
        boxes[a].name, boxes[b].name, std::int64_t(both), std::int64_t(only_a),
        std::int64_t(only_b), std::int64_t(neither), p, Median(it_ratio), Median(cpu_ratio),
        Median(cpu_ratio_all)});
    std::printf("  %-6s vs %-6s: both ok %3d, only %s %3d, only %s %3d, neither %3d (p = %.3f); "
                "iterations x%.3f, CPU x%.3f; CPU all x%.3f\n",
                boxes[a].name.c_str(), boxes[b].name.c_str(), both, boxes[a].name.c_str(), only_a,
                boxes[b].name.c_str(), only_b, neither, p, Median(it_ratio), Median(cpu_ratio),
                Median(cpu_ratio_all));
    results["paired/" + boxes[a].name + "-" + boxes[b].name] = {
        {"both_ok", both},         {"only_a_ok", only_a},
        {"only_b_ok", only_b},     {"mcnemar_p", p},
        {"iterations_ratio_median", Median(it_ratio)},
        {"cpu_ratio_median", Median(cpu_ratio)}};
  }
  paired.Close();

  // Plot data: one column per box and quantity, one row per condition.
  {
    std::vector<std::string> cols;
    for (const char* q : {"iterations", "cpu_time", "ok"})
      for (const BoxCase& bc : boxes) cols.push_back(std::string(q) + "_" + bc.name);
    common::CsvWriter w(ctx.OutputPath("by_condition.csv"), cols);
    for (int i = 0; i < n; ++i) {
      std::vector<double> v;
      for (size_t b = 0; b < nb; ++b) v.push_back(out[b][static_cast<size_t>(i)].iterations);
      for (size_t b = 0; b < nb; ++b) v.push_back(out[b][static_cast<size_t>(i)].cpu);
      for (size_t b = 0; b < nb; ++b) v.push_back(out[b][static_cast<size_t>(i)].ok ? 1.0 : 0.0);
      w.WriteRow(v);
    }
    w.Close();
  }
  {
    std::ostringstream gp;
    gp << "set datafile separator ','\nset datafile columnheaders\n"
       << "set multiplot layout 1,3 title " << report::GnuplotQuote(
              "landkit box-validate: " + std::to_string(n) + " Table 1 conditions, start " +
              solvers::StartKindName(start) + ", same budget")
       << "\nset grid y\nset xrange [-0.6:" << nb - 0.4 << "]\n"
       << "set title 'convergence (95% Wilson CI)'\nset yrange [0:1.05]\nset ylabel 'rate'\n"
       << "set key below horizontal\nset style fill solid 0.4\nset boxwidth 0.35\n"
       << "plot 'summary.csv' using ($0-0.18):'converged_rate' with boxes lc rgb '#1f77b4' "
          "title 'converged', \\\n"
       << "     '' using ($0-0.18):'converged_rate':'converged_lo':'converged_hi' with yerrorbars "
          "lc rgb 'black' pt 0 notitle, \\\n"
       << "     '' using ($0+0.18):'ok_rate' with boxes lc rgb '#2ca02c' "
          "title 'converged + checker clean', \\\n"
       << "     '' using ($0+0.18):'ok_rate':'ok_lo':'ok_hi' with yerrorbars lc rgb 'black' pt 0 "
          "notitle, \\\n"
       << "     '' using 0:(NaN):xtic(1) notitle\n"
       << "set style data boxplot\nset style boxplot outliers pointtype 7\nset boxwidth 0.5\n"
       << "unset key\nset xtics (";
    for (size_t b = 0; b < nb; ++b) gp << (b ? ", " : "") << report::GnuplotQuote(boxes[b].name) << " " << b;
    gp << ")\nset title 'iterations (all solves)'\nset yrange [0:*]\nset ylabel 'iterations'\nplot ";
    for (size_t b = 0; b < nb; ++b)
      gp << (b ? ", " : "") << "'by_condition.csv' using (" << b << "):'iterations_" << boxes[b].name << "'";
    gp << "\nset title 'CPU time per solve (all solves)'\nset logscale y\nset yrange [*:*]\n"
       << "set ylabel 'CPU time [s]'\nplot ";
    for (size_t b = 0; b < nb; ++b)
      gp << (b ? ", " : "") << "'by_condition.csv' using (" << b << "):'cpu_time_" << boxes[b].name << "'";
    gp << "\nunset multiplot\n";
    report::GnuplotRenderer renderer(report::GnuplotOptions{"gnuplot", 1500, 550});
    const report::PlotResult pr = renderer.RenderPng(ctx.OutputPath("box_validate.png"), gp.str());
    if (pr.status == report::PlotStatus::kFailed)
      std::cerr << "landkit box-validate: warning: plot failed: " << pr.message << "\n";
    else if (pr.status == report::PlotStatus::kRendered)
      ctx.manifest().outputs.push_back("box_validate.gp");
  }

  nlohmann::json box_json = nlohmann::json::array();
  for (const BoxCase& bc : boxes) {
    box_json.push_back({{"name", bc.name},
                        {"source", bc.source},
                        {"b_max_x", bc.box.b_max_x},
                        {"b_max_y", bc.box.b_max_y},
                        {"v_max", bc.box.v_max},
                        {"velocity_adaptive", bc.box.velocity_adaptive}});
  }
  ctx.manifest().results = results;
  ctx.WriteManifestFile({{"sample", opt.sample},
                         {"start", solvers::StartKindName(start)},
                         {"budget", opt.budget},
                         {"cpu_budget", opt.cpu_budget},
                         {"boxes", box_json},
                         {"robot_dir", robot_dir.string()},
                         {"nlp_source", nlp_source},
                         {"nlp", NlpOptionsToJson(base)},
                         {"ipopt", IpoptOptionsToJson(ipopt)},
                         {"omp_num_threads", OmpNumThreadsText()}});
  std::cout << "wrote " << ctx.out_dir().string() << "\n";
  return common::kExitOk;
}

void RegisterBoxValidateCommand(CLI::App& app, CliSession& session) {
  auto opt = std::make_shared<BoxValidateOptions>();
  CLI::App* sub = app.add_subcommand(
      "box-validate",
      "solve the bench-solve Table 1 sample with the hand-tuned, fitted and no-adaptation boxes");
  AddCommonOptions(*sub, opt->common);
  sub->add_option("--sample", opt->sample, "Table 1 conditions")->capture_default_str();
  sub->add_option("--hand", opt->hand_box, "hand-tuned box YAML (default data/nlp/box_hand_tuned.yaml)");
  sub->add_option("--fitted", opt->fitted_box, "fitted box YAML (default data/nlp/box_fitted.yaml)");
  sub->add_option("--start", opt->start, "cold or two-stage")->capture_default_str();
  sub->add_option("--budget", opt->budget, "budget per solve, s")->capture_default_str();
  sub->add_flag("--cpu-budget", opt->cpu_budget,
                "count the budget in solver-thread CPU time (shared, overloaded machines)");
  sub->add_option("--robot", opt->robot_dir, "robot directory (URDF + robot.yaml)");
  sub->callback([opt, &session] { session.exit_code = RunBoxValidateCommand(*opt, session); });
}

}  // namespace landkit::analyses

#include "analyses/box_validate_command.h"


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
#include "solvers/planning/landing_solver.h"
#include "toolkit/common/cpu_time.h"
#include "toolkit/common/csv_writer.h"
#include "toolkit/common/progress.h"
#include "toolkit/report/gnuplot.h"

// The command runs in three stages with typed records between them:
//   load     BoxValidateSetup (checked options, the three boxes, NLP and Ipopt options, robot);
//   compute  one SolveRecord per (condition, box), then a BoxSummary per box and a
//            PairedComparison per pair of boxes;
//   write    validate.csv, summary.csv, paired.csv, by_condition.csv, the plot (template
//            reports/box_validate.gp), the stdout summary and the manifest.

namespace landkit::analyses {
namespace {

constexpr const char* kDefaultRobotDir = "data/robots/mini_cheetah";
constexpr const char* kDefaultHandBox = "data/nlp/box_hand_tuned.yaml";
constexpr const char* kDefaultFittedBox = "data/nlp/box_fitted.yaml";
constexpr double kActiveSlack = 1e-3;  // m: a foot this close to a box face = box active

struct BoxCase {
  std::string name;
  std::string source;
  solvers::BoxParams box;
};

// One solve of one condition with one box: a row of validate.csv.
struct SolveRecord {
  int index = 0;  // condition index
  int order = 0;  // position of this box in the condition's rotated order
  solvers::FallCondition condition;
  Eigen::Vector3d v_body = Eigen::Vector3d::Zero();   // initial velocity in the body frame
  Eigen::Vector2d widening = Eigen::Vector2d::Zero();  // box widening b_x, b_y used
  solvers::SolveStatus status = solvers::SolveStatus::kFailed;
  bool converged = false, checker_ok = false, ok = false;
  std::string checker_message;
  int iterations = 0, stage1_iterations = 0;
  double solve_time = 0.0, solve_cpu_time = 0.0;
  double wall = 0.0, cpu = 0.0;  // the whole Solve call: wall (solver's) and thread CPU time
  double max_violation = 0.0;
  double slack_x = std::nan(""), slack_y = std::nan("");
  std::array<int, 4> first_contact = {0, 0, 0, 0};
  bool Active() const { return converged && std::min(slack_x, slack_y) < kActiveSlack; }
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


// ---- load ----

struct BoxValidateSetup {
  solvers::StartKind start = solvers::StartKind::kTwoStage;
  std::string nlp_source;
  solvers::LandingNlpOptions nlp;
  std::vector<BoxCase> boxes;  // hand, fitted, none
  solvers::IpoptOptions ipopt;
  std::filesystem::path robot_dir;
  plant::RobotModel model;
  plant::SrbmParams srbm;
};

BoxValidateSetup LoadSetup(const BoxValidateOptions& opt) {
  if (opt.sample < 1) throw common::ConfigError("--sample", std::to_string(opt.sample), "must be >= 1");
  if (!(opt.budget > 0.0) || !std::isfinite(opt.budget))
    throw common::ConfigError("--budget", std::to_string(opt.budget), "must be > 0");
  BoxValidateSetup s;
  s.start = solvers::ParseStartKind(opt.start);
  if (s.start == solvers::StartKind::kWarm)
    throw common::ConfigError("--start", opt.start, "warm needs a plan per condition; use cold, two_stage");

  s.nlp = ResolveNlpOptions(opt.common.config_path, "", "", &s.nlp_source);
  const std::filesystem::path hand_path =
      opt.hand_box.empty() ? ResolveDefaultDataPath(kDefaultHandBox) : std::filesystem::path(opt.hand_box);
  const std::filesystem::path fitted_path = opt.fitted_box.empty()
                                                ? ResolveDefaultDataPath(kDefaultFittedBox)
                                                : std::filesystem::path(opt.fitted_box);
  s.boxes.push_back({"hand", hand_path.string(), solvers::LoadBoxParams(hand_path.string())});
  s.boxes.push_back({"fitted", fitted_path.string(), solvers::LoadBoxParams(fitted_path.string())});
  BoxCase none{"none", hand_path.string() + " with velocity_adaptive false", s.boxes[0].box};
  none.box.velocity_adaptive = false;
  s.boxes.push_back(none);

  s.ipopt = solvers::LandingIpoptDefaults();
  s.ipopt.wall_time_budget = opt.budget;
  s.ipopt.budget_on_cpu_time = opt.cpu_budget;
  s.ipopt.Validate();

  s.robot_dir =
      opt.robot_dir.empty() ? ResolveDefaultDataPath(kDefaultRobotDir) : std::filesystem::path(opt.robot_dir);
  s.model = plant::LoadRobotModel(s.robot_dir.string());
  s.srbm = plant::MakeSrbmParams(s.model);
  return s;
}

// ---- compute ----

// records[b][i]: box b on condition i. Per condition the boxes run back to back, the order
// rotated with the condition index so no box always runs first.
std::vector<std::vector<SolveRecord>> SolveAll(const BoxValidateSetup& setup,
                                               const std::vector<solvers::FallCondition>& conditions) {
  std::vector<std::unique_ptr<solvers::LandingSolver>> solvers_by_box;
  for (const BoxCase& bc : setup.boxes) {
    solvers::LandingNlpOptions o = setup.nlp;
    o.box = bc.box;
    solvers_by_box.push_back(std::make_unique<solvers::LandingSolver>(setup.model, setup.srbm, o, setup.ipopt));
  }
  const size_t nb = setup.boxes.size();
  std::vector<std::vector<SolveRecord>> records(nb, std::vector<SolveRecord>(conditions.size()));
  common::Progress progress("box-validate", conditions.size() * nb);
  for (size_t i = 0; i < conditions.size(); ++i) {
    const solvers::FallCondition& c = conditions[i];
    const Eigen::Matrix3d R0 = plant::RotationFromEulerZYX<double>(c.rpy);
    const Eigen::Vector3d v_B = R0.transpose() * c.v_W;
    for (size_t j = 0; j < nb; ++j) {
      const size_t b = (i + j) % nb;
      const solvers::BoxParams& box = setup.boxes[b].box;
      SolveRecord& o = records[b][i];
      o.index = static_cast<int>(i);
      o.order = static_cast<int>(j);
      o.condition = c;
      o.v_body = v_B;
      o.widening = box.Widening(v_B);
      const double cpu0 = common::ThreadCpuSeconds();
      const solvers::LandingSolveResult r = solvers_by_box[b]->Solve(c, setup.start);
      o.cpu = common::ThreadCpuSeconds() - cpu0;
      o.wall = r.wall_time;
      o.status = r.status;
      o.converged = r.status == solvers::SolveStatus::kConverged;
      o.checker_ok = r.check.ok;
      o.ok = r.Ok();
      o.checker_message = r.check.message;
      o.iterations = r.iterations;
      o.stage1_iterations = r.stages.size() > 1 ? r.stages.front().iterations : 0;
      o.solve_time = r.solve_time;
      o.solve_cpu_time = r.solve_cpu_time;
      o.max_violation = r.check.max_violation;
      if (r.plan.c.cols() > 1) std::tie(o.slack_x, o.slack_y) = BoxSlack(r.plan, setup.srbm, box, o.widening);
      for (int leg = 0; leg < 4; ++leg) o.first_contact[leg] = r.check.first_contact_knot[leg];
      progress.Increment();
    }
  }
  progress.Finish();
  return records;
}

// summary.csv's row of one box.
struct BoxSummary {
  int n = 0, converged = 0, acceptable = 0, budget_exceeded = 0, infeasible = 0, failed = 0;
  int checker_ok = 0, ok = 0, active = 0;
  std::pair<double, double> converged_ci, ok_ci;  // 95 % Wilson intervals of the rates
  double iterations_median = 0, iterations_p95 = 0, iterations_median_ok = 0;
  double wall_median = 0, wall_p95 = 0, cpu_median = 0, cpu_p95 = 0, cpu_median_ok = 0;
  double active_share = 0;  // of the converged solves
  double ConvergedRate() const { return static_cast<double>(converged) / n; }
  double OkRate() const { return static_cast<double>(ok) / n; }
};

BoxSummary Summarize(const std::vector<SolveRecord>& records) {
  BoxSummary s;
  s.n = static_cast<int>(records.size());
  std::vector<double> it, it_ok, wall, cpu, cpu_ok;
  for (const SolveRecord& o : records) {
    s.converged += o.status == solvers::SolveStatus::kConverged;
    s.acceptable += o.status == solvers::SolveStatus::kAcceptable;
    s.budget_exceeded += o.status == solvers::SolveStatus::kBudgetExceeded;
    s.infeasible += o.status == solvers::SolveStatus::kInfeasible;
    s.failed += o.status == solvers::SolveStatus::kFailed;
    s.checker_ok += o.checker_ok;
    s.ok += o.ok;
    s.active += o.Active();
    it.push_back(o.iterations);
    wall.push_back(o.wall);
    cpu.push_back(o.cpu);
    if (o.ok) {
      it_ok.push_back(o.iterations);
      cpu_ok.push_back(o.cpu);
    }
  }
  s.converged_ci = Wilson(s.converged, s.n);
  s.ok_ci = Wilson(s.ok, s.n);
  s.iterations_median = Median(it);
  s.iterations_p95 = Percentile(it, 95);
  s.iterations_median_ok = Median(it_ok);
  s.wall_median = Median(wall);
  s.wall_p95 = Percentile(wall, 95);
  s.cpu_median = Median(cpu);
  s.cpu_p95 = Percentile(cpu, 95);
  s.cpu_median_ok = Median(cpu_ok);
  s.active_share = s.converged > 0 ? static_cast<double>(s.active) / s.converged : std::nan("");
  return s;
}

// paired.csv's row of boxes a and b on the same conditions.
struct PairedComparison {
  size_t a = 0, b = 0;  // box indices
  int both_ok = 0, only_a_ok = 0, only_b_ok = 0, neither_ok = 0;
  double mcnemar_p = 1.0;
  double iterations_ratio_median = 0, cpu_ratio_median = 0, cpu_ratio_median_all = 0;
};

PairedComparison Compare(size_t a, size_t b, const std::vector<SolveRecord>& ra,
                         const std::vector<SolveRecord>& rb) {
  PairedComparison p;
  p.a = a;
  p.b = b;
  std::vector<double> it_ratio, cpu_ratio, cpu_ratio_all;
  for (size_t i = 0; i < ra.size(); ++i) {
    const SolveRecord& oa = ra[i];
    const SolveRecord& ob = rb[i];
    if (oa.ok && ob.ok) {
      ++p.both_ok;
      if (ob.iterations > 0) it_ratio.push_back(static_cast<double>(oa.iterations) / ob.iterations);
      if (ob.cpu > 0) cpu_ratio.push_back(oa.cpu / ob.cpu);
    } else if (oa.ok) {
      ++p.only_a_ok;
    } else if (ob.ok) {
      ++p.only_b_ok;
    } else {
      ++p.neither_ok;
    }
    if (ob.cpu > 0) cpu_ratio_all.push_back(oa.cpu / ob.cpu);
  }
  p.mcnemar_p = McNemarExactP(p.only_a_ok, p.only_b_ok);
  p.iterations_ratio_median = Median(it_ratio);
  p.cpu_ratio_median = Median(cpu_ratio);
  p.cpu_ratio_median_all = Median(cpu_ratio_all);
  return p;
}

// The compared pairs: fitted-hand, none-hand, fitted-none.
constexpr std::pair<size_t, size_t> kPairs[] = {{1, 0}, {2, 0}, {1, 2}};

// ---- write ----

void WriteValidateCsv(common::RunContext& ctx, const BoxValidateSetup& setup,
                      const std::vector<std::vector<SolveRecord>>& records) {
  common::CsvWriter csv(
      ctx.OutputPath("validate.csv"),
      {"index", "box", "order", "roll", "pitch", "yaw", "wx", "wy", "wz", "vx", "vy", "vz",
       "v_body_x", "v_body_y", "b_x", "b_y", "status", "converged", "checker_ok", "ok",
       "checker_message", "iterations", "stage1_iterations", "solve_time", "solve_cpu_time",
       "wall_time", "cpu_time", "max_violation", "box_slack_x", "box_slack_y", "box_active",
       "first_contact_fr", "first_contact_fl", "first_contact_hr", "first_contact_hl"});
  // Rows in the order the solves ran: condition by condition, boxes in the rotated order.
  const size_t nb = records.size();
  const size_t n = records.front().size();
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < nb; ++j) {
      const size_t b = (i + j) % nb;
      const SolveRecord& o = records[b][i];
      const solvers::FallCondition& c = o.condition;
      const auto& k = o.first_contact;
      csv.WriteRow(std::vector<common::CsvCell>{
          std::int64_t(o.index), setup.boxes[b].name, std::int64_t(o.order), c.rpy.x(), c.rpy.y(),
          c.rpy.z(), c.omega_B.x(), c.omega_B.y(), c.omega_B.z(), c.v_W.x(), c.v_W.y(), c.v_W.z(),
          o.v_body.x(), o.v_body.y(), o.widening.x(), o.widening.y(), std::string(solvers::SolveStatusName(o.status)),
          std::int64_t(o.converged), std::int64_t(o.checker_ok), std::int64_t(o.ok),
          o.checker_message, std::int64_t(o.iterations), std::int64_t(o.stage1_iterations),
          o.solve_time, o.solve_cpu_time, o.wall, o.cpu, o.max_violation, o.slack_x, o.slack_y,
          std::int64_t(o.Active()), std::int64_t(k[0]), std::int64_t(k[1]), std::int64_t(k[2]),
          std::int64_t(k[3])});
    }
  }
  csv.Close();
}

// summary.csv, the per-box table on stdout and the per-box results of the manifest.
void WriteSummaries(common::RunContext& ctx, const BoxValidateSetup& setup, const BoxValidateOptions& opt,
                    const std::vector<BoxSummary>& summaries, nlohmann::json& results) {
  common::CsvWriter sum(
      ctx.OutputPath("summary.csv"),
      {"box", "n", "converged", "acceptable", "budget_exceeded", "infeasible", "failed",
       "checker_ok", "ok", "converged_rate", "converged_lo", "converged_hi", "ok_rate", "ok_lo",
       "ok_hi", "iterations_median", "iterations_p95", "iterations_median_ok", "wall_time_median",
       "wall_time_p95", "cpu_time_median", "cpu_time_p95", "cpu_time_median_ok",
       "box_active_share"});
  const int n = summaries.front().n;
  std::printf("box-validate: %d Table 1 conditions (seed %llu), start %s, budget %g s (%s)\n", n,
              static_cast<unsigned long long>(ctx.seed()), solvers::StartKindName(setup.start), opt.budget,
              opt.cpu_budget ? "CPU" : "wall");
  std::printf("%-7s %4s %5s %4s %4s %4s %4s %6s %15s %15s %6s %6s %8s %8s %8s %8s %7s\n", "box",
              "n", "conv", "acc", "budg", "inf", "fail", "ok", "conv% [95% CI]", "ok% [95% CI]",
              "it_med", "it_p95", "wall_med", "wall_p95", "cpu_med", "cpu_p95", "active");
  for (size_t b = 0; b < summaries.size(); ++b) {
    const BoxSummary& s = summaries[b];
    const std::string& name = setup.boxes[b].name;
    const auto [clo, chi] = s.converged_ci;
    const auto [olo, ohi] = s.ok_ci;
    sum.WriteRow(std::vector<common::CsvCell>{
        name, std::int64_t(s.n), std::int64_t(s.converged), std::int64_t(s.acceptable),
        std::int64_t(s.budget_exceeded), std::int64_t(s.infeasible), std::int64_t(s.failed),
        std::int64_t(s.checker_ok), std::int64_t(s.ok), s.ConvergedRate(), clo, chi, s.OkRate(),
        olo, ohi, s.iterations_median, s.iterations_p95, s.iterations_median_ok, s.wall_median,
        s.wall_p95, s.cpu_median, s.cpu_p95, s.cpu_median_ok, s.active_share});
    char conv_txt[32], ok_txt[32];
    std::snprintf(conv_txt, sizeof conv_txt, "%.1f [%.0f,%.0f]", 100.0 * s.converged / s.n, 100 * clo, 100 * chi);
    std::snprintf(ok_txt, sizeof ok_txt, "%.1f [%.0f,%.0f]", 100.0 * s.ok / s.n, 100 * olo, 100 * ohi);
    std::printf("%-7s %4d %5d %4d %4d %4d %4d %6d %15s %15s %6.0f %6.0f %8.3f %8.3f %8.3f %8.3f %6.0f%%\n",
                name.c_str(), s.n, s.converged, s.acceptable, s.budget_exceeded, s.infeasible,
                s.failed, s.ok, conv_txt, ok_txt, s.iterations_median, s.iterations_p95,
                s.wall_median, s.wall_p95, s.cpu_median, s.cpu_p95, 100.0 * s.active_share);
    results[name] = {{"n", s.n},
                     {"converged", s.converged},
                     {"ok", s.ok},
                     {"converged_rate", s.ConvergedRate()},
                     {"ok_rate", s.OkRate()},
                     {"iterations_median", s.iterations_median},
                     {"iterations_p95", s.iterations_p95},
                     {"wall_time_median_s", s.wall_median},
                     {"wall_time_p95_s", s.wall_p95},
                     {"cpu_time_median_s", s.cpu_median},
                     {"cpu_time_p95_s", s.cpu_p95},
                     {"box_active_share", s.active_share}};
  }
  sum.Close();
}

// paired.csv, its stdout lines and the paired results of the manifest.
void WritePaired(common::RunContext& ctx, const BoxValidateSetup& setup,
                 const std::vector<PairedComparison>& pairs, nlohmann::json& results) {
  common::CsvWriter paired(ctx.OutputPath("paired.csv"),
                           {"a", "b", "both_ok", "only_a_ok", "only_b_ok", "neither_ok",
                            "mcnemar_p", "iterations_ratio_median", "cpu_ratio_median",
                            "cpu_ratio_median_all"});
  std::printf("paired (same conditions): a vs b: ok only a / only b (exact McNemar p); median "
              "a/b ratio where both ok: iterations, CPU; CPU ratio over all conditions\n");
  for (const PairedComparison& p : pairs) {
    const std::string& a = setup.boxes[p.a].name;
    const std::string& b = setup.boxes[p.b].name;
    paired.WriteRow(std::vector<common::CsvCell>{
        a, b, std::int64_t(p.both_ok), std::int64_t(p.only_a_ok), std::int64_t(p.only_b_ok),
        std::int64_t(p.neither_ok), p.mcnemar_p, p.iterations_ratio_median, p.cpu_ratio_median,
        p.cpu_ratio_median_all});
    std::printf("  %-6s vs %-6s: both ok %3d, only %s %3d, only %s %3d, neither %3d (p = %.3f); "
                "iterations x%.3f, CPU x%.3f; CPU all x%.3f\n",
                a.c_str(), b.c_str(), p.both_ok, a.c_str(), p.only_a_ok, b.c_str(), p.only_b_ok,
                p.neither_ok, p.mcnemar_p, p.iterations_ratio_median, p.cpu_ratio_median,
                p.cpu_ratio_median_all);
    results["paired/" + a + "-" + b] = {
        {"both_ok", p.both_ok},         {"only_a_ok", p.only_a_ok},
        {"only_b_ok", p.only_b_ok},     {"mcnemar_p", p.mcnemar_p},
        {"iterations_ratio_median", p.iterations_ratio_median},
        {"cpu_ratio_median", p.cpu_ratio_median}};
  }
  paired.Close();
}

// by_condition.csv (one column per box and quantity, one row per condition) and the plot.
void WritePlot(common::RunContext& ctx, const BoxValidateSetup& setup,
               const std::vector<std::vector<SolveRecord>>& records) {
  std::vector<std::string> cols;
  for (const char* q : {"iterations", "cpu_time", "ok"})
    for (const BoxCase& bc : setup.boxes) cols.push_back(std::string(q) + "_" + bc.name);
  common::CsvWriter w(ctx.OutputPath("by_condition.csv"), cols);
  const size_t n = records.front().size();
  for (size_t i = 0; i < n; ++i) {
    std::vector<double> v;
    for (const auto& by_box : records) v.push_back(by_box[i].iterations);
    for (const auto& by_box : records) v.push_back(by_box[i].cpu);
    for (const auto& by_box : records) v.push_back(by_box[i].ok ? 1.0 : 0.0);
    w.WriteRow(v);
  }
  w.Close();
  std::string names;
  for (const BoxCase& bc : setup.boxes) names += (names.empty() ? "" : " ") + bc.name;
  const std::string vars =
      "title_text = " +
      report::GnuplotQuote("landkit box-validate: " + std::to_string(n) + " Table 1 conditions, start " +
                           solvers::StartKindName(setup.start) + ", same budget") +
      "\nboxes = " + std::to_string(setup.boxes.size()) + "\nbox_names = " + report::GnuplotQuote(names) + "\n";
  report::GnuplotRenderer renderer(report::GnuplotOptions{"gnuplot", 1500, 550});
  RenderPlotTemplate(ctx, renderer, "reports/box_validate.gp", "box_validate.png", vars);
}

}  // namespace

int RunBoxValidateCommand(const BoxValidateOptions& opt, const CliSession& session) {
  // Load.
  const BoxValidateSetup setup = LoadSetup(opt);
  common::RunContext ctx = MakeRunContext("box-validate", opt.common, session);
  // Stream 0 of the seed: the Table 1 sample of `bench-solve` with the same --sample / --seed.
  const std::vector<solvers::FallCondition> conditions =
      SampleConditions(Table1Ranges(), opt.sample, ctx.MakeRng(0)());

  // Compute.
  ctx.EnsureOutDir();  // before the long part: a bad --out fails at once
  const std::vector<std::vector<SolveRecord>> records = SolveAll(setup, conditions);
  std::vector<BoxSummary> summaries;
  for (const auto& by_box : records) summaries.push_back(Summarize(by_box));
  std::vector<PairedComparison> pairs;
  for (const auto& [a, b] : kPairs) pairs.push_back(Compare(a, b, records[a], records[b]));

  // Write.
  WriteValidateCsv(ctx, setup, records);
  nlohmann::json results = nlohmann::json::object();
  WriteSummaries(ctx, setup, opt, summaries, results);
  WritePaired(ctx, setup, pairs, results);
  WritePlot(ctx, setup, records);

  nlohmann::json box_json = nlohmann::json::array();
  for (const BoxCase& bc : setup.boxes) {
    box_json.push_back({{"name", bc.name},
                        {"source", bc.source},
                        {"b_max_x", bc.box.b_max_x},
                        {"b_max_y", bc.box.b_max_y},
                        {"v_max", bc.box.v_max},
                        {"velocity_adaptive", bc.box.velocity_adaptive}});
  }
  ctx.manifest().results = results;
  ctx.WriteManifestFile({{"sample", opt.sample},
                         {"start", solvers::StartKindName(setup.start)},
                         {"budget", opt.budget},
                         {"cpu_budget", opt.cpu_budget},
                         {"boxes", box_json},
                         {"robot_dir", setup.robot_dir.string()},
                         {"nlp_source", setup.nlp_source},
                         {"nlp", NlpOptionsToJson(setup.nlp)},
                         {"ipopt", IpoptOptionsToJson(setup.ipopt)},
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
  sub->add_option("--start", opt->start, "cold or two_stage")->capture_default_str();
  sub->add_option("--budget", opt->budget, "budget per solve, s")->capture_default_str();
  sub->add_flag("--cpu-budget", opt->cpu_budget,
                "count the budget in solver-thread CPU time (shared, overloaded machines)");
  sub->add_option("--robot", opt->robot_dir, "robot directory (URDF + robot.yaml)");
  sub->callback([opt, &session] { session.exit_code = RunBoxValidateCommand(*opt, session); });
}

}  // namespace landkit::analyses

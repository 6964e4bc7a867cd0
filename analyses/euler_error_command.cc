#include "analyses/euler_error_command.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "analyses/bench_solve_command.h"
#include "analyses/commands.h"
#include "analyses/solve_command.h"
#include "plant/robot_loader.h"
#include "plant/srbm_params.h"
#include "solvers/landing_solver.h"
#include "toolkit/common/csv_writer.h"
#include "toolkit/common/progress.h"
#include "toolkit/integrate/plan_rollout.h"
#include "toolkit/report/gnuplot.h"

namespace landkit::analyses {
namespace {

using integrate::InputHold;
using integrate::KnotError;
using integrate::RolloutMode;

constexpr const char* kDefaultRobotDir = "data/robots/mini_cheetah";
const std::vector<int> kSubsteps = {1, 2, 4, 8};

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// One plan to analyse and what was found.
struct PlanCase {
  int id = 0;
  std::string transcription;
  int index = 0;                // condition index (or file index for --plans)
  std::string source;           // condition text or file path
  solvers::FallCondition condition;
  bool has_condition = false;
  std::string status = "converged";
  bool checker_ok = true;
  integrate::PlanArrays plan;
  bool analysed = false;
};

// The rollout variants of the SRBM analysis, in CSV column order.
struct Variant {
  const char* name;
  InputHold hold;
  RolloutMode mode;
};
const std::vector<Variant> kVariants = {
    {"zoh_open", InputHold::kZeroOrder, RolloutMode::kOpenLoop},
    {"zoh_interval", InputHold::kZeroOrder, RolloutMode::kPerInterval},
    {"linear_open", InputHold::kLinear, RolloutMode::kOpenLoop},
    {"linear_interval", InputHold::kLinear, RolloutMode::kPerInterval},
};

struct PlanAnalysis {
  std::vector<integrate::SrbmRolloutResult> srbm;  // per kVariants
  integrate::ConvergenceResult euler, rk4;
  // full: the rollout (open loop, forces at the model's feet); full_interval: the same
  // restarted from the plan's knot every interval (one-interval error, no accumulation);
  // full_footholds: open loop with the forces at the plan's footholds (no foot feedback).
  integrate::FullPlantRolloutResult full, full_interval, full_footholds;
  bool has_srbm = false, has_conv = false, has_full = false;
  double seconds_srbm = 0.0;
};

integrate::PlanArrays ToArrays(const solvers::LandingPlan& p) {
  integrate::PlanArrays a;
  a.t = p.t;
  a.x = p.x;
  a.c = p.c;
  a.f = p.f;
  if (p.q.cols() == p.c.cols() && p.q.cwiseAbs().maxCoeff() > 0.0) a.q = p.q;
  return a;
}

double MaxOf(const std::vector<KnotError>& e, double KnotError::*field) {
  double m = 0.0;
  for (const KnotError& k : e) m = std::isfinite(k.*field) ? std::max(m, k.*field) : NAN;
  return m;
}

std::string TranscriptionOfSolveDir(const std::filesystem::path& dir) {
  std::ifstream in(dir / "manifest.json");
  if (!in) return "unknown";
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    return j.at("config").at("nlp").at("transcription").get<std::string>();
  } catch (const std::exception&) {
    return "unknown";
  }
}

}  // namespace

int RunEulerErrorCommand(const EulerErrorOptions& opt, const CliSession& session) {
  if (opt.sample < 1) throw common::ConfigError("--sample", std::to_string(opt.sample), "must be >= 1");
  if (opt.repeat < 0) throw common::ConfigError("--repeat", std::to_string(opt.repeat), "must be >= 0");
  if (!(opt.rtol > 0) || !(opt.atol >= 0))
    throw common::ConfigError("--rtol/--atol", "", "rtol must be > 0 and atol >= 0");
  bool do_srbm = false, do_conv = false, do_full = false;
  for (const std::string& a : SplitList(opt.analyses)) {
    if (a == "srbm") do_srbm = true;
    else if (a == "convergence") do_conv = true;
    else if (a == "full") do_full = true;
    else throw common::ConfigError("--analyses", a, "expected srbm, convergence, full");
  }
  const std::optional<integrate::Method> srbm_method = integrate::MethodFromString(opt.method);
  if (!srbm_method) throw common::ConfigError("--method", opt.method, "expected cvode-adams, cvode-bdf, arkode-erk");
  common::RunContext ctx = MakeRunContext("euler-error", opt.common, session);

  const std::filesystem::path robot_dir = opt.robot_dir.empty()
                                              ? ResolveDefaultDataPath(kDefaultRobotDir)
                                              : std::filesystem::path(opt.robot_dir);
  const plant::RobotModel model = plant::LoadRobotModel(robot_dir.string());
  const plant::SrbmParams srbm = plant::MakeSrbmParams(model);

  // ---- Plans ----
  std::vector<PlanCase> cases;
  std::vector<std::string> transcription_names;
  double solve_seconds = 0.0;
  if (!opt.plans_dir.empty()) {
    std::vector<std::filesystem::path> files;
    std::error_code ec;
    if (!std::filesystem::is_directory(opt.plans_dir, ec))
      throw common::ConfigError("--plans", opt.plans_dir, "not a directory");
    for (const auto& e : std::filesystem::recursive_directory_iterator(opt.plans_dir)) {
      if (e.is_regular_file() && e.path().filename() == "knots.csv") files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    if (files.empty()) throw common::ConfigError("--plans", opt.plans_dir, "no knots.csv found");
    for (size_t i = 0; i < files.size(); ++i) {
      PlanCase pc;
      pc.index = static_cast<int>(i);
      pc.source = files[i].string();
      pc.transcription = TranscriptionOfSolveDir(files[i].parent_path());
      pc.plan = ToArrays(ReadKnotsCsv(files[i]));
      cases.push_back(std::move(pc));
    }
  } else {
    std::string nlp_source;
    const solvers::LandingNlpOptions base =
        ResolveNlpOptions(opt.common.config_path, "", "", &nlp_source);
    std::vector<solvers::Transcription> trs;
    for (const std::string& t : SplitList(opt.transcriptions))
      trs.push_back(solvers::ParseTranscription(t));
    if (trs.empty()) throw common::ConfigError("--transcriptions", opt.transcriptions, "empty list");
    solvers::IpoptOptions ipopt = solvers::LandingIpoptDefaults();
    // Counted in solver-thread CPU time: on a shared, loaded machine a wall-clock budget
    // measures the neighbours and rejects plans that converge (bench_solve's --cpu-budget).
    ipopt.wall_time_budget = opt.budget;
    ipopt.budget_on_cpu_time = true;
    ipopt.Validate();
    const std::vector<solvers::FallCondition> conditions =
        SampleConditions(Table1Ranges(), opt.sample, ctx.MakeRng(0)());
    common::Progress progress("euler-error solve", conditions.size() * trs.size());
    const double t0 = Now();
    for (const solvers::Transcription tr : trs) {
      solvers::LandingNlpOptions o = base;
      o.transcription = tr;
      solvers::LandingSolver solver(model, srbm, o, ipopt);
      for (size_t i = 0; i < conditions.size(); ++i) {
        const solvers::LandingSolveResult r =
            solver.Solve(conditions[i], solvers::StartKind::kTwoStage);
        PlanCase pc;
        pc.transcription = solvers::TranscriptionName(tr);
        pc.index = static_cast<int>(i);
        pc.condition = conditions[i];
        pc.has_condition = true;
        pc.status = solvers::SolveStatusName(r.status);
        pc.checker_ok = r.check.ok;
        pc.analysed = r.status == solvers::SolveStatus::kConverged ||
                      r.status == solvers::SolveStatus::kAcceptable;
        pc.plan = ToArrays(r.plan);
        cases.push_back(std::move(pc));
        progress.Increment();
      }
    }
    progress.Finish();
    solve_seconds = Now() - t0;
    ctx.AddTiming("solve", solve_seconds);
  }
  for (size_t i = 0; i < cases.size(); ++i) {
    cases[i].id = static_cast<int>(i);
    if (!opt.plans_dir.empty()) cases[i].analysed = true;
    if (std::find(transcription_names.begin(), transcription_names.end(),
                  cases[i].transcription) == transcription_names.end())
      transcription_names.push_back(cases[i].transcription);
  }

  // ---- Analysis ----
  integrate::IntegratorOptions srbm_opt;
  srbm_opt.method = *srbm_method;
  srbm_opt.rtol = opt.rtol;
  srbm_opt.atol = opt.atol;
  integrate::IntegratorOptions full_opt = srbm_opt;
  full_opt.method = integrate::Method::kCvodeBdf;
  integrate::Integrator srbm_integrator(12, srbm_opt);
  integrate::Integrator full_integrator(integrate::kFullPlantStateSize, full_opt);

  const auto analyse_srbm = [&](const PlanCase& pc, PlanAnalysis* a) {
    a->srbm.clear();
    for (const Variant& v : kVariants)
      a->srbm.push_back(integrate::RolloutSrbm(srbm, pc.plan, v.hold, v.mode, srbm_integrator));
    a->has_srbm = true;
  };

  std::vector<PlanAnalysis> results(cases.size());
  {
    common::Progress progress("euler-error analyse", cases.size());
    for (size_t i = 0; i < cases.size(); ++i) {
      PlanCase& pc = cases[i];
      PlanAnalysis& a = results[i];
      if (pc.analysed) {
        const double t0 = Now();
        if (do_srbm || do_conv) analyse_srbm(pc, &a);
        a.seconds_srbm = Now() - t0;
        if (do_conv && a.srbm[0].ok()) {
          a.euler = integrate::ConvergenceStudy(srbm, pc.plan, integrate::FixedStepMethod::kForwardEuler,
                                                kSubsteps, a.srbm[0].x);
          a.rk4 = integrate::ConvergenceStudy(srbm, pc.plan, integrate::FixedStepMethod::kRk4,
                                              kSubsteps, a.srbm[0].x);
          a.has_conv = true;
        }
        if (do_full && pc.plan.q.cols() > 0) {
          a.full = integrate::RolloutFullPlant(model, pc.plan, full_integrator);
          integrate::FullPlantOptions fo;
          fo.mode = RolloutMode::kPerInterval;
          a.full_interval = integrate::RolloutFullPlant(model, pc.plan, full_integrator, fo);
          fo = integrate::FullPlantOptions{};
          fo.force_point = integrate::ForcePoint::kPlanFootholds;
          fo.detect_events = false;
          a.full_footholds = integrate::RolloutFullPlant(model, pc.plan, full_integrator, fo);
          a.has_full = true;
        }
      }
      progress.Increment();
    }
    progress.Finish();
  }

  // Timing of the SRBM analysis alone (four rollouts + both convergence studies), repeated.
  nlohmann::json timing = nlohmann::json::object();
  {
    int analysed = 0;
    for (const PlanCase& pc : cases) analysed += pc.analysed ? 1 : 0;
    if (opt.repeat > 0 && analysed > 0) {
      common::Progress progress("euler-error repeat", static_cast<size_t>(opt.repeat) * analysed);
      const double t0 = Now();
      const std::clock_t cpu0 = std::clock();
      long count = 0;
      for (int r = 0; r < opt.repeat; ++r) {
        for (const PlanCase& pc : cases) {
          if (!pc.analysed) continue;
          PlanAnalysis a;
          analyse_srbm(pc, &a);
          integrate::ConvergenceStudy(srbm, pc.plan, integrate::FixedStepMethod::kForwardEuler,
                                      kSubsteps, a.srbm[0].x);
          integrate::ConvergenceStudy(srbm, pc.plan, integrate::FixedStepMethod::kRk4, kSubsteps,
                                      a.srbm[0].x);
          ++count;
          progress.Increment();
        }
      }
      progress.Finish();
      const double dt = Now() - t0;
      // Process CPU time as well: on a shared machine the wall clock includes waiting.
      const double cpu = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
      timing = {{"plans_analysed", count}, {"seconds", dt}, {"plans_per_second", count / dt},
                {"seconds_per_1000_plans", 1000.0 * dt / count}, {"cpu_seconds", cpu},
                {"cpu_seconds_per_1000_plans", 1000.0 * cpu / count}};
      ctx.AddTiming("repeat_srbm_analysis", dt);
      std::cout << "SRBM analysis (4 rollouts + Euler/RK4 convergence): " << count
                << " plans in " << dt << " s wall, " << cpu << " s CPU (" << 1000.0 * dt / count
                << " s wall, " << 1000.0 * cpu / count << " s CPU per 1000 plans)\n";
    }
  }

  // ---- Outputs ----
  ctx.EnsureOutDir();
  {
    std::vector<std::string> cols = {"plan", "transcription", "k", "t"};
    for (const Variant& v : kVariants)
      for (const char* q : {"position", "orientation", "velocity", "omega"})
        cols.push_back(std::string(v.name) + "_" + q);
    for (const char* q : {"position", "orientation", "velocity", "omega"})
      cols.push_back(std::string("full_") + q);
    for (const char* q : {"position", "orientation", "velocity", "omega"})
      cols.push_back(std::string("full_interval_") + q);
    for (const char* q : {"position", "orientation", "velocity", "omega"})
      cols.push_back(std::string("full_footholds_") + q);
    for (const char* q : {"position", "orientation", "velocity", "omega"})
      cols.push_back(std::string("euler_self_") + q);
    common::CsvWriter csv(ctx.OutputPath("knot_errors.csv"), cols);
    for (size_t i = 0; i < cases.size(); ++i) {
      const PlanCase& pc = cases[i];
      const PlanAnalysis& a = results[i];
      if (!pc.analysed || !a.has_srbm) continue;
      for (int k = 0; k < pc.plan.NumKnots(); ++k) {
        std::vector<common::CsvCell> row = {static_cast<std::int64_t>(pc.id), pc.transcription,
                                            static_cast<std::int64_t>(k), pc.plan.t[k]};
        const auto push = [&row](const KnotError& e) {
          row.push_back(e.position), row.push_back(e.orientation), row.push_back(e.velocity),
              row.push_back(e.omega);
        };
        for (const auto& s : a.srbm) push(s.error[k]);
        push(a.has_full ? a.full.error[k] : KnotError{NAN, NAN, NAN, NAN});
        push(a.has_full ? a.full_interval.error[k] : KnotError{NAN, NAN, NAN, NAN});
        push(a.has_full ? a.full_footholds.error[k] : KnotError{NAN, NAN, NAN, NAN});
        // One forward-Euler step from the plan's previous knot: zero for a forward-Euler plan
        // up to the NLP's constraint tolerance; the transcription's own gap for the others.
        if (k == 0) {
          push(KnotError{});
        } else {
          integrate::PlanArrays one;
          one.t = {pc.plan.t[k - 1], pc.plan.t[k]};
          one.x = pc.plan.x.middleCols(k - 1, 2);
          one.c = pc.plan.c.col(k - 1);
          one.f = pc.plan.f.col(k - 1);
          const integrate::Matrix12X e1 = integrate::DiscretizeSrbm(
              srbm, one, integrate::FixedStepMethod::kForwardEuler, 1);
          push(integrate::StateError(pc.plan.x.col(k), e1.col(1)));
        }
        csv.WriteRow(row);
      }
    }
    csv.Close();
  }

  // Per-plan summary.
  struct Metric {
    std::string name;
    std::map<std::string, std::vector<double>> by_tr;
  };
  std::vector<std::string> metric_names = {
      "final_position_zoh_open", "final_orientation_zoh_open", "final_velocity_zoh_open",
      "final_omega_zoh_open", "max_orientation_zoh_interval", "max_position_zoh_interval",
      "final_position_linear_open", "final_orientation_linear_open",
      "max_orientation_linear_interval", "euler_order", "rk4_order",
      "final_position_full", "final_orientation_full", "max_orientation_full",
      "max_position_full_interval", "max_orientation_full_interval",
      "final_position_full_footholds", "final_orientation_full_footholds",
      "euler_self_max_orientation"};
  std::map<std::string, Metric> metrics;
  for (const auto& m : metric_names) metrics[m].name = m;
  {
    std::vector<std::string> cols = {"plan", "transcription", "index", "source", "status",
                                     "checker_ok", "analysed", "roll", "pitch", "yaw", "wx",
                                     "wy", "wz", "vx", "vy", "vz"};
    for (const auto& m : metric_names) cols.push_back(m);
    cols.insert(cols.end(), {"full_status", "touchdown_fr", "touchdown_fl", "touchdown_hr",
                             "touchdown_hl", "foot_events", "seconds_srbm"});
    common::CsvWriter csv(ctx.OutputPath("plans.csv"), cols);
    for (size_t i = 0; i < cases.size(); ++i) {
      const PlanCase& pc = cases[i];
      const PlanAnalysis& a = results[i];
      const int n = pc.plan.NumKnots();
      std::map<std::string, double> v;
      for (const auto& m : metric_names) v[m] = NAN;
      if (pc.analysed && a.has_srbm) {
        v["final_position_zoh_open"] = a.srbm[0].error[n - 1].position;
        v["final_orientation_zoh_open"] = a.srbm[0].error[n - 1].orientation;
        v["final_velocity_zoh_open"] = a.srbm[0].error[n - 1].velocity;
        v["final_omega_zoh_open"] = a.srbm[0].error[n - 1].omega;
        v["max_orientation_zoh_interval"] = MaxOf(a.srbm[1].error, &KnotError::orientation);
        v["max_position_zoh_interval"] = MaxOf(a.srbm[1].error, &KnotError::position);
        v["final_position_linear_open"] = a.srbm[2].error[n - 1].position;
        v["final_orientation_linear_open"] = a.srbm[2].error[n - 1].orientation;
        v["max_orientation_linear_interval"] = MaxOf(a.srbm[3].error, &KnotError::orientation);
        double self = 0.0;
        for (int k = 1; k < n; ++k) {
          integrate::PlanArrays one;
          one.t = {pc.plan.t[k - 1], pc.plan.t[k]};
          one.x = pc.plan.x.middleCols(k - 1, 2);
          one.c = pc.plan.c.col(k - 1);
          one.f = pc.plan.f.col(k - 1);
          const integrate::Matrix12X e1 = integrate::DiscretizeSrbm(
              srbm, one, integrate::FixedStepMethod::kForwardEuler, 1);
          self = std::max(self, integrate::StateError(pc.plan.x.col(k), e1.col(1)).orientation);
        }
        v["euler_self_max_orientation"] = self;
      }
      if (a.has_conv) {
        v["euler_order"] = a.euler.order;
        v["rk4_order"] = a.rk4.order;
      }
      std::array<double, 4> td = {NAN, NAN, NAN, NAN};
      if (a.has_full) {
        v["final_position_full"] = a.full.error[n - 1].position;
        v["final_orientation_full"] = a.full.error[n - 1].orientation;
        v["max_orientation_full"] = MaxOf(a.full.error, &KnotError::orientation);
        v["max_position_full_interval"] = MaxOf(a.full_interval.error, &KnotError::position);
        v["max_orientation_full_interval"] =
            MaxOf(a.full_interval.error, &KnotError::orientation);
        v["final_position_full_footholds"] = a.full_footholds.error[n - 1].position;
        v["final_orientation_full_footholds"] = a.full_footholds.error[n - 1].orientation;
        for (const integrate::FootEvent& e : a.full.events)
          if (e.direction < 0 && std::isnan(td[e.leg])) td[e.leg] = e.t;
      }
      if (pc.analysed) {
        for (const auto& m : metric_names) metrics[m].by_tr[pc.transcription].push_back(v[m]);
      }
      const solvers::FallCondition& c = pc.condition;
      std::vector<common::CsvCell> row = {
          static_cast<std::int64_t>(pc.id), pc.transcription, static_cast<std::int64_t>(pc.index),
          pc.source, pc.status, static_cast<std::int64_t>(pc.checker_ok),
          static_cast<std::int64_t>(pc.analysed)};
      for (int j = 0; j < 3; ++j) row.push_back(pc.has_condition ? c.rpy(j) : NAN);
      for (int j = 0; j < 3; ++j) row.push_back(pc.has_condition ? c.omega_B(j) : NAN);
      for (int j = 0; j < 3; ++j) row.push_back(pc.has_condition ? c.v_W(j) : NAN);
      for (const auto& m : metric_names) row.push_back(v[m]);
      row.push_back(a.has_full ? std::string(integrate::ToString(a.full.status)) : std::string("none"));
      for (double t : td) row.push_back(t);
      row.push_back(static_cast<std::int64_t>(a.has_full ? a.full.events.size() : 0));
      row.push_back(a.seconds_srbm);
      csv.WriteRow(row);
    }
    csv.Close();
  }

  // Convergence rows.
  {
    common::CsvWriter csv(ctx.OutputPath("convergence.csv"),
                          {"plan", "transcription", "method", "substeps", "h_scale", "max_error",
                           "final_position", "final_orientation", "order"});
    for (size_t i = 0; i < cases.size(); ++i) {
      if (!results[i].has_conv) continue;
      for (const integrate::ConvergenceResult* cr : {&results[i].euler, &results[i].rk4}) {
        for (const auto& p : cr->points) {
          csv.WriteRow({static_cast<std::int64_t>(cases[i].id), cases[i].transcription,
                        std::string(integrate::ToString(cr->method)),
                        static_cast<std::int64_t>(p.substeps), p.h_scale, p.max_error,
                        p.final_error.position, p.final_error.orientation, cr->order});
        }
      }
    }
    csv.Close();
  }

  // The chosen plan's time series and convergence, and the histogram.
  int chosen = -1;
  for (size_t i = 0; i < cases.size(); ++i) {
    if (!cases[i].analysed || !results[i].has_srbm) continue;
    if (opt.plot_plan < 0 || cases[i].id == opt.plot_plan) {
      chosen = static_cast<int>(i);
      break;
    }
  }
  report::GnuplotRenderer gnuplot;
  nlohmann::json plots = nlohmann::json::array();
  const auto note_plot = [&](const report::PlotResult& pr, const std::string& name) {
    if (pr.status == report::PlotStatus::kRendered) {
      ctx.manifest().outputs.push_back(name + ".png");
      ctx.manifest().outputs.push_back(name + ".gp");
      plots.push_back(name + ".png");
    } else if (pr.status == report::PlotStatus::kFailed) {
      std::cerr << "landkit euler-error: warning: plot " << name << " failed: " << pr.message
                << "\n";
    }
  };
  if (chosen >= 0) {
    const PlanCase& pc = cases[chosen];
    const PlanAnalysis& a = results[chosen];
    const std::filesystem::path csv_path = ctx.OutputPath("error_vs_t.csv");
    {
      common::CsvWriter csv(csv_path,
                            {"t", "srbm_euler_interval_position", "srbm_euler_interval_orientation",
                             "srbm_continuous_position", "srbm_continuous_orientation",
                             "srbm_linear_position", "srbm_linear_orientation",
                             "full_plant_position", "full_plant_orientation",
                             "full_plant_interval_position", "full_plant_interval_orientation",
                             "full_plant_footholds_position", "full_plant_footholds_orientation"},
                            common::CsvKind::kTimeSeries);
      for (int k = 0; k < pc.plan.NumKnots(); ++k) {
        const KnotError none{NAN, NAN, NAN, NAN};
        const KnotError f = a.has_full ? a.full.error[k] : none;
        const KnotError fi = a.has_full ? a.full_interval.error[k] : none;
        const KnotError fh = a.has_full ? a.full_footholds.error[k] : none;
        csv.WriteRow({pc.plan.t[k], a.srbm[1].error[k].position, a.srbm[1].error[k].orientation,
                      a.srbm[0].error[k].position, a.srbm[0].error[k].orientation,
                      a.srbm[2].error[k].position, a.srbm[2].error[k].orientation, f.position,
                      f.orientation, fi.position, fi.orientation, fh.position, fh.orientation});
      }
      csv.Close();
    }
    const std::string title = "plan " + std::to_string(pc.id) + " (" + pc.transcription + ")";
    std::string body =
        "set datafile separator ','\nset key autotitle columnhead left top opaque box font ',8'\n"
        "set grid\n"
        "set multiplot layout 1,2 title " + report::GnuplotQuote("SRBM " + title +
        ": true dynamics vs plan knots") + "\n"
        "set xlabel 't [s]'\nset ylabel 'orientation error [rad]'\n"
        "plot 'error_vs_t.csv' u 1:3 w lp t 'SRBM one interval (Euler local)', "
        "'' u 1:5 w lp t 'SRBM continuous, open loop', '' u 1:7 w lp t 'SRBM linear inputs, open loop', "
        "'' u 1:9 w lp t 'full plant, open loop', '' u 1:11 w lp t 'full plant one interval', "
        "'' u 1:13 w lp t 'full plant, forces at plan footholds'\n"
        "set ylabel 'position error [m]'\n"
        "plot 'error_vs_t.csv' u 1:2 w lp t 'SRBM one interval (Euler local)', "
        "'' u 1:4 w lp t 'SRBM continuous, open loop', '' u 1:6 w lp t 'SRBM linear inputs, open loop', "
        "'' u 1:8 w lp t 'full plant, open loop', '' u 1:10 w lp t 'full plant one interval', "
        "'' u 1:12 w lp t 'full plant, forces at plan footholds'\nunset multiplot\n";
    note_plot(gnuplot.RenderPng(ctx.out_dir() / "error_vs_t.png", body), "error_vs_t");

    if (a.has_conv) {
      {
        common::CsvWriter csv(ctx.OutputPath("error_vs_dt.csv"),
                              {"h_scale", "euler_max_error", "rk4_max_error", "first_order_ref"});
        for (size_t j = 0; j < a.euler.points.size(); ++j) {
          const double h = a.euler.points[j].h_scale;
          csv.WriteRow({h, a.euler.points[j].max_error, a.rk4.points[j].max_error,
                        a.euler.points[0].max_error * h});
        }
        csv.Close();
      }
      std::ostringstream t;
      t << "set datafile separator ','\nset logscale xy\nset grid\nset key left top\n"
        << "set format y '%.0e'\n"
        << "set title " << report::GnuplotQuote(title + ": Euler order " +
                                               std::to_string(a.euler.order) + ", RK4 order " +
                                               std::to_string(a.rk4.order)) << "\n"
        << "set xlabel 'step / plan dt'\nset ylabel 'max knot state error'\n"
        << "plot 'error_vs_dt.csv' u 1:2 skip 1 w lp t 'forward Euler', '' u 1:3 skip 1 w lp t 'RK4', "
        << "'' u 1:4 skip 1 w l dt 2 t 'slope 1'\n";
      note_plot(gnuplot.RenderPng(ctx.out_dir() / "error_vs_dt.png", t.str()), "error_vs_dt");
    }
  }
  {
    // Histogram of the open-loop final orientation error (zero-order hold), per transcription.
    std::vector<double> all;
    for (const auto& [tr, vals] : metrics["final_orientation_zoh_open"].by_tr)
      for (double x : vals) if (std::isfinite(x)) all.push_back(x);
    const int bins = 20;
    const double top = all.empty() ? 1.0 : std::max(1e-12, *std::max_element(all.begin(), all.end()));
    std::vector<std::string> cols = {"bin_center"};
    for (const auto& tr : transcription_names) {
      std::string c = "count_" + tr;
      for (char& ch : c) if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      cols.push_back(c);
    }
    common::CsvWriter csv(ctx.OutputPath("final_error_hist.csv"), cols);
    for (int b = 0; b < bins; ++b) {
      std::vector<double> row = {(b + 0.5) * top / bins};
      for (const auto& tr : transcription_names) {
        int count = 0;
        for (double x : metrics["final_orientation_zoh_open"].by_tr[tr]) {
          if (!std::isfinite(x)) continue;
          const int bin = std::min(bins - 1, static_cast<int>(x / top * bins));
          count += bin == b ? 1 : 0;
        }
        row.push_back(count);
      }
      csv.WriteRow(row);
    }
    csv.Close();
    std::ostringstream t;
    t << "set datafile separator ','\nset style data histograms\nset style fill solid 0.6\n"
      << "set key autotitle columnhead\nset grid\nset boxwidth " << 0.9 * top / bins / std::max<size_t>(1, transcription_names.size()) << "\n"
      << "set title 'final orientation error, continuous SRBM open loop vs plan'\n"
      << "set xlabel 'angle of R_plan^T R_true at t_N [rad]'\nset ylabel 'plans'\n"
      << "plot ";
    for (size_t j = 0; j < transcription_names.size(); ++j) {
      const double shift = (static_cast<double>(j) - 0.5 * (transcription_names.size() - 1)) *
                           0.9 * top / bins / transcription_names.size();
      t << (j ? ", " : "") << "'final_error_hist.csv' u ($1+" << shift << "):" << j + 2
        << " w boxes t " << report::GnuplotQuote(transcription_names[j]);
    }
    t << "\n";
    note_plot(gnuplot.RenderPng(ctx.out_dir() / "final_error_hist.png", t.str()), "final_error_hist");
  }

  // summary.json: per transcription, distribution of every metric and the worst cases.
  nlohmann::json summary;
  int analysed_total = 0;
  for (const PlanCase& pc : cases) analysed_total += pc.analysed ? 1 : 0;
  summary["plans"] = cases.size();
  summary["analysed"] = analysed_total;
  summary["solve_seconds"] = solve_seconds;
  summary["srbm_integrator"] = {{"method", opt.method}, {"rtol", opt.rtol}, {"atol", opt.atol}};
  summary["timing"] = timing;
  nlohmann::json per_tr = nlohmann::json::object();
  for (const auto& tr : transcription_names) {
    nlohmann::json j;
    int n = 0, total = 0;
    for (const PlanCase& pc : cases) {
      if (pc.transcription != tr) continue;
      ++total;
      n += pc.analysed ? 1 : 0;
    }
    j["plans"] = total;
    j["analysed"] = n;
    for (const auto& m : metric_names) {
      const std::vector<double>& v = metrics[m].by_tr[tr];
      j[m] = {{"median", Percentile(v, 50)}, {"p90", Percentile(v, 90)}, {"max", Percentile(v, 100)}};
    }
    std::vector<std::pair<double, int>> worst;
    for (size_t i = 0; i < cases.size(); ++i) {
      if (cases[i].transcription != tr || !results[i].has_srbm) continue;
      const int nk = cases[i].plan.NumKnots();
      worst.push_back({results[i].srbm[0].error[nk - 1].orientation, static_cast<int>(i)});
    }
    std::sort(worst.begin(), worst.end(), [](auto& a, auto& b) {
      return (std::isfinite(a.first) ? a.first : 1e300) > (std::isfinite(b.first) ? b.first : 1e300);
    });
    nlohmann::json wl = nlohmann::json::array();
    for (size_t w = 0; w < worst.size() && w < 5; ++w) {
      const PlanCase& pc = cases[worst[w].second];
      const PlanAnalysis& a = results[worst[w].second];
      const int nk = pc.plan.NumKnots();
      nlohmann::json e = {{"plan", pc.id}, {"index", pc.index},
                          {"final_orientation_zoh_open", a.srbm[0].error[nk - 1].orientation},
                          {"final_position_zoh_open", a.srbm[0].error[nk - 1].position}};
      if (pc.has_condition) e["condition"] = ConditionToJson(pc.condition);
      else e["source"] = pc.source;
      wl.push_back(e);
    }
    j["worst_final_orientation"] = wl;
    per_tr[tr] = j;
    // Short stdout summary.
    const auto med = [&](const std::string& m) { return Percentile(metrics[m].by_tr[tr], 50); };
    const auto mx = [&](const std::string& m) { return Percentile(metrics[m].by_tr[tr], 100); };
    std::printf(
        "%-17s %3d/%3d plans | SRBM open-loop final pos %.3g/%.3g m, orient %.3g/%.3g rad | "
        "1-interval orient %.3g/%.3g rad | full plant final pos %.3g/%.3g m, orient %.3g/%.3g rad "
        "(1-interval %.3g/%.3g rad, at footholds %.3g/%.3g rad) | Euler order %.3g (median/max)\n",
        tr.c_str(), n, total, med("final_position_zoh_open"), mx("final_position_zoh_open"),
        med("final_orientation_zoh_open"), mx("final_orientation_zoh_open"),
        med("max_orientation_zoh_interval"), mx("max_orientation_zoh_interval"),
        med("final_position_full"), mx("final_position_full"), med("final_orientation_full"),
        mx("final_orientation_full"), med("max_orientation_full_interval"),
        mx("max_orientation_full_interval"), med("final_orientation_full_footholds"),
        mx("final_orientation_full_footholds"), med("euler_order"));
  }
  summary["transcriptions"] = per_tr;
  summary["plots"] = plots;
  {
    std::ofstream out(ctx.OutputPath("summary.json"));
    out << summary.dump(2) << "\n";
    if (!out) throw common::ConfigError("summary.json", "write", "I/O error");
  }
  ctx.manifest().results = summary;
  ctx.WriteManifestFile({{"plans_dir", opt.plans_dir},
                         {"sample", opt.sample},
                         {"transcriptions", opt.transcriptions},
                         {"analyses", opt.analyses},
                         {"rtol", opt.rtol},
                         {"atol", opt.atol},
                         {"method", opt.method},
                         {"full_plant_method", "cvode-bdf"},
                         {"substeps", kSubsteps},
                         {"repeat", opt.repeat},
                         {"budget", opt.budget},
                         {"robot_dir", robot_dir.string()}});
  std::cout << "wrote " << ctx.out_dir().string() << "\n";
  return analysed_total > 0 ? common::kExitOk : common::kExitCheckFailed;
}

void RegisterEulerErrorCommand(CLI::App& app, CliSession& session) {
  auto opt = std::make_shared<EulerErrorOptions>();
  CLI::App* sub = app.add_subcommand(
      "euler-error", "Euler-discretization and SRBM error of landing plans (SUNDIALS).");
  AddCommonOptions(*sub, opt->common);
  auto* plans = sub->add_option("--plans", opt->plans_dir,
                                "directory searched for knots.csv files of `landkit solve`");
  sub->add_option("--sample", opt->sample, "Table 1 conditions solved on the fly")
      ->capture_default_str()
      ->excludes(plans);
  sub->add_option("--transcriptions", opt->transcriptions, "comma list of NLP transcriptions")
      ->capture_default_str();
  sub->add_option("--analyses", opt->analyses, "comma list of srbm, convergence, full")
      ->capture_default_str();
  sub->add_option("--rtol", opt->rtol, "integrator relative tolerance")->capture_default_str();
  sub->add_option("--atol", opt->atol, "integrator absolute tolerance")->capture_default_str();
  sub->add_option("--method", opt->method, "SRBM integrator: cvode-adams, cvode-bdf, arkode-erk")
      ->capture_default_str();
  sub->add_option("--repeat", opt->repeat,
                  "re-run the SRBM analysis of the plans this many times (timing)")
      ->capture_default_str();
  sub->add_option("--plot-plan", opt->plot_plan, "plan id for the time/convergence plots")
      ->capture_default_str();
  sub->add_option("--budget", opt->budget, "budget per solve, s of solver CPU time")->capture_default_str();
  sub->add_option("--robot", opt->robot_dir, "robot directory (URDF + robot.yaml)");
  sub->callback([opt, &session]() { session.exit_code = RunEulerErrorCommand(*opt, session); });
}

}  // namespace landkit::analyses

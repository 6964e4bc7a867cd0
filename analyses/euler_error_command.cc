#include "analyses/euler_error_command.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>

#include <nlohmann/json.hpp>

#include "analyses/bench_solve_command.h"
#include "analyses/commands.h"
#include "analyses/solve_command.h"
#include "plant/robot_loader.h"
#include "plant/srbm_params.h"
#include "solvers/planning/landing_solver.h"
#include "toolkit/common/csv_writer.h"
#include "toolkit/common/enum_names.h"
#include "toolkit/common/progress.h"
#include "toolkit/integrate/plan_rollout.h"
#include "toolkit/report/gnuplot.h"

// The command runs in three stages with typed records between them:
//   load     EulerErrorSetup (checked options, robot, SRBM) and PlanSet (the plans: solved on
//            the fly or read from knots.csv files);
//   compute  one PlanAnalysis per plan (rollouts, convergence studies, the one-step Euler
//            check) and its PlanMetrics (the per-plan numbers of plans.csv and summary.json);
//            the optional --repeat timing;
//   write    the CSV files, the plots (templates reports/euler_error_*.gp), summary.json and
//            the manifest.
namespace landkit::analyses {
namespace {

using integrate::InputHold;
using integrate::KnotError;
using integrate::RolloutMode;

constexpr const char* kDefaultRobotDir = "data/robots/mini_cheetah";
const std::vector<int> kSubsteps = {1, 2, 4, 8};
constexpr integrate::Method kFullPlantMethod = integrate::Method::kCvodeBdf;
const KnotError kNoError{NAN, NAN, NAN, NAN};

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// ---- records ----

// What --analyses asked for.
struct AnalysisSet {
  bool srbm = false, convergence = false, full = false;
};

// The load stage's checked inputs.
struct EulerErrorSetup {
  AnalysisSet analyses;
  integrate::Method srbm_method = integrate::Method::kCvodeAdams;
  std::filesystem::path robot_dir;
  plant::RobotModel model;
  plant::SrbmParams srbm;
};

// One plan to analyse.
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

struct PlanSet {
  std::vector<PlanCase> cases;
  std::vector<std::string> transcriptions;  // in order of first appearance
  double solve_seconds = 0.0;
  int Analysed() const {
    int n = 0;
    for (const PlanCase& pc : cases) n += pc.analysed ? 1 : 0;
    return n;
  }
};

// The four continuous SRBM rollouts of a plan.
struct SrbmRollouts {
  integrate::SrbmRolloutResult zoh_open, zoh_interval, linear_open, linear_interval;
};

// The rollout variants, in CSV column order.
struct Variant {
  const char* name;
  InputHold hold;
  RolloutMode mode;
  integrate::SrbmRolloutResult SrbmRollouts::*result;
};
constexpr Variant kVariants[] = {
    {"zoh_open", InputHold::kZeroOrder, RolloutMode::kOpenLoop, &SrbmRollouts::zoh_open},
    {"zoh_interval", InputHold::kZeroOrder, RolloutMode::kPerInterval, &SrbmRollouts::zoh_interval},
    {"linear_open", InputHold::kLinear, RolloutMode::kOpenLoop, &SrbmRollouts::linear_open},
    {"linear_interval", InputHold::kLinear, RolloutMode::kPerInterval, &SrbmRollouts::linear_interval},
};

struct PlanAnalysis {
  SrbmRollouts srbm;
  // Per knot: the plan's knot against one forward-Euler step from the previous knot (zero at
  // k = 0): zero for a forward-Euler plan up to the NLP's constraint tolerance, the
  // transcription's own gap for the others. Filled with the SRBM rollouts.
  std::vector<KnotError> euler_self;
  integrate::ConvergenceResult euler, rk4;
  // full: open loop, forces at the model's feet; full_interval: the same restarted from the
  // plan's knot every interval (one-interval error, no accumulation); full_footholds: open loop
  // with the forces at the plan's footholds (no foot feedback).
  integrate::FullPlantRolloutResult full, full_interval, full_footholds;
  bool has_srbm = false, has_conv = false, has_full = false;
  double seconds_srbm = 0.0;
};

// The per-plan numbers of plans.csv and summary.json (NaN where not computed).
struct PlanMetrics {
  double final_position_zoh_open = NAN, final_orientation_zoh_open = NAN,
         final_velocity_zoh_open = NAN, final_omega_zoh_open = NAN,
         max_orientation_zoh_interval = NAN, max_position_zoh_interval = NAN,
         final_position_linear_open = NAN, final_orientation_linear_open = NAN,
         max_orientation_linear_interval = NAN, euler_order = NAN, rk4_order = NAN,
         final_position_full = NAN, final_orientation_full = NAN, max_orientation_full = NAN,
         max_position_full_interval = NAN, max_orientation_full_interval = NAN,
         final_position_full_footholds = NAN, final_orientation_full_footholds = NAN,
         euler_self_max_orientation = NAN;
  std::array<double, 4> touchdown = {NAN, NAN, NAN, NAN};  // first foot touchdown per leg, s
};

// The metrics by name, in plans.csv column order.
struct MetricField {
  const char* name;
  double PlanMetrics::*value;
};
#define LANDKIT_METRIC(m) {#m, &PlanMetrics::m}
constexpr MetricField kMetrics[] = {
    LANDKIT_METRIC(final_position_zoh_open),       LANDKIT_METRIC(final_orientation_zoh_open),
    LANDKIT_METRIC(final_velocity_zoh_open),       LANDKIT_METRIC(final_omega_zoh_open),
    LANDKIT_METRIC(max_orientation_zoh_interval),  LANDKIT_METRIC(max_position_zoh_interval),
    LANDKIT_METRIC(final_position_linear_open),    LANDKIT_METRIC(final_orientation_linear_open),
    LANDKIT_METRIC(max_orientation_linear_interval), LANDKIT_METRIC(euler_order),
    LANDKIT_METRIC(rk4_order),                     LANDKIT_METRIC(final_position_full),
    LANDKIT_METRIC(final_orientation_full),        LANDKIT_METRIC(max_orientation_full),
    LANDKIT_METRIC(max_position_full_interval),    LANDKIT_METRIC(max_orientation_full_interval),
    LANDKIT_METRIC(final_position_full_footholds), LANDKIT_METRIC(final_orientation_full_footholds),
    LANDKIT_METRIC(euler_self_max_orientation),
};
#undef LANDKIT_METRIC

// Metric values of the analysed plans, by metric name and transcription.
using MetricTable = std::map<std::string, std::map<std::string, std::vector<double>>>;

// ---- small helpers ----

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

// The plan's knot k against one forward-Euler step from knot k - 1 (k >= 1).
KnotError OneStepEulerError(const plant::SrbmParams& srbm, const integrate::PlanArrays& plan, int k) {
  integrate::PlanArrays one;
  one.t = {plan.t[k - 1], plan.t[k]};
  one.x = plan.x.middleCols(k - 1, 2);
  one.c = plan.c.col(k - 1);
  one.f = plan.f.col(k - 1);
  const integrate::Matrix12X e1 =
      integrate::DiscretizeSrbm(srbm, one, integrate::FixedStepMethod::kForwardEuler, 1);
  return integrate::StateError(plan.x.col(k), e1.col(1));
}

void PushError(std::vector<common::CsvCell>& row, const KnotError& e) {
  row.insert(row.end(), {e.position, e.orientation, e.velocity, e.omega});
}

// ---- load ----

EulerErrorSetup LoadSetup(const EulerErrorOptions& opt) {
  if (opt.sample < 1) throw common::ConfigError("--sample", std::to_string(opt.sample), "must be >= 1");
  if (opt.repeat < 0) throw common::ConfigError("--repeat", std::to_string(opt.repeat), "must be >= 0");
  if (!(opt.rtol > 0) || !(opt.atol >= 0))
    throw common::ConfigError("--rtol/--atol", "", "rtol must be > 0 and atol >= 0");
  EulerErrorSetup s;
  for (const std::string& a : SplitList(opt.analyses)) {
    switch (common::ParseEnum(kEulerAnalysisNames, a, "--analyses")) {
      case EulerAnalysis::kSrbm: s.analyses.srbm = true; break;
      case EulerAnalysis::kConvergence: s.analyses.convergence = true; break;
      case EulerAnalysis::kFull: s.analyses.full = true; break;
    }
  }
  s.srbm_method = integrate::ParseMethod(opt.method, "--method");
  s.robot_dir = opt.robot_dir.empty() ? ResolveDefaultDataPath(kDefaultRobotDir)
                                      : std::filesystem::path(opt.robot_dir);
  s.model = plant::LoadRobotModel(s.robot_dir.string());
  s.srbm = plant::MakeSrbmParams(s.model);
  return s;
}

// Every knots.csv under `dir` (sorted), each analysed.
std::vector<PlanCase> ReadPlanFiles(const std::string& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) throw common::ConfigError("--plans", dir, "not a directory");
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().filename() == "knots.csv") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw common::ConfigError("--plans", dir, "no knots.csv found");
  std::vector<PlanCase> cases;
  for (size_t i = 0; i < files.size(); ++i) {
    PlanCase pc;
    pc.index = static_cast<int>(i);
    pc.source = files[i].string();
    pc.transcription = TranscriptionOfSolveDir(files[i].parent_path());
    pc.plan = ToArrays(ReadKnotsCsv(files[i]));
    pc.analysed = true;
    cases.push_back(std::move(pc));
  }
  return cases;
}

// The seeded Table 1 sample solved once per transcription (two-stage start); converged and
// acceptable solves are analysed.
std::vector<PlanCase> SolvePlans(const EulerErrorOptions& opt, const EulerErrorSetup& setup,
                                 common::RunContext& ctx, double* solve_seconds) {
  std::string nlp_source;
  const solvers::LandingNlpOptions base = ResolveNlpOptions(opt.common.config_path, "", "", &nlp_source);
  std::vector<solvers::Transcription> trs;
  for (const std::string& t : SplitList(opt.transcriptions)) trs.push_back(solvers::ParseTranscription(t));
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
  std::vector<PlanCase> cases;
  for (const solvers::Transcription tr : trs) {
    solvers::LandingNlpOptions o = base;
    o.transcription = tr;
    solvers::LandingSolver solver(setup.model, setup.srbm, o, ipopt);
    for (size_t i = 0; i < conditions.size(); ++i) {
      const solvers::LandingSolveResult r = solver.Solve(conditions[i], solvers::StartKind::kTwoStage);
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
  *solve_seconds = Now() - t0;
  ctx.AddTiming("solve", *solve_seconds);
  return cases;
}

PlanSet LoadPlans(const EulerErrorOptions& opt, const EulerErrorSetup& setup, common::RunContext& ctx) {
  PlanSet set;
  set.cases = opt.plans_dir.empty() ? SolvePlans(opt, setup, ctx, &set.solve_seconds)
                                    : ReadPlanFiles(opt.plans_dir);
  for (size_t i = 0; i < set.cases.size(); ++i) {
    set.cases[i].id = static_cast<int>(i);
    const std::string& tr = set.cases[i].transcription;
    if (std::find(set.transcriptions.begin(), set.transcriptions.end(), tr) == set.transcriptions.end())
      set.transcriptions.push_back(tr);
  }
  return set;
}

// ---- compute ----

// The integrators of the analyses (reused across plans).
struct Integrators {
  integrate::Integrator srbm, full;
};

std::unique_ptr<Integrators> MakeIntegrators(const EulerErrorOptions& opt, const EulerErrorSetup& setup) {
  integrate::IntegratorOptions srbm_opt;
  srbm_opt.method = setup.srbm_method;
  srbm_opt.rtol = opt.rtol;
  srbm_opt.atol = opt.atol;
  integrate::IntegratorOptions full_opt = srbm_opt;
  full_opt.method = kFullPlantMethod;
  return std::unique_ptr<Integrators>(new Integrators{
      integrate::Integrator(12, srbm_opt),
      integrate::Integrator(integrate::kFullPlantStateSize, full_opt)});
}

SrbmRollouts RolloutAllVariants(const plant::SrbmParams& srbm, const integrate::PlanArrays& plan,
                                integrate::Integrator& integrator) {
  SrbmRollouts r;
  for (const Variant& v : kVariants) r.*v.result = integrate::RolloutSrbm(srbm, plan, v.hold, v.mode, integrator);
  return r;
}

void RunConvergenceStudies(const plant::SrbmParams& srbm, const integrate::PlanArrays& plan,
                           const integrate::Matrix12X& reference, PlanAnalysis* a) {
  a->euler = integrate::ConvergenceStudy(srbm, plan, integrate::FixedStepMethod::kForwardEuler,
                                         kSubsteps, reference);
  a->rk4 = integrate::ConvergenceStudy(srbm, plan, integrate::FixedStepMethod::kRk4, kSubsteps, reference);
}

PlanAnalysis AnalysePlan(const EulerErrorSetup& setup, const PlanCase& pc, Integrators& integrators) {
  PlanAnalysis a;
  const AnalysisSet& want = setup.analyses;
  const double t0 = Now();
  if (want.srbm || want.convergence) {
    a.srbm = RolloutAllVariants(setup.srbm, pc.plan, integrators.srbm);
    a.has_srbm = true;
  }
  a.seconds_srbm = Now() - t0;
  if (want.convergence && a.srbm.zoh_open.ok()) {
    RunConvergenceStudies(setup.srbm, pc.plan, a.srbm.zoh_open.x, &a);
    a.has_conv = true;
  }
  if (want.full && pc.plan.q.cols() > 0) {
    a.full = integrate::RolloutFullPlant(setup.model, pc.plan, integrators.full);
    integrate::FullPlantOptions fo;
    fo.mode = RolloutMode::kPerInterval;
    a.full_interval = integrate::RolloutFullPlant(setup.model, pc.plan, integrators.full, fo);
    fo = integrate::FullPlantOptions{};
    fo.force_point = integrate::ForcePoint::kPlanFootholds;
    fo.detect_events = false;
    a.full_footholds = integrate::RolloutFullPlant(setup.model, pc.plan, integrators.full, fo);
    a.has_full = true;
  }
  if (a.has_srbm) {
    a.euler_self.assign(1, KnotError{});
    for (int k = 1; k < pc.plan.NumKnots(); ++k) a.euler_self.push_back(OneStepEulerError(setup.srbm, pc.plan, k));
  }
  return a;
}

std::vector<PlanAnalysis> AnalysePlans(const EulerErrorSetup& setup, const PlanSet& plans,
                                       Integrators& integrators) {
  std::vector<PlanAnalysis> results(plans.cases.size());
  common::Progress progress("euler-error analyse", plans.cases.size());
  for (size_t i = 0; i < plans.cases.size(); ++i) {
    if (plans.cases[i].analysed) results[i] = AnalysePlan(setup, plans.cases[i], integrators);
    progress.Increment();
  }
  progress.Finish();
  return results;
}

PlanMetrics ComputeMetrics(const PlanCase& pc, const PlanAnalysis& a) {
  PlanMetrics m;
  const int last = pc.plan.NumKnots() - 1;
  if (pc.analysed && a.has_srbm) {
    const KnotError& zoh = a.srbm.zoh_open.error[last];
    m.final_position_zoh_open = zoh.position;
    m.final_orientation_zoh_open = zoh.orientation;
    m.final_velocity_zoh_open = zoh.velocity;
    m.final_omega_zoh_open = zoh.omega;
    m.max_orientation_zoh_interval = MaxOf(a.srbm.zoh_interval.error, &KnotError::orientation);
    m.max_position_zoh_interval = MaxOf(a.srbm.zoh_interval.error, &KnotError::position);
    m.final_position_linear_open = a.srbm.linear_open.error[last].position;
    m.final_orientation_linear_open = a.srbm.linear_open.error[last].orientation;
    m.max_orientation_linear_interval = MaxOf(a.srbm.linear_interval.error, &KnotError::orientation);
    double self = 0.0;
    for (size_t k = 1; k < a.euler_self.size(); ++k) self = std::max(self, a.euler_self[k].orientation);
    m.euler_self_max_orientation = self;
  }
  if (a.has_conv) {
    m.euler_order = a.euler.order;
    m.rk4_order = a.rk4.order;
  }
  if (a.has_full) {
    m.final_position_full = a.full.error[last].position;
    m.final_orientation_full = a.full.error[last].orientation;
    m.max_orientation_full = MaxOf(a.full.error, &KnotError::orientation);
    m.max_position_full_interval = MaxOf(a.full_interval.error, &KnotError::position);
    m.max_orientation_full_interval = MaxOf(a.full_interval.error, &KnotError::orientation);
    m.final_position_full_footholds = a.full_footholds.error[last].position;
    m.final_orientation_full_footholds = a.full_footholds.error[last].orientation;
    for (const integrate::FootEvent& e : a.full.events)
      if (e.direction < 0 && std::isnan(m.touchdown[e.leg])) m.touchdown[e.leg] = e.t;
  }
  return m;
}

MetricTable TabulateMetrics(const PlanSet& plans, const std::vector<PlanMetrics>& metrics) {
  MetricTable table;
  for (const MetricField& f : kMetrics) table[f.name];
  for (size_t i = 0; i < plans.cases.size(); ++i) {
    if (!plans.cases[i].analysed) continue;
    for (const MetricField& f : kMetrics)
      table[f.name][plans.cases[i].transcription].push_back(metrics[i].*f.value);
  }
  return table;
}

// --repeat: the SRBM analysis (four rollouts + both convergence studies) of every analysed plan
// re-run `repeat` times; wall and process CPU time.
nlohmann::json TimeRepeatedAnalysis(int repeat, const EulerErrorSetup& setup, const PlanSet& plans,
                                    Integrators& integrators, common::RunContext& ctx) {
  const int analysed = plans.Analysed();
  if (repeat <= 0 || analysed == 0) return nlohmann::json::object();
  common::Progress progress("euler-error repeat", static_cast<size_t>(repeat) * analysed);
  const double t0 = Now();
  const std::clock_t cpu0 = std::clock();
  long count = 0;
  for (int r = 0; r < repeat; ++r) {
    for (const PlanCase& pc : plans.cases) {
      if (!pc.analysed) continue;
      PlanAnalysis a;
      a.srbm = RolloutAllVariants(setup.srbm, pc.plan, integrators.srbm);
      RunConvergenceStudies(setup.srbm, pc.plan, a.srbm.zoh_open.x, &a);
      ++count;
      progress.Increment();
    }
  }
  progress.Finish();
  const double dt = Now() - t0;
  // Process CPU time as well: on a shared machine the wall clock includes waiting.
  const double cpu = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
  ctx.AddTiming("repeat_srbm_analysis", dt);
  std::cout << "SRBM analysis (4 rollouts + Euler/RK4 convergence): " << count << " plans in " << dt
            << " s wall, " << cpu << " s CPU (" << 1000.0 * dt / count << " s wall, "
            << 1000.0 * cpu / count << " s CPU per 1000 plans)\n";
  return {{"plans_analysed", count}, {"seconds", dt}, {"plans_per_second", count / dt},
          {"seconds_per_1000_plans", 1000.0 * dt / count}, {"cpu_seconds", cpu},
          {"cpu_seconds_per_1000_plans", 1000.0 * cpu / count}};
}

// ---- write ----

constexpr const char* kErrorParts[] = {"position", "orientation", "velocity", "omega"};

void WriteKnotErrors(common::RunContext& ctx, const PlanSet& plans, const std::vector<PlanAnalysis>& results) {
  std::vector<std::string> cols = {"plan", "transcription", "k", "t"};
  std::vector<std::string> groups;
  for (const Variant& v : kVariants) groups.push_back(v.name);
  groups.insert(groups.end(), {"full", "full_interval", "full_footholds", "euler_self"});
  for (const std::string& g : groups)
    for (const char* q : kErrorParts) cols.push_back(g + "_" + q);
  common::CsvWriter csv(ctx.OutputPath("knot_errors.csv"), cols);
  for (size_t i = 0; i < plans.cases.size(); ++i) {
    const PlanCase& pc = plans.cases[i];
    const PlanAnalysis& a = results[i];
    if (!pc.analysed || !a.has_srbm) continue;
    for (int k = 0; k < pc.plan.NumKnots(); ++k) {
      std::vector<common::CsvCell> row = {static_cast<std::int64_t>(pc.id), pc.transcription,
                                          static_cast<std::int64_t>(k), pc.plan.t[k]};
      for (const Variant& v : kVariants) PushError(row, (a.srbm.*v.result).error[k]);
      PushError(row, a.has_full ? a.full.error[k] : kNoError);
      PushError(row, a.has_full ? a.full_interval.error[k] : kNoError);
      PushError(row, a.has_full ? a.full_footholds.error[k] : kNoError);
      PushError(row, a.euler_self[k]);
      csv.WriteRow(row);
    }
  }
  csv.Close();
}

void WritePlansCsv(common::RunContext& ctx, const PlanSet& plans, const std::vector<PlanAnalysis>& results,
                   const std::vector<PlanMetrics>& metrics) {
  std::vector<std::string> cols = {"plan", "transcription", "index", "source", "status",
                                   "checker_ok", "analysed", "roll", "pitch", "yaw", "wx",
                                   "wy", "wz", "vx", "vy", "vz"};
  for (const MetricField& f : kMetrics) cols.push_back(f.name);
  cols.insert(cols.end(), {"full_status", "touchdown_fr", "touchdown_fl", "touchdown_hr",
                           "touchdown_hl", "foot_events", "seconds_srbm"});
  common::CsvWriter csv(ctx.OutputPath("plans.csv"), cols);
  for (size_t i = 0; i < plans.cases.size(); ++i) {
    const PlanCase& pc = plans.cases[i];
    const PlanAnalysis& a = results[i];
    const solvers::FallCondition& c = pc.condition;
    std::vector<common::CsvCell> row = {
        static_cast<std::int64_t>(pc.id), pc.transcription, static_cast<std::int64_t>(pc.index),
        pc.source, pc.status, static_cast<std::int64_t>(pc.checker_ok),
        static_cast<std::int64_t>(pc.analysed)};
    for (int j = 0; j < 3; ++j) row.push_back(pc.has_condition ? c.rpy(j) : NAN);
    for (int j = 0; j < 3; ++j) row.push_back(pc.has_condition ? c.omega_B(j) : NAN);
    for (int j = 0; j < 3; ++j) row.push_back(pc.has_condition ? c.v_W(j) : NAN);
    for (const MetricField& f : kMetrics) row.push_back(metrics[i].*f.value);
    row.push_back(a.has_full ? std::string(integrate::ToString(a.full.status)) : std::string("none"));
    for (double t : metrics[i].touchdown) row.push_back(t);
    row.push_back(static_cast<std::int64_t>(a.has_full ? a.full.events.size() : 0));
    row.push_back(a.seconds_srbm);
    csv.WriteRow(row);
  }
  csv.Close();
}

void WriteConvergenceCsv(common::RunContext& ctx, const PlanSet& plans, const std::vector<PlanAnalysis>& results) {
  common::CsvWriter csv(ctx.OutputPath("convergence.csv"),
                        {"plan", "transcription", "method", "substeps", "h_scale", "max_error",
                         "final_position", "final_orientation", "order"});
  for (size_t i = 0; i < plans.cases.size(); ++i) {
    if (!results[i].has_conv) continue;
    for (const integrate::ConvergenceResult* cr : {&results[i].euler, &results[i].rk4}) {
      for (const auto& p : cr->points) {
        csv.WriteRow({static_cast<std::int64_t>(plans.cases[i].id), plans.cases[i].transcription,
                      std::string(integrate::ToString(cr->method)),
                      static_cast<std::int64_t>(p.substeps), p.h_scale, p.max_error,
                      p.final_error.position, p.final_error.orientation, cr->order});
      }
    }
  }
  csv.Close();
}

// Draws <name>.png from the template reports/euler_error_<tmpl>.gp; a rendered plot is listed
// in `plots` (summary.json).
void Plot(common::RunContext& ctx, report::GnuplotRenderer& gnuplot, const std::string& tmpl,
          const std::string& name, const std::string& variables, nlohmann::json& plots) {
  if (RenderPlotTemplate(ctx, gnuplot, "reports/euler_error_" + tmpl + ".gp", name + ".png",
                         variables) == report::PlotStatus::kRendered)
    plots.push_back(name + ".png");
}

// error_vs_t.csv / error_vs_dt.csv of one plan and their plots.
void WriteChosenPlan(common::RunContext& ctx, report::GnuplotRenderer& gnuplot, const PlanCase& pc,
                     const PlanAnalysis& a, nlohmann::json& plots) {
  {
    common::CsvWriter csv(ctx.OutputPath("error_vs_t.csv"),
                          {"t", "srbm_euler_interval_position", "srbm_euler_interval_orientation",
                           "srbm_continuous_position", "srbm_continuous_orientation",
                           "srbm_linear_position", "srbm_linear_orientation",
                           "full_plant_position", "full_plant_orientation",
                           "full_plant_interval_position", "full_plant_interval_orientation",
                           "full_plant_footholds_position", "full_plant_footholds_orientation"},
                          common::CsvKind::kTimeSeries);
    for (int k = 0; k < pc.plan.NumKnots(); ++k) {
      const KnotError& zi = a.srbm.zoh_interval.error[k];
      const KnotError& zo = a.srbm.zoh_open.error[k];
      const KnotError& lo = a.srbm.linear_open.error[k];
      const KnotError f = a.has_full ? a.full.error[k] : kNoError;
      const KnotError fi = a.has_full ? a.full_interval.error[k] : kNoError;
      const KnotError fh = a.has_full ? a.full_footholds.error[k] : kNoError;
      csv.WriteRow({pc.plan.t[k], zi.position, zi.orientation, zo.position, zo.orientation,
                    lo.position, lo.orientation, f.position, f.orientation, fi.position,
                    fi.orientation, fh.position, fh.orientation});
    }
    csv.Close();
  }
  const std::string title = "plan " + std::to_string(pc.id) + " (" + pc.transcription + ")";
  Plot(ctx, gnuplot, "vs_t", "error_vs_t", "title_text = " + report::GnuplotQuote(title) + "\n", plots);
  if (!a.has_conv) return;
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
  Plot(ctx, gnuplot, "vs_dt", "error_vs_dt",
       "title_text = " + report::GnuplotQuote(title + ": Euler order " + std::to_string(a.euler.order) +
                                              ", RK4 order " + std::to_string(a.rk4.order)) + "\n",
       plots);
}

// Histogram of the open-loop final orientation error (zero-order hold), per transcription.
void WriteHistogram(common::RunContext& ctx, report::GnuplotRenderer& gnuplot, const PlanSet& plans,
                    const MetricTable& table, nlohmann::json& plots) {
  const std::map<std::string, std::vector<double>>& by_tr = table.at("final_orientation_zoh_open");
  const auto values = [&by_tr](const std::string& tr) {
    const auto it = by_tr.find(tr);
    return it == by_tr.end() ? std::vector<double>{} : it->second;
  };
  std::vector<double> all;
  for (const auto& [tr, vals] : by_tr)
    for (double x : vals) if (std::isfinite(x)) all.push_back(x);
  const int bins = 20;
  const double top = all.empty() ? 1.0 : std::max(1e-12, *std::max_element(all.begin(), all.end()));
  std::vector<std::string> cols = {"bin_center"};
  for (const auto& tr : plans.transcriptions) {
    std::string c = "count_" + tr;
    for (char& ch : c) if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
    cols.push_back(c);
  }
  common::CsvWriter csv(ctx.OutputPath("final_error_hist.csv"), cols);
  for (int b = 0; b < bins; ++b) {
    std::vector<double> row = {(b + 0.5) * top / bins};
    for (const auto& tr : plans.transcriptions) {
      int count = 0;
      for (double x : values(tr)) {
        if (!std::isfinite(x)) continue;
        count += std::min(bins - 1, static_cast<int>(x / top * bins)) == b ? 1 : 0;
      }
      row.push_back(count);
    }
    csv.WriteRow(row);
  }
  csv.Close();
  std::string names;
  for (const std::string& tr : plans.transcriptions) names += (names.empty() ? "" : " ") + tr;
  Plot(ctx, gnuplot, "hist", "final_error_hist",
       "bin_width = " + common::FormatDouble(top / bins) + "\nseries = " +
           std::to_string(plans.transcriptions.size()) + "\nseries_names = " +
           report::GnuplotQuote(names) + "\n",
       plots);
}

// summary.json's per-transcription part, with the short stdout summary.
nlohmann::json SummarizeTranscription(const std::string& tr, const PlanSet& plans,
                                      const std::vector<PlanAnalysis>& results, MetricTable& table) {
  nlohmann::json j;
  int n = 0, total = 0;
  for (const PlanCase& pc : plans.cases) {
    if (pc.transcription != tr) continue;
    ++total;
    n += pc.analysed ? 1 : 0;
  }
  j["plans"] = total;
  j["analysed"] = n;
  for (const MetricField& f : kMetrics) {
    const std::vector<double>& v = table[f.name][tr];
    j[f.name] = {{"median", Percentile(v, 50)}, {"p90", Percentile(v, 90)}, {"max", Percentile(v, 100)}};
  }
  std::vector<std::pair<double, int>> worst;
  for (size_t i = 0; i < plans.cases.size(); ++i) {
    if (plans.cases[i].transcription != tr || !results[i].has_srbm) continue;
    const int nk = plans.cases[i].plan.NumKnots();
    worst.push_back({results[i].srbm.zoh_open.error[nk - 1].orientation, static_cast<int>(i)});
  }
  std::sort(worst.begin(), worst.end(), [](auto& a, auto& b) {
    return (std::isfinite(a.first) ? a.first : 1e300) > (std::isfinite(b.first) ? b.first : 1e300);
  });
  nlohmann::json wl = nlohmann::json::array();
  for (size_t w = 0; w < worst.size() && w < 5; ++w) {
    const PlanCase& pc = plans.cases[worst[w].second];
    const KnotError& e_final = results[worst[w].second].srbm.zoh_open.error[pc.plan.NumKnots() - 1];
    nlohmann::json e = {{"plan", pc.id}, {"index", pc.index},
                        {"final_orientation_zoh_open", e_final.orientation},
                        {"final_position_zoh_open", e_final.position}};
    if (pc.has_condition) e["condition"] = ConditionToJson(pc.condition);
    else e["source"] = pc.source;
    wl.push_back(e);
  }
  j["worst_final_orientation"] = wl;
  const auto med = [&](const char* m) { return Percentile(table[m][tr], 50); };
  const auto mx = [&](const char* m) { return Percentile(table[m][tr], 100); };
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
  return j;
}

}  // namespace

int RunEulerErrorCommand(const EulerErrorOptions& opt, const CliSession& session) {
  // Load.
  const EulerErrorSetup setup = LoadSetup(opt);
  common::RunContext ctx = MakeRunContext("euler-error", opt.common, session);
  const PlanSet plans = LoadPlans(opt, setup, ctx);

  // Compute.
  const std::unique_ptr<Integrators> integrators = MakeIntegrators(opt, setup);
  const std::vector<PlanAnalysis> results = AnalysePlans(setup, plans, *integrators);
  std::vector<PlanMetrics> metrics;
  for (size_t i = 0; i < plans.cases.size(); ++i) metrics.push_back(ComputeMetrics(plans.cases[i], results[i]));
  MetricTable table = TabulateMetrics(plans, metrics);
  const nlohmann::json timing = TimeRepeatedAnalysis(opt.repeat, setup, plans, *integrators, ctx);

  // Write.
  ctx.EnsureOutDir();
  WriteKnotErrors(ctx, plans, results);
  WritePlansCsv(ctx, plans, results, metrics);
  WriteConvergenceCsv(ctx, plans, results);
  report::GnuplotRenderer gnuplot;
  nlohmann::json plots = nlohmann::json::array();
  for (size_t i = 0; i < plans.cases.size(); ++i) {
    if (!plans.cases[i].analysed || !results[i].has_srbm) continue;
    if (opt.plot_plan < 0 || plans.cases[i].id == opt.plot_plan) {
      WriteChosenPlan(ctx, gnuplot, plans.cases[i], results[i], plots);
      break;
    }
  }
  WriteHistogram(ctx, gnuplot, plans, table, plots);

  nlohmann::json summary;
  const int analysed_total = plans.Analysed();
  summary["plans"] = plans.cases.size();
  summary["analysed"] = analysed_total;
  summary["solve_seconds"] = plans.solve_seconds;
  summary["srbm_integrator"] = {{"method", std::string(integrate::ToString(setup.srbm_method))}, {"rtol", opt.rtol}, {"atol", opt.atol}};
  summary["timing"] = timing;
  nlohmann::json per_tr = nlohmann::json::object();
  for (const auto& tr : plans.transcriptions) per_tr[tr] = SummarizeTranscription(tr, plans, results, table);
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
                         {"method", std::string(integrate::ToString(setup.srbm_method))},
                         {"full_plant_method", std::string(integrate::ToString(kFullPlantMethod))},
                         {"substeps", kSubsteps},
                         {"repeat", opt.repeat},
                         {"budget", opt.budget},
                         {"robot_dir", setup.robot_dir.string()}});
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
  sub->add_option("--method", opt->method, "SRBM integrator: " + integrate::MethodNameList())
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

#include "analyses/bench_solve_command.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <sstream>


#include "analyses/commands.h"
#include "analyses/solve_command.h"
#include "plant/robot_loader.h"
#include "plant/rotation.h"
#include "plant/srbm_params.h"
#include "solvers/planning/initial_guess.h"
#include "solvers/planning/landing_solver.h"
#include "solvers/planning/warmstart/network_warm_start.h"
#include "solvers/planning/warmstart/plan_vector.h"
#include "toolkit/common/cpu_time.h"
#include "toolkit/common/csv_writer.h"
#include "toolkit/common/progress.h"
#include "toolkit/common/text_file.h"
#include "toolkit/learn/dataset.h"
#include "toolkit/report/gnuplot.h"

namespace landkit::analyses {
namespace {

constexpr const char* kDefaultRobotDir = "data/robots/mini_cheetah";

struct Row {
  std::string sample, transcription, start;
  int index = 0;
  solvers::FallCondition condition;
  solvers::LandingSolveResult result;
};

// One entry of --starts: a start kind of LandingSolver, or "nn" (a primal warm start from the
// warm-start network's prediction, NetworkWarmStart).
// nn_central: the same prediction with multipliers on the central path at mu 1e-3
// (NetworkWarmStart::SetMultiplierInit(true, 1e-3)), for comparison.
struct BenchStart {
  std::string name;
  solvers::StartKind kind = solvers::StartKind::kCold;
  bool network = false;
  bool central_multipliers = false;
};

// Solution quality of a start against the reference start (the first non-nn one) of the same
// condition: how often both are ok, how often their first-contact patterns agree, and the
// final costs of both.
struct QualityTally {
  int n = 0, both_ok = 0, same_contact = 0;
  std::vector<double> cost, cost_ref;
};

struct Group {
  int n = 0;
  std::map<std::string, int> by_status;
  int checker_ok = 0, ok = 0;
  std::vector<double> time, cpu, solver_cpu, cpu_per_iter, iters, time_per_iter, linear_share, eval_share, orient, pos;
  double linear = 0.0, evals = 0.0, total = 0.0;
};

}  // namespace

void ApplyVariantSetting(const std::string& key, const std::string& value,
                         solvers::LandingNlpOptions& nlp, solvers::IpoptOptions& ipopt) {
  auto number = [&]() {
    try {
      size_t pos = 0;
      const double v = std::stod(value, &pos);
      if (pos != value.size() || !std::isfinite(v)) throw std::invalid_argument("");
      return v;
    } catch (const std::exception&) {
      throw common::ConfigError("--variant", key + "=" + value, "expected a finite number");
    }
  };
  auto boolean = [&]() {
    if (value == "true" || value == "1" || value == "on") return true;
    if (value == "false" || value == "0" || value == "off") return false;
    throw common::ConfigError("--variant", key + "=" + value, "expected true or false");
  };
  if (key == "transcription") {
    nlp.transcription = solvers::ParseTranscription(value);
  } else if (key == "knee_constraint") {
    nlp.knee_constraint = boolean();
  } else if (key == "knee_min_height") {
    nlp.knee_min_height = number();
  } else if (key == "scale_forces") {
    nlp.scale_forces = boolean();
  } else if (key == "complementarity_eps") {
    nlp.complementarity_eps = number();
  } else if (key == "no_slip_eps") {
    nlp.no_slip_eps = number();
  } else if (key == "stage1_complementarity_eps") {
    nlp.stage1_complementarity_eps = number();
  } else if (key == "weight_omega_running") {
    nlp.weight_omega_running = number();
  } else if (key == "weight_force_rate") {
    nlp.weight_force_rate = number();
  } else if (key == "objective") {
    nlp.objective = solvers::ParseObjective(value);
  } else if (key == "weight_foot") {
    nlp.weight_foot = number();
  } else if (key == "foot_slope_front") {
    nlp.foot_slope_front = number();
  } else if (key == "foot_slope_hind") {
    nlp.foot_slope_hind = number();
  } else if (key == "weight_force_effort") {
    nlp.weight_force_effort = number();
  } else if (key == "weight_joint") {
    nlp.weight_joint = number();
  } else if (key == "force_effort_fz_share") {
    nlp.force_effort_fz_share = number();
  } else if (key == "weight_load_share") {
    nlp.weight_load_share = number();
  } else if (key == "initial_feet") {
    nlp.initial_feet = solvers::ParseInitialFeet(value);
  } else if (key == "heading_frame") {
    nlp.heading_frame = boolean();
  } else if (key == "free_initial_feet") {
    nlp.free_initial_feet = boolean();
  } else if (key == "guess_joint_angles") {
    if (value == "crouch") {
      nlp.guess_joint_angles = solvers::GuessJointAngles::kCrouch;
    } else if (value == "ik") {
      nlp.guess_joint_angles = solvers::GuessJointAngles::kInverseKinematics;
    } else {
      throw common::ConfigError("--variant", key + "=" + value, "expected crouch or ik");
    }
  } else if (key == "mu_strategy") {
    if (value != "adaptive" && value != "monotone")
      throw common::ConfigError("--variant", key + "=" + value, "expected adaptive or monotone");
    ipopt.mu_adaptive = value == "adaptive";
  } else if (key == "mu_init") {
    ipopt.mu_init = number();
  } else if (key == "tol") {
    ipopt.tol = number();
  } else if (key == "linear_solver") {
    ipopt.linear_solver = value;  // mumps | structured (checked by ipopt.Validate() below)
  } else if (key == "nlp_solver") {
    ipopt.nlp_solver = value;  // ipopt | ipm (checked by ipopt.Validate() below)
  } else if (key.rfind("ipopt.", 0) == 0 && key.size() > 6) {
    ipopt.extra[key.substr(6)] = value;  // checked against Ipopt's registry at solve time
  } else {
    throw common::ConfigError("--variant", key,
                              "unknown key (see landkit bench-solve --help / bench_solve_command.h)");
  }
  nlp.Validate();
  ipopt.Validate();
}

BenchVariant ParseVariant(const std::string& spec, const solvers::LandingNlpOptions& nlp_base,
                          const solvers::IpoptOptions& ipopt_base) {
  BenchVariant v;
  v.nlp = nlp_base;
  v.ipopt = ipopt_base;
  const size_t colon = spec.find(':');
  v.name = spec.substr(0, colon);
  if (v.name.empty() || v.name.find_first_of("/ ,=") != std::string::npos) {
    throw common::ConfigError("--variant", spec,
                              "expected NAME[:key=value,...] with a NAME without / , = or spaces");
  }
  if (colon != std::string::npos) {
    v.spec = spec.substr(colon + 1);
    for (const std::string& kv : SplitList(v.spec)) {
      const size_t eq = kv.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == kv.size()) {
        throw common::ConfigError("--variant", kv, "expected key=value");
      }
      ApplyVariantSetting(kv.substr(0, eq), kv.substr(eq + 1), v.nlp, v.ipopt);
    }
  }
  return v;
}

namespace {

// c moved by 1 % of each component's range, random sign per component; v_z kept <= 0.
solvers::FallCondition NeighbourCondition(const solvers::FallCondition& c,
                                          const ConditionRanges& r, std::mt19937_64& rng) {
  std::bernoulli_distribution coin(0.5);
  auto step = [&](double range) { return (coin(rng) ? 0.01 : -0.01) * range; };
  solvers::FallCondition n = c;
  for (int i = 0; i < 3; ++i) {
    n.rpy(i) += step(2.0 * r.rpy_max(i));
    n.omega_B(i) += step(2.0 * r.omega_max);
  }
  n.rpy(1) = std::clamp(n.rpy(1), -1.5, 1.5);
  n.v_W.x() += step(2.0 * r.v_xy_max);
  n.v_W.y() += step(2.0 * r.v_xy_max);
  n.v_W.z() = std::min(0.0, n.v_W.z() + step(r.v_z_max - r.v_z_min));
  return n;
}

// The condition after t seconds of ballistic flight (velocity gains g t downward; attitude
// advanced with the body rate held, which torque-free flight nearly keeps over 0.1 s).
solvers::FallCondition BallisticCondition(const solvers::FallCondition& c, double t, double g) {
  solvers::FallCondition n = c;
  n.v_W.z() -= g * t;
  const int steps = 10;
  for (int s = 0; s < steps; ++s)
    n.rpy += (t / steps) * plant::EulerRateFromBodyRate<double>(n.rpy) * c.omega_B;
  n.rpy(1) = std::clamp(n.rpy(1), -1.5, 1.5);
  return n;
}

struct UniqueTally {
  int n = 0, all_ok = 0, same = 0;
  int two_ok = 0, same_ok = 0;  // conditions with >= 2 ok starts; of those, ok plans agreeing
  std::vector<double> diffs;
};
struct UniqueOutcome {
  bool all_ok = false;
  int n_ok = 0;
  double max_rel_diff = std::nan("");     // over all starts (nan unless all_ok)
  double max_rel_diff_ok = std::nan("");  // over the ok starts only (nan if fewer than 2)
  int worst_row = -1, worst_knot = -1;    // state component and knot of that difference
  std::string costs;                      // final cost of every start, ';'-separated
};
// Max over knots and state components of |x_a - x_b| / max(1, max_k |x_a(i, k)|) between the
// first ok solution and every other ok solution; all_ok if every solve was ok.
UniqueOutcome CompareSolutions(const std::vector<solvers::LandingSolveResult>& rs) {
  UniqueOutcome o;
  const solvers::LandingSolveResult* first = nullptr;
  double worst = 0.0;
  for (const auto& r : rs) {
    if (!r.Ok()) continue;
    ++o.n_ok;
    if (!first) {
      first = &r;
      continue;
    }
    const auto& a = first->plan.x;
    const auto& b = r.plan.x;
    for (int i = 0; i < 12; ++i) {
      const double scale = std::max(1.0, a.row(i).cwiseAbs().maxCoeff());
      Eigen::Index knot = 0;
      const double d = (a.row(i) - b.row(i)).cwiseAbs().maxCoeff(&knot) / scale;
      if (d > worst) {
        worst = d;
        o.worst_row = i;
        o.worst_knot = static_cast<int>(knot);
      }
    }
  }
  for (const auto& r : rs) {
    std::ostringstream c;
    c << (r.stages.empty() ? std::nan("") : r.stages.back().cost) << (r.Ok() ? "" : "!");
    o.costs += (o.costs.empty() ? "" : ";") + c.str();
  }
  o.all_ok = !rs.empty() && o.n_ok == static_cast<int>(rs.size());
  if (o.n_ok >= 2) o.max_rel_diff_ok = worst;
  if (o.all_ok) o.max_rel_diff = o.n_ok >= 2 ? worst : 0.0;
  return o;
}

// The conditions of a `landkit dataset` file (its inputs z are heading-frame conditions: yaw 0),
// with a split.csv of `landkit train-warmstart` only those of its test part; at most `limit`,
// in the dataset's order.
std::vector<solvers::FallCondition> DatasetConditions(const std::string& dataset_path,
                                                      const std::string& split_path, int limit) {
  const learn::WarmStartDataset data = learn::ReadWarmStartDataset(dataset_path);
  if (data.inputs.cols() != solvers::kNetworkInputs) {
    throw common::ConfigError(dataset_path, "inputs",
                              "has " + std::to_string(data.inputs.cols()) + " columns, not " +
                                  std::to_string(solvers::kNetworkInputs));
  }
  std::set<std::int64_t> test_ids;
  if (!split_path.empty()) {
    std::istringstream in(common::ReadText(split_path));
    std::string line;
    if (!std::getline(in, line) || line.rfind("id,part", 0) != 0) {
      throw common::ConfigError(split_path, "header", "is not a train-warmstart split.csv");
    }
    int line_no = 1;
    while (std::getline(in, line)) {
      ++line_no;
      if (line.empty()) continue;
      std::istringstream row(line);
      std::string id, part;
      std::getline(row, id, ',');
      std::getline(row, part, ',');
      try {
        if (part == "test") test_ids.insert(std::stoll(id));
      } catch (const std::exception&) {
        throw common::ConfigError(split_path, "line " + std::to_string(line_no),
                                  "id is not an integer");
      }
    }
    if (test_ids.empty()) throw common::ConfigError(split_path, "part", "has no test conditions");
  }
  std::vector<solvers::FallCondition> out;
  for (Eigen::Index r = 0; r < data.inputs.rows() && static_cast<int>(out.size()) < limit; ++r) {
    if (!split_path.empty() && !test_ids.count(data.ids[r])) continue;
    solvers::FallCondition c;
    c.rpy = data.inputs.row(r).segment<3>(0).transpose();
    c.omega_B = data.inputs.row(r).segment<3>(3).transpose();
    c.v_W = data.inputs.row(r).segment<3>(6).transpose();
    out.push_back(c);
  }
  if (out.empty()) throw common::ConfigError(dataset_path, "conditions", "none selected");
  return out;
}

}  // namespace

int RunBenchSolveCommand(const BenchSolveOptions& opt, const CliSession& session) {
  if (opt.sample < 1) throw common::ConfigError("--sample", std::to_string(opt.sample), "must be >= 1");
  if (!opt.split.empty() && opt.dataset.empty()) {
    throw common::ConfigError("--split", opt.split, "needs --dataset (the file it splits)");
  }
  common::RunContext ctx = MakeRunContext("bench-solve", opt.common, session);

  std::vector<BenchStart> starts;
  bool any_network = false;
  for (const std::string& s : SplitList(opt.starts)) {
    if (s == "nn" || s == "nn_central") {
      starts.push_back({s, solvers::StartKind::kWarm, true, s == "nn_central"});
      any_network = true;
      continue;
    }
    const solvers::StartKind k = solvers::ParseStartKind(s);
    if (k == solvers::StartKind::kWarm) {
      throw common::ConfigError("--starts", s,
                                "warm needs a plan per condition; use cold, two_stage, nn, nn_central");
    }
    starts.push_back({solvers::StartKindName(k), k, false});
  }
  if (starts.empty()) throw common::ConfigError("--starts", opt.starts, "empty list");
  // The reference of the quality comparison: the first start that is not the network's.
  const BenchStart* reference = nullptr;
  for (const BenchStart& b : starts) {
    if (!b.network) {
      reference = &b;
      break;
    }
  }
  const std::filesystem::path network_path =
      opt.network.empty() ? ResolveDefaultDataPath(kDefaultWarmStartNetwork) : std::filesystem::path(opt.network);

  std::string nlp_source;
  const solvers::LandingNlpOptions base =
      ResolveNlpOptions(opt.common.config_path, "", "", &nlp_source);
  std::vector<solvers::Transcription> transcriptions;
  for (const std::string& t : SplitList(opt.transcriptions))
    transcriptions.push_back(solvers::ParseTranscription(t));
  if (transcriptions.empty()) transcriptions.push_back(base.transcription);

  solvers::IpoptOptions ipopt = solvers::LandingIpoptDefaults();
  ipopt.wall_time_budget = opt.budget;
  ipopt.budget_on_cpu_time = opt.cpu_budget;
  ipopt.Validate();

  std::vector<BenchVariant> variants;
  for (const std::string& spec : opt.variants) {
    variants.push_back(ParseVariant(spec, base, ipopt));
    for (size_t j = 0; j + 1 < variants.size(); ++j) {
      if (variants[j].name == variants.back().name)
        throw common::ConfigError("--variant", spec, "duplicate variant name");
    }
  }
  if (variants.empty()) variants.push_back(ParseVariant("default", base, ipopt));

  const std::filesystem::path robot_dir =
      opt.robot_dir.empty() ? ResolveDefaultDataPath(kDefaultRobotDir) : std::filesystem::path(opt.robot_dir);
  const plant::RobotModel model = plant::LoadRobotModel(robot_dir.string());
  const plant::SrbmParams srbm = plant::MakeSrbmParams(model);

  // Samples: one independent seeded stream each, so --beyond does not change Table 1's draws.
  std::vector<std::pair<std::string, std::vector<solvers::FallCondition>>> samples;
  if (!opt.dataset.empty()) {
    samples.emplace_back(opt.split.empty() ? "dataset" : "dataset-test",
                         DatasetConditions(opt.dataset, opt.split, opt.sample));
  } else if (!opt.only_beyond) {
    samples.emplace_back("table1",
                         SampleConditions(Table1Ranges(), opt.sample, ctx.MakeRng(0)()));
  }
  if (opt.dataset.empty() && (opt.beyond || opt.only_beyond)) {
    samples.emplace_back("beyond",
                         SampleConditions(BeyondRanges(), opt.sample, ctx.MakeRng(1)()));
  }

  ctx.EnsureOutDir();
  const std::filesystem::path csv_path = ctx.OutputPath("solves.csv");
  common::CsvWriter csv(
      csv_path,
      {"sample", "index", "group", "variant", "transcription", "start", "roll", "pitch", "yaw", "wx", "wy",
       "wz", "vx", "vy", "vz", "status", "ok", "checker_ok", "checker_message", "iterations",
       "stage1_iterations", "solve_time", "wall_time", "cpu_time", "time_per_iteration",
       "time_linear_solver", "time_function_evals", "time_jacobian", "time_hessian",
       "hessian_evals", "max_violation", "max_interval_position_error",
       "max_interval_orientation_error", "open_loop_position_error",
       "open_loop_orientation_error", "peak_total_normal_force", "peak_omega", "restep",
       "below_ground", "first_contact_fr", "first_contact_fl", "first_contact_hr",
       "first_contact_hl", "cost"});

  const size_t total = samples.size() * static_cast<size_t>(opt.sample) * starts.size() *
                       transcriptions.size() * variants.size();
  common::Progress progress("bench-solve", total);
  std::map<std::string, Group> groups;
  std::vector<std::string> group_order;
  // best-start convergence: (sample/transcription) -> per condition ok by any start
  std::map<std::string, std::vector<int>> best;
  std::map<std::string, UniqueTally> unique;
  std::map<std::string, QualityTally> quality;  // "<group>/<start> vs <reference start>"
  // (a dataset's conditions are Table 1 draws: `landkit dataset` samples Table 1 by default)
  std::map<std::string, ConditionRanges> ranges_of = {{"table1", Table1Ranges()},
                                                       {"beyond", BeyondRanges()},
                                                       {"dataset", Table1Ranges()},
                                                       {"dataset-test", Table1Ranges()}};
  std::mt19937_64 warm_rng(ctx.MakeRng(2)());
  // Uniqueness rows are written and flushed per condition, and the running tally goes to
  // stderr, so a stopped run still has its uniqueness figures.
  std::ofstream unique_csv;
  if (opt.uniqueness > 0) {
    unique_csv.open(ctx.OutputPath("uniqueness.csv"));
    unique_csv << "sample,index,key,starts,ok_starts,all_ok,same,max_rel_diff,max_rel_diff_ok,"
                  "worst_state_row,worst_knot,costs\n";
    unique_csv.flush();
  }

  // One solver per (variant, transcription), built once: re-solves reuse the structure.
  struct Config {
    const BenchVariant* variant;
    solvers::Transcription tr;
    std::unique_ptr<solvers::LandingSolver> solver;
    // With an nn / nn_central start only: cold and central-path multiplier initialization.
    std::unique_ptr<solvers::NetworkWarmStart> net, net_central;
  };
  std::vector<Config> configs;
  for (const BenchVariant& v : variants) {
    for (const solvers::Transcription tr : transcriptions) {
      solvers::LandingNlpOptions o = v.nlp;
      // An explicit --transcriptions list overrides; else the variant's (config's) own.
      if (!opt.transcriptions.empty()) o.transcription = tr;
      configs.push_back({&v, o.transcription,
                         std::make_unique<solvers::LandingSolver>(model, srbm, o, v.ipopt),
                         any_network ? std::make_unique<solvers::NetworkWarmStart>(
                                           network_path.string(), o)
                                     : nullptr,
                         nullptr});
      if (configs.back().net) {  // the same network (a copy, not read again), central start
        configs.back().net_central =
            std::make_unique<solvers::NetworkWarmStart>(*configs.back().net);
        configs.back().net_central->SetMultiplierInit(true, 1e-3);
      }
      if (configs.back().net && !configs.back().net->FormulationDifferences().empty()) {
        std::cerr << "landkit bench-solve: warning: variant " << v.name
                  << ": the network was trained for another formulation (differs in";
        for (const std::string& d : configs.back().net->FormulationDifferences())
          std::cerr << " " << d;
        std::cerr << "); its prediction is still used as the start\n";
      }
      if (opt.transcriptions.empty()) break;
    }
  }

  for (const auto& [sample_name, conditions] : samples) {
    for (size_t i = 0; i < conditions.size(); ++i) {
      for (Config& cfg : configs) {
        const std::string tr_name = solvers::TranscriptionName(cfg.tr);
        const std::string best_key = sample_name + "/" + cfg.variant->name + "/" + tr_name;
        if (!best.count(best_key)) best[best_key].assign(conditions.size(), 0);
        auto record = [&](const std::string& st_name, const solvers::FallCondition& c,
                          const solvers::LandingSolveResult& r, double cpu, bool count_best) {
          const std::string group = best_key + "/" + st_name;
          if (!groups.count(group)) group_order.push_back(group);
          Group& g = groups[group];
          const bool ok = r.Ok();
          ++g.n;
          ++g.by_status[solvers::SolveStatusName(r.status)];
          g.checker_ok += r.check.ok ? 1 : 0;
          g.ok += ok ? 1 : 0;
          if (ok && count_best) best[best_key][i] = 1;
          const double tpi = r.iterations > 0 ? r.solve_time / r.iterations : std::nan("");
          g.time.push_back(r.solve_time);
          g.cpu.push_back(cpu);
          g.iters.push_back(r.iterations);
          if (r.iterations > 0) g.time_per_iter.push_back(tpi);
          if (r.solve_time > 0) {
            g.linear_share.push_back(r.time_linear_solver / r.solve_time);
            g.eval_share.push_back(r.time_function_evals / r.solve_time);
          }
          g.linear += r.time_linear_solver;
          g.evals += r.time_function_evals;
          g.total += r.solve_time;
          if (r.solve_cpu_time > 0) g.solver_cpu.push_back(r.solve_cpu_time);
          if (r.iterations > 0) g.cpu_per_iter.push_back(r.solve_cpu_time / r.iterations);
          if (ok) {
            g.orient.push_back(r.check.max_interval_orientation_error);
            g.pos.push_back(r.check.max_interval_position_error);
          }
          double t_jac = 0.0, t_hess = 0.0;
          int n_hess = 0;
          for (const solvers::SolveResult& s : r.stages) {
            t_jac += s.time_jacobian;
            t_hess += s.time_hessian;
            n_hess += s.num_hessian_evals;
          }
          const int stage1_iters = r.stages.size() > 1 ? r.stages.front().iterations : 0;
          const auto& k = r.check.first_contact_knot;
          csv.WriteRow(std::vector<common::CsvCell>{
              sample_name, std::int64_t(i), group, cfg.variant->name, tr_name,
              st_name,
              c.rpy.x(), c.rpy.y(), c.rpy.z(), c.omega_B.x(), c.omega_B.y(), c.omega_B.z(),
              c.v_W.x(), c.v_W.y(), c.v_W.z(), solvers::SolveStatusName(r.status),
              std::int64_t(ok), std::int64_t(r.check.ok), r.check.message,
              std::int64_t(r.iterations), std::int64_t(stage1_iters), r.solve_time, r.wall_time, cpu,
              tpi, r.time_linear_solver, r.time_function_evals, t_jac, t_hess,
              std::int64_t(n_hess), r.check.max_violation, r.check.max_interval_position_error,
              r.check.max_interval_orientation_error, r.check.open_loop_position_error,
              r.check.open_loop_orientation_error, r.check.peak_total_normal_force,
              r.check.peak_omega, std::int64_t(r.check.restep), std::int64_t(r.check.below_ground),
              std::int64_t(k[0]), std::int64_t(k[1]), std::int64_t(k[2]), std::int64_t(k[3]),
              r.stages.empty() ? std::nan("") : r.stages.back().cost});
        };
        std::unique_ptr<solvers::LandingSolveResult> first_ok;
        std::vector<solvers::LandingSolveResult> for_unique;
        // The reference start's outcome of this condition, for the quality rows.
        bool ref_ok = false;
        double ref_cost = std::nan("");
        std::array<int, 4> ref_contact{};
        for (const BenchStart& st : starts) {
          const solvers::FallCondition& c = conditions[i];
          const double cpu0 = common::ThreadCpuSeconds();
          solvers::LandingSolveResult r;
          if (st.network) {  // the prediction's time counts: it is part of the start
            const solvers::LandingWarmStart w =
                (st.central_multipliers ? cfg.net_central : cfg.net)->MakeWarmStart(c);
            r = cfg.solver->Solve(c, solvers::StartKind::kWarm, &w);
          } else {
            r = cfg.solver->Solve(c, st.kind);
          }
          const double cpu = common::ThreadCpuSeconds() - cpu0;
          record(st.name, c, r, cpu, true);
          progress.Increment();
          const double cost = r.stages.empty() ? std::nan("") : r.stages.back().cost;
          if (&st == reference) {
            ref_ok = r.Ok();
            ref_cost = cost;
            ref_contact = r.check.first_contact_knot;
          } else if (reference != nullptr) {
            QualityTally& q = quality[best_key + "/" + st.name + " vs " + reference->name];
            ++q.n;
            if (ref_ok && r.Ok()) {
              ++q.both_ok;
              q.same_contact += r.check.first_contact_knot == ref_contact ? 1 : 0;
              q.cost.push_back(cost);
              q.cost_ref.push_back(ref_cost);
            }
          }
          if (r.Ok() && !first_ok) first_ok = std::make_unique<solvers::LandingSolveResult>(r);
          if (opt.uniqueness > 0) for_unique.push_back(std::move(r));
        }
        const solvers::FallCondition& c0 = conditions[i];
        if (opt.warm && first_ok) {
          // Warm rows: from the exact solution, from it to a 1 %-of-range neighbour, and the
          // re-plan 0.1 s of ballistic flight later (previous plan shifted by 0 and by 0.1 s).
          auto warm_row = [&](const std::string& name, const solvers::FallCondition& c,
                              const solvers::LandingWarmStart& w) {
            const double cpu0 = common::ThreadCpuSeconds();
            const solvers::LandingSolveResult r = cfg.solver->Solve(c, solvers::StartKind::kWarm, &w);
            record(name, c, r, common::ThreadCpuSeconds() - cpu0, false);
          };
          solvers::LandingWarmStart exact = solvers::WarmStartFromSolution(*first_ok);
          warm_row("warm-exact", c0, exact);
          warm_row("warm-neighbour", NeighbourCondition(c0, ranges_of[sample_name], warm_rng),
                   exact);
          const solvers::FallCondition later = BallisticCondition(c0, 0.1, srbm.gravity);
          const solvers::LandingNlpOptions& no = cfg.solver->NlpOptions();
          warm_row("replan-0.1s", later,
                   solvers::MakeReplanWarmStart(srbm, no, *first_ok, later, 0.0));
          warm_row("replan-0.1s-shifted", later,
                   solvers::MakeReplanWarmStart(srbm, no, *first_ok, later, 0.1));
        }
        if (opt.uniqueness > 0) {
          // Extra starts: primal warm starts from the physical guess with seeded noise.
          std::uniform_real_distribution<double> u(-1.0, 1.0);
          for (int s = 0; s < opt.uniqueness; ++s) {
            solvers::LandingWarmStart w;
            w.plan = solvers::MakePhysicalGuess(model, srbm, cfg.solver->NlpOptions(), c0);
            for (int k = 1; k < w.plan.c.cols(); ++k)
              for (int e = 0; e < 12; ++e) {
                w.plan.c(e, k) += 0.03 * u(warm_rng);
                w.plan.f(e, k) *= 1.0 + 0.3 * u(warm_rng);
                w.plan.q(e, k) += 0.1 * u(warm_rng);
              }
            for_unique.push_back(cfg.solver->Solve(c0, solvers::StartKind::kWarm, &w));
          }
          UniqueTally& t = unique[best_key];
          ++t.n;
          const UniqueOutcome uo = CompareSolutions(for_unique);
          t.all_ok += uo.all_ok ? 1 : 0;
          t.same += uo.all_ok && uo.max_rel_diff <= 1e-3 ? 1 : 0;
          t.diffs.push_back(uo.max_rel_diff_ok);
          if (uo.n_ok >= 2) {
            ++t.two_ok;
            t.same_ok += uo.max_rel_diff_ok <= 1e-3 ? 1 : 0;
          }
          const bool same = uo.all_ok && uo.max_rel_diff <= 1e-3;
          unique_csv << sample_name << ',' << i << ',' << best_key << ',' << for_unique.size()
                     << ',' << uo.n_ok << ',' << (uo.all_ok ? 1 : 0) << ',' << (same ? 1 : 0)
                     << ',' << uo.max_rel_diff << ',' << uo.max_rel_diff_ok << ','
                     << uo.worst_row << ',' << uo.worst_knot << ',' << uo.costs << '\n';
          unique_csv.flush();
          std::cerr << "bench-solve: unique " << best_key << " condition " << i << ": "
                    << uo.n_ok << "/" << for_unique.size() << " ok, max rel. diff "
                    << uo.max_rel_diff_ok << (same ? " (same)" : "") << "; so far same "
                    << t.same << "/" << t.n << ", all ok " << t.all_ok << "\n";
        }
      }
    }
  }
  progress.Finish();
  csv.Close();

  // Summary table (stdout + summary.csv).
  const std::filesystem::path sum_path = ctx.OutputPath("summary.csv");
  common::CsvWriter sum(sum_path,
                        {"group", "n", "ok_rate", "converged", "acceptable", "budget_exceeded",
                         "infeasible", "failed", "checker_ok", "time_median", "time_p95",
                         "time_max", "cpu_time_median", "cpu_time_p95", "iterations_median", "iterations_p95",
                         "time_per_iteration_median", "cpu_time_per_iteration_median", "linear_solver_share", "evals_share",
                         "orientation_error_median", "orientation_error_max",
                         "position_error_median"});
  nlohmann::json results = nlohmann::json::object();
  int width = 36;
  for (const std::string& name : group_order) width = std::max(width, static_cast<int>(name.size()));
  std::printf("%-*s %5s %7s %5s %5s %5s %5s %5s %8s %8s %8s %8s %8s %6s %6s %8s %8s %6s %6s %8s\n",
              width, "group", "n", "ok%", "conv", "acc", "budg", "inf", "fail", "t_med", "t_p95",
              "t_max", "cpu_med", "cpu_p95", "it_med", "it_p95", "ms/iter", "cpu_ms/it", "mumps", "evals",
              "orient");
  for (const std::string& name : group_order) {
    const Group& g = groups[name];
    auto st = [&](const char* s) {
      auto it = g.by_status.find(s);
      return it == g.by_status.end() ? 0 : it->second;
    };
    const double ok_rate = static_cast<double>(g.ok) / g.n;
    const double lin_share = g.total > 0 ? g.linear / g.total : 0.0;
    const double ev_share = g.total > 0 ? g.evals / g.total : 0.0;
    const double orient_med = Percentile(g.orient, 50);
    const double orient_max = g.orient.empty() ? std::nan("") : *std::max_element(g.orient.begin(), g.orient.end());
    std::printf(
        "%-*s %5d %6.1f%% %5d %5d %5d %5d %5d %8.3f %8.3f %8.3f %8.3f %8.3f %6.0f %6.0f %8.2f "
        "%8.2f %5.0f%% %5.0f%% %8.4f\n",
        width, name.c_str(), g.n, 100.0 * ok_rate, st("converged"), st("acceptable"),
        st("budget_exceeded"), st("infeasible"), st("failed"), Percentile(g.time, 50),
        Percentile(g.time, 95), Percentile(g.time, 100), Percentile(g.cpu, 50),
        Percentile(g.cpu, 95), Percentile(g.iters, 50),
        Percentile(g.iters, 95), 1e3 * Percentile(g.time_per_iter, 50),
        1e3 * Percentile(g.cpu_per_iter, 50), 100.0 * lin_share,
        100.0 * ev_share, orient_med);
    sum.WriteRow(std::vector<common::CsvCell>{
        name, std::int64_t(g.n), ok_rate, std::int64_t(st("converged")),
        std::int64_t(st("acceptable")), std::int64_t(st("budget_exceeded")),
        std::int64_t(st("infeasible")), std::int64_t(st("failed")), std::int64_t(g.checker_ok),
        Percentile(g.time, 50), Percentile(g.time, 95), Percentile(g.time, 100),
        Percentile(g.cpu, 50), Percentile(g.cpu, 95),
        Percentile(g.iters, 50), Percentile(g.iters, 95), Percentile(g.time_per_iter, 50),
        Percentile(g.cpu_per_iter, 50), lin_share, ev_share, orient_med, orient_max, Percentile(g.pos, 50)});
    results[name] = {{"n", g.n},
                     {"ok_rate", ok_rate},
                     {"time_median_s", Percentile(g.time, 50)},
                     {"time_p95_s", Percentile(g.time, 95)},
                     {"cpu_time_median_s", Percentile(g.cpu, 50)},
                     {"iterations_median", Percentile(g.iters, 50)},
                     {"time_per_iteration_median_s", Percentile(g.time_per_iter, 50)},
                     {"cpu_time_per_iteration_median_s", Percentile(g.cpu_per_iter, 50)},
                     {"iterations_p95", Percentile(g.iters, 95)},
                     {"cpu_time_p95_s", Percentile(g.cpu, 95)},
                     {"cpu_time_max_s", Percentile(g.cpu, 100)},
                     {"checker_ok", g.checker_ok},
                     {"converged", st("converged")},
                     {"linear_solver_share", lin_share},
                     {"orientation_error_median", orient_med}};
  }
  sum.Close();
  for (const auto& [key, v] : best) {
    int n_ok = 0;
    for (int b : v) n_ok += b;
    const double rate = v.empty() ? 0.0 : static_cast<double>(n_ok) / v.size();
    std::printf("best start per condition  %-*s %d/%zu = %.1f%% converged + checker clean\n",
                width - 10, key.c_str(), n_ok, v.size(), 100.0 * rate);
    results["best_start/" + key] = rate;
  }

  for (const auto& [key, t] : unique) {
    const double rate = t.n ? static_cast<double>(t.same) / t.n : 0.0;
    std::printf("unique optimum (%d starts)  %-*s same plan %d/%d = %.1f%% (all starts ok %d; "
                "max rel. knot-state diff among ok starts median %.2e); among ok starts: same %d/%d\n",
                static_cast<int>(starts.size()) + opt.uniqueness, width - 10, key.c_str(), t.same,
                t.n, 100.0 * rate, t.all_ok, Percentile(t.diffs, 50), t.same_ok, t.two_ok);
    results["unique/" + key] = {{"n", t.n}, {"same", t.same}, {"all_ok", t.all_ok},
                                {"rate", rate}, {"max_rel_diff_median", Percentile(t.diffs, 50)},
                                {"two_ok", t.two_ok}, {"same_among_ok", t.same_ok}};
  }

  // Solution quality of every start against the reference start, on the conditions both
  // solved ok: the same first-contact knot on every leg, and the final costs.
  if (!quality.empty()) {
    common::CsvWriter qcsv(ctx.OutputPath("quality.csv"),
                           {"comparison", "n", "both_ok", "same_first_contact", "cost_median",
                            "reference_cost_median"});
    for (const auto& [key, q] : quality) {
      const double same = q.both_ok ? static_cast<double>(q.same_contact) / q.both_ok : std::nan("");
      std::printf("quality  %-*s both ok %d/%d, same first-contact pattern %d/%d, cost median "
                  "%.3g vs %.3g\n",
                  width, key.c_str(), q.both_ok, q.n, q.same_contact, q.both_ok,
                  Percentile(q.cost, 50), Percentile(q.cost_ref, 50));
      qcsv.WriteRow(std::vector<common::CsvCell>{key, std::int64_t(q.n), std::int64_t(q.both_ok),
                                                 same, Percentile(q.cost, 50),
                                                 Percentile(q.cost_ref, 50)});
      results["quality/" + key] = {{"n", q.n},
                                   {"both_ok", q.both_ok},
                                   {"same_first_contact", q.same_contact},
                                   {"cost_median", Percentile(q.cost, 50)},
                                   {"reference_cost_median", Percentile(q.cost_ref, 50)}};
    }
    qcsv.Close();
  }

  // Box plot of solve times per group, from a table with one column per group (padded
  // with nan), which gnuplot reads without string filtering.
  {
    std::vector<std::string> cols;
    size_t rows = 0;
    for (const std::string& name : group_order) {
      std::string c = "g_" + name;
      for (char& ch : c) {
        if (ch == '/' || ch == '-' || ch == '.') ch = '_';
      }
      cols.push_back(c);
      rows = std::max(rows, groups[name].time.size());
    }
    common::CsvWriter box(ctx.OutputPath("solve_times_by_group.csv"), cols);
    for (size_t i = 0; i < rows; ++i) {
      std::vector<double> v;
      for (const std::string& name : group_order) {
        const std::vector<double>& t = opt.cpu_budget ? groups[name].cpu : groups[name].time;
        v.push_back(i < t.size() ? t[i] : std::nan(""));
      }
      box.WriteRow(v);
    }
    box.Close();
  }
  {
    std::ostringstream gp;
    gp << "set datafile separator ','\n"
       << "set style fill solid 0.3\nset style data boxplot\nset boxwidth 0.5\n"
       << "set ylabel '" << (opt.cpu_budget ? "solve CPU time [s]" : "solve wall time [s]")
       << "'\nset title 'landkit bench-solve: solve time per group'\n"
       << "set xtics rotate by -30 nomirror\nunset key\nset grid y\n";
    gp << "set xrange [0.5:" << group_order.size() + 0.5 << "]\n";
    gp << "set xtics (";
    for (size_t i = 0; i < group_order.size(); ++i) {
      gp << (i ? ", " : "") << report::GnuplotQuote(group_order[i]) << " " << i + 1;
    }
    gp << ")\nplot \\\n";
    for (size_t i = 0; i < group_order.size(); ++i) {
      gp << "  'solve_times_by_group.csv' every ::1 using (" << i + 1 << "):" << i + 1
         << " notitle" << (i + 1 < group_order.size() ? ", \\\n" : "\n");
    }
    report::GnuplotRenderer renderer;
    const report::PlotResult pr = renderer.RenderPng(ctx.OutputPath("solve_times.png"), gp.str());
    if (pr.status == report::PlotStatus::kFailed) {
      std::cerr << "landkit bench-solve: warning: box plot failed: " << pr.message << "\n";
    } else if (pr.status == report::PlotStatus::kRendered) {
      ctx.manifest().outputs.push_back("solve_times.gp");
    }
  }

  nlohmann::json variant_json = nlohmann::json::array();
  for (const BenchVariant& v : variants) {
    variant_json.push_back({{"name", v.name},
                            {"overrides", v.spec},
                            {"nlp", NlpOptionsToJson(v.nlp)},
                            {"ipopt", IpoptOptionsToJson(v.ipopt)}});
  }
  nlohmann::json tr_names = nlohmann::json::array();
  for (auto t : transcriptions) tr_names.push_back(solvers::TranscriptionName(t));
  nlohmann::json st_names = nlohmann::json::array();
  for (const BenchStart& s : starts) st_names.push_back(s.name);
  ctx.manifest().results = results;
  ctx.WriteManifestFile({{"sample", opt.sample},
                         {"beyond", opt.beyond},
                         {"only_beyond", opt.only_beyond},
                         {"starts", st_names},
                         {"transcriptions", tr_names},
                         {"variants", variant_json},
                         {"robot_dir", robot_dir.string()},
                         {"nlp_source", nlp_source},
                         {"network", any_network ? network_path.string() : std::string()},
                         {"nlp", NlpOptionsToJson(base)},
                         {"ipopt", IpoptOptionsToJson(ipopt)},
                         {"omp_num_threads", OmpNumThreadsText()}});
  std::cout << "wrote " << ctx.out_dir().string() << "\n";
  return common::kExitOk;
}

void RegisterBenchSolveCommand(CLI::App& app, CliSession& session) {
  auto opt = std::make_shared<BenchSolveOptions>();
  CLI::App* sub = app.add_subcommand(
      "bench-solve", "Benchmark the landing solve over a seeded sample of falling conditions.");
  AddCommonOptions(*sub, opt->common);
  sub->add_option("--sample", opt->sample, "conditions per sample")->capture_default_str();
  sub->add_flag("--beyond", opt->beyond, "also the sample beyond Table 1 (reported separately)");
  sub->add_option("--starts", opt->starts,
                  "comma list of cold, two_stage, nn (primal warm start from the warm-start "
                  "network's prediction, --network), nn_central (the same with multipliers on "
                  "the central path at mu 1e-3)")
      ->capture_default_str();
  sub->add_option("--dataset", opt->dataset,
                  "solve the conditions of a `landkit dataset` file instead of a seeded sample "
                  "(at most --sample of them)");
  sub->add_option("--split", opt->split,
                  "with --dataset: only the test part of a train-warmstart split.csv (the "
                  "held-out conditions the network never saw)");
  sub->add_option("--network", opt->network,
                  "warm-start network for the nn start (default data/warmstart/warmstart.mlp)");
  sub->add_option("--transcriptions", opt->transcriptions,
                  "comma list (forward_euler, trapezoidal, ...); default: the config's");
  sub->add_option("--budget", opt->budget, "wall-clock budget per solve, s")->capture_default_str();
  sub->add_flag("--only-beyond", opt->only_beyond, "only the sample beyond Table 1");
  sub->add_flag("--warm", opt->warm,
                "add warm-start rows per condition: warm-exact, warm-neighbour (1 % of range), "
                "replan-0.1s (shift 0) and replan-0.1s-shifted");
  sub->add_option("--uniqueness", opt->uniqueness,
                  "extra perturbed primal starts per condition; reports how often every start "
                  "gives the same plan (max knot-state difference <= 1e-3 relative)");
  sub->add_flag("--cpu-budget", opt->cpu_budget,
                "count the budget in solver-thread CPU time (shared, overloaded machines)");
  sub->add_option("--robot", opt->robot_dir, "robot directory (URDF + robot.yaml)");
  sub->add_option("--variant", opt->variants,
                  "NAME[:key=value,...] option overrides compared in one run (repeatable); keys: "
                  "transcription, knee_constraint, knee_min_height, scale_forces, "
                  "complementarity_eps, no_slip_eps, stage1_complementarity_eps, "
                  "weight_omega_running, weight_force_rate, objective, weight_foot, foot_slope_front, "
                  "foot_slope_hind, weight_force_effort, weight_joint, weight_load_share, force_effort_fz_share, initial_feet, heading_frame, free_initial_feet, "
                  "guess_joint_angles, mu_strategy, mu_init, tol, "
                  "linear_solver, nlp_solver (ipopt | ipm), ipopt.<raw Ipopt option>");
  sub->callback([opt, &session]() { session.exit_code = RunBenchSolveCommand(*opt, session); });
}

}  // namespace landkit::analyses

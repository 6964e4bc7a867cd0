// Linear-solver benchmark of the landing NLP: Ipopt + MUMPS (the reference) against the
// structured KKT solver (solvers/planning/kkt/), the same seeded conditions solved by both in one run.
//
//   OMP_NUM_THREADS=1 build/tests/benchmarks/bench_kkt [--sample 40] [--seed 1]
//       [--start two_stage|cold] [--budget 2] [--beyond] [--csv FILE] [--report-at N]
//   OMP_NUM_THREADS=1 build/tests/benchmarks/bench_kkt --profile 200 [--repeat 20]
//
// --profile K: solve the first condition with the structured solver, keep the first K
// augmented systems Ipopt factored, then time the structured factorization, the solve and
// MUMPS on each of them in isolation (CPU, medians over matrices of the per-matrix mean over
// --repeat runs); a loop suited to `perf record`.
//
// Conditions: uniform over Table 1 of the paper (roll +-pi/4, pitch +-pi/3, yaw +-pi/2,
// omega +-1 rad/s, v_x,y +-1.5 m/s, v_z in [-6, -2] m/s), or with --beyond over the wider
// range (v_z in [-8, -0.5], |pitch| <= 1.3, |roll| <= 1.0). The budget counts solver CPU time
// (the machine is shared). Per solver it prints: ok rate (converged and plan checker clean),
// converged rate, CPU per solve (median, p95), CPU per iteration over all iterations of all
// solves (median, p99; from the adapter's per-iteration CPU stamps), the structured solver's
// path counters, and the plan agreement on conditions both converged (max |x_a - x_b| over
// the decision vector relative to max |x_a|), and where the solves' time goes. --report-at N
// also prints the summary after the first N conditions (the same conditions a --sample N
// run with the same seed draws). Exit 0: it measures, it does not gate.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <vector>


#include "plant/robot_loader.h"
#include "plant/srbm_params.h"
#include "solvers/planning/kkt/mumps_fallback.h"
#include "solvers/planning/kkt/structured_kkt.h"
#include "solvers/planning/kkt/structured_solver.h"
#include "solvers/planning/landing_solver.h"
#include "toolkit/common/cpu_time.h"

namespace {

using landkit::solvers::FallCondition;
using landkit::solvers::LandingSolveResult;
using landkit::solvers::LandingSolver;

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

// Times the factorization pieces on captured matrices (see --profile above).
int Profile(const std::vector<landkit::solvers::kkt::CapturedMatrix>& mats, int repeat) {
  using landkit::solvers::kkt::MumpsFallback;
  using landkit::solvers::kkt::StructuredKkt;
  std::vector<double> t_factor, t_factor_lapack, t_solve, t_mumps_factor, t_mumps_solve;
  int structured_ok = 0, inertia_equal = 0, used = 0;
  for (const auto& m : mats) {
    if (m.stage.empty()) continue;
    ++used;
    StructuredKkt kkt;
    std::string why;
    if (!kkt.Analyse(m.n, m.ia.data(), m.ja.data(), 1, m.stage, &why)) continue;
    std::vector<double> b(m.n), x(m.n);
    for (int i = 0; i < m.n; ++i) b[i] = std::sin(1.3 * i + 0.2);
    bool ok = true;
    double t0 = landkit::common::ThreadCpuSeconds();
    for (int r = 0; r < repeat; ++r) ok = ok && kkt.Factor(m.a.data()) == StructuredKkt::FactorStatus::kOk;
    t_factor.push_back((landkit::common::ThreadCpuSeconds() - t0) / repeat);
    if (!ok) continue;
    {  // the same with LAPACK's dsytrf_rk for the block pivots
      StructuredKkt lapack;
      lapack.SetBlockKernel(landkit::solvers::kkt::BlockTridiagonalLdlt::BlockKernel::kLapack);
      lapack.Analyse(m.n, m.ia.data(), m.ja.data(), 1, m.stage, &why);
      t0 = landkit::common::ThreadCpuSeconds();
      for (int r = 0; r < repeat; ++r) lapack.Factor(m.a.data());
      t_factor_lapack.push_back((landkit::common::ThreadCpuSeconds() - t0) / repeat);
    }
    ++structured_ok;
    t0 = landkit::common::ThreadCpuSeconds();
    for (int r = 0; r < repeat; ++r) kkt.Solve(b.data(), x.data(), 3, 1e-15);
    t_solve.push_back((landkit::common::ThreadCpuSeconds() - t0) / repeat);
    MumpsFallback mumps;
    mumps.SetPattern(m.n, m.ia.data(), m.ja.data(), 1);
    mumps.Factor(m.a.data());  // analysis on the first call, not timed
    const int mumps_reps = std::max(1, repeat / 4);
    t0 = landkit::common::ThreadCpuSeconds();
    for (int r = 0; r < mumps_reps; ++r) mumps.Factor(m.a.data());
    t_mumps_factor.push_back((landkit::common::ThreadCpuSeconds() - t0) / mumps_reps);
    t0 = landkit::common::ThreadCpuSeconds();
    for (int r = 0; r < mumps_reps; ++r) {
      std::vector<double> y = b;
      mumps.Solve(y.data());
    }
    t_mumps_solve.push_back((landkit::common::ThreadCpuSeconds() - t0) / mumps_reps);
    inertia_equal += mumps.NumNegative() == kkt.NumNegative();
  }
  std::printf("bench_kkt --profile: %zu matrices captured, %d labelled, %d factored by the "
              "structured path, inertia equal to MUMPS on %d\n",
              mats.size(), used, structured_ok, inertia_equal);
  std::printf("CPU ms (median over matrices / p95): structured factor %.3f / %.3f (LAPACK "
              "block kernel %.3f / %.3f), solve "
              "(refined) %.3f / %.3f; MUMPS factor %.3f / %.3f, solve %.3f / %.3f\n",
              1e3 * Quantile(t_factor, 0.5), 1e3 * Quantile(t_factor, 0.95),
              1e3 * Quantile(t_factor_lapack, 0.5), 1e3 * Quantile(t_factor_lapack, 0.95),
              1e3 * Quantile(t_solve, 0.5), 1e3 * Quantile(t_solve, 0.95),
              1e3 * Quantile(t_mumps_factor, 0.5), 1e3 * Quantile(t_mumps_factor, 0.95),
              1e3 * Quantile(t_mumps_solve, 0.5), 1e3 * Quantile(t_mumps_solve, 0.95));
  return 0;
}

struct Tally {
  std::string name;
  int ok = 0, converged = 0;
  std::vector<double> solve_cpu, iter_cpu, iterations;
  // Time split summed over all solves (s): Ipopt's own wall-clock timer of the augmented
  // system solves (assembly + linear solver), our wall-clock timers of the function
  // evaluations, the solves' wall and CPU time.
  double lin_wall = 0.0, evals_wall = 0.0, solve_wall = 0.0, solve_cpu_sum = 0.0;
  LandkitKktStats kkt{};
};

}  // namespace

int main(int argc, char** argv) {
  int sample = 40;
  unsigned long long seed = 1;
  double budget = 2.0;
  bool beyond = false;
  int profile = 0, repeat = 20, report_at = 0;
  std::string start = "two_stage", csv_path;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "bench_kkt: error: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--sample") sample = std::stoi(next());
    else if (a == "--seed") seed = std::stoull(next());
    else if (a == "--budget") budget = std::stod(next());
    else if (a == "--start") start = next();
    else if (a == "--csv") csv_path = next();
    else if (a == "--beyond") beyond = true;
    else if (a == "--report-at") report_at = std::stoi(next());
    else if (a == "--profile") profile = std::stoi(next());
    else if (a == "--repeat") repeat = std::max(1, std::stoi(next()));
    else {
      std::fprintf(stderr, "bench_kkt: error: unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  const landkit::plant::RobotModel model =
      landkit::plant::LoadRobotModel(LANDKIT_SOURCE_DIR "/data/robots/mini_cheetah");
  const landkit::plant::SrbmParams srbm = landkit::plant::MakeSrbmParams(model);
  const landkit::solvers::StartKind kind = landkit::solvers::ParseStartKind(start);

  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double roll_max = beyond ? 1.0 : M_PI / 4, pitch_max = beyond ? 1.3 : M_PI / 3;
  std::uniform_real_distribution<double> uz(beyond ? -8.0 : -6.0, beyond ? -0.5 : -2.0);
  std::vector<FallCondition> conditions(sample);
  for (FallCondition& c : conditions) {
    c.rpy = Eigen::Vector3d(roll_max * u(rng), pitch_max * u(rng), M_PI / 2 * u(rng));
    c.omega_B = Eigen::Vector3d(u(rng), u(rng), u(rng));
    c.v_W = Eigen::Vector3d(1.5 * u(rng), 1.5 * u(rng), uz(rng));
  }

  if (profile > 0) {
    landkit::solvers::IpoptOptions o = landkit::solvers::LandingIpoptDefaults();
    o.wall_time_budget = 60.0;
    o.budget_on_cpu_time = true;
    o.linear_solver = "structured";
    LandingSolver solver(model, srbm, landkit::solvers::LandingNlpOptions{}, o);
    landkit_kkt_set_capture(profile);
    const LandingSolveResult r = solver.Solve(conditions.at(0), kind);
    landkit_kkt_set_capture(0);
    std::printf("bench_kkt --profile: condition 0 %s in %d iterations\n",
                landkit::solvers::SolveStatusName(r.status), r.iterations);
    return Profile(landkit::solvers::kkt::TakeCapturedMatrices(), repeat);
  }

  const std::vector<std::string> names = {"mumps", "structured"};
  std::vector<std::unique_ptr<LandingSolver>> solvers;
  std::vector<Tally> tallies;
  for (const std::string& n : names) {
    landkit::solvers::IpoptOptions o = landkit::solvers::LandingIpoptDefaults();
    o.wall_time_budget = budget;
    o.budget_on_cpu_time = true;
    o.linear_solver = n;
    solvers.push_back(std::make_unique<LandingSolver>(model, srbm, landkit::solvers::LandingNlpOptions{}, o));
    Tally t;
    t.name = n;
    tallies.push_back(t);
  }
  std::ofstream csv;
  if (!csv_path.empty()) {
    csv.open(csv_path);
    csv << "index,solver,status,ok,iterations,cpu_time,cpu_per_iteration,plan_diff_rel\n";
  }
  int both = 0, same_plan = 0, ok_only_mumps = 0, ok_only_structured = 0;
  std::vector<double> diffs;
  auto summary = [&](int done) {
    std::printf("bench_kkt: %d %s conditions (seed %llu), start %s, CPU budget %.2f s\n", done,
                beyond ? "beyond-Table-1" : "Table 1", seed, start.c_str(), budget);
    std::printf("%-11s %6s %6s %9s %9s %8s %10s %10s %7s\n", "solver", "ok", "conv", "cpu_med_s",
                "cpu_p95_s", "it_med", "ms/it_med", "ms/it_p99", "p99/med");
    for (const Tally& t : tallies) {
      const double med = 1e3 * Quantile(t.iter_cpu, 0.5), p99 = 1e3 * Quantile(t.iter_cpu, 0.99);
      std::printf("%-11s %5.1f%% %5.1f%% %9.3f %9.3f %8.1f %10.2f %10.2f %7.2f\n", t.name.c_str(),
                  100.0 * t.ok / done, 100.0 * t.converged / done, Quantile(t.solve_cpu, 0.5),
                  Quantile(t.solve_cpu, 0.95), Quantile(t.iterations, 0.5), med, p99, p99 / med);
    }
    const LandkitKktStats& k = tallies[1].kkt;
    std::printf("structured path: %ld factorizations, %ld structured (%.1f%%), MUMPS fallbacks: "
                "%ld no structure, %ld pivot, %ld probe, %ld at solve; %ld solves, %.2f refinement "
                "steps/solve, max backward error %.1e; CPU %.3f ms/factorization, %.3f ms/solve\n",
                k.factorizations, k.structured, 100.0 * k.structured / std::max(1L, k.factorizations),
                k.fallback_no_structure, k.fallback_pivot, k.fallback_probe, k.fallback_solve, k.solves,
                static_cast<double>(k.refinement_steps) / std::max(1L, k.solves), k.max_backward_error,
                1e3 * k.factor_cpu / std::max(1L, k.factorizations), 1e3 * k.solve_cpu / std::max(1L, k.solves));
    // Where an iteration's time goes. Shares of the solves' wall time (Ipopt's and our timers
    // are wall clock); the library's own factor + solve CPU as a share of the solves' CPU.
    for (const Tally& t : tallies) {
      const double wall = std::max(t.solve_wall, 1e-12);
      std::printf("split %-10s: of solve wall time %.2f s: Ipopt aug. system solves %.1f%%, "
                  "function evaluations %.1f%%, rest of Ipopt %.1f%%",
                  t.name.c_str(), t.solve_wall, 100.0 * t.lin_wall / wall,
                  100.0 * t.evals_wall / wall, 100.0 * (wall - t.lin_wall - t.evals_wall) / wall);
      if (t.kkt.factorizations > 0) {
        std::printf("; libpardiso factor+solve CPU %.1f%% of solve CPU %.2f s",
                    100.0 * (t.kkt.factor_cpu + t.kkt.solve_cpu) / std::max(t.solve_cpu_sum, 1e-12),
                    t.solve_cpu_sum);
      }
      std::printf("\n");
    }
    std::printf("plans: both converged on %d; same plan (max rel diff <= 1e-3) on %d; rel diff median %.1e, max %.1e\n",
                both, same_plan, Quantile(diffs, 0.5), diffs.empty() ? std::nan("") : *std::max_element(diffs.begin(), diffs.end()));
    std::printf("ok on one solver only: mumps %d, structured %d\n", ok_only_mumps, ok_only_structured);
    std::fflush(stdout);
  };
  for (int i = 0; i < sample; ++i) {
    std::vector<LandingSolveResult> res;
    for (size_t s = 0; s < names.size(); ++s) {
      landkit_kkt_reset_stats();
      res.push_back(solvers[s]->Solve(conditions[i], kind));
      LandkitKktStats st{};
      landkit_kkt_get_stats(&st);
      Tally& t = tallies[s];
      t.kkt.factorizations += st.factorizations;
      t.kkt.structured += st.structured;
      t.kkt.fallback_no_structure += st.fallback_no_structure;
      t.kkt.fallback_pivot += st.fallback_pivot;
      t.kkt.fallback_probe += st.fallback_probe;
      t.kkt.fallback_solve += st.fallback_solve;
      t.kkt.solves += st.solves;
      t.kkt.refinement_steps += st.refinement_steps;
      t.kkt.factor_cpu += st.factor_cpu;
      t.kkt.solve_cpu += st.solve_cpu;
      t.kkt.max_backward_error = std::max(t.kkt.max_backward_error, st.max_backward_error);
      const LandingSolveResult& r = res.back();
      t.ok += r.Ok();
      t.converged += r.status == landkit::solvers::SolveStatus::kConverged;
      t.solve_cpu.push_back(r.solve_cpu_time);
      t.lin_wall += r.time_linear_solver;
      t.evals_wall += r.time_function_evals;
      t.solve_wall += r.solve_time;
      t.solve_cpu_sum += r.solve_cpu_time;
      t.iterations.push_back(r.iterations);
      for (const landkit::solvers::SolveResult& stage : r.stages) {
        double prev = 0.0;
        for (size_t k = 0; k < stage.iteration_cpu.size(); ++k) {
          if (k > 0) t.iter_cpu.push_back(stage.iteration_cpu[k] - prev);
          prev = stage.iteration_cpu[k];
        }
      }
    }
    ok_only_mumps += res[0].Ok() && !res[1].Ok();
    ok_only_structured += !res[0].Ok() && res[1].Ok();
    double rel = std::nan("");
    const bool conv = res[0].status == landkit::solvers::SolveStatus::kConverged &&
                      res[1].status == landkit::solvers::SolveStatus::kConverged;
    if (conv) {
      double worst = 0.0, scale = 0.0;
      for (size_t k = 0; k < res[0].x.size(); ++k) {
        worst = std::max(worst, std::abs(res[0].x[k] - res[1].x[k]));
        scale = std::max(scale, std::abs(res[0].x[k]));
      }
      rel = worst / std::max(scale, 1e-12);
      diffs.push_back(rel);
      ++both;
      same_plan += rel <= 1e-3;
    }
    for (size_t s = 0; s < names.size(); ++s) {
      const LandingSolveResult& r = res[s];
      if (csv.is_open()) {
        csv << i << ',' << names[s] << ',' << landkit::solvers::SolveStatusName(r.status) << ','
            << r.Ok() << ',' << r.iterations << ',' << r.solve_cpu_time << ','
            << r.solve_cpu_time / std::max(1, r.iterations) << ',' << rel << '\n';
      }
    }
    std::fprintf(stderr, "bench_kkt: %d/%d  mumps %s %d it %.3f s | structured %s %d it %.3f s | diff %.1e\n",
                 i + 1, sample, landkit::solvers::SolveStatusName(res[0].status), res[0].iterations,
                 res[0].solve_cpu_time, landkit::solvers::SolveStatusName(res[1].status),
                 res[1].iterations, res[1].solve_cpu_time, rel);
    if (i + 1 == report_at && report_at < sample) summary(report_at);
  }
  summary(sample);
  return 0;
}

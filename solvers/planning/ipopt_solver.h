// Ipopt adapter: solves any SparseNlp (sparse_nlp.h) with Ipopt 3.11 + MUMPS and returns the
// outcome as a value (SolveResult). Ipopt headers appear only in ipopt_solver.cc.
//
// Guarantees and limits (of Debian's Ipopt 3.11 + MUMPS):
// - One IpoptSolver keeps one IpoptApplication for its lifetime. Solving the same SparseNlp
//   object again (same sizes) calls ReOptimizeTNLP, which keeps the problem structure and the
//   symbolic analysis; a different problem goes through OptimizeTNLP.
// - The wall-clock budget is enforced from Ipopt's intermediate callback (3.11's max_cpu_time
//   accumulates across re-solves and counts user CPU only, so it is not used). The budget is
//   checked once per iteration: a solve can overrun it by at most one iteration.
// - MUMPS (the only linear solver in Debian's Ipopt) is not thread-safe: all solves of a
//   process are serialized by one process-wide mutex inside Solve(). Run parallel sweeps as
//   separate processes with OMP_NUM_THREADS=1 (Debian's MUMPS uses OpenMP; two processes side
//   by side on 2 cores otherwise spend half their time in the kernel).
// - Solve() never throws for numerical outcomes (those are statuses); it throws
//   common::ConfigError only for an invalid option (unknown Ipopt option name or bad value).
#pragma once

#include <atomic>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "solvers/planning/sparse_nlp.h"
#include "toolkit/common/solve_status.h"

namespace landkit::solvers {

// The status of a solve and its spellings (toolkit/common/solve_status.h): kConverged
// (Ipopt's "Solve_Succeeded"), kAcceptable ("Solved_To_Acceptable_Level"), kBudgetExceeded
// (wall-clock budget or max_iter reached; x is the best iterate seen), kInfeasible (Ipopt
// detected local infeasibility), kFailed (anything else). SolveStatusName gives "converged",
// "acceptable", "budget_exceeded", "infeasible", "failed"; ParseSolveStatus reads them back.
using common::kSolveStatusNames;
using common::ParseSolveStatus;
using common::SolveStatus;
using common::SolveStatusName;

struct IpoptOptions {
  double tol = 1e-4;               // Ipopt "tol" (scaled NLP error)
  double acceptable_tol = 1e-3;    // Ipopt "acceptable_tol"
  int acceptable_iter = 15;        // Ipopt "acceptable_iter"; 0 disables acceptable termination
  double constr_viol_tol = 1e-4;   // Ipopt "constr_viol_tol" (absolute, unscaled)
  double wall_time_budget = 2.0;   // s per Solve(), >= 0; checked every iteration
  // Count the budget in CPU time of the solving thread instead of wall-clock time. Only for
  // benchmarks on a shared, overloaded machine, where wall time measures the neighbours;
  // the controller's budget is wall-clock.
  bool budget_on_cpu_time = false;
  int max_iter = 3000;             // Ipopt "max_iter"
  bool mu_adaptive = true;         // mu_strategy adaptive (else monotone)
  double mu_init = 0.1;            // Ipopt "mu_init" (used by monotone mu and cold starts)
  // "structured" (the default: landkit's stage-wise KKT factorization behind Ipopt's
  // PARDISO interface, solvers/planning/kkt/; it uses the NLP's StageStructure() and falls
  // back to MUMPS where that does not fit, e.g. an NLP without one) or "mumps" (Ipopt's own
  // MUMPS, the reference it is benchmarked against, reports/kkt_benchmark.md).
  std::string linear_solver = "structured";
  // Which interior-point implementation solves the NLP: "ipopt" (the default and the
  // reference: Ipopt 3.11 through this adapter) or "ipm" (landkit's own primal-dual method,
  // solvers/planning/ipm/, which reads the same options; linear_solver, print_level,
  // derivative_test and extra are Ipopt-only). LandingSolver dispatches on it.
  std::string nlp_solver = "ipopt";
  int print_level = 0;             // Ipopt console output, 0..12
  // Ipopt's gradient-based NLP scaling is always used (no user scaling hints).
  double nlp_scaling_max_gradient = 100.0;  // gradient-based scaling threshold
  // Run Ipopt's second-order derivative checker at the starting point before the solve;
  // the result's derivative_test_errors counts the entries it flagged.
  bool derivative_test = false;
  double derivative_test_tol = 1e-4;
  // Raw Ipopt options applied last, by name; the value's type is taken from Ipopt's option
  // registry (an unknown name or unparsable value throws ConfigError at solve time).
  std::map<std::string, std::string> extra;

  // Throws common::ConfigError naming the field and the expected range.
  void Validate() const;
};

// A primal-dual start. x alone (multipliers empty) is a primal start with Ipopt's normal
// initialization; with lambda, z_l, z_u (sizes m, n, n) Ipopt's warm_start_init_point is used
// with the pushes below. A primal-dual warm start only pays on a problem with a unique optimum
// (with the landing NLP's terminal-only cost the multipliers are ~0 and carrying them gained
// nothing); tight pushes from a crude guess hurt.
struct WarmStart {
  std::vector<double> x, lambda, z_l, z_u;
  double bound_push = 1e-6;       // warm_start_bound_push and warm_start_bound_frac
  double mult_bound_push = 1e-6;  // warm_start_mult_bound_push
  double mu_init = 1e-4;          // mu_init for this solve (monotone mu honours it)
  // Monotone mu for this solve whatever IpoptOptions::mu_adaptive says: the adaptive strategy
  // ignores mu_init and raises mu in its first iterations, pushing a warm point back into the
  // interior.
  bool monotone_mu = true;
};

struct SolveResult {
  SolveStatus status = SolveStatus::kFailed;
  std::string message;            // Ipopt's return status name, plus context
  int iterations = 0;             // Ipopt iterations of this solve (restoration included)
  double wall_time = 0.0;         // s, the whole Solve() call (setup included)
  double cpu_time = 0.0;          // s, CPU time of the calling thread during Solve()
  double cost = 0.0;              // f(x) at the returned x
  double max_violation = 0.0;     // max over rows of the bound violation of g(x) and of x, unscaled
  std::vector<double> x;          // returned iterate (n)
  std::vector<double> g;          // g(x) at the returned iterate (m)
  std::vector<double> lambda;     // constraint multipliers (m), from Ipopt's final iterate
  std::vector<double> z_l, z_u;   // bound multipliers (n)
  // Time split (s): MUMPS work as Ipopt times it (StdAugSystemSolverMultiSolve: Ipopt 3.11
  // reports factorization as 0, so this is the number to read), and our own function
  // evaluations measured around every callback (total and the two big ones).
  double time_linear_solver = 0.0;
  double time_function_evals = 0.0;
  double time_jacobian = 0.0;
  double time_hessian = 0.0;
  int num_hessian_evals = 0;
  int num_jacobian_evals = 0;
  bool reoptimized = false;       // this solve reused the structure (ReOptimizeTNLP)
  // CPU time of the solving thread since the start of Solve() at each iteration callback
  // (iteration 0 first): differences are the CPU cost of single iterations.
  std::vector<double> iteration_cpu;
  bool cancelled = false;         // stopped through the cancel flag (status kFailed)
  int derivative_test_errors = -1;  // -1 = not run; else entries flagged by Ipopt's checker
  std::string derivative_test_report;  // the checker's output when it ran
};

// Max violation of lo <= v <= hi over all entries (0 when inside).
double MaxBoundViolation(const std::vector<double>& v, const std::vector<double>& lo,
                         const std::vector<double>& hi);

class IpoptSolver {
 public:
  // Throws common::ConfigError if options.Validate() fails.
  explicit IpoptSolver(IpoptOptions options);
  ~IpoptSolver();
  IpoptSolver(const IpoptSolver&) = delete;
  IpoptSolver& operator=(const IpoptSolver&) = delete;

  const IpoptOptions& options() const { return options_; }
  // Throws common::ConfigError if options.Validate() fails.
  void set_options(IpoptOptions options);

  // Solves nlp from warm (if given, sizes must match: else ConfigError) or nlp.InitialPoint().
  // Allocates (result vectors). Serialized process-wide (MUMPS).
  SolveResult Solve(SparseNlp& nlp, const WarmStart* warm = nullptr);

  // A flag checked once per Ipopt iteration (intermediate callback): when it reads true the
  // solve stops (status kFailed, cancelled = true). nullptr: none. The flag must outlive the
  // solves that use it; it may be set from another thread.
  void set_cancel_flag(const std::atomic<bool>* flag) { cancel_ = flag; }

 private:
  struct Impl;
  IpoptOptions options_;
  const std::atomic<bool>* cancel_ = nullptr;
  std::unique_ptr<Impl> impl_;
};

}  // namespace landkit::solvers

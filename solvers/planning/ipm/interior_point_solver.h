// landkit's own primal-dual interior-point method for any SparseNlp (sparse_nlp.h): the
// alternative to the Ipopt adapter (ipopt_solver.h) selected by IpoptOptions::nlp_solver =
// "ipm". It takes the same options, warm start and result types, so a caller switches by one
// field. Algorithm, limits and measurements: solvers/planning/ipm/README.md.
//
// In short: Ipopt's barrier formulation (slacks for inequality rows, fixed variables removed,
// bounds relaxed by 1e-8 relative, gradient-based NLP scaling), Fiacco-McCormick monotone mu
// or a LOQO-style adaptive mu, a filter line search with second-order correction, inertia
// correction from the exact inertia of the factorization, and the augmented system factored by
// StructuredKkt (kkt/structured_kkt.h) with MumpsFallback where the structure does not fit or
// accuracy is lost. No restoration phase: a failed line search ends the solve (kFailed,
// message "line search failed ...").
//
// Guarantees:
// - Multipliers follow Ipopt's sign conventions (grad f + J^T lambda - z_l + z_u = 0), unscaled,
//   so warm starts built from either solver's result work with both.
// - The budget (wall or CPU time, IpoptOptions) and the cancel flag are checked once per
//   iteration; iteration_cpu holds the thread CPU time at every iteration (0 first).
// - No allocation per iteration: buffers are sized when a new problem pattern is seen.
// - Solve() never throws for numerical outcomes; ConfigError for mis-sized warm starts.
// - Solves of one process are serialized by a process-wide mutex (MUMPS, used by the fallback,
//   is not thread-safe). It is not the Ipopt adapter's mutex: do not run an Ipopt solve and
//   an ipm solve concurrently in threads of one process.
#pragma once

#include <atomic>
#include <memory>

#include "solvers/planning/ipopt_solver.h"
#include "solvers/planning/sparse_nlp.h"

namespace landkit::solvers::ipm {

// Factorization counters of one solver object (cumulative; reset with ResetStats()).
struct IpmStats {
  long factorizations = 0;
  long structured = 0;         // done by StructuredKkt
  long mumps = 0;              // done by MumpsFallback (no structure, tiny pivot, accuracy)
  long inertia_corrections = 0;  // factorizations repeated with a larger delta_w / delta_c
  long soc_accepted = 0;       // second-order corrections accepted
};

class InteriorPointSolver {
 public:
  // Throws common::ConfigError if options.Validate() fails.
  explicit InteriorPointSolver(IpoptOptions options);
  ~InteriorPointSolver();
  InteriorPointSolver(const InteriorPointSolver&) = delete;
  InteriorPointSolver& operator=(const InteriorPointSolver&) = delete;

  const IpoptOptions& options() const { return options_; }
  void set_options(IpoptOptions options);
  // Same meaning as IpoptSolver::set_cancel_flag.
  void set_cancel_flag(const std::atomic<bool>* flag) { cancel_ = flag; }

  // Solves nlp from warm (sizes must match, else ConfigError) or nlp.InitialPoint().
  SolveResult Solve(SparseNlp& nlp, const WarmStart* warm = nullptr);

  const IpmStats& stats() const { return stats_; }
  void ResetStats() { stats_ = IpmStats{}; }

 private:
  struct Impl;
  IpoptOptions options_;
  const std::atomic<bool>* cancel_ = nullptr;
  IpmStats stats_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace landkit::solvers::ipm

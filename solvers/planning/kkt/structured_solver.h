// The structured KKT solver as a run-time linear solver of Ipopt 3.11.
//
// Debian's Ipopt loads a PARDISO library at run time when `linear_solver pardiso` is
// selected: it dlopens "libpardiso.so" and calls the documented PARDISO entry points
// (pardisoinit, pardiso; the presence of pardiso_ipopt_newinterface selects the calling
// convention with DPARM). This library is built with that soname and implements those entry
// points on top of StructuredKkt (stage-wise factorization, exact inertia, iterative
// refinement) with MumpsFallback behind it. How it is found: the landkit binaries link it
// (it is a DT_NEEDED dependency with a build-tree RUNPATH), so it is already loaded when
// Ipopt asks the dynamic loader for "libpardiso.so", and the loader returns the loaded object
// whose soname matches instead of searching the library path.
//
// What the solver needs besides the matrix: the stage (knot) of every augmented-system
// index. The caller (the Ipopt adapter) describes the NLP before each solve with
// landkit_kkt_set_structure(): the stage of each free variable in Ipopt's order and of each
// equality / inequality row. From that the solver labels the augmented system
//   [x (free variables), s (one slack per inequality), y_c (equalities), y_d (inequalities)]
// and, for Ipopt's restoration phase,
//   [x, n_c, p_c, n_d, p_d, s, y_c, y_d]
// (elastic variables, all eliminated). Any dimension that matches neither, a pattern the
// structured factorization cannot handle, or no structure at all: the MUMPS path.
//
// Per factorization: the structured factors are checked with a probe solve (a fixed
// right-hand side, its normwise backward error; one refinement step allowed) and accepted
// only if the probe is accurate and the negative-eigenvalue
// count is at least the number of constraint rows (fewer means a rank-deficient Jacobian,
// i.e. a (near-)singular matrix); otherwise MUMPS factors the same matrix and its inertia is
// reported. Per solve: refinement against the original matrix; a bad backward error after
// refinement switches that factorization to MUMPS. Ipopt 3.11 takes
// max(reported, expected) negative eigenvalues and cannot ask for a better factorization,
// so both checks live here.
//
// Environment (diagnostics only): LANDKIT_KKT_VERBOSE=1 prints one line per factorization
// to stderr; LANDKIT_KKT_FORCE_MUMPS=1 routes everything through the fallback.
#pragma once

#include <vector>

extern "C" {

// Stage labels of the next problem(s) solved through the PARDISO interface (copied). Called
// by the Ipopt adapter before a solve; the labels are taken by the next analysis phase.
void landkit_kkt_set_structure(const int* x_stage, int num_x, const int* eq_stage, int num_eq,
                               const int* ineq_stage, int num_ineq);
void landkit_kkt_clear_structure(void);

// Process-wide counters since the last reset.
struct LandkitKktStats {
  long factorizations;         // numeric factorizations requested by Ipopt
  long structured;             // ... done by the structured path
  long fallback_no_structure;  // ... by MUMPS: no labels / dimension or pattern did not fit
  long fallback_pivot;         // ... by MUMPS: tiny block or elimination pivot
  long fallback_probe;         // ... by MUMPS: probe solve inaccurate or inertia deficient
  long fallback_solve;         // solves switched to MUMPS after refinement failed
  long singular;               // factorizations reported singular (MUMPS said so)
  long solves;                 // right-hand sides solved
  long refinement_steps;       // summed over solves
  double max_backward_error;   // over accepted structured solves
  double factor_cpu;           // s, CPU time in factorizations (both paths)
  double solve_cpu;            // s, CPU time in solves (both paths)
};
void landkit_kkt_get_stats(struct LandkitKktStats* stats);
void landkit_kkt_reset_stats(void);

// Keep copies of the next `max_matrices` factored matrices (0 = off) for tests.
void landkit_kkt_set_capture(int max_matrices);

}  // extern "C"

namespace landkit::solvers::kkt {

// A factored augmented system as Ipopt passed it (upper-triangle CSR, 1-based), with the
// labels the solver used (empty if none) and the inertia it reported.
struct CapturedMatrix {
  int n = 0;
  std::vector<int> ia, ja;
  std::vector<double> a;
  std::vector<int> stage;
  int reported_negative = -1;
  bool structured = false;
};
// Moves out the matrices captured so far.
std::vector<CapturedMatrix> TakeCapturedMatrices();

// The stage labels for an augmented system of dimension n under the current structure
// (empty if n matches neither layout). Exposed for tests.
std::vector<int> LabelsForDimension(int n);

}  // namespace landkit::solvers::kkt

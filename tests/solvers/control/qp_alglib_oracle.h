// ALGLIB's dense QP solvers as an independent oracle for tests and the benchmark
// (libalglib-dev 3.19, headers under /usr/include/libalglib). Not for production code.
#pragma once

#include <Eigen/Core>
#include <optimization.h>

#include "tests/solvers/control/qp_test_problems.h"

namespace landkit::solvers::testing {

enum class AlglibAlgorithm { kDenseIpm, kBleic };

struct AlglibQpResult {
  int termination_type = 0;  // ALGLIB's code: > 0 success, < 0 failure (−3 inconsistent)
  Eigen::VectorXd z;
  // Multipliers in landkit's convention (Gz + g = A_eqᵀλ_eq + A_inᵀλ_in). ALGLIB's LagLC has
  // the opposite sign (g + Gz + Σ a_i LagLC_i = 0). Filled by the IPM only.
  Eigen::VectorXd lambda_eq;
  Eigen::VectorXd lambda_in;
};

// Solves p with ALGLIB. eps: the IPM's stopping tolerance on primal/dual infeasibility and
// complementarity (scaled problem; variable scales from diag(G)), or BLEIC's epsx.
inline AlglibQpResult SolveWithAlglib(const QpProblem& p, AlglibAlgorithm algorithm,
                                      double eps) {
  const int n = p.n();
  const int m_eq = p.m_eq();
  const int m_in = p.m_in();
  const int k = m_eq + m_in;
  alglib::real_2d_array a;
  a.setlength(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) a(i, j) = p.G(i, j);
  }
  alglib::real_1d_array b;
  b.setlength(n);
  for (int i = 0; i < n; ++i) b(i) = p.g(i);
  alglib::real_2d_array c;
  alglib::integer_1d_array ct;
  c.setlength(std::max(k, 1), n + 1);
  ct.setlength(std::max(k, 1));
  for (int i = 0; i < m_eq; ++i) {
    for (int j = 0; j < n; ++j) c(i, j) = p.A_eq(i, j);
    c(i, n) = p.b_eq(i);
    ct(i) = 0;
  }
  for (int i = 0; i < m_in; ++i) {
    for (int j = 0; j < n; ++j) c(m_eq + i, j) = p.A_in(i, j);
    c(m_eq + i, n) = p.b_in(i);
    ct(m_eq + i) = 1;
  }
  alglib::minqpstate state;
  alglib::minqpcreate(n, state);
  alglib::minqpsetquadraticterm(state, a, false);
  alglib::minqpsetlinearterm(state, b);
  if (k > 0) alglib::minqpsetlc(state, c, ct, k);
  alglib::minqpsetscaleautodiag(state);
  if (algorithm == AlglibAlgorithm::kDenseIpm) {
    alglib::minqpsetalgodenseipm(state, eps);
  } else {
    alglib::minqpsetalgobleic(state, 0.0, 0.0, eps, 0);
  }
  alglib::minqpoptimize(state);
  alglib::real_1d_array x;
  alglib::minqpreport rep;
  alglib::minqpresults(state, x, rep);

  AlglibQpResult out;
  out.termination_type = static_cast<int>(rep.terminationtype);
  out.z.resize(n);
  for (int i = 0; i < n; ++i) out.z(i) = x(i);
  out.lambda_eq.setZero(m_eq);
  out.lambda_in.setZero(m_in);
  if (rep.laglc.length() >= k) {
    for (int i = 0; i < m_eq; ++i) out.lambda_eq(i) = -rep.laglc(i);
    for (int i = 0; i < m_in; ++i) out.lambda_in(i) = -rep.laglc(m_eq + i);
  }
  return out;
}

}  // namespace landkit::solvers::testing

// The solver-independent interface of a sparse nonlinear program
//   min f(x)  s.t.  x_l <= x <= x_u,  g_l <= g(x) <= g_u
// with exact first and second derivatives in triplet (coordinate) form. The landing problem
// implements it; the Ipopt adapter (ipopt_solver.h) consumes it. No solver headers here.
//
// Contract: sparsity patterns are fixed for the lifetime of the object (declared once, then
// only values are filled); Hessian triplets are the lower triangle (row >= col) of
//   sigma * d2f/dx2 + sum_i lambda_i * d2g_i/dx2.
// Duplicate triplet entries are allowed and are summed by the solver.
#pragma once

#include <span>
#include <string>
#include <vector>

namespace landkit::solvers {

struct NlpSizes {
  int n = 0;          // variables
  int m = 0;          // constraints
  int nnz_jac = 0;    // triplets of the constraint Jacobian
  int nnz_hess = 0;   // triplets of the Lagrangian Hessian (lower triangle)
};

class SparseNlp {
 public:
  virtual ~SparseNlp() = default;
  virtual NlpSizes Sizes() const = 0;
  // Bounds; use +-1e20 for "no bound" (Ipopt's convention, converted by the adapter).
  virtual void Bounds(std::span<double> x_l, std::span<double> x_u, std::span<double> g_l,
                      std::span<double> g_u) const = 0;
  virtual void InitialPoint(std::span<double> x) const = 0;
  virtual double Objective(std::span<const double> x) = 0;
  virtual void ObjectiveGradient(std::span<const double> x, std::span<double> grad) = 0;
  virtual void Constraints(std::span<const double> x, std::span<double> g) = 0;
  virtual void JacobianStructure(std::span<int> rows, std::span<int> cols) const = 0;
  virtual void JacobianValues(std::span<const double> x, std::span<double> values) = 0;
  virtual void HessianStructure(std::span<int> rows, std::span<int> cols) const = 0;
  virtual void HessianValues(std::span<const double> x, double sigma,
                             std::span<const double> lambda, std::span<double> values) = 0;
  // Optional stage structure, for structure-exploiting linear solvers: the stage (e.g. knot
  // of an optimal control problem, numbered in time order) of every variable (size n) and of
  // every constraint row (size m), such that rows and Hessian entries couple only the same or
  // neighbouring stages. Returns false (the default) if the problem has no such structure.
  virtual bool StageStructure(std::span<int> var_stage, std::span<int> row_stage) const {
    (void)var_stage;
    (void)row_stage;
    return false;
  }
};

}  // namespace landkit::solvers

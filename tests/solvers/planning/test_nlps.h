// Small textbook NLPs with known answers, shared by the tests of the Ipopt adapter and of
// landkit's interior-point solver (each solver is checked on the same problems).
#pragma once

#include <span>

#include "solvers/planning/sparse_nlp.h"

namespace landkit::solvers::test_nlps {

// Hock-Schittkowski problem 71:
//   min x0 x3 (x0 + x1 + x2) + x2  s.t.  x0 x1 x2 x3 >= 25,  sum x_i^2 = rhs,  1 <= x <= 5.
// With rhs = 40 the optimum is x* = (1, 4.7429996, 3.8211499, 1.3794082), f* = 17.0140173.
// Optionally x3 is fixed (x_l = x_u) to exercise fixed-variable handling on re-solves, and the
// Hessian can be deliberately broken to check that the derivative checker catches it.
class Hs071 : public SparseNlp {
 public:
  double rhs = 40.0;
  double fixed_x3 = 0.0;  // 0 = free
  bool broken_hessian = false;

  NlpSizes Sizes() const override { return {4, 2, 8, 10}; }
  void Bounds(std::span<double> x_l, std::span<double> x_u, std::span<double> g_l,
              std::span<double> g_u) const override {
    for (int i = 0; i < 4; ++i) {
      x_l[i] = 1.0;
      x_u[i] = 5.0;
    }
    if (fixed_x3 > 0.0) x_l[3] = x_u[3] = fixed_x3;
    g_l[0] = 25.0;
    g_u[0] = 1e20;
    g_l[1] = g_u[1] = rhs;
  }
  void InitialPoint(std::span<double> x) const override {
    x[0] = 1.0;
    x[1] = 5.0;
    x[2] = 5.0;
    x[3] = fixed_x3 > 0.0 ? fixed_x3 : 1.0;
  }
  double Objective(std::span<const double> x) override {
    return x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2];
  }
  void ObjectiveGradient(std::span<const double> x, std::span<double> g) override {
    g[0] = x[3] * (2 * x[0] + x[1] + x[2]);
    g[1] = x[0] * x[3];
    g[2] = x[0] * x[3] + 1.0;
    g[3] = x[0] * (x[0] + x[1] + x[2]);
  }
  void Constraints(std::span<const double> x, std::span<double> g) override {
    g[0] = x[0] * x[1] * x[2] * x[3];
    g[1] = x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3];
  }
  void JacobianStructure(std::span<int> rows, std::span<int> cols) const override {
    for (int k = 0; k < 8; ++k) {
      rows[k] = k / 4;
      cols[k] = k % 4;
    }
  }
  void JacobianValues(std::span<const double> x, std::span<double> v) override {
    v[0] = x[1] * x[2] * x[3];
    v[1] = x[0] * x[2] * x[3];
    v[2] = x[0] * x[1] * x[3];
    v[3] = x[0] * x[1] * x[2];
    for (int i = 0; i < 4; ++i) v[4 + i] = 2.0 * x[i];
  }
  // Lower triangle, row-major: (0,0) (1,0) (1,1) (2,0) (2,1) (2,2) (3,0) (3,1) (3,2) (3,3).
  void HessianStructure(std::span<int> rows, std::span<int> cols) const override {
    int k = 0;
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c <= r; ++c) {
        rows[k] = r;
        cols[k] = c;
        ++k;
      }
    }
  }
  void HessianValues(std::span<const double> x, double s, std::span<const double> l,
                     std::span<double> v) override {
    v[0] = s * 2 * x[3] + l[1] * 2;
    v[1] = s * x[3] + l[0] * x[2] * x[3];
    v[2] = l[1] * 2;
    v[3] = s * x[3] + l[0] * x[1] * x[3];
    v[4] = l[0] * x[0] * x[3];
    v[5] = l[1] * 2;
    v[6] = s * (2 * x[0] + x[1] + x[2]) + l[0] * x[1] * x[2];
    v[7] = s * x[0] + l[0] * x[0] * x[2];
    v[8] = s * x[0] + l[0] * x[0] * x[1];
    v[9] = l[1] * 2;
    if (broken_hessian) v[4] *= 1.5;
  }
};

// x0^2 + x1^2 <= 1 and x0 + x1 >= 3 cannot both hold.
class InfeasibleToy : public SparseNlp {
 public:
  NlpSizes Sizes() const override { return {2, 2, 4, 2}; }
  void Bounds(std::span<double> x_l, std::span<double> x_u, std::span<double> g_l,
              std::span<double> g_u) const override {
    x_l[0] = x_l[1] = -1e20;
    x_u[0] = x_u[1] = 1e20;
    g_l[0] = -1e20;
    g_u[0] = 1.0;
    g_l[1] = 3.0;
    g_u[1] = 1e20;
  }
  void InitialPoint(std::span<double> x) const override { x[0] = x[1] = 0.2; }
  double Objective(std::span<const double> x) override { return (x[0] - 1) * (x[0] - 1); }
  void ObjectiveGradient(std::span<const double> x, std::span<double> g) override {
    g[0] = 2 * (x[0] - 1);
    g[1] = 0.0;
  }
  void Constraints(std::span<const double> x, std::span<double> g) override {
    g[0] = x[0] * x[0] + x[1] * x[1];
    g[1] = x[0] + x[1];
  }
  void JacobianStructure(std::span<int> rows, std::span<int> cols) const override {
    const int r[4] = {0, 0, 1, 1}, c[4] = {0, 1, 0, 1};
    for (int k = 0; k < 4; ++k) {
      rows[k] = r[k];
      cols[k] = c[k];
    }
  }
  void JacobianValues(std::span<const double> x, std::span<double> v) override {
    v[0] = 2 * x[0];
    v[1] = 2 * x[1];
    v[2] = 1.0;
    v[3] = 1.0;
  }
  void HessianStructure(std::span<int> rows, std::span<int> cols) const override {
    rows[0] = cols[0] = 0;
    rows[1] = cols[1] = 1;
  }
  void HessianValues(std::span<const double>, double s, std::span<const double> l,
                     std::span<double> v) override {
    v[0] = 2 * s + 2 * l[0];
    v[1] = 2 * l[0];
  }
};

}  // namespace landkit::solvers::test_nlps

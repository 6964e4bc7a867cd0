// Numerical differentiation by central differences: the reference every analytic or automatic
// derivative in landkit is tested against. Header-only, allocates its outputs.
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

namespace landkit::common {

// Jacobian of y = fn(x) at x by central differences, step h * max(1, |x_i|).
// fn: Eigen::VectorXd (const Eigen::VectorXd&).
template <typename Fn>
Eigen::MatrixXd NumericalJacobian(Fn&& fn, const Eigen::VectorXd& x, double h = 1e-6) {
  const Eigen::VectorXd y0 = fn(x);
  Eigen::MatrixXd jac(y0.size(), x.size());
  Eigen::VectorXd xp = x;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double step = h * std::max(1.0, std::abs(x(i)));
    xp(i) = x(i) + step;
    const Eigen::VectorXd yp = fn(xp);
    xp(i) = x(i) - step;
    const Eigen::VectorXd ym = fn(xp);
    xp(i) = x(i);
    jac.col(i) = (yp - ym) / (2.0 * step);
  }
  return jac;
}

// Hessian of a scalar s = fn(x) by central differences of a numerical gradient.
template <typename Fn>
Eigen::MatrixXd NumericalHessian(Fn&& fn, const Eigen::VectorXd& x, double h = 1e-4) {
  const Eigen::Index n = x.size();
  Eigen::MatrixXd hess(n, n);
  Eigen::VectorXd xp = x;
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = i; j < n; ++j) {
      const double hi = h * std::max(1.0, std::abs(x(i)));
      const double hj = h * std::max(1.0, std::abs(x(j)));
      auto at = [&](double si, double sj) {
        xp = x;
        xp(i) += si * hi;
        xp(j) += sj * hj;
        return fn(xp);
      };
      const double v = (at(1, 1) - at(1, -1) - at(-1, 1) + at(-1, -1)) / (4.0 * hi * hj);
      hess(i, j) = hess(j, i) = v;
    }
  }
  return hess;
}

// Largest |a - b| relative to max(1, |b|) entrywise: the error measure used by derivative tests.
inline double MaxRelativeError(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  double e = 0.0;
  for (Eigen::Index i = 0; i < a.rows(); ++i)
    for (Eigen::Index j = 0; j < a.cols(); ++j)
      e = std::max(e, std::abs(a(i, j) - b(i, j)) / std::max(1.0, std::abs(b(i, j))));
  return e;
}

}  // namespace landkit::common

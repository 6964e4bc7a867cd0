// Helpers for the structured-KKT tests: dense <-> upper-triangle CSR conversion and a
// generator of random interior-point augmented systems with optimal-control structure.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Dense>

namespace landkit::solvers::kkt::testing {

struct Csr {
  int n = 0;
  std::vector<int> ia, ja;  // 1-based, upper triangle, diagonal always stored
  std::vector<double> a;
};

inline Csr UpperCsr(const Eigen::MatrixXd& k) {
  Csr c;
  c.n = static_cast<int>(k.rows());
  c.ia.push_back(1);
  for (int i = 0; i < c.n; ++i) {
    for (int j = i; j < c.n; ++j) {
      if (j == i || k(i, j) != 0.0) {
        c.ja.push_back(j + 1);
        c.a.push_back(k(i, j));
      }
    }
    c.ia.push_back(static_cast<int>(c.ja.size()) + 1);
  }
  return c;
}

inline Eigen::MatrixXd DenseFromCsr(int n, const std::vector<int>& ia, const std::vector<int>& ja,
                                    const std::vector<double>& a) {
  Eigen::MatrixXd k = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) {
    for (int p = ia[i] - 1; p < ia[i + 1] - 1; ++p) {
      const int j = ja[p] - 1;
      k(i, j) += a[p];
      if (j != i) k(j, i) += a[p];
    }
  }
  return k;
}

inline int DenseNegativeCount(const Eigen::MatrixXd& k) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(k, Eigen::EigenvaluesOnly);
  int neg = 0;
  for (int i = 0; i < es.eigenvalues().size(); ++i) neg += es.eigenvalues()(i) < 0.0;
  return neg;
}

// A random augmented system [W + D_x, 0, J_c^T, J_d^T; 0, D_s, 0, -I; J_c, 0, -dc, 0;
// J_d, -I, 0, -dd] over `stages` knots in Ipopt's order (x, s, y_c, y_d), with the stage
// labels the structured solver expects (x and y_c by knot, s and y_d eliminated).
struct RandomKkt {
  Eigen::MatrixXd k;
  std::vector<int> labels;
  std::vector<int> x_stage, eq_stage, ineq_stage;
  int num_rows = 0;  // equality + inequality rows
};

inline RandomKkt MakeRandomKkt(std::mt19937_64& rng, int stages, int nv, int nce, int nie,
                               double hess_shift, double sigma_log10_range, double delta_c = 0.0) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int nx = stages * nv;
  const int nc = (stages - 1) * nce;  // "dynamics" rows couple knot k and k+1
  const int nd = stages * nie;        // "path" rows: knot k, sometimes k+1
  RandomKkt r;
  r.num_rows = nc + nd;
  const int n = nx + nd + nc + nd;
  r.k = Eigen::MatrixXd::Zero(n, n);
  auto sparse = [&](double density) { return unit(rng) < density ? u(rng) : 0.0; };
  // W: block tridiagonal, symmetric, shifted (negative shift makes it indefinite).
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j <= i; ++j) {
      if (i / nv - j / nv > 1) continue;
      const double v = (i == j) ? u(rng) + hess_shift : sparse(0.3);
      r.k(i, j) = r.k(j, i) = v;
    }
    r.k(i, i) += std::pow(10.0, sigma_log10_range * u(rng)) * 1e-2;  // D_x
    r.x_stage.push_back(i / nv);
  }
  const int s0 = nx, yc0 = nx + nd, yd0 = nx + nd + nc;
  for (int c = 0; c < nc; ++c) {
    const int knot = c / nce;
    r.eq_stage.push_back(knot + 1);  // with the knot whose identity-like entry it holds
    for (int j = 0; j < nv; ++j) {
      r.k(yc0 + c, knot * nv + j) = sparse(0.5);
      r.k(yc0 + c, (knot + 1) * nv + j) = sparse(0.5);
    }
    r.k(yc0 + c, (knot + 1) * nv + c % nv) = 1.0 + unit(rng);  // full row rank
    r.k(yc0 + c, yc0 + c) = -delta_c;
  }
  for (int d = 0; d < nd; ++d) {
    const int knot = d / nie;
    r.ineq_stage.push_back(knot);
    for (int j = 0; j < nv; ++j) {
      r.k(yd0 + d, knot * nv + j) = sparse(0.4);
      if (knot + 1 < stages && d % 3 == 0) r.k(yd0 + d, (knot + 1) * nv + j) = sparse(0.3);
    }
    r.k(yd0 + d, knot * nv + d % nv) += 0.5;
    r.k(s0 + d, s0 + d) = std::pow(10.0, sigma_log10_range * u(rng));  // D_s
    r.k(yd0 + d, s0 + d) = -1.0;
  }
  const Eigen::MatrixXd full = r.k.selfadjointView<Eigen::Lower>();
  r.k = full;
  for (int i = 0; i < nx; ++i) r.labels.push_back(r.x_stage[i]);
  for (int d = 0; d < nd; ++d) r.labels.push_back(-1);
  for (int c = 0; c < nc; ++c) r.labels.push_back(r.eq_stage[c]);
  for (int d = 0; d < nd; ++d) r.labels.push_back(-1);
  return r;
}

}  // namespace landkit::solvers::kkt::testing

// Exact derivatives of the landing NLP against central differences (toolkit/common/numdiff.h),
// at seeded random points near the physical guess, with random multipliers and sigma, for every
// transcription and for stage 1 (no kinematics).
#include <algorithm>
#include <random>
#include <set>
#include <utility>

#include <gtest/gtest.h>

#include "solvers/planning/element_ad.h"
#include "solvers/planning/landing_nlp.h"
#include "tests/solvers/planning/nlp_test_model.h"
#include "toolkit/common/numdiff.h"

namespace landkit::solvers {
namespace {

struct Case {
  Transcription transcription;
  bool kinematics;
  bool knee = false;
  // The regularized objective with every running term on (omega, force rate, foot placement,
  // force effort, joint angles), weights raised so each is visible; else terminal only.
  bool regularized = false;
};

class NlpDerivatives : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    model_ = testing::MakeTestRobotModel();
    srbm_ = testing::MakeTestSrbmParams(model_);
    options_.transcription = GetParam().transcription;
    options_.kinematics = GetParam().kinematics;
    options_.knee_constraint = GetParam().knee;
    options_.objective = GetParam().regularized ? Objective::kRegularized : Objective::kTerminal;
    if (GetParam().regularized) {
      options_.weight_omega_running = 0.3;
      options_.weight_force_rate = 0.2;
      options_.weight_foot = 3.0;
      options_.weight_force_effort = 0.1;
      options_.weight_joint = 0.5;
      options_.weight_load_share = 0.7;
      options_.force_effort_fz_share = 1.3;
    }
    nlp_ = std::make_unique<LandingNlp>(model_, srbm_, options_);
    FallCondition c;
    c.rpy = Eigen::Vector3d(0.3, -0.5, 0.4);
    c.omega_B = Eigen::Vector3d(0.5, -0.7, 0.2);
    c.v_W = Eigen::Vector3d(0.8, -0.6, -3.5);
    nlp_->SetCondition(c);
    sizes_ = nlp_->Sizes();
  }
  // A random point: the guess plus noise (forces scaled, so noise of order 1 everywhere).
  Eigen::VectorXd RandomPoint(std::mt19937& rng) const {
    std::vector<double> x0(sizes_.n);
    nlp_->InitialPoint(x0);
    std::normal_distribution<double> n01(0.0, 1.0);
    Eigen::VectorXd x(sizes_.n);
    for (int i = 0; i < sizes_.n; ++i) x(i) = x0[i] + 0.05 * n01(rng);
    return x;
  }
  Eigen::VectorXd G(const Eigen::VectorXd& x) const {
    Eigen::VectorXd g(sizes_.m);
    nlp_->Constraints(std::span<const double>(x.data(), x.size()), std::span<double>(g.data(), g.size()));
    return g;
  }
  Eigen::MatrixXd DenseJacobian(const Eigen::VectorXd& x) const {
    std::vector<int> r(sizes_.nnz_jac), c(sizes_.nnz_jac);
    std::vector<double> v(sizes_.nnz_jac);
    nlp_->JacobianStructure(r, c);
    nlp_->JacobianValues(std::span<const double>(x.data(), x.size()), v);
    Eigen::MatrixXd j = Eigen::MatrixXd::Zero(sizes_.m, sizes_.n);
    for (int i = 0; i < sizes_.nnz_jac; ++i) j(r[i], c[i]) += v[i];
    return j;
  }
  Eigen::VectorXd LagrangianGradient(const Eigen::VectorXd& x, double sigma,
                                     const Eigen::VectorXd& lambda) const {
    Eigen::VectorXd grad(sizes_.n);
    nlp_->ObjectiveGradient(std::span<const double>(x.data(), x.size()), std::span<double>(grad.data(), grad.size()));
    std::vector<int> r(sizes_.nnz_jac), c(sizes_.nnz_jac);
    std::vector<double> v(sizes_.nnz_jac);
    nlp_->JacobianStructure(r, c);
    nlp_->JacobianValues(std::span<const double>(x.data(), x.size()), v);
    grad *= sigma;
    for (int i = 0; i < sizes_.nnz_jac; ++i) grad(c[i]) += v[i] * lambda(r[i]);
    return grad;
  }
  Eigen::MatrixXd DenseHessian(const Eigen::VectorXd& x, double sigma, const Eigen::VectorXd& lambda) const {
    std::vector<int> r(sizes_.nnz_hess), c(sizes_.nnz_hess);
    std::vector<double> v(sizes_.nnz_hess);
    nlp_->HessianStructure(r, c);
    nlp_->HessianValues(std::span<const double>(x.data(), x.size()), sigma,
                        std::span<const double>(lambda.data(), lambda.size()), v);
    Eigen::MatrixXd h = Eigen::MatrixXd::Zero(sizes_.n, sizes_.n);
    for (int i = 0; i < sizes_.nnz_hess; ++i) {
      h(r[i], c[i]) += v[i];
      if (r[i] != c[i]) h(c[i], r[i]) += v[i];
    }
    return h;
  }

  plant::RobotModel model_;
  plant::SrbmParams srbm_;
  LandingNlpOptions options_;
  std::unique_ptr<LandingNlp> nlp_;
  NlpSizes sizes_;
};

TEST_P(NlpDerivatives, SizesMatchTheFormulation) {
  const int ni = options_.NumKnots() - 1;
  const int kin = GetParam().kinematics ? 1 : 0;
  EXPECT_EQ(sizes_.n, 21 * 12 + 20 * (24 + 12 * kin));
  // dynamics 12, complementarity 4, no-slip 12 (k < N-2), friction 16, box + length 16
  // (k >= 1), FK 12 + torque 12 (kinematics).
  EXPECT_EQ(sizes_.m, ni * (12 + 4 + 16 + 24 * kin + (GetParam().knee ? 4 : 0)) + (ni - 1) * (12 + 16));
  if (GetParam().kinematics && !GetParam().knee) {
    EXPECT_EQ(sizes_.n, 972);
    EXPECT_EQ(sizes_.m, 1652);
  }
}

TEST_P(NlpDerivatives, StructureHasNoDuplicatesAndHessianIsLowerTriangle) {
  std::vector<int> r(sizes_.nnz_jac), c(sizes_.nnz_jac);
  nlp_->JacobianStructure(r, c);
  std::set<std::pair<int, int>> seen;
  for (int i = 0; i < sizes_.nnz_jac; ++i) {
    ASSERT_GE(r[i], 0);
    ASSERT_LT(r[i], sizes_.m);
    ASSERT_GE(c[i], 0);
    ASSERT_LT(c[i], sizes_.n);
    EXPECT_TRUE(seen.insert({r[i], c[i]}).second) << "duplicate Jacobian entry " << r[i] << "," << c[i];
  }
  std::vector<int> hr(sizes_.nnz_hess), hc(sizes_.nnz_hess);
  nlp_->HessianStructure(hr, hc);
  seen.clear();
  for (int i = 0; i < sizes_.nnz_hess; ++i) {
    ASSERT_GE(hr[i], hc[i]) << "Hessian entry in the upper triangle";
    ASSERT_LT(hr[i], sizes_.n);
    ASSERT_GE(hc[i], 0);
    EXPECT_TRUE(seen.insert({hr[i], hc[i]}).second) << "duplicate Hessian entry";
  }
  // Every row has at least one Jacobian entry, every family index is a row family.
  std::vector<int> per_row(sizes_.m, 0);
  for (int i = 0; i < sizes_.nnz_jac; ++i) ++per_row[r[i]];
  for (int i = 0; i < sizes_.m; ++i) {
    EXPECT_GT(per_row[i], 0) << "row " << i;
    EXPECT_LT(nlp_->ConstraintFamily(i), kFamInitial);
  }
}

TEST_P(NlpDerivatives, JacobianMatchesCentralDifferences) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 2; ++trial) {
    const Eigen::VectorXd x = RandomPoint(rng);
    const Eigen::MatrixXd exact = DenseJacobian(x);
    const Eigen::MatrixXd numeric = common::NumericalJacobian([&](const Eigen::VectorXd& z) { return G(z); }, x);
    const double err = common::MaxRelativeError(exact, numeric);
    EXPECT_LT(err, 2e-6) << "trial " << trial;
  }
}

TEST_P(NlpDerivatives, HessianMatchesDifferencesOfTheLagrangianGradient) {
  std::mt19937 rng(11);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int trial = 0; trial < 1; ++trial) {
    const Eigen::VectorXd x = RandomPoint(rng);
    Eigen::VectorXd lambda(sizes_.m);
    for (int i = 0; i < sizes_.m; ++i) lambda(i) = n01(rng);
    const double sigma = 0.5 + std::abs(n01(rng));
    const Eigen::MatrixXd exact = DenseHessian(x, sigma, lambda);
    const Eigen::MatrixXd numeric = common::NumericalJacobian(
        [&](const Eigen::VectorXd& z) { return LagrangianGradient(z, sigma, lambda); }, x);
    EXPECT_LT(common::MaxRelativeError(exact, numeric), 2e-5) << "trial " << trial;
    EXPECT_LT(common::MaxRelativeError(exact, exact.transpose()), 1e-12);
  }
}

TEST_P(NlpDerivatives, HessianSubBlockMatchesNumericalHessianOfTheLagrangian) {
  std::mt19937 rng(13);
  std::normal_distribution<double> n01(0.0, 1.0);
  const Eigen::VectorXd x = RandomPoint(rng);
  Eigen::VectorXd lambda(sizes_.m);
  for (int i = 0; i < sizes_.m; ++i) lambda(i) = n01(rng);
  const double sigma = 1.3;
  const Eigen::MatrixXd exact = DenseHessian(x, sigma, lambda);
  // Variables of one interval: state, feet, forces (and joints) of interval 3 plus the next state.
  const NlpLayout& L = nlp_->Layout();
  std::vector<int> vars;
  for (int i = 0; i < 12; ++i) vars.push_back(L.State(3) + i);
  for (int i = 0; i < 3; ++i) vars.push_back(L.Foot(3, 1) + i);
  for (int i = 0; i < 3; ++i) vars.push_back(L.Force(3, 1) + i);
  if (L.Kinematics())
    for (int i = 0; i < 3; ++i) vars.push_back(L.Joint(3, 1) + i);
  for (int i = 0; i < 12; ++i) vars.push_back(L.State(L.NumKnots() - 1) + i);
  const int nv = static_cast<int>(vars.size());
  auto lagrangian = [&](const Eigen::VectorXd& sub) {
    Eigen::VectorXd z = x;
    for (int i = 0; i < nv; ++i) z(vars[i]) = sub(i);
    const double f = nlp_->Objective(std::span<const double>(z.data(), z.size()));
    return sigma * f + lambda.dot(G(z));
  };
  Eigen::VectorXd sub(nv);
  for (int i = 0; i < nv; ++i) sub(i) = x(vars[i]);
  const Eigen::MatrixXd numeric = common::NumericalHessian(lagrangian, sub, 1e-4);
  Eigen::MatrixXd block(nv, nv);
  for (int i = 0; i < nv; ++i)
    for (int j = 0; j < nv; ++j) block(i, j) = exact(vars[i], vars[j]);
  EXPECT_LT(common::MaxRelativeError(block, numeric), 1e-4);
}

TEST_P(NlpDerivatives, ObjectiveGradientMatchesCentralDifferences) {
  std::mt19937 rng(17);
  const Eigen::VectorXd x = RandomPoint(rng);
  Eigen::VectorXd grad(sizes_.n);
  nlp_->ObjectiveGradient(std::span<const double>(x.data(), x.size()), std::span<double>(grad.data(), grad.size()));
  const Eigen::MatrixXd numeric = common::NumericalJacobian(
      [&](const Eigen::VectorXd& z) {
        Eigen::VectorXd f(1);
        f(0) = nlp_->Objective(std::span<const double>(z.data(), z.size()));
        return f;
      },
      x);
  EXPECT_LT(common::MaxRelativeError(grad.transpose(), numeric), 1e-6);
}

INSTANTIATE_TEST_SUITE_P(
    Transcriptions, NlpDerivatives,
    ::testing::Values(Case{Transcription::kForwardEuler, true}, Case{Transcription::kTrapezoidal, true},
                      Case{Transcription::kTrapezoidalFull, true},
                      Case{Transcription::kForwardEuler, true, true},
                      Case{Transcription::kTrapezoidalFull, true, true, true},
                      Case{Transcription::kForwardEuler, false}, Case{Transcription::kTrapezoidal, false},
                      Case{Transcription::kTrapezoidalFull, false, false, true}),
    [](const ::testing::TestParamInfo<Case>& info) {
      return std::string(TranscriptionName(info.param.transcription)) +
             (info.param.kinematics ? "_full" : "_stage1") + (info.param.knee ? "_knee" : "") +
             (info.param.regularized ? "_regularized" : "");
    });

// The AD types on their own: a function with known closed-form derivatives.
TEST(ElementAd, Dual2MatchesClosedFormSecondDerivatives) {
  using D = Dual2<2>;
  const double a = 0.7, b = -1.3;
  const D x = D::Variable(a, 0), y = D::Variable(b, 1);
  // f = sin(x) * y^2 / cos(y) + sqrt(x)
  const D f = sin(x) * y * y / cos(y) + sqrt(x);
  const double cy = std::cos(b), sy = std::sin(b);
  const double g = b * b / cy;              // y^2 / cos y
  const double gy = 2 * b / cy + b * b * sy / (cy * cy);
  const double gyy = 2 / cy + 4 * b * sy / (cy * cy) + b * b * (1 / cy + 2 * sy * sy / (cy * cy * cy));
  EXPECT_NEAR(f.v, std::sin(a) * g + std::sqrt(a), 1e-14);
  EXPECT_NEAR(f.g[0], std::cos(a) * g + 0.5 / std::sqrt(a), 1e-13);
  EXPECT_NEAR(f.g[1], std::sin(a) * gy, 1e-13);
  EXPECT_NEAR(f.h[D::Packed(0, 0)], -std::sin(a) * g - 0.25 * std::pow(a, -1.5), 1e-12);
  EXPECT_NEAR(f.h[D::Packed(1, 0)], std::cos(a) * gy, 1e-12);
  EXPECT_NEAR(f.h[D::Packed(1, 1)], std::sin(a) * gyy, 1e-11);
}

}  // namespace
}  // namespace landkit::solvers

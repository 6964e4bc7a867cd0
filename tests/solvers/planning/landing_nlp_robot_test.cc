// The landing NLP on the real robot description (data/robots/mini_cheetah via the loader and
// the SRBM composite inertia): the hand-built test model of the other suites must agree with it
// where the NLP reads it, and derivatives / checker hold on the loaded model too.
#include <random>

#include <gtest/gtest.h>

#include "plant/robot_loader.h"
#include "plant/srbm_params.h"
#include "solvers/planning/initial_guess.h"
#include "solvers/planning/landing_nlp.h"
#include "solvers/planning/plan_checker.h"
#include "tests/solvers/planning/nlp_test_model.h"
#include "toolkit/common/numdiff.h"

namespace landkit::solvers {
namespace {

class LoadedRobot : public ::testing::Test {
 protected:
  void SetUp() override {
    model_ = plant::LoadRobotModel(LANDKIT_SOURCE_DIR "/data/robots/mini_cheetah");
    srbm_ = plant::MakeSrbmParams(model_);
  }
  plant::RobotModel model_;
  plant::SrbmParams srbm_;
};

TEST_F(LoadedRobot, TestFixtureMatchesTheLoadedModelWhereTheNlpReadsIt) {
  const plant::RobotModel t = testing::MakeTestRobotModel();
  for (int l = 0; l < 4; ++l) {
    EXPECT_LT((t.legs.abad_in_body[l] - model_.legs.abad_in_body[l]).norm(), 1e-9) << l;
    EXPECT_LT((t.legs.hip_in_abad[l] - model_.legs.hip_in_abad[l]).norm(), 1e-9) << l;
    EXPECT_LT((t.legs.knee_in_hip[l] - model_.legs.knee_in_hip[l]).norm(), 1e-9) << l;
    EXPECT_LT((t.legs.foot_in_knee[l] - model_.legs.foot_in_knee[l]).norm(), 1e-9) << l;
    EXPECT_LT((t.srbm_hip_in_body[l] - srbm_.hip_in_body[l]).norm(), 1e-9) << l;
  }
  for (int j = 0; j < 3; ++j) {
    EXPECT_DOUBLE_EQ(t.joint_types[j].torque_limit, model_.joint_types[j].torque_limit) << j;
    EXPECT_NEAR(t.nlp_q_min[j], model_.nlp_q_min[j], 1e-9) << j;
    EXPECT_NEAR(t.nlp_q_max[j], model_.nlp_q_max[j], 1e-9) << j;
  }
  EXPECT_NEAR(srbm_.mass, 8.91, 0.05);
}

TEST_F(LoadedRobot, JacobianAndCheckerHoldOnTheLoadedModel) {
  LandingNlpOptions o;
  LandingNlp nlp(model_, srbm_, o);
  FallCondition c;
  c.rpy = Eigen::Vector3d(-0.2, 0.7, 0.5);
  c.omega_B = Eigen::Vector3d(-0.5, 0.8, 0.1);
  c.v_W = Eigen::Vector3d(-0.9, 1.1, -5.0);
  nlp.SetCondition(c);
  const NlpSizes sz = nlp.Sizes();
  std::vector<double> x0(sz.n);
  nlp.InitialPoint(x0);
  std::mt19937 rng(23);
  std::normal_distribution<double> n01(0.0, 1.0);
  Eigen::VectorXd x(sz.n);
  for (int i = 0; i < sz.n; ++i) x(i) = x0[i] + 0.05 * n01(rng);
  auto g = [&](const Eigen::VectorXd& z) {
    Eigen::VectorXd out(sz.m);
    nlp.Constraints(std::span<const double>(z.data(), z.size()), std::span<double>(out.data(), out.size()));
    return out;
  };
  std::vector<int> r(sz.nnz_jac), cl(sz.nnz_jac);
  std::vector<double> v(sz.nnz_jac);
  nlp.JacobianStructure(r, cl);
  nlp.JacobianValues(std::span<const double>(x.data(), x.size()), v);
  Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(sz.m, sz.n);
  for (int i = 0; i < sz.nnz_jac; ++i) jac(r[i], cl[i]) += v[i];
  EXPECT_LT(common::MaxRelativeError(jac, common::NumericalJacobian(g, x)), 2e-6);

  // The guess of a pitched drop on the real model: front legs first, complementarity exact.
  const LandingPlan guess = MakePhysicalGuess(model_, srbm_, o, c);
  const PlanCheck check = CheckPlan(model_, srbm_, o, c, guess);
  EXPECT_LT(check.families[kFamComplementarity].max_violation, 1e-9);
  EXPECT_LT(check.families[kFamInitial].max_violation, 1e-12);
  EXPECT_LE(std::min(check.first_contact_knot[0], check.first_contact_knot[1]),
            std::min(check.first_contact_knot[2], check.first_contact_knot[3]));
}

}  // namespace
}  // namespace landkit::solvers

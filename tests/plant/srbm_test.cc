// Tests of the SRBM (plant/srbm.h) and of its parameters (plant/srbm_params.h): derivatives of
// f(x, c, f) by automatic differentiation against central differences, the SRBM against the
// full multibody plant with the legs locked and massless, and the parameters against the
// composite inertia of the full model.
#include "plant/srbm_params.h"

#include <cmath>
#include <cstdio>
#include <random>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>
#include <unsupported/Eigen/AutoDiff>

#include "plant/multibody.h"
#include "plant/rotation.h"
#include "plant/srbm.h"
#include "tests/plant/dynamics_test_util.h"
#include "toolkit/common/numdiff.h"

namespace landkit::plant {
namespace {

using Vector36 = Eigen::Matrix<double, 36, 1>;
using AD = Eigen::AutoDiffScalar<Vector36>;

SrbmState<double> RandomSrbmState(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  SrbmState<double> x;
  x << u(rng), u(rng), 0.3 + 0.2 * u(rng),   // p
      0.7 * u(rng), 1.2 * u(rng), 1.5 * u(rng),  // roll, pitch (|.| < pi/2), yaw
      u(rng), u(rng), u(rng),                    // omega_B
      1.5 * u(rng), 1.5 * u(rng), -4.0 + 2.0 * u(rng);
  return x;
}

// Autodiff Jacobian of f w.r.t. [x, c, f] (12 + 12 + 12) vs central differences.
TEST(SrbmDynamicsTest, AutodiffJacobianMatchesFiniteDifferences) {
  const RobotModel model = testing::TestModel();
  const SrbmParams prm = MakeSrbmParams(model);
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    Vector36 z;
    z.head<12>() = RandomSrbmState(rng);
    for (int i = 0; i < 12; ++i) z(12 + i) = z(i % 3) + 0.3 * u(rng);  // feet near the body
    for (int i = 0; i < 12; ++i) z(24 + i) = (i % 3 == 2) ? 40.0 * (1 + u(rng)) : 15.0 * u(rng);
    Eigen::Matrix<AD, 36, 1> z_ad;
    for (int i = 0; i < 36; ++i) z_ad(i) = AD(z(i), 36, i);
    const SrbmState<AD> xdot_ad = SrbmDynamics<AD>(prm, z_ad.head<12>(), z_ad.segment<12>(12),
                                                   z_ad.tail<12>());
    Eigen::MatrixXd jac_ad(12, 36);
    for (int r = 0; r < 12; ++r) jac_ad.row(r) = xdot_ad(r).derivatives().transpose();
    auto fn = [&](const Eigen::VectorXd& zz) -> Eigen::VectorXd {
      return SrbmDynamics<double>(prm, zz.head<12>(), zz.segment<12>(12), zz.tail<12>());
    };
    const Eigen::MatrixXd jac_fd = common::NumericalJacobian(fn, z, 1e-6);
    EXPECT_LT(common::MaxRelativeError(jac_ad, jac_fd), 1e-6) << "trial " << trial;
  }
}

// The SRBM is the full plant with the legs locked (qddot = 0) and massless: the base rows of the
// full dynamics M_bb a_b + b_b = J_b^T f give the same angular and linear accelerations.
TEST(SrbmDynamicsTest, EqualsFullPlantWithLockedMasslessLegs) {
  RobotModel model = testing::TestModel();
  for (int i = 1; i < kNumLinks; ++i) model.links[i].inertia = LinkInertia{};
  const SrbmParams prm = MakeSrbmParams(model);
  EXPECT_NEAR(prm.mass, model.links[0].inertia.mass, 1e-15);
  RobotData data(model);
  std::mt19937_64 rng(22);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    MultibodyState s = testing::RandomState(model, rng);
    s.v.tail<kNumJoints>().setZero();  // locked legs
    ContactForces f{};
    for (int leg = 0; leg < kNumLegs; ++leg)
      f[ContactIndex(leg, ContactKind::kFoot)] =
          Eigen::Vector3d(20 * u(rng), 20 * u(rng), 40 * (1 + u(rng)));
    ForwardKinematics(model, data, s);
    const MassMatrixType& m = MassMatrix(model, data);
    const VelocityVector& b = BiasForces(model, data);
    Vector6d rhs = -b.head<6>();
    SrbmLegVector<double> c_w, f_w;
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const int c = ContactIndex(leg, ContactKind::kFoot);
      rhs += ContactJacobian(model, data, c).leftCols<6>().transpose() * f[c];
      c_w.segment<3>(3 * leg) = ContactPosition(data, c);
      f_w.segment<3>(3 * leg) = f[c];
    }
    const Vector6d a_b = m.topLeftCorner<6, 6>().llt().solve(rhs);
    const Eigen::Matrix3d r = RotationWB(s);
    SrbmState<double> x;
    x.segment<3>(0) = s.p_W;
    x.segment<3>(3) = EulerZYXFromRotation(r);
    x.segment<3>(6) = s.v.segment<3>(3);
    x.segment<3>(9) = r * s.v.head<3>();
    const SrbmState<double> xdot = SrbmDynamics<double>(prm, x, c_w, f_w);
    const Eigen::Vector3d omegadot_full = a_b.tail<3>();
    const Eigen::Vector3d pddot_full = r * (a_b.head<3>() + s.v.segment<3>(3).cross(s.v.head<3>()));
    EXPECT_LT((xdot.segment<3>(6) - omegadot_full).norm(), 1e-10 * (1 + omegadot_full.norm()));
    EXPECT_LT((xdot.segment<3>(9) - pddot_full).norm(), 1e-10 * (1 + pddot_full.norm()));
  }
}

// With massive legs locked at any pose the full plant is one rigid body: the SRBM built from
// CompositeInertia at that pose, with p the whole-robot COM, reproduces it exactly. (The SRBM of
// the NLP instead puts p at the trunk origin; SrbmComOffset reports what that neglects.)
TEST(SrbmDynamicsTest, EqualsFullPlantWithLockedLegsAboutComposite) {
  const RobotModel model = testing::TestModel();
  RobotData data(model);
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    MultibodyState s = testing::RandomState(model, rng);
    s.v.tail<kNumJoints>().setZero();
    const CompositeInertiaResult ci = CompositeInertia(model, data, s.q);
    SrbmParams prm;
    prm.mass = ci.mass;
    prm.inertia_B = ci.inertia_com_B;
    prm.inertia_B_inv = ci.inertia_com_B.inverse();
    prm.gravity = model.gravity;
    ContactForces f{};
    SrbmLegVector<double> c_w, f_w;
    ForwardKinematics(model, data, s);
    const MassMatrixType& m = MassMatrix(model, data);
    const VelocityVector& b = BiasForces(model, data);
    Vector6d rhs = -b.head<6>();
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const int c = ContactIndex(leg, ContactKind::kFoot);
      f[c] = Eigen::Vector3d(20 * u(rng), 20 * u(rng), 40 * (1 + u(rng)));
      rhs += ContactJacobian(model, data, c).leftCols<6>().transpose() * f[c];
      c_w.segment<3>(3 * leg) = ContactPosition(data, c);
      f_w.segment<3>(3 * leg) = f[c];
    }
    const Vector6d a_b = m.topLeftCorner<6, 6>().llt().solve(rhs);
    const Eigen::Matrix3d r = RotationWB(s);
    const Eigen::Vector3d v_b = s.v.head<3>(), w = s.v.segment<3>(3), c_b = ci.com_B;
    SrbmState<double> x;
    x.segment<3>(0) = s.p_W + r * c_b;
    x.segment<3>(3) = EulerZYXFromRotation(r);
    x.segment<3>(6) = w;
    x.segment<3>(9) = r * (v_b + w.cross(c_b));
    const SrbmState<double> xdot = SrbmDynamics<double>(prm, x, c_w, f_w);
    const Eigen::Vector3d wdot = a_b.tail<3>();
    const Eigen::Vector3d com_acc =
        r * (a_b.head<3>() + wdot.cross(c_b) + w.cross(v_b + w.cross(c_b)));
    EXPECT_LT((xdot.segment<3>(6) - wdot).norm(), 1e-9 * (1 + wdot.norm()));
    EXPECT_LT((xdot.segment<3>(9) - com_acc).norm(), 1e-9 * (1 + com_acc.norm()));
  }
}

// The parameters are the composite inertia at the nominal pose; the neglected COM offset is the
// composite COM.
TEST(SrbmParamsTest, FromCompositeInertiaAtNominalPose) {
  const RobotModel model = testing::TestModel();
  const SrbmParams prm = MakeSrbmParams(model);
  RobotData data(model);
  const CompositeInertiaResult ci = CompositeInertia(model, data, model.nominal_q);
  EXPECT_NEAR(prm.mass, model.TotalMass(), 1e-12);
  EXPECT_LT((prm.inertia_B - ci.inertia_com_B).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((prm.inertia_B * prm.inertia_B_inv - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_LT((SrbmComOffset(model) - ci.com_B).norm(), 1e-15);
  for (int leg = 0; leg < kNumLegs; ++leg)
    EXPECT_EQ(prm.hip_in_body[leg], model.srbm_hip_in_body[leg]);
  const Eigen::Vector3d off = SrbmComOffset(model);
  std::printf("SRBM: mass %.6g kg, inertia_B diag (%.6g, %.6g, %.6g), off-diag max %.3g kg m^2,"
              " neglected COM offset (%.4g, %.4g, %.4g) m, |.| = %.4g m\n",
              prm.mass, prm.inertia_B(0, 0), prm.inertia_B(1, 1), prm.inertia_B(2, 2),
              (prm.inertia_B - Eigen::Matrix3d(prm.inertia_B.diagonal().asDiagonal()))
                  .cwiseAbs()
                  .maxCoeff(),
              off.x(), off.y(), off.z(), off.norm());
  // The legs at the home pose add inertia: the composite exceeds the trunk's own.
  EXPECT_GT(prm.inertia_B(0, 0), model.links[0].inertia.inertia_com(0, 0));
}

}  // namespace
}  // namespace landkit::plant

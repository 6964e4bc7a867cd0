// Tests of the full floating-base dynamics (plant/multibody.h): derivatives against central
// differences on the configuration manifold, structural properties of M and C, energy
// conservation, consistency with the leg kinematics and with a brute-force composite inertia.
#include "plant/multibody.h"

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "plant/leg_kinematics.h"
#include "plant/rotation.h"
#include "tests/plant/dynamics_test_util.h"
#include "toolkit/common/error.h"
#include "toolkit/common/numdiff.h"

namespace landkit::plant {
namespace {

using testing::RandomState;
using testing::Retract;

// Every test runs on the repository URDF (via the loader) and on the hand-built model.
RobotModel ModelByName(const std::string& name) {
  return name == "urdf" ? testing::TestModel() : testing::HandBuiltModel();
}

class MultibodyTest : public ::testing::TestWithParam<std::string> {
 protected:
  MultibodyTest() : model_(ModelByName(GetParam())), data_(model_) {}
  RobotModel model_;
  RobotData data_;
};

// Contact positions vs the templated leg kinematics (independent code path).
TEST_P(MultibodyTest, ContactPositionsMatchLegKinematics) {
  std::mt19937_64 rng(1);
  for (int trial = 0; trial < 50; ++trial) {
    const MultibodyState s = RandomState(model_, rng);
    ForwardKinematics(model_, data_, s);
    const Eigen::Matrix3d r = RotationWB(s);
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const Eigen::Vector3d ql = s.q.segment<3>(3 * leg);
      const Eigen::Vector3d foot = s.p_W + r * FootPositionInBody<double>(model_.legs, leg, ql);
      const Eigen::Vector3d knee = s.p_W + r * KneePositionInBody<double>(model_.legs, leg, ql);
      EXPECT_LT((ContactPosition(data_, ContactIndex(leg, ContactKind::kFoot)) - foot).norm(),
                1e-14);
      EXPECT_LT((ContactPosition(data_, ContactIndex(leg, ContactKind::kKnee)) - knee).norm(),
                1e-14);
    }
  }
}

// J = d p_c / d delta with the configuration retracted along delta (R Exp(delta_omega)).
TEST_P(MultibodyTest, ContactJacobianMatchesFiniteDifferences) {
  std::mt19937_64 rng(2);
  double worst = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    const MultibodyState s = RandomState(model_, rng);
    ForwardKinematics(model_, data_, s);
    for (int c = 0; c < kNumContactPoints; ++c) {
      const ContactJacobianType jac = ContactJacobian(model_, data_, c);
      RobotData scratch(model_);
      auto pos = [&](const Eigen::VectorXd& delta) -> Eigen::VectorXd {
        ForwardKinematics(model_, scratch, Retract(s, delta, 1.0));
        return ContactPosition(scratch, c);
      };
      const Eigen::MatrixXd fd =
          common::NumericalJacobian(pos, Eigen::VectorXd::Zero(kNv), 1e-6);
      worst = std::max(worst, common::MaxRelativeError(jac, fd));
      // Columns of joints of other legs must be exactly zero.
      const int leg = c / 2;
      for (int j = 0; j < kNumJoints; ++j) {
        if (j / 3 != leg) {
          EXPECT_EQ(jac.col(6 + j).norm(), 0.0);
        }
      }
    }
  }
  EXPECT_LT(worst, 1e-8);
}

// Jdot v = d/dt (J(q(t)) v) along the motion q(t) = q retracted by t v.
TEST_P(MultibodyTest, JdotVMatchesFiniteDifferenceAlongMotion) {
  std::mt19937_64 rng(3);
  double worst = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    const MultibodyState s = RandomState(model_, rng);
    ForwardKinematics(model_, data_, s);
    for (int c = 0; c < kNumContactPoints; ++c) {
      const Eigen::Vector3d jdv = ContactJdotV(data_, c);
      RobotData scratch(model_);
      auto jv = [&](const Eigen::VectorXd& t) -> Eigen::VectorXd {
        ForwardKinematics(model_, scratch, Retract(s, s.v, t(0)));
        return ContactJacobian(model_, scratch, c) * s.v;
      };
      const Eigen::MatrixXd fd = common::NumericalJacobian(jv, Eigen::VectorXd::Zero(1), 1e-6);
      worst = std::max(worst, common::MaxRelativeError(jdv, fd));
    }
  }
  EXPECT_LT(worst, 1e-6);
}

TEST_P(MultibodyTest, MassMatrixSymmetricPositiveDefinite) {
  std::mt19937_64 rng(4);
  for (int trial = 0; trial < 200; ++trial) {
    const MultibodyState s = RandomState(model_, rng);
    const MassMatrixType& m = MassMatrix(model_, data_, s);
    EXPECT_LT((m - m.transpose()).cwiseAbs().maxCoeff(), 1e-15);
    const Eigen::SelfAdjointEigenSolver<MassMatrixType> eig(m);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 1e-6);
    EXPECT_NEAR(m(0, 0), model_.TotalMass(), 1e-12);
  }
}

// Kinetic energy from M equals the sum over links of 1/2 m |v_com|^2 + 1/2 w^T I w computed from
// the contact-Jacobian-style world kinematics of each link COM (finite differences of positions).
TEST_P(MultibodyTest, KineticEnergyMatchesPerLinkSum) {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    MultibodyState s = RandomState(model_, rng);
    ForwardKinematics(model_, data_, s);
    const double ke = KineticEnergy(model_, data_, s.v);
    RobotData scratch(model_);
    double sum = 0.0;
    const double h = 1e-6;
    ForwardKinematics(model_, scratch, Retract(s, s.v, h));
    std::array<Eigen::Vector3d, kNumLinks> com_p;
    std::array<Eigen::Matrix3d, kNumLinks> r_p;
    for (int i = 0; i < kNumLinks; ++i) {
      com_p[i] = scratch.p_world[i] + scratch.r_world[i] * model_.links[i].inertia.com;
      r_p[i] = scratch.r_world[i];
    }
    ForwardKinematics(model_, scratch, Retract(s, s.v, -h));
    for (int i = 0; i < kNumLinks; ++i) {
      const Eigen::Vector3d com_m =
          scratch.p_world[i] + scratch.r_world[i] * model_.links[i].inertia.com;
      const Eigen::Vector3d v_com = (com_p[i] - com_m) / (2 * h);
      const Eigen::Matrix3d rdot = (r_p[i] - scratch.r_world[i]) / (2 * h);
      const Eigen::Matrix3d w_skew = data_.r_world[i].transpose() * rdot;
      const Eigen::Vector3d w(w_skew(2, 1), w_skew(0, 2), w_skew(1, 0));
      const LinkInertia& li = model_.links[i].inertia;
      sum += 0.5 * li.mass * v_com.squaredNorm() + 0.5 * w.dot(li.inertia_com * w);
    }
    for (int j = 0; j < kNumJoints; ++j) sum += 0.5 * data_.armature(j) * s.v(6 + j) * s.v(6 + j);
    EXPECT_NEAR(ke, sum, 1e-7 * std::max(1.0, ke));
  }
}

// Passivity identity (full 18 DoF, quasi-velocities): with gravity off,
//   d/dt (1/2 v^T M v) = v^T tau  <=>  v^T Mdot v = 2 v^T b(q, v),
// Mdot by central differences of M along the motion.
TEST_P(MultibodyTest, PassivityIdentityFullBody) {
  RobotModel model = model_;
  model.gravity = 0.0;
  RobotData data(model);
  std::mt19937_64 rng(6);
  for (int trial = 0; trial < 100; ++trial) {
    const MultibodyState s = RandomState(model, rng);
    const double h = 1e-6;
    const MassMatrixType mp = MassMatrix(model, data, Retract(s, s.v, h));
    const MassMatrixType mm = MassMatrix(model, data, Retract(s, s.v, -h));
    const MassMatrixType mdot = (mp - mm) / (2 * h);
    const VelocityVector b = BiasForces(model, data, s);
    const double lhs = s.v.dot(mdot * s.v);
    const double rhs = 2.0 * s.v.dot(b);
    EXPECT_NEAR(lhs, rhs, 1e-6 * std::max(1.0, std::abs(rhs)));
  }
}

// Matrix form of Mdot - 2C skew-symmetric for the joint block with the trunk held fixed (there
// the joint angles are true coordinates): C from the Christoffel symbols of the first kind of the
// joint block of M, its partial derivatives by central differences. Also checks C qdot equals the
// RNEA bias (gravity off, trunk at rest).
TEST_P(MultibodyTest, MdotMinusTwoCSkewJointBlock) {
  RobotModel model = model_;
  model.gravity = 0.0;
  RobotData data(model);
  std::mt19937_64 rng(7);
  using JointMatrix = Eigen::Matrix<double, kNumJoints, kNumJoints>;
  for (int trial = 0; trial < 10; ++trial) {
    MultibodyState s = RandomState(model, rng);
    s.v.head<6>().setZero();
    const JointVector qd = s.v.tail<kNumJoints>();
    std::array<JointMatrix, kNumJoints> dm;  // dM/dq_k
    const double h = 1e-6;
    for (int k = 0; k < kNumJoints; ++k) {
      MultibodyState sp = s, sm = s;
      sp.q(k) += h;
      sm.q(k) -= h;
      const JointMatrix mp = MassMatrix(model, data, sp).bottomRightCorner<kNumJoints, kNumJoints>();
      const JointMatrix mm = MassMatrix(model, data, sm).bottomRightCorner<kNumJoints, kNumJoints>();
      dm[k] = (mp - mm) / (2 * h);
    }
    JointMatrix c = JointMatrix::Zero(), mdot = JointMatrix::Zero();
    for (int k = 0; k < kNumJoints; ++k) mdot += dm[k] * qd(k);
    for (int i = 0; i < kNumJoints; ++i)
      for (int j = 0; j < kNumJoints; ++j)
        for (int k = 0; k < kNumJoints; ++k)
          c(i, j) += 0.5 * (dm[k](i, j) + dm[j](i, k) - dm[i](j, k)) * qd(k);
    const JointMatrix n = mdot - 2.0 * c;
    EXPECT_LT((n + n.transpose()).cwiseAbs().maxCoeff(), 1e-7);
    const VelocityVector b = BiasForces(model, data, s);
    EXPECT_LT((c * qd - b.tail<kNumJoints>()).cwiseAbs().maxCoeff(), 1e-6);
  }
}

// Generalized gravity equals the gradient of the potential energy along the retraction.
TEST_P(MultibodyTest, GravityIsPotentialGradient) {
  std::mt19937_64 rng(8);
  for (int trial = 0; trial < 20; ++trial) {
    MultibodyState s = RandomState(model_, rng);
    s.v.setZero();
    const VelocityVector g = BiasForces(model_, data_, s);
    RobotData scratch(model_);
    auto potential = [&](const Eigen::VectorXd& delta) -> Eigen::VectorXd {
      ForwardKinematics(model_, scratch, Retract(s, delta, 1.0));
      double u = 0.0;
      for (int i = 0; i < kNumLinks; ++i) {
        const Eigen::Vector3d com =
            scratch.p_world[i] + scratch.r_world[i] * model_.links[i].inertia.com;
        u += model_.links[i].inertia.mass * model_.gravity * com.z();
      }
      return Eigen::VectorXd::Constant(1, u);
    };
    const Eigen::MatrixXd grad =
        common::NumericalJacobian(potential, Eigen::VectorXd::Zero(kNv), 1e-6);
    EXPECT_LT(common::MaxRelativeError(g.transpose(), grad), 1e-7);
  }
}

TEST_P(MultibodyTest, ForwardDynamicsSatisfiesEquationsOfMotion) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const MultibodyState s = RandomState(model_, rng);
    JointVector tau;
    for (int j = 0; j < kNumJoints; ++j) tau(j) = 10.0 * u(rng);
    ContactForces f;
    for (auto& fc : f) fc = Eigen::Vector3d(20 * u(rng), 20 * u(rng), 50 * (1 + u(rng)));
    const VelocityVector vdot = ForwardDynamics(model_, data_, s, tau, &f);
    VelocityVector rhs = VelocityVector::Zero();
    rhs.tail<kNumJoints>() = tau;
    for (int c = 0; c < kNumContactPoints; ++c)
      rhs += ContactJacobian(model_, data_, c).transpose() * f[c];
    const VelocityVector resid = data_.mass_matrix * vdot + data_.bias - rhs;
    EXPECT_LT(resid.cwiseAbs().maxCoeff(), 1e-10 * std::max(1.0, rhs.cwiseAbs().maxCoeff()));
  }
}

// Free fall: with no torque and no contact the whole-robot COM accelerates at g whatever the
// joints do (rate of the total linear momentum, by central differences along the motion).
TEST_P(MultibodyTest, CenterOfMassFallsAtGravity) {
  std::mt19937_64 rng(10);
  for (int trial = 0; trial < 20; ++trial) {
    const MultibodyState s = RandomState(model_, rng);
    const VelocityVector vdot = ForwardDynamics(model_, data_, s, JointVector::Zero());
    // World COM acceleration from the finite difference of the COM velocity along the motion.
    auto com_velocity = [&](const MultibodyState& st, RobotData& d) {
      ForwardKinematics(model_, d, st);
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      for (int i = 0; i < kNumLinks; ++i) {
        const Eigen::Vector3d v_lin =
            d.r_world[i] * (d.vel[i].head<3>() + d.vel[i].tail<3>().cross(model_.links[i].inertia.com));
        p += model_.links[i].inertia.mass * v_lin;
      }
      return Eigen::Vector3d(p / model_.TotalMass());
    };
    RobotData scratch(model_);
    const double h = 1e-6;
    MultibodyState sp = Retract(s, s.v, h), sm = Retract(s, s.v, -h);
    sp.v = s.v + h * vdot;
    sm.v = s.v - h * vdot;
    const Eigen::Vector3d acc = (com_velocity(sp, scratch) - com_velocity(sm, scratch)) / (2 * h);
    EXPECT_LT((acc - Eigen::Vector3d(0, 0, -model_.gravity)).norm(), 1e-6);
  }
}

// Energy of the free-floating plant (no gravity, no damping, no torque) under RK4 with a
// quaternion integrated in R^4 and renormalized each step.
TEST_P(MultibodyTest, FreeFloatingEnergyConservedUnderRk4) {
  RobotModel model = model_;
  model.gravity = 0.0;
  RobotData data(model);
  std::mt19937_64 rng(11);
  MultibodyState s = RandomState(model, rng, 1.0, 3.0);
  struct Deriv {
    Eigen::Vector3d p;
    Eigen::Vector4d quat;  // (w, x, y, z)
    JointVector q;
    VelocityVector v;
  };
  auto deriv = [&](const MultibodyState& st) {
    Deriv d;
    const Eigen::Matrix3d r = RotationWB(st);
    d.p = r * st.v.head<3>();
    const Eigen::Quaterniond w(0.0, st.v(3), st.v(4), st.v(5));
    const Eigen::Quaterniond qd = st.quat_WB * w;
    d.quat = 0.5 * Eigen::Vector4d(qd.w(), qd.x(), qd.y(), qd.z());
    d.q = st.v.tail<kNumJoints>();
    d.v = ForwardDynamics(model, data, st, JointVector::Zero());
    return d;
  };
  auto step = [](const MultibodyState& st, const Deriv& d, double dt) {
    MultibodyState out = st;
    out.p_W += dt * d.p;
    out.quat_WB.w() += dt * d.quat(0);
    out.quat_WB.x() += dt * d.quat(1);
    out.quat_WB.y() += dt * d.quat(2);
    out.quat_WB.z() += dt * d.quat(3);
    out.q += dt * d.q;
    out.v += dt * d.v;
    return out;
  };
  ForwardKinematics(model, data, s);
  const double e0 = KineticEnergy(model, data, s.v);
  const double dt = 1e-3;
  for (int k = 0; k < 1000; ++k) {
    const Deriv k1 = deriv(s);
    const Deriv k2 = deriv(step(s, k1, dt / 2));
    const Deriv k3 = deriv(step(s, k2, dt / 2));
    const Deriv k4 = deriv(step(s, k3, dt));
    Deriv sum;
    sum.p = (k1.p + 2 * k2.p + 2 * k3.p + k4.p) / 6;
    sum.quat = (k1.quat + 2 * k2.quat + 2 * k3.quat + k4.quat) / 6;
    sum.q = (k1.q + 2 * k2.q + 2 * k3.q + k4.q) / 6;
    sum.v = (k1.v + 2 * k2.v + 2 * k3.v + k4.v) / 6;
    s = step(s, sum, dt);
    s.quat_WB.normalize();
  }
  ForwardKinematics(model, data, s);
  const double e1 = KineticEnergy(model, data, s.v);
  EXPECT_GT(e0, 1.0);
  EXPECT_LT(std::abs(e1 - e0) / e0, 1e-6) << "e0 " << e0 << " e1 " << e1;
  std::printf("free-floating RK4 (dt 1 ms, 1 s): E0 %.6g J, relative drift %.3g\n", e0,
              std::abs(e1 - e0) / e0);
}

// CompositeInertia vs a direct sum over the links' world (here B, base at identity) inertias.
TEST_P(MultibodyTest, CompositeInertiaMatchesDirectSum) {
  std::mt19937_64 rng(12);
  for (int trial = 0; trial < 20; ++trial) {
    const MultibodyState s = RandomState(model_, rng);
    const CompositeInertiaResult ci = CompositeInertia(model_, data_, s.q);
    double m = 0.0;
    Eigen::Vector3d mc = Eigen::Vector3d::Zero();
    for (int i = 0; i < kNumLinks; ++i) {
      const LinkInertia& li = model_.links[i].inertia;
      m += li.mass;
      mc += li.mass * (data_.p_world[i] + data_.r_world[i] * li.com);
    }
    const Eigen::Vector3d com = mc / m;
    Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
    for (int i = 0; i < kNumLinks; ++i) {
      const LinkInertia& li = model_.links[i].inertia;
      const Eigen::Matrix3d& r = data_.r_world[i];
      const Eigen::Vector3d d = data_.p_world[i] + r * li.com - com;
      inertia += r * li.inertia_com * r.transpose() +
                 li.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
    }
    EXPECT_NEAR(ci.mass, m, 1e-12);
    EXPECT_LT((ci.com_B - com).norm(), 1e-14);
    EXPECT_LT((ci.inertia_com_B - inertia).cwiseAbs().maxCoeff(), 1e-14);
  }
}

INSTANTIATE_TEST_SUITE_P(Models, MultibodyTest, ::testing::Values("urdf", "hand_built"));

TEST(RobotDataTest, RejectsUnorderedTree) {
  RobotModel model = testing::HandBuiltModel();
  model.links[2].parent = 5;
  EXPECT_THROW({ RobotData data(model); }, common::ConfigError);
}

}  // namespace
}  // namespace landkit::plant

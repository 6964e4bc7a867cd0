// WholeBodyController::Compute against a plain reference implementation kept in this file.
//
// The controller's task priority runs on fixed-size, structure-exploiting kernels with a
// Cholesky pseudo-inverse when full rank is proven and an eigen-decomposition path otherwise
// (wbc.h). The reference below is the textbook form of the same method (the header's steps
// (1)–(3)) on dynamic 18-column matrices: J_pre = J N, a thresholded pseudo-inverse from a full
// SVD (JacobiSVD, singular values below pinv_threshold dropped), N ← N (I − J_pre⁺ J_pre) after
// every task, then the WBIC QP assembled row by row and solved with SolveQp, and the torques
// from the joint rows of M v̇ + b − J_cᵀ f. Torques, forces, q_cmd, q̇_cmd and the accelerations
// must agree to 1e-9 relative on the benchmark's seeded inputs (bench_wbc.cc, seed 2024), other
// seeded inputs for every stance mask, and singular poses (straight legs: rank-deficient contact
// task, where the controller must take its eigen path and drop the same directions).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/SVD>

#include "plant/multibody.h"
#include "solvers/control/qp_solver.h"
#include "solvers/control/wbc.h"
#include "tests/solvers/control/wbc_test_util.h"

namespace landkit::solvers {
namespace {

using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using plant::kNumJoints;
using plant::kNumLegs;
using plant::kNv;

const plant::RobotModel& Model() {
  static const plant::RobotModel model = testing::WbcTestModel();
  return model;
}

struct Reference {
  VectorXd tau_unclamped, q_cmd, qd_cmd, vdot_cmd, vdot;
  std::array<Vector3d, kNumLegs> f_W;
  QpStatus qp_status = QpStatus::kInvalidInput;
};

// J⁺ with singular values < threshold dropped, from a full SVD.
MatrixXd SvdPinv(const MatrixXd& J, double threshold) {
  const Eigen::JacobiSVD<MatrixXd> svd(J, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const VectorXd& s = svd.singularValues();
  MatrixXd pinv = MatrixXd::Zero(J.cols(), J.rows());
  for (int i = 0; i < s.size(); ++i) {
    if (s(i) > threshold) {
      pinv += svd.matrixV().col(i) * (1.0 / s(i)) * svd.matrixU().col(i).transpose();
    }
  }
  return pinv;
}

// The header's steps (1)-(3), written plainly.
Reference ReferenceCompute(const plant::RobotModel& model, const WbcOptions& o,
                           const plant::MultibodyState& s, const StanceMask& stance,
                           const WbcCommand& c) {
  plant::RobotData data(model);
  plant::ForwardKinematics(model, data, s);
  const MatrixXd M = plant::MassMatrix(model, data);
  const VectorXd b = plant::BiasForces(model, data);
  const Eigen::Matrix3d R = plant::RotationWB(s);
  const Vector3d v_B = s.v.head<3>(), omega_B = s.v.segment<3>(3);

  std::vector<int> stance_legs, swing_legs;
  for (int leg = 0; leg < kNumLegs; ++leg) (stance[leg] ? stance_legs : swing_legs).push_back(leg);

  struct Task {
    MatrixXd J;
    VectorXd dx, xd, xdd;
  };
  std::vector<Task> tasks;
  auto foot_jacobian = [&](int leg) {
    return MatrixXd(plant::ContactJacobian(
        model, data, plant::ContactIndex(leg, plant::ContactKind::kFoot)));
  };
  auto foot_jdotv = [&](int leg) {
    return plant::ContactJdotV(data, plant::ContactIndex(leg, plant::ContactKind::kFoot));
  };
  MatrixXd Jc(3 * stance_legs.size(), kNv);
  if (!stance_legs.empty()) {
    Task t;
    const int r = 3 * static_cast<int>(stance_legs.size());
    t.J.resize(r, kNv);
    t.dx = VectorXd::Zero(r);
    t.xd = VectorXd::Zero(r);
    t.xdd.resize(r);
    for (size_t i = 0; i < stance_legs.size(); ++i) {
      t.J.middleRows(3 * i, 3) = foot_jacobian(stance_legs[i]);
      t.xdd.segment(3 * i, 3) = -foot_jdotv(stance_legs[i]);
    }
    Jc = t.J;
    tasks.push_back(t);
  }
  {
    Task t;
    t.J = MatrixXd::Zero(3, kNv);
    t.J.block(0, 3, 3, 3) = R;
    const Eigen::AngleAxisd err(c.R_WB * R.transpose());
    const Vector3d e_R = err.angle() * err.axis();
    t.dx = e_R;
    t.xd = c.omega_W;
    t.xdd = c.omegadot_W + o.body_orientation.kp * e_R +
            o.body_orientation.kd * (c.omega_W - R * omega_B);
    tasks.push_back(t);
  }
  {
    Task t;
    t.J = MatrixXd::Zero(3, kNv);
    t.J.block(0, 0, 3, 3) = R;
    const Vector3d e_p = c.p_W - s.p_W;
    t.dx = e_p;
    t.xd = c.v_W;
    t.xdd = c.a_W + o.body_position.kp * e_p + o.body_position.kd * (c.v_W - R * v_B) -
            R * omega_B.cross(v_B);
    tasks.push_back(t);
  }
  if (!swing_legs.empty()) {
    Task t;
    const int r = 3 * static_cast<int>(swing_legs.size());
    t.J.resize(r, kNv);
    t.dx.resize(r);
    t.xd.resize(r);
    t.xdd.resize(r);
    for (size_t i = 0; i < swing_legs.size(); ++i) {
      const int leg = swing_legs[i];
      const MatrixXd jf = foot_jacobian(leg);
      const int ci = plant::ContactIndex(leg, plant::ContactKind::kFoot);
      const Vector3d e_f = c.p_W_foot[leg] - plant::ContactPosition(data, ci);
      t.J.middleRows(3 * i, 3) = jf;
      t.dx.segment(3 * i, 3) = e_f;
      t.xd.segment(3 * i, 3) = c.v_W_foot[leg];
      t.xdd.segment(3 * i, 3) = c.a_W_foot[leg] + o.swing_foot.kp * e_f +
                                o.swing_foot.kd * (c.v_W_foot[leg] - jf * s.v) - foot_jdotv(leg);
    }
    tasks.push_back(t);
  }

  MatrixXd N = MatrixXd::Identity(kNv, kNv);
  VectorXd dq = VectorXd::Zero(kNv), qd = VectorXd::Zero(kNv), vd = VectorXd::Zero(kNv);
  for (const Task& t : tasks) {
    const MatrixXd Jp = t.J * N;
    const MatrixXd P = SvdPinv(Jp, o.pinv_threshold);
    dq += P * (t.dx - t.J * dq);
    qd += P * (t.xd - t.J * qd);
    vd += P * (t.xdd - t.J * vd);
    N = N * (MatrixXd::Identity(kNv, kNv) - P * Jp);
  }

  // QP over z = [δ_fb; δ_f].
  const int n = static_cast<int>(stance_legs.size());
  const int nz = 6 + 3 * n;
  MatrixXd G = MatrixXd::Zero(nz, nz);
  G.diagonal().head(6).setConstant(o.weight_floating_base);
  G.diagonal().tail(3 * n).setConstant(o.weight_force);
  const VectorXd g = VectorXd::Zero(nz);
  MatrixXd A_eq(6, nz);
  A_eq.leftCols(6) = M.topLeftCorner(6, 6);
  VectorXd b_eq = -M.topRows(6) * vd - b.head(6);
  for (int i = 0; i < n; ++i) {
    const MatrixXd jt = Jc.block(3 * i, 0, 3, 6).transpose();
    A_eq.block(0, 6 + 3 * i, 6, 3) = -jt;
    b_eq += jt * c.f_plan_W[stance_legs[i]];
  }
  const double mu = o.mu / std::sqrt(2.0);
  MatrixXd A_in = MatrixXd::Zero(6 * n, nz);
  VectorXd b_in(6 * n);
  for (int i = 0; i < n; ++i) {
    const Vector3d& fp = c.f_plan_W[stance_legs[i]];
    const int row = 6 * i, col = 6 + 3 * i;
    A_in.block(row, col, 6, 3) << 0, 0, 1, 0, 0, -1, -1, 0, mu, 1, 0, mu, 0, -1, mu, 0, 1, mu;
    b_in.segment(row, 6) << -fp.z(), fp.z() - o.fz_max, fp.x() - mu * fp.z(),
        -fp.x() - mu * fp.z(), fp.y() - mu * fp.z(), -fp.y() - mu * fp.z();
  }
  QpWorkspace ws(nz, 6, 6 * n);
  QpResult qp;
  SolveQp(G, g, A_eq, b_eq, A_in, b_in, o.qp, ws, &qp);

  Reference out;
  out.qp_status = qp.status;
  const bool ok = qp.status == QpStatus::kOptimal;
  out.vdot_cmd = vd;
  out.vdot = vd;
  if (ok) out.vdot.head(6) += qp.z.head(6);
  for (auto& f : out.f_W) f.setZero();
  VectorXd gen = M * out.vdot + b;
  for (int i = 0; i < n; ++i) {
    const int leg = stance_legs[i];
    out.f_W[leg] = c.f_plan_W[leg];
    if (ok) out.f_W[leg] += qp.z.segment(6 + 3 * i, 3);
    gen -= Jc.middleRows(3 * i, 3).transpose() * out.f_W[leg];
  }
  out.tau_unclamped = gen.tail(kNumJoints);
  out.q_cmd = s.q + dq.tail(kNumJoints);
  out.qd_cmd = qd.tail(kNumJoints);
  return out;
}

// A number for RecordProperty, 3 significant digits.
std::string Sci(double x) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3g", x);
  return buf;
}

// ‖a − b‖∞ relative to max(1, ‖b‖∞).
double RelativeError(const VectorXd& a, const VectorXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

struct Worst {
  double err = 0.0;
  int cases = 0;
};

void ExpectMatchesReference(WholeBodyController& wbc, const plant::MultibodyState& s,
                            const StanceMask& stance, const WbcCommand& c, const std::string& what,
                            Worst* worst) {
  const WbcOutput out = wbc.Compute(s, stance, c);
  const Reference ref = ReferenceCompute(Model(), wbc.options(), s, stance, c);
  ASSERT_EQ(out.qp_status, ref.qp_status) << what;
  ASSERT_TRUE(out.status == WbcStatus::kOk || out.status == WbcStatus::kQpFailed) << what;
  VectorXd f(3 * kNumLegs), f_ref(3 * kNumLegs);
  for (int leg = 0; leg < kNumLegs; ++leg) {
    f.segment<3>(3 * leg) = out.f_W[leg];
    f_ref.segment<3>(3 * leg) = ref.f_W[leg];
  }
  const double errs[] = {
      RelativeError(out.tau_unclamped, ref.tau_unclamped), RelativeError(f, f_ref),
      RelativeError(out.q_cmd, ref.q_cmd),                 RelativeError(out.qd_cmd, ref.qd_cmd),
      RelativeError(out.vdot_cmd, ref.vdot_cmd),           RelativeError(out.vdot, ref.vdot)};
  const char* names[] = {"tau", "f_W", "q_cmd", "qd_cmd", "vdot_cmd", "vdot"};
  for (int k = 0; k < 6; ++k) {
    EXPECT_LT(errs[k], 1e-9) << what << ": " << names[k];
    worst->err = std::max(worst->err, errs[k]);
  }
  ++worst->cases;
}

StanceMask MaskOf(int n_stance) {
  if (n_stance == 4) return {true, true, true, true};
  if (n_stance == 2) return {true, false, false, true};
  return {false, false, false, false};
}

// The benchmark's pools (bench_wbc.cc MakeWbcPool: seed 2024, 64 pairs per stance count).
TEST(WbcReferenceTest, BenchmarkInputsMatchTheSvdReference) {
  const plant::RobotModel& model = Model();
  plant::RobotData data(model);
  for (int n_stance : {4, 2, 0}) {
    WholeBodyController wbc(model, WbcOptions{});
    const StanceMask mask = MaskOf(n_stance);
    std::mt19937_64 rng(2024);
    Worst worst;
    for (int i = 0; i < 64; ++i) {
      const plant::MultibodyState s = testing::RandomState(model, data, rng);
      const WbcCommand c = testing::RandomCommand(model, data, s, mask, rng);
      ExpectMatchesReference(wbc, s, mask, c, "stance " + std::to_string(n_stance) + " #" +
                                                   std::to_string(i), &worst);
    }
    EXPECT_EQ(worst.cases, 64);
    // Near the standing pose every task has full rank: the Cholesky path throughout.
    EXPECT_EQ(wbc.pinv_fallbacks(), 0) << "stance " << n_stance;
    RecordProperty("worst_relative_error_stance_" + std::to_string(n_stance),
                   Sci(worst.err));
  }
}

// Every stance mask (all 16), other seeds, the standing state.
TEST(WbcReferenceTest, EveryStanceMaskMatchesTheSvdReference) {
  const plant::RobotModel& model = Model();
  plant::RobotData data(model);
  WholeBodyController wbc(model, WbcOptions{});
  std::mt19937_64 rng(31);
  Worst worst;
  for (int bits = 0; bits < 16; ++bits) {
    const StanceMask mask{(bits & 1) != 0, (bits & 2) != 0, (bits & 4) != 0, (bits & 8) != 0};
    for (int i = 0; i < 4; ++i) {
      const plant::MultibodyState s = testing::RandomState(model, data, rng);
      const WbcCommand c = testing::RandomCommand(model, data, s, mask, rng);
      ExpectMatchesReference(wbc, s, mask, c, "mask " + std::to_string(bits), &worst);
    }
    const plant::MultibodyState s = testing::StandingState(model, data);
    const WbcCommand c = testing::RandomCommand(model, data, s, mask, rng);
    ExpectMatchesReference(wbc, s, mask, c, "standing, mask " + std::to_string(bits), &worst);
  }
  EXPECT_EQ(worst.cases, 16 * 5);
  RecordProperty("worst_relative_error", Sci(worst.err));
}

// Straight legs (knee 0: hip and knee axes parallel, the foot on their common plane, so each
// leg's 3×3 Jacobian has rank 2) make the stance task rank-deficient: four lost directions
// along the legs and only three base motions (z, roll, pitch) to supply them. The controller
// must fall back to its thresholded eigen path and drop what the SVD reference drops; with
// one straight leg the base makes up for it and the task keeps full rank.
TEST(WbcReferenceTest, SingularPosesTakeTheThresholdedPathAndMatch) {
  const plant::RobotModel& model = Model();
  plant::RobotData data(model);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Worst worst;
  long fallbacks_all_straight = 0;
  for (int straight_legs : {4, 1}) {
    for (int n_stance : {4, 2, 0}) {
      WholeBodyController wbc(model, WbcOptions{});
      const StanceMask mask = MaskOf(n_stance);
      for (int i = 0; i < 8; ++i) {
        plant::MultibodyState s = testing::StandingState(model, data);
        for (int leg = 0; leg < straight_legs; ++leg) {
          s.q.segment<3>(3 * leg) << 0.05 * u(rng), 0.1 * u(rng), 0.0;
        }
        for (int k = 0; k < kNv; ++k) s.v(k) = 0.3 * u(rng);
        const WbcCommand c = testing::RandomCommand(model, data, s, mask, rng);
        ExpectMatchesReference(wbc, s, mask, c,
                               std::to_string(straight_legs) + " straight, stance " +
                                   std::to_string(n_stance) + " #" + std::to_string(i),
                               &worst);
      }
      if (straight_legs == 4 && n_stance == 4) fallbacks_all_straight = wbc.pinv_fallbacks();
    }
  }
  // Four straight stance legs: the contact task is rank 11 in every one of the 8 calls.
  EXPECT_GE(fallbacks_all_straight, 8);
  RecordProperty("worst_relative_error", Sci(worst.err));
}

// Dynamics(state) gives the plant's M and b at that state; a Compute at the same state reuses
// them (same output bits as a controller that never saw Dynamics), at another state it
// recomputes them (matches the reference).
TEST(WbcReferenceTest, SharedDynamicsTermsAreThoseOfTheState) {
  const plant::RobotModel& model = Model();
  plant::RobotData data(model);
  WholeBodyController wbc(model, WbcOptions{});
  WholeBodyController fresh(model, WbcOptions{});
  const StanceMask mask{true, true, true, true};
  std::mt19937_64 rng(99);
  Worst worst;
  for (int i = 0; i < 8; ++i) {
    const plant::MultibodyState s = testing::RandomState(model, data, rng);
    const plant::MultibodyState other = testing::RandomState(model, data, rng);
    const WbcCommand c = testing::RandomCommand(model, data, s, mask, rng);
    const plant::RobotData& d = wbc.Dynamics(s);
    const plant::MassMatrixType M = plant::MassMatrix(model, data, s);
    const plant::VelocityVector b = plant::BiasForces(model, data);
    EXPECT_EQ((d.mass_matrix - M).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ((d.bias - b).cwiseAbs().maxCoeff(), 0.0);
    const WbcOutput shared = wbc.Compute(s, mask, c);
    const WbcOutput alone = fresh.Compute(s, mask, c);
    EXPECT_EQ((shared.tau_unclamped - alone.tau_unclamped).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ((shared.vdot - alone.vdot).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ((shared.q_cmd - alone.q_cmd).cwiseAbs().maxCoeff(), 0.0);
    // Stale terms of `other` must not leak into a Compute at s.
    wbc.Dynamics(other);
    ExpectMatchesReference(wbc, s, mask, c, "after Dynamics(other) #" + std::to_string(i), &worst);
  }
  EXPECT_EQ(worst.cases, 8);
}

}  // namespace
}  // namespace landkit::solvers

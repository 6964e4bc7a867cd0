// Tests of toolkit/integrate/plan_rollout: SRBM rollouts against closed form, the zero error of
// a plan that is itself exact forward Euler, the measured Euler/RK4 orders, and the full-plant
// rollout on ballistic flight with a root-found touchdown.
#include "toolkit/integrate/plan_rollout.h"

#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "plant/rotation.h"
#include "tests/common/enum_spelling_check.h"
#include "tests/common/mini_cheetah.h"
#include "tests/toolkit/integrate/srbm_plan_inputs.h"

namespace landkit::integrate {
namespace {

using landkit::testing::MiniCheetahModel;
using landkit::testing::MiniCheetahSrbm;
using testing::PlanKnots;  // the author's knot times (srbm_plan_inputs.h)

IntegratorOptions Tight(Method method = Method::kCvodeAdams) {
  IntegratorOptions o;
  o.method = method;
  o.rtol = 1e-11;
  o.atol = 1e-12;
  return o;
}

// A plan with zero forces whose knots are the closed-form ballistic flight (omega = 0, so the
// attitude is constant).
PlanArrays BallisticPlan(double g) {
  PlanArrays p;
  p.t = PlanKnots();
  const int n = p.NumKnots();
  p.x.resize(12, n);
  p.c = Matrix12X::Constant(12, n - 1, 0.3);
  p.f = Matrix12X::Zero(12, n - 1);
  const Eigen::Vector3d p0(0.1, -0.2, 0.6), v0(0.7, -0.4, -3.0), rpy(0.2, -0.3, 0.5);
  for (int k = 0; k < n; ++k) {
    const double t = p.t[k];
    p.x.col(k).segment<3>(0) = p0 + v0 * t - 0.5 * g * t * t * Eigen::Vector3d::UnitZ();
    p.x.col(k).segment<3>(3) = rpy;
    p.x.col(k).segment<3>(6).setZero();
    p.x.col(k).segment<3>(9) = v0 - g * t * Eigen::Vector3d::UnitZ();
  }
  return p;
}

// Seeded smooth-ish inputs: feet near the hips, forces around m g / 4 upward with moderate
// random moments, so the continuous rollout differs clearly from Euler. force_scale < 1 gives
// a gentle plan whose Euler error stays in the asymptotic (small-h) regime.
PlanArrays RandomInputs(std::uint64_t seed, double force_spread, double force_scale = 1.0) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  PlanArrays p;
  p.t = PlanKnots();
  const int n = p.NumKnots();
  p.x = Matrix12X::Zero(12, n);
  p.c.resize(12, n - 1);
  p.f.resize(12, n - 1);
  const double fz = MiniCheetahSrbm().mass * MiniCheetahSrbm().gravity / 4.0;
  for (int k = 0; k + 1 < n; ++k) {
    for (int leg = 0; leg < 4; ++leg) {
      const Eigen::Vector3d hip = MiniCheetahSrbm().hip_in_body[leg];
      p.c.col(k).segment<3>(3 * leg) =
          Eigen::Vector3d(hip.x(), hip.y(), 0.0) + 0.05 * Eigen::Vector3d(u(rng), u(rng), 0.0);
      p.f.col(k).segment<3>(3 * leg) =
          force_scale * Eigen::Vector3d(force_spread * u(rng), force_spread * u(rng),
                                        fz * (1.0 + 0.5 * u(rng)));
    }
  }
  p.x.col(0) << 0.0, 0.0, 0.4, 0.2, -0.3, 0.1, 0.5, -0.8, 0.3, 0.5, -0.3, -2.0;
  return p;
}

TEST(PlanRolloutTest, EveryEnumValueHasOneSpelling) {
  landkit::testing::ExpectCompleteSpellings(kInputHoldNames, {InputHold::kZeroOrder, InputHold::kLinear});
  landkit::testing::ExpectCompleteSpellings(kRolloutModeNames,
                                   {RolloutMode::kOpenLoop, RolloutMode::kPerInterval});
  landkit::testing::ExpectCompleteSpellings(kForcePointNames,
                                   {ForcePoint::kModelFeet, ForcePoint::kPlanFootholds});
}

TEST(PlanRolloutTest, BallisticPlanMatchesClosedForm) {
  const PlanArrays plan = BallisticPlan(MiniCheetahSrbm().gravity);
  Integrator integrator(12, Tight());
  for (const InputHold hold : {InputHold::kZeroOrder, InputHold::kLinear}) {
    for (const RolloutMode mode : {RolloutMode::kOpenLoop, RolloutMode::kPerInterval}) {
      const SrbmRolloutResult r = RolloutSrbm(MiniCheetahSrbm(), plan, hold, mode, integrator);
      ASSERT_TRUE(r.ok()) << r.message;
      for (int k = 0; k < plan.NumKnots(); ++k) {
        EXPECT_LT(r.error[k].position, 1e-9) << InputHoldName(hold) << " " << k;
        EXPECT_LT(r.error[k].velocity, 1e-9);
        EXPECT_LT(r.error[k].orientation, 1e-9);
        EXPECT_LT(r.error[k].omega, 1e-9);
      }
    }
  }
}

TEST(PlanRolloutTest, ExactEulerPlanHasZeroEulerErrorButNonzeroContinuousError) {
  PlanArrays plan = RandomInputs(7, 20.0);
  // Re-generate the knots by forward Euler written out here (independent of DiscretizeSrbm).
  for (int k = 0; k + 1 < plan.NumKnots(); ++k) {
    const Vector12 xk = plan.x.col(k);
    const Vector12 c = plan.c.col(k), f = plan.f.col(k);
    plan.x.col(k + 1) =
        xk + (plan.t[k + 1] - plan.t[k]) * plant::SrbmDynamics<double>(MiniCheetahSrbm(), xk, c, f);
  }
  const Matrix12X euler =
      DiscretizeSrbm(MiniCheetahSrbm(), plan, FixedStepMethod::kForwardEuler, 1);
  double worst = 0.0;
  for (int k = 0; k < plan.NumKnots(); ++k) {
    worst = std::max(worst, (euler.col(k) - plan.x.col(k)).norm());
  }
  EXPECT_LT(worst, 1e-12);

  // The continuous SRBM does not follow it: the analysis measures a real, nonzero error.
  Integrator integrator(12, Tight());
  const SrbmRolloutResult r =
      RolloutSrbm(MiniCheetahSrbm(), plan, InputHold::kZeroOrder, RolloutMode::kPerInterval,
                  integrator);
  ASSERT_TRUE(r.ok()) << r.message;
  double max_orient = 0.0, max_pos = 0.0;
  for (const KnotError& e : r.error) {
    max_orient = std::max(max_orient, e.orientation);
    max_pos = std::max(max_pos, e.position);
  }
  EXPECT_GT(max_orient, 1e-3);
  EXPECT_GT(max_pos, 1e-3);
  // Velocity under constant force is exact in one Euler step (pdot linear in t).
  for (const KnotError& e : r.error) EXPECT_LT(e.velocity, 1e-8);
}

TEST(PlanRolloutTest, EulerOrderIsOneAndRk4OrderIsFour) {
  PlanArrays plan = RandomInputs(11, 10.0, 0.1);
  plan.x.col(0).segment<3>(6) = Eigen::Vector3d(0.3, -0.2, 0.1);
  PlanArrays with_knots = plan;
  with_knots.x = DiscretizeSrbm(MiniCheetahSrbm(), plan, FixedStepMethod::kForwardEuler, 1);
  Integrator integrator(12, Tight());
  const SrbmRolloutResult ref = RolloutSrbm(MiniCheetahSrbm(), with_knots, InputHold::kZeroOrder,
                                            RolloutMode::kOpenLoop, integrator);
  ASSERT_TRUE(ref.ok()) << ref.message;
  const ConvergenceResult euler = ConvergenceStudy(
      MiniCheetahSrbm(), with_knots, FixedStepMethod::kForwardEuler, {1, 2, 4, 8}, ref.x);
  for (const ConvergencePoint& pt : euler.points)
    std::printf("euler m=%d max_error=%.6g\n", pt.substeps, pt.max_error);
  std::printf("euler order %.4f\n", euler.order);
  EXPECT_NEAR(euler.order, 1.0, 0.1);
  for (size_t i = 1; i < euler.points.size(); ++i) {
    EXPECT_LT(euler.points[i].max_error, euler.points[i - 1].max_error);
  }
  // RK4 from m = 8: coarser RK4 steps of this plan are not yet in the asymptotic regime
  // (measured slopes 3.56 over m = 1..8 and 3.27 over m = 2..16; pairwise 2.6, 3.4, 3.8).
  const ConvergenceResult rk4 =
      ConvergenceStudy(MiniCheetahSrbm(), with_knots, FixedStepMethod::kRk4, {8, 16, 32}, ref.x);
  for (const ConvergencePoint& pt : rk4.points)
    std::printf("rk4 m=%d max_error=%.6g\n", pt.substeps, pt.max_error);
  std::printf("rk4 order %.4f\n", rk4.order);
  EXPECT_NEAR(rk4.order, 4.0, 0.4);
}

TEST(PlanRolloutTest, LinearHoldOfConstantInputsEqualsZeroOrderHold) {
  PlanArrays plan = RandomInputs(3, 10.0);
  for (int k = 1; k < plan.c.cols(); ++k) {
    plan.c.col(k) = plan.c.col(0);
    plan.f.col(k) = plan.f.col(0);
  }
  plan.x = DiscretizeSrbm(MiniCheetahSrbm(), plan, FixedStepMethod::kForwardEuler, 1);
  Integrator integrator(12, Tight());
  const SrbmRolloutResult a =
      RolloutSrbm(MiniCheetahSrbm(), plan, InputHold::kZeroOrder, RolloutMode::kOpenLoop,
                  integrator);
  const SrbmRolloutResult b =
      RolloutSrbm(MiniCheetahSrbm(), plan, InputHold::kLinear, RolloutMode::kOpenLoop, integrator);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_LT((a.x - b.x).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(PlanRolloutTest, LogLogSlope) {
  EXPECT_NEAR(LogLogSlope({1, 0.5, 0.25}, {3, 0.75, 0.1875}), 2.0, 1e-12);
  EXPECT_TRUE(std::isnan(LogLogSlope({1}, {1})));
}

TEST(PlanRolloutTest, JointSplineInterpolatesAndDifferentiates) {
  PlanArrays plan = RandomInputs(5, 0.0);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  plan.q.resize(12, plan.NumKnots() - 1);
  for (int k = 0; k < plan.q.cols(); ++k)
    for (int j = 0; j < 12; ++j) plan.q(j, k) = u(rng);
  const JointSpline spline(plan);
  plant::JointVector q, qd, qdd, qp, qm, dummy;
  for (int k = 0; k < plan.q.cols(); ++k) {
    spline.Evaluate(plan.t[k], &q, &qd, &qdd);
    EXPECT_LT((q - plan.q.col(k)).norm(), 1e-12);
  }
  const double h = 1e-6;
  for (const double t : {0.013, 0.061, 0.342, 0.62}) {
    spline.Evaluate(t, &q, &qd, &qdd);
    spline.Evaluate(t + h, &qp, &dummy, &dummy);
    spline.Evaluate(t - h, &qm, &dummy, &dummy);
    EXPECT_LT((qd - (qp - qm) / (2 * h)).norm(), 1e-5);
    plant::JointVector qdp, qdm;
    spline.Evaluate(t + h, &dummy, &qdp, &dummy);
    spline.Evaluate(t - h, &dummy, &qdm, &dummy);
    EXPECT_LT((qdd - (qdp - qdm) / (2 * h)).norm(), 1e-3);
  }
}

// Zero forces, joints held still, no rotation: the whole robot translates rigidly, so the
// trunk origin follows the closed-form ballistic path and each foot reaches z = 0 at the root
// of z_f0 + v_z t - g t^2 / 2.
TEST(PlanRolloutTest, FullPlantBallisticFlightAndTouchdownRoot) {
  const double g = MiniCheetahModel().gravity;
  PlanArrays plan = BallisticPlan(g);
  plan.x.row(3).setZero();
  plan.x.row(4).setZero();
  plan.x.row(5).setZero();
  plan.q.resize(12, plan.NumKnots() - 1);
  for (int k = 0; k < plan.q.cols(); ++k) plan.q.col(k) = MiniCheetahModel().nominal_q;
  Integrator integrator(kFullPlantStateSize, Tight(Method::kCvodeBdf));
  const FullPlantRolloutResult r = RolloutFullPlant(MiniCheetahModel(), plan, integrator);
  ASSERT_TRUE(r.ok()) << r.message;
  for (int k = 0; k < plan.NumKnots(); ++k) {
    EXPECT_LT(r.error[k].position, 1e-8) << k;
    EXPECT_LT(r.error[k].velocity, 1e-8) << k;
    EXPECT_LT(r.error[k].orientation, 1e-8) << k;
    EXPECT_LT(r.error[k].omega, 1e-8) << k;
  }
  plant::RobotData data(MiniCheetahModel());
  plant::MultibodyState st;
  st.q = MiniCheetahModel().nominal_q;
  plant::ForwardKinematics(MiniCheetahModel(), data, st);
  const double z0 = plan.x(2, 0), vz = plan.x(11, 0);
  int falling = 0;
  for (const FootEvent& e : r.events) {
    if (e.direction != -1) continue;
    ++falling;
    const double zf0 =
        z0 + plant::ContactPosition(data, plant::ContactIndex(e.leg, plant::ContactKind::kFoot)).z();
    const double t_hit = (vz + std::sqrt(vz * vz + 2 * g * zf0)) / g;
    EXPECT_NEAR(e.t, t_hit, 1e-8) << "leg " << e.leg;
  }
  EXPECT_EQ(falling, 4);
}

// ---- Full plant against the SRBM where the two must agree ----

// A smooth joint trajectory around the nominal pose (the legs swing while the trunk flies).
void AddJointMotion(PlanArrays* plan) {
  plan->q.resize(12, plan->NumKnots() - 1);
  for (int k = 0; k < plan->q.cols(); ++k) {
    const double t = plan->t[k];
    for (int j = 0; j < 12; ++j)
      plan->q(j, k) = MiniCheetahModel().nominal_q(j) + 0.4 * std::sin(6.0 * t + 0.7 * j);
  }
}

// Same states: position, velocity and omega entry by entry (velocities relative to their size),
// attitude as the angle between the two rotations (ZYX angles may differ by 2 pi).
void ExpectSameTrajectory(const Matrix12X& a, const Matrix12X& b, double tol, const char* what) {
  ASSERT_EQ(a.cols(), b.cols());
  for (int k = 0; k < a.cols(); ++k) {
    const KnotError e = StateError(a.col(k), b.col(k));
    EXPECT_LT((a.col(k).segment<3>(0) - b.col(k).segment<3>(0)).cwiseAbs().maxCoeff(), tol)
        << what << " knot " << k;
    const double scale = std::max(1.0, b.col(k).tail<6>().cwiseAbs().maxCoeff());
    EXPECT_LT((a.col(k).tail<6>() - b.col(k).tail<6>()).cwiseAbs().maxCoeff(), tol * scale)
        << what << " knot " << k << " scale " << scale;
    EXPECT_LT(e.orientation, tol) << what << " knot " << k;
  }
}

// Legs without mass: the joints' motion cannot move the trunk, so the 18-DoF plant with the
// plan's forces at the plan's footholds is the SRBM of the trunk alone (trunk COM at its
// origin): the same states, hence the same errors against the plan, open loop and per
// interval, to the integration tolerance.
TEST(PlanRolloutTest, FullPlantWithMasslessLegsEqualsTheSrbmOfTheTrunk) {
  plant::RobotModel massless = MiniCheetahModel();
  for (int i = 1; i < plant::kNumLinks; ++i) massless.links[i].inertia = plant::LinkInertia{};
  const plant::LinkInertia& trunk = massless.links[0].inertia;
  ASSERT_LT(trunk.com.norm(), 1e-12);
  plant::SrbmParams srbm = MiniCheetahSrbm();
  srbm.mass = trunk.mass;
  srbm.inertia_B = trunk.inertia_com;
  srbm.inertia_B_inv = trunk.inertia_com.inverse();
  PlanArrays plan = RandomInputs(21, 3.0, 0.3);  // trunk-sized forces (3.5 kg)
  AddJointMotion(&plan);
  plan.x = DiscretizeSrbm(srbm, plan, FixedStepMethod::kForwardEuler, 1);
  Integrator srbm_int(12, Tight());
  Integrator full_int(kFullPlantStateSize, Tight(Method::kCvodeBdf));
  for (const RolloutMode mode : {RolloutMode::kOpenLoop, RolloutMode::kPerInterval}) {
    const SrbmRolloutResult s = RolloutSrbm(srbm, plan, InputHold::kZeroOrder, mode, srbm_int);
    FullPlantOptions o;
    o.mode = mode;
    o.force_point = ForcePoint::kPlanFootholds;
    const FullPlantRolloutResult f = RolloutFullPlant(massless, plan, full_int, o);
    ASSERT_TRUE(s.ok() && f.ok()) << s.message << f.message;
    ExpectSameTrajectory(f.x, s.x, 1e-6, RolloutModeName(mode));
    double largest = 0.0;
    for (int k = 0; k < plan.NumKnots(); ++k) {
      EXPECT_NEAR(f.error[k].orientation, s.error[k].orientation, 1e-6) << k;
      EXPECT_NEAR(f.error[k].position, s.error[k].position, 1e-6) << k;
      largest = std::max(largest, s.error[k].orientation);
    }
    EXPECT_GT(largest, 1e-3) << "the case must have a real error to compare";
  }
}

// Real legs locked at a fixed pose: the robot is one rigid body, i.e. the SRBM with the
// composite mass and inertia at that pose, whose reference point is the whole-robot COM (the
// trunk origin is offset by d = com_B). With the forces at the plan's footholds the trunk
// rollout, moved to the COM (p + R d, pdot + R (omega x d)), equals the SRBM rollout of the
// same plan moved to the COM. Starts spinning about all three axes (torque-free part checks
// the body-frame omega and quaternion conventions against the SRBM's ZYX angles).
TEST(PlanRolloutTest, FullPlantWithLockedLegsEqualsTheSrbmOfTheCompositeBody) {
  plant::JointVector q_lock = MiniCheetahModel().nominal_q;
  q_lock.segment<3>(0) += Eigen::Vector3d(0.2, 0.5, -0.6);  // asymmetric: COM off in x, y, z
  plant::RobotData data(MiniCheetahModel());
  const plant::CompositeInertiaResult ci =
      plant::CompositeInertia(MiniCheetahModel(), data, q_lock);
  const Eigen::Vector3d d = ci.com_B;
  ASSERT_GT(d.norm(), 5e-3);
  plant::SrbmParams srbm = MiniCheetahSrbm();
  srbm.mass = ci.mass;
  srbm.inertia_B = ci.inertia_com_B;
  srbm.inertia_B_inv = ci.inertia_com_B.inverse();

  PlanArrays plan = RandomInputs(23, 10.0);
  plan.x.col(0).segment<3>(6) = Eigen::Vector3d(2.0, -3.0, 1.5);
  plan.x = DiscretizeSrbm(srbm, plan, FixedStepMethod::kForwardEuler, 1);
  const auto to_com = [&d](const Vector12& x) {
    Vector12 y = x;
    const Eigen::Matrix3d r = plant::RotationFromEulerZYX<double>(x.segment<3>(3));
    y.segment<3>(0) += r * d;
    y.segment<3>(9) += r * Eigen::Vector3d(x.segment<3>(6)).cross(d);
    return y;
  };
  PlanArrays com_plan = plan;
  for (int k = 0; k < plan.NumKnots(); ++k) com_plan.x.col(k) = to_com(plan.x.col(k));

  Integrator srbm_int(12, Tight());
  Integrator full_int(kFullPlantStateSize, Tight(Method::kCvodeBdf));
  for (const RolloutMode mode : {RolloutMode::kOpenLoop, RolloutMode::kPerInterval}) {
    const SrbmRolloutResult s =
        RolloutSrbm(srbm, com_plan, InputHold::kZeroOrder, mode, srbm_int);
    FullPlantOptions o;
    o.mode = mode;
    o.force_point = ForcePoint::kPlanFootholds;
    o.lock_joints = true;
    o.locked_q = q_lock;
    const FullPlantRolloutResult f = RolloutFullPlant(MiniCheetahModel(), plan, full_int, o);
    ASSERT_TRUE(s.ok() && f.ok()) << s.message << f.message;
    Matrix12X f_com = f.x;
    for (int k = 0; k < plan.NumKnots(); ++k) f_com.col(k) = to_com(f.x.col(k));
    ExpectSameTrajectory(f_com, s.x, 1e-6, RolloutModeName(mode));
    for (int k = 0; k < plan.NumKnots(); ++k) {
      // Orientation and omega errors do not depend on the reference point.
      EXPECT_NEAR(f.error[k].orientation, s.error[k].orientation, 1e-6) << k;
      EXPECT_NEAR(f.error[k].omega, s.error[k].omega, 1e-6 * (1.0 + s.error[k].omega)) << k;
    }
    EXPECT_GT(s.error.back().orientation, 1e-3);
  }
}

// The trunk-state conversions are inverse to each other.
TEST(PlanRolloutTest, TrunkStateConversionsRoundTrip) {
  Vector12 x;
  x << 0.1, -0.2, 0.4, 0.3, -1.2, 2.5, 0.7, -0.4, 1.1, 0.2, 0.5, -3.0;
  const Vector12 y = TrunkStateAsSrbm(TrunkStateFromSrbm(x));
  EXPECT_LT((x - y).cwiseAbs().maxCoeff(), 1e-12);
}

}  // namespace
}  // namespace landkit::integrate

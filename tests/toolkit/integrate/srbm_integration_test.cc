// The integrators on the single-rigid-body model (plant/srbm.h), the dynamics the Euler-error
// analysis integrates: CVODE (BDF, Adams) against ARKODE ERK and a fine fixed-step RK4 under
// constant and piecewise-constant inputs, and conservation laws of torque-free flight.
//
// SRBM parameters are built by hand (srbm_plan_inputs.h) so that this test depends only on the
// header-only SRBM, not on the robot loader.
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "plant/rotation.h"
#include "plant/srbm.h"
#include "tests/toolkit/integrate/srbm_plan_inputs.h"
#include "toolkit/integrate/integrator.h"

namespace landkit::integrate {
namespace {

using plant::SrbmLegVector;
using plant::SrbmParams;
using plant::SrbmState;

SrbmState<double> FallingStart() {
  SrbmState<double> x;
  x << 0.0, 0.0, 0.45,   // p_W
      0.2, -0.3, 0.1,    // roll, pitch, yaw
      0.5, -0.8, 0.3,    // omega_B
      0.05, -0.05, -0.5; // pdot_W: a slow step-down
  return x;
}

struct PlanInputs {
  std::vector<SrbmLegVector<double>> c, f;  // per segment, world frame
};

// Seeded stance-like inputs: feet at the hips' ground projections at the start pose (jittered),
// forces within 5 % of m g / 4 per leg with lateral parts of 2 % of the normal force; segment 0
// is flight (zero force), as in a plan. With the feet pinned, the body still rolls up to
// ~16 rad/s by 0.75 s (an inverted-pendulum instability): a nonlinear test, not a gentle one.
PlanInputs MakeInputs(const SrbmParams& prm, int segments, unsigned seed) {
  std::mt19937 rng(seed);
  const SrbmState<double> x0 = FallingStart();
  PlanInputs in;
  for (int k = 0; k < segments; ++k) {
    SrbmLegVector<double> c, f;
    testing::SeededSegmentInputs(prm, x0, k == 0, 0.02, rng, &c, &f);
    in.c.push_back(c);
    in.f.push_back(f);
  }
  return in;
}

SegmentRhsFunction SrbmSegmentRhs(const SrbmParams& prm, const PlanInputs& in) {
  return [&prm, &in](int k, double, const ConstVectorRef& x, VectorRef xdot) {
    const SrbmState<double> xs = x;
    xdot = plant::SrbmDynamics<double>(prm, xs, in.c[k], in.f[k]);
  };
}

IntegratorOptions Options(Method m, double rtol) {
  IntegratorOptions o;
  o.method = m;
  o.rtol = rtol;
  o.atol = rtol * 1e-2;
  return o;
}

// Global error of a tolerance-controlled method over this 0.75 s horizon, relative to the
// largest state entry: measured (Release, this machine) about 12 rtol for CVODE BDF, 2 rtol for
// Adams and below 1 rtol for ERK Dormand-Prince at rtol 1e-6 .. 1e-10; the bound leaves ~8x
// margin. kReferenceFloor covers the reference's own error (RK4, h = 1e-5 s).
constexpr double kGlobalErrorFactor = 100.0;
constexpr double kReferenceFloor = 1e-9;

double MaxAbs(const std::vector<Eigen::VectorXd>& a) {
  double m = 0.0;
  for (const auto& x : a) m = std::max(m, x.cwiseAbs().maxCoeff());
  return m;
}

double MaxAbsDiff(const std::vector<Eigen::VectorXd>& a, const std::vector<Eigen::VectorXd>& b) {
  double d = 0.0;
  for (size_t i = 0; i < a.size(); ++i) d = std::max(d, (a[i] - b[i]).cwiseAbs().maxCoeff());
  return d;
}

// Reference: classical RK4 restarted at each knot, h = 1e-5 s (independent of SUNDIALS).
std::vector<Eigen::VectorXd> Rk4Reference(const SrbmParams& prm, const PlanInputs& in,
                                          const std::vector<double>& knots) {
  const SegmentRhsFunction f = SrbmSegmentRhs(prm, in);
  std::vector<Eigen::VectorXd> xs = {FallingStart()};
  for (size_t k = 0; k + 1 < knots.size(); ++k) {
    const RhsFunction fk = [&f, k](double t, const ConstVectorRef& x, VectorRef xdot) {
      f(static_cast<int>(k), t, x, xdot);
    };
    const int steps = static_cast<int>(std::lround((knots[k + 1] - knots[k]) / 1e-5));
    const FixedStepResult r =
        IntegrateFixedStep(fk, FixedStepMethod::kRk4, knots[k], xs.back(), knots[k + 1], steps);
    EXPECT_EQ(r.status, IntegrationStatus::kOk) << r.message;
    xs.push_back(r.x_final);
  }
  return xs;
}

TEST(SrbmIntegration, PiecewiseConstantPlanCvodeArkodeAndRk4Agree) {
  const SrbmParams prm = testing::HandSrbmParams();
  const std::vector<double> knots = testing::PlanKnots();
  ASSERT_EQ(knots.size(), 21u);
  ASSERT_NEAR(knots.back(), 0.75, 1e-15);
  const PlanInputs in = MakeInputs(prm, 20, 7);
  const std::vector<Eigen::VectorXd> ref = Rk4Reference(prm, in, knots);
  // Precondition: the trajectory stays far from the Euler-angle singularity and moves a lot.
  double max_pitch = 0.0;
  for (const auto& x : ref) max_pitch = std::max(max_pitch, std::abs(x(4)));
  ASSERT_LT(max_pitch, 1.2);
  ASSERT_GT((ref.back() - ref.front()).norm(), 1.0);

  const double scale = MaxAbs(ref);
  for (double rtol : {1e-6, 1e-10}) {
    const double bound = kGlobalErrorFactor * rtol * scale + kReferenceFloor;
    std::vector<std::vector<Eigen::VectorXd>> knot_states;
    for (Method m : {Method::kCvodeBdf, Method::kCvodeAdams, Method::kArkodeErk}) {
      Integrator integrator(12, Options(m, rtol));
      const IntegrationResult r = IntegrateSegments(integrator, SrbmSegmentRhs(prm, in), knots, FallingStart());
      ASSERT_EQ(r.status, IntegrationStatus::kOk) << r.message;
      ASSERT_EQ(r.x.size(), knots.size());
      knot_states.push_back(r.x);
      EXPECT_LE(MaxAbsDiff(r.x, ref), bound) << ToString(m) << " rtol " << rtol;
    }
    EXPECT_LE(MaxAbsDiff(knot_states[0], knot_states[2]), 2.0 * bound) << "BDF vs ERK, rtol " << rtol;
    EXPECT_LE(MaxAbsDiff(knot_states[1], knot_states[2]), 2.0 * bound) << "Adams vs ERK, rtol " << rtol;
  }
}

TEST(SrbmIntegration, ConstantInputCvodeMatchesArkode) {
  const SrbmParams prm = testing::HandSrbmParams();
  PlanInputs in = MakeInputs(prm, 2, 11);
  in.c.erase(in.c.begin());  // keep the stance segment only: one constant input
  in.f.erase(in.f.begin());
  const RhsFunction f = [&](double, const ConstVectorRef& x, VectorRef xdot) {
    xdot = plant::SrbmDynamics<double>(prm, SrbmState<double>(x), in.c[0], in.f[0]);
  };
  std::vector<double> times;
  for (int i = 1; i <= 30; ++i) times.push_back(0.025 * i);
  const double rtol = 1e-10;
  const IntegrationResult bdf = Integrate(f, 0.0, FallingStart(), times, Options(Method::kCvodeBdf, rtol));
  const IntegrationResult erk = Integrate(f, 0.0, FallingStart(), times, Options(Method::kArkodeErk, rtol));
  ASSERT_EQ(bdf.status, IntegrationStatus::kOk) << bdf.message;
  ASSERT_EQ(erk.status, IntegrationStatus::kOk) << erk.message;
  EXPECT_LE(MaxAbsDiff(bdf.x, erk.x), 2.0 * kGlobalErrorFactor * rtol * MaxAbs(erk.x));
  // The comparison is not vacuous: a loose CVODE run is measurably different.
  const IntegrationResult loose = Integrate(f, 0.0, FallingStart(), times, Options(Method::kCvodeBdf, 1e-4));
  ASSERT_EQ(loose.status, IntegrationStatus::kOk) << loose.message;
  EXPECT_GT(MaxAbsDiff(loose.x, erk.x), 100.0 * MaxAbsDiff(bdf.x, erk.x));
}

TEST(SrbmIntegration, TorqueFreeTumbleConservesEnergyAndAngularMomentum) {
  const SrbmParams prm = testing::HandSrbmParams();
  const SrbmLegVector<double> zero = SrbmLegVector<double>::Zero();
  const RhsFunction f = [&](double, const ConstVectorRef& x, VectorRef xdot) {
    xdot = plant::SrbmDynamics<double>(prm, SrbmState<double>(x), zero, zero);
  };
  SrbmState<double> x0 = FallingStart();
  x0.segment<3>(6) = Eigen::Vector3d(0.3, 2.0, 0.4);  // near the intermediate (unstable) axis
  auto energy = [&](const Eigen::VectorXd& x) {
    const Eigen::Vector3d w = x.segment<3>(6);
    return 0.5 * w.dot(prm.inertia_B * w);
  };
  auto momentum_W = [&](const Eigen::VectorXd& x) {
    const Eigen::Vector3d w = x.segment<3>(6);
    return Eigen::Vector3d(plant::RotationFromEulerZYX<double>(x.segment<3>(3)) * prm.inertia_B * w);
  };
  // Stop before pitch reaches the ZYX singularity (a terminal event at |pitch| = 1.3).
  const Event near_singular{"pitch_limit",
                            [](double, const ConstVectorRef& x) { return 1.3 - std::abs(x(4)); },
                            EventDirection::kFalling, true};
  for (Method m : {Method::kCvodeBdf, Method::kArkodeErk}) {
    const IntegrationResult r =
        Integrate(f, 0.0, x0, {0.25, 0.5, 0.75}, Options(m, 1e-11), {near_singular});
    ASSERT_TRUE(r.Succeeded()) << r.message;
    ASSERT_FALSE(r.x.empty());
    for (const auto& x : r.x) {
      EXPECT_NEAR(energy(x), energy(x0), 1e-8 * energy(x0)) << ToString(m);
      EXPECT_LE((momentum_W(x) - momentum_W(x0)).norm(), 1e-8 * momentum_W(x0).norm()) << ToString(m);
      // Free fall of the COM is exact parabola.
      const double t = r.t[&x - &r.x[0]];
      EXPECT_NEAR(x(11), x0(11) - prm.gravity * t, 1e-9);
    }
  }
}

TEST(SrbmIntegration, FootTouchdownEventAgreesAcrossMethods) {
  // Torque-free tumbling fall; each leg's foot is held at hip + (0, 0, -0.3) in the body frame.
  // The first foot to reach the ground ends the integration (touchdown), found by root finding.
  const SrbmParams prm = testing::HandSrbmParams();
  const SrbmLegVector<double> zero = SrbmLegVector<double>::Zero();
  const RhsFunction f = [&](double, const ConstVectorRef& x, VectorRef xdot) {
    xdot = plant::SrbmDynamics<double>(prm, SrbmState<double>(x), zero, zero);
  };
  auto foot_height = [&prm](int leg, const ConstVectorRef& x) {
    const Eigen::Matrix3d r = plant::RotationFromEulerZYX<double>(Eigen::Vector3d(x.segment<3>(3)));
    return x(2) + (r * (prm.hip_in_body[leg] + Eigen::Vector3d(0.0, 0.0, -0.3)))(2);
  };
  std::vector<Event> events;
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    events.push_back({"touchdown_" + std::to_string(leg),
                      [leg, foot_height](double, const ConstVectorRef& x) { return foot_height(leg, x); },
                      EventDirection::kFalling, true});
  }
  SrbmState<double> x0 = FallingStart();
  x0.segment<3>(6) = Eigen::Vector3d(1.0, -1.5, 0.5);
  std::vector<double> t_root;
  std::vector<int> leg_root;
  for (Method m : {Method::kCvodeBdf, Method::kCvodeAdams, Method::kArkodeErk}) {
    const IntegrationResult r = Integrate(f, 0.0, x0, {1.0}, Options(m, 1e-12), events);
    ASSERT_EQ(r.status, IntegrationStatus::kRootFound) << ToString(m) << ": " << r.message;
    ASSERT_EQ(r.roots.size(), 1u);
    EXPECT_NEAR(foot_height(r.roots[0].event, r.x_final), 0.0, 1e-10) << ToString(m);
    for (int leg = 0; leg < plant::kNumLegs; ++leg) EXPECT_GE(foot_height(leg, r.x_final), -1e-10);
    t_root.push_back(r.roots[0].t);
    leg_root.push_back(r.roots[0].event);
  }
  EXPECT_GT(t_root[0], 0.05);
  for (size_t i = 1; i < t_root.size(); ++i) {
    EXPECT_EQ(leg_root[i], leg_root[0]);
    EXPECT_NEAR(t_root[i], t_root[0], 1e-8);
  }
}

}  // namespace
}  // namespace landkit::integrate

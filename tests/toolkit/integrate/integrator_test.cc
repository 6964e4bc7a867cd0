// Tests of toolkit/integrate on problems with closed-form solutions: ballistic flight, touchdown
// events, a stiff scalar problem, Robertson's stiff chemistry, fixed-step convergence orders,
// and failure paths (non-finite and throwing right-hand sides, bad input, step limits).
#include "toolkit/integrate/integrator.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/common/enum_spelling_check.h"
#include "toolkit/common/error.h"

namespace landkit::integrate {
namespace {

constexpr double kG = 9.81;

IntegratorOptions Tight(Method method) {
  IntegratorOptions o;
  o.method = method;
  o.rtol = 1e-12;
  o.atol = 1e-12;
  return o;
}

// Ballistic point mass: x = [p (3), v (3)], v' = (0, 0, -g).
void Ballistic(double, const ConstVectorRef& x, VectorRef xdot) {
  xdot.head<3>() = x.tail<3>();
  xdot.tail<3>() = Eigen::Vector3d(0.0, 0.0, -kG);
}

Eigen::VectorXd BallisticExact(const Eigen::VectorXd& x0, double t) {
  Eigen::VectorXd x(6);
  const Eigen::Vector3d g(0.0, 0.0, -kG);
  x.head<3>() = x0.head<3>() + t * x0.tail<3>() + 0.5 * t * t * g;
  x.tail<3>() = x0.tail<3>() + t * g;
  return x;
}

Eigen::VectorXd BallisticStart() {
  Eigen::VectorXd x0(6);
  x0 << 0.1, -0.2, 1.0, 1.5, -0.7, 0.5;
  return x0;
}

std::vector<double> Linspace(double a, double b, int n) {
  std::vector<double> t(n);
  for (int i = 0; i < n; ++i) t[i] = a + (b - a) * i / (n - 1);
  return t;
}

class AllMethods : public ::testing::TestWithParam<Method> {};

TEST_P(AllMethods, BallisticFlightMatchesClosedForm) {
  const Eigen::VectorXd x0 = BallisticStart();
  const std::vector<double> times = Linspace(0.0, 1.0, 21);
  ::testing::internal::CaptureStderr();
  const IntegrationResult r = Integrate(Ballistic, 0.0, x0, times, Tight(GetParam()));
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  ASSERT_EQ(r.status, IntegrationStatus::kOk) << r.message;
  ASSERT_EQ(r.t.size(), times.size());
  double worst = 0.0;
  for (size_t i = 0; i < times.size(); ++i) {
    EXPECT_EQ(r.t[i], times[i]);
    worst = std::max(worst, (r.x[i] - BallisticExact(x0, times[i])).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(worst, 1e-9) << ToString(GetParam());
  EXPECT_EQ(r.t_final, 1.0);
  EXPECT_GT(r.stats.steps, 0);
  EXPECT_GE(r.stats.rhs_evals, r.stats.steps);
}

TEST_P(AllMethods, TouchdownRootHitsClosedFormTime) {
  // z(t) = z0 + vz t - g t^2 / 2 reaches 0 at t* = (vz + sqrt(vz^2 + 2 g z0)) / g.
  const Eigen::VectorXd x0 = BallisticStart();
  const double z0 = x0(2), vz = x0(5);
  const double t_star = (vz + std::sqrt(vz * vz + 2.0 * kG * z0)) / kG;
  Event touchdown{"touchdown", [](double, const ConstVectorRef& x) { return x(2); },
                  EventDirection::kFalling, true};
  // Output times beyond the touchdown: the integration must stop at the root.
  const IntegrationResult r =
      Integrate(Ballistic, 0.0, x0, Linspace(0.05, 2.0, 40), Tight(GetParam()), {touchdown});
  ASSERT_EQ(r.status, IntegrationStatus::kRootFound) << r.message;
  ASSERT_EQ(r.roots.size(), 1u);
  EXPECT_NEAR(r.roots[0].t, t_star, 1e-8);
  EXPECT_EQ(r.roots[0].event, 0);
  EXPECT_EQ(r.roots[0].direction, -1);
  EXPECT_NEAR(r.roots[0].x(2), 0.0, 1e-8);
  EXPECT_EQ(r.t_final, r.roots[0].t);
  EXPECT_NEAR(r.x_final(5), vz - kG * t_star, 1e-8);
  EXPECT_EQ(r.stats.root_hits, 1);
  EXPECT_GT(r.stats.root_function_evals, 0);
  // Only the output times before touchdown were reached.
  for (double t : r.t) EXPECT_LT(t, t_star);
  EXPECT_EQ(r.t.size(), static_cast<size_t>(std::floor((t_star - 0.05) / 0.05)) + 1);
}

TEST_P(AllMethods, NonTerminalEventsAreRecordedBothWaysAndDirectionFilters) {
  // The ball rises through z = h on the way up and crosses it again on the way down; it only
  // falls through z = h2 < z0. A rising-only event on h2 must never fire.
  const Eigen::VectorXd x0 = BallisticStart();
  const double z0 = x0(2), vz = x0(5), h = 1.005, h2 = 0.98;
  const double disc = std::sqrt(vz * vz - 2.0 * kG * (h - z0));
  const double t_up = (vz - disc) / kG, t_down = (vz + disc) / kG;
  const double t_down2 = (vz + std::sqrt(vz * vz - 2.0 * kG * (h2 - z0))) / kG;
  auto level = [](double c) { return [c](double, const ConstVectorRef& x) { return x(2) - c; }; };
  const std::vector<Event> events = {
      {"level_any", level(h), EventDirection::kBoth, false},
      {"level2_down", level(h2), EventDirection::kFalling, false},
      {"level2_up", level(h2), EventDirection::kRising, false},
  };
  const std::vector<double> times = Linspace(0.01, 0.3, 30);
  const IntegrationResult r = Integrate(Ballistic, 0.0, x0, times, Tight(GetParam()), events);
  ASSERT_EQ(r.status, IntegrationStatus::kOk) << r.message;
  // Every output time is delivered, before, between and after the roots.
  ASSERT_EQ(r.t.size(), times.size());
  for (size_t i = 0; i < times.size(); ++i) {
    EXPECT_EQ(r.t[i], times[i]);
    EXPECT_LE((r.x[i] - BallisticExact(x0, times[i])).cwiseAbs().maxCoeff(), 1e-9) << times[i];
  }
  ASSERT_EQ(r.roots.size(), 3u);
  EXPECT_EQ(r.roots[0].event, 0);
  EXPECT_EQ(r.roots[0].direction, +1);
  EXPECT_NEAR(r.roots[0].t, t_up, 1e-8);
  EXPECT_EQ(r.roots[1].event, 0);
  EXPECT_EQ(r.roots[1].direction, -1);
  EXPECT_NEAR(r.roots[1].t, t_down, 1e-8);
  EXPECT_EQ(r.roots[2].event, 1);
  EXPECT_EQ(r.roots[2].direction, -1);
  EXPECT_NEAR(r.roots[2].t, t_down2, 1e-8);
  EXPECT_NEAR(r.roots[2].x(2), h2, 1e-8);
  EXPECT_EQ(r.stats.root_hits, 3);
}

TEST_P(AllMethods, NanRightHandSideIsAStatusNotACrash) {
  const RhsFunction nan_after = [](double t, const ConstVectorRef& x, VectorRef xdot) {
    Ballistic(t, x, xdot);
    if (t > 0.3) xdot(4) = std::nan("");
  };
  // A step cap so that every method has accepted steps past 0.2 before it probes t > 0.3
  // (without it, a first trial step can jump straight into the NaN region).
  IntegratorOptions o = Tight(GetParam());
  o.max_step = 0.02;
  ::testing::internal::CaptureStderr();
  const IntegrationResult r = Integrate(nan_after, 0.0, BallisticStart(), Linspace(0.1, 1.0, 10), o);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");  // the handler captured everything
  EXPECT_EQ(r.status, IntegrationStatus::kRhsFailure);
  EXPECT_NE(r.message.find("xdot[4]"), std::string::npos) << r.message;
  // t_final and x_final describe the last accepted step (before the NaN region).
  EXPECT_LE(r.t_final, 0.3 + 1e-12);
  EXPECT_GT(r.t_final, 0.0);
  ASSERT_TRUE(r.x_final.allFinite());
  EXPECT_LE((r.x_final - BallisticExact(BallisticStart(), r.t_final)).cwiseAbs().maxCoeff(), 1e-9);
  // The outputs before the failure are kept (0.3 itself needs a step beyond it, which fails).
  EXPECT_GE(r.t_final, 0.3 - 0.02 - 1e-12);
  ASSERT_EQ(r.t.size(), 2u);
  for (size_t i = 0; i < r.t.size(); ++i) {
    EXPECT_LE(r.t[i], r.t_final);
    EXPECT_NEAR((r.x[i] - BallisticExact(BallisticStart(), r.t[i])).cwiseAbs().maxCoeff(), 0.0, 1e-9);
  }
}

TEST_P(AllMethods, NanAtTheFirstEvaluationAndThrowingRhsAreStatuses) {
  const RhsFunction always_nan = [](double, const ConstVectorRef&, VectorRef xdot) {
    xdot.setConstant(std::numeric_limits<double>::quiet_NaN());
  };
  const IntegrationResult a = Integrate(always_nan, 0.0, BallisticStart(), {1.0}, Tight(GetParam()));
  EXPECT_EQ(a.status, IntegrationStatus::kRhsFailure) << a.message;
  EXPECT_EQ(a.t_final, 0.0);

  const RhsFunction throws = [](double t, const ConstVectorRef& x, VectorRef xdot) {
    if (t > 0.5) throw std::runtime_error("model left its domain");
    Ballistic(t, x, xdot);
  };
  const IntegrationResult b = Integrate(throws, 0.0, BallisticStart(), {1.0}, Tight(GetParam()));
  EXPECT_EQ(b.status, IntegrationStatus::kRhsFailure);
  EXPECT_NE(b.message.find("model left its domain"), std::string::npos) << b.message;
}

TEST_P(AllMethods, NonFiniteEventIsAnEventFailure) {
  const Event bad{"bad", [](double t, const ConstVectorRef&) { return t > 0.2 ? std::nan("") : 1.0; },
                  EventDirection::kBoth, true};
  const IntegrationResult r =
      Integrate(Ballistic, 0.0, BallisticStart(), {1.0}, Tight(GetParam()), {bad});
  EXPECT_EQ(r.status, IntegrationStatus::kEventFailure) << r.message;
  EXPECT_NE(r.message.find("'bad'"), std::string::npos) << r.message;
}

TEST_P(AllMethods, StepLimitGivesTooMuchWork) {
  IntegratorOptions o = Tight(GetParam());
  o.max_steps = 10;
  o.max_step = 1e-3;
  ::testing::internal::CaptureStderr();
  const IntegrationResult r = Integrate(Ballistic, 0.0, BallisticStart(), Linspace(0.002, 1.0, 50), o);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  EXPECT_EQ(r.status, IntegrationStatus::kTooMuchWork) << r.message;
  EXPECT_LE(r.stats.steps, 10);
  EXPECT_LT(r.t_final, 0.02);
}

TEST_P(AllMethods, RestartingTheSameIntegratorIsDeterministic) {
  Integrator integrator(6, Tight(GetParam()));
  const std::vector<double> times = Linspace(0.1, 1.0, 10);
  const IntegrationResult a = integrator.Integrate(Ballistic, 0.0, BallisticStart(), times);
  // A different problem in between must not leak state into the next call.
  const IntegrationResult other = integrator.Integrate(Ballistic, 3.0, BallisticExact(BallisticStart(), 3.0), {3.5});
  ASSERT_EQ(other.status, IntegrationStatus::kOk) << other.message;
  const IntegrationResult b = integrator.Integrate(Ballistic, 0.0, BallisticStart(), times);
  ASSERT_EQ(a.status, IntegrationStatus::kOk);
  ASSERT_EQ(b.status, IntegrationStatus::kOk);
  for (size_t i = 0; i < times.size(); ++i) EXPECT_EQ(a.x[i], b.x[i]);
  EXPECT_EQ(a.stats.steps, b.stats.steps);
  EXPECT_EQ(a.stats.rhs_evals, b.stats.rhs_evals);
}

INSTANTIATE_TEST_SUITE_P(Methods, AllMethods,
                         ::testing::Values(Method::kCvodeBdf, Method::kCvodeAdams, Method::kArkodeErk),
                         [](const auto& info) {
                           std::string s(ToString(info.param));
                           for (char& c : s) c = c == '-' ? '_' : c;
                           return s;
                         });

TEST(Integrator, InvalidInputIsReportedNotThrownByTheFreeFunction) {
  IntegratorOptions o;
  o.rtol = -1.0;
  const IntegrationResult r = Integrate(Ballistic, 0.0, BallisticStart(), {1.0}, o);
  EXPECT_EQ(r.status, IntegrationStatus::kInvalidInput);
  EXPECT_NE(r.message.find("rtol"), std::string::npos) << r.message;
  EXPECT_THROW(Integrator(6, o), common::ConfigError);

  IntegratorOptions bad_table;
  bad_table.method = Method::kArkodeErk;
  bad_table.erk_table = "ARKODE_NO_SUCH_TABLE";
  ::testing::internal::CaptureStderr();
  EXPECT_NE(bad_table.Validate(6).find("erk_table"), std::string::npos);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  IntegratorOptions bad_atol;
  bad_atol.atol_vector = Eigen::VectorXd::Ones(3);
  EXPECT_NE(bad_atol.Validate(6).find("atol_vector"), std::string::npos);

  Integrator integrator(6, IntegratorOptions{});
  const Eigen::VectorXd x0 = BallisticStart();
  EXPECT_EQ(integrator.Integrate(Ballistic, 0.0, x0, {}).status, IntegrationStatus::kInvalidInput);
  EXPECT_EQ(integrator.Integrate(Ballistic, 0.0, x0, {0.5, 0.5}).status, IntegrationStatus::kInvalidInput);
  EXPECT_EQ(integrator.Integrate(Ballistic, 0.0, x0, {-0.1}).status, IntegrationStatus::kInvalidInput);
  EXPECT_EQ(integrator.Integrate(Ballistic, 0.0, Eigen::VectorXd::Zero(5), {1.0}).status,
            IntegrationStatus::kInvalidInput);
  Eigen::VectorXd x_nan = x0;
  x_nan(1) = std::nan("");
  EXPECT_EQ(integrator.Integrate(Ballistic, 0.0, x_nan, {1.0}).status, IntegrationStatus::kInvalidInput);
  // An output time equal to t0 returns x0 itself.
  const IntegrationResult r0 = integrator.Integrate(Ballistic, 0.0, x0, {0.0, 0.5});
  ASSERT_EQ(r0.status, IntegrationStatus::kOk) << r0.message;
  EXPECT_EQ(r0.x[0], x0);
}

TEST(Integrator, EveryEnumValueHasOneSpelling) {
  landkit::testing::ExpectCompleteSpellings(kMethodNames,
                                   {Method::kCvodeBdf, Method::kCvodeAdams, Method::kArkodeErk});
  using S = IntegrationStatus;
  landkit::testing::ExpectCompleteSpellings(
      kIntegrationStatusNames,
      {S::kOk, S::kRootFound, S::kRhsFailure, S::kEventFailure, S::kTooMuchWork,
       S::kTooMuchAccuracy, S::kErrorTestFailure, S::kConvergenceFailure, S::kInvalidInput,
       S::kSolverFailure});
  landkit::testing::ExpectCompleteSpellings(
      kFixedStepMethodNames,
      {FixedStepMethod::kForwardEuler, FixedStepMethod::kExplicitMidpoint, FixedStepMethod::kRk4});
}

TEST(Integrator, MethodNamesRoundTrip) {
  for (Method m : {Method::kCvodeBdf, Method::kCvodeAdams, Method::kArkodeErk}) {
    EXPECT_EQ(MethodFromString(ToString(m)), m);
  }
  EXPECT_EQ(ToString(Method::kCvodeBdf), "cvode_bdf");
  EXPECT_FALSE(MethodFromString("rk45").has_value());
  // The hyphenated spellings of earlier versions still work (with a deprecation warning).
  EXPECT_EQ(MethodFromString("cvode-adams"), Method::kCvodeAdams);
  EXPECT_EQ(ParseMethod("arkode-erk", "--method"), Method::kArkodeErk);
  EXPECT_THROW(ParseMethod("rk45", "--method"), common::ConfigError);
}

TEST(Integrator, FixedStepMethodNames) {
  for (const auto& s : kFixedStepMethodNames) {
    EXPECT_EQ(ToString(s.value), s.name);
    EXPECT_EQ(ParseFixedStepMethod(s.name, "method"), s.value);
  }
  EXPECT_EQ(ParseFixedStepMethod("forward-euler", "method"), FixedStepMethod::kForwardEuler);
}

TEST(Integrator, ErkTablesByOrderAndByName) {
  // y' = y on [0, 1]: every table must reach e within a modest multiple (1000) of its
  // tolerance; the low-order table needs a looser tolerance to stay within max_steps. A low
  // order table must take many more steps than a high order one at the same tolerance.
  const RhsFunction growth = [](double, const ConstVectorRef& x, VectorRef xdot) { xdot = x; };
  struct Case {
    std::string table;
    int order;
    double rtol;
  };
  long steps_order8 = 0, steps_heun = 0;
  for (const Case& c : {Case{"ARKODE_VERNER_8_5_6", 0, 1e-10}, Case{"ARKODE_HEUN_EULER_2_1_2", 0, 1e-7},
                        Case{"", 8, 1e-10}, Case{"", 8, 1e-7}}) {
    IntegratorOptions o = Tight(Method::kArkodeErk);
    o.rtol = c.rtol;
    o.atol = 0.0;
    o.erk_table = c.table;
    o.erk_order = c.order;
    const IntegrationResult r = Integrate(growth, 0.0, Eigen::VectorXd::Ones(1), {1.0}, o);
    ASSERT_EQ(r.status, IntegrationStatus::kOk) << c.table << ": " << r.message;
    EXPECT_NEAR(r.x_final(0), std::exp(1.0), 1e3 * c.rtol * std::exp(1.0)) << c.table << " order " << c.order;
    if (c.order == 8 && c.rtol == 1e-7) steps_order8 = r.stats.steps;
    if (c.table == "ARKODE_HEUN_EULER_2_1_2") steps_heun = r.stats.steps;
  }
  EXPECT_GT(steps_heun, 20 * steps_order8);
}

// Stiff scalar problem with a closed form (Prothero-Robinson type):
//   y' = -lambda (y - cos t) - sin t,  y = cos t + (y0 - 1) exp(-lambda t).
TEST(Integrator, StiffScalarProblemUnderBdfIsAccurateAndCheap) {
  const double lambda = 1e5;
  const RhsFunction f = [lambda](double t, const ConstVectorRef& x, VectorRef xdot) {
    xdot(0) = -lambda * (x(0) - std::cos(t)) - std::sin(t);
  };
  IntegratorOptions bdf;
  bdf.method = Method::kCvodeBdf;
  bdf.rtol = 1e-8;
  bdf.atol = 1e-10;
  const double t_end = 10.0;
  const IntegrationResult r = Integrate(f, 0.0, Eigen::VectorXd::Constant(1, 2.0), Linspace(1.0, t_end, 10), bdf);
  ASSERT_EQ(r.status, IntegrationStatus::kOk) << r.message;
  for (size_t i = 0; i < r.t.size(); ++i) EXPECT_NEAR(r.x[i](0), std::cos(r.t[i]), 1e-6);
  // BDF's step is set by accuracy, not stability: a few hundred steps. An explicit method is
  // stability-bound to h < ~3 / lambda, i.e. > 3e5 steps: with a 20,000-step budget it gives up.
  EXPECT_LT(r.stats.steps, 2000);
  IntegratorOptions erk = bdf;
  erk.method = Method::kArkodeErk;
  erk.max_steps = 20000;
  const IntegrationResult e = Integrate(f, 0.0, Eigen::VectorXd::Constant(1, 2.0), {t_end}, erk);
  EXPECT_EQ(e.status, IntegrationStatus::kTooMuchWork) << e.message;
}

// Robertson's chemical kinetics: the classic stiff test (rate constants 0.04, 1e4, 3e7).
void Robertson(double, const ConstVectorRef& y, VectorRef ydot) {
  ydot(0) = -0.04 * y(0) + 1e4 * y(1) * y(2);
  ydot(2) = 3e7 * y(1) * y(1);
  ydot(1) = -ydot(0) - ydot(2);
}

TEST(Integrator, RobertsonUnderBdfConservesMassAndAgreesWithAnalyticJacobian) {
  IntegratorOptions fd;
  fd.method = Method::kCvodeBdf;
  fd.rtol = 1e-8;
  fd.atol_vector = Eigen::Vector3d(1e-12, 1e-16, 1e-12);
  IntegratorOptions analytic = fd;
  analytic.jacobian = [](double, const ConstVectorRef& y, Eigen::Ref<Eigen::MatrixXd> j) {
    j << -0.04, 1e4 * y(2), 1e4 * y(1),  //
        0.04, -1e4 * y(2) - 6e7 * y(1), -1e4 * y(1),  //
        0.0, 6e7 * y(1), 0.0;
  };
  std::vector<double> times;
  for (double t = 0.4; t < 4.1e10; t *= 10.0) times.push_back(t);  // 0.4 .. 4e10 s
  const Eigen::VectorXd y0 = Eigen::Vector3d(1.0, 0.0, 0.0);
  const IntegrationResult a = Integrate(Robertson, 0.0, y0, times, fd);
  const IntegrationResult b = Integrate(Robertson, 0.0, y0, times, analytic);
  ASSERT_EQ(a.status, IntegrationStatus::kOk) << a.message;
  ASSERT_EQ(b.status, IntegrationStatus::kOk) << b.message;
  for (size_t i = 0; i < times.size(); ++i) {
    EXPECT_NEAR(a.x[i].sum(), 1.0, 1e-9) << "t = " << times[i];
    EXPECT_GE(a.x[i].minCoeff(), -1e-12);
    for (int c = 0; c < 3; ++c) {
      // Two runs that each meet the tolerances agree to a modest multiple of them.
      const double tol = 1e3 * (fd.rtol * std::abs(a.x[i](c)) + fd.atol_vector(c));
      EXPECT_LE(std::abs(a.x[i](c) - b.x[i](c)), tol) << "t = " << times[i] << " c " << c;
    }
  }
  // Slow reaction: y1 decays monotonically to ~0 over 4e10 s while y3 takes the mass.
  EXPECT_LT(a.x.back()(0), 1e-3);
  EXPECT_GT(a.x.back()(2), 0.999);
  EXPECT_GT(b.stats.jacobian_evals, 0);
  EXPECT_LT(b.stats.steps, 3000);
  // Difference-quotient Jacobians cost 3 extra f evaluations each (n = 3).
  EXPECT_GT(a.stats.rhs_evals, b.stats.rhs_evals);
}

// ---- fixed-step methods ----

// Least-squares slope of log(error) against log(h).
double ObservedOrder(const std::vector<double>& h, const std::vector<double>& err) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(h.size());
  for (size_t i = 0; i < h.size(); ++i) {
    const double lx = std::log(h[i]), ly = std::log(err[i]);
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

// Nonlinear but closed-form: the logistic equation y' = y (1 - y) with y(t) = 1 / (1 + c e^-t),
// coupled with a harmonic oscillator so the state is a vector.
void SmoothTest(double, const ConstVectorRef& x, VectorRef xdot) {
  xdot(0) = x(0) * (1.0 - x(0));
  xdot(1) = x(2);
  xdot(2) = -4.0 * x(1);
}
Eigen::VectorXd SmoothExact(double t) {
  const double c = 1.0 / 0.2 - 1.0;  // y(0) = 0.2
  return Eigen::Vector3d(1.0 / (1.0 + c * std::exp(-t)), std::cos(2.0 * t), -2.0 * std::sin(2.0 * t));
}

TEST(FixedStep, MeasuredOrdersMatchTheMethods) {
  const double t1 = 2.0;
  const Eigen::VectorXd x0 = SmoothExact(0.0);
  const Eigen::VectorXd exact = SmoothExact(t1);
  for (FixedStepMethod m : {FixedStepMethod::kForwardEuler, FixedStepMethod::kExplicitMidpoint,
                            FixedStepMethod::kRk4}) {
    std::vector<double> hs, errs;
    // RK4 from coarser steps so its error stays far above round-off.
    const int n0 = m == FixedStepMethod::kRk4 ? 10 : 100;
    for (int k = 0; k < 5; ++k) {
      const int steps = n0 << k;
      const FixedStepResult r = IntegrateFixedStep(SmoothTest, m, 0.0, x0, t1, steps);
      ASSERT_EQ(r.status, IntegrationStatus::kOk) << r.message;
      EXPECT_EQ(r.t_final, t1);
      const long evals_per_step = m == FixedStepMethod::kForwardEuler ? 1 : m == FixedStepMethod::kExplicitMidpoint ? 2 : 4;
      EXPECT_EQ(r.rhs_evals, steps * evals_per_step);
      hs.push_back(t1 / steps);
      errs.push_back((r.x_final - exact).norm());
    }
    const double order = ObservedOrder(hs, errs);
    const double tol = m == FixedStepMethod::kRk4 ? 0.2 : 0.1;
    EXPECT_NEAR(order, Order(m), tol) << ToString(m) << " errors " << errs.front() << " .. " << errs.back();
  }
}

TEST(FixedStep, NonFiniteAndBadInputAreStatuses) {
  const RhsFunction nan_after = [](double t, const ConstVectorRef& x, VectorRef xdot) {
    SmoothTest(t, x, xdot);
    if (t >= 0.5) xdot(1) = std::nan("");
  };
  const FixedStepResult r =
      IntegrateFixedStep(nan_after, FixedStepMethod::kRk4, 0.0, SmoothExact(0.0), 1.0, 100);
  EXPECT_EQ(r.status, IntegrationStatus::kRhsFailure);
  EXPECT_TRUE(r.x_final.allFinite());
  EXPECT_LT(r.t_final, 0.5);
  EXPECT_EQ(IntegrateFixedStep(SmoothTest, FixedStepMethod::kRk4, 1.0, SmoothExact(0.0), 1.0, 10).status,
            IntegrationStatus::kInvalidInput);
  EXPECT_EQ(IntegrateFixedStep(SmoothTest, FixedStepMethod::kRk4, 0.0, SmoothExact(0.0), 1.0, 0).status,
            IntegrationStatus::kInvalidInput);
}

TEST(Segments, PiecewiseConstantInputRestartsAtKnots) {
  // x' = u_k on segment k: exact solution is piecewise linear; a method that stepped across a
  // knot would smear the kink. Error control alone cannot see the jump, the restart must.
  const std::vector<double> knots = {0.0, 0.05, 0.07, 0.09, 0.3, 0.75};
  const std::vector<double> u = {3.0, -40.0, 7.0, 0.5, -2.0};
  const SegmentRhsFunction f = [&u](int k, double, const ConstVectorRef&, VectorRef xdot) {
    xdot(0) = u[k];
  };
  for (Method m : {Method::kCvodeBdf, Method::kCvodeAdams, Method::kArkodeErk}) {
    Integrator integrator(1, Tight(m));
    const IntegrationResult r = IntegrateSegments(integrator, f, knots, Eigen::VectorXd::Zero(1), 3);
    ASSERT_EQ(r.status, IntegrationStatus::kOk) << r.message;
    ASSERT_EQ(r.t.size(), 1 + 3 * (knots.size() - 1));
    double exact = 0.0;
    for (size_t k = 0; k + 1 < knots.size(); ++k) {
      exact += u[k] * (knots[k + 1] - knots[k]);
      EXPECT_EQ(r.t[3 * (k + 1)], knots[k + 1]);
      EXPECT_NEAR(r.x[3 * (k + 1)](0), exact, 1e-12) << ToString(m) << " knot " << k + 1;
    }
    EXPECT_GT(r.stats.steps, 0);
  }
}

}  // namespace
}  // namespace landkit::integrate

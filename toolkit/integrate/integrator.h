// Initial-value-problem integrators over any right-hand side x' = f(t, x): SUNDIALS CVODE (BDF
// or Adams) and ARKODE explicit Runge-Kutta (ERKStep) behind one small interface, plus
// fixed-step forward Euler / explicit midpoint / RK4 for discretization-order studies.
//
// Guarantees (whatever the method):
// - SUNDIALS headers appear only in integrator.cc; every SUNDIALS object (context, vectors,
//   matrix, linear and nonlinear solvers, integrator memory) is owned by RAII inside
//   Integrator and freed in its destructor.
// - Failures are values: Integrate() returns an IntegrationStatus plus a message and never
//   throws, aborts or prints. SUNDIALS messages are captured by an installed error handler
//   (none reach stderr); a right-hand side that returns a non-finite value or throws stops the
//   integration with kRhsFailure (non-finite root functions: kEventFailure).
// - Integration runs forward in time only; results are dense output at the requested times
//   (interpolated by the integrator, no step is forced onto an output time except the last,
//   which is a hard stop time: the integrator never evaluates f beyond it).
// - Time in s, state in whatever units the caller's f uses. Allocation happens in the
//   constructor and for the result vectors; the per-call restart reuses the SUNDIALS memory
//   (root-finding memory is reallocated when the number of events changes).
// - One Integrator is not thread-safe; use one per thread (each owns its own SUNContext).
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "toolkit/common/enum_names.h"

namespace landkit::integrate {

using ConstVectorRef = Eigen::Ref<const Eigen::VectorXd>;
using VectorRef = Eigen::Ref<Eigen::VectorXd>;

// f(t, x) -> xdot. xdot is pre-sized to x.size(); the function must fill every entry. It may
// throw (caught, reported as kRhsFailure); non-finite entries in xdot are reported likewise.
// The first failure ends the call (no retry with a smaller step): the result then holds the
// last accepted step, which can lie before the failure point because trial steps probe ahead.
using RhsFunction = std::function<void(double t, const ConstVectorRef& x, VectorRef xdot)>;

// Optional analytic Jacobian J = df/dx (n x n, column-major, pre-sized) for CVODE BDF's Newton
// iteration. Without it CVODE uses difference quotients (n extra f evaluations per setup).
using JacobianFunction =
    std::function<void(double t, const ConstVectorRef& x, Eigen::Ref<Eigen::MatrixXd> jac)>;

enum class Method {
  kCvodeBdf,    // variable-order (1..5) BDF, Newton + dense direct linear solver: stiff problems
  kCvodeAdams,  // variable-order (1..12) Adams-Moulton, fixed-point iteration: smooth nonstiff
  kArkodeErk,   // adaptive explicit Runge-Kutta (ERKStep), table/order chosen in the options
};

// Spellings (toolkit/common/enum_names.h); the hyphenated ones are the deprecated old forms.
inline constexpr common::EnumSpelling<Method> kMethodNames[] = {
    {Method::kCvodeBdf, "cvode_bdf", "cvode-bdf"},
    {Method::kCvodeAdams, "cvode_adams", "cvode-adams"},
    {Method::kArkodeErk, "arkode_erk", "arkode-erk"},
};
std::string_view ToString(Method method);  // "cvode_bdf", "cvode_adams", "arkode_erk"
// The method spelled `name` (old hyphenated spellings with a deprecation warning); nullopt if
// none. `what` names the option in the warning.
std::optional<Method> MethodFromString(std::string_view name, std::string_view what = "method");
// As MethodFromString; throws common::ConfigError("<what>: 'x' is not one of ...") if none.
Method ParseMethod(std::string_view name, std::string_view what);
std::string MethodNameList();  // "cvode_bdf, cvode_adams, arkode_erk"

struct IntegratorOptions {
  Method method = Method::kCvodeBdf;
  double rtol = 1e-8;  // relative tolerance (> 0)
  double atol = 1e-10; // scalar absolute tolerance (>= 0), used when atol_vector is empty
  // Per-component absolute tolerances (size n, entries >= 0); overrides atol when non-empty.
  Eigen::VectorXd atol_vector;
  double max_step = 0.0;      // largest internal step, s; 0 = no limit
  double initial_step = 0.0;  // first step, s; 0 = let the integrator estimate it
  // Cap on internal steps over one Integrate() call (all output intervals together).
  long max_steps = 100000;
  // CVODE only: maximum method order; 0 = the default (5 for BDF, 12 for Adams).
  int cvode_max_order = 0;
  // ARKODE ERK only: a built-in Butcher table by its SUNDIALS name (e.g.
  // "ARKODE_DORMAND_PRINCE_7_4_5", "ARKODE_VERNER_8_5_6"); empty = the default table of
  // erk_order. erk_order 0 = ARKODE's default (order 4); allowed 2, 3, 4, 5, 6, 8.
  std::string erk_table = "ARKODE_DORMAND_PRINCE_7_4_5";
  int erk_order = 0;
  // CVODE BDF only: analytic Jacobian (optional).
  JacobianFunction jacobian;

  // Empty string when the options are usable for a state of size n, else a sentence naming
  // the offending option and the allowed range.
  std::string Validate(int n) const;
};

enum class EventDirection {
  kBoth,     // report roots where g changes sign either way
  kRising,   // only where g goes from negative to positive
  kFalling,  // only where g goes from positive to negative
};

// A root function g(t, x); the integrator locates t* with g(t*, x(t*)) = 0 to within about
// 100 machine epsilons of |t| (SUNDIALS' root-finding tolerance), so root times are reported
// precisely, not at the step end.
struct Event {
  std::string name;
  std::function<double(double t, const ConstVectorRef& x)> g;
  EventDirection direction = EventDirection::kBoth;
  // Stop the integration at the first root; else record it, restart the method at the root
  // (fresh step history, see integrator.cc for why) and continue.
  bool terminal = true;
};

struct RootHit {
  double t = 0.0;
  int event = 0;      // index into the events passed to Integrate
  int direction = 0;  // +1 g rising, -1 g falling
  Eigen::VectorXd x;  // state at t (dense output)
};

enum class IntegrationStatus {
  kOk,                  // reached the last requested output time
  kRootFound,           // stopped at a terminal event (see roots.back())
  kRhsFailure,          // f threw or returned non-finite values, or SUNDIALS rejected f
  kEventFailure,        // a root function threw or returned a non-finite value
  kTooMuchWork,         // max_steps reached before the last output time
  kTooMuchAccuracy,     // tolerances below what double precision can deliver
  kErrorTestFailure,    // repeated local-error test failures (step size underflow)
  kConvergenceFailure,  // repeated nonlinear (Newton / fixed-point) convergence failures
  kInvalidInput,        // bad options, state, times; nothing was integrated
  kSolverFailure,       // any other SUNDIALS failure (linear solver, memory, ...)
};

inline constexpr common::EnumSpelling<IntegrationStatus> kIntegrationStatusNames[] = {
    {IntegrationStatus::kOk, "ok"},
    {IntegrationStatus::kRootFound, "root_found"},
    {IntegrationStatus::kRhsFailure, "rhs_failure"},
    {IntegrationStatus::kEventFailure, "event_failure"},
    {IntegrationStatus::kTooMuchWork, "too_much_work"},
    {IntegrationStatus::kTooMuchAccuracy, "too_much_accuracy"},
    {IntegrationStatus::kErrorTestFailure, "error_test_failure"},
    {IntegrationStatus::kConvergenceFailure, "convergence_failure"},
    {IntegrationStatus::kInvalidInput, "invalid_input"},
    {IntegrationStatus::kSolverFailure, "solver_failure"},
};
std::string_view ToString(IntegrationStatus status);

struct IntegrationStats {
  long steps = 0;                           // accepted internal steps
  long rhs_evals = 0;                       // all f evaluations (incl. difference Jacobians)
  long jacobian_evals = 0;                  // CVODE BDF Jacobian evaluations
  long error_test_failures = 0;
  long nonlinear_convergence_failures = 0;  // CVODE only
  long root_function_evals = 0;             // evaluations of the event vector
  long root_hits = 0;                       // roots reported (terminal or not)
  double last_step = 0.0;                   // size of the last internal step, s

  // Adds counts (for multi-segment integrations); last_step is overwritten.
  void Accumulate(const IntegrationStats& other);
};

struct IntegrationResult {
  IntegrationStatus status = IntegrationStatus::kInvalidInput;
  std::string message;  // empty on kOk; otherwise what failed, with SUNDIALS' own message
  std::vector<std::string> warnings;  // SUNDIALS warnings captured during the call
  // Dense output: the requested output times reached, in order, and the states there.
  std::vector<double> t;
  std::vector<Eigen::VectorXd> x;
  std::vector<RootHit> roots;  // every root reported, in time order
  double t_final = 0.0;        // where integration ended (last output time, root, or failure)
  Eigen::VectorXd x_final;     // state at t_final (the last good state on failure)
  IntegrationStats stats;

  // kOk or kRootFound.
  bool Succeeded() const {
    return status == IntegrationStatus::kOk || status == IntegrationStatus::kRootFound;
  }
};

// A reusable integrator for states of a fixed size n. The constructor allocates every SUNDIALS
// object once; each Integrate() call restarts the method from (t0, x0) (fresh step-size and
// order history), which makes it cheap to integrate many short segments.
class Integrator {
 public:
  // Throws common::ConfigError if n < 1 or options.Validate(n) fails (the options carry user
  // input such as tolerances), common::InternalError if SUNDIALS cannot allocate or set up
  // (setup-time errors; run-time failures are statuses).
  Integrator(int n, IntegratorOptions options);
  ~Integrator();
  Integrator(const Integrator&) = delete;
  Integrator& operator=(const Integrator&) = delete;
  Integrator(Integrator&&) noexcept;
  Integrator& operator=(Integrator&&) noexcept;

  int StateSize() const;
  const IntegratorOptions& Options() const;

  // Integrates x' = f(t, x) from (t0, x0) and returns x at each output time. output_times must
  // be non-empty, finite, strictly increasing and >= t0 (a time equal to t0 returns x0); the
  // last one is the stop time. Events are checked throughout (not at t0 itself).
  IntegrationResult Integrate(const RhsFunction& f, double t0, const Eigen::VectorXd& x0,
                              const std::vector<double>& output_times,
                              const std::vector<Event>& events = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One-shot convenience: builds an Integrator and integrates. Invalid options give
// kInvalidInput (no exception).
IntegrationResult Integrate(const RhsFunction& f, double t0, const Eigen::VectorXd& x0,
                            const std::vector<double>& output_times,
                            const IntegratorOptions& options,
                            const std::vector<Event>& events = {});

// f on segment k of a piecewise-defined right-hand side (k = 0 .. knots.size() - 2).
using SegmentRhsFunction =
    std::function<void(int segment, double t, const ConstVectorRef& x, VectorRef xdot)>;

// Integrates across segments [knots[k], knots[k+1]] whose right-hand side may jump at the
// knots (piecewise-constant inputs): the method is restarted at every knot, so no step
// straddles a discontinuity and the error control sees only smooth pieces. The result holds
// x at knots[0] and then samples_per_segment equally spaced outputs per segment (the last one
// is the knot), i.e. x at knot k is result.x[k * samples_per_segment]. Statistics are summed
// over segments. Stops at the first failure or terminal event (t_final says where).
IntegrationResult IntegrateSegments(Integrator& integrator, const SegmentRhsFunction& f,
                                    const std::vector<double>& knots, const Eigen::VectorXd& x0,
                                    int samples_per_segment = 1,
                                    const std::vector<Event>& events = {});

// ---- Fixed-step explicit methods (no SUNDIALS) ----

enum class FixedStepMethod {
  kForwardEuler,      // order 1, 1 f evaluation per step: the NLP's forward_euler transcription
  kExplicitMidpoint,  // order 2, 2 evaluations per step
  kRk4,               // classical Runge-Kutta, order 4, 4 evaluations per step
};

inline constexpr common::EnumSpelling<FixedStepMethod> kFixedStepMethodNames[] = {
    {FixedStepMethod::kForwardEuler, "forward_euler", "forward-euler"},
    {FixedStepMethod::kExplicitMidpoint, "explicit_midpoint", "explicit-midpoint"},
    {FixedStepMethod::kRk4, "rk4"},
};
std::string_view ToString(FixedStepMethod method);  // "forward_euler", "explicit_midpoint", "rk4"
FixedStepMethod ParseFixedStepMethod(std::string_view name, std::string_view what);
int Order(FixedStepMethod method);

struct FixedStepResult {
  IntegrationStatus status = IntegrationStatus::kOk;  // kOk, kRhsFailure or kInvalidInput
  std::string message;
  double t_final = 0.0;
  Eigen::VectorXd x_final;  // last good state on failure
  long rhs_evals = 0;
};

// num_steps equal steps h = (t1 - t0) / num_steps from x0 at t0 to t1 (> t0). Allocates only
// its few work vectors. Never throws.
FixedStepResult IntegrateFixedStep(const RhsFunction& f, FixedStepMethod method, double t0,
                                   const Eigen::VectorXd& x0, double t1, int num_steps);

}  // namespace landkit::integrate

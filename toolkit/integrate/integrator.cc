// SUNDIALS-backed implementation of integrator.h. The only file of landkit that includes
// SUNDIALS headers (heavy dependencies stay inside one .cc each).
#include "toolkit/integrate/integrator.h"

#include <cmath>
#include <exception>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include "toolkit/common/error.h"

namespace landkit::integrate {

namespace {

std::string FormatDouble(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

// ---- RAII holders. Each frees its object exactly once; nullptr is a valid empty state. ----

// The deleter of a SUNDIALS handle type H: calls its free function F.
template <typename H, auto F>
struct Deleter {
  void operator()(H handle) const { F(handle); }
};
template <typename H, auto F>
using Owned = std::unique_ptr<std::remove_pointer_t<H>, Deleter<H, F>>;

void FreeContext(SUNContext ctx) { SUNContext_Free(&ctx); }  // takes the handle's address

using ContextPtr = Owned<SUNContext, &FreeContext>;
using VectorPtr = Owned<N_Vector, &N_VDestroy>;
using MatrixPtr = Owned<SUNMatrix, &SUNMatDestroy>;
using LinearSolverPtr = Owned<SUNLinearSolver, &SUNLinSolFree>;
using NonlinearSolverPtr = Owned<SUNNonlinearSolver, &SUNNonlinSolFree>;

// CVODE or ERKStep memory: freed with the function of the module that created it.
class SolverMemory {
 public:
  SolverMemory() = default;
  SolverMemory(void* mem, bool is_cvode) : mem_(mem), is_cvode_(is_cvode) {}
  SolverMemory(const SolverMemory&) = delete;
  SolverMemory& operator=(const SolverMemory&) = delete;
  ~SolverMemory() { Free(); }
  void* get() const { return mem_; }
  void Reset(void* mem, bool is_cvode) {
    Free();
    mem_ = mem;
    is_cvode_ = is_cvode;
  }

 private:
  void Free() {
    if (mem_ == nullptr) return;
    if (is_cvode_) {
      CVodeFree(&mem_);  // sets mem_ to NULL
    } else {
      ERKStepFree(&mem_);
    }
  }
  void* mem_ = nullptr;
  bool is_cvode_ = true;
};

bool IsCvode(Method m) { return m == Method::kCvodeBdf || m == Method::kCvodeAdams; }

// ARKODE's built-in explicit tables by name. Looked up here rather than with
// ARKodeButcherTable_LoadERKByName, which prints to stderr for an unknown name.
#define LANDKIT_ERK_TABLE(id) {#id, id}
constexpr std::pair<std::string_view, ARKODE_ERKTableID> kErkTables[] = {
    LANDKIT_ERK_TABLE(ARKODE_HEUN_EULER_2_1_2),      LANDKIT_ERK_TABLE(ARKODE_BOGACKI_SHAMPINE_4_2_3),
    LANDKIT_ERK_TABLE(ARKODE_ARK324L2SA_ERK_4_2_3),  LANDKIT_ERK_TABLE(ARKODE_ZONNEVELD_5_3_4),
    LANDKIT_ERK_TABLE(ARKODE_ARK436L2SA_ERK_6_3_4),  LANDKIT_ERK_TABLE(ARKODE_SAYFY_ABURUB_6_3_4),
    LANDKIT_ERK_TABLE(ARKODE_CASH_KARP_6_4_5),       LANDKIT_ERK_TABLE(ARKODE_FEHLBERG_6_4_5),
    LANDKIT_ERK_TABLE(ARKODE_DORMAND_PRINCE_7_4_5),  LANDKIT_ERK_TABLE(ARKODE_ARK548L2SA_ERK_8_4_5),
    LANDKIT_ERK_TABLE(ARKODE_VERNER_8_5_6),          LANDKIT_ERK_TABLE(ARKODE_FEHLBERG_13_7_8),
    LANDKIT_ERK_TABLE(ARKODE_KNOTH_WOLKE_3_3),       LANDKIT_ERK_TABLE(ARKODE_ARK437L2SA_ERK_7_3_4),
    LANDKIT_ERK_TABLE(ARKODE_ARK548L2SAb_ERK_8_4_5),
};
#undef LANDKIT_ERK_TABLE

std::optional<ARKODE_ERKTableID> ErkTableFromName(std::string_view name) {
  for (const auto& [table_name, id] : kErkTables) {
    if (table_name == name) return id;
  }
  return std::nullopt;
}

// What the C callbacks see through user_data: the current call's functions and where to leave
// failure messages (C callbacks must not throw).
struct CallbackState {
  int n = 0;
  const JacobianFunction* jacobian = nullptr;
  const RhsFunction* rhs = nullptr;
  const std::vector<Event>* events = nullptr;
  std::optional<IntegrationStatus> callback_status;  // set when a callback failed
  std::string callback_error;
  std::string sundials_error;  // last error message from the error handler
  std::vector<std::string> warnings;
};

}  // namespace

// ---- names ----

std::string_view ToString(Method method) { return common::EnumName(kMethodNames, method); }

std::optional<Method> MethodFromString(std::string_view name, std::string_view what) {
  return common::FindEnum(kMethodNames, name, what);
}

Method ParseMethod(std::string_view name, std::string_view what) {
  return common::ParseEnum(kMethodNames, name, what);
}

std::string MethodNameList() { return common::EnumNameList(kMethodNames); }

std::string_view ToString(IntegrationStatus status) {
  return common::EnumName(kIntegrationStatusNames, status);
}

std::string_view ToString(FixedStepMethod method) {
  return common::EnumName(kFixedStepMethodNames, method);
}

FixedStepMethod ParseFixedStepMethod(std::string_view name, std::string_view what) {
  return common::ParseEnum(kFixedStepMethodNames, name, what);
}

int Order(FixedStepMethod method) {
  switch (method) {
    case FixedStepMethod::kForwardEuler: return 1;
    case FixedStepMethod::kExplicitMidpoint: return 2;
    case FixedStepMethod::kRk4: return 4;
  }
  return 0;
}

void IntegrationStats::Accumulate(const IntegrationStats& o) {
  steps += o.steps;
  rhs_evals += o.rhs_evals;
  jacobian_evals += o.jacobian_evals;
  error_test_failures += o.error_test_failures;
  nonlinear_convergence_failures += o.nonlinear_convergence_failures;
  root_function_evals += o.root_function_evals;
  root_hits += o.root_hits;
  last_step = o.last_step;
}

std::string IntegratorOptions::Validate(int n) const {
  if (n < 1) return "state size must be >= 1 (got " + std::to_string(n) + ")";
  if (!(std::isfinite(rtol) && rtol > 0.0)) return "rtol must be finite and > 0 (got " + FormatDouble(rtol) + ")";
  if (atol_vector.size() == 0) {
    if (!(std::isfinite(atol) && atol >= 0.0)) return "atol must be finite and >= 0 (got " + FormatDouble(atol) + ")";
  } else {
    if (atol_vector.size() != n) {
      return "atol_vector must have the state size " + std::to_string(n) + " (got " +
             std::to_string(atol_vector.size()) + ")";
    }
    for (Eigen::Index i = 0; i < atol_vector.size(); ++i) {
      if (!(std::isfinite(atol_vector(i)) && atol_vector(i) >= 0.0)) {
        return "atol_vector[" + std::to_string(i) + "] must be finite and >= 0 (got " +
               FormatDouble(atol_vector(i)) + ")";
      }
    }
  }
  if (!(std::isfinite(max_step) && max_step >= 0.0)) return "max_step must be finite and >= 0 (0 = no limit)";
  if (!(std::isfinite(initial_step) && initial_step >= 0.0)) return "initial_step must be finite and >= 0 (0 = estimated)";
  if (max_steps < 1) return "max_steps must be >= 1 (got " + std::to_string(max_steps) + ")";
  if (method == Method::kCvodeBdf && (cvode_max_order < 0 || cvode_max_order > 5)) {
    return "cvode_max_order must be in [0, 5] for BDF (0 = default 5)";
  }
  if (method == Method::kCvodeAdams && (cvode_max_order < 0 || cvode_max_order > 12)) {
    return "cvode_max_order must be in [0, 12] for Adams (0 = default 12)";
  }
  if (method == Method::kArkodeErk) {
    if (!erk_table.empty()) {
      if (!ErkTableFromName(erk_table)) {
        return "erk_table '" + erk_table + "' is not a built-in ARKODE ERK table (e.g. " +
               "ARKODE_DORMAND_PRINCE_7_4_5, ARKODE_VERNER_8_5_6, ARKODE_FEHLBERG_13_7_8)";
      }
    } else if (!(erk_order == 0 || erk_order == 2 || erk_order == 3 || erk_order == 4 ||
                 erk_order == 5 || erk_order == 6 || erk_order == 8)) {
      return "erk_order must be 0 (default), 2, 3, 4, 5, 6 or 8 (got " + std::to_string(erk_order) + ")";
    }
  }
  if (jacobian && method != Method::kCvodeBdf) return "jacobian is used only by cvode_bdf";
  return {};
}

// ---- Impl ----

namespace {

// A SUNDIALS setup call failed: out of memory, or this file calls SUNDIALS wrongly. Options
// were validated before (ConfigError), so it is never the user's input.
[[noreturn]] void SetupFailed(const std::string& what, const std::string& detail = "") {
  throw common::InternalError("integrator setup", what + " failed" + detail);
}

// `p` if it is not null (a SUNDIALS constructor succeeded), else SetupFailed(what).
template <typename T>
T* Require(T* p, const char* what) {
  if (p == nullptr) SetupFailed(what);
  return p;
}

}  // namespace

struct Integrator::Impl {
  int n = 0;
  IntegratorOptions options;
  // Declaration order = reverse destruction order: the integrator memory goes first, the
  // context last (every other object was created in it).
  ContextPtr context;
  VectorPtr y;
  VectorPtr y_dense;  // ERKStep dense-output buffer
  VectorPtr abstol;
  MatrixPtr jac_matrix;
  LinearSolverPtr linear_solver;
  NonlinearSolverPtr nonlinear_solver;
  SolverMemory mem;

  // Per-call state read by the C callbacks (user_data and eh_data point at it).
  CallbackState cb;
  std::vector<int> root_directions;
  std::vector<int> roots_found;
  Eigen::VectorXd last_good;  // ERKStep: state of the last accepted step

  bool cvode() const { return IsCvode(options.method); }
  void Setup();
  // A SUNDIALS setup call that returned an error flag.
  void Check(int flag, const char* what) const {
    if (flag < 0) {
      SetupFailed(what, " (flag " + std::to_string(flag) + ")" +
                            (cb.sundials_error.empty() ? "" : ": " + cb.sundials_error));
    }
  }
};

namespace {

CallbackState* State(void* user_data) { return static_cast<CallbackState*>(user_data); }

// SUNDIALS error handler: keeps messages as values instead of printing them.
void CaptureError(int error_code, const char* module, const char* function, char* msg,
                  void* eh_data) {
  try {
    auto* state = State(eh_data);
    std::string text = std::string(module ? module : "?") + "::" + (function ? function : "?") +
                       ": " + (msg ? msg : "");
    if (error_code == CV_WARNING) {  // CV_WARNING == ARK_WARNING == 99
      state->warnings.push_back(std::move(text));
    } else {
      state->sundials_error = std::move(text);
    }
  } catch (...) {
    // Out of memory while formatting a message: drop it rather than unwind into C.
  }
}

// Records a callback failure; it stays for the rest of the call (see RhsCallback). Returns the
// SUNDIALS "unrecoverable" code.
int Fail(CallbackState* state, IntegrationStatus status, std::string message) {
  state->callback_status = status;
  state->callback_error = std::move(message);
  return -1;
}

// Runs one user callback and turns an exception into a `failure` status instead of letting it
// unwind through SUNDIALS' C frames. `what()` names the callback in the message ("right-hand
// side", "event 'touchdown'"); it is only called on failure, so the hot path builds no string.
// Returns false if the callback threw.
template <typename What, typename Call>
bool CallUser(CallbackState* state, IntegrationStatus failure, double t, What&& what, Call&& call) {
  try {
    call();
    return true;
  } catch (const std::exception& e) {
    Fail(state, failure, what() + " threw at t = " + FormatDouble(t) + ": " + e.what());
  } catch (...) {
    Fail(state, failure, what() + " threw a non-std exception at t = " + FormatDouble(t));
  }
  return false;
}

int RhsCallback(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) {
  auto* state = State(user_data);
  // A failure is sticky for the rest of the call: some SUNDIALS paths (CVODE's fixed-point
  // iteration) treat a failed f as a convergence failure and retry with ever smaller steps,
  // which near a time-triggered failure ends in zero-length steps until max_steps.
  if (state->callback_status) return -1;
  const Eigen::Map<const Eigen::VectorXd> x(N_VGetArrayPointer(y), state->n);
  Eigen::Map<Eigen::VectorXd> xdot(N_VGetArrayPointer(ydot), state->n);
  if (!CallUser(state, IntegrationStatus::kRhsFailure, t, [] { return std::string("right-hand side"); },
                [&] { (*state->rhs)(t, x, xdot); }))
    return -1;
  for (int i = 0; i < state->n; ++i) {
    if (!std::isfinite(xdot(i))) {
      // Unrecoverable: a non-finite model value is not cured by a smaller step.
      return Fail(state, IntegrationStatus::kRhsFailure,
                  "right-hand side returned xdot[" + std::to_string(i) + "] = " +
                      FormatDouble(xdot(i)) + " at t = " + FormatDouble(t) +
                      (x.allFinite() ? "" : " (the state itself was non-finite)"));
    }
  }
  return 0;
}

int RootCallback(sunrealtype t, N_Vector y, sunrealtype* gout, void* user_data) {
  auto* state = State(user_data);
  const Eigen::Map<const Eigen::VectorXd> x(N_VGetArrayPointer(y), state->n);
  const std::vector<Event>& events = *state->events;
  for (size_t i = 0; i < events.size(); ++i) {
    const auto what = [&] { return "event '" + events[i].name + "'"; };
    double g = 0.0;
    if (!CallUser(state, IntegrationStatus::kEventFailure, t, what, [&] { g = events[i].g(t, x); }))
      return -1;
    if (!std::isfinite(g)) {
      return Fail(state, IntegrationStatus::kEventFailure,
                  what() + " returned " + FormatDouble(g) + " at t = " + FormatDouble(t));
    }
    gout[i] = g;
  }
  return 0;
}

int JacobianCallback(sunrealtype t, N_Vector y, N_Vector /*fy*/, SUNMatrix jac, void* user_data,
                     N_Vector, N_Vector, N_Vector) {
  auto* state = State(user_data);
  const Eigen::Map<const Eigen::VectorXd> x(N_VGetArrayPointer(y), state->n);
  // SUNDIALS dense matrices are column-major with leading dimension n, as Eigen's default.
  Eigen::Map<Eigen::MatrixXd> j(SUNDenseMatrix_Data(jac), state->n, state->n);
  if (!CallUser(state, IntegrationStatus::kRhsFailure, t, [] { return std::string("Jacobian"); },
                [&] { (*state->jacobian)(t, x, j); }))
    return -1;
  if (!j.allFinite()) {
    return Fail(state, IntegrationStatus::kRhsFailure,
                "Jacobian returned a non-finite entry at t = " + FormatDouble(t));
  }
  return 0;
}

IntegrationStatus StatusFromCvodeFlag(int flag) {
  switch (flag) {
    case CV_TOO_MUCH_WORK: return IntegrationStatus::kTooMuchWork;
    case CV_TOO_MUCH_ACC: return IntegrationStatus::kTooMuchAccuracy;
    case CV_ERR_FAILURE: return IntegrationStatus::kErrorTestFailure;
    case CV_CONV_FAILURE: return IntegrationStatus::kConvergenceFailure;
    case CV_RHSFUNC_FAIL:
    case CV_FIRST_RHSFUNC_ERR:
    case CV_REPTD_RHSFUNC_ERR:
    case CV_UNREC_RHSFUNC_ERR: return IntegrationStatus::kRhsFailure;
    case CV_RTFUNC_FAIL: return IntegrationStatus::kEventFailure;
    case CV_TOO_CLOSE:
    case CV_BAD_T: return IntegrationStatus::kInvalidInput;
    default: return IntegrationStatus::kSolverFailure;
  }
}

IntegrationStatus StatusFromArkodeFlag(int flag) {
  switch (flag) {
    case ARK_TOO_MUCH_WORK: return IntegrationStatus::kTooMuchWork;
    case ARK_TOO_MUCH_ACC: return IntegrationStatus::kTooMuchAccuracy;
    case ARK_ERR_FAILURE: return IntegrationStatus::kErrorTestFailure;
    case ARK_CONV_FAILURE: return IntegrationStatus::kConvergenceFailure;
    case ARK_RHSFUNC_FAIL:
    case ARK_FIRST_RHSFUNC_ERR:
    case ARK_REPTD_RHSFUNC_ERR:
    case ARK_UNREC_RHSFUNC_ERR: return IntegrationStatus::kRhsFailure;
    case ARK_RTFUNC_FAIL: return IntegrationStatus::kEventFailure;
    case ARK_TOO_CLOSE:
    case ARK_BAD_T: return IntegrationStatus::kInvalidInput;
    default: return IntegrationStatus::kSolverFailure;
  }
}

int SundialsDirection(EventDirection d) {
  switch (d) {
    case EventDirection::kBoth: return 0;
    case EventDirection::kRising: return 1;
    case EventDirection::kFalling: return -1;
  }
  return 0;
}

}  // namespace

void Integrator::Impl::Setup() {
  SUNContext raw_context = nullptr;
  if (SUNContext_Create(nullptr, &raw_context) != 0) SetupFailed("SUNContext_Create");
  context.reset(Require(raw_context, "SUNContext_Create"));
  SUNContext ctx = context.get();

  y.reset(Require(N_VNew_Serial(n, ctx), "N_VNew_Serial"));
  N_VConst(0.0, y.get());
  if (options.atol_vector.size() > 0) {
    abstol.reset(Require(N_VNew_Serial(n, ctx), "N_VNew_Serial"));
    Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(abstol.get()), n) = options.atol_vector;
  }

  if (cvode()) {
    const int lmm = options.method == Method::kCvodeBdf ? CV_BDF : CV_ADAMS;
    void* raw = Require(CVodeCreate(lmm, ctx), "CVodeCreate");
    mem.Reset(raw, true);
    void* m = mem.get();
    Check(CVodeSetErrHandlerFn(m, CaptureError, &cb), "CVodeSetErrHandlerFn");
    Check(CVodeInit(m, RhsCallback, 0.0, y.get()), "CVodeInit");
    Check(CVodeSetUserData(m, &cb), "CVodeSetUserData");
    if (abstol) {
      Check(CVodeSVtolerances(m, options.rtol, abstol.get()), "CVodeSVtolerances");
    } else {
      Check(CVodeSStolerances(m, options.rtol, options.atol), "CVodeSStolerances");
    }
    if (options.method == Method::kCvodeBdf) {
      jac_matrix.reset(Require(SUNDenseMatrix(n, n, ctx), "SUNDenseMatrix"));
      linear_solver.reset(Require(SUNLinSol_Dense(y.get(), jac_matrix.get(), ctx), "SUNLinSol_Dense"));
      Check(CVodeSetLinearSolver(m, linear_solver.get(), jac_matrix.get()), "CVodeSetLinearSolver");
      if (options.jacobian) Check(CVodeSetJacFn(m, JacobianCallback), "CVodeSetJacFn");
    } else {
      // Adams is for nonstiff problems: fixed-point (functional) iteration needs no Jacobian.
      nonlinear_solver.reset(Require(SUNNonlinSol_FixedPoint(y.get(), 0, ctx), "SUNNonlinSol_FixedPoint"));
      Check(CVodeSetNonlinearSolver(m, nonlinear_solver.get()), "CVodeSetNonlinearSolver");
    }
    if (options.cvode_max_order > 0) Check(CVodeSetMaxOrd(m, options.cvode_max_order), "CVodeSetMaxOrd");
    if (options.max_step > 0.0) Check(CVodeSetMaxStep(m, options.max_step), "CVodeSetMaxStep");
    if (options.initial_step > 0.0) Check(CVodeSetInitStep(m, options.initial_step), "CVodeSetInitStep");
  } else {
    y_dense.reset(Require(N_VNew_Serial(n, ctx), "N_VNew_Serial"));
    last_good.resize(n);
    void* raw = Require(ERKStepCreate(RhsCallback, 0.0, y.get(), ctx), "ERKStepCreate");
    mem.Reset(raw, false);
    void* m = mem.get();
    Check(ERKStepSetErrHandlerFn(m, CaptureError, &cb), "ERKStepSetErrHandlerFn");
    Check(ERKStepSetUserData(m, &cb), "ERKStepSetUserData");
    if (abstol) {
      Check(ERKStepSVtolerances(m, options.rtol, abstol.get()), "ERKStepSVtolerances");
    } else {
      Check(ERKStepSStolerances(m, options.rtol, options.atol), "ERKStepSStolerances");
    }
    if (!options.erk_table.empty()) {
      Check(ERKStepSetTableNum(m, *ErkTableFromName(options.erk_table)), "ERKStepSetTableNum");
    } else if (options.erk_order > 0) {
      Check(ERKStepSetOrder(m, options.erk_order), "ERKStepSetOrder");
    }
    if (options.max_step > 0.0) Check(ERKStepSetMaxStep(m, options.max_step), "ERKStepSetMaxStep");
    if (options.initial_step > 0.0) Check(ERKStepSetInitStep(m, options.initial_step), "ERKStepSetInitStep");
  }
}

Integrator::Integrator(int n, IntegratorOptions options) : impl_(std::make_unique<Impl>()) {
  const std::string problem = options.Validate(n);
  if (!problem.empty()) throw common::ConfigError("integrator options: " + problem);
  impl_->n = n;
  impl_->options = std::move(options);
  impl_->cb.n = n;
  impl_->cb.jacobian = impl_->options.jacobian ? &impl_->options.jacobian : nullptr;
  impl_->Setup();
}

Integrator::~Integrator() = default;
Integrator::Integrator(Integrator&&) noexcept = default;
Integrator& Integrator::operator=(Integrator&&) noexcept = default;

int Integrator::StateSize() const { return impl_->n; }
const IntegratorOptions& Integrator::Options() const { return impl_->options; }

IntegrationResult Integrator::Integrate(const RhsFunction& f, double t0, const Eigen::VectorXd& x0,
                                        const std::vector<double>& output_times,
                                        const std::vector<Event>& events) {
  Impl& im = *impl_;
  IntegrationResult result;
  result.t_final = t0;
  result.x_final = x0;
  auto invalid = [&result](std::string message) {
    result.status = IntegrationStatus::kInvalidInput;
    result.message = std::move(message);
    return result;
  };
  if (!f) return invalid("no right-hand side function");
  if (x0.size() != im.n) {
    return invalid("x0 has size " + std::to_string(x0.size()) + ", the integrator was built for " +
                   std::to_string(im.n));
  }
  if (!x0.allFinite()) return invalid("x0 has non-finite entries");
  if (!std::isfinite(t0)) return invalid("t0 is not finite");
  if (output_times.empty()) return invalid("no output times");
  for (size_t i = 0; i < output_times.size(); ++i) {
    const double ti = output_times[i];
    const double prev = i == 0 ? t0 : output_times[i - 1];
    if (!std::isfinite(ti) || ti < prev || (i > 0 && ti == prev)) {
      return invalid("output_times must be finite, >= t0 and strictly increasing (entry " +
                     std::to_string(i) + " = " + FormatDouble(ti) + ")");
    }
  }
  for (size_t i = 0; i < events.size(); ++i) {
    if (!events[i].g) return invalid("event " + std::to_string(i) + " has no function");
  }

  im.cb.rhs = &f;
  im.cb.events = &events;
  im.cb.callback_status.reset();
  im.cb.callback_error.clear();
  im.cb.sundials_error.clear();
  im.cb.warnings.clear();
  const int num_events = static_cast<int>(events.size());
  im.root_directions.resize(events.size());
  im.roots_found.assign(events.size(), 0);
  for (size_t i = 0; i < events.size(); ++i) im.root_directions[i] = SundialsDirection(events[i].direction);

  Eigen::Map<Eigen::VectorXd> y(N_VGetArrayPointer(im.y.get()), im.n);
  y = x0;
  void* m = im.mem.get();
  const bool cv = im.cvode();
  const double t_stop = output_times.back();

  auto fail_setup = [&](int flag, const char* what) {
    result.status = IntegrationStatus::kSolverFailure;
    result.message = std::string(what) + " failed (flag " + std::to_string(flag) + ")" +
                     (im.cb.sundials_error.empty() ? "" : ": " + im.cb.sundials_error);
    result.warnings = im.cb.warnings;
    return result;
  };
  result.t.reserve(output_times.size());
  result.x.reserve(output_times.size());
  result.status = IntegrationStatus::kOk;
  double t_reached = t0;
  size_t next = 0;

  // (Re)start the method at (t, y): used at t0 and after every non-terminal root. Restarting
  // after a root (instead of continuing) avoids SUNDIALS' "root found at and very near"
  // error, raised when g is exactly zero at the root and still zero in floating point a few
  // ulps later (an event with a large offset and a small slope); after a restart such a root
  // function is merely inactive until it moves away from zero.
  auto restart = [&](double t, const char** what) {
    int fl = 0;
    if (cv) {
      if ((fl = CVodeReInit(m, t, im.y.get())) < 0) return *what = "CVodeReInit", fl;
      if ((fl = CVodeRootInit(m, num_events, num_events > 0 ? RootCallback : nullptr)) < 0) {
        return *what = "CVodeRootInit", fl;
      }
      if (num_events > 0 && (fl = CVodeSetRootDirection(m, im.root_directions.data())) < 0) {
        return *what = "CVodeSetRootDirection", fl;
      }
      if ((fl = CVodeSetStopTime(m, t_stop)) < 0) return *what = "CVodeSetStopTime", fl;
    } else {
      if ((fl = ERKStepReInit(m, RhsCallback, t, im.y.get())) < 0) return *what = "ERKStepReInit", fl;
      if ((fl = ERKStepRootInit(m, num_events, num_events > 0 ? RootCallback : nullptr)) < 0) {
        return *what = "ERKStepRootInit", fl;
      }
      if (num_events > 0 && (fl = ERKStepSetRootDirection(m, im.root_directions.data())) < 0) {
        return *what = "ERKStepSetRootDirection", fl;
      }
      if ((fl = ERKStepSetStopTime(m, t_stop)) < 0) return *what = "ERKStepSetStopTime", fl;
    }
    return fl;
  };
  // Counters of the current run of the method (SUNDIALS resets them on a restart).
  auto module_stats = [&]() {
    IntegrationStats st;
    if (cv) {
      long nfe = 0, nfe_ls = 0, nje = 0;
      CVodeGetNumSteps(m, &st.steps);
      CVodeGetNumRhsEvals(m, &nfe);
      CVodeGetNumErrTestFails(m, &st.error_test_failures);
      CVodeGetNumNonlinSolvConvFails(m, &st.nonlinear_convergence_failures);
      if (num_events > 0) CVodeGetNumGEvals(m, &st.root_function_evals);
      if (im.options.method == Method::kCvodeBdf) {
        CVodeGetNumLinRhsEvals(m, &nfe_ls);
        CVodeGetNumJacEvals(m, &nje);
      }
      st.rhs_evals = nfe + nfe_ls;
      st.jacobian_evals = nje;
      if (st.steps > 0) CVodeGetLastStep(m, &st.last_step);
    } else {
      ERKStepGetNumSteps(m, &st.steps);
      ERKStepGetNumRhsEvals(m, &st.rhs_evals);
      ERKStepGetNumErrTestFails(m, &st.error_test_failures);
      if (num_events > 0) ERKStepGetNumGEvals(m, &st.root_function_evals);
      if (st.steps > 0) ERKStepGetLastStep(m, &st.last_step);
    }
    return st;
  };
  IntegrationStats before_restart;  // counters of earlier runs within this call
  auto num_steps = [&]() { return before_restart.steps + module_stats().steps; };
  const char* failed_call = "";
  int flag = restart(t0, &failed_call);
  if (flag < 0) return fail_setup(flag, failed_call);
  auto restart_after_root = [&](double troot) {
    before_restart.Accumulate(module_stats());
    const int fl = restart(troot, &failed_call);
    if (fl < 0) {
      result.status = IntegrationStatus::kSolverFailure;
      result.message = std::string(failed_call) + " failed after a root at t = " + FormatDouble(troot) +
                       (im.cb.sundials_error.empty() ? "" : ": " + im.cb.sundials_error);
      return false;
    }
    return true;
  };

  auto record_roots = [&](double troot) {  // true when a terminal event fired
    if (cv) {
      CVodeGetRootInfo(m, im.roots_found.data());
    } else {
      ERKStepGetRootInfo(m, im.roots_found.data());
    }
    bool stop = false;
    for (int i = 0; i < num_events; ++i) {
      if (im.roots_found[i] == 0) continue;
      result.roots.push_back(RootHit{troot, i, im.roots_found[i] > 0 ? 1 : -1, y});
      stop = stop || events[i].terminal;
    }
    if (stop) {
      result.status = IntegrationStatus::kRootFound;
      result.message = "stopped at event '" + events[result.roots.back().event].name +
                       "' at t = " + FormatDouble(troot);
    }
    return stop;
  };
  auto record_failure = [&](int fl, double t_good, double tout) {
    result.status = im.cb.callback_status ? *im.cb.callback_status
                                          : (cv ? StatusFromCvodeFlag(fl) : StatusFromArkodeFlag(fl));
    std::string text = std::string(cv ? "CVODE" : "ARKODE ERKStep") + " stopped at t = " +
                       FormatDouble(t_good) + " before t = " + FormatDouble(tout) + " (flag " +
                       std::to_string(fl) + ", " + std::string(ToString(result.status)) + ")";
    if (!im.cb.callback_error.empty()) text += ": " + im.cb.callback_error;
    if (!im.cb.sundials_error.empty()) text += "; SUNDIALS: " + im.cb.sundials_error;
    result.message = std::move(text);
  };
  auto record_too_much_work = [&](double tout) {
    result.status = IntegrationStatus::kTooMuchWork;
    result.message = "max_steps = " + std::to_string(im.options.max_steps) +
                     " internal steps taken before t = " + FormatDouble(tout) +
                     " (reached t = " + FormatDouble(t_reached) + ")";
  };

  const size_t num_outputs = output_times.size();
  while (next < num_outputs && output_times[next] == t0) {
    result.t.push_back(t0);
    result.x.push_back(x0);
    ++next;
  }
  if (cv) {
    // CVODE in normal mode: it steps past each output time and interpolates back to it (never
    // past the stop time); on a failure it returns its last successful step in (tret, y).
    while (next < num_outputs) {
      const double tout = output_times[next];
      const long remaining = im.options.max_steps - num_steps();
      if (remaining <= 0) {
        record_too_much_work(tout);
        break;
      }
      CVodeSetMaxNumSteps(m, remaining);
      sunrealtype tret = t_reached;
      flag = CVode(m, tout, im.y.get(), &tret, CV_NORMAL);
      if (flag == CV_SUCCESS || flag == CV_TSTOP_RETURN) {
        t_reached = tout;
        result.t.push_back(tout);
        result.x.push_back(y);
        ++next;
      } else if (flag == CV_ROOT_RETURN) {
        t_reached = tret;
        if (record_roots(tret)) break;
        if (!restart_after_root(tret)) break;  // then carry on towards the same output time
      } else {
        t_reached = tret;
        record_failure(flag, tret, tout);
        break;
      }
    }
  } else {
    // ERKStep one step at a time: on a failure ERKStepEvolve's output vector does not hold the
    // last accepted state, so it is kept here. Outputs inside a step come from ERKStepGetDky,
    // the same interpolant ARKODE's normal mode uses. After a root return the next call hands
    // back the rest of the step already taken (SUNDIALS' one-step semantics).
    Eigen::Map<Eigen::VectorXd> dense(N_VGetArrayPointer(im.y_dense.get()), im.n);
    Eigen::VectorXd& last_good = im.last_good;
    last_good = x0;
    bool failed = false;
    auto emit_through = [&](double t_end) {
      while (next < num_outputs && output_times[next] <= t_end) {
        const double tout = output_times[next];
        if (tout == t_end) {
          result.x.push_back(y);
        } else {
          const int f_dky = ERKStepGetDky(m, tout, 0, im.y_dense.get());
          if (f_dky < 0) {
            y = last_good;
            record_failure(f_dky, t_reached, tout);
            return false;
          }
          result.x.push_back(dense);
        }
        result.t.push_back(tout);
        ++next;
      }
      return true;
    };
    while (next < num_outputs && !failed) {
      if (num_steps() >= im.options.max_steps) {
        record_too_much_work(output_times[next]);
        break;
      }
      sunrealtype tret = t_reached;
      flag = ERKStepEvolve(m, t_stop, im.y.get(), &tret, ARK_ONE_STEP);
      if (flag == ARK_SUCCESS || flag == ARK_TSTOP_RETURN) {
        if (flag == ARK_TSTOP_RETURN) tret = t_stop;
        if (!emit_through(tret)) break;
        t_reached = tret;
        last_good = y;
      } else if (flag == ARK_ROOT_RETURN) {
        if (!emit_through(tret)) break;
        t_reached = tret;
        last_good = y;
        if (record_roots(tret)) break;
        if (!restart_after_root(tret)) break;
      } else {
        y = last_good;
        record_failure(flag, t_reached, output_times[next]);
        failed = true;
      }
    }
  }
  result.t_final = t_reached;
  result.x_final = (result.status == IntegrationStatus::kOk && !result.x.empty()) ? result.x.back()
                                                                                  : Eigen::VectorXd(y);

  IntegrationStats& s = result.stats;
  s = before_restart;
  s.Accumulate(module_stats());
  s.root_hits = static_cast<long>(result.roots.size());
  result.warnings = im.cb.warnings;
  im.cb.rhs = nullptr;
  im.cb.events = nullptr;
  return result;
}

IntegrationResult Integrate(const RhsFunction& f, double t0, const Eigen::VectorXd& x0,
                            const std::vector<double>& output_times,
                            const IntegratorOptions& options, const std::vector<Event>& events) {
  IntegrationResult result;
  result.t_final = t0;
  result.x_final = x0;
  const std::string problem = options.Validate(static_cast<int>(x0.size()));
  if (!problem.empty()) {
    result.status = IntegrationStatus::kInvalidInput;
    result.message = "integrator options: " + problem;
    return result;
  }
  try {
    Integrator integrator(static_cast<int>(x0.size()), options);
    return integrator.Integrate(f, t0, x0, output_times, events);
  } catch (const std::exception& e) {
    result.status = IntegrationStatus::kSolverFailure;
    result.message = e.what();
    return result;
  }
}

IntegrationResult IntegrateSegments(Integrator& integrator, const SegmentRhsFunction& f,
                                    const std::vector<double>& knots, const Eigen::VectorXd& x0,
                                    int samples_per_segment, const std::vector<Event>& events) {
  IntegrationResult result;
  result.t_final = knots.empty() ? 0.0 : knots.front();
  result.x_final = x0;
  auto invalid = [&result](std::string message) {
    result.status = IntegrationStatus::kInvalidInput;
    result.message = std::move(message);
    return result;
  };
  if (!f) return invalid("no right-hand side function");
  if (knots.size() < 2) return invalid("need at least two knots");
  for (size_t k = 0; k < knots.size(); ++k) {
    if (!std::isfinite(knots[k]) || (k > 0 && !(knots[k] > knots[k - 1]))) {
      return invalid("knots must be finite and strictly increasing (entry " + std::to_string(k) + ")");
    }
  }
  if (samples_per_segment < 1) return invalid("samples_per_segment must be >= 1");
  if (x0.size() != integrator.StateSize()) return invalid("x0 does not match the integrator's state size");

  const int num_segments = static_cast<int>(knots.size()) - 1;
  result.t.reserve(static_cast<size_t>(num_segments * samples_per_segment + 1));
  result.x.reserve(result.t.capacity());
  result.t.push_back(knots.front());
  result.x.push_back(x0);
  result.status = IntegrationStatus::kOk;
  Eigen::VectorXd x = x0;
  std::vector<double> times(static_cast<size_t>(samples_per_segment));
  for (int k = 0; k < num_segments; ++k) {
    const double ta = knots[k], tb = knots[k + 1];
    for (int j = 0; j < samples_per_segment; ++j) {
      times[j] = ta + (tb - ta) * static_cast<double>(j + 1) / samples_per_segment;
    }
    times.back() = tb;
    const RhsFunction segment_rhs = [&f, k](double t, const ConstVectorRef& xs, VectorRef xdot) {
      f(k, t, xs, xdot);
    };
    IntegrationResult piece = integrator.Integrate(segment_rhs, ta, x, times, events);
    result.t.insert(result.t.end(), piece.t.begin(), piece.t.end());
    result.x.insert(result.x.end(), piece.x.begin(), piece.x.end());
    result.roots.insert(result.roots.end(), piece.roots.begin(), piece.roots.end());
    result.warnings.insert(result.warnings.end(), piece.warnings.begin(), piece.warnings.end());
    result.stats.Accumulate(piece.stats);
    result.t_final = piece.t_final;
    result.x_final = piece.x_final;
    if (piece.status != IntegrationStatus::kOk) {
      result.status = piece.status;
      result.message = "segment " + std::to_string(k) + " [" + FormatDouble(ta) + ", " +
                       FormatDouble(tb) + "]: " + piece.message;
      return result;
    }
    x = piece.x_final;
  }
  return result;
}

// ---- fixed-step methods ----

FixedStepResult IntegrateFixedStep(const RhsFunction& f, FixedStepMethod method, double t0,
                                   const Eigen::VectorXd& x0, double t1, int num_steps) {
  FixedStepResult result;
  result.t_final = t0;
  result.x_final = x0;
  if (!f || !std::isfinite(t0) || !std::isfinite(t1) || !(t1 > t0) || num_steps < 1 ||
      !x0.allFinite()) {
    result.status = IntegrationStatus::kInvalidInput;
    result.message = "fixed-step integration needs f, finite t0 < t1, num_steps >= 1, finite x0";
    return result;
  }
  const Eigen::Index n = x0.size();
  const double h = (t1 - t0) / num_steps;
  Eigen::VectorXd x = x0, k1(n), k2(n), k3(n), k4(n), tmp(n);
  double t = t0;
  auto eval = [&](double te, const Eigen::VectorXd& xe, Eigen::VectorXd& out) -> bool {
    ++result.rhs_evals;
    try {
      f(te, xe, out);
    } catch (const std::exception& e) {
      result.message = "right-hand side threw at t = " + FormatDouble(te) + ": " + e.what();
      return false;
    } catch (...) {
      result.message = "right-hand side threw at t = " + FormatDouble(te);
      return false;
    }
    if (!out.allFinite()) {
      result.message = "right-hand side returned a non-finite value at t = " + FormatDouble(te);
      return false;
    }
    return true;
  };
  for (int i = 0; i < num_steps; ++i) {
    // t from the step index, not by accumulating h, so the last step ends exactly at t1.
    t = t0 + (t1 - t0) * static_cast<double>(i) / num_steps;
    bool ok = eval(t, x, k1);
    if (ok) {
      switch (method) {
        case FixedStepMethod::kForwardEuler:
          x += h * k1;
          break;
        case FixedStepMethod::kExplicitMidpoint:
          tmp = x + 0.5 * h * k1;
          ok = eval(t + 0.5 * h, tmp, k2);
          if (ok) x += h * k2;
          break;
        case FixedStepMethod::kRk4:
          tmp = x + 0.5 * h * k1;
          ok = eval(t + 0.5 * h, tmp, k2);
          if (ok) {
            tmp = x + 0.5 * h * k2;
            ok = eval(t + 0.5 * h, tmp, k3);
          }
          if (ok) {
            tmp = x + h * k3;
            ok = eval(t + h, tmp, k4);
          }
          if (ok) x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
          break;
      }
    }
    if (!ok) {
      result.status = IntegrationStatus::kRhsFailure;
      result.t_final = t;
      result.x_final = x;
      return result;
    }
  }
  result.t_final = t1;
  result.x_final = x;
  return result;
}

}  // namespace landkit::integrate

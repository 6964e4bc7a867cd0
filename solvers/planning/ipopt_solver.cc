// Ipopt 3.11 adapter over SparseNlp. The only file of the project that includes Ipopt headers.
#include "solvers/planning/ipopt_solver.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>
#include <mutex>
#include <regex>
#include <sstream>


#include <coin/IpIpoptApplication.hpp>
#include <coin/IpIpoptCalculatedQuantities.hpp>
#include <coin/IpIpoptData.hpp>
#include <coin/IpJournalist.hpp>
#include <coin/IpOrigIpoptNLP.hpp>
#include <coin/IpRegOptions.hpp>
#include <coin/IpSolveStatistics.hpp>
#include <coin/IpTNLP.hpp>
#include <coin/IpTNLPAdapter.hpp>
#include <coin/IpTimingStatistics.hpp>

#include "solvers/planning/kkt/structured_solver.h"
#include "toolkit/common/cpu_time.h"
#include "toolkit/common/error.h"

namespace landkit::solvers {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// MUMPS keeps global state and is not thread-safe: one Ipopt solve at a time per process.
// A process-wide lock is the one piece of static state here; it guards a process-wide
// resource, so it cannot live in an object.
std::mutex& MumpsMutex() {
  static std::mutex mutex;
  return mutex;
}

// Collects Ipopt's journal output in memory (used to read the derivative checker's verdict).
class StringJournal : public Ipopt::Journal {
 public:
  StringJournal() : Ipopt::Journal("landkit_capture", Ipopt::J_NONE) {}
  std::string text;

 protected:
  void PrintImpl(Ipopt::EJournalCategory, Ipopt::EJournalLevel, const char* str) override {
    text += str;
  }
  void PrintfImpl(Ipopt::EJournalCategory, Ipopt::EJournalLevel, const char* pformat,
                  va_list ap) override {
    char buffer[4096];
    va_list copy;
    va_copy(copy, ap);
    const int len = std::vsnprintf(buffer, sizeof(buffer), pformat, copy);
    va_end(copy);
    if (len < 0) return;
    if (static_cast<size_t>(len) < sizeof(buffer)) {
      text.append(buffer, static_cast<size_t>(len));
    } else {
      std::string big(static_cast<size_t>(len) + 1, '\0');
      std::vsnprintf(big.data(), big.size(), pformat, ap);
      big.resize(static_cast<size_t>(len));
      text += big;
    }
  }
  void FlushBufferImpl() override {}
};

// Timing accumulator for one callback kind.
struct EvalTimer {
  double seconds = 0.0;
  int count = 0;
};

class ScopedTimer {
 public:
  explicit ScopedTimer(EvalTimer& t) : timer_(t), start_(Clock::now()) {}
  ~ScopedTimer() {
    timer_.seconds += Seconds(start_, Clock::now());
    ++timer_.count;
  }

 private:
  EvalTimer& timer_;
  Clock::time_point start_;
};

// The TNLP seen by Ipopt. It lives as long as the IpoptSolver (ReOptimizeTNLP needs the same
// object); Solve() points it at the current SparseNlp and resets the per-solve record.
class Tnlp : public Ipopt::TNLP {
 public:
  // Per-solve setup.
  void Begin(SparseNlp* nlp, const WarmStart* warm, double budget, bool budget_on_cpu) {
    nlp_ = nlp;
    sizes_ = nlp->Sizes();
    warm_ = warm;
    budget_ = budget;
    budget_on_cpu_ = budget_on_cpu;
    start_ = Clock::now();
    start_cpu_ = common::ThreadCpuSeconds();
    budget_hit_ = false;
    first_callback_ = true;
    last_iter_ = 0;
    best_inf_pr_ = std::numeric_limits<double>::infinity();
    best_x_.clear();
    iteration_cpu_.clear();
    x_.clear();
    z_l_.clear();
    z_u_.clear();
    g_.clear();
    lambda_.clear();
    obj_ = std::numeric_limits<double>::quiet_NaN();
    finalized_ = false;
    f_ = {};
    grad_ = {};
    con_ = {};
    jac_ = {};
    hess_ = {};
    linear_baseline_ = 0.0;
    linear_end_ = 0.0;
    x_l_.assign(sizes_.n, 0.0);
    x_u_.assign(sizes_.n, 0.0);
    g_l_.assign(sizes_.m, 0.0);
    g_u_.assign(sizes_.m, 0.0);
    nlp_->Bounds(x_l_, x_u_, g_l_, g_u_);
  }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g,
                    Ipopt::Index& nnz_h_lag, IndexStyleEnum& index_style) override {
    n = sizes_.n;
    m = sizes_.m;
    nnz_jac_g = sizes_.nnz_jac;
    nnz_h_lag = sizes_.nnz_hess;
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m,
                       Ipopt::Number* g_l, Ipopt::Number* g_u) override {
    std::copy(x_l_.begin(), x_l_.end(), x_l);
    std::copy(x_u_.begin(), x_u_.end(), x_u);
    std::copy(g_l_.begin(), g_l_.end(), g_l);
    std::copy(g_u_.begin(), g_u_.end(), g_u);
    return n == sizes_.n && m == sizes_.m;
  }

  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z,
                          Ipopt::Number* z_L, Ipopt::Number* z_U, Ipopt::Index m,
                          bool init_lambda, Ipopt::Number* lambda) override {
    if (init_x) {
      if (warm_ && !warm_->x.empty()) {
        std::copy(warm_->x.begin(), warm_->x.end(), x);
      } else {
        nlp_->InitialPoint(std::span<double>(x, n));
      }
    }
    const bool have_mult = warm_ && !warm_->lambda.empty();
    if (init_z) {
      for (int i = 0; i < n; ++i) {
        z_L[i] = have_mult ? warm_->z_l[i] : 0.0;
        z_U[i] = have_mult ? warm_->z_u[i] : 0.0;
      }
    }
    if (init_lambda) {
      for (int i = 0; i < m; ++i) lambda[i] = have_mult ? warm_->lambda[i] : 0.0;
    }
    return true;
  }

  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number& obj_value) override {
    ScopedTimer t(f_);
    obj_value = nlp_->Objective(std::span<const double>(x, n));
    return std::isfinite(obj_value);
  }

  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool,
                   Ipopt::Number* grad_f) override {
    ScopedTimer t(grad_);
    nlp_->ObjectiveGradient(std::span<const double>(x, n), std::span<double>(grad_f, n));
    return AllFinite(grad_f, n);
  }

  bool eval_g(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Index m,
              Ipopt::Number* g) override {
    ScopedTimer t(con_);
    nlp_->Constraints(std::span<const double>(x, n), std::span<double>(g, m));
    return AllFinite(g, m);
  }

  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Index nele,
                  Ipopt::Index* rows, Ipopt::Index* cols, Ipopt::Number* values) override {
    if (values == nullptr) {
      nlp_->JacobianStructure(std::span<int>(rows, nele), std::span<int>(cols, nele));
      return true;
    }
    ScopedTimer t(jac_);
    nlp_->JacobianValues(std::span<const double>(x, n), std::span<double>(values, nele));
    return AllFinite(values, nele);
  }

  bool eval_h(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number obj_factor,
              Ipopt::Index m, const Ipopt::Number* lambda, bool, Ipopt::Index nele,
              Ipopt::Index* rows, Ipopt::Index* cols, Ipopt::Number* values) override {
    if (values == nullptr) {
      nlp_->HessianStructure(std::span<int>(rows, nele), std::span<int>(cols, nele));
      return true;
    }
    ScopedTimer t(hess_);
    nlp_->HessianValues(std::span<const double>(x, n), obj_factor,
                        std::span<const double>(lambda, m), std::span<double>(values, nele));
    return AllFinite(values, nele);
  }

  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x,
                         const Ipopt::Number* z_L, const Ipopt::Number* z_U, Ipopt::Index m,
                         const Ipopt::Number* g, const Ipopt::Number* lambda,
                         Ipopt::Number obj_value, const Ipopt::IpoptData* ip_data,
                         Ipopt::IpoptCalculatedQuantities*) override {
    finalized_ = true;
    x_.assign(x, x + n);
    z_l_.assign(z_L, z_L + n);
    z_u_.assign(z_U, z_U + n);
    g_.assign(g, g + m);
    lambda_.assign(lambda, lambda + m);
    obj_ = obj_value;
    if (ip_data) linear_end_ = LinearSolverTime(ip_data);
  }

  bool intermediate_callback(Ipopt::AlgorithmMode mode, Ipopt::Index iter, Ipopt::Number,
                             Ipopt::Number inf_pr, Ipopt::Number, Ipopt::Number, Ipopt::Number,
                             Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Index,
                             const Ipopt::IpoptData* ip_data,
                             Ipopt::IpoptCalculatedQuantities* ip_cq) override {
    last_iter_ = iter;
    iteration_cpu_.push_back(common::ThreadCpuSeconds() - start_cpu_);
    if (first_callback_) {
      first_callback_ = false;
      // Ipopt's timing statistics may live on across ReOptimizeTNLP: subtract what the
      // previous solve on the same data object had accumulated.
      const double now = ip_data ? LinearSolverTime(ip_data) : 0.0;
      if (ip_data == last_ip_data_ && now >= last_linear_total_) linear_baseline_ = last_linear_total_;
      last_ip_data_ = ip_data;
    }
    // Keep the iterate with the smallest primal infeasibility of the regular phase, the
    // fallback when the budget ends the solve in the middle of a bad step.
    if (mode == Ipopt::RegularMode && inf_pr < best_inf_pr_ && ip_cq != nullptr) {
      auto* orig = dynamic_cast<Ipopt::OrigIpoptNLP*>(Ipopt::GetRawPtr(ip_cq->GetIpoptNLP()));
      auto* adapter =
          orig ? dynamic_cast<Ipopt::TNLPAdapter*>(Ipopt::GetRawPtr(orig->nlp())) : nullptr;
      if (adapter != nullptr) {
        best_x_.resize(sizes_.n);
        adapter->ResortX(*ip_data->curr()->x(), best_x_.data());
        best_inf_pr_ = inf_pr;
      }
    }
    if (cancel_ != nullptr && cancel_->load(std::memory_order_relaxed)) {
      cancelled_ = true;
      return false;
    }
    const double used =
        budget_on_cpu_ ? common::ThreadCpuSeconds() - start_cpu_ : Seconds(start_, Clock::now());
    if (used > budget_) {
      budget_hit_ = true;
      return false;
    }
    return true;
  }

  // After the solve: remember the accumulated linear-solver time for the next baseline.
  void End() { last_linear_total_ = linear_end_; }

  static double LinearSolverTime(const Ipopt::IpoptData* ip_data) {
    // TimingStats() is not const in 3.11 although reading a total does not modify anything.
    auto& stats = const_cast<Ipopt::IpoptData*>(ip_data)->TimingStats();
    return stats.StdAugSystemSolverMultiSolve().TotalWallclockTime();
  }

  // A false return makes Ipopt stop with an evaluation error instead of iterating on NaN.
  static bool AllFinite(const Ipopt::Number* v, Ipopt::Index n) {
    for (Ipopt::Index i = 0; i < n; ++i)
      if (!std::isfinite(v[i])) return false;
    return true;
  }

  SparseNlp* nlp_ = nullptr;
  const std::atomic<bool>* cancel_ = nullptr;  // stop at the next iteration when set
  bool cancelled_ = false;
  NlpSizes sizes_;
  const WarmStart* warm_ = nullptr;
  double budget_ = 0.0;
  bool budget_on_cpu_ = false;
  Clock::time_point start_;
  double start_cpu_ = 0.0;
  bool budget_hit_ = false;
  bool first_callback_ = true;
  int last_iter_ = 0;
  double best_inf_pr_ = 0.0;
  std::vector<double> best_x_;
  std::vector<double> iteration_cpu_;  // CPU time since Begin() at each iteration callback
  std::vector<double> x_, z_l_, z_u_, g_, lambda_;
  std::vector<double> x_l_, x_u_, g_l_, g_u_;
  double obj_ = 0.0;
  bool finalized_ = false;
  EvalTimer f_, grad_, con_, jac_, hess_;
  double linear_baseline_ = 0.0, linear_end_ = 0.0;
  const Ipopt::IpoptData* last_ip_data_ = nullptr;
  double last_linear_total_ = 0.0;
};

enum class OptKind { kString, kNumber, kInteger };
struct OptValue {
  OptKind kind;
  std::string s;
  double d = 0.0;
  int i = 0;
};
using OptMap = std::map<std::string, OptValue>;

OptValue Str(std::string s) { return {OptKind::kString, std::move(s), 0.0, 0}; }
OptValue Num(double d) { return {OptKind::kNumber, {}, d, 0}; }
OptValue Int(int i) { return {OptKind::kInteger, {}, 0.0, i}; }

std::string Key(const OptMap& opts) {
  std::ostringstream os;
  os.precision(17);
  for (const auto& [name, v] : opts) {
    os << name << '=';
    if (v.kind == OptKind::kString) os << v.s;
    if (v.kind == OptKind::kNumber) os << v.d;
    if (v.kind == OptKind::kInteger) os << v.i;
    os << ';';
  }
  return os.str();
}

const char* ReturnStatusName(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception: return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown: return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory: return "Insufficient_Memory";
    case Ipopt::Internal_Error: return "Internal_Error";
  }
  return "Unknown_Status";
}

// Number of errors the derivative checker reported in its output; -1 if no verdict found.
int ParseDerivativeCheckErrors(const std::string& text) {
  static const std::regex kDetected("Derivative checker detected ([0-9]+) error");
  std::smatch match;
  int total = -1;
  // Both the first- and second-order passes print a verdict: sum them.
  auto begin = text.cbegin();
  while (std::regex_search(begin, text.cend(), match, kDetected)) {
    total = (total < 0 ? 0 : total) + std::stoi(match[1].str());
    begin = match.suffix().first;
  }
  if (total < 0 && text.find("No errors detected by derivative checker") != std::string::npos) {
    total = 0;
  }
  return total;
}

// Tells the structured linear solver the stage of every augmented-system index, in Ipopt's
// order: free variables (fixed ones, x_l == x_u, are removed), equality rows (g_l == g_u),
// inequality rows, each in the NLP's order. No stage structure: the solver uses MUMPS.
void DescribeStages(const SparseNlp& nlp, const Tnlp& tnlp) {
  const NlpSizes sizes = nlp.Sizes();
  std::vector<int> var_stage(sizes.n), row_stage(sizes.m);
  if (!nlp.StageStructure(var_stage, row_stage)) {
    landkit_kkt_clear_structure();
    return;
  }
  std::vector<int> x_stage, eq_stage, ineq_stage;
  for (int i = 0; i < sizes.n; ++i) {
    if (tnlp.x_l_[i] != tnlp.x_u_[i]) x_stage.push_back(var_stage[i]);
  }
  for (int j = 0; j < sizes.m; ++j) {
    (tnlp.g_l_[j] == tnlp.g_u_[j] ? eq_stage : ineq_stage).push_back(row_stage[j]);
  }
  landkit_kkt_set_structure(x_stage.data(), static_cast<int>(x_stage.size()), eq_stage.data(),
                            static_cast<int>(eq_stage.size()), ineq_stage.data(),
                            static_cast<int>(ineq_stage.size()));
}

}  // namespace

void IpoptOptions::Validate() const {
  auto fail = [](const std::string& key, const std::string& what) {
    throw common::ConfigError("ipopt options", key, what);
  };
  auto positive = [&](const char* key, double v) {
    if (!(std::isfinite(v) && v > 0.0)) fail(key, "must be a finite number > 0");
  };
  positive("tol", tol);
  positive("acceptable_tol", acceptable_tol);
  positive("constr_viol_tol", constr_viol_tol);
  positive("mu_init", mu_init);
  positive("nlp_scaling_max_gradient", nlp_scaling_max_gradient);
  positive("derivative_test_tol", derivative_test_tol);
  if (acceptable_iter < 0) fail("acceptable_iter", "must be >= 0");
  if (!(std::isfinite(wall_time_budget) && wall_time_budget >= 0.0)) {
    fail("wall_time_budget", "must be a finite number of seconds >= 0");
  }
  if (max_iter < 0) fail("max_iter", "must be >= 0");
  if (print_level < 0 || print_level > 12) fail("print_level", "must be in 0..12");
  if (linear_solver != "mumps" && linear_solver != "structured") {
    fail("linear_solver", "expected \"mumps\" or \"structured\", got \"" + linear_solver + "\"");
  }
  if (nlp_solver != "ipopt" && nlp_solver != "ipm") {
    fail("nlp_solver", "expected \"ipopt\" or \"ipm\", got \"" + nlp_solver + "\"");
  }
}

double MaxBoundViolation(const std::vector<double>& v, const std::vector<double>& lo,
                         const std::vector<double>& hi) {
  double worst = 0.0;
  for (size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) return std::numeric_limits<double>::infinity();
    worst = std::max({worst, lo[i] - v[i], v[i] - hi[i]});
  }
  return worst;
}

struct IpoptSolver::Impl {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  Ipopt::SmartPtr<Tnlp> tnlp;
  Ipopt::SmartPtr<StringJournal> capture;
  const SparseNlp* last_nlp = nullptr;
  NlpSizes last_sizes;
  std::string last_key;
  bool have_solved = false;
};

IpoptSolver::IpoptSolver(IpoptOptions options) : options_(std::move(options)) {
  options_.Validate();
  impl_ = std::make_unique<Impl>();
  impl_->app = new Ipopt::IpoptApplication(/*create_console_out=*/true);
  impl_->tnlp = new Tnlp();
  impl_->capture = new StringJournal();
  impl_->app->Jnlst()->AddJournal(Ipopt::GetRawPtr(impl_->capture));
  // Silence the banner and the console before Initialize() reads any options file.
  impl_->app->Options()->SetStringValue("sb", "yes");
  impl_->app->Options()->SetIntegerValue("print_level", options_.print_level);
  // No options file: an ipopt.opt in the working directory would otherwise change every solve
  // without showing up anywhere. Every option in effect is the set Solve() applies.
  impl_->app->Options()->SetStringValue("option_file_name", "");
  impl_->app->Initialize(std::string());
}

IpoptSolver::~IpoptSolver() = default;

void IpoptSolver::set_options(IpoptOptions options) {
  options.Validate();
  options_ = std::move(options);
}

SolveResult IpoptSolver::Solve(SparseNlp& nlp, const WarmStart* warm) {
  std::lock_guard<std::mutex> lock(MumpsMutex());
  const Clock::time_point t0 = Clock::now();
  const double cpu0 = common::ThreadCpuSeconds();
  const NlpSizes sizes = nlp.Sizes();
  const bool warm_mult = warm != nullptr && !warm->lambda.empty();
  if (warm != nullptr) {
    if (!warm->x.empty() && static_cast<int>(warm->x.size()) != sizes.n) {
      throw common::ConfigError("warm start", "x", "size " + std::to_string(warm->x.size()) +
                                                       " != n = " + std::to_string(sizes.n));
    }
    if (warm_mult && (static_cast<int>(warm->lambda.size()) != sizes.m ||
                      static_cast<int>(warm->z_l.size()) != sizes.n ||
                      static_cast<int>(warm->z_u.size()) != sizes.n || warm->x.empty())) {
      throw common::ConfigError("warm start", "lambda/z_l/z_u",
                                "multipliers need x (n), lambda (m), z_l and z_u (n)");
    }
  }

  // The full option set of this solve; applied every time so no option leaks from one solve
  // into the next.
  OptMap opts;
  opts["tol"] = Num(options_.tol);
  opts["acceptable_tol"] = Num(options_.acceptable_tol);
  opts["acceptable_iter"] = Int(options_.acceptable_iter);
  opts["constr_viol_tol"] = Num(options_.constr_viol_tol);
  opts["max_iter"] = Int(options_.max_iter);
  opts["max_cpu_time"] = Num(1e9);  // accumulates across re-solves in 3.11: budget is ours
  opts["mu_strategy"] = Str(options_.mu_adaptive ? "adaptive" : "monotone");
  // "structured": Ipopt's run-time PARDISO slot, filled by landkit's libpardiso.so.
  opts["linear_solver"] = Str(options_.linear_solver == "structured" ? "pardiso" : options_.linear_solver);
  opts["print_level"] = Int(options_.print_level);
  opts["hessian_approximation"] = Str("exact");
  opts["nlp_scaling_method"] = Str("gradient-based");
  opts["nlp_scaling_max_gradient"] = Num(options_.nlp_scaling_max_gradient);
  if (warm_mult) {
    opts["warm_start_init_point"] = Str("yes");
    opts["warm_start_bound_push"] = Num(warm->bound_push);
    opts["warm_start_bound_frac"] = Num(warm->bound_push);
    opts["warm_start_slack_bound_push"] = Num(warm->bound_push);
    opts["warm_start_slack_bound_frac"] = Num(warm->bound_push);
    opts["warm_start_mult_bound_push"] = Num(warm->mult_bound_push);
    opts["mu_init"] = Num(warm->mu_init);
    if (warm->monotone_mu) opts["mu_strategy"] = Str("monotone");
  } else {
    opts["warm_start_init_point"] = Str("no");
    opts["mu_init"] = Num(options_.mu_init);
  }
  if (options_.derivative_test) {
    opts["derivative_test"] = Str("second-order");
    opts["derivative_test_tol"] = Num(options_.derivative_test_tol);
    opts["derivative_test_print_all"] = Str("no");
  } else {
    opts["derivative_test"] = Str("none");
  }
  Ipopt::SmartPtr<Ipopt::RegisteredOptions> reg = impl_->app->RegOptions();
  for (const auto& [name, value] : options_.extra) {
    Ipopt::SmartPtr<const Ipopt::RegisteredOption> ro = reg->GetOption(name);
    if (!Ipopt::IsValid(ro)) {
      throw common::ConfigError("ipopt options", "extra." + name, "unknown Ipopt option");
    }
    try {
      size_t pos = 0;
      if (ro->Type() == Ipopt::OT_Number) {
        opts[name] = Num(std::stod(value, &pos));
      } else if (ro->Type() == Ipopt::OT_Integer) {
        opts[name] = Int(std::stoi(value, &pos));
      } else {
        opts[name] = Str(value);
        pos = value.size();
      }
      if (pos != value.size()) throw std::invalid_argument("trailing characters");
    } catch (const std::exception&) {
      throw common::ConfigError("ipopt options", "extra." + name,
                                "cannot parse \"" + value + "\" as the option's type");
    }
  }
  Ipopt::SmartPtr<Ipopt::OptionsList> list = impl_->app->Options();
  for (const auto& [name, v] : opts) {
    bool ok = false;
    if (v.kind == OptKind::kString) ok = list->SetStringValue(name, v.s);
    if (v.kind == OptKind::kNumber) ok = list->SetNumericValue(name, v.d);
    if (v.kind == OptKind::kInteger) ok = list->SetIntegerValue(name, v.i);
    if (!ok) throw common::ConfigError("ipopt options", name, "value rejected by Ipopt");
  }

  impl_->capture->text.clear();
  impl_->capture->SetAllPrintLevels(options_.derivative_test ? Ipopt::J_WARNING : Ipopt::J_NONE);

  // ReOptimizeTNLP keeps the algorithm objects Ipopt built for the previous solve, so it is
  // only correct for the same problem object, the same sizes and the same option set.
  const std::string key = Key(opts);
  const bool reopt = impl_->have_solved && impl_->last_nlp == &nlp &&
                     impl_->last_sizes.n == sizes.n && impl_->last_sizes.m == sizes.m &&
                     impl_->last_sizes.nnz_jac == sizes.nnz_jac &&
                     impl_->last_sizes.nnz_hess == sizes.nnz_hess && impl_->last_key == key &&
                     !options_.derivative_test;

  Tnlp& tnlp = *impl_->tnlp;
  tnlp.Begin(&nlp, warm, options_.wall_time_budget, options_.budget_on_cpu_time);
  if (options_.linear_solver == "structured") DescribeStages(nlp, tnlp);
  tnlp.cancel_ = cancel_;
  tnlp.cancelled_ = false;
  Ipopt::ApplicationReturnStatus status;
  if (reopt) {
    status = impl_->app->ReOptimizeTNLP(Ipopt::GetRawPtr(impl_->tnlp));
  } else {
    status = impl_->app->OptimizeTNLP(Ipopt::GetRawPtr(impl_->tnlp));
  }
  tnlp.End();
  impl_->have_solved = true;
  impl_->last_nlp = &nlp;
  impl_->last_sizes = sizes;
  impl_->last_key = key;

  SolveResult r;
  r.reoptimized = reopt;
  r.iteration_cpu = tnlp.iteration_cpu_;
  r.cancelled = tnlp.cancelled_;
  r.iterations = tnlp.last_iter_;
  r.message = ReturnStatusName(status);
  switch (status) {
    case Ipopt::Solve_Succeeded: r.status = SolveStatus::kConverged; break;
    case Ipopt::Solved_To_Acceptable_Level: r.status = SolveStatus::kAcceptable; break;
    case Ipopt::Infeasible_Problem_Detected: r.status = SolveStatus::kInfeasible; break;
    case Ipopt::Maximum_Iterations_Exceeded:
    case Ipopt::Maximum_CpuTime_Exceeded: r.status = SolveStatus::kBudgetExceeded; break;
    case Ipopt::User_Requested_Stop:
      r.status = tnlp.budget_hit_ ? SolveStatus::kBudgetExceeded : SolveStatus::kFailed;
      if (tnlp.budget_hit_) r.message += " (wall-clock budget reached)";
      if (tnlp.cancelled_) r.message += " (cancelled by the caller)";
      break;
    default: r.status = SolveStatus::kFailed; break;
  }

  // The returned iterate: Ipopt's final one, unless an unfinished solve saw a less
  // infeasible one on the way.
  std::vector<double> g(sizes.m);
  auto violation = [&](const std::vector<double>& x) {
    nlp.Constraints(x, g);
    return std::max(MaxBoundViolation(g, tnlp.g_l_, tnlp.g_u_),
                    MaxBoundViolation(x, tnlp.x_l_, tnlp.x_u_));
  };
  if (tnlp.finalized_ && static_cast<int>(tnlp.x_.size()) == sizes.n) {
    r.x = tnlp.x_;
    r.z_l = tnlp.z_l_;
    r.z_u = tnlp.z_u_;
    r.lambda = tnlp.lambda_;
  } else if (warm != nullptr && !warm->x.empty()) {
    r.x = warm->x;
  } else {
    r.x.assign(sizes.n, 0.0);
    nlp.InitialPoint(r.x);
  }
  r.max_violation = violation(r.x);
  const bool finished = r.status == SolveStatus::kConverged || r.status == SolveStatus::kAcceptable;
  if (!finished && static_cast<int>(tnlp.best_x_.size()) == sizes.n) {
    const double v_best = violation(tnlp.best_x_);
    if (v_best < r.max_violation) {
      r.x = tnlp.best_x_;
      r.max_violation = v_best;
      // The final iterate's multipliers do not belong to this iterate: none are returned.
      r.lambda.clear();
      r.z_l.clear();
      r.z_u.clear();
      r.message += "; returned the least infeasible iterate seen (multipliers zeroed)";
    }
  }
  nlp.Constraints(r.x, g);
  r.g = g;
  r.cost = nlp.Objective(r.x);
  if (r.lambda.empty()) {
    r.lambda.assign(sizes.m, 0.0);
    r.z_l.assign(sizes.n, 0.0);
    r.z_u.assign(sizes.n, 0.0);
  }

  r.time_linear_solver = std::max(0.0, tnlp.linear_end_ - tnlp.linear_baseline_);
  r.time_jacobian = tnlp.jac_.seconds;
  r.time_hessian = tnlp.hess_.seconds;
  r.num_jacobian_evals = tnlp.jac_.count;
  r.num_hessian_evals = tnlp.hess_.count;
  r.time_function_evals = tnlp.f_.seconds + tnlp.grad_.seconds + tnlp.con_.seconds +
                          tnlp.jac_.seconds + tnlp.hess_.seconds;
  if (options_.derivative_test) {
    r.derivative_test_report = impl_->capture->text;
    r.derivative_test_errors = ParseDerivativeCheckErrors(impl_->capture->text);
  }
  impl_->capture->SetAllPrintLevels(Ipopt::J_NONE);
  r.wall_time = Seconds(t0, Clock::now());
  r.cpu_time = common::ThreadCpuSeconds() - cpu0;
  return r;
}

}  // namespace landkit::solvers

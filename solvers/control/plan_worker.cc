#include "solvers/control/plan_worker.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>

#include <pthread.h>
#include <utility>

#include "plant/srbm_params.h"
#include "toolkit/common/error.h"

namespace landkit::solvers {
namespace {

// Same-size copy of a plan: Eigen and std::vector reuse their storage when the sizes match, so
// this does not allocate once both plans were made by MakePlanBuffer with the same knot count.
void CopyPlan(const LandingPlan& from, LandingPlan* to) {
  to->t = from.t;
  to->x = from.x;
  to->c = from.c;
  to->f = from.f;
  to->q = from.q;
  to->tau = from.tau;
}

void CopyResult(const PlanSourceResult& from, PlanSourceResult* to) {
  to->status = from.status;
  to->ok = from.ok;
  to->iterations = from.iterations;
  to->warm_iterations = from.warm_iterations;
  to->warm_started = from.warm_started;
  to->start = from.start;
  to->message = from.message;
  to->first_contact_knot = from.first_contact_knot;
  CopyPlan(from.plan, &to->plan);
}

bool PlanHasKnots(const LandingPlan& p, int num_knots) {
  return static_cast<int>(p.t.size()) == num_knots && p.x.cols() == num_knots &&
         p.c.cols() == num_knots - 1 && p.f.cols() == num_knots - 1 &&
         p.q.cols() == num_knots - 1 && p.tau.cols() == num_knots - 1;
}

}  // namespace

LandingPlan MakePlanBuffer(int num_knots) {
  LandingPlan p;
  p.t.assign(num_knots, 0.0);
  p.x.setZero(12, num_knots);
  p.c.setZero(12, num_knots - 1);
  p.f.setZero(12, num_knots - 1);
  p.q.setZero(12, num_knots - 1);
  p.tau.setZero(12, num_knots - 1);
  return p;
}

void IpoptPlanSourceOptions::Validate() const {
  nlp.Validate();
  ipopt.Validate();
  if (!std::isfinite(knee_angle_min) || knee_angle_min > 2.0)
    throw common::ConfigError("IpoptPlanSourceOptions", "knee_angle_min",
                              "must be finite and <= 2 rad");
  if (first_attempt_max_iter < 0)
    throw common::ConfigError("IpoptPlanSourceOptions", "first_attempt_max_iter",
                              "must be >= 0 (0 = no cap: ipopt.max_iter)");
  if (cold_start == StartKind::kWarm) {
    throw common::ConfigError("IpoptPlanSourceOptions", "cold_start",
                              "must be cold or two_stage (a warm start needs a plan)");
  }
}

const char* PlanStartName(PlanStart start) { return common::EnumName(kPlanStartNames, start); }

namespace {
// The model the plans are made with: the knee's optimizer limit raised to knee_angle_min.
plant::RobotModel PlanModel(const plant::RobotModel& model, const IpoptPlanSourceOptions& o) {
  plant::RobotModel m = model;
  m.nlp_q_min[2] = std::max(m.nlp_q_min[2], o.knee_angle_min);
  return m;
}
}  // namespace

IpoptPlanSource::IpoptPlanSource(const plant::RobotModel& model,
                                 const IpoptPlanSourceOptions& options)
    : options_((options.Validate(), options)),
      srbm_(plant::MakeSrbmParams(model)),
      solver_(PlanModel(model, options), srbm_, options.nlp, options.ipopt, options.check),
      network_(options.warm_start_network.empty()
                   ? nullptr
                   : std::make_unique<NetworkWarmStart>(options.warm_start_network, options.nlp)) {
  // The capped solver exists only where a second start can follow the first one's failure.
  const bool second_start =
      options.network_after_cold_failure || options.cold_retry_after_warm_failure;
  if (network_ != nullptr && second_start && options.first_attempt_max_iter > 0 &&
      options.first_attempt_max_iter < options.ipopt.max_iter) {
    IpoptOptions capped = options.ipopt;
    capped.max_iter = options.first_attempt_max_iter;
    capped_ = std::make_unique<LandingSolver>(PlanModel(model, options), srbm_, options.nlp,
                                              capped, options.check);
  }
}

const IpoptPlanSource::CachedSolve* IpoptPlanSource::FindCached(const LandingPlan& plan) const {
  for (const CachedSolve& c : cache_) {
    if (!c.valid) continue;
    const LandingPlan& p = c.result.plan;
    if (p.t == plan.t && p.x.cols() == plan.x.cols() && p.f.cols() == plan.f.cols() &&
        p.x == plan.x && p.f == plan.f && p.c == plan.c && p.q == plan.q) {
      return &c;
    }
  }
  return nullptr;
}

void IpoptPlanSource::Solve(const FallCondition& condition, const LandingPlan* warm,
                            const std::atomic<bool>& cancel, PlanSourceResult* out) {
  out->ok = false;
  out->iterations = 0;
  out->warm_iterations = 0;
  out->warm_started = false;
  out->start = PlanStart::kNone;
  out->status = SolveStatus::kFailed;
  try {
    ValidateCondition(condition);
  } catch (const common::ConfigError&) {
    out->message = "invalid fall condition";
    return;
  }
  solver_.SetCancelFlag(&cancel);
  if (capped_) capped_->SetCancelFlag(&cancel);
  // A request without a warm plan whose condition the network covers has two starts (cold_start
  // and the network's); the first of them runs on the capped solver when there is one.
  const bool has_warm_plan = options_.warm_start && warm != nullptr;
  const bool two_starts = !has_warm_plan && network_ != nullptr && network_->Covers(condition);
  LandingSolver& first_solver = two_starts && capped_ ? *capped_ : solver_;
  LandingSolveResult r;
  bool tried_warm = false, warm_ok = false;
  // A warm-started solve (from the previous plan or the network): its result and counts.
  auto solve_warm = [&](LandingSolver& solver, const LandingWarmStart& ws, PlanStart start) {
    out->start = start;
    r = solver.Solve(condition, StartKind::kWarm, &ws);
    out->iterations += r.iterations;
    out->warm_iterations = r.iterations;
    out->warm_started = true;
    tried_warm = true;
    warm_ok = r.Ok();
  };
  // cold_after_network: the first re-plan after a plan that came from the network's start is
  // solved with cold_start; only if that fails, warm from the network's plan.
  const CachedSolve* warm_cached = has_warm_plan ? FindCached(*warm) : nullptr;
  bool left_network = false;
  if (options_.cold_after_network && warm_cached != nullptr &&
      warm_cached->start == PlanStart::kNetwork) {
    r = solver_.Solve(condition, options_.cold_start);
    out->iterations += r.iterations;
    out->start = PlanStart::kCold;
    left_network = r.Ok() || cancel.load(std::memory_order_relaxed);
  }
  if (left_network) {
    // The cold answer stands (or the request was cancelled).
  } else if (options_.warm_start && warm != nullptr) {
    // The re-plan start: the released plan re-anchored to this condition (shift 0, see
    // MakeReplanWarmStart), with the multipliers of the solve that produced it when known.
    const CachedSolve* cached = warm_cached;
    const LandingSolveResult* previous = nullptr;
    if (cached != nullptr) {
      previous = &cached->result;
    } else {
      previous_.plan = *warm;
      previous_.lambda.clear();
      previous_.z_l.clear();
      previous_.z_u.clear();
      previous = &previous_;
    }
    const LandingWarmStart ws =
        MakeReplanWarmStart(srbm_, options_.nlp, *previous, condition, /*shift=*/0.0);
    solve_warm(solver_, ws, ws.lambda.empty() ? PlanStart::kWarmPrimal : PlanStart::kWarm);
  } else if (two_starts && !options_.network_after_cold_failure) {
    // The first request of a fall: the network's prediction as a primal start.
    LandingSolver& s = options_.cold_retry_after_warm_failure ? first_solver : solver_;
    solve_warm(s, network_->MakeWarmStart(condition), PlanStart::kNetwork);
  }
  const bool network_start = out->start == PlanStart::kNetwork;
  const bool retry = tried_warm && !warm_ok && options_.cold_retry_after_warm_failure &&
                     !cancel.load(std::memory_order_relaxed) && !left_network;
  if ((!tried_warm && !left_network) || retry) {
    // The cold recipe is the first start only in after_cold_failure with the network covering.
    LandingSolver& s = !retry && options_.network_after_cold_failure ? first_solver : solver_;
    r = s.Solve(condition, options_.cold_start);
    out->iterations += r.iterations;
    out->start = retry ? PlanStart::kColdFallback : PlanStart::kCold;
  }
  // A request without a warm plan whose cold recipe failed: retried from the network.
  bool network_fallback = false;
  if (!tried_warm && !left_network && !r.Ok() && two_starts && options_.network_after_cold_failure &&
      !cancel.load(std::memory_order_relaxed)) {
    solve_warm(solver_, network_->MakeWarmStart(condition), PlanStart::kNetworkFallback);
    network_fallback = true;
  }
  solver_.SetCancelFlag(nullptr);
  if (capped_) capped_->SetCancelFlag(nullptr);
  out->status = r.status;
  out->ok = r.Ok();
  if (cancel.load(std::memory_order_relaxed) && !out->ok) {
    out->message = "cancelled";
  } else if (left_network) {
    out->message = "cold after a network plan: ok";
  } else if (network_fallback) {
    out->message = warm_ok ? "cold failed, network ok"
                   : r.status == SolveStatus::kConverged ? "cold failed, network: plan check failed"
                                                         : "cold failed, network did not converge";
  } else if (tried_warm && !retry && out->start == PlanStart::kNetwork) {
    out->message = warm_ok ? "ok (network)"
                   : r.status == SolveStatus::kConverged ? "network start: plan check failed"
                                                         : "network start did not converge";
  } else if (tried_warm && !retry) {
    out->message = warm_ok ? "ok (warm)"
                   : r.status == SolveStatus::kConverged ? "warm solve: plan check failed"
                                                         : "warm solve did not converge";
  } else if (retry) {
    // The answer is the cold solve's; say that the warm one failed first.
    if (network_start) {
      out->message = out->ok ? "network start failed, cold ok"
                     : r.status == SolveStatus::kConverged
                         ? "network start failed, cold: plan check failed"
                         : "network start failed, cold did not converge";
    } else {
      out->message = out->ok ? "warm failed, cold ok"
                     : r.status == SolveStatus::kConverged ? "warm failed, cold: plan check failed"
                                                           : "warm failed, cold did not converge";
    }
  } else {
    out->message = out->ok ? "ok (cold)"
                   : r.status == SolveStatus::kConverged ? "plan check failed"
                                                         : SolveStatusName(r.status);
  }
  CopyPlan(r.plan, &out->plan);
  out->first_contact_knot = r.check.first_contact_knot;
  if (out->ok) {
    // Remember its primal-dual point: the next request's warm plan is likely this one.
    CachedSolve& c = cache_[cache_next_];
    cache_next_ = (cache_next_ + 1) % kMultiplierCache;
    c.result = std::move(r);
    c.start = out->start;
    c.valid = true;
  }
}

void PlanWorkerOptions::Validate() const {
  if (inject_failure_after < -1) {
    throw common::ConfigError("PlanWorkerOptions", "inject_failure_after",
                              "must be -1 (never) or a request index >= 0");
  }
}

PlanWorker::PlanWorker(std::unique_ptr<PlanSource> source, const PlanWorkerOptions& options)
    : source_(std::move(source)), options_(options) {
  if (!source_) throw common::ConfigError("PlanWorker", "source", "must not be null");
  options_.Validate();
  num_knots_ = source_->NumKnots();
  if (num_knots_ < 2) throw common::ConfigError("PlanWorker", "source", "needs >= 2 knots");
  pending_.warm = MakePlanBuffer(num_knots_);
  job_.warm = MakePlanBuffer(num_knots_);
  completed_.plan = MakePlanBuffer(num_knots_);
  scratch_.plan = MakePlanBuffer(num_knots_);
  warm_plan_ = MakePlanBuffer(num_knots_);
  {
    // The worker waits for the clock id before it takes its first job.
    std::lock_guard<std::mutex> lock(mutex_);
    thread_ = std::thread([this] { Loop(); });
    has_cpu_clock_ = pthread_getcpuclockid(thread_.native_handle(), &worker_cpu_clock_) == 0;
  }
}

PlanWorker::~PlanWorker() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    cancel_.store(true);
  }
  work_cv_.notify_all();
  done_cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

double PlanWorker::WorkerCpuNow() const noexcept {
  if (!has_cpu_clock_) return 0.0;
  timespec ts{};
  if (clock_gettime(worker_cpu_clock_, &ts) != 0) return 0.0;
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void PlanWorker::CancelStaleLocked() noexcept {
  if (running_id_ >= 0 && running_id_ != outstanding_id_) cancel_.store(true);
}

void PlanWorker::Loop() {
  for (;;) {
    bool injected = false;
    double cpu0 = 0.0;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      work_cv_.wait(lock, [this] { return stop_ || has_pending_; });
      if (stop_) return;
      job_.id = pending_.id;
      job_.index = pending_.index;
      job_.t_request = pending_.t_request;
      job_.condition = pending_.condition;
      job_.has_warm = pending_.has_warm;
      if (job_.has_warm) CopyPlan(pending_.warm, &job_.warm);
      has_pending_ = false;
      injected = options_.inject_failure_after >= 0 && job_.index >= options_.inject_failure_after;
      cpu0 = WorkerCpuNow();
      running_id_ = job_.id;
      running_cpu_start_ = cpu0;
      cancel_.store(false);
    }
    const Clock::time_point t0 = Clock::now();
    bool cancelled = false;
    if (injected) {
      scratch_.status = SolveStatus::kFailed;
      scratch_.ok = false;
      scratch_.iterations = 0;
      scratch_.warm_iterations = 0;
      scratch_.warm_started = false;
      scratch_.start = PlanStart::kNone;
      scratch_.message = "injected failure";
    } else {
      try {
        source_->Solve(job_.condition, job_.has_warm ? &job_.warm : nullptr, cancel_, &scratch_);
        if (scratch_.ok && !PlanHasKnots(scratch_.plan, num_knots_)) {
          scratch_.ok = false;
          scratch_.status = SolveStatus::kFailed;
          scratch_.message = "source returned a plan of the wrong size";
        }
      } catch (const std::exception&) {
        scratch_.ok = false;
        scratch_.status = SolveStatus::kFailed;
        scratch_.message = "source threw an exception";
      } catch (...) {
        scratch_.ok = false;
        scratch_.status = SolveStatus::kFailed;
        scratch_.message = "source threw an exception";
      }
      cancelled = cancel_.load();
    }
    const double wall = injected ? 0.0 : std::chrono::duration<double>(Clock::now() - t0).count();
    const double cpu = injected ? 0.0 : std::max(0.0, WorkerCpuNow() - cpu0);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      CopyResult(scratch_, &completed_);
      if (!PlanHasKnots(completed_.plan, num_knots_)) completed_.plan = MakePlanBuffer(num_knots_);
      completed_id_ = job_.id;
      completed_wall_time_ = wall;
      completed_cpu_time_ = cpu;
      completed_injected_ = injected;
      running_id_ = -1;
      ++solves_completed_;
      if (cancelled) ++solves_cancelled_;
    }
    done_cv_.notify_all();
  }
}

void PlanWorker::Reset() noexcept {
  std::lock_guard<std::mutex> lock(mutex_);
  has_pending_ = false;
  outstanding_id_ = -1;
  has_warm_ = false;
  run_requests_ = 0;
  CancelStaleLocked();
}

int PlanWorker::Request(double t, const FallCondition& condition) noexcept {
  const int id = next_id_++;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    pending_.id = id;
    pending_.index = run_requests_++;
    pending_.t_request = t;
    pending_.condition = condition;
    pending_.has_warm = has_warm_;
    if (has_warm_) CopyPlan(warm_plan_, &pending_.warm);
    has_pending_ = true;
    outstanding_id_ = id;
    outstanding_t_ = t;
    CancelStaleLocked();  // a solve of an older request is of no use any more
  }
  work_cv_.notify_one();
  return id;
}

void PlanWorker::Abandon() noexcept {
  std::lock_guard<std::mutex> lock(mutex_);
  outstanding_id_ = -1;
  has_pending_ = false;  // not started yet: never start it
  CancelStaleLocked();
}

int PlanWorker::SolvesCompleted() const noexcept {
  std::lock_guard<std::mutex> lock(mutex_);
  return solves_completed_;
}

int PlanWorker::SolvesCancelled() const noexcept {
  std::lock_guard<std::mutex> lock(mutex_);
  return solves_cancelled_;
}

void PlanWorker::Release(double t, PlanResponse* out) {
  out->request_id = outstanding_id_;
  out->t_request = outstanding_t_;
  out->t_release = t;
  out->solve_wall_time = completed_wall_time_;
  out->solve_cpu_time = completed_cpu_time_;
  out->injected_failure = completed_injected_;
  CopyResult(completed_, &out->result);
  if (completed_.ok) {
    CopyPlan(completed_.plan, &warm_plan_);
    has_warm_ = true;
  }
  outstanding_id_ = -1;
}

bool PlanWorker::Poll(double t, PlanResponse* out) noexcept { return PollImpl(t, out, false); }

bool PlanWorker::PollLocked(double t, PlanResponse* out) noexcept {
  return PollImpl(t, out, true);
}

bool PlanWorker::PollImpl(double t, PlanResponse* out, bool wait_for_lock) noexcept {
  if (outstanding_id_ < 0) return false;
  std::unique_lock<std::mutex> lock(mutex_, std::defer_lock);
  if (wait_for_lock) {
    lock.lock();
  } else if (!lock.try_lock()) {
    return false;  // the worker is copying: next poll
  }
  if (completed_id_ != outstanding_id_) return false;
  Release(t, out);
  return true;
}

bool PlanWorker::OutstandingFinished(double* cpu) const noexcept {
  if (outstanding_id_ < 0) return false;
  std::lock_guard<std::mutex> lock(mutex_);
  if (completed_id_ != outstanding_id_) return false;
  if (cpu != nullptr) *cpu = completed_cpu_time_;
  return true;
}

double PlanWorker::OutstandingCpuSoFar() const noexcept {
  if (outstanding_id_ < 0) return -1.0;
  std::lock_guard<std::mutex> lock(mutex_);
  if (completed_id_ == outstanding_id_) return completed_cpu_time_;
  if (running_id_ == outstanding_id_) return std::max(0.0, WorkerCpuNow() - running_cpu_start_);
  return 0.0;
}

bool PlanWorker::WaitForCompletion(double cpu_bound) noexcept {
  if (outstanding_id_ < 0) return false;
  const int id = outstanding_id_;
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    if (completed_id_ == id) return true;
    if (stop_) return false;
    if (running_id_ == id && WorkerCpuNow() - running_cpu_start_ > cpu_bound) return false;
    // The CPU clock has no notification: look again every 0.2 ms (or at the end of the solve).
    done_cv_.wait_for(lock, std::chrono::microseconds(200));
  }
}

}  // namespace landkit::solvers

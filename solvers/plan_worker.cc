#include "solvers/plan_worker.h"

#include <algorithm>
#include <cmath>
#include <exception>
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
  to->warm_started = from.warm_started;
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

const char* LatencyModeName(LatencyMode mode) {
  return mode == LatencyMode::kMeasured ? "measured" : "deterministic";
}

LatencyMode ParseLatencyMode(const std::string& name) {
  if (name == "deterministic") return LatencyMode::kDeterministic;
  if (name == "measured") return LatencyMode::kMeasured;
  throw common::ConfigError("latency mode", name, "expected deterministic or measured");
}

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
  if (cold_start == StartKind::kWarm) {
    throw common::ConfigError("IpoptPlanSourceOptions", "cold_start",
                              "must be cold or two-stage (a warm start needs a plan)");
  }
}

IpoptPlanSource::IpoptPlanSource(const plant::RobotModel& model,
                                 const IpoptPlanSourceOptions& options)
    : options_((options.Validate(), options)),
      solver_(model, plant::MakeSrbmParams(model), options.nlp, options.ipopt, options.check) {
  warm_.plan = MakePlanBuffer(options_.nlp.NumKnots());
}

void IpoptPlanSource::Solve(const FallCondition& condition, const LandingPlan* warm,
                            PlanSourceResult* out) {
  out->ok = false;
  out->iterations = 0;
  out->warm_started = false;
  out->status = SolveStatus::kFailed;
  try {
    ValidateCondition(condition);
  } catch (const common::ConfigError&) {
    out->message = "invalid fall condition";
    return;
  }
  LandingSolveResult r;
  bool have = false;
  if (options_.warm_start && warm != nullptr) {
    CopyPlan(*warm, &warm_.plan);
    r = solver_.Solve(condition, StartKind::kWarm, &warm_);
    out->iterations += r.iterations;
    out->warm_started = true;
    have = true;
    if (!r.Ok() && !options_.cold_retry_after_warm_failure) {
      out->message = r.status == SolveStatus::kConverged ? "warm solve: plan check failed"
                                                         : "warm solve did not converge";
    }
  }
  if (!have || (!r.Ok() && options_.cold_retry_after_warm_failure)) {
    r = solver_.Solve(condition, options_.cold_start);
    out->iterations += r.iterations;
  }
  out->status = r.status;
  out->ok = r.Ok();
  if (out->ok) {
    out->message = out->warm_started ? "ok" : "ok (cold)";
  } else if (r.status == SolveStatus::kConverged) {
    out->message = "plan check failed";
  } else {
    out->message = SolveStatusName(r.status);
  }
  CopyPlan(r.plan, &out->plan);
  out->first_contact_knot = r.check.first_contact_knot;
}

void PlanWorkerOptions::Validate() const {
  if (!std::isfinite(latency) || latency < 0.0) {
    throw common::ConfigError("PlanWorkerOptions", "latency", "must be finite and >= 0 s");
  }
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
  thread_ = std::thread([this] { Loop(); });
}

PlanWorker::~PlanWorker() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  work_cv_.notify_all();
  done_cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void PlanWorker::Loop() {
  for (;;) {
    bool injected = false;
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
    }
    const Clock::time_point t0 = Clock::now();
    if (injected) {
      scratch_.status = SolveStatus::kFailed;
      scratch_.ok = false;
      scratch_.iterations = 0;
      scratch_.warm_started = false;
      scratch_.message = "injected failure";
    } else {
      try {
        source_->Solve(job_.condition, job_.has_warm ? &job_.warm : nullptr, &scratch_);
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
    }
    const double wall = injected ? 0.0 : std::chrono::duration<double>(Clock::now() - t0).count();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      CopyResult(scratch_, &completed_);
      if (!PlanHasKnots(completed_.plan, num_knots_)) completed_.plan = MakePlanBuffer(num_knots_);
      completed_id_ = job_.id;
      completed_wall_time_ = wall;
      completed_injected_ = injected;
      ++solves_completed_;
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
  }
  outstanding_id_ = id;
  outstanding_t_ = t;
  outstanding_wall_ = Clock::now();
  work_cv_.notify_one();
  return id;
}

void PlanWorker::Abandon() noexcept { outstanding_id_ = -1; }

int PlanWorker::SolvesCompleted() const noexcept {
  std::lock_guard<std::mutex> lock(mutex_);
  return solves_completed_;
}

void PlanWorker::Release(double t, PlanResponse* out) {
  out->request_id = outstanding_id_;
  out->t_request = outstanding_t_;
  out->t_release = t;
  out->solve_wall_time = completed_wall_time_;
  out->injected_failure = completed_injected_;
  CopyResult(completed_, &out->result);
  if (completed_.ok) {
    CopyPlan(completed_.plan, &warm_plan_);
    has_warm_ = true;
  }
  outstanding_id_ = -1;
}

bool PlanWorker::Poll(double t, PlanResponse* out) noexcept {
  if (outstanding_id_ < 0) return false;
  const double elapsed_sim = t - outstanding_t_;
  std::unique_lock<std::mutex> lock(mutex_);
  const int id = outstanding_id_;
  if (options_.mode == LatencyMode::kDeterministic) {
    // Never before t_request + latency; at or after it, wait for the solve.
    if (elapsed_sim < options_.latency) return false;
    done_cv_.wait(lock, [&] { return stop_ || completed_id_ >= id; });
    if (completed_id_ != id) return false;
    Release(t, out);
    return true;
  }
  // Measured: the answer is due at t_request + wall time of the solve. While the simulation is
  // ahead of the wall clock since the request, wait until the wall clock catches up (or the
  // solve ends) so that the wall time is honoured in simulated time.
  if (completed_id_ < id) {
    const Clock::time_point due =
        outstanding_wall_ + std::chrono::duration_cast<Clock::duration>(
                                std::chrono::duration<double>(std::max(0.0, elapsed_sim)));
    done_cv_.wait_until(lock, due, [&] { return stop_ || completed_id_ >= id; });
  }
  if (completed_id_ != id) return false;
  if (elapsed_sim < completed_wall_time_) return false;
  Release(t, out);
  return true;
}

}  // namespace landkit::solvers

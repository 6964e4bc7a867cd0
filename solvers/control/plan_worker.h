// How landing plans reach the real-time loop: a PlanChannel is what the controller polls; the
// library's channel is PlanWorker, which solves in ONE worker thread (MUMPS is not thread-safe,
// ipopt_solver.h) and hands each answer over as soon as the solve has finished ("measured"
// latency: the solve's own wall time, what hardware sees).
//
// Real-time contract: Request(), Abandon() and Poll() run on the control thread and never wait
// for a solve. Poll() takes the worker's mutex with try_lock (when the worker holds it to copy a
// result, the answer is released at the next poll instead); Request() holds it for one plan copy.
// None of them allocates or throws.
//
// A simulation that wants a latency of its own choosing (a fixed one, or the solve's CPU time,
// so that runs do not depend on how loaded the machine is) wraps a PlanWorker in its own
// channel and decides when an answer is released; it may then have to wait for a solve, which
// it does between ticks with WaitForCompletion() (never inside Tick()). PlanWorker reports the
// solve's CPU time (the worker thread's CPU clock) for that purpose, also while the solve runs.
//
// Only one request is outstanding at a time. Request() abandons any earlier unreleased one; the
// worker solves one request at a time, and a request not yet started is replaced by a newer one.
// An abandoned or superseded solve that is running is cancelled: the source gets a cancel flag
// it is expected to check (IpoptPlanSource stops Ipopt at its next iteration) and the answer is
// discarded.
//
// Warm start: a request carries a snapshot (taken at Request time) of the last RELEASED plan that
// passed its check, so the chain of warm starts depends only on what the control thread saw.
// What a source does with it is the source's business (IpoptPlanSource: the re-plan warm start
// of landing_solver.h, MakeReplanWarmStart: that plan re-anchored to the new initial state,
// with the multipliers of the solve that produced it). Every answer says how its solve started
// (PlanStart), so a cold solve after a failed warm one is never mistaken for a warm answer.
//
// Failure injection (tests): requests with index >= inject_failure_after (0-based, counted from
// construction or the last Reset, -1 = never) are answered with a failure without calling the source.
//
// Allocation and threads: construction allocates every buffer (plans sized to the source's knot
// count) and starts the thread. The source runs on the worker thread only; it may allocate;
// exceptions it throws are caught and reported as failed solves.
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <time.h>

#include "plant/robot_model.h"
#include "plant/srbm.h"
#include "plant/srbm_params.h"
#include "solvers/planning/ipopt_solver.h"
#include "solvers/planning/landing_nlp.h"
#include "solvers/planning/landing_solver.h"
#include "solvers/planning/plan_checker.h"
#include "solvers/planning/warmstart/network_warm_start.h"
#include "toolkit/common/enum_names.h"

namespace landkit::solvers {

// How the solve behind an answer started.
enum class PlanStart {
  kNone,          // no solve ran (injected failure, invalid condition, source exception)
  kCold,          // no warm plan (first request, or warm starts off): the cold recipe
  kWarm,          // previous plan re-anchored to the new condition, with its multipliers
  kWarmPrimal,    // previous plan re-anchored, without multipliers (none known for that plan)
  kColdFallback,  // the warm solve failed; the answer is the cold retry's
  kNetwork,       // no warm plan: a primal start from the warm-start network's prediction
  kNetworkFallback,  // no warm plan, the cold recipe failed; the answer is the network start's
};
inline constexpr common::EnumSpelling<PlanStart> kPlanStartNames[] = {
    {PlanStart::kNone, "none"},
    {PlanStart::kCold, "cold"},
    {PlanStart::kWarm, "warm"},
    {PlanStart::kWarmPrimal, "warm_primal"},
    {PlanStart::kColdFallback, "cold_fallback"},
    {PlanStart::kNetwork, "network"},
    {PlanStart::kNetworkFallback, "network_fallback"},
};
const char* PlanStartName(PlanStart start);  // kPlanStartNames

// What a source returns for one condition. The plan buffers are sized once (MakePlanBuffer) and
// overwritten in place.
struct PlanSourceResult {
  SolveStatus status = SolveStatus::kFailed;
  bool ok = false;          // converged and the independent plan check passed
  int iterations = 0;       // Ipopt iterations over all stages and retries
  int warm_iterations = 0;  // of them, the warm attempt's (0 without one)
  bool warm_started = false;  // a warm solve was attempted (start kWarm, kWarmPrimal, kColdFallback)
  PlanStart start = PlanStart::kNone;
  const char* message = "";  // static string
  LandingPlan plan;          // physical units, the NLP's frame (knot 0 at t = 0, ground z = 0)
  std::array<int, plant::kNumLegs> first_contact_knot{{-1, -1, -1, -1}};  // interval, -1 never
};

// A landing-plan solver as the worker sees it. Called from the worker thread only.
class PlanSource {
 public:
  virtual ~PlanSource() = default;
  virtual int NumKnots() const = 0;
  // Solves for `condition`; `warm` is the last released feasible plan (nullptr if none).
  // Must fill out->plan with NumKnots() knots whenever out->ok. May allocate and throw.
  // `cancel` becomes true when the answer can no longer be used (abandoned or superseded
  // request, shutdown): a source should check it and return early (any result; it is dropped).
  virtual void Solve(const FallCondition& condition, const LandingPlan* warm,
                     const std::atomic<bool>& cancel, PlanSourceResult* out) = 0;
};

// A LandingPlan with every matrix allocated for `num_knots` knots (zeros).
LandingPlan MakePlanBuffer(int num_knots);

// The real source: a LandingSolver (Ipopt + MUMPS), reused across solves.
struct IpoptPlanSourceOptions {
  LandingNlpOptions nlp;
  IpoptOptions ipopt = LandingIpoptDefaults();  // wall_time_budget: per Solve() call
  PlanCheckOptions check;
  StartKind cold_start = StartKind::kTwoStage;  // without a warm plan (measured reliable)
  bool warm_start = true;                       // re-plans warm-start from the last released plan
  bool cold_retry_after_warm_failure = true;    // a failed warm solve is retried cold
  // Weights file of a warm-start network (warmstart/network_warm_start.h); empty: none. With
  // one, a request without a warm plan (the first of a fall) whose condition the network
  // covers (NetworkWarmStart::Covers: inside its training ranges) starts from the network's
  // prediction instead of cold_start (PlanStart::kNetwork); a failed network start is retried
  // with cold_start like a failed warm one (kColdFallback, if cold_retry_after_warm_failure).
  std::string warm_start_network;
  // true: the network is not the first start but the retry of a request without a warm plan
  // whose cold_start solve failed (PlanStart::kNetworkFallback), so it only adds plans.
  bool network_after_cold_failure = false;
  // Iteration cap of the first of a first plan's two starts, so that the second begins sooner:
  // with a network that covers the condition and a request without a warm plan, the first
  // start (cold_start with network_after_cold_failure, else the network's when
  // cold_retry_after_warm_failure) runs with Ipopt's max_iter = this in each of its stages (two
  // for two_stage), the second start with ipopt.max_iter. 0 (or >= ipopt.max_iter) = no cap. A
  // request the network does not cover has one start and is never capped.
  int first_attempt_max_iter = 0;
  // The request after a plan of this source that came from the network's start (kNetwork) is
  // solved with cold_start (start kCold, message "cold after a network plan: ok"), and only if
  // that fails warm from the network's plan as usual: the fast network plan bridges the time
  // until the cold recipe's plan, whose optimum lands more drops, and later re-plans are warm
  // from that one.
  bool cold_after_network = false;
  // Lower bound of the plans' knee angles (rad): the robot model's optimizer limit
  // (RobotModel::nlp_q_min, 0 = a straight leg) is raised to it when it is larger. A plan may
  // otherwise put a leg down nearly straight (the leg-length limit is the straight leg's, and a
  // force along a straight leg costs no torque), and a straight leg cannot absorb an impact.
  double knee_angle_min = 0.0;
  void Validate() const;                        // throws common::ConfigError
};

class IpoptPlanSource final : public PlanSource {
 public:
  // Builds the NLPs (allocates); throws common::ConfigError for invalid options.
  IpoptPlanSource(const plant::RobotModel& model, const IpoptPlanSourceOptions& options);
  int NumKnots() const override { return options_.nlp.NumKnots(); }
  // ok = LandingSolveResult::Ok(). With a warm plan (and options.warm_start) the solve starts
  // from MakeReplanWarmStart(warm, condition, shift 0): the plan re-anchored to the condition's
  // initial state, with the multipliers of this source's solve that produced `warm` if it is one
  // of its last kMultiplierCache ok answers (start kWarm), else without (kWarmPrimal). A warm
  // solve that is not ok is retried cold if enabled (start kColdFallback, iterations summed,
  // warm_iterations the warm part's; the message says "warm failed, cold ok" or names both).
  // Without a warm plan and with a network that covers the condition, the first of the two
  // starts (cold_start then the network, kNetworkFallback, or the reverse, kColdFallback) runs
  // with max_iter options.first_attempt_max_iter when that is set (a second LandingSolver built
  // with those options); iterations count both starts, warm_iterations the network's.
  // An invalid condition (ValidateCondition) is reported as kFailed. `cancel` stops Ipopt at its
  // next iteration (reported as kFailed, "cancelled").
  void Solve(const FallCondition& condition, const LandingPlan* warm,
             const std::atomic<bool>& cancel, PlanSourceResult* out) override;

 private:
  static constexpr int kMultiplierCache = 4;
  // An ok answer of this source with its primal-dual point (the plan as returned).
  struct CachedSolve {
    bool valid = false;
    PlanStart start = PlanStart::kNone;
    LandingSolveResult result;
  };
  const CachedSolve* FindCached(const LandingPlan& plan) const;

  IpoptPlanSourceOptions options_;
  plant::SrbmParams srbm_;
  LandingSolver solver_;
  std::unique_ptr<NetworkWarmStart> network_;  // with options.warm_start_network only
  // options.ipopt with max_iter = first_attempt_max_iter (with a network and a cap only).
  std::unique_ptr<LandingSolver> capped_;
  std::array<CachedSolve, kMultiplierCache> cache_;
  int cache_next_ = 0;
  LandingSolveResult previous_;  // scratch: a warm plan without cached multipliers
};

struct PlanWorkerOptions {
  int inject_failure_after = -1; // request index from which every solve "fails"; -1 never
  void Validate() const;         // throws common::ConfigError
};

// A released answer to a request (control-thread copy).
struct PlanResponse {
  int request_id = -1;
  double t_request = 0.0;        // s, simulated time of the request
  double t_release = 0.0;        // s, simulated time of the Poll that released it
  double solve_wall_time = 0.0;  // s, real time the source took (0 for an injected failure)
  double solve_cpu_time = 0.0;   // s, CPU time of the worker thread during the solve
  bool injected_failure = false;
  PlanSourceResult result;
};

// What the landing controller polls for plans (see the contract above).
class PlanChannel {
 public:
  virtual ~PlanChannel() = default;
  // Forgets the warm plan and abandons any request (a new run). No allocation.
  virtual void Reset() noexcept = 0;
  // Issues a request at simulated time t; abandons the outstanding one. Returns its id (>= 0).
  virtual int Request(double t, const FallCondition& condition) noexcept = 0;
  // Abandons the outstanding request (request timeout, touchdown): its solve is cancelled.
  virtual void Abandon() noexcept = 0;
  virtual bool Outstanding() const noexcept = 0;
  virtual int OutstandingId() const noexcept = 0;
  virtual double OutstandingRequestTime() const noexcept = 0;
  // Releases the outstanding request's answer into *out if it is due at simulated time t.
  // Returns true when *out was written. Never waits for a solve; no allocation.
  virtual bool Poll(double t, PlanResponse* out) noexcept = 0;
  virtual int NumKnots() const noexcept = 0;
};

class PlanWorker final : public PlanChannel {
 public:
  // Takes ownership of the source, allocates the buffers, starts the worker thread.
  // Throws common::ConfigError for invalid options or a null source.
  PlanWorker(std::unique_ptr<PlanSource> source, const PlanWorkerOptions& options);
  // Cancels a solve in progress, stops the thread and joins it.
  ~PlanWorker() override;
  PlanWorker(const PlanWorker&) = delete;
  PlanWorker& operator=(const PlanWorker&) = delete;

  void Reset() noexcept override;
  int Request(double t, const FallCondition& condition) noexcept override;
  void Abandon() noexcept override;
  bool Outstanding() const noexcept override { return outstanding_id_ >= 0; }
  int OutstandingId() const noexcept override { return outstanding_id_; }
  double OutstandingRequestTime() const noexcept override { return outstanding_t_; }
  // Measured latency: the answer is released at the first poll after its solve finished.
  bool Poll(double t, PlanResponse* out) noexcept override;
  int NumKnots() const noexcept override { return num_knots_; }

  // For simulation channels (control thread, outside the real-time path):
  // True once the outstanding request's solve has finished; *cpu = its CPU time (s).
  bool OutstandingFinished(double* cpu) const noexcept;
  // CPU time the outstanding request's solve has used so far (0 while it waits to start; its
  // total once finished); -1 without an outstanding request.
  double OutstandingCpuSoFar() const noexcept;
  // Poll() that waits for the mutex instead of giving up (so a simulation's release does not
  // depend on the worker's timing); still never waits for a solve.
  bool PollLocked(double t, PlanResponse* out) noexcept;
  // Blocks until the outstanding request's solve finished (true) or its CPU time exceeds
  // cpu_bound (false; pass infinity to wait for the end). False at once without a request.
  bool WaitForCompletion(double cpu_bound) noexcept;

  const PlanWorkerOptions& options() const noexcept { return options_; }
  // Number of answers the source computed (abandoned ones included).
  int SolvesCompleted() const noexcept;
  // Solves stopped through the cancel flag (the source returned while it was set).
  int SolvesCancelled() const noexcept;

 private:
  using Clock = std::chrono::steady_clock;
  struct Job {
    int id = -1;
    int index = 0;  // request index within the run (failure injection)
    double t_request = 0.0;
    FallCondition condition;
    bool has_warm = false;
    LandingPlan warm;
  };
  void Loop();
  double WorkerCpuNow() const noexcept;
  bool PollImpl(double t, PlanResponse* out, bool wait_for_lock) noexcept;
  // Copies the completed answer into *out (mutex held) and updates the warm plan.
  void Release(double t, PlanResponse* out);
  // Sets the cancel flag if the running job is not the outstanding request (mutex held).
  void CancelStaleLocked() noexcept;

  std::unique_ptr<PlanSource> source_;
  PlanWorkerOptions options_;
  int num_knots_ = 0;

  mutable std::mutex mutex_;
  std::condition_variable work_cv_, done_cv_;
  bool stop_ = false;
  bool has_pending_ = false;
  Job pending_;                      // guarded by mutex_
  int running_id_ = -1;              // guarded by mutex_: id of the job being solved
  double running_cpu_start_ = 0.0;   // guarded by mutex_: worker CPU clock at its start
  int completed_id_ = -1;            // guarded by mutex_
  double completed_wall_time_ = 0.0; // guarded by mutex_
  double completed_cpu_time_ = 0.0;  // guarded by mutex_
  bool completed_injected_ = false;  // guarded by mutex_
  PlanSourceResult completed_;       // guarded by mutex_
  int solves_completed_ = 0;         // guarded by mutex_
  int solves_cancelled_ = 0;         // guarded by mutex_
  std::atomic<bool> cancel_{false};  // set by the control thread, read by the source
  clockid_t worker_cpu_clock_{};     // the worker thread's CPU clock (set before it runs a job)
  bool has_cpu_clock_ = false;

  // Worker-thread only.
  Job job_;
  PlanSourceResult scratch_;

  // Control-thread only.
  int next_id_ = 0;
  int run_requests_ = 0;  // requests since the last Reset
  int outstanding_id_ = -1;
  double outstanding_t_ = 0.0;
  bool has_warm_ = false;
  LandingPlan warm_plan_;

  std::thread thread_;  // last: started after every member is built
};

}  // namespace landkit::solvers

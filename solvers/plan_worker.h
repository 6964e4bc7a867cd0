// The plan latency model of the real-time landing loop (DESIGN.md §4 "Real-time loop"): landing
// plans are solved in ONE worker thread (MUMPS is not thread-safe, ipopt_solver.h) and handed to
// the control thread with a latency that is either fixed or the solve's real wall time.
//
// Latency modes:
//   kDeterministic  a plan requested at simulated time t is released at the first Poll with
//                   simulated time >= t + latency (default 0.1 s, the paper's ≈10 Hz), never
//                   earlier. The solve runs in the worker thread while the simulation goes on;
//                   if it has not finished when its release time comes, Poll WAITS for it. So the
//                   result and the release time depend only on simulated time and the inputs,
//                   not on the machine's speed: sweeps are reproducible. (The wait happens in
//                   simulated time only; it is the price of reproducibility and the reason this
//                   mode is for simulation, not hardware.)
//   kMeasured       a plan requested at t is released at t + w, w the solve's real wall time.
//                   Poll waits only while the simulation runs ahead of the wall clock since the
//                   request (so w is honoured in simulated time); on hardware (simulated time =
//                   wall time) it never waits.
//
// Only one request is outstanding at a time. Request() abandons any earlier unreleased one
// (its result, when the worker finishes it, is discarded); the worker solves one request at a
// time, and a request not yet started is replaced by a newer one.
//
// Warm start: a request carries a snapshot (taken at Request time) of the last RELEASED plan that
// passed its check, so the chain of warm starts depends only on what the control thread saw —
// deterministic in kDeterministic mode. What a source does with it is the source's business
// (IpoptPlanSource: warm solve from it, DESIGN.md §4: re-plans after 0.1 s of flight 2–3× faster).
//
// Failure injection (tests): requests with index >= inject_failure_after (0-based, counted from
// construction or the last Reset, -1 = never) are answered with a failure without calling the source.
//
// Allocation and threads: construction allocates every buffer (plans sized to the source's knot
// count) and starts the thread. Request(), Abandon() and Poll() run on the control thread, take a
// mutex, copy fixed-size data and never allocate or throw. The source runs on the worker thread
// only; it may allocate; exceptions it throws are caught and reported as failed solves.
#pragma once

#include <array>
#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "plant/robot_model.h"
#include "plant/srbm.h"
#include "solvers/ipopt_solver.h"
#include "solvers/landing_nlp.h"
#include "solvers/landing_solver.h"
#include "solvers/plan_checker.h"

namespace landkit::solvers {

enum class LatencyMode { kDeterministic, kMeasured };
const char* LatencyModeName(LatencyMode mode);  // "deterministic", "measured"
// Throws common::ConfigError for anything else.
LatencyMode ParseLatencyMode(const std::string& name);

// What a source returns for one condition. The plan buffers are sized once (MakePlanBuffer) and
// overwritten in place.
struct PlanSourceResult {
  SolveStatus status = SolveStatus::kFailed;
  bool ok = false;          // converged and the independent plan check passed
  int iterations = 0;       // Ipopt iterations over all stages and retries
  bool warm_started = false;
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
  virtual void Solve(const FallCondition& condition, const LandingPlan* warm,
                     PlanSourceResult* out) = 0;
};

// A LandingPlan with every matrix allocated for `num_knots` knots (zeros).
LandingPlan MakePlanBuffer(int num_knots);

// The real source: a LandingSolver (Ipopt + MUMPS), reused across solves.
struct IpoptPlanSourceOptions {
  LandingNlpOptions nlp;
  IpoptOptions ipopt = LandingIpoptDefaults();  // wall_time_budget: per Solve() call
  PlanCheckOptions check;
  StartKind cold_start = StartKind::kTwoStage;  // without a warm plan (measured reliable)
  bool warm_start = true;                       // warm-start from the previous released plan
  bool cold_retry_after_warm_failure = true;    // a failed warm solve is retried cold
  void Validate() const;                        // throws common::ConfigError
};

class IpoptPlanSource final : public PlanSource {
 public:
  // Builds the NLPs (allocates); throws common::ConfigError for invalid options.
  IpoptPlanSource(const plant::RobotModel& model, const IpoptPlanSourceOptions& options);
  int NumKnots() const override { return options_.nlp.NumKnots(); }
  // ok = LandingSolveResult::Ok(). A warm solve that is not ok is retried cold if enabled
  // (iterations summed). An invalid condition (ValidateCondition) is reported as kFailed.
  void Solve(const FallCondition& condition, const LandingPlan* warm,
             PlanSourceResult* out) override;

 private:
  IpoptPlanSourceOptions options_;
  LandingSolver solver_;
  LandingWarmStart warm_;
};

struct PlanWorkerOptions {
  LatencyMode mode = LatencyMode::kDeterministic;
  double latency = 0.1;          // s, kDeterministic only
  int inject_failure_after = -1; // request index from which every solve "fails"; -1 never
  void Validate() const;         // throws common::ConfigError
};

// A released answer to a request (control-thread copy).
struct PlanResponse {
  int request_id = -1;
  double t_request = 0.0;        // s, simulated time of the request
  double t_release = 0.0;        // s, simulated time of the Poll that released it
  double solve_wall_time = 0.0;  // s, real time the source took (0 for an injected failure)
  bool injected_failure = false;
  PlanSourceResult result;
};

class PlanWorker {
 public:
  // Takes ownership of the source, allocates the buffers, starts the worker thread.
  // Throws common::ConfigError for invalid options or a null source.
  PlanWorker(std::unique_ptr<PlanSource> source, const PlanWorkerOptions& options);
  // Stops the thread; waits for a solve in progress to finish (bounded by the source's budget).
  ~PlanWorker();
  PlanWorker(const PlanWorker&) = delete;
  PlanWorker& operator=(const PlanWorker&) = delete;

  // Forgets the warm plan and abandons any request (a new run). No allocation.
  void Reset() noexcept;
  // Issues a request at simulated time t; abandons the outstanding one. Returns its id (>= 0).
  int Request(double t, const FallCondition& condition) noexcept;
  // Abandons the outstanding request (e.g. after the request timeout).
  void Abandon() noexcept;
  bool Outstanding() const noexcept { return outstanding_id_ >= 0; }
  int OutstandingId() const noexcept { return outstanding_id_; }
  double OutstandingRequestTime() const noexcept { return outstanding_t_; }
  // Releases the outstanding request's answer into *out if it is due at simulated time t (see
  // the latency modes above; may wait). Returns true when *out was written. No allocation.
  bool Poll(double t, PlanResponse* out) noexcept;

  const PlanWorkerOptions& options() const noexcept { return options_; }
  int NumKnots() const noexcept { return num_knots_; }
  // Number of answers the source computed (abandoned ones included).
  int SolvesCompleted() const noexcept;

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
  // Copies the completed answer into *out (mutex held) and updates the warm plan.
  void Release(double t, PlanResponse* out);

  std::unique_ptr<PlanSource> source_;
  PlanWorkerOptions options_;
  int num_knots_ = 0;

  mutable std::mutex mutex_;
  std::condition_variable work_cv_, done_cv_;
  bool stop_ = false;
  bool has_pending_ = false;
  Job pending_;                      // guarded by mutex_
  int completed_id_ = -1;            // guarded by mutex_
  double completed_wall_time_ = 0.0; // guarded by mutex_
  bool completed_injected_ = false;  // guarded by mutex_
  PlanSourceResult completed_;       // guarded by mutex_
  int solves_completed_ = 0;         // guarded by mutex_

  // Worker-thread only.
  Job job_;
  PlanSourceResult scratch_;

  // Control-thread only.
  int next_id_ = 0;
  int run_requests_ = 0;  // requests since the last Reset
  int outstanding_id_ = -1;
  double outstanding_t_ = 0.0;
  Clock::time_point outstanding_wall_;
  bool has_warm_ = false;
  LandingPlan warm_plan_;

  std::thread thread_;  // last: started after every member is built
};

}  // namespace landkit::solvers

#include "analyses/closed_loop.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <limits>

#include "toolkit/common/error.h"

namespace landkit::analyses {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

}  // namespace

LandingControllerProbe::LandingControllerProbe(solvers::LandingController& controller,
                                               SimulatedLatencyChannel* latency)
    : controller_(controller), latency_(latency) {
  for (auto p : {solvers::LandingPhase::kAirborne, solvers::LandingPhase::kStance,
                 solvers::LandingPhase::kFinal, solvers::LandingPhase::kFallback}) {
    // Phase() indexes this list by the enum's value.
    names_.resize(std::max<std::size_t>(names_.size(), static_cast<std::size_t>(p) + 1));
    names_[static_cast<std::size_t>(p)] = solvers::LandingPhaseName(p);
  }
  buffer_.reserve(256);
}

double LandingControllerProbe::BeforeTick(double t) {
  return latency_ != nullptr ? latency_->AwaitDue(t) : 0.0;
}

int LandingControllerProbe::Phase() const { return static_cast<int>(controller_.Phase()); }

bool LandingControllerProbe::DesiredForces(
    std::array<Eigen::Vector3d, plant::kNumLegs>* f) const {
  const solvers::LandingPhase ph = controller_.Phase();
  if (ph != solvers::LandingPhase::kStance && ph != solvers::LandingPhase::kFinal) return false;
  const solvers::WbcCommand& cmd = controller_.LastWbcCommand();
  const solvers::StanceMask& stance = controller_.Stance();
  for (int leg = 0; leg < plant::kNumLegs; ++leg)
    (*f)[leg] = stance[leg] ? cmd.f_plan_W[leg] : Eigen::Vector3d::Zero();
  return true;
}

bool LandingControllerProbe::SolvedForces(
    std::array<Eigen::Vector3d, plant::kNumLegs>* f) const {
  const solvers::LandingPhase ph = controller_.Phase();
  if (ph != solvers::LandingPhase::kStance && ph != solvers::LandingPhase::kFinal) return false;
  *f = controller_.LastWbcOutput().f_W;
  return true;
}

void LandingControllerProbe::DrainEvents(std::vector<LoopEvent>* out) {
  buffer_.clear();
  events_lost_ = controller_.DrainEvents(&buffer_);
  using T = solvers::ControllerEventType;
  for (const solvers::ControllerEvent& c : buffer_) {
    LoopEvent e;
    e.t = c.t;
    e.source = "controller";
    e.message = c.message;
    switch (c.type) {
      case T::kPhaseChange:
        e.type = "phase_change";
        e.from = solvers::LandingPhaseName(c.from);
        e.to = solvers::LandingPhaseName(c.to);
        break;
      case T::kPlanRequest: {
        e.type = "plan_request";
        e.request_id = c.request_id;
        e.t_request = c.t;
        char buf[200];
        std::snprintf(buf, sizeof(buf), "rpy (%.3f %.3f %.3f) omega_B (%.3f %.3f %.3f) v_W (%.3f %.3f %.3f)",
                      c.rpy.x(), c.rpy.y(), c.rpy.z(), c.omega_B.x(), c.omega_B.y(),
                      c.omega_B.z(), c.v_W.x(), c.v_W.y(), c.v_W.z());
        e.message = buf;
        break;
      }
      case T::kPlanReleased:
        e.type = "plan_released";
        e.request_id = c.request_id;
        e.t_request = c.t_request;
        e.latency = c.latency;
        e.solve_wall_time = c.solve_wall_time;
        e.solve_cpu_time = c.solve_cpu_time;
        if (c.plan_used) e.joint_jump = c.joint_jump;
        e.status = c.injected_failure ? "injected_failure" : solvers::SolveStatusName(c.status);
        e.iterations = c.iterations;
        e.start = solvers::PlanStartName(c.start);
        e.warm_iterations = c.warm_iterations;
        e.plan_ok = c.plan_ok ? 1 : 0;
        e.plan_used = c.plan_used ? 1 : 0;
        break;
      case T::kPlanAbandoned:
        e.type = "plan_abandoned";
        e.request_id = c.request_id;
        e.t_request = c.t_request;
        break;
      case T::kTouchdown:
        e.type = "touchdown_detected";
        e.leg = c.leg;
        break;
      case T::kWbcFailure:
        e.type = "wbc_failure";
        break;
      case T::kInvalidEstimate:
        e.type = "invalid_estimate";
        break;
      case T::kFault:
        e.type = "fault";
        break;
      case T::kNoPlanLanding:
        e.type = "no_plan_landing";
        no_plan_ = true;
        break;
      case T::kMpcFailure:
        e.type = "mpc_failure";
        break;
    }
    out->push_back(std::move(e));
  }
}

QDesSteps CommandedQDesSteps(const ClosedLoopResult& r) {
  std::vector<double> switch_times;
  bool first = true;
  for (const LoopEvent& e : r.events) {
    if (e.type != "plan_released") continue;
    if (!first && e.plan_used == 1) switch_times.push_back(e.t);
    first = false;
  }
  const int airborne = 0;  // LandingControllerProbe: phase index of the airborne phase
  // A step's row is stamped at the end of the step: the tick at the release time t_s is the
  // first ticked row stamped after t_s.
  QDesSteps out;
  int prev = -1;
  std::size_t next_switch = 0;
  for (std::size_t i = 0; i < r.steps.size() && i < r.record.samples.size(); ++i) {
    if (!r.steps[i].ticked) continue;
    const double t = r.record.samples[i].t;
    bool at_switch = false;
    while (next_switch < switch_times.size() && switch_times[next_switch] < t - 1e-9) {
      at_switch = true;
      ++next_switch;
    }
    if (prev >= 0 && r.steps[i].phase == airborne) {
      const double step = (r.steps[i].q_des - r.steps[prev].q_des).cwiseAbs().maxCoeff();
      out.airborne = std::max(out.airborne, step);
      if (at_switch) out.at_switch = std::max(out.at_switch, step);
    }
    prev = static_cast<int>(i);
  }
  return out;
}

double MaxQDesStepAtPlanSwitch(const ClosedLoopResult& r) { return CommandedQDesSteps(r).at_switch; }

double FirstGroundContactTime(const ClosedLoopResult& r) {
  for (const sim::RunSample& s : r.record.samples) {
    bool any = s.trunk_contact;
    for (int leg = 0; leg < plant::kNumLegs; ++leg) any = any || s.foot_contact[leg] || s.knee_contact[leg];
    if (any) return s.t;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

TouchdownDetectionStats AnalyzeTouchdownDetection(const std::vector<LoopEvent>& events) {
  TouchdownDetectionStats st;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  st.t_contact.fill(nan);
  st.t_detected.fill(nan);
  st.delay.fill(nan);
  for (const LoopEvent& e : events) {
    if (e.type == "plan_released" && std::isfinite(e.joint_jump))
      st.max_plan_switch_jump = std::max(st.max_plan_switch_jump, e.joint_jump);
    if (e.leg < 0 || e.leg >= plant::kNumLegs) continue;
    if (e.type == "touchdown" && std::isnan(st.t_contact[e.leg])) st.t_contact[e.leg] = e.t;
    if (e.type == "touchdown_detected" && std::isnan(st.t_detected[e.leg]))
      st.t_detected[e.leg] = e.t;
  }
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    const double c = st.t_contact[leg], d = st.t_detected[leg];
    // Both are stamped at the end of the step / the tick at which they were seen: a detection
    // at the same time as the contact saw that step's contact.
    if (std::isfinite(d) && (std::isnan(c) || d < c - 1e-9)) {
      ++st.false_detections;
    } else if (std::isfinite(c) && std::isnan(d)) {
      ++st.missed;
    } else if (std::isfinite(c)) {
      st.delay[leg] = d - c;
    }
  }
  return st;
}

void ClosedLoopOptions::Validate() const {
  if (control_divider < 1)
    throw common::ConfigError("ClosedLoopOptions", "control_divider", "must be >= 1");
  if (!std::isfinite(duration) || duration <= 0.0)
    throw common::ConfigError("ClosedLoopOptions", "duration", "must be finite and > 0 s");
  outcome.Validate();
  estimate_error.Validate("ClosedLoopOptions");
}

double ClosedLoopResult::RealTimeFactor() const {
  if (record.samples.empty() || loop_wall_time <= 0.0) return 0.0;
  return record.samples.back().t / loop_wall_time;
}

ClosedLoopResult RunClosedLoop(const plant::RobotModel& model, sim::World& world,
                               plant::Controller& controller, ControllerProbe* probe,
                               const ClosedLoopOptions& options) {
  options.Validate();
  ClosedLoopResult res;
  SinglePhaseProbe default_probe(std::string(controller.Name()));
  ControllerProbe& pr = probe != nullptr ? *probe : default_probe;
  res.phase_names = pr.PhaseNames();
  res.has_desired_forces = pr.HasDesiredForces();

  const int steps = static_cast<int>(std::lround(options.duration / world.TimeStep()));
  res.record.samples.reserve(steps);
  res.steps.reserve(steps);
  res.events.reserve(64);
  const double nan = std::numeric_limits<double>::quiet_NaN();

  std::array<bool, plant::kNumLegs> touched{};
  plant::ControllerStatus last_status = plant::ControllerStatus::kOk;
  plant::JointCommand command;
  std::array<Eigen::Vector3d, plant::kNumLegs> f_des{}, f_qp{};
  bool has_f_des = false, has_f_qp = false;
  double last_tick_wall = 0.0;
  EstimateError estimate_error(options.estimate_error);
  const bool perturb_estimate = options.estimate_error.Active();
  bool foot_touched = false;  // ground truth, for the frozen-while-airborne estimate

  const Clock::time_point loop_start = Clock::now();
  for (int i = 0; i < steps; ++i) {
    const bool tick = i % options.control_divider == 0;
    if (tick) {
      plant::ControllerInput in = world.Sense();
      if (perturb_estimate) estimate_error.Apply(&in, foot_touched);
      if (i == 0) controller.Reset(in);
      res.plan_wait_wall_time += pr.BeforeTick(in.t);
      const Clock::time_point t0 = Clock::now();
      const plant::ControllerOutput out = controller.Tick(in);
      const double dt = Seconds(Clock::now() - t0);
      last_tick_wall = dt;
      res.tick_wall_time += dt;
      res.max_tick_wall_time = std::max(res.max_tick_wall_time, dt);
      ++res.ticks;
      if (out.status == plant::ControllerStatus::kFallback) ++res.ticks_fallback;
      if (out.status == plant::ControllerStatus::kFault) ++res.ticks_fault;
      command = out.command;
      pr.DrainEvents(&res.events);
      if (out.status != last_status || i == 0) {
        if (out.status != plant::ControllerStatus::kOk || i > 0) {
          LoopEvent e;
          e.t = in.t;
          e.type = "controller_status";
          e.source = "controller";
          e.status = plant::ControllerStatusName(out.status);
          e.message = std::string(out.message);
          res.events.push_back(std::move(e));
        }
        last_status = out.status;
      }
      has_f_des = pr.DesiredForces(&f_des);
      has_f_qp = pr.SolvedForces(&f_qp);
    }
    const sim::WorldState& before = world.State();
    const plant::JointVector tau_cmd = plant::EvaluateJointCommand(command, before.q, before.qd);
    StepLog log;
    log.tau_cmd = tau_cmd;
    log.tau_ff = command.tau_ff;
    log.q_des = command.q_des;
    for (int leg = 0; leg < plant::kNumLegs; ++leg)
      log.f_des[leg] = has_f_des ? f_des[leg] : Eigen::Vector3d::Constant(nan);
    for (int leg = 0; leg < plant::kNumLegs; ++leg)
      log.f_qp[leg] = has_f_qp ? f_qp[leg] : Eigen::Vector3d::Constant(nan);
    log.phase = pr.Phase();
    log.status = last_status;
    log.ticked = tick;
    log.tick_wall_time = tick ? last_tick_wall : 0.0;

    if (world.Step(tau_cmd) != sim::StepStatus::kOk) {
      res.record.diverged = true;
      break;
    }
    const sim::WorldState& s = world.State();
    const sim::ContactReport& c = world.Contacts();
    res.record.samples.push_back(sim::MakeSample(s, c, world.AppliedTorque()));
    res.steps.push_back(log);
    for (int leg = 0; leg < plant::kNumLegs; ++leg) {
      if (c.foot_contact[leg] && !touched[leg]) {
        touched[leg] = true;
        foot_touched = true;
        LoopEvent e;
        e.t = s.t;
        e.type = "touchdown";
        e.source = "world";
        e.leg = leg;
        e.message = "first foot contact (ground truth)";
        res.events.push_back(std::move(e));
      }
    }
  }
  res.loop_wall_time = Seconds(Clock::now() - loop_start);
  res.non_finite_torque_steps = world.NonFiniteTorqueSteps();
  pr.DrainEvents(&res.events);
  // World events are stamped after the step, controller events at the tick: sort by time
  // (stable, so events of one instant keep their order).
  std::stable_sort(res.events.begin(), res.events.end(),
                   [](const LoopEvent& a, const LoopEvent& b) { return a.t < b.t; });
  res.record.no_plan = pr.NoPlanAtTouchdown();
  res.outcome = sim::ClassifyRun(model, res.record, options.outcome);
  return res;
}

}  // namespace landkit::analyses

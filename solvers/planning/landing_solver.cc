#include "solvers/planning/landing_solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <Eigen/Geometry>

#include "solvers/planning/initial_guess.h"
#include "solvers/planning/ipm/interior_point_solver.h"
#include "solvers/planning/warmstart/plan_vector.h"
#include "toolkit/common/error.h"

namespace landkit::solvers {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

bool Finished(SolveStatus s) {
  return s == SolveStatus::kConverged || s == SolveStatus::kAcceptable;
}

// Max violation per family of the NLP's own rows and variable bounds at r.x / r.g.
std::vector<double> FamilyViolations(const LandingNlp& nlp, const SolveResult& r) {
  const NlpSizes sz = nlp.Sizes();
  std::vector<double> x_l(sz.n), x_u(sz.n), g_l(sz.m), g_u(sz.m);
  nlp.Bounds(x_l, x_u, g_l, g_u);
  std::vector<double> worst(nlp.NumFamilies(), 0.0);
  for (int i = 0; i < sz.m && i < static_cast<int>(r.g.size()); ++i) {
    const double v = std::max(g_l[i] - r.g[i], r.g[i] - g_u[i]);
    const int fam = nlp.ConstraintFamily(i);
    if (fam >= 0 && v > worst[fam]) worst[fam] = v;
  }
  for (int j = 0; j < sz.n && j < static_cast<int>(r.x.size()); ++j) {
    const int fam = nlp.VariableFamily(j);
    if (fam < 0) continue;
    const double v = std::max(x_l[j] - r.x[j], r.x[j] - x_u[j]);
    if (v > worst[fam]) worst[fam] = v;
  }
  return worst;
}

// ws.x = the NLP's initial point, and multipliers on the barrier problem's central path at mu
// for it (LandingWarmStart::central_multipliers).
void CentralMultipliers(LandingNlp& nlp, double mu, double min_distance, WarmStart& ws) {
  const NlpSizes sz = nlp.Sizes();
  std::vector<double> x_l(sz.n), x_u(sz.n), g_l(sz.m), g_u(sz.m), g(sz.m);
  nlp.Bounds(x_l, x_u, g_l, g_u);
  ws.x.assign(sz.n, 0.0);
  nlp.InitialPoint(ws.x);
  nlp.Constraints(ws.x, g);
  constexpr double kInf = 1e19;  // Ipopt's nlp_upper_bound_inf
  // Capped like Ipopt's own least-squares estimate (constr_mult_init_max): a row the start
  // violates has no distance to its bound, and mu / push would be a huge multiplier.
  constexpr double kMaxMultiplier = 1e3;
  auto inverse_distance = [&](double d) {
    return std::min(kMaxMultiplier, mu / std::max(d, min_distance));
  };
  ws.z_l.assign(sz.n, 0.0);
  ws.z_u.assign(sz.n, 0.0);
  for (int j = 0; j < sz.n; ++j) {
    if (x_l[j] == x_u[j]) continue;  // fixed: no multiplier (Ipopt removes the variable)
    if (x_l[j] > -kInf) ws.z_l[j] = inverse_distance(ws.x[j] - x_l[j]);
    if (x_u[j] < kInf) ws.z_u[j] = inverse_distance(x_u[j] - ws.x[j]);
  }
  ws.lambda.assign(sz.m, 0.0);
  for (int i = 0; i < sz.m; ++i) {
    if (g_l[i] == g_u[i]) continue;  // equality row
    double lam = 0.0;
    if (g_u[i] < kInf) lam += inverse_distance(g_u[i] - g[i]);
    if (g_l[i] > -kInf) lam -= inverse_distance(g[i] - g_l[i]);
    ws.lambda[i] = lam;
  }
}

void AddStage(LandingSolveResult& out, SolveResult stage) {
  out.iterations += stage.iterations;
  out.solve_time += stage.wall_time;
  out.solve_cpu_time += stage.cpu_time;
  out.time_linear_solver += stage.time_linear_solver;
  out.time_function_evals += stage.time_function_evals;
  out.stages.push_back(std::move(stage));
}

}  // namespace

const char* StartKindName(StartKind start) { return common::EnumName(kStartKindNames, start); }

StartKind ParseStartKind(const std::string& name) {
  return common::ParseEnum(kStartKindNames, name, "start");
}

IpoptOptions LandingIpoptDefaults() {
  IpoptOptions o;
  o.tol = 1e-4;
  o.acceptable_tol = 1e-3;
  o.acceptable_iter = 15;
  o.constr_viol_tol = 1e-4;
  o.mu_adaptive = false;  // monotone: measured more reliable with free knot-0 feet (header)
  o.wall_time_budget = 2.0;
  o.max_iter = 3000;
  return o;
}

LandingSolver::LandingSolver(const plant::RobotModel& model, const plant::SrbmParams& srbm,
                             const LandingNlpOptions& nlp_options,
                             const IpoptOptions& ipopt_options,
                             const PlanCheckOptions& check_options)
    : model_(model),
      srbm_(srbm),
      nlp_options_(nlp_options),
      ipopt_options_(ipopt_options),
      check_options_(check_options) {
  nlp_options_.Validate();
  ipopt_options_.Validate();
  full_ = std::make_unique<LandingNlp>(model_, srbm_, nlp_options_);
  if (ipopt_options_.nlp_solver == "ipm") {
    full_ipm_ = std::make_unique<ipm::InteriorPointSolver>(ipopt_options_);
  } else {
    full_solver_ = std::make_unique<IpoptSolver>(ipopt_options_);
  }
}

SolveResult LandingSolver::RunFull(const IpoptOptions& options, const WarmStart* warm) {
  if (full_ipm_) {
    full_ipm_->set_options(options);
    return full_ipm_->Solve(*full_, warm);
  }
  full_solver_->set_options(options);
  return full_solver_->Solve(*full_, warm);
}

SolveResult LandingSolver::RunStage1(LandingNlp& nlp) {
  return stage1_ipm_ ? stage1_ipm_->Solve(nlp) : stage1_solver_->Solve(nlp);
}

LandingSolver::~LandingSolver() = default;

LandingNlp& LandingSolver::Stage1() {
  if (!stage1_) {
    LandingNlpOptions o = nlp_options_;
    o.kinematics = false;
    if (o.stage1_complementarity_eps > 0.0) {  // relax-then-tighten: stage 2 keeps the tight eps
      o.complementarity_eps = o.stage1_complementarity_eps;
      o.no_slip_eps = o.stage1_complementarity_eps;
    }
    stage1_ = std::make_unique<LandingNlp>(model_, srbm_, o);
    if (ipopt_options_.nlp_solver == "ipm") {
      stage1_ipm_ = std::make_unique<ipm::InteriorPointSolver>(ipopt_options_);
      stage1_ipm_->set_cancel_flag(cancel_);
    } else {
      stage1_solver_ = std::make_unique<IpoptSolver>(ipopt_options_);
      stage1_solver_->set_cancel_flag(cancel_);
    }
  }
  return *stage1_;
}

void LandingSolver::SetCancelFlag(const std::atomic<bool>* flag) {
  cancel_ = flag;
  if (full_solver_) full_solver_->set_cancel_flag(flag);
  if (stage1_solver_) stage1_solver_->set_cancel_flag(flag);
  if (full_ipm_) full_ipm_->set_cancel_flag(flag);
  if (stage1_ipm_) stage1_ipm_->set_cancel_flag(flag);
}

LandingSolveResult LandingSolver::Solve(const FallCondition& world_condition, StartKind start,
                                        const LandingWarmStart* warm) {
  const Clock::time_point t0 = Clock::now();
  ValidateCondition(world_condition);
  LandingSolveResult out;
  out.start = start;
  // Heading frame: remove the initial yaw (rotate the horizontal velocity with it).
  double yaw0 = 0.0;
  const FallCondition condition = nlp_options_.heading_frame
                                      ? HeadingFrameCondition(world_condition, &yaw0)
                                      : world_condition;
  out.heading_yaw = yaw0;
  full_->SetCondition(condition);  // resets the initial point to the physical guess
  WarmStart ws;
  const WarmStart* ws_ptr = nullptr;
  std::string note;

  if (start == StartKind::kWarm) {
    if (warm == nullptr) {
      throw common::ConfigError("start", "warm", "a warm start needs a plan to start from");
    }
    const int n = full_->Sizes().n;
    if (warm->plan.x.cols() != nlp_options_.NumKnots() ||
        warm->plan.c.cols() != nlp_options_.NumKnots() - 1) {
      throw common::ConfigError("warm start", "plan",
                                "knot count differs from the NLP's " +
                                    std::to_string(nlp_options_.NumKnots()));
    }
    full_->SetInitialPoint(full_->Pack(yaw0 != 0.0 ? RotatePlanYaw(warm->plan, -yaw0) : warm->plan));
    if (warm->clip_to_bounds) full_->ClipInitialPointToBounds();
    if (!warm->lambda.empty()) {
      if (static_cast<int>(warm->lambda.size()) != full_->Sizes().m ||
          static_cast<int>(warm->z_l.size()) != n || static_cast<int>(warm->z_u.size()) != n) {
        throw common::ConfigError("warm start", "multipliers", "sizes differ from the NLP's");
      }
      ws.x.assign(n, 0.0);
      full_->InitialPoint(ws.x);
      ws.lambda = warm->lambda;
      ws.z_l = warm->z_l;
      ws.z_u = warm->z_u;
      ws.bound_push = warm->bound_push;
      ws.mult_bound_push = warm->mult_bound_push;
      ws.mu_init = warm->mu_init;
      ws.monotone_mu = warm->monotone_mu;
      ws_ptr = &ws;
    } else if (warm->central_multipliers) {
      CentralMultipliers(*full_, warm->mu_init, warm->bound_push, ws);
      ws.bound_push = warm->bound_push;
      ws.mult_bound_push = warm->mult_bound_push;
      ws.mu_init = warm->mu_init;
      ws.monotone_mu = warm->monotone_mu;
      ws_ptr = &ws;
    }
  } else if (start == StartKind::kTwoStage && nlp_options_.kinematics) {
    LandingNlp& s1 = Stage1();
    s1.SetCondition(condition);
    SolveResult r1 = RunStage1(s1);
    const bool lift = Finished(r1.status);
    if (lift) {
      LandingPlan p1 = s1.Unpack(r1.x);
      out.ik_out_of_reach = FillJointAnglesByIk(model_, p1);
      full_->SetInitialPoint(full_->Pack(p1));
    } else {
      note = std::string("; stage 1 ") + SolveStatusName(r1.status) +
             ", stage 2 started from the physical guess";
    }
    AddStage(out, std::move(r1));
  }

  // The budget covers the whole call: the full solve gets what is left.
  IpoptOptions o = ipopt_options_;
  const double used = ipopt_options_.budget_on_cpu_time
                          ? (out.stages.empty() ? 0.0 : out.stages.front().cpu_time)
                          : Seconds(t0, Clock::now());
  o.wall_time_budget = std::max(0.0, ipopt_options_.wall_time_budget - used);
  SolveResult r = RunFull(o, ws_ptr);
  out.status = r.status;
  out.message = std::string(SolveStatusName(r.status)) + " (" + r.message + ")" + note;
  out.plan = full_->Unpack(r.x);
  out.nlp_family_violation = FamilyViolations(*full_, r);
  out.x = r.x;
  out.lambda = r.lambda;
  out.z_l = r.z_l;
  out.z_u = r.z_u;
  AddStage(out, std::move(r));
  // Checked in the frame it was solved in (the friction pyramid is aligned with it).
  out.check = CheckPlan(model_, srbm_, nlp_options_, condition, out.plan, check_options_);
  if (yaw0 != 0.0) out.plan = RotatePlanYaw(out.plan, yaw0);
  out.wall_time = Seconds(t0, Clock::now());
  return out;
}

LandingPlan RotatePlanYaw(const LandingPlan& plan, double yaw) {
  const Eigen::Matrix3d rz = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  LandingPlan p = plan;
  for (int k = 0; k < p.x.cols(); ++k) {
    p.x.block<3, 1>(0, k) = rz * plan.x.block<3, 1>(0, k);
    p.x(5, k) = plan.x(5, k) + yaw;
    p.x.block<3, 1>(9, k) = rz * plan.x.block<3, 1>(9, k);
  }
  for (int k = 0; k < p.c.cols(); ++k)
    for (int l = 0; l < 4; ++l) {
      p.c.block<3, 1>(3 * l, k) = rz * plan.c.block<3, 1>(3 * l, k);
      p.f.block<3, 1>(3 * l, k) = rz * plan.f.block<3, 1>(3 * l, k);
    }
  return p;
}

LandingWarmStart MakeReplanWarmStart(const plant::SrbmParams& srbm,
                                     const LandingNlpOptions& options,
                                     const LandingSolveResult& previous,
                                     const FallCondition& next, double shift) {
  const int nk = options.NumKnots(), ni = nk - 1;
  const LandingPlan& old = previous.plan;
  if (old.x.cols() != nk || old.c.cols() != ni || old.f.cols() != ni || old.q.cols() != ni ||
      static_cast<int>(old.t.size()) != nk) {
    throw common::ConfigError("re-plan warm start", "previous plan",
                              "knot count differs from the NLP's " + std::to_string(nk));
  }
  if (!std::isfinite(shift) || shift < 0.0)
    throw common::ConfigError("re-plan warm start", "shift", "must be finite and >= 0");
  LandingWarmStart w;
  w.plan = old;
  const double t_end = old.t.back();
  for (int k = 0; k < nk; ++k) {
    const double t = std::min(old.t[k] + shift, t_end);
    int j = 0;
    while (j + 1 < ni && old.t[j + 1] <= t) ++j;  // interval containing t
    const double s = std::clamp((t - old.t[j]) / (old.t[j + 1] - old.t[j]), 0.0, 1.0);
    w.plan.x.col(k) = (1.0 - s) * old.x.col(j) + s * old.x.col(j + 1);
    if (k < ni) {
      w.plan.c.col(k) = old.c.col(j);
      w.plan.f.col(k) = old.f.col(j);
      w.plan.q.col(k) = old.q.col(j);
      w.plan.tau.col(k) = old.tau.col(j);
    }
  }
  // Re-anchor to the next problem (world frame: MakeInitialState puts the COM at x = y = 0).
  const InitialState init = MakeInitialState(srbm, options, next);
  const Eigen::Vector3d offset = init.x0.head<3>() - w.plan.x.block<3, 1>(0, 0);
  for (int k = 0; k < nk; ++k) w.plan.x.block<3, 1>(0, k) += offset;
  for (int k = 0; k < ni; ++k)
    for (int l = 0; l < 4; ++l) w.plan.c.block<2, 1>(3 * l, k) += offset.head<2>();
  w.plan.x.col(0) = init.x0;
  w.plan.c.col(0) = init.c0;
  // The yaw is measured from the next condition's heading in a heading-frame solve; the plan
  // stays in the world frame (Solve rotates it).
  w.lambda = previous.lambda;
  w.z_l = previous.z_l;
  w.z_u = previous.z_u;
  return w;
}

LandingWarmStart WarmStartFromSolution(const LandingSolveResult& result) {
  LandingWarmStart w;
  w.plan = result.plan;
  w.lambda = result.lambda;
  w.z_l = result.z_l;
  w.z_u = result.z_u;
  return w;
}

LandingSolveResult SolveLanding(const plant::RobotModel& model, const plant::SrbmParams& srbm,
                                const LandingNlpOptions& nlp_options,
                                const FallCondition& condition, StartKind start,
                                const IpoptOptions& ipopt_options, const LandingWarmStart* warm,
                                const PlanCheckOptions& check_options) {
  LandingSolver solver(model, srbm, nlp_options, ipopt_options, check_options);
  return solver.Solve(condition, start, warm);
}

}  // namespace landkit::solvers

// The landing NLP: construction (the family builders in their fixed order), the bounds of the
// current condition, and the SparseNlp evaluation calls, which add up the families in a fixed
// order (see landing_nlp.h for the formulation, landing_nlp_internal.h for the tables).
//   landing_nlp_dynamics.cc    dynamics rows; initial, state_bounds, terminal variable bounds
//   landing_nlp_contact.cc     complementarity, no_slip, friction; contact_bounds
//   landing_nlp_kinematics.cc  kinematic_box, leg_length, foot_fk, torque, knee_height;
//                              joint_limits
//   landing_nlp_objective.cc   the cost
//   landing_nlp_options.cc     conditions, options, YAML, enum spellings, initial state
#include "solvers/planning/landing_nlp.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <tuple>

#include "solvers/planning/initial_guess.h"
#include "solvers/planning/landing_nlp_internal.h"
#include "toolkit/common/error.h"

namespace landkit::solvers {

const std::string& NlpFamilyName(int family) {
  static const std::string kNames[kNumFamilies + 1] = {
      "dynamics",     "complementarity", "no_slip",  "friction",       "kinematic_box",
      "leg_length",   "foot_fk",         "torque",   "knee_height",    "initial",        "state_bounds",
      "terminal",     "contact_bounds",  "joint_limits", "unknown"};
  if (family < 0 || family >= kNumFamilies) return kNames[kNumFamilies];
  return kNames[family];
}

namespace nlp_detail {

std::pair<double, double> EvaluateBound(const Bound& b, const BoxParams& box,
                                        const InitialState& initial) {
  const Eigen::Vector2d& w = initial.box_widening;
  switch (b.rule) {
    case BoundRule::kConstant:
      return {b.lo, b.hi};
    case BoundRule::kBoxX:
      return {-(box.x_half + w.x()), box.x_half + w.x()};
    case BoundRule::kBoxYPositive:
      return {-box.y_inboard, box.y_outboard + w.y()};
    case BoundRule::kBoxYNegative:
      return {-(box.y_outboard + w.y()), box.y_inboard};
    case BoundRule::kInitialState:
      return {initial.x0(b.index), initial.x0(b.index)};
    case BoundRule::kInitialFoot:
      return {initial.c0(b.index), initial.c0(b.index)};
    case BoundRule::kInitialFootLow:
      return {LowestInitialFoot(initial), kInf};
  }
  throw common::InternalError("EvaluateBound", "unknown bound rule");
}

void Tables::BoundVariable(int var, int family, const Bound& bound) {
  if (var_family[var] != -1) {
    throw common::InternalError("LandingNlp", "variable " + std::to_string(var) +
                                                  " bounded by two families (" +
                                                  NlpFamilyName(var_family[var]) + ", " +
                                                  NlpFamilyName(family) + ")");
  }
  var_family[var] = family;
  var_bound[var] = bound;
}

void Tables::Finalize() {
  // Jacobian pattern: linear terms + element (row, var) pairs, deduplicated and sorted.
  std::vector<std::int64_t> jkeys;
  for (const LinearTerm& t : linear) jkeys.push_back(Key(t.row, t.var));
  std::vector<std::int64_t> hkeys;
  for (int kind = 0; kind < kNumKinds; ++kind) {
    for (const Element& e : elements[kind]) {
      const int nin = e.num_in;
      for (int r = 0; r < e.num_out; ++r)
        for (int a = 0; a < nin; ++a)
          for (int t = 0; t < e.loc[a].n; ++t) jkeys.push_back(Key(e.rows[r], e.loc[a].t[t].var));
      for (int a = 0; a < nin; ++a)
        for (int b = 0; b < nin; ++b)
          for (int ta = 0; ta < e.loc[a].n; ++ta)
            for (int tb = 0; tb < e.loc[b].n; ++tb) {
              const int i = e.loc[a].t[ta].var, j = e.loc[b].t[tb].var;
              if (i >= j) hkeys.push_back(Key(i, j));
            }
    }
  }
  for (int v : obj_var) hkeys.push_back(Key(v, v));
  for (const DiffTerm& d : obj_diff) {
    hkeys.push_back(Key(d.a, d.a));
    hkeys.push_back(Key(d.b, d.b));
    hkeys.push_back(Key(std::max(d.a, d.b), std::min(d.a, d.b)));
  }
  for (const QuadTerm& q : quad)
    for (int i = 0; i < q.n; ++i)
      for (int j = 0; j <= i; ++j)
        hkeys.push_back(Key(std::max(q.var[i], q.var[j]), std::min(q.var[i], q.var[j])));
  std::sort(jkeys.begin(), jkeys.end());
  jkeys.erase(std::unique(jkeys.begin(), jkeys.end()), jkeys.end());
  std::sort(hkeys.begin(), hkeys.end());
  hkeys.erase(std::unique(hkeys.begin(), hkeys.end()), hkeys.end());
  auto jslot = [&](int r, int c) {
    return static_cast<int>(std::lower_bound(jkeys.begin(), jkeys.end(), Key(r, c)) - jkeys.begin());
  };
  auto hslot = [&](int r, int c) {
    return static_cast<int>(std::lower_bound(hkeys.begin(), hkeys.end(), Key(r, c)) - hkeys.begin());
  };
  for (LinearTerm& t : linear) t.slot = jslot(t.row, t.var);
  for (int kind = 0; kind < kNumKinds; ++kind) {
    for (Element& e : elements[kind]) {
      const int nin = e.num_in;
      e.jac_begin = static_cast<int>(jac_entries.size());
      for (int r = 0; r < e.num_out; ++r)
        for (int a = 0; a < nin; ++a)
          for (int t = 0; t < e.loc[a].n; ++t)
            jac_entries.push_back({jslot(e.rows[r], e.loc[a].t[t].var), e.loc[a].t[t].coef});
      e.hess_begin = static_cast<int>(hess_entries.size());
      // Full local matrix (both triangles) mapped to the global lower triangle only: exact for
      // locals that share a variable (e.g. r = c - p and p elsewhere).
      for (int a = 0; a < nin; ++a)
        for (int b = 0; b < nin; ++b)
          for (int ta = 0; ta < e.loc[a].n; ++ta)
            for (int tb = 0; tb < e.loc[b].n; ++tb) {
              const int i = e.loc[a].t[ta].var, j = e.loc[b].t[tb].var;
              if (i < j) continue;
              const int packed = a >= b ? a * (a + 1) / 2 + b : b * (b + 1) / 2 + a;
              hess_entries.push_back(
                  {hslot(i, j), packed, e.loc[a].t[ta].coef * e.loc[b].t[tb].coef});
            }
      e.hess_end = static_cast<int>(hess_entries.size());
    }
  }
  obj_slot.clear();
  for (int v : obj_var) obj_slot.push_back(hslot(v, v));
  for (DiffTerm& d : obj_diff) {
    d.slot_aa = hslot(d.a, d.a);
    d.slot_bb = hslot(d.b, d.b);
    d.slot_ab = hslot(std::max(d.a, d.b), std::min(d.a, d.b));
  }
  for (QuadTerm& q : quad) {
    int s = 0;
    for (int i = 0; i < q.n; ++i)
      for (int j = 0; j <= i; ++j)
        q.slot[s++] = hslot(std::max(q.var[i], q.var[j]), std::min(q.var[i], q.var[j]));
  }
  jac_rows.resize(jkeys.size());
  jac_cols.resize(jkeys.size());
  for (size_t i = 0; i < jkeys.size(); ++i) {
    jac_rows[i] = static_cast<int>(jkeys[i] >> 32);
    jac_cols[i] = static_cast<int>(jkeys[i] & 0xffffffff);
  }
  hess_rows.resize(hkeys.size());
  hess_cols.resize(hkeys.size());
  for (size_t i = 0; i < hkeys.size(); ++i) {
    hess_rows[i] = static_cast<int>(hkeys[i] >> 32);
    hess_cols[i] = static_cast<int>(hkeys[i] & 0xffffffff);
  }
}

}  // namespace nlp_detail

using common::ConfigError;
using nlp_detail::kInf;

LandingNlp::~LandingNlp() = default;

LandingNlp::LandingNlp(const plant::RobotModel& model, const plant::SrbmParams& srbm,
                       const LandingNlpOptions& options)
    : model_(model), srbm_(srbm), options_(options), impl_(std::make_unique<nlp_detail::Tables>()) {
  options_.Validate();
  if (!(srbm_.mass > 0) || !std::isfinite(srbm_.mass))
    throw ConfigError("landing NLP: SRBM mass must be > 0");
  const int num_knots = options_.NumKnots();
  layout_ = NlpLayout(num_knots, options_.kinematics);
  force_scale_ = options_.scale_forces ? srbm_.mass * srbm_.gravity / 4.0 : 1.0;
  nlp_detail::Tables& t = *impl_;
  t.kc.inertia = srbm_.inertia_B;
  t.kc.inertia_inv = srbm_.inertia_B_inv;
  t.kc.hip = srbm_.hip_in_body;
  t.kc.legs = model_.legs;
  t.kc.force_scale = force_scale_;
  t.kc.rot0.resize(num_knots);
  t.kc.rot1.resize(num_knots);
  t.kc.rot2.resize(num_knots);
  for (int k = 0; k < num_knots; ++k) t.euler_index.push_back(layout_.Euler(k));

  // Rows in their fixed order (interval-major, then leg): their numbering, and with it the
  // order in which g, the Jacobian and the Hessian are accumulated, follow from it.
  const nlp_detail::BuildContext ctx{layout_, options_, srbm_, model_, force_scale_};
  for (int k = 0; k < layout_.NumIntervals(); ++k) {
    nlp_detail::BuildDynamics(ctx, t, k);
    for (int l = 0; l < 4; ++l) {
      nlp_detail::BuildContact(ctx, t, k, l);
      nlp_detail::BuildKinematics(ctx, t, k, l);
    }
  }
  // Variable bounds (at most one family per variable).
  const int n = layout_.NumVariables();
  t.var_family.assign(n, -1);
  t.var_bound.assign(n, nlp_detail::Bound{});
  nlp_detail::BuildStateBounds(ctx, t);
  nlp_detail::BuildContactBounds(ctx, t);
  nlp_detail::BuildJointLimits(ctx, t);
  nlp_detail::BuildObjective(ctx, t);
  t.Finalize();

  x_l_.assign(n, -kInf);
  x_u_.assign(n, kInf);
  g_l_.assign(t.m, -kInf);
  g_u_.assign(t.m, kInf);
  x_init_.assign(n, 0.0);
  SetCondition(FallCondition{});
}

int LandingNlp::ConstraintFamily(int row) const { return impl_->row_family[row]; }
int LandingNlp::VariableFamily(int var) const { return impl_->var_family[var]; }

void LandingNlp::SetCondition(const FallCondition& condition) {
  ValidateCondition(condition);
  condition_ = condition;
  initial_ = MakeInitialState(srbm_, options_, condition_);
  UpdateBounds();
  nlp_detail::UpdateObjectiveCondition(srbm_, options_, condition_, *impl_);
  x_init_ = PhysicalGuess();
}

void LandingNlp::UpdateBounds() {
  const nlp_detail::Tables& t = *impl_;
  for (int v = 0; v < layout_.NumVariables(); ++v) {
    if (t.var_family[v] < 0) {
      x_l_[v] = -kInf;
      x_u_[v] = kInf;
    } else {
      std::tie(x_l_[v], x_u_[v]) = nlp_detail::EvaluateBound(t.var_bound[v], options_.box, initial_);
    }
  }
  for (int r = 0; r < t.m; ++r)
    std::tie(g_l_[r], g_u_[r]) = nlp_detail::EvaluateBound(t.row_bound[r], options_.box, initial_);
}

void LandingNlp::SetInitialPoint(std::span<const double> x) {
  if (static_cast<int>(x.size()) != layout_.NumVariables())
    throw ConfigError("LandingNlp::SetInitialPoint: wrong size " + std::to_string(x.size()));
  x_init_.assign(x.begin(), x.end());
  for (int i = 0; i < layout_.NumVariables(); ++i)
    if (impl_->var_family[i] == kFamInitial) x_init_[i] = x_l_[i];
}

void LandingNlp::ClipInitialPointToBounds() {
  for (std::size_t i = 0; i < x_init_.size(); ++i)
    x_init_[i] = std::clamp(x_init_[i], x_l_[i], x_u_[i]);
}

std::vector<double> LandingNlp::PhysicalGuess() const {
  return Pack(MakePhysicalGuess(model_, srbm_, options_, condition_));
}

LandingPlan LandingNlp::Unpack(std::span<const double> x) const {
  const NlpLayout& L = layout_;
  const int nk = L.NumKnots(), ni = L.NumIntervals();
  LandingPlan p;
  p.t.assign(nk, 0.0);
  for (int k = 1; k < nk; ++k) p.t[k] = p.t[k - 1] + options_.dt[k - 1];
  p.x.resize(12, nk);
  p.c.resize(12, ni);
  p.f.resize(12, ni);
  p.q = Eigen::Matrix<double, 12, Eigen::Dynamic>::Zero(12, ni);
  p.tau = Eigen::Matrix<double, 12, Eigen::Dynamic>::Zero(12, ni);
  for (int k = 0; k < nk; ++k)
    for (int i = 0; i < 12; ++i) p.x(i, k) = x[L.State(k) + i];
  for (int k = 0; k < ni; ++k) {
    for (int i = 0; i < 12; ++i) {
      p.c(i, k) = x[L.Foot(k) + i];
      p.f(i, k) = force_scale_ * x[L.Force(k) + i];
      if (L.Kinematics()) p.q(i, k) = x[L.Joint(k) + i];
    }
  }
  if (L.Kinematics()) ComputeJointTorques(model_, p);
  return p;
}

std::vector<double> LandingNlp::Pack(const LandingPlan& p) const {
  const NlpLayout& L = layout_;
  const int nk = L.NumKnots(), ni = L.NumIntervals();
  if (p.x.cols() != nk || p.c.cols() != ni || p.f.cols() != ni ||
      (L.Kinematics() && p.q.cols() != ni))
    throw ConfigError("LandingNlp::Pack: plan sizes do not match the layout");
  std::vector<double> x(L.NumVariables(), 0.0);
  for (int k = 0; k < nk; ++k)
    for (int i = 0; i < 12; ++i) x[L.State(k) + i] = p.x(i, k);
  for (int k = 0; k < ni; ++k) {
    for (int i = 0; i < 12; ++i) {
      x[L.Foot(k) + i] = p.c(i, k);
      x[L.Force(k) + i] = p.f(i, k) / force_scale_;
      if (L.Kinematics()) x[L.Joint(k) + i] = p.q(i, k);
    }
  }
  return x;
}

NlpSizes LandingNlp::Sizes() const {
  return {layout_.NumVariables(), impl_->m, static_cast<int>(impl_->jac_rows.size()),
          static_cast<int>(impl_->hess_rows.size())};
}

void LandingNlp::Bounds(std::span<double> x_l, std::span<double> x_u, std::span<double> g_l,
                        std::span<double> g_u) const {
  std::copy(x_l_.begin(), x_l_.end(), x_l.begin());
  std::copy(x_u_.begin(), x_u_.end(), x_u.begin());
  std::copy(g_l_.begin(), g_l_.end(), g_l.begin());
  std::copy(g_u_.begin(), g_u_.end(), g_u.begin());
}

void LandingNlp::InitialPoint(std::span<double> x) const {
  std::copy(x_init_.begin(), x_init_.end(), x.begin());
}

double LandingNlp::Objective(std::span<const double> x) {
  return nlp_detail::ObjectiveValue(*impl_, x);
}

void LandingNlp::ObjectiveGradient(std::span<const double> x, std::span<double> grad) {
  nlp_detail::ObjectiveGradientValues(*impl_, x, grad);
}

// The families in a fixed order: dynamics, contact, kinematics (each in its kind order).
void LandingNlp::Constraints(std::span<const double> x, std::span<double> g) {
  const nlp_detail::Tables& t = *impl_;
  t.FillRotations<double>(x, t.kc.rot0);
  std::copy(t.g_const.begin(), t.g_const.end(), g.begin());
  for (const nlp_detail::LinearTerm& lt : t.linear) g[lt.row] += lt.coef * x[lt.var];
  nlp_detail::AddDynamicsValues(t, x, g);
  nlp_detail::AddContactValues(t, x, g);
  nlp_detail::AddKinematicsValues(t, x, g);
}

void LandingNlp::JacobianStructure(std::span<int> rows, std::span<int> cols) const {
  std::copy(impl_->jac_rows.begin(), impl_->jac_rows.end(), rows.begin());
  std::copy(impl_->jac_cols.begin(), impl_->jac_cols.end(), cols.begin());
}

void LandingNlp::JacobianValues(std::span<const double> x, std::span<double> values) {
  const nlp_detail::Tables& t = *impl_;
  t.FillRotations<Dual1<3>>(x, t.kc.rot1);
  std::fill(values.begin(), values.end(), 0.0);
  for (const nlp_detail::LinearTerm& lt : t.linear) values[lt.slot] += lt.coef;
  nlp_detail::AddDynamicsJacobian(t, x, values);
  nlp_detail::AddContactJacobian(t, x, values);
  nlp_detail::AddKinematicsJacobian(t, x, values);
}

void LandingNlp::HessianStructure(std::span<int> rows, std::span<int> cols) const {
  std::copy(impl_->hess_rows.begin(), impl_->hess_rows.end(), rows.begin());
  std::copy(impl_->hess_cols.begin(), impl_->hess_cols.end(), cols.begin());
}

// Objective first, then the constraint families in the order of Constraints().
void LandingNlp::HessianValues(std::span<const double> x, double sigma,
                               std::span<const double> lambda, std::span<double> values) {
  const nlp_detail::Tables& t = *impl_;
  t.FillRotations<Dual2<3>>(x, t.kc.rot2);
  std::fill(values.begin(), values.end(), 0.0);
  nlp_detail::AddObjectiveHessian(t, sigma, values);
  nlp_detail::AddDynamicsHessian(t, x, lambda, values);
  nlp_detail::AddContactHessian(t, x, lambda, values);
  nlp_detail::AddKinematicsHessian(t, x, lambda, values);
}

bool LandingNlp::StageStructure(std::span<int> var_stage, std::span<int> row_stage) const {
  const int n = layout_.NumVariables();
  const int last = layout_.NumKnots() - 1;
  const int block = layout_.NumKnots() > 1 ? layout_.State(1) : n;
  for (int v = 0; v < n; ++v) var_stage[v] = std::min(v / block, last);
  std::fill(row_stage.begin(), row_stage.end(), 0);
  for (size_t k = 0; k < impl_->jac_rows.size(); ++k) {
    int& s = row_stage[impl_->jac_rows[k]];
    s = std::max(s, var_stage[impl_->jac_cols[k]]);
  }
  return true;
}

}  // namespace landkit::solvers

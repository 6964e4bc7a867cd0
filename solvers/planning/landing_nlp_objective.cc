// The landing NLP's cost (see LandingNlpOptions for every weight): the terminal terms
// sum_i Q_i (x_{N-1,i} - x_ref,i)^2, and with Objective::kRegularized the running terms
// (body rate, force rate, foot placement toward the nominal footholds, force effort toward an
// even share of the weight, even load share, joint angles near the crouch). Every term is a
// weighted square of a linear function of the variables, so the gradient is linear and the
// Hessian constant (only sigma scales it). The foot-placement references depend on the
// condition (NominalFootholds) and are refreshed by SetCondition.
#include <algorithm>

#include "solvers/planning/landing_nlp_internal.h"

namespace landkit::solvers::nlp_detail {

void BuildObjective(const BuildContext& ctx, Tables& t) {
  const NlpLayout& L = ctx.layout;
  const LandingNlpOptions& o = ctx.options;
  const int num_knots = L.NumKnots();
  const int ni = L.NumIntervals();
  // Terminal cost.
  const int last = L.State(num_knots - 1);
  const double wts[12] = {0,
                          0,
                          o.weight_z,
                          o.weight_roll_pitch,
                          o.weight_roll_pitch,
                          0,
                          o.weight_omega,
                          o.weight_omega,
                          o.weight_omega,
                          o.weight_velocity,
                          o.weight_velocity,
                          o.weight_velocity};
  for (int i = 0; i < 12; ++i) {
    if (wts[i] == 0.0) continue;
    t.obj_var.push_back(last + i);
    t.obj_weight.push_back(wts[i]);
    t.obj_ref.push_back(i == 2 ? o.z_ref : 0.0);
  }
  const bool running = o.objective == Objective::kRegularized;
  if (running && o.weight_omega_running > 0.0) {
    for (int k = 1; k + 1 < num_knots; ++k) {
      for (int i = 0; i < 3; ++i) {
        t.obj_var.push_back(L.Omega(k) + i);
        t.obj_weight.push_back(o.weight_omega_running * o.dt[k]);
        t.obj_ref.push_back(0.0);
      }
    }
  }
  if (running && o.weight_force_rate > 0.0) {
    // (ft_{k+1} - ft_k)^2 per leg and axis in the scaled forces (units of m g / 4).
    for (int k = 0; k + 1 < ni; ++k)
      for (int i = 0; i < 12; ++i)
        t.obj_diff.push_back({L.Force(k + 1) + i, L.Force(k) + i, o.weight_force_rate});
  }
  if (running && o.weight_foot > 0.0) {
    // c_k,a - n_a per leg and horizontal axis; the world target n is set by SetCondition.
    for (int k = 1; k < ni; ++k)
      for (int l = 0; l < 4; ++l)
        for (int a = 0; a < 2; ++a) {
          t.foot_terms.push_back({static_cast<int>(t.quad.size()), l, a});
          t.AddQuad({{L.Foot(k, l) + a, 1.0}}, o.weight_foot * o.dt[k], 0.0);
        }
  }
  if (running && o.weight_force_effort > 0.0) {
    // f_z reference of the effort term in the optimized (scaled) forces.
    const double fz_share_ref =
        o.force_effort_fz_share * ctx.srbm.mass * ctx.srbm.gravity / 4.0 / ctx.force_scale;
    for (int k = 0; k < ni; ++k)
      for (int i = 0; i < 12; ++i)
        t.AddQuad({{L.Force(k) + i, 1.0}}, o.weight_force_effort * o.dt[k],
                  i % 3 == 2 ? fz_share_ref : 0.0);
  }
  if (running && o.weight_load_share > 0.0) {
    // (ft_z,l - mean over the four legs of ft_z)^2 per interval and leg, scaled forces.
    for (int k = 0; k < ni; ++k)
      for (int l = 0; l < 4; ++l) {
        const int o1 = (l + 1) % 4, o2 = (l + 2) % 4, o3 = (l + 3) % 4;
        t.AddQuad({{L.Force(k) + 3 * l + 2, 0.75},
                   {L.Force(k) + 3 * o1 + 2, -0.25},
                   {L.Force(k) + 3 * o2 + 2, -0.25},
                   {L.Force(k) + 3 * o3 + 2, -0.25}},
                  o.weight_load_share * o.dt[k], 0.0);
      }
  }
  if (running && o.weight_joint > 0.0 && o.kinematics) {
    for (int k = 0; k < ni; ++k)
      for (int l = 0; l < 4; ++l)
        for (int j = 0; j < 3; ++j)
          t.AddQuad({{L.Joint(k, l) + j, 1.0}}, o.weight_joint * o.dt[k], o.crouch_q(j));
  }
}

void UpdateObjectiveCondition(const plant::SrbmParams& srbm, const LandingNlpOptions& options,
                              const FallCondition& condition, Tables& t) {
  if (t.foot_terms.empty()) return;
  const std::array<Eigen::Vector2d, 4> n = NominalFootholds(srbm, options, condition);
  for (const Tables::FootTerm& f : t.foot_terms) t.quad[f.quad].ref = n[f.leg](f.axis);
}

double ObjectiveValue(const Tables& t, std::span<const double> x) {
  double f = 0.0;
  for (size_t i = 0; i < t.obj_var.size(); ++i) {
    const double e = x[t.obj_var[i]] - t.obj_ref[i];
    f += t.obj_weight[i] * e * e;
  }
  for (const Tables::DiffTerm& d : t.obj_diff) {
    const double e = x[d.a] - x[d.b];
    f += d.w * e * e;
  }
  for (const Tables::QuadTerm& q : t.quad) {
    double e = -q.ref;
    for (int i = 0; i < q.n; ++i) e += q.a[i] * x[q.var[i]];
    f += q.w * e * e;
  }
  return f;
}

void ObjectiveGradientValues(const Tables& t, std::span<const double> x,
                             std::span<double> grad) {
  std::fill(grad.begin(), grad.end(), 0.0);
  for (size_t i = 0; i < t.obj_var.size(); ++i)
    grad[t.obj_var[i]] = 2.0 * t.obj_weight[i] * (x[t.obj_var[i]] - t.obj_ref[i]);
  for (const Tables::DiffTerm& d : t.obj_diff) {
    const double e = 2.0 * d.w * (x[d.a] - x[d.b]);
    grad[d.a] += e;
    grad[d.b] -= e;
  }
  for (const Tables::QuadTerm& q : t.quad) {
    double e = -q.ref;
    for (int i = 0; i < q.n; ++i) e += q.a[i] * x[q.var[i]];
    for (int i = 0; i < q.n; ++i) grad[q.var[i]] += 2.0 * q.w * e * q.a[i];
  }
}

void AddObjectiveHessian(const Tables& t, double sigma, std::span<double> values) {
  for (size_t i = 0; i < t.obj_var.size(); ++i)
    values[t.obj_slot[i]] += 2.0 * sigma * t.obj_weight[i];
  for (const Tables::DiffTerm& d : t.obj_diff) {
    values[d.slot_aa] += 2.0 * sigma * d.w;
    values[d.slot_bb] += 2.0 * sigma * d.w;
    values[d.slot_ab] -= 2.0 * sigma * d.w;
  }
  for (const Tables::QuadTerm& q : t.quad) {
    int s = 0;
    for (int i = 0; i < q.n; ++i)
      for (int j = 0; j <= i; ++j) values[q.slot[s++]] += 2.0 * sigma * q.w * q.a[i] * q.a[j];
  }
}

}  // namespace landkit::solvers::nlp_detail

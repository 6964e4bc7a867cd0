// The landing NLP's kinematic families, per leg and interval (all with p_rel = c - (p + R p_hip),
// the foot relative to its SRBM hip in the world frame, as the author):
//   kinematic_box  3 rows for k >= 1: |x| <= x_half + b_x(v); y within [y_inboard inboard,
//                  y_outboard + b_y(v) outboard]; z in [z_min, z_max] (BoxParams). The
//                  widening b(v) depends on the condition: these bounds are the rules
//                  kBoxX / kBoxYPositive / kBoxYNegative, re-evaluated by SetCondition.
//   leg_length     1 row for k >= 1: |p_rel|^2 <= l_max^2
//   (both skipped at k = 0, where all their variables are fixed)
// and, only with options.kinematics (stage 2):
//   foot_fk        3 rows: |c - (p + R FK(q))| <= fk_tolerance per axis
//   torque         3 rows: |J(q)^T (-R^T f)| <= tau_max per joint
//   knee_height    1 row if options.knee_constraint: p_z + (R knee_B(q))_z >= knee_min_height
// and the joint_limits variable family (the model's optimizer limits on q).
#include "solvers/planning/landing_nlp_internal.h"

namespace landkit::solvers::nlp_detail {

namespace {

// -R p_hip. Inputs: Theta (3).
struct HipBoxKernel {
  static constexpr int kIn = 3, kOut = 3;
  template <typename T>
  static void Eval(const KernelConstants& kc, const Element& e, const T* /*in*/, T* out) {
    const M3<T> rot = LiftM<T>(SubRotation<T>(kc, e), 0);
    const Eigen::Vector3d& h = kc.hip[e.leg];
    for (int i = 0; i < 3; ++i) out[i] = -(rot(i, 0) * h(0) + rot(i, 1) * h(1) + rot(i, 2) * h(2));
  }
  template <typename T>
  static T Weighted(const KernelConstants& kc, const Element& e, const T* in, const double* lam) {
    return WeightedSum<HipBoxKernel>(kc, e, in, lam);
  }
};

// |r - R p_hip|^2. Inputs: r = c - p (3), Theta (3).
struct LegLengthKernel {
  static constexpr int kIn = 6, kOut = 1;
  template <typename T>
  static void Eval(const KernelConstants& kc, const Element& e, const T* in, T* out) {
    using S = Sub3<T>;
    const M3<S> rs = SubRotation<T>(kc, e);
    const Eigen::Vector3d& h = kc.hip[e.leg];
    V3<S> hs;
    for (int i = 0; i < 3; ++i) hs(i) = rs(i, 0) * h(0) + rs(i, 1) * h(1) + rs(i, 2) * h(2);
    const V3<T> hw = LiftV<T>(hs, 3);
    const V3<T> d(in[0] - hw(0), in[1] - hw(1), in[2] - hw(2));
    out[0] = d.dot(d);
  }
  // |r - R h|^2 = r.r - 2 r.(R h) + h.h exactly (R orthonormal for every Theta); r.(R h) is a
  // sum of products of an r-only and a Theta-only factor.
  template <typename T>
  static T Weighted(const KernelConstants& kc, const Element& e, const T* in, const double* lam) {
    using S = Sub3<T>;
    using S6 = Sub6<T>;
    const M3<S>& rs = SubRotation<T>(kc, e);
    const Eigen::Vector3d& h = kc.hip[e.leg];
    const V3<S> rv = SubInputs<S>(ValueOf(in[0]), ValueOf(in[1]), ValueOf(in[2]));
    S6 rh(0.0);
    for (int i = 0; i < 3; ++i) {
      const S hi = rs(i, 0) * h(0) + rs(i, 1) * h(1) + rs(i, 2) * h(2);
      rh += MulR(rv(i), hi);
    }
    const T rr = in[0] * in[0] + in[1] * in[1] + in[2] * in[2];
    return (rr - AdTraits<T>::Lift(rh, 0) * 2.0 + h.squaredNorm()) * lam[0];
  }
};

// -R FK(q). Inputs: Theta (3), q (3).
struct FootFkKernel {
  static constexpr int kIn = 6, kOut = 3;
  template <typename T>
  static V3<T> Foot(const KernelConstants& kc, const Element& e, const T* in) {
    using S = Sub3<T>;
    const V3<S> q = SubInputs<S>(ValueOf(in[3]), ValueOf(in[4]), ValueOf(in[5]));
    return LiftV<T>(plant::FootPositionInBody(kc.legs, e.leg, q), 3);
  }
  template <typename T>
  static void Eval(const KernelConstants& kc, const Element& e, const T* in, T* out) {
    const M3<T> rot = LiftM<T>(SubRotation<T>(kc, e), 0);
    const V3<T> foot = rot * Foot(kc, e, in);
    for (int i = 0; i < 3; ++i) out[i] = -foot(i);
  }
  // -lambda^T R FK(q) = -(R^T lambda) . FK(q).
  template <typename T>
  static T Weighted(const KernelConstants& kc, const Element& e, const T* in, const double* lam) {
    using S = Sub3<T>;
    const M3<S> rs = SubRotation<T>(kc, e);
    V3<S> us;
    for (int i = 0; i < 3; ++i) us(i) = rs(0, i) * lam[0] + rs(1, i) * lam[1] + rs(2, i) * lam[2];
    using S6 = Sub6<T>;
    const V3<S> q = SubInputs<S>(ValueOf(in[3]), ValueOf(in[4]), ValueOf(in[5]));
    const V3<S> foot = plant::FootPositionInBody(kc.legs, e.leg, q);
    S6 w = Mul6(us(0), foot(0));
    w += Mul6(us(1), foot(1));
    w += Mul6(us(2), foot(2));
    return AdTraits<T>::Lift(w, 0) * -1.0;
  }
};

// J(q)^T (-R^T s ft). Inputs: Theta (3), q (3), ft (3).
struct TorqueKernel {
  static constexpr int kIn = 9, kOut = 3;
  template <typename T>
  static void Eval(const KernelConstants& kc, const Element& e, const T* in, T* out) {
    using S = Sub3<T>;
    const M3<T> rot = LiftM<T>(SubRotation<T>(kc, e), 0);
    const V3<S> qs = SubInputs<S>(ValueOf(in[3]), ValueOf(in[4]), ValueOf(in[5]));
    const M3<T> jac = LiftM<T>(plant::FootJacobianInBody(kc.legs, e.leg, qs), 3);
    const V3<T> f(in[6], in[7], in[8]);
    const V3<T> tau = jac.transpose() * (rot.transpose() * f);
    for (int i = 0; i < 3; ++i) out[i] = tau(i) * (-kc.force_scale);
  }
  // lambda^T (-s J^T R^T f) = -s (R J lambda) . f; R J lambda lives on the 6 inputs (Theta, q).
  template <typename T>
  static T Weighted(const KernelConstants& kc, const Element& e, const T* in, const double* lam) {
    using S = Sub3<T>;
    using S6 = Sub6<T>;
    const M3<S>& rs = SubRotation<T>(kc, e);
    const V3<S> qs = SubInputs<S>(ValueOf(in[3]), ValueOf(in[4]), ValueOf(in[5]));
    const M3<S> js = plant::FootJacobianInBody(kc.legs, e.leg, qs);
    V3<S> a;
    for (int i = 0; i < 3; ++i) a(i) = js(i, 0) * lam[0] + js(i, 1) * lam[1] + js(i, 2) * lam[2];
    // w = -s R(Theta) a(q): products of a Theta-only and a q-only factor.
    const double ns = -kc.force_scale;
    S6 w[3];
    for (int i = 0; i < 3; ++i) {
      w[i] = Mul6(rs(i, 0), a(0));
      w[i] += Mul6(rs(i, 1), a(1));
      w[i] += Mul6(rs(i, 2), a(2));
      w[i] *= ns;
    }
    return DotLinear(w, in, 6);
  }
};

// (R knee_B(q))_z. Inputs: Theta (3), q (3).
struct KneeHeightKernel {
  static constexpr int kIn = 6, kOut = 1;
  template <typename T>
  static void Eval(const KernelConstants& kc, const Element& e, const T* in, T* out) {
    using S = Sub3<T>;
    const M3<T> rot = LiftM<T>(SubRotation<T>(kc, e), 0);
    const V3<S> q = SubInputs<S>(ValueOf(in[3]), ValueOf(in[4]), ValueOf(in[5]));
    const V3<T> knee = LiftV<T>(plant::KneePositionInBody(kc.legs, e.leg, q), 3);
    out[0] = rot(2, 0) * knee(0) + rot(2, 1) * knee(1) + rot(2, 2) * knee(2);
  }
  template <typename T>
  static T Weighted(const KernelConstants& kc, const Element& e, const T* in, const double* lam) {
    using S = Sub3<T>;
    using S6 = Sub6<T>;
    const M3<S>& rs = SubRotation<T>(kc, e);
    const V3<S> q = SubInputs<S>(ValueOf(in[3]), ValueOf(in[4]), ValueOf(in[5]));
    const V3<S> knee = plant::KneePositionInBody(kc.legs, e.leg, q);
    S6 w = Mul6(rs(2, 0), knee(0));
    w += Mul6(rs(2, 1), knee(1));
    w += Mul6(rs(2, 2), knee(2));
    return AdTraits<T>::Lift(w, 0) * lam[0];
  }
};

}  // namespace

void BuildKinematics(const BuildContext& ctx, Tables& t, int k, int l) {
  const NlpLayout& L = ctx.layout;
  const LandingNlpOptions& o = ctx.options;
  if (k >= 1) {  // kinematic box + leg length (all-fixed at k = 0: skipped)
    const BoundRule y_rule =
        plant::SideSign(l) > 0 ? BoundRule::kBoxYPositive : BoundRule::kBoxYNegative;
    const Bound box_bounds[3] = {Bound::Rule(BoundRule::kBoxX), Bound::Rule(y_rule),
                                 Bound::Range(o.box.z_min, o.box.z_max)};
    Element e;
    e.leg = l;
    e.knot = k;
    e.num_in = HipBoxKernel::kIn;
    e.num_out = 3;
    for (int i = 0; i < 3; ++i) {
      e.rows[i] = t.NewRow(kFamKinematicBox, box_bounds[i]);
      t.Lin(e.rows[i], L.Foot(k, l) + i, 1.0);
      t.Lin(e.rows[i], L.Position(k) + i, -1.0);
      e.loc[i] = Tables::L(L.Euler(k) + i);
    }
    t.elements[kKindHipBox].push_back(e);
    Element len;
    len.leg = l;
    len.knot = k;
    len.num_in = LegLengthKernel::kIn;
    len.num_out = 1;
    len.rows[0] = t.NewRow(kFamLegLength, Bound::Upper(o.l_max * o.l_max));
    for (int i = 0; i < 3; ++i) {
      len.loc[i] = Tables::Diff(L.Foot(k, l) + i, L.Position(k) + i);
      len.loc[3 + i] = Tables::L(L.Euler(k) + i);
    }
    t.elements[kKindLegLength].push_back(len);
  }
  if (!o.kinematics) return;
  Element e;
  e.leg = l;
  e.knot = k;
  e.num_in = FootFkKernel::kIn;
  e.num_out = 3;
  for (int i = 0; i < 3; ++i) {
    e.rows[i] = t.NewRow(kFamFootFk, Bound::Symmetric(o.fk_tolerance));
    t.Lin(e.rows[i], L.Foot(k, l) + i, 1.0);
    t.Lin(e.rows[i], L.Position(k) + i, -1.0);
    e.loc[i] = Tables::L(L.Euler(k) + i);
    e.loc[3 + i] = Tables::L(L.Joint(k, l) + i);
  }
  t.elements[kKindFootFk].push_back(e);
  Element tq;
  tq.leg = l;
  tq.knot = k;
  tq.num_in = TorqueKernel::kIn;
  tq.num_out = 3;
  for (int i = 0; i < 3; ++i) {
    const double tmax = ctx.model.Joint(i).torque_limit;
    tq.rows[i] = t.NewRow(kFamTorque, Bound::Symmetric(tmax));
    tq.loc[i] = Tables::L(L.Euler(k) + i);
    tq.loc[3 + i] = Tables::L(L.Joint(k, l) + i);
    tq.loc[6 + i] = Tables::L(L.Force(k, l) + i);
  }
  t.elements[kKindTorque].push_back(tq);
  if (o.knee_constraint) {
    Element kh;
    kh.leg = l;
    kh.knot = k;
    kh.num_in = KneeHeightKernel::kIn;
    kh.num_out = 1;
    kh.rows[0] = t.NewRow(kFamKneeHeight, Bound::Lower(o.knee_min_height));
    t.Lin(kh.rows[0], L.Position(k) + 2, 1.0);
    for (int i = 0; i < 3; ++i) {
      kh.loc[i] = Tables::L(L.Euler(k) + i);
      kh.loc[3 + i] = Tables::L(L.Joint(k, l) + i);
    }
    t.elements[kKindKneeHeight].push_back(kh);
  }
}

void BuildJointLimits(const BuildContext& ctx, Tables& t) {
  const NlpLayout& L = ctx.layout;
  if (!ctx.options.kinematics) return;
  for (int k = 0; k < L.NumIntervals(); ++k)
    for (int l = 0; l < 4; ++l)
      for (int j = 0; j < 3; ++j)
        t.BoundVariable(L.Joint(k, l) + j, kFamJointLimits,
                        Bound::Range(ctx.model.nlp_q_min[j], ctx.model.nlp_q_max[j]));
}

void AddKinematicsValues(const Tables& t, std::span<const double> x, std::span<double> g) {
  t.AddValues<HipBoxKernel>(kKindHipBox, x, g);
  t.AddValues<LegLengthKernel>(kKindLegLength, x, g);
  t.AddValues<FootFkKernel>(kKindFootFk, x, g);
  t.AddValues<TorqueKernel>(kKindTorque, x, g);
  t.AddValues<KneeHeightKernel>(kKindKneeHeight, x, g);
}

void AddKinematicsJacobian(const Tables& t, std::span<const double> x,
                           std::span<double> values) {
  t.AddJacobian<HipBoxKernel>(kKindHipBox, x, values);
  t.AddJacobian<LegLengthKernel>(kKindLegLength, x, values);
  t.AddJacobian<FootFkKernel>(kKindFootFk, x, values);
  t.AddJacobian<TorqueKernel>(kKindTorque, x, values);
  t.AddJacobian<KneeHeightKernel>(kKindKneeHeight, x, values);
}

void AddKinematicsHessian(const Tables& t, std::span<const double> x,
                          std::span<const double> lambda, std::span<double> values) {
  t.AddHessian<HipBoxKernel>(kKindHipBox, x, lambda, values);
  t.AddHessian<LegLengthKernel>(kKindLegLength, x, lambda, values);
  t.AddHessian<FootFkKernel>(kKindFootFk, x, lambda, values);
  t.AddHessian<TorqueKernel>(kKindTorque, x, lambda, values);
  t.AddHessian<KneeHeightKernel>(kKindKneeHeight, x, lambda, values);
}

}  // namespace landkit::solvers::nlp_detail

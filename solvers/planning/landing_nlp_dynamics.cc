// The landing NLP's dynamics family and the bounds on the SRBM state.
//
// dynamics: 12 rows per interval k, = 0, the selected Transcription of the SRBM (plant/srbm.h):
//   p, Theta, omega, pdot of knot k+1 minus knot k minus dt times their rates. The linear parts
//   (state differences, dt pdot, dt f / m, gravity) are constant triplets; the nonlinear parts
//   are elements of three kernels: the Euler-angle rate T(Theta) omega, the moment of each
//   leg's force I^-1 R^T ((c - p) x f) and the gyroscopic term I^-1 (omega x I omega).
//   Trapezoidal rules split an element into two half-weighted ones at both knots.
// Variable-bound families: initial (x_0, and c_0 unless free_initial_feet, fixed to the
// condition's InitialState),
// state_bounds (z >= z_min, |pitch| <= pitch_max at knots 1..N-2) and terminal (z, roll,
// pitch, omega at knot N-1, intersected with the state bounds).
#include <algorithm>

#include "solvers/planning/landing_nlp_internal.h"

namespace landkit::solvers::nlp_detail {

namespace {

// -w * T(Theta) omega. Inputs: roll, pitch, wx, wy, wz.
struct EulerRateKernel {
  static constexpr int kIn = 5, kOut = 3;
  template <typename T>
  static void Eval(const KernelConstants&, const Element& e, const T* in, T* out) {
    using std::cos;
    using std::sin;
    const T sr = sin(in[0]), cr = cos(in[0]);
    const T sp = sin(in[1]), cp = cos(in[1]);
    const T inv_cp = T(1.0) / cp;
    const T a = sr * in[3] + cr * in[4];
    out[0] = -e.w * (in[2] + sp * inv_cp * a);
    out[1] = -e.w * (cr * in[3] - sr * in[4]);
    out[2] = -e.w * (a * inv_cp);
  }
  template <typename T>
  static T Weighted(const KernelConstants& kc, const Element& e, const T* in, const double* lam) {
    return WeightedSum<EulerRateKernel>(kc, e, in, lam);
  }
};

// K R^T (r x ft), K = -w s I^-1. Inputs: Theta (3), r = c - p (3), ft (3).
struct LegMomentKernel {
  static constexpr int kIn = 9, kOut = 3;
  template <typename T>
  static void Eval(const KernelConstants& kc, const Element& e, const T* in, T* out) {
    const M3<T> rot = LiftM<T>(SubRotation<T>(kc, e), 0);
    const V3<T> r(in[3], in[4], in[5]);
    const V3<T> f(in[6], in[7], in[8]);
    const V3<T> m_B = rot.transpose() * r.cross(f);
    const double s = -e.w * kc.force_scale;
    for (int i = 0; i < 3; ++i) {
      out[i] = m_B(0) * (kc.inertia_inv(i, 0) * s) + m_B(1) * (kc.inertia_inv(i, 1) * s) +
               m_B(2) * (kc.inertia_inv(i, 2) * s);
    }
  }
  // lambda^T K R^T m = (R K^T lambda) . m: the rotation part stays on 3 inputs.
  template <typename T>
  static T Weighted(const KernelConstants& kc, const Element& e, const T* in, const double* lam) {
    using S = Sub3<T>;
    const Eigen::Vector3d mu = (-e.w * kc.force_scale) * kc.inertia_inv.transpose() *
                               Eigen::Vector3d(lam[0], lam[1], lam[2]);
    const M3<S> rs = SubRotation<T>(kc, e);
    V3<S> cs;
    for (int i = 0; i < 3; ++i) cs(i) = rs(i, 0) * mu(0) + rs(i, 1) * mu(1) + rs(i, 2) * mu(2);
    // c . (r x f) = (c x r) . f with c x r on the 6 inputs (Theta, r): linear in f.
    using S6 = Sub6<T>;
    const V3<S> rv = SubInputs<S>(ValueOf(in[3]), ValueOf(in[4]), ValueOf(in[5]));
    S6 w[3];
    for (int i = 0; i < 3; ++i) {
      const int j = (i + 1) % 3, k = (i + 2) % 3;
      w[i] = Mul6(cs(j), rv(k));
      w[i] -= Mul6(cs(k), rv(j));
    }
    return DotLinear(w, in, 6);
  }
};

// +w * I^-1 (omega x I omega). Inputs: omega (3).
struct GyroKernel {
  static constexpr int kIn = 3, kOut = 3;
  template <typename T>
  static void Eval(const KernelConstants& kc, const Element& e, const T* in, T* out) {
    const V3<T> w(in[0], in[1], in[2]);
    V3<T> iw;
    for (int i = 0; i < 3; ++i)
      iw(i) = w(0) * kc.inertia(i, 0) + w(1) * kc.inertia(i, 1) + w(2) * kc.inertia(i, 2);
    const V3<T> g = w.cross(iw);
    for (int i = 0; i < 3; ++i) {
      out[i] = g(0) * (kc.inertia_inv(i, 0) * e.w) + g(1) * (kc.inertia_inv(i, 1) * e.w) +
               g(2) * (kc.inertia_inv(i, 2) * e.w);
    }
  }
  template <typename T>
  static T Weighted(const KernelConstants& kc, const Element& e, const T* in, const double* lam) {
    return WeightedSum<GyroKernel>(kc, e, in, lam);
  }
};

}  // namespace

void BuildDynamics(const BuildContext& ctx, Tables& t, int k) {
  const NlpLayout& L = ctx.layout;
  const Transcription tr = ctx.options.transcription;
  const double dt = ctx.options.dt[k];
  int dyn[12];
  for (int i = 0; i < 12; ++i) dyn[i] = t.NewRow(kFamDynamics, Bound::Equal(0.0));
  for (int i = 0; i < 12; ++i) {
    t.Lin(dyn[i], L.State(k + 1) + i, 1.0);
    t.Lin(dyn[i], L.State(k) + i, -1.0);
  }
  const bool trap_p = tr != Transcription::kForwardEuler;
  const bool trap_w = tr == Transcription::kTrapezoidalFull;
  for (int a = 0; a < 3; ++a) {
    if (trap_p) {
      t.Lin(dyn[a], L.Velocity(k) + a, -0.5 * dt);
      t.Lin(dyn[a], L.Velocity(k + 1) + a, -0.5 * dt);
    } else {
      t.Lin(dyn[a], L.Velocity(k) + a, -dt);
    }
    for (int l = 0; l < 4; ++l)
      t.Lin(dyn[9 + a], L.Force(k, l) + a, -dt * ctx.force_scale / ctx.srbm.mass);
  }
  t.g_const[dyn[11]] = dt * ctx.srbm.gravity;
  auto euler_rate = [&](int knot, double w) {
    Element e;
    e.w = w;
    e.num_in = EulerRateKernel::kIn;
    e.num_out = 3;
    for (int i = 0; i < 3; ++i) e.rows[i] = dyn[3 + i];
    e.loc[0] = Tables::L(L.Euler(knot));
    e.loc[1] = Tables::L(L.Euler(knot) + 1);
    for (int i = 0; i < 3; ++i) e.loc[2 + i] = Tables::L(L.Omega(knot) + i);
    t.elements[kKindEulerRate].push_back(e);
  };
  auto moment = [&](int knot, double w) {
    Element g;
    g.w = w;
    g.num_in = GyroKernel::kIn;
    g.num_out = 3;
    for (int i = 0; i < 3; ++i) g.rows[i] = dyn[6 + i];
    for (int i = 0; i < 3; ++i) g.loc[i] = Tables::L(L.Omega(knot) + i);
    t.elements[kKindGyro].push_back(g);
    for (int l = 0; l < 4; ++l) {
      Element e;
      e.leg = l;
      e.knot = knot;
      e.w = w;
      e.num_in = LegMomentKernel::kIn;
      e.num_out = 3;
      for (int i = 0; i < 3; ++i) e.rows[i] = dyn[6 + i];
      for (int i = 0; i < 3; ++i) {
        e.loc[i] = Tables::L(L.Euler(knot) + i);
        e.loc[3 + i] = Tables::Diff(L.Foot(k, l) + i, L.Position(knot) + i);
        e.loc[6 + i] = Tables::L(L.Force(k, l) + i);
      }
      t.elements[kKindLegMoment].push_back(e);
    }
  };
  if (trap_p) {
    euler_rate(k, 0.5 * dt);
    euler_rate(k + 1, 0.5 * dt);
  } else {
    euler_rate(k, dt);
  }
  if (trap_w) {
    moment(k, 0.5 * dt);
    moment(k + 1, 0.5 * dt);
  } else {
    moment(k, dt);
  }
}

void BuildStateBounds(const BuildContext& ctx, Tables& t) {
  const NlpLayout& L = ctx.layout;
  const LandingNlpOptions& o = ctx.options;
  // initial: x_0 and c_0, re-fixed by every SetCondition.
  for (int i = 0; i < 12; ++i)
    t.BoundVariable(L.State(0) + i, kFamInitial, Bound::Rule(BoundRule::kInitialState, i));
  // With free_initial_feet (full problem only) the knot-0 feet are free within the legs' reach
  // (knot 0's FK rows and joint limits), their heights never below the lowest nominal foot.
  if (o.free_initial_feet && o.kinematics) {
    for (int l = 0; l < 4; ++l)
      t.BoundVariable(L.Foot(0, l) + 2, kFamContactBounds,
                      Bound::Rule(BoundRule::kInitialFootLow));
  } else {
    for (int i = 0; i < 12; ++i)
      t.BoundVariable(L.Foot(0) + i, kFamInitial, Bound::Rule(BoundRule::kInitialFoot, i));
  }
  // state_bounds at the free knots before the last.
  const int kl = L.NumKnots() - 1;
  for (int k = 1; k < kl; ++k) {
    t.BoundVariable(L.Position(k) + 2, kFamStateBounds, Bound::Lower(o.z_min));
    t.BoundVariable(L.Euler(k) + 1, kFamStateBounds, Bound::Symmetric(o.pitch_max));
  }
  // terminal: the last knot, every bound intersected with the state bounds.
  const double trp = o.terminal_roll_pitch_max, tw = o.terminal_omega_max;
  t.BoundVariable(L.Position(kl) + 2, kFamTerminal,
                  Bound::Lower(std::max(o.terminal_z_min, o.z_min)));
  t.BoundVariable(L.Euler(kl), kFamTerminal, Bound::Range(-trp, trp));
  t.BoundVariable(L.Euler(kl) + 1, kFamTerminal,
                  Bound::Range(-std::min(trp, o.pitch_max), std::min(trp, o.pitch_max)));
  for (int i = 0; i < 3; ++i) t.BoundVariable(L.Omega(kl) + i, kFamTerminal, Bound::Range(-tw, tw));
}

void AddDynamicsValues(const Tables& t, std::span<const double> x, std::span<double> g) {
  t.AddValues<EulerRateKernel>(kKindEulerRate, x, g);
  t.AddValues<LegMomentKernel>(kKindLegMoment, x, g);
  t.AddValues<GyroKernel>(kKindGyro, x, g);
}

void AddDynamicsJacobian(const Tables& t, std::span<const double> x, std::span<double> values) {
  t.AddJacobian<EulerRateKernel>(kKindEulerRate, x, values);
  t.AddJacobian<LegMomentKernel>(kKindLegMoment, x, values);
  t.AddJacobian<GyroKernel>(kKindGyro, x, values);
}

void AddDynamicsHessian(const Tables& t, std::span<const double> x,
                        std::span<const double> lambda, std::span<double> values) {
  t.AddHessian<EulerRateKernel>(kKindEulerRate, x, lambda, values);
  t.AddHessian<LegMomentKernel>(kKindLegMoment, x, lambda, values);
  t.AddHessian<GyroKernel>(kKindGyro, x, lambda, values);
}

}  // namespace landkit::solvers::nlp_detail

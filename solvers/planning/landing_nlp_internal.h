// Private to the landing NLP's own .cc files (landing_nlp*.cc): the tables the constructor
// builds and the evaluation calls walk, and the helpers the element kernels share.
//
// Rows and bounds come from one place: a constraint family creates each of its rows with
// Tables::NewRow(family, bound), which records the row's family and its bound rule together;
// a variable-bound family bounds a variable with Tables::BoundVariable(var, family, bound),
// and a variable belongs to at most one family. LandingNlp::SetCondition re-evaluates every
// recorded rule (EvaluateBound) against the new InitialState; nothing else knows the row order.
//
// Each family file (landing_nlp_dynamics.cc, landing_nlp_contact.cc,
// landing_nlp_kinematics.cc, landing_nlp_objective.cc) holds the family's element kernels,
// its builder (rows, linear terms, elements, variable bounds) and its share of the
// evaluation calls; landing_nlp.cc runs the builders in the fixed construction order and
// dispatches the evaluations in the fixed kind order (the order of floating-point
// accumulation, so it is part of the behaviour).
#pragma once

#include <array>
#include <cstdint>
#include <initializer_list>
#include <span>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "plant/leg_kinematics.h"
#include "plant/robot_model.h"
#include "plant/rotation.h"
#include "plant/srbm.h"
#include "solvers/planning/element_ad.h"
#include "solvers/planning/landing_nlp.h"
#include "solvers/planning/nlp_layout.h"

namespace landkit::solvers::nlp_detail {

inline constexpr double kInf = 1e20;

// ---------------------------------------------------------------------------------------------
// Bounds: a rule per row and per bounded variable. Only the kinematic box widening and the
// fixed knot-0 values depend on the condition; every other bound is a constant [lo, hi]
// computed from the options and the model at construction.
enum class BoundRule : std::uint8_t {
  kConstant,       // [lo, hi]
  kBoxX,           // [-(x_half + b_x), x_half + b_x]
  kBoxYPositive,   // leg with SideSign > 0: [-y_inboard, y_outboard + b_y]
  kBoxYNegative,   // leg with SideSign < 0: [-(y_outboard + b_y), y_inboard]
  kInitialState,   // [x0_i, x0_i], i = index
  kInitialFoot,    // [c0_i, c0_i], i = index
  kInitialFootLow, // [lowest knot-0 nominal foot height, inf) (free_initial_feet)
};

struct Bound {
  BoundRule rule = BoundRule::kConstant;
  double lo = -kInf, hi = kInf;  // kConstant only
  int index = 0;                 // kInitialState / kInitialFoot only

  static Bound Range(double lo, double hi) { return {BoundRule::kConstant, lo, hi, 0}; }
  static Bound Equal(double v) { return Range(v, v); }
  static Bound Upper(double hi) { return Range(-kInf, hi); }
  static Bound Lower(double lo) { return Range(lo, kInf); }
  static Bound Symmetric(double half) { return Range(-half, half); }
  static Bound Rule(BoundRule rule, int index = 0) { return {rule, -kInf, kInf, index}; }
};

// The [lo, hi] of `b` for the current condition.
std::pair<double, double> EvaluateBound(const Bound& b, const BoxParams& box,
                                        const InitialState& initial);

// ---------------------------------------------------------------------------------------------
// Elements: each computes the NONLINEAR part of some constraint rows as a function of at most 9
// local inputs (each a variable or a difference of two); the linear parts of those rows are
// constant triplets. Kernels are written once, templated on the scalar (double, Dual1, Dual2).

struct KernelConstants {
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d inertia_inv = Eigen::Matrix3d::Identity();
  std::array<Eigen::Vector3d, 4> hip;  // SRBM hips in B
  plant::LegGeometry legs;
  double force_scale = 1.0;
  // R_WB(Theta_k) per knot on the scalar types the kernels use, refilled at the start of every
  // evaluation call (sized once at construction: no allocation while evaluating). Why: ~20
  // elements per interval share the same rotation.
  mutable std::vector<Eigen::Matrix3d> rot0;
  mutable std::vector<plant::Mat3<Dual1<3>>> rot1;
  mutable std::vector<plant::Mat3<Dual2<3>>> rot2;
};

struct Term {
  int var = 0;
  double coef = 1.0;
};
struct Local {
  Term t[2];
  int n = 1;
};

struct Element {
  int leg = 0;
  int knot = 0;    // knot whose Theta the element's rotation uses
  double w = 0.0;  // time weight (dt or dt / 2)
  int num_in = 0;  // the kernel's kIn
  int num_out = 0;
  int rows[4] = {0, 0, 0, 0};
  Local loc[9];
  int jac_begin = 0, hess_begin = 0, hess_end = 0;
};

// One list of elements per kernel kind. The enumerators' order is the order in which the
// evaluation calls add the kinds up.
enum Kind : int {
  kKindEulerRate = 0,   // dynamics
  kKindLegMoment,       // dynamics
  kKindGyro,            // dynamics
  kKindComplementarity, // contact
  kKindNoSlip,          // contact
  kKindHipBox,          // kinematics
  kKindLegLength,       // kinematics
  kKindFootFk,          // kinematics
  kKindTorque,          // kinematics
  kKindKneeHeight,      // kinematics
  kNumKinds
};

template <typename T>
using V3 = plant::Vec3<T>;
template <typename T>
using M3 = plant::Mat3<T>;

// Sub-expressions on 3 inputs, evaluated on the small AD type and lifted (element_ad.h).
template <typename T>
using Sub3 = typename AdTraits<T>::template Sub<3>;
template <typename T>
using Sub6 = typename AdTraits<T>::template Sub<6>;

template <typename S>
V3<S> SubInputs(const double v0, const double v1, const double v2) {
  return V3<S>(MakeSubVariable<S>(v0, 0), MakeSubVariable<S>(v1, 1), MakeSubVariable<S>(v2, 2));
}
template <typename T, typename S>
V3<T> LiftV(const V3<S>& v, int offset) {
  return V3<T>(AdTraits<T>::Lift(v(0), offset), AdTraits<T>::Lift(v(1), offset),
               AdTraits<T>::Lift(v(2), offset));
}
template <typename T, typename S>
M3<T> LiftM(const M3<S>& m, int offset) {
  M3<T> r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = AdTraits<T>::Lift(m(i, j), offset);
  return r;
}
// R_WB = Rz(yaw) Ry(pitch) Rx(roll) in closed form (same as plant::RotationFromEulerZYX, with
// 16 products instead of two 3x3 matrix products).
template <typename S>
M3<S> RotationZyx(const S& roll, const S& pitch, const S& yaw) {
  using std::cos;
  using std::sin;
  const S sr = sin(roll), cr = cos(roll), sp = sin(pitch), cp = cos(pitch), sy = sin(yaw),
          cy = cos(yaw);
  const S spsr = sp * sr, spcr = sp * cr;
  M3<S> r;
  r(0, 0) = cy * cp;
  r(0, 1) = cy * spsr - sy * cr;
  r(0, 2) = cy * spcr + sy * sr;
  r(1, 0) = sy * cp;
  r(1, 1) = sy * spsr + cy * cr;
  r(1, 2) = sy * spcr - cy * sr;
  r(2, 0) = -sp;
  r(2, 1) = cp * sr;
  r(2, 2) = cp * cr;
  return r;
}
inline const Eigen::Matrix3d& Cached(const KernelConstants& kc, int knot, double*) {
  return kc.rot0[knot];
}
inline const M3<Dual1<3>>& Cached(const KernelConstants& kc, int knot, Dual1<3>*) {
  return kc.rot1[knot];
}
inline const M3<Dual2<3>>& Cached(const KernelConstants& kc, int knot, Dual2<3>*) {
  return kc.rot2[knot];
}
// R_WB(Theta_knot) as a 3-input sub-expression (seeded on the element's Theta inputs).
template <typename T>
const M3<Sub3<T>>& SubRotation(const KernelConstants& kc, const Element& e) {
  return Cached(kc, e.knot, static_cast<Sub3<T>*>(nullptr));
}

// x(Theta) * y(q) as a 6-input expression (Theta inputs 0..2, q inputs 3..5).
inline double Mul6(double x, double y) { return x * y; }
inline Dual2<6> Mul6(const Dual2<3>& x, const Dual2<3>& y) {
  return MulDisjointImpl<6>(x, 0, y, 3);
}
// x(r) * y(Theta) as a 6-input expression (r inputs 0..2, Theta inputs 3..5): LegLength order.
inline double MulR(double x, double y) { return x * y; }
inline Dual2<6> MulR(const Dual2<3>& x, const Dual2<3>& y) {
  return MulDisjointImpl<6>(x, 0, y, 3);
}

template <typename K, typename T>
T WeightedSum(const KernelConstants& kc, const Element& e, const T* in, const double* lam) {
  T out[K::kOut];
  K::Eval(kc, e, in, out);
  T s = out[0] * lam[0];
  for (int r = 1; r < K::kOut; ++r) s += out[r] * lam[r];
  return s;
}

// ---------------------------------------------------------------------------------------------
// The tables.

struct LinearTerm {
  int row = 0, var = 0;
  double coef = 0.0;
  int slot = 0;
};
struct JacEntry {
  int slot = 0;
  double coef = 0.0;
};
struct HessEntry {
  int slot = 0;
  int packed = 0;
  double coef = 0.0;
};

inline std::int64_t Key(int r, int c) {
  return (static_cast<std::int64_t>(r) << 32) | static_cast<std::uint32_t>(c);
}

// What the builders read: the problem's fixed data.
struct BuildContext {
  const NlpLayout& layout;
  const LandingNlpOptions& options;
  const plant::SrbmParams& srbm;
  const plant::RobotModel& model;
  double force_scale;
};

struct Tables {
  KernelConstants kc;
  std::array<std::vector<Element>, kNumKinds> elements;
  std::vector<LinearTerm> linear;
  std::vector<double> g_const;
  std::vector<JacEntry> jac_entries;
  std::vector<HessEntry> hess_entries;
  std::vector<int> jac_rows, jac_cols, hess_rows, hess_cols;
  int m = 0;  // rows so far
  // Per row: family and bound rule. Per variable: family (-1 = unbounded) and bound rule.
  std::vector<int> row_family;
  std::vector<Bound> row_bound;
  std::vector<int> var_family;
  std::vector<Bound> var_bound;

  // Objective (landing_nlp_objective.cc). Weighted squares w_i (x_{var_i} - ref_i)^2.
  std::vector<int> obj_slot;  // Hessian slot of each
  std::vector<int> obj_var;
  std::vector<double> obj_weight, obj_ref;
  // Quadratic difference terms w (x_a - x_b)^2 of the regularization (force rate), with the
  // Hessian slots of (a, a), (b, b) and (max, min).
  struct DiffTerm {
    int a, b;
    double w;
    int slot_aa = 0, slot_bb = 0, slot_ab = 0;
  };
  std::vector<DiffTerm> obj_diff;
  // Running quadratic terms w (sum_j a_j x_{var_j} - ref)^2 on up to 4 variables (foot
  // placement, force effort, joint angles, load share), with the Hessian slot of every pair
  // (i >= j in the term's local order, mapped to the global lower triangle).
  struct QuadTerm {
    int n = 0;
    int var[4] = {0, 0, 0, 0};
    double a[4] = {0, 0, 0, 0};
    double w = 0.0, ref = 0.0;
    int slot[10] = {0};
  };
  std::vector<QuadTerm> quad;
  // Foot-placement terms whose reference depends on the condition: quad index, leg, axis.
  struct FootTerm {
    int quad = 0, leg = 0, axis = 0;
  };
  std::vector<FootTerm> foot_terms;

  std::vector<int> euler_index;  // variable index of Theta_k per knot

  // Build-time helpers.
  int NewRow(int family, const Bound& bound) {
    row_family.push_back(family);
    row_bound.push_back(bound);
    g_const.push_back(0.0);
    return m++;
  }
  // Throws common::InternalError if `var` already has a bound family.
  void BoundVariable(int var, int family, const Bound& bound);
  void Lin(int row, int var, double coef) { linear.push_back({row, var, coef, 0}); }
  static Local L(int var) {
    Local l;
    l.t[0] = {var, 1.0};
    l.n = 1;
    return l;
  }
  static Local Diff(int a, int b) {  // x[a] - x[b]
    Local l;
    l.t[0] = {a, 1.0};
    l.t[1] = {b, -1.0};
    l.n = 2;
    return l;
  }
  void AddQuad(std::initializer_list<std::pair<int, double>> vars, double w, double ref) {
    QuadTerm q;
    for (const auto& [v, a] : vars) {
      q.var[q.n] = v;
      q.a[q.n] = a;
      ++q.n;
    }
    q.w = w;
    q.ref = ref;
    quad.push_back(q);
  }
  // Sorted, duplicate-free Jacobian and Hessian patterns and every slot map (after building).
  void Finalize();

  // Refill the per-knot rotation cache of the scalar type S from x (S = double, Dual1<3>,
  // Dual2<3>; the Euler angles seeded as sub-variables 0..2).
  template <typename S>
  void FillRotations(std::span<const double> x, std::vector<M3<S>>& cache) const {
    for (int k = 0; k < static_cast<int>(cache.size()); ++k) {
      const int i = euler_index[k];
      cache[k] = RotationZyx(MakeSubVariable<S>(x[i], 0), MakeSubVariable<S>(x[i + 1], 1),
                             MakeSubVariable<S>(x[i + 2], 2));
    }
  }

  // Evaluation of one kind with kernel K: values of the nonlinear parts added into g, their
  // Jacobian entries into values, lambda-weighted Hessian entries into values.
  template <typename K>
  void AddValues(int kind, std::span<const double> x, std::span<double> g) const {
    double in[9], out[4];
    for (const Element& e : elements[kind]) {
      for (int a = 0; a < K::kIn; ++a) {
        const Local& l = e.loc[a];
        in[a] = l.t[0].coef * x[l.t[0].var] + (l.n == 2 ? l.t[1].coef * x[l.t[1].var] : 0.0);
      }
      K::Eval(kc, e, in, out);
      for (int r = 0; r < K::kOut; ++r) g[e.rows[r]] += out[r];
    }
  }
  template <typename K>
  void AddJacobian(int kind, std::span<const double> x, std::span<double> values) const {
    using D = Dual1<K::kIn>;
    D in[K::kIn], out[K::kOut];
    for (const Element& e : elements[kind]) {
      for (int a = 0; a < K::kIn; ++a) {
        const Local& l = e.loc[a];
        in[a] = D::Variable(
            l.t[0].coef * x[l.t[0].var] + (l.n == 2 ? l.t[1].coef * x[l.t[1].var] : 0.0), a);
      }
      K::Eval(kc, e, in, out);
      const JacEntry* je = jac_entries.data() + e.jac_begin;
      for (int r = 0; r < K::kOut; ++r) {
        for (int a = 0; a < K::kIn; ++a) {
          for (int t = 0; t < e.loc[a].n; ++t, ++je) values[je->slot] += je->coef * out[r].g[a];
        }
      }
    }
  }
  template <typename K>
  void AddHessian(int kind, std::span<const double> x, std::span<const double> lambda,
                  std::span<double> values) const {
    using D = Dual2<K::kIn>;
    D in[K::kIn];
    for (const Element& e : elements[kind]) {
      bool any = false;
      for (int r = 0; r < K::kOut; ++r) any = any || lambda[e.rows[r]] != 0.0;
      if (!any) continue;
      for (int a = 0; a < K::kIn; ++a) {
        const Local& l = e.loc[a];
        in[a] = D::Variable(
            l.t[0].coef * x[l.t[0].var] + (l.n == 2 ? l.t[1].coef * x[l.t[1].var] : 0.0), a);
      }
      double lam[4];
      for (int r = 0; r < K::kOut; ++r) lam[r] = lambda[e.rows[r]];
      const D s = K::Weighted(kc, e, in, lam);
      const double* h = s.h;
      for (int i = e.hess_begin; i < e.hess_end; ++i) {
        const HessEntry& he = hess_entries[i];
        values[he.slot] += he.coef * h[he.packed];
      }
    }
  }
};

// ---------------------------------------------------------------------------------------------
// The families. Build* add rows (with their bounds), linear terms, elements and variable
// bounds; Add*Values / Add*Jacobian / Add*Hessian add the family's element kinds.

// landing_nlp_dynamics.cc: dynamics rows of interval k; the initial, state_bounds and terminal
// variable-bound families.
void BuildDynamics(const BuildContext& ctx, Tables& t, int k);
void BuildStateBounds(const BuildContext& ctx, Tables& t);
void AddDynamicsValues(const Tables& t, std::span<const double> x, std::span<double> g);
void AddDynamicsJacobian(const Tables& t, std::span<const double> x, std::span<double> values);
void AddDynamicsHessian(const Tables& t, std::span<const double> x,
                        std::span<const double> lambda, std::span<double> values);

// landing_nlp_contact.cc: complementarity, no_slip and friction rows of leg l in interval k;
// the contact_bounds variable family.
void BuildContact(const BuildContext& ctx, Tables& t, int k, int l);
void BuildContactBounds(const BuildContext& ctx, Tables& t);
void AddContactValues(const Tables& t, std::span<const double> x, std::span<double> g);
void AddContactJacobian(const Tables& t, std::span<const double> x, std::span<double> values);
void AddContactHessian(const Tables& t, std::span<const double> x,
                       std::span<const double> lambda, std::span<double> values);

// landing_nlp_kinematics.cc: kinematic_box, leg_length, foot_fk, torque and knee_height rows
// of leg l in interval k; the joint_limits variable family.
void BuildKinematics(const BuildContext& ctx, Tables& t, int k, int l);
void BuildJointLimits(const BuildContext& ctx, Tables& t);
void AddKinematicsValues(const Tables& t, std::span<const double> x, std::span<double> g);
void AddKinematicsJacobian(const Tables& t, std::span<const double> x,
                           std::span<double> values);
void AddKinematicsHessian(const Tables& t, std::span<const double> x,
                          std::span<const double> lambda, std::span<double> values);

// landing_nlp_objective.cc: the cost terms (before Finalize), the condition-dependent foot
// references, and the cost's value, gradient and Hessian share.
void BuildObjective(const BuildContext& ctx, Tables& t);
void UpdateObjectiveCondition(const plant::SrbmParams& srbm, const LandingNlpOptions& options,
                              const FallCondition& condition, Tables& t);
double ObjectiveValue(const Tables& t, std::span<const double> x);
void ObjectiveGradientValues(const Tables& t, std::span<const double> x, std::span<double> grad);
void AddObjectiveHessian(const Tables& t, double sigma, std::span<double> values);

}  // namespace landkit::solvers::nlp_detail

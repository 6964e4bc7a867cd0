// The landing NLP: options, YAML loading, structure building and the element-wise evaluation of
// values and exact derivatives (see landing_nlp.h for the formulation).
#include "solvers/planning/landing_nlp.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "plant/leg_kinematics.h"
#include "plant/rotation.h"
#include "solvers/planning/element_ad.h"
#include "solvers/planning/initial_guess.h"
#include "toolkit/common/error.h"

namespace landkit::solvers {

namespace {

constexpr double kInf = 1e20;
using common::ConfigError;

bool Finite3(const Eigen::Vector3d& v) { return v.allFinite(); }

// ---------------------------------------------------------------------------------------------
// Strict YAML map reader: every requested key must exist; Finish() rejects keys never read.
class StrictMap {
 public:
  StrictMap(const YAML::Node& node, std::string file) : node_(node), file_(std::move(file)) {
    if (!node_.IsMap()) throw ConfigError(file_, "<root>", "expected a YAML map");
  }
  YAML::Node Get(const std::string& key) {
    const YAML::Node n = node_[key];
    if (!n) throw ConfigError(file_, key, "missing key");
    read_.insert(key);
    return n;
  }
  double Double(const std::string& key) {
    const YAML::Node n = Get(key);
    try {
      const double v = n.as<double>();
      if (!std::isfinite(v)) throw ConfigError(file_, key, "must be finite");
      return v;
    } catch (const YAML::Exception&) {
      throw ConfigError(file_, key, "expected a number");
    }
  }
  bool Bool(const std::string& key) {
    const YAML::Node n = Get(key);
    try {
      return n.as<bool>();
    } catch (const YAML::Exception&) {
      throw ConfigError(file_, key, "expected true or false");
    }
  }
  std::string String(const std::string& key) {
    const YAML::Node n = Get(key);
    if (!n.IsScalar()) throw ConfigError(file_, key, "expected a string");
    return n.as<std::string>();
  }
  std::vector<double> DoubleList(const std::string& key) {
    const YAML::Node n = Get(key);
    if (!n.IsSequence()) throw ConfigError(file_, key, "expected a list of numbers");
    std::vector<double> out;
    for (const auto& e : n) {
      try {
        out.push_back(e.as<double>());
      } catch (const YAML::Exception&) {
        throw ConfigError(file_, key, "expected a list of numbers");
      }
    }
    return out;
  }
  void Finish() const {
    for (const auto& kv : node_) {
      const std::string key = kv.first.as<std::string>();
      if (!read_.count(key)) throw ConfigError(file_, key, "unknown key");
    }
  }

 private:
  YAML::Node node_;
  std::string file_;
  std::set<std::string> read_;
};

YAML::Node LoadYamlFile(const std::string& path) {
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path, "<file>", "cannot open");
  } catch (const YAML::Exception& e) {
    throw ConfigError(path, "<file>", std::string("YAML parse error: ") + e.what());
  }
}

// ---------------------------------------------------------------------------------------------
// Element kernels. Each computes the NONLINEAR part of some constraint rows as a function of at
// most 9 local inputs (each a variable or a difference of two); the linear parts of those rows
// are constant triplets. Written once, templated on the scalar (double, Dual1, Dual2).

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
  int knot = 0;  // knot whose Theta the element's rotation uses
  double w = 0.0;  // time weight (dt or dt / 2)
  int num_out = 0;
  int rows[4] = {0, 0, 0, 0};
  Local loc[9];
  int jac_begin = 0, hess_begin = 0, hess_end = 0;
};

template <typename T>
using V3 = plant::Vec3<T>;
template <typename T>
using M3 = plant::Mat3<T>;

template <typename T>
M3<T> CastM(const Eigen::Matrix3d& m) {
  return m.template cast<T>();
}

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
inline const Eigen::Matrix3d& Cached(const KernelConstants& kc, int knot, double*) { return kc.rot0[knot]; }
inline const M3<Dual1<3>>& Cached(const KernelConstants& kc, int knot, Dual1<3>*) { return kc.rot1[knot]; }
inline const M3<Dual2<3>>& Cached(const KernelConstants& kc, int knot, Dual2<3>*) { return kc.rot2[knot]; }
// R_WB(Theta_knot) as a 3-input sub-expression (seeded on the element's Theta inputs).
template <typename T>
const M3<Sub3<T>>& SubRotation(const KernelConstants& kc, const Element& e) {
  return Cached(kc, e.knot, static_cast<Sub3<T>*>(nullptr));
}

// x(Theta) * y(q) as a 6-input expression (Theta inputs 0..2, q inputs 3..5).
inline double Mul6(double x, double y) { return x * y; }
inline Dual2<6> Mul6(const Dual2<3>& x, const Dual2<3>& y) { return MulDisjointImpl<6>(x, 0, y, 3); }
// x(r) * y(Theta) as a 6-input expression (r inputs 0..2, Theta inputs 3..5): LegLength order.
inline double MulR(double x, double y) { return x * y; }
inline Dual2<6> MulR(const Dual2<3>& x, const Dual2<3>& y) { return MulDisjointImpl<6>(x, 0, y, 3); }

template <typename K, typename T>
T WeightedSum(const KernelConstants& kc, const Element& e, const T* in, const double* lam) {
  T out[K::kOut];
  K::Eval(kc, e, in, out);
  T s = out[0] * lam[0];
  for (int r = 1; r < K::kOut; ++r) s += out[r] * lam[r];
  return s;
}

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
    const Eigen::Vector3d mu =
        (-e.w * kc.force_scale) * kc.inertia_inv.transpose() * Eigen::Vector3d(lam[0], lam[1], lam[2]);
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

// s ft_z c_z. Inputs: ft_z, c_z.
struct ComplementarityKernel {
  static constexpr int kIn = 2, kOut = 1;
  template <typename T>
  static void Eval(const KernelConstants& kc, const Element&, const T* in, T* out) {
    out[0] = (in[0] * in[1]) * kc.force_scale;
  }
  template <typename T>
  static T Weighted(const KernelConstants& kc, const Element& e, const T* in, const double* lam) {
    return WeightedSum<ComplementarityKernel>(kc, e, in, lam);
  }
};

// s ft_z d, d = c_{k+1} - c_k. Inputs: ft_z, d (3).
struct NoSlipKernel {
  static constexpr int kIn = 4, kOut = 3;
  template <typename T>
  static void Eval(const KernelConstants& kc, const Element&, const T* in, T* out) {
    const T sf = in[0] * kc.force_scale;
    for (int i = 0; i < 3; ++i) out[i] = sf * in[1 + i];
  }
  template <typename T>
  static T Weighted(const KernelConstants& kc, const Element& e, const T* in, const double* lam) {
    return WeightedSum<NoSlipKernel>(kc, e, in, lam);
  }
};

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

enum Kind : int {
  kKindEulerRate = 0,
  kKindLegMoment,
  kKindGyro,
  kKindComplementarity,
  kKindNoSlip,
  kKindHipBox,
  kKindLegLength,
  kKindFootFk,
  kKindTorque,
  kKindKneeHeight,
  kNumKinds
};

constexpr int KindInputs(int kind) {
  constexpr int n[] = {EulerRateKernel::kIn,  LegMomentKernel::kIn,       GyroKernel::kIn,
                       ComplementarityKernel::kIn, NoSlipKernel::kIn,     HipBoxKernel::kIn,
                       LegLengthKernel::kIn,  FootFkKernel::kIn,          TorqueKernel::kIn,
                       KneeHeightKernel::kIn};
  return n[kind];
}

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

std::int64_t Key(int r, int c) { return (static_cast<std::int64_t>(r) << 32) | static_cast<std::uint32_t>(c); }

}  // namespace

// ---------------------------------------------------------------------------------------------
// Conditions and options.

void ValidateCondition(const FallCondition& c) {
  if (!Finite3(c.rpy) || !Finite3(c.omega_B) || !Finite3(c.v_W))
    throw ConfigError("fall condition: every value must be finite");
  if (std::abs(c.rpy(1)) >= M_PI / 2)
    throw ConfigError("fall condition: |pitch| must be < pi/2 (ZYX Euler singularity), got " +
                      std::to_string(c.rpy(1)));
  if (c.v_W(2) > 0.0)
    throw ConfigError("fall condition: v_z must be <= 0 (falling), got " +
                      std::to_string(c.v_W(2)));
}

void BoxParams::Validate() const {
  auto req = [](bool ok, const std::string& what) {
    if (!ok) throw ConfigError("box params: " + what);
  };
  req(std::isfinite(b_max_x) && b_max_x >= 0, "b_max_x must be finite and >= 0");
  req(std::isfinite(b_max_y) && b_max_y >= 0, "b_max_y must be finite and >= 0");
  req(std::isfinite(v_max) && v_max > 0, "v_max must be > 0");
  req(std::isfinite(x_half) && x_half > 0, "x_half must be > 0");
  req(std::isfinite(y_outboard) && std::isfinite(y_inboard) && y_outboard + y_inboard > 0,
      "y_outboard + y_inboard must be > 0");
  req(std::isfinite(z_min) && std::isfinite(z_max) && z_min < z_max && z_max < 0,
      "need z_min < z_max < 0");
}

Eigen::Vector2d BoxParams::Widening(const Eigen::Vector3d& v_B) const {
  if (!velocity_adaptive) return Eigen::Vector2d::Zero();
  return {b_max_x * std::min(std::abs(v_B.x()), v_max) / v_max,
          b_max_y * std::min(std::abs(v_B.y()), v_max) / v_max};
}

BoxParams LoadBoxParams(const std::string& yaml_path) {
  StrictMap m(LoadYamlFile(yaml_path), yaml_path);
  BoxParams b;
  b.b_max_x = m.Double("b_max_x");
  b.b_max_y = m.Double("b_max_y");
  b.v_max = m.Double("v_max");
  b.velocity_adaptive = m.Bool("velocity_adaptive");
  b.x_half = m.Double("x_half");
  b.y_outboard = m.Double("y_outboard");
  b.y_inboard = m.Double("y_inboard");
  b.z_min = m.Double("z_min");
  b.z_max = m.Double("z_max");
  m.Finish();
  try {
    b.Validate();
  } catch (const ConfigError& e) {
    throw ConfigError(yaml_path + ": " + e.what());
  }
  return b;
}

const char* TranscriptionName(Transcription t) {
  switch (t) {
    case Transcription::kForwardEuler:
      return "forward_euler";
    case Transcription::kTrapezoidal:
      return "trapezoidal";
    case Transcription::kTrapezoidalFull:
      return "trapezoidal_full";
  }
  return "?";
}

Transcription ParseTranscription(const std::string& name) {
  for (Transcription t : {Transcription::kForwardEuler, Transcription::kTrapezoidal,
                          Transcription::kTrapezoidalFull}) {
    if (name == TranscriptionName(t)) return t;
  }
  throw ConfigError("transcription: unknown '" + name +
                    "' (expected forward_euler, trapezoidal or trapezoidal_full)");
}

const char* ObjectiveName(Objective o) {
  return o == Objective::kTerminal ? "terminal" : "regularized";
}

Objective ParseObjective(const std::string& name) {
  if (name == "terminal") return Objective::kTerminal;
  if (name == "regularized") return Objective::kRegularized;
  throw ConfigError("objective: unknown '" + name + "' (expected terminal or regularized)");
}

const char* InitialFeetName(InitialFeet f) {
  return f == InitialFeet::kWorldVertical ? "world_vertical" : "body_frame";
}

InitialFeet ParseInitialFeet(const std::string& name) {
  if (name == "world_vertical") return InitialFeet::kWorldVertical;
  if (name == "body_frame") return InitialFeet::kBodyFrame;
  throw ConfigError("initial_feet: unknown '" + name +
                    "' (expected world_vertical or body_frame)");
}

void LandingNlpOptions::Validate() const {
  auto req = [](bool ok, const std::string& what) {
    if (!ok) throw ConfigError("landing NLP options: " + what);
  };
  req(dt.size() >= 2, "dt needs at least 2 intervals");
  for (double d : dt) req(std::isfinite(d) && d > 0 && d <= 1.0, "every dt must be in (0, 1] s");
  auto pos = [&](double v, const char* name) {
    req(std::isfinite(v) && v > 0, std::string(name) + " must be finite and > 0");
  };
  pos(complementarity_eps, "complementarity_eps");
  pos(no_slip_eps, "no_slip_eps");
  pos(mu, "mu");
  pos(pyramid_factor, "pyramid_factor");
  pos(l_max, "l_max");
  pos(l_td, "l_td");
  req(l_td <= l_max, "l_td must be <= l_max");
  pos(fk_tolerance, "fk_tolerance");
  pos(z_min, "z_min");
  req(std::isfinite(pitch_max) && pitch_max > 0 && pitch_max < M_PI / 2,
      "pitch_max must be in (0, pi/2)");
  pos(terminal_z_min, "terminal_z_min");
  pos(terminal_roll_pitch_max, "terminal_roll_pitch_max");
  pos(terminal_omega_max, "terminal_omega_max");
  pos(z_ref, "z_ref");
  for (double w : {weight_z, weight_roll_pitch, weight_omega, weight_velocity, weight_omega_running,
                   weight_force_rate, weight_foot, weight_force_effort, weight_joint,
                   weight_load_share})
    req(std::isfinite(w) && w >= 0, "cost weights must be finite and >= 0");
  req(std::isfinite(force_effort_fz_share) && force_effort_fz_share >= 0,
      "force_effort_fz_share must be finite and >= 0");
  req(std::isfinite(stage1_complementarity_eps) && stage1_complementarity_eps >= 0,
      "stage1_complementarity_eps must be finite and >= 0 (0 = same as complementarity_eps)");
  req(crouch_q.allFinite(), "crouch_q must be finite");
  req(std::isfinite(foot_slope_front) && std::abs(foot_slope_front) <= 1.0 &&
          std::isfinite(foot_slope_hind) && std::abs(foot_slope_hind) <= 1.0,
      "foot_slope_front and foot_slope_hind must be in [-1, 1]");
  req(std::isfinite(knee_min_height), "knee_min_height must be finite");
  box.Validate();
}

LandingNlpOptions LoadLandingNlpOptions(const std::string& yaml_path) {
  StrictMap m(LoadYamlFile(yaml_path), yaml_path);
  LandingNlpOptions o;
  o.dt = m.DoubleList("dt");
  o.transcription = ParseTranscription(m.String("transcription"));
  o.kinematics = m.Bool("kinematics");
  o.scale_forces = m.Bool("scale_forces");
  o.knee_constraint = m.Bool("knee_constraint");
  o.knee_min_height = m.Double("knee_min_height");
  o.complementarity_eps = m.Double("complementarity_eps");
  o.no_slip_eps = m.Double("no_slip_eps");
  o.mu = m.Double("mu");
  o.pyramid_factor = m.Double("pyramid_factor");
  o.l_max = m.Double("l_max");
  o.l_td = m.Double("l_td");
  o.fk_tolerance = m.Double("fk_tolerance");
  o.z_min = m.Double("z_min");
  o.pitch_max = m.Double("pitch_max");
  o.terminal_z_min = m.Double("terminal_z_min");
  o.terminal_roll_pitch_max = m.Double("terminal_roll_pitch_max");
  o.terminal_omega_max = m.Double("terminal_omega_max");
  o.z_ref = m.Double("z_ref");
  o.weight_z = m.Double("weight_z");
  o.weight_roll_pitch = m.Double("weight_roll_pitch");
  o.weight_omega = m.Double("weight_omega");
  o.weight_velocity = m.Double("weight_velocity");
  o.weight_omega_running = m.Double("weight_omega_running");
  o.weight_force_rate = m.Double("weight_force_rate");
  o.stage1_complementarity_eps = m.Double("stage1_complementarity_eps");
  try {
    o.objective = ParseObjective(m.String("objective"));
    o.initial_feet = ParseInitialFeet(m.String("initial_feet"));
  } catch (const ConfigError& e) {
    throw ConfigError(yaml_path + ": " + e.what());
  }
  o.weight_foot = m.Double("weight_foot");
  o.foot_slope_front = m.Double("foot_slope_front");
  o.foot_slope_hind = m.Double("foot_slope_hind");
  o.weight_force_effort = m.Double("weight_force_effort");
  o.weight_joint = m.Double("weight_joint");
  o.weight_load_share = m.Double("weight_load_share");
  o.force_effort_fz_share = m.Double("force_effort_fz_share");
  o.heading_frame = m.Bool("heading_frame");
  const std::string gq = m.String("guess_joint_angles");
  if (gq == "crouch") {
    o.guess_joint_angles = GuessJointAngles::kCrouch;
  } else if (gq == "ik") {
    o.guess_joint_angles = GuessJointAngles::kInverseKinematics;
  } else {
    throw ConfigError(yaml_path, "guess_joint_angles", "expected crouch or ik, got '" + gq + "'");
  }
  const std::vector<double> cq = m.DoubleList("crouch_q");
  if (cq.size() != 3) throw ConfigError(yaml_path, "crouch_q", "expected 3 numbers");
  o.crouch_q = Eigen::Vector3d(cq[0], cq[1], cq[2]);
  const std::string box = m.String("box");
  m.Finish();
  const std::filesystem::path box_path =
      std::filesystem::path(box).is_absolute()
          ? std::filesystem::path(box)
          : std::filesystem::path(yaml_path).parent_path() / box;
  o.box = LoadBoxParams(box_path.string());
  try {
    o.Validate();
  } catch (const ConfigError& e) {
    throw ConfigError(yaml_path + ": " + e.what());
  }
  return o;
}

InitialState MakeInitialState(const plant::SrbmParams& srbm, const LandingNlpOptions& options,
                              const FallCondition& condition) {
  const Eigen::Matrix3d r = plant::RotationFromEulerZYX<double>(condition.rpy);
  const Eigen::Vector3d down = options.initial_feet == InitialFeet::kBodyFrame
                                   ? Eigen::Vector3d(r * Eigen::Vector3d(0, 0, -options.l_td))
                                   : Eigen::Vector3d(0, 0, -options.l_td);
  // Lowest of the feet (and of a foot below the COM itself), relative to the COM.
  double lowest = down.z();
  for (int l = 0; l < 4; ++l) lowest = std::min(lowest, (r * srbm.hip_in_body[l] + down).z());
  const double z1 = -lowest + std::abs(condition.v_W.z() * options.dt.front());
  InitialState s;
  s.x0 << 0.0, 0.0, z1, condition.rpy, condition.omega_B, condition.v_W;
  const Eigen::Vector3d p(0.0, 0.0, z1);
  for (int l = 0; l < 4; ++l) s.c0.segment<3>(3 * l) = p + r * srbm.hip_in_body[l] + down;
  s.box_widening = options.box.Widening(r.transpose() * condition.v_W);
  return s;
}

std::array<Eigen::Vector2d, 4> NominalFootholds(const plant::SrbmParams& srbm,
                                                const LandingNlpOptions& options,
                                                const FallCondition& condition) {
  const double yaw = condition.rpy.z();
  const Eigen::Matrix2d rz = Eigen::Rotation2Dd(yaw).toRotationMatrix();
  const Eigen::Vector2d v_h = rz.transpose() * condition.v_W.head<2>();
  const double vz = std::max(std::abs(condition.v_W.z()), 1e-3);
  std::array<Eigen::Vector2d, 4> n;
  for (int l = 0; l < 4; ++l) {
    const double slope = l < 2 ? options.foot_slope_front : options.foot_slope_hind;
    Eigen::Vector2d d;
    for (int a = 0; a < 2; ++a) d(a) = options.l_td * std::tan(slope * std::atan(v_h(a) / vz));
    // Relative to where the COM is at the expected touchdown (knot 1), x = y = 0 at knot 0.
    n[l] = condition.v_W.head<2>() * options.dt.front() + rz * (srbm.hip_in_body[l].head<2>() + d);
  }
  return n;
}

const std::string& NlpFamilyName(int family) {
  static const std::string kNames[kNumFamilies + 1] = {
      "dynamics",     "complementarity", "no_slip",  "friction",       "kinematic_box",
      "leg_length",   "foot_fk",         "torque",   "knee_height",    "initial",        "state_bounds",
      "terminal",     "contact_bounds",  "joint_limits", "unknown"};
  if (family < 0 || family >= kNumFamilies) return kNames[kNumFamilies];
  return kNames[family];
}

// ---------------------------------------------------------------------------------------------
// Structure and evaluation.

struct LandingNlp::Impl {
  KernelConstants kc;
  std::array<std::vector<Element>, kNumKinds> elements;
  std::vector<LinearTerm> linear;
  std::vector<double> g_const;
  std::vector<JacEntry> jac_entries;
  std::vector<HessEntry> hess_entries;
  std::vector<int> jac_rows, jac_cols, hess_rows, hess_cols;
  std::vector<int> obj_slot;  // Hessian slot of each weighted terminal state entry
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
  // placement, force effort, joint angles), with the Hessian slot of every pair (i >= j in the
  // term's local order, mapped to the global lower triangle).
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
  int m = 0;

  // Build-time helpers.
  int NewRow(std::vector<int>& row_family, int family) {
    row_family.push_back(family);
    g_const.push_back(0.0);
    return m++;
  }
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
  std::vector<int> euler_index;  // variable index of Theta_k per knot

  // Evaluation: values of the nonlinear parts into g.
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

void LandingNlp::Impl::Finalize() {
  // Jacobian pattern: linear terms + element (row, var) pairs, deduplicated and sorted.
  std::vector<std::int64_t> jkeys;
  for (const LinearTerm& t : linear) jkeys.push_back(Key(t.row, t.var));
  std::vector<std::int64_t> hkeys;
  for (int kind = 0; kind < kNumKinds; ++kind) {
    for (const Element& e : elements[kind]) {
      const int nin = KindInputs(kind);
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
    const int nin = KindInputs(kind);
    for (Element& e : elements[kind]) {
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

LandingNlp::~LandingNlp() = default;

LandingNlp::LandingNlp(const plant::RobotModel& model, const plant::SrbmParams& srbm,
                       const LandingNlpOptions& options)
    : model_(model), srbm_(srbm), options_(options), impl_(std::make_unique<Impl>()) {
  options_.Validate();
  if (!(srbm_.mass > 0) || !std::isfinite(srbm_.mass))
    throw ConfigError("landing NLP: SRBM mass must be > 0");
  const int num_knots = options_.NumKnots();
  layout_ = NlpLayout(num_knots, options_.kinematics);
  force_scale_ = options_.scale_forces ? srbm_.mass * srbm_.gravity / 4.0 : 1.0;
  Impl& im = *impl_;
  im.kc.inertia = srbm_.inertia_B;
  im.kc.inertia_inv = srbm_.inertia_B_inv;
  im.kc.hip = srbm_.hip_in_body;
  im.kc.legs = model_.legs;
  im.kc.force_scale = force_scale_;
  im.kc.rot0.resize(num_knots);
  im.kc.rot1.resize(num_knots);
  im.kc.rot2.resize(num_knots);
  for (int k = 0; k < num_knots; ++k) im.euler_index.push_back(layout_.Euler(k));

  const NlpLayout& L = layout_;
  const int ni = L.NumIntervals();
  const Transcription tr = options_.transcription;
  const double a_fr = options_.pyramid_factor * options_.mu;
  using Im = Impl;

  for (int k = 0; k < ni; ++k) {
    const double dt = options_.dt[k];
    // --- dynamics (12 rows).
    int dyn[12];
    for (int i = 0; i < 12; ++i) dyn[i] = im.NewRow(row_family_, kFamDynamics);
    for (int i = 0; i < 12; ++i) {
      im.Lin(dyn[i], L.State(k + 1) + i, 1.0);
      im.Lin(dyn[i], L.State(k) + i, -1.0);
    }
    const bool trap_p = tr != Transcription::kForwardEuler;
    const bool trap_w = tr == Transcription::kTrapezoidalFull;
    for (int a = 0; a < 3; ++a) {
      if (trap_p) {
        im.Lin(dyn[a], L.Velocity(k) + a, -0.5 * dt);
        im.Lin(dyn[a], L.Velocity(k + 1) + a, -0.5 * dt);
      } else {
        im.Lin(dyn[a], L.Velocity(k) + a, -dt);
      }
      for (int l = 0; l < 4; ++l) im.Lin(dyn[9 + a], L.Force(k, l) + a, -dt * force_scale_ / srbm_.mass);
    }
    im.g_const[dyn[11]] = dt * srbm_.gravity;
    auto euler_rate = [&](int knot, double w) {
      Element e;
      e.w = w;
      e.num_out = 3;
      for (int i = 0; i < 3; ++i) e.rows[i] = dyn[3 + i];
      e.loc[0] = Im::L(L.Euler(knot));
      e.loc[1] = Im::L(L.Euler(knot) + 1);
      for (int i = 0; i < 3; ++i) e.loc[2 + i] = Im::L(L.Omega(knot) + i);
      im.elements[kKindEulerRate].push_back(e);
    };
    auto moment = [&](int knot, double w) {
      Element g;
      g.w = w;
      g.num_out = 3;
      for (int i = 0; i < 3; ++i) g.rows[i] = dyn[6 + i];
      for (int i = 0; i < 3; ++i) g.loc[i] = Im::L(L.Omega(knot) + i);
      im.elements[kKindGyro].push_back(g);
      for (int l = 0; l < 4; ++l) {
        Element e;
        e.leg = l;
        e.knot = knot;
        e.w = w;
        e.num_out = 3;
        for (int i = 0; i < 3; ++i) e.rows[i] = dyn[6 + i];
        for (int i = 0; i < 3; ++i) {
          e.loc[i] = Im::L(L.Euler(knot) + i);
          e.loc[3 + i] = Im::Diff(L.Foot(k, l) + i, L.Position(knot) + i);
          e.loc[6 + i] = Im::L(L.Force(k, l) + i);
        }
        im.elements[kKindLegMoment].push_back(e);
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

    for (int l = 0; l < 4; ++l) {
      const int fz = L.Force(k, l) + 2, cz = L.Foot(k, l) + 2;
      {  // complementarity
        Element e;
        e.num_out = 1;
        e.rows[0] = im.NewRow(row_family_, kFamComplementarity);
        e.loc[0] = Im::L(fz);
        e.loc[1] = Im::L(cz);
        im.elements[kKindComplementarity].push_back(e);
      }
      if (k + 1 < ni) {  // no-slip
        Element e;
        e.num_out = 3;
        for (int i = 0; i < 3; ++i) e.rows[i] = im.NewRow(row_family_, kFamNoSlip);
        e.loc[0] = Im::L(fz);
        for (int i = 0; i < 3; ++i) e.loc[1 + i] = Im::Diff(L.Foot(k + 1, l) + i, L.Foot(k, l) + i);
        im.elements[kKindNoSlip].push_back(e);
      }
      for (int a = 0; a < 2; ++a) {  // friction pyramid: f_a - a f_z <= 0, f_a + a f_z >= 0
        const int r1 = im.NewRow(row_family_, kFamFriction);
        im.Lin(r1, L.Force(k, l) + a, 1.0);
        im.Lin(r1, fz, -a_fr);
        const int r2 = im.NewRow(row_family_, kFamFriction);
        im.Lin(r2, L.Force(k, l) + a, 1.0);
        im.Lin(r2, fz, a_fr);
      }
      if (k >= 1) {  // kinematic box + leg length (all-fixed at k = 0: skipped)
        Element e;
        e.leg = l;
        e.knot = k;
        e.num_out = 3;
        for (int i = 0; i < 3; ++i) {
          e.rows[i] = im.NewRow(row_family_, kFamKinematicBox);
          im.Lin(e.rows[i], L.Foot(k, l) + i, 1.0);
          im.Lin(e.rows[i], L.Position(k) + i, -1.0);
          e.loc[i] = Im::L(L.Euler(k) + i);
        }
        im.elements[kKindHipBox].push_back(e);
        Element len;
        len.leg = l;
        len.knot = k;
        len.num_out = 1;
        len.rows[0] = im.NewRow(row_family_, kFamLegLength);
        for (int i = 0; i < 3; ++i) {
          len.loc[i] = Im::Diff(L.Foot(k, l) + i, L.Position(k) + i);
          len.loc[3 + i] = Im::L(L.Euler(k) + i);
        }
        im.elements[kKindLegLength].push_back(len);
      }
      if (options_.kinematics) {
        Element e;
        e.leg = l;
        e.knot = k;
        e.num_out = 3;
        for (int i = 0; i < 3; ++i) {
          e.rows[i] = im.NewRow(row_family_, kFamFootFk);
          im.Lin(e.rows[i], L.Foot(k, l) + i, 1.0);
          im.Lin(e.rows[i], L.Position(k) + i, -1.0);
          e.loc[i] = Im::L(L.Euler(k) + i);
          e.loc[3 + i] = Im::L(L.Joint(k, l) + i);
        }
        im.elements[kKindFootFk].push_back(e);
        Element t;
        t.leg = l;
        t.knot = k;
        t.num_out = 3;
        for (int i = 0; i < 3; ++i) {
          t.rows[i] = im.NewRow(row_family_, kFamTorque);
          t.loc[i] = Im::L(L.Euler(k) + i);
          t.loc[3 + i] = Im::L(L.Joint(k, l) + i);
          t.loc[6 + i] = Im::L(L.Force(k, l) + i);
        }
        im.elements[kKindTorque].push_back(t);
        if (options_.knee_constraint) {
          Element kh;
          kh.leg = l;
          kh.knot = k;
          kh.num_out = 1;
          kh.rows[0] = im.NewRow(row_family_, kFamKneeHeight);
          im.Lin(kh.rows[0], L.Position(k) + 2, 1.0);
          for (int i = 0; i < 3; ++i) {
            kh.loc[i] = Im::L(L.Euler(k) + i);
            kh.loc[3 + i] = Im::L(L.Joint(k, l) + i);
          }
          im.elements[kKindKneeHeight].push_back(kh);
        }
      }
    }
  }
  // Terminal cost.
  const int last = L.State(num_knots - 1);
  const double wts[12] = {0,
                          0,
                          options_.weight_z,
                          options_.weight_roll_pitch,
                          options_.weight_roll_pitch,
                          0,
                          options_.weight_omega,
                          options_.weight_omega,
                          options_.weight_omega,
                          options_.weight_velocity,
                          options_.weight_velocity,
                          options_.weight_velocity};
  for (int i = 0; i < 12; ++i) {
    if (wts[i] == 0.0) continue;
    im.obj_var.push_back(last + i);
    im.obj_weight.push_back(wts[i]);
    im.obj_ref.push_back(i == 2 ? options_.z_ref : 0.0);
  }
  const bool running = options_.objective == Objective::kRegularized;
  if (running && options_.weight_omega_running > 0.0) {
    for (int k = 1; k + 1 < num_knots; ++k) {
      for (int i = 0; i < 3; ++i) {
        im.obj_var.push_back(L.Omega(k) + i);
        im.obj_weight.push_back(options_.weight_omega_running * options_.dt[k]);
        im.obj_ref.push_back(0.0);
      }
    }
  }
  if (running && options_.weight_force_rate > 0.0) {
    // (ft_{k+1} - ft_k)^2 per leg and axis in the scaled forces (units of m g / 4).
    for (int k = 0; k + 1 < ni; ++k)
      for (int i = 0; i < 12; ++i)
        im.obj_diff.push_back({L.Force(k + 1) + i, L.Force(k) + i, options_.weight_force_rate});
  }
  if (running && options_.weight_foot > 0.0) {
    // c_k,a - n_a per leg and horizontal axis; the world target n is set by SetCondition.
    for (int k = 1; k < ni; ++k)
      for (int l = 0; l < 4; ++l)
        for (int a = 0; a < 2; ++a) {
          im.foot_terms.push_back({static_cast<int>(im.quad.size()), l, a});
          im.AddQuad({{L.Foot(k, l) + a, 1.0}}, options_.weight_foot * options_.dt[k], 0.0);
        }
  }
  if (running && options_.weight_force_effort > 0.0) {
    // f_z reference of the effort term in the optimized (scaled) forces.
    const double fz_share_ref =
        options_.force_effort_fz_share * srbm_.mass * srbm_.gravity / 4.0 / force_scale_;
    for (int k = 0; k < ni; ++k)
      for (int i = 0; i < 12; ++i)
        im.AddQuad({{L.Force(k) + i, 1.0}}, options_.weight_force_effort * options_.dt[k],
                   i % 3 == 2 ? fz_share_ref : 0.0);
  }
  if (running && options_.weight_load_share > 0.0) {
    // (ft_z,l - mean over the four legs of ft_z)^2 per interval and leg, scaled forces.
    for (int k = 0; k < ni; ++k)
      for (int l = 0; l < 4; ++l) {
        const int o1 = (l + 1) % 4, o2 = (l + 2) % 4, o3 = (l + 3) % 4;
        im.AddQuad({{L.Force(k) + 3 * l + 2, 0.75},
                    {L.Force(k) + 3 * o1 + 2, -0.25},
                    {L.Force(k) + 3 * o2 + 2, -0.25},
                    {L.Force(k) + 3 * o3 + 2, -0.25}},
                   options_.weight_load_share * options_.dt[k], 0.0);
      }
  }
  if (running && options_.weight_joint > 0.0 && options_.kinematics) {
    for (int k = 0; k < ni; ++k)
      for (int l = 0; l < 4; ++l)
        for (int j = 0; j < 3; ++j)
          im.AddQuad({{L.Joint(k, l) + j, 1.0}}, options_.weight_joint * options_.dt[k],
                     options_.crouch_q(j));
  }
  im.Finalize();

  const int n = L.NumVariables();
  x_l_.assign(n, -kInf);
  x_u_.assign(n, kInf);
  g_l_.assign(im.m, -kInf);
  g_u_.assign(im.m, kInf);
  x_init_.assign(n, 0.0);
  var_family_.assign(n, -1);
  SetCondition(FallCondition{});
}

void LandingNlp::SetCondition(const FallCondition& condition) {
  ValidateCondition(condition);
  condition_ = condition;
  initial_ = MakeInitialState(srbm_, options_, condition_);
  UpdateBounds();
  if (!impl_->foot_terms.empty()) {
    const std::array<Eigen::Vector2d, 4> n = NominalFootholds(srbm_, options_, condition_);
    for (const Impl::FootTerm& t : impl_->foot_terms)
      impl_->quad[t.quad].ref = n[t.leg](t.axis);
  }
  x_init_ = PhysicalGuess();
}

void LandingNlp::UpdateBounds() {
  const NlpLayout& L = layout_;
  const int ni = L.NumIntervals();
  const int n = L.NumVariables();
  std::fill(x_l_.begin(), x_l_.end(), -kInf);
  std::fill(x_u_.begin(), x_u_.end(), kInf);
  std::fill(var_family_.begin(), var_family_.end(), -1);
  auto set = [&](int v, double lo, double hi, int fam) {
    x_l_[v] = lo;
    x_u_[v] = hi;
    var_family_[v] = fam;
  };
  for (int i = 0; i < 12; ++i) set(L.State(0) + i, initial_.x0(i), initial_.x0(i), kFamInitial);
  for (int i = 0; i < 12; ++i) set(L.Foot(0) + i, initial_.c0(i), initial_.c0(i), kFamInitial);
  for (int k = 1; k < L.NumKnots(); ++k) {
    set(L.Position(k) + 2, options_.z_min, kInf, kFamStateBounds);
    set(L.Euler(k) + 1, -options_.pitch_max, options_.pitch_max, kFamStateBounds);
  }
  const int kl = L.NumKnots() - 1;
  const double trp = options_.terminal_roll_pitch_max, tw = options_.terminal_omega_max;
  set(L.Position(kl) + 2, std::max(options_.terminal_z_min, options_.z_min), kInf, kFamTerminal);
  set(L.Euler(kl), -trp, trp, kFamTerminal);
  set(L.Euler(kl) + 1, -std::min(trp, options_.pitch_max), std::min(trp, options_.pitch_max),
      kFamTerminal);
  for (int i = 0; i < 3; ++i) set(L.Omega(kl) + i, -tw, tw, kFamTerminal);
  for (int k = 0; k < ni; ++k) {
    for (int l = 0; l < 4; ++l) {
      if (k > 0) set(L.Foot(k, l) + 2, 0.0, kInf, kFamContactBounds);
      set(L.Force(k, l) + 2, 0.0, kInf, kFamContactBounds);
      if (options_.kinematics) {
        for (int j = 0; j < 3; ++j)
          set(L.Joint(k, l) + j, model_.nlp_q_min[j], model_.nlp_q_max[j], kFamJointLimits);
      }
    }
  }
  (void)n;
  // Row bounds, walking rows in construction order (row_family_ records it).
  const Eigen::Vector2d b = initial_.box_widening;
  const BoxParams& box = options_.box;
  int row = 0;
  auto next = [&](double lo, double hi) {
    g_l_[row] = lo;
    g_u_[row] = hi;
    ++row;
  };
  for (int k = 0; k < ni; ++k) {
    for (int i = 0; i < 12; ++i) next(0.0, 0.0);
    for (int l = 0; l < 4; ++l) {
      const double side = plant::SideSign(l);
      next(-kInf, options_.complementarity_eps);
      if (k + 1 < ni)
        for (int i = 0; i < 3; ++i) next(-options_.no_slip_eps, options_.no_slip_eps);
      for (int a = 0; a < 2; ++a) {
        next(-kInf, 0.0);
        next(0.0, kInf);
      }
      if (k >= 1) {
        next(-(box.x_half + b.x()), box.x_half + b.x());
        if (side > 0) {
          next(-box.y_inboard, box.y_outboard + b.y());
        } else {
          next(-(box.y_outboard + b.y()), box.y_inboard);
        }
        next(box.z_min, box.z_max);
        next(-kInf, options_.l_max * options_.l_max);
      }
      if (options_.kinematics) {
        for (int i = 0; i < 3; ++i) next(-options_.fk_tolerance, options_.fk_tolerance);
        for (int j = 0; j < 3; ++j) {
          const double tmax = model_.Joint(j).torque_limit;
          next(-tmax, tmax);
        }
        if (options_.knee_constraint) next(options_.knee_min_height, kInf);
      }
    }
  }
}

void LandingNlp::SetInitialPoint(std::span<const double> x) {
  if (static_cast<int>(x.size()) != layout_.NumVariables())
    throw ConfigError("LandingNlp::SetInitialPoint: wrong size " + std::to_string(x.size()));
  x_init_.assign(x.begin(), x.end());
  for (int i = 0; i < layout_.NumVariables(); ++i)
    if (var_family_[i] == kFamInitial) x_init_[i] = x_l_[i];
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
  const Impl& im = *impl_;
  double f = 0.0;
  for (size_t i = 0; i < im.obj_var.size(); ++i) {
    const double e = x[im.obj_var[i]] - im.obj_ref[i];
    f += im.obj_weight[i] * e * e;
  }
  for (const Impl::DiffTerm& d : im.obj_diff) {
    const double e = x[d.a] - x[d.b];
    f += d.w * e * e;
  }
  for (const Impl::QuadTerm& q : im.quad) {
    double e = -q.ref;
    for (int i = 0; i < q.n; ++i) e += q.a[i] * x[q.var[i]];
    f += q.w * e * e;
  }
  return f;
}

void LandingNlp::ObjectiveGradient(std::span<const double> x, std::span<double> grad) {
  const Impl& im = *impl_;
  std::fill(grad.begin(), grad.end(), 0.0);
  for (size_t i = 0; i < im.obj_var.size(); ++i)
    grad[im.obj_var[i]] = 2.0 * im.obj_weight[i] * (x[im.obj_var[i]] - im.obj_ref[i]);
  for (const Impl::DiffTerm& d : im.obj_diff) {
    const double e = 2.0 * d.w * (x[d.a] - x[d.b]);
    grad[d.a] += e;
    grad[d.b] -= e;
  }
  for (const Impl::QuadTerm& q : im.quad) {
    double e = -q.ref;
    for (int i = 0; i < q.n; ++i) e += q.a[i] * x[q.var[i]];
    for (int i = 0; i < q.n; ++i) grad[q.var[i]] += 2.0 * q.w * e * q.a[i];
  }
}

void LandingNlp::Constraints(std::span<const double> x, std::span<double> g) {
  const Impl& im = *impl_;
  im.FillRotations<double>(x, im.kc.rot0);
  std::copy(im.g_const.begin(), im.g_const.end(), g.begin());
  for (const LinearTerm& t : im.linear) g[t.row] += t.coef * x[t.var];
  im.AddValues<EulerRateKernel>(kKindEulerRate, x, g);
  im.AddValues<LegMomentKernel>(kKindLegMoment, x, g);
  im.AddValues<GyroKernel>(kKindGyro, x, g);
  im.AddValues<ComplementarityKernel>(kKindComplementarity, x, g);
  im.AddValues<NoSlipKernel>(kKindNoSlip, x, g);
  im.AddValues<HipBoxKernel>(kKindHipBox, x, g);
  im.AddValues<LegLengthKernel>(kKindLegLength, x, g);
  im.AddValues<FootFkKernel>(kKindFootFk, x, g);
  im.AddValues<TorqueKernel>(kKindTorque, x, g);
  im.AddValues<KneeHeightKernel>(kKindKneeHeight, x, g);
}

void LandingNlp::JacobianStructure(std::span<int> rows, std::span<int> cols) const {
  std::copy(impl_->jac_rows.begin(), impl_->jac_rows.end(), rows.begin());
  std::copy(impl_->jac_cols.begin(), impl_->jac_cols.end(), cols.begin());
}

void LandingNlp::JacobianValues(std::span<const double> x, std::span<double> values) {
  const Impl& im = *impl_;
  im.FillRotations<Dual1<3>>(x, im.kc.rot1);
  std::fill(values.begin(), values.end(), 0.0);
  for (const LinearTerm& t : im.linear) values[t.slot] += t.coef;
  im.AddJacobian<EulerRateKernel>(kKindEulerRate, x, values);
  im.AddJacobian<LegMomentKernel>(kKindLegMoment, x, values);
  im.AddJacobian<GyroKernel>(kKindGyro, x, values);
  im.AddJacobian<ComplementarityKernel>(kKindComplementarity, x, values);
  im.AddJacobian<NoSlipKernel>(kKindNoSlip, x, values);
  im.AddJacobian<HipBoxKernel>(kKindHipBox, x, values);
  im.AddJacobian<LegLengthKernel>(kKindLegLength, x, values);
  im.AddJacobian<FootFkKernel>(kKindFootFk, x, values);
  im.AddJacobian<TorqueKernel>(kKindTorque, x, values);
  im.AddJacobian<KneeHeightKernel>(kKindKneeHeight, x, values);
}

void LandingNlp::HessianStructure(std::span<int> rows, std::span<int> cols) const {
  std::copy(impl_->hess_rows.begin(), impl_->hess_rows.end(), rows.begin());
  std::copy(impl_->hess_cols.begin(), impl_->hess_cols.end(), cols.begin());
}

void LandingNlp::HessianValues(std::span<const double> x, double sigma,
                               std::span<const double> lambda, std::span<double> values) {
  const Impl& im = *impl_;
  im.FillRotations<Dual2<3>>(x, im.kc.rot2);
  std::fill(values.begin(), values.end(), 0.0);
  for (size_t i = 0; i < im.obj_var.size(); ++i) values[im.obj_slot[i]] += 2.0 * sigma * im.obj_weight[i];
  for (const Impl::DiffTerm& d : im.obj_diff) {
    values[d.slot_aa] += 2.0 * sigma * d.w;
    values[d.slot_bb] += 2.0 * sigma * d.w;
    values[d.slot_ab] -= 2.0 * sigma * d.w;
  }
  for (const Impl::QuadTerm& q : im.quad) {
    int s = 0;
    for (int i = 0; i < q.n; ++i)
      for (int j = 0; j <= i; ++j) {
        values[q.slot[s++]] += 2.0 * sigma * q.w * q.a[i] * q.a[j];
      }
  }
  im.AddHessian<EulerRateKernel>(kKindEulerRate, x, lambda, values);
  im.AddHessian<LegMomentKernel>(kKindLegMoment, x, lambda, values);
  im.AddHessian<GyroKernel>(kKindGyro, x, lambda, values);
  im.AddHessian<ComplementarityKernel>(kKindComplementarity, x, lambda, values);
  im.AddHessian<NoSlipKernel>(kKindNoSlip, x, lambda, values);
  im.AddHessian<HipBoxKernel>(kKindHipBox, x, lambda, values);
  im.AddHessian<LegLengthKernel>(kKindLegLength, x, lambda, values);
  im.AddHessian<FootFkKernel>(kKindFootFk, x, lambda, values);
  im.AddHessian<TorqueKernel>(kKindTorque, x, lambda, values);
  im.AddHessian<KneeHeightKernel>(kKindKneeHeight, x, lambda, values);
}

}  // namespace landkit::solvers

namespace landkit::solvers {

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

// Small fixed-size forward-mode automatic differentiation for the NLP's element functions.
//
//   Dual1<N>: value + gradient (N)                         — Jacobians
//   Dual2<N>: value + gradient (N) + Hessian (N x N, packed lower triangle, row-major:
//             entry (i, j), i >= j, at i (i + 1) / 2 + j)  — Hessians of the Lagrangian
//
// Second-order forward mode ("Taylor" / hyper-dual style): every operation propagates the
// exact Hessian by the chain rule, so d2(out)/d(in)^2 is exact to round-off. Sizes are
// compile-time; everything lives on the stack, no allocation. Works with Eigen matrices
// (NumTraits below) so the templated plant code (rotation.h, leg_kinematics.h) runs on it.
// Why hand-written: nested AutoDiffScalar/Jets cost 8 ms per Hessian on this problem (measured); a
// packed symmetric second-order type does each product in N (N + 1) / 2 multiply-adds.
#pragma once

#include <cmath>

#include <Eigen/Core>

namespace landkit::solvers {

template <int N>
struct Dual1 {
  double v = 0.0;
  double g[N] = {};

  Dual1() = default;
  Dual1(double value) : v(value) {}  // NOLINT: implicit, constants in templated code
  static Dual1 Variable(double value, int i) {
    Dual1 d(value);
    d.g[i] = 1.0;
    return d;
  }

  Dual1& operator+=(const Dual1& b) {
    v += b.v;
    for (int i = 0; i < N; ++i) g[i] += b.g[i];
    return *this;
  }
  Dual1& operator-=(const Dual1& b) {
    v -= b.v;
    for (int i = 0; i < N; ++i) g[i] -= b.g[i];
    return *this;
  }
  Dual1& operator*=(const Dual1& b) {
    for (int i = 0; i < N; ++i) g[i] = g[i] * b.v + v * b.g[i];
    v *= b.v;
    return *this;
  }
  Dual1& operator*=(double s) {
    v *= s;
    for (int i = 0; i < N; ++i) g[i] *= s;
    return *this;
  }
  Dual1& operator/=(const Dual1& b) { return *this = *this / b; }
  Dual1& operator/=(double s) { return *this *= (1.0 / s); }

  friend Dual1 operator+(Dual1 a, const Dual1& b) { return a += b; }
  friend Dual1 operator-(Dual1 a, const Dual1& b) { return a -= b; }
  friend Dual1 operator*(Dual1 a, const Dual1& b) { return a *= b; }
  friend Dual1 operator*(Dual1 a, double s) { return a *= s; }
  friend Dual1 operator*(double s, Dual1 a) { return a *= s; }
  friend Dual1 operator/(Dual1 a, double s) { return a *= (1.0 / s); }
  friend Dual1 operator/(const Dual1& a, const Dual1& b) {
    const double inv = 1.0 / b.v;
    Dual1 r;
    r.v = a.v * inv;
    for (int i = 0; i < N; ++i) r.g[i] = (a.g[i] - r.v * b.g[i]) * inv;
    return r;
  }
  friend Dual1 operator/(double s, const Dual1& b) { return Dual1(s) / b; }
  friend Dual1 operator-(Dual1 a) {
    a.v = -a.v;
    for (int i = 0; i < N; ++i) a.g[i] = -a.g[i];
    return a;
  }
  friend Dual1 operator+(const Dual1& a) { return a; }
  // Unary function with derivative d.
  friend Dual1 Chain1(const Dual1& a, double f, double d) {
    Dual1 r;
    r.v = f;
    for (int i = 0; i < N; ++i) r.g[i] = d * a.g[i];
    return r;
  }
  friend Dual1 sin(const Dual1& a) { return Chain1(a, std::sin(a.v), std::cos(a.v)); }
  friend Dual1 cos(const Dual1& a) { return Chain1(a, std::cos(a.v), -std::sin(a.v)); }
  friend Dual1 sqrt(const Dual1& a) {
    const double s = std::sqrt(a.v);
    return Chain1(a, s, 0.5 / s);
  }
  friend bool operator<(const Dual1& a, const Dual1& b) { return a.v < b.v; }
  friend bool operator>(const Dual1& a, const Dual1& b) { return a.v > b.v; }
  friend bool operator<=(const Dual1& a, const Dual1& b) { return a.v <= b.v; }
  friend bool operator>=(const Dual1& a, const Dual1& b) { return a.v >= b.v; }
  friend bool operator==(const Dual1& a, const Dual1& b) { return a.v == b.v; }
  friend bool operator!=(const Dual1& a, const Dual1& b) { return a.v != b.v; }
};

template <int N>
struct Dual2 {
  static constexpr int kPacked = N * (N + 1) / 2;
  double v = 0.0;
  double g[N];
  double h[kPacked];

  Dual2() : Dual2(0.0) {}
  Dual2(double value) : v(value) {  // NOLINT: implicit, constants in templated code
    for (int i = 0; i < N; ++i) g[i] = 0.0;
    for (int p = 0; p < kPacked; ++p) h[p] = 0.0;
  }
  // Leaves g and h uninitialized: for results that overwrite every entry (hot paths).
  struct NoInit {};
  explicit Dual2(NoInit) {}
  static Dual2 Variable(double value, int i) {
    Dual2 d(value);
    d.g[i] = 1.0;
    return d;
  }
  static constexpr int Packed(int i, int j) { return i >= j ? i * (i + 1) / 2 + j : j * (j + 1) / 2 + i; }

  Dual2& operator+=(const Dual2& b) {
    v += b.v;
    for (int i = 0; i < N; ++i) g[i] += b.g[i];
    for (int p = 0; p < kPacked; ++p) h[p] += b.h[p];
    return *this;
  }
  Dual2& operator-=(const Dual2& b) {
    v -= b.v;
    for (int i = 0; i < N; ++i) g[i] -= b.g[i];
    for (int p = 0; p < kPacked; ++p) h[p] -= b.h[p];
    return *this;
  }
  Dual2& operator*=(double s) {
    v *= s;
    for (int i = 0; i < N; ++i) g[i] *= s;
    for (int p = 0; p < kPacked; ++p) h[p] *= s;
    return *this;
  }
  Dual2& operator*=(const Dual2& b) { return *this = *this * b; }
  Dual2& operator/=(const Dual2& b) { return *this = *this / b; }
  Dual2& operator/=(double s) { return *this *= (1.0 / s); }

  friend Dual2 operator+(Dual2 a, const Dual2& b) { return a += b; }
  friend Dual2 operator-(Dual2 a, const Dual2& b) { return a -= b; }
  friend Dual2 operator*(Dual2 a, double s) { return a *= s; }
  friend Dual2 operator*(double s, Dual2 a) { return a *= s; }
  friend Dual2 operator/(Dual2 a, double s) { return a *= (1.0 / s); }
  friend Dual2 operator*(const Dual2& a, const Dual2& b) {
    Dual2 r{NoInit{}};
    r.v = a.v * b.v;
    for (int i = 0; i < N; ++i) r.g[i] = a.g[i] * b.v + a.v * b.g[i];
    int p = 0;
    for (int i = 0; i < N; ++i) {
      for (int j = 0; j <= i; ++j, ++p) {
        r.h[p] = a.h[p] * b.v + a.v * b.h[p] + a.g[i] * b.g[j] + a.g[j] * b.g[i];
      }
    }
    return r;
  }
  // Unary function with first derivative d1 and second derivative d2.
  friend Dual2 Chain2(const Dual2& a, double f, double d1, double d2) {
    Dual2 r{NoInit{}};
    r.v = f;
    for (int i = 0; i < N; ++i) r.g[i] = d1 * a.g[i];
    int p = 0;
    for (int i = 0; i < N; ++i) {
      for (int j = 0; j <= i; ++j, ++p) r.h[p] = d1 * a.h[p] + d2 * a.g[i] * a.g[j];
    }
    return r;
  }
  friend Dual2 operator/(const Dual2& a, const Dual2& b) {
    const double inv = 1.0 / b.v;
    return a * Chain2(b, inv, -inv * inv, 2.0 * inv * inv * inv);
  }
  friend Dual2 operator/(double s, const Dual2& b) {
    const double inv = 1.0 / b.v;
    return Chain2(b, s * inv, -s * inv * inv, 2.0 * s * inv * inv * inv);
  }
  friend Dual2 operator-(Dual2 a) { return a *= -1.0; }
  friend Dual2 operator+(const Dual2& a) { return a; }
  friend Dual2 sin(const Dual2& a) {
    const double s = std::sin(a.v), c = std::cos(a.v);
    return Chain2(a, s, c, -s);
  }
  friend Dual2 cos(const Dual2& a) {
    const double s = std::sin(a.v), c = std::cos(a.v);
    return Chain2(a, c, -s, -c);
  }
  friend Dual2 sqrt(const Dual2& a) {
    const double s = std::sqrt(a.v);
    return Chain2(a, s, 0.5 / s, -0.25 / (s * a.v));
  }
  friend bool operator<(const Dual2& a, const Dual2& b) { return a.v < b.v; }
  friend bool operator>(const Dual2& a, const Dual2& b) { return a.v > b.v; }
  friend bool operator<=(const Dual2& a, const Dual2& b) { return a.v <= b.v; }
  friend bool operator>=(const Dual2& a, const Dual2& b) { return a.v >= b.v; }
  friend bool operator==(const Dual2& a, const Dual2& b) { return a.v == b.v; }
  friend bool operator!=(const Dual2& a, const Dual2& b) { return a.v != b.v; }
};

// Value of a scalar of any of the types above (or double).
inline double ValueOf(double x) { return x; }
template <int N>
double ValueOf(const Dual1<N>& x) { return x.v; }
template <int N>
double ValueOf(const Dual2<N>& x) { return x.v; }

// Sub-expressions that depend on only M of an element's N inputs (e.g. R(Theta) on 3 of 9) are
// evaluated on the smaller type AdTraits<T>::Sub<M> and lifted into T. Lifting assumes the
// element's inputs are the identity seeds (input a has gradient e_a), which is how the NLP
// seeds them; sub-variable j is mapped to input offset + j. For T = double everything is the
// identity. Why: forward-mode Hessian cost grows with N^2 per operation; the rotation and the
// leg kinematics dominate and depend on 3 inputs each.
template <typename T>
struct AdTraits;

template <>
struct AdTraits<double> {
  template <int M>
  using Sub = double;
  static double Variable(double v, int) { return v; }
  static double Lift(double s, int) { return s; }
};

template <int N>
struct AdTraits<Dual1<N>> {
  template <int M>
  using Sub = Dual1<M>;
  template <int M>
  static Dual1<N> Lift(const Dual1<M>& s, int offset) {
    Dual1<N> r(s.v);
    for (int j = 0; j < M; ++j) r.g[offset + j] = s.g[j];
    return r;
  }
};

template <int N>
struct AdTraits<Dual2<N>> {
  template <int M>
  using Sub = Dual2<M>;
  template <int M>
  static Dual2<N> Lift(const Dual2<M>& s, int offset) {
    Dual2<N> r(s.v);
    for (int j = 0; j < M; ++j) r.g[offset + j] = s.g[j];
    int p = 0;
    for (int i = 0; i < M; ++i)
      for (int j = 0; j <= i; ++j, ++p) r.h[Dual2<N>::Packed(offset + i, offset + j)] = s.h[p];
    return r;
  }
};

// sum_i w_i * in[f_off + i] where w (3 entries) depends on the first M inputs only and the
// in[f_off + i] are identity-seeded inputs: the Hessian of a term linear in those inputs, built
// without any N-sized multiplication (the f-f block is zero, the f-w block is grad w).
inline double DotLinear(const double* w, const double* in, int f_off) {
  return w[0] * in[f_off] + w[1] * in[f_off + 1] + w[2] * in[f_off + 2];
}
template <int N, int M>
Dual1<N> DotLinear(const Dual1<M>* w, const Dual1<N>* in, int f_off) {
  Dual1<N> r;
  for (int i = 0; i < 3; ++i) {
    const double f = in[f_off + i].v;
    r.v += w[i].v * f;
    for (int j = 0; j < M; ++j) r.g[j] += f * w[i].g[j];
    r.g[f_off + i] = w[i].v;
  }
  return r;
}
template <int N, int M>
Dual2<N> DotLinear(const Dual2<M>* w, const Dual2<N>* in, int f_off) {
  Dual2<N> r;
  for (int i = 0; i < 3; ++i) {
    const double f = in[f_off + i].v;
    r.v += w[i].v * f;
    for (int j = 0; j < M; ++j) r.g[j] += f * w[i].g[j];
    r.g[f_off + i] = w[i].v;
    int p = 0;
    for (int a = 0; a < M; ++a)
      for (int b = 0; b <= a; ++b, ++p) r.h[Dual2<N>::Packed(a, b)] += f * w[i].h[p];
    for (int j = 0; j < M; ++j) r.h[Dual2<N>::Packed(f_off + i, j)] = w[i].g[j];
  }
  return r;
}

// x * y lifted into N inputs, where x depends only on inputs ox..ox+M-1 and y only on
// oy..oy+K-1 (disjoint ranges): the Hessian is x.h (xx block) * y + y.h * x + the outer
// product of the gradients (xy block), without lifting either operand to N first.
inline double MulDisjoint(double x, int, double y, int) { return x * y; }
template <int N, int M, int K>
Dual2<N> MulDisjointImpl(const Dual2<M>& x, int ox, const Dual2<K>& y, int oy) {
  Dual2<N> r(x.v * y.v);
  for (int i = 0; i < M; ++i) r.g[ox + i] = x.g[i] * y.v;
  for (int j = 0; j < K; ++j) r.g[oy + j] = y.g[j] * x.v;
  int p = 0;
  for (int i = 0; i < M; ++i)
    for (int j = 0; j <= i; ++j, ++p) r.h[Dual2<N>::Packed(ox + i, ox + j)] = x.h[p] * y.v;
  p = 0;
  for (int i = 0; i < K; ++i)
    for (int j = 0; j <= i; ++j, ++p) r.h[Dual2<N>::Packed(oy + i, oy + j)] = y.h[p] * x.v;
  for (int i = 0; i < M; ++i)
    for (int j = 0; j < K; ++j) r.h[Dual2<N>::Packed(ox + i, oy + j)] = x.g[i] * y.g[j];
  return r;
}

// A sub-variable of type S (double, Dual1<M> or Dual2<M>) with seed index i.
inline double SubVariable(double v, int, double*) { return v; }
template <int M>
Dual1<M> SubVariable(double v, int i, Dual1<M>*) {
  return Dual1<M>::Variable(v, i);
}
template <int M>
Dual2<M> SubVariable(double v, int i, Dual2<M>*) {
  return Dual2<M>::Variable(v, i);
}
template <typename S>
S MakeSubVariable(double v, int i) {
  return SubVariable(v, i, static_cast<S*>(nullptr));
}

}  // namespace landkit::solvers

namespace Eigen {

template <int N>
struct NumTraits<landkit::solvers::Dual1<N>> : NumTraits<double> {
  using Real = landkit::solvers::Dual1<N>;
  using NonInteger = landkit::solvers::Dual1<N>;
  using Nested = landkit::solvers::Dual1<N>;
  using Literal = double;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 1 + N,
    AddCost = 1 + N,
    MulCost = 3 + 2 * N
  };
};

template <int N>
struct NumTraits<landkit::solvers::Dual2<N>> : NumTraits<double> {
  using Real = landkit::solvers::Dual2<N>;
  using NonInteger = landkit::solvers::Dual2<N>;
  using Nested = landkit::solvers::Dual2<N>;
  using Literal = double;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 1 + N + N * (N + 1) / 2,
    AddCost = 1 + N + N * (N + 1) / 2,
    MulCost = 3 + 2 * N + 2 * N * (N + 1)
  };
};

template <int N, typename BinaryOp>
struct ScalarBinaryOpTraits<landkit::solvers::Dual1<N>, double, BinaryOp> {
  using ReturnType = landkit::solvers::Dual1<N>;
};
template <int N, typename BinaryOp>
struct ScalarBinaryOpTraits<double, landkit::solvers::Dual1<N>, BinaryOp> {
  using ReturnType = landkit::solvers::Dual1<N>;
};
template <int N, typename BinaryOp>
struct ScalarBinaryOpTraits<landkit::solvers::Dual2<N>, double, BinaryOp> {
  using ReturnType = landkit::solvers::Dual2<N>;
};
template <int N, typename BinaryOp>
struct ScalarBinaryOpTraits<double, landkit::solvers::Dual2<N>, BinaryOp> {
  using ReturnType = landkit::solvers::Dual2<N>;
};

}  // namespace Eigen

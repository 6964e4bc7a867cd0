// The landing NLP's contact families, per leg and interval:
//   complementarity  1 row, f_z c_z <= complementarity_eps (physical f): a loaded foot is on
//                    the ground (element: s ft_z c_z)
//   no_slip          3 rows for k < N-2, |f_z (c_{k+1} - c_k)| <= no_slip_eps per axis: a
//                    loaded foot does not move to the next interval (element: s ft_z d)
//   friction         4 linear rows, |f_x|, |f_y| <= pyramid_factor mu f_z (the pyramid, in the
//                    scaled forces: the scale cancels)
// and the contact_bounds variable family: c_z >= 0 (k >= 1; c_0 is fixed) and f_z >= 0.
#include "solvers/planning/landing_nlp_internal.h"

namespace landkit::solvers::nlp_detail {

namespace {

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

}  // namespace

void BuildContact(const BuildContext& ctx, Tables& t, int k, int l) {
  const NlpLayout& L = ctx.layout;
  const LandingNlpOptions& o = ctx.options;
  const int ni = L.NumIntervals();
  const double a_fr = o.pyramid_factor * o.mu;
  const int fz = L.Force(k, l) + 2, cz = L.Foot(k, l) + 2;
  {  // complementarity
    Element e;
    e.num_in = ComplementarityKernel::kIn;
    e.num_out = 1;
    e.rows[0] = t.NewRow(kFamComplementarity, Bound::Upper(o.complementarity_eps));
    e.loc[0] = Tables::L(fz);
    e.loc[1] = Tables::L(cz);
    t.elements[kKindComplementarity].push_back(e);
  }
  if (k + 1 < ni) {  // no-slip
    Element e;
    e.num_in = NoSlipKernel::kIn;
    e.num_out = 3;
    for (int i = 0; i < 3; ++i) e.rows[i] = t.NewRow(kFamNoSlip, Bound::Symmetric(o.no_slip_eps));
    e.loc[0] = Tables::L(fz);
    for (int i = 0; i < 3; ++i)
      e.loc[1 + i] = Tables::Diff(L.Foot(k + 1, l) + i, L.Foot(k, l) + i);
    t.elements[kKindNoSlip].push_back(e);
  }
  for (int a = 0; a < 2; ++a) {  // friction pyramid: f_a - a f_z <= 0, f_a + a f_z >= 0
    const int r1 = t.NewRow(kFamFriction, Bound::Upper(0.0));
    t.Lin(r1, L.Force(k, l) + a, 1.0);
    t.Lin(r1, fz, -a_fr);
    const int r2 = t.NewRow(kFamFriction, Bound::Lower(0.0));
    t.Lin(r2, L.Force(k, l) + a, 1.0);
    t.Lin(r2, fz, a_fr);
  }
}

void BuildContactBounds(const BuildContext& ctx, Tables& t) {
  const NlpLayout& L = ctx.layout;
  for (int k = 0; k < L.NumIntervals(); ++k) {
    for (int l = 0; l < 4; ++l) {
      if (k > 0) t.BoundVariable(L.Foot(k, l) + 2, kFamContactBounds, Bound::Lower(0.0));
      t.BoundVariable(L.Force(k, l) + 2, kFamContactBounds, Bound::Lower(0.0));
    }
  }
}

void AddContactValues(const Tables& t, std::span<const double> x, std::span<double> g) {
  t.AddValues<ComplementarityKernel>(kKindComplementarity, x, g);
  t.AddValues<NoSlipKernel>(kKindNoSlip, x, g);
}

void AddContactJacobian(const Tables& t, std::span<const double> x, std::span<double> values) {
  t.AddJacobian<ComplementarityKernel>(kKindComplementarity, x, values);
  t.AddJacobian<NoSlipKernel>(kKindNoSlip, x, values);
}

void AddContactHessian(const Tables& t, std::span<const double> x,
                       std::span<const double> lambda, std::span<double> values) {
  t.AddHessian<ComplementarityKernel>(kKindComplementarity, x, lambda, values);
  t.AddHessian<NoSlipKernel>(kKindNoSlip, x, lambda, values);
}

}  // namespace landkit::solvers::nlp_detail

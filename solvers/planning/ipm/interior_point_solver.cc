// Primal-dual interior-point method over SparseNlp (see interior_point_solver.h, README.md).
//
// Internal (scaled) problem, Ipopt's formulation:
//   w = (x_f, s): the free variables (x_l != x_u) and one slack per inequality row,
//   min sf * f(x)  s.t.  C_r(w) = D_r (g_r(x) - g_l,r) = 0       (equality rows)
//                        C_r(w) = D_r g_r(x) - s_k = 0           (inequality row r, slack k)
//                        lo <= w <= hi                           (relaxed x bounds, D-scaled
//                                                                 row bounds for the slacks)
// with y (one multiplier per row, in the NLP's row order) and z_l, z_u >= 0 (per w entry).
// The augmented system is ordered [x_f, s, y_eq, y_ineq] (as the structured factorization's
// labels expect: x_f and y_eq by stage, s and y_ineq eliminated).
#include "solvers/planning/ipm/interior_point_solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <string>
#include <utility>
#include <vector>


#include "solvers/planning/kkt/mumps_fallback.h"
#include "solvers/planning/kkt/structured_kkt.h"
#include "toolkit/common/cpu_time.h"
#include "toolkit/common/error.h"

namespace landkit::solvers::ipm {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

std::mutex& ProcessMutex() {
  static std::mutex mutex;
  return mutex;
}

// Algorithm constants (Ipopt's defaults, same names where Ipopt has one).
constexpr double kInfBound = 1e19;          // |bound| >= this: no bound
constexpr double kBoundRelax = 1e-8;        // bound_relax_factor
constexpr double kBoundPush = 1e-2;         // bound_push, bound_frac (cold start)
constexpr double kConstrMultInitMax = 1e3;  // constr_mult_init_max
constexpr double kTauMin = 0.99;            // tau_min
constexpr double kKappaEps = 10.0;          // barrier_tol_factor
constexpr double kKappaMu = 0.2;            // mu_linear_decrease_factor
constexpr double kThetaMu = 1.5;            // mu_superlinear_decrease_power
constexpr double kKappaSigma = 1e10;        // kappa_sigma
constexpr double kKappaD = 1e-5;            // kappa_d (damping of one-sided bounds)
constexpr double kSMax = 100.0;             // s_max (error scaling)
constexpr double kDualInfTol = 1.0;         // dual_inf_tol (unscaled)
constexpr double kComplInfTol = 1e-4;       // compl_inf_tol (unscaled)
constexpr double kAccConstrViolTol = 1e-2;  // acceptable_constr_viol_tol
constexpr double kAccComplInfTol = 1e-2;    // acceptable_compl_inf_tol
constexpr double kAccDualInfTol = 1e10;     // acceptable_dual_inf_tol
// Filter line search.
constexpr double kGammaTheta = 1e-5, kGammaPhi = 1e-8, kDelta = 1.0, kSTheta = 1.1,
                 kSPhi = 2.3, kEtaPhi = 1e-8, kGammaAlpha = 0.05;
constexpr int kMaxSoc = 4;
constexpr double kKappaSoc = 0.99;
// Inertia correction.
constexpr double kDeltaW0 = 1e-4, kDeltaWMin = 1e-20, kDeltaWMax = 1e40, kKappaWMinus = 1.0 / 3.0,
                 kKappaWPlus = 8.0, kKappaWPlusBar = 100.0, kDeltaC = 1e-8, kKappaC = 0.25;
// Linear solves.
constexpr int kMaxRefine = 3;
constexpr double kRefineTarget = 1e-14;
constexpr double kAcceptBackward = 1e-10;

// Analysed pattern of one problem: index maps, the augmented system's upper-triangle CSR and
// where every NLP value goes in it, and the two factorizations.
struct Pattern {
  const SparseNlp* nlp = nullptr;
  NlpSizes sizes;
  std::vector<char> fixed, is_eq;
  int nf = 0, ns = 0, meq = 0, nw = 0, m = 0, dim = 0;
  std::vector<int> free_var, var_free, slack_row, row_slack, row_aug;
  std::vector<int> jr, jc, hr, hc;
  std::vector<int> ia, ja;
  std::vector<int> jac_pos, hess_pos, diag_pos, sy_pos;
  std::vector<int> labels;
  bool structured = false;
  std::string why;
  kkt::StructuredKkt kkt;
  kkt::MumpsFallback mumps;
};

bool Finite(double v) { return std::isfinite(v); }

void BuildPattern(SparseNlp& nlp, const std::vector<double>& xl, const std::vector<double>& xu,
                  const std::vector<double>& gl, const std::vector<double>& gu, Pattern& p) {
  p.nlp = &nlp;
  p.sizes = nlp.Sizes();
  const int n = p.sizes.n, m = p.sizes.m;
  p.m = m;
  p.fixed.assign(n, 0);
  p.is_eq.assign(m, 0);
  for (int i = 0; i < n; ++i) p.fixed[i] = xl[i] == xu[i];
  for (int r = 0; r < m; ++r) p.is_eq[r] = gl[r] == gu[r];
  p.free_var.clear();
  p.var_free.assign(n, -1);
  for (int i = 0; i < n; ++i) {
    if (!p.fixed[i]) {
      p.var_free[i] = static_cast<int>(p.free_var.size());
      p.free_var.push_back(i);
    }
  }
  p.nf = static_cast<int>(p.free_var.size());
  p.slack_row.clear();
  p.row_slack.assign(m, -1);
  p.meq = 0;
  for (int r = 0; r < m; ++r) {
    if (p.is_eq[r]) {
      ++p.meq;
    } else {
      p.row_slack[r] = static_cast<int>(p.slack_row.size());
      p.slack_row.push_back(r);
    }
  }
  p.ns = static_cast<int>(p.slack_row.size());
  p.nw = p.nf + p.ns;
  p.dim = p.nw + m;
  p.row_aug.assign(m, -1);
  {
    int e = 0;
    for (int r = 0; r < m; ++r) {
      p.row_aug[r] = p.is_eq[r] ? p.nw + e++ : p.nw + p.meq + p.row_slack[r];
    }
  }
  p.jr.assign(p.sizes.nnz_jac, 0);
  p.jc.assign(p.sizes.nnz_jac, 0);
  p.hr.assign(p.sizes.nnz_hess, 0);
  p.hc.assign(p.sizes.nnz_hess, 0);
  nlp.JacobianStructure(p.jr, p.jc);
  nlp.HessianStructure(p.hr, p.hc);

  // Entries (row <= col) of the augmented system.
  std::vector<std::pair<int, int>> e;
  e.reserve(p.sizes.nnz_jac + p.sizes.nnz_hess + p.dim + p.ns);
  for (int i = 0; i < p.dim; ++i) e.push_back({i, i});
  for (int k = 0; k < p.sizes.nnz_hess; ++k) {
    const int a = p.var_free[p.hr[k]], b = p.var_free[p.hc[k]];
    if (a >= 0 && b >= 0) e.push_back({std::min(a, b), std::max(a, b)});
  }
  for (int k = 0; k < p.sizes.nnz_jac; ++k) {
    const int c = p.var_free[p.jc[k]];
    if (c >= 0) e.push_back({c, p.row_aug[p.jr[k]]});
  }
  for (int k = 0; k < p.ns; ++k) e.push_back({p.nf + k, p.row_aug[p.slack_row[k]]});
  std::sort(e.begin(), e.end());
  e.erase(std::unique(e.begin(), e.end()), e.end());
  p.ia.assign(p.dim + 1, 0);
  p.ja.resize(e.size());
  for (size_t k = 0; k < e.size(); ++k) {
    ++p.ia[e[k].first + 1];
    p.ja[k] = e[k].second;
  }
  for (int i = 0; i < p.dim; ++i) p.ia[i + 1] += p.ia[i];
  auto pos = [&](int r, int c) {
    const auto b = p.ja.begin() + p.ia[r], en = p.ja.begin() + p.ia[r + 1];
    const auto it = std::lower_bound(b, en, c);
    if (it == en || *it != c) throw common::InternalError("ipm", "KKT entry missing from its pattern");
    return static_cast<int>(it - p.ja.begin());
  };
  p.diag_pos.resize(p.dim);
  for (int i = 0; i < p.dim; ++i) p.diag_pos[i] = pos(i, i);
  p.hess_pos.assign(p.sizes.nnz_hess, -1);
  for (int k = 0; k < p.sizes.nnz_hess; ++k) {
    const int a = p.var_free[p.hr[k]], b = p.var_free[p.hc[k]];
    if (a >= 0 && b >= 0) p.hess_pos[k] = pos(std::min(a, b), std::max(a, b));
  }
  p.jac_pos.assign(p.sizes.nnz_jac, -1);
  for (int k = 0; k < p.sizes.nnz_jac; ++k) {
    const int c = p.var_free[p.jc[k]];
    if (c >= 0) p.jac_pos[k] = pos(c, p.row_aug[p.jr[k]]);
  }
  p.sy_pos.resize(p.ns);
  for (int k = 0; k < p.ns; ++k) p.sy_pos[k] = pos(p.nf + k, p.row_aug[p.slack_row[k]]);

  // Stage labels: x_f and y_eq by stage, slacks and inequality multipliers eliminated.
  std::vector<int> var_stage(n), row_stage(m);
  p.structured = false;
  p.why.clear();
  if (nlp.StageStructure(var_stage, row_stage)) {
    p.labels.assign(p.dim, -1);
    for (int i = 0; i < p.nf; ++i) p.labels[i] = var_stage[p.free_var[i]];
    for (int r = 0; r < m; ++r) {
      if (p.is_eq[r]) p.labels[p.row_aug[r]] = row_stage[r];
    }
    p.structured = p.kkt.Analyse(p.dim, p.ia.data(), p.ja.data(), 0, p.labels, &p.why);
  } else {
    p.why = "no stage structure";
  }
  p.mumps.SetPattern(p.dim, p.ia.data(), p.ja.data(), 0);
}

// Fraction-to-boundary: largest alpha in (0, 1] with v + alpha dv >= (1 - tau) v for v > 0.
double MaxStep(const double* v, const double* dv, const char* has, int n, double tau) {
  double alpha = 1.0;
  for (int i = 0; i < n; ++i) {
    if (has[i] && dv[i] < 0.0) alpha = std::min(alpha, -tau * v[i] / dv[i]);
  }
  return alpha;
}

struct FilterEntry {
  double theta, phi;
};

}  // namespace

struct InteriorPointSolver::Impl {
  std::unique_ptr<Pattern> pat;
  // Per-problem buffers (sized with the pattern).
  std::vector<double> a_base, a, rhs, sol, sol2;
  bool use_mumps = false;
  int num_neg = 0;
  double last_delta_w = 0.0;
  double time_linear = 0.0;
  IpmStats* stats = nullptr;
  bool verbose = false;
  bool force_mumps = false;  // LANDKIT_IPM_FORCE_MUMPS: every factorization through MUMPS

  enum class Fact { kOk, kSingular, kError };
  // Factors a_base + delta_w on the w diagonal - delta_c on the y diagonal.
  Fact Factor(double delta_w, double delta_c) {
    const double t0 = common::ThreadCpuSeconds();
    Pattern& p = *pat;
    std::copy(a_base.begin(), a_base.end(), a.begin());
    if (delta_w != 0.0) {
      for (int i = 0; i < p.nw; ++i) a[p.diag_pos[i]] += delta_w;
    }
    if (delta_c != 0.0) {
      for (int i = p.nw; i < p.dim; ++i) a[p.diag_pos[i]] -= delta_c;
    }
    ++stats->factorizations;
    Fact out = Fact::kOk;
    use_mumps = true;
    if (p.structured && !force_mumps) {
      const kkt::StructuredKkt::FactorStatus fs = p.kkt.Factor(a.data());
      if (fs == kkt::StructuredKkt::FactorStatus::kOk) {
        use_mumps = false;
        num_neg = p.kkt.NumNegative();
        ++stats->structured;
      } else if (verbose) {
        std::fprintf(stderr, "ipm: structured factorization status %d: MUMPS\n", static_cast<int>(fs));
      }
    }
    if (use_mumps) {
      ++stats->mumps;
      const kkt::MumpsFallback::Status st = p.mumps.Factor(a.data());
      if (st == kkt::MumpsFallback::Status::kSingular) out = Fact::kSingular;
      if (st == kkt::MumpsFallback::Status::kError) out = Fact::kError;
      num_neg = p.mumps.NumNegative();
    }
    time_linear += common::ThreadCpuSeconds() - t0;
    return out;
  }

  // Solves with the last factors; false if the solve failed.
  bool Solve(const double* b, double* x) {
    const double t0 = common::ThreadCpuSeconds();
    Pattern& p = *pat;
    bool ok = true;
    if (!use_mumps) {
      const kkt::RefineResult r = p.kkt.Solve(b, x, kMaxRefine, kRefineTarget);
      if (r.backward_error <= kAcceptBackward) {
        time_linear += common::ThreadCpuSeconds() - t0;
        return true;
      }
      // Accuracy lost: this matrix goes to MUMPS.
      use_mumps = true;
      ++stats->mumps;
      if (p.mumps.Factor(a.data()) != kkt::MumpsFallback::Status::kOk) ok = false;
    }
    if (ok) {
      std::copy(b, b + p.dim, x);
      ok = p.mumps.Solve(x) == kkt::MumpsFallback::Status::kOk;
    }
    for (int i = 0; ok && i < p.dim; ++i) ok = Finite(x[i]);
    time_linear += common::ThreadCpuSeconds() - t0;
    return ok;
  }
};

InteriorPointSolver::InteriorPointSolver(IpoptOptions options) : options_(std::move(options)) {
  options_.Validate();
  impl_ = std::make_unique<Impl>();
  impl_->stats = &stats_;
  impl_->verbose = std::getenv("LANDKIT_IPM_VERBOSE") != nullptr;
  impl_->force_mumps = std::getenv("LANDKIT_IPM_FORCE_MUMPS") != nullptr;
}

InteriorPointSolver::~InteriorPointSolver() = default;

void InteriorPointSolver::set_options(IpoptOptions options) {
  options.Validate();
  options_ = std::move(options);
}

SolveResult InteriorPointSolver::Solve(SparseNlp& nlp, const WarmStart* warm) {
  std::lock_guard<std::mutex> lock(ProcessMutex());
  const Clock::time_point t0 = Clock::now();
  const double cpu0 = common::ThreadCpuSeconds();
  const NlpSizes sizes = nlp.Sizes();
  const int n = sizes.n, m = sizes.m;
  const bool warm_mult = warm != nullptr && !warm->lambda.empty();
  if (warm != nullptr) {
    if (!warm->x.empty() && static_cast<int>(warm->x.size()) != n) {
      throw common::ConfigError("warm start", "x", "size " + std::to_string(warm->x.size()) +
                                                       " != n = " + std::to_string(n));
    }
    if (warm_mult && (static_cast<int>(warm->lambda.size()) != m ||
                      static_cast<int>(warm->z_l.size()) != n ||
                      static_cast<int>(warm->z_u.size()) != n || warm->x.empty())) {
      throw common::ConfigError("warm start", "lambda/z_l/z_u",
                                "multipliers need x (n), lambda (m), z_l and z_u (n)");
    }
  }
  const IpoptOptions& opt = options_;
  SolveResult r;
  Impl& im = *impl_;
  im.time_linear = 0.0;
  double t_eval = 0.0, t_jac = 0.0, t_hess = 0.0;

  std::vector<double> xl(n), xu(n), gl(m), gu(m);
  nlp.Bounds(xl, xu, gl, gu);

  // Pattern: reused while the problem object, sizes, fixed variables and equality rows stay.
  {
    bool same = im.pat && im.pat->nlp == &nlp && im.pat->sizes.n == n && im.pat->sizes.m == m &&
                im.pat->sizes.nnz_jac == sizes.nnz_jac && im.pat->sizes.nnz_hess == sizes.nnz_hess;
    for (int i = 0; same && i < n; ++i) same = im.pat->fixed[i] == (xl[i] == xu[i]);
    for (int j = 0; same && j < m; ++j) same = im.pat->is_eq[j] == (gl[j] == gu[j]);
    if (!same) {
      im.pat = std::make_unique<Pattern>();
      BuildPattern(nlp, xl, xu, gl, gu, *im.pat);
      const size_t nnz = im.pat->ja.size();
      im.a_base.assign(nnz, 0.0);
      im.a.assign(nnz, 0.0);
      im.rhs.assign(im.pat->dim, 0.0);
      im.sol.assign(im.pat->dim, 0.0);
      im.sol2.assign(im.pat->dim, 0.0);
      im.last_delta_w = 0.0;
    } else {
      r.reoptimized = true;
    }
  }
  Pattern& p = *im.pat;
  im.last_delta_w = 0.0;  // every solve starts its inertia correction afresh (as Ipopt)
  const int nf = p.nf, ns = p.ns, nw = p.nw, dim = p.dim;

  // ---- Buffers (per solve). ----
  std::vector<double> xfull(n), xtfull(n), grad(n), g(m), gt(m), jv(sizes.nnz_jac),
      hv(sizes.nnz_hess), lam_nlp(m);
  std::vector<double> w(nw), lo(nw, 0.0), hi(nw, 0.0), wt(nw), dzl(nw), dzu(nw), gx(nw, 0.0),
      gphi(nw), aty(nw), zl(nw, 0.0), zu(nw, 0.0), sig(nw), best_x;
  std::vector<char> hasl(nw, 0), hasu(nw, 0);
  std::vector<double> y(m, 0.0), C(m), Ct(m), csoc(m), D(m, 1.0);
  std::vector<double> dw(nw), dy(m);
  std::vector<FilterEntry> filter;
  filter.reserve(256);
  double sf = 1.0;

  for (int i = 0; i < n; ++i) xfull[i] = p.fixed[i] ? xl[i] : 0.0;
  xtfull = xfull;  // trial points share the fixed values (the two buffers are swapped)
  {
    std::vector<double> x0(n);
    if (warm != nullptr && !warm->x.empty()) {
      x0 = warm->x;
    } else {
      nlp.InitialPoint(x0);
    }
    for (int i = 0; i < nf; ++i) w[i] = x0[p.free_var[i]];
  }
  auto to_full = [&](const double* wv, std::vector<double>& xf) {
    for (int i = 0; i < nf; ++i) xf[p.free_var[i]] = wv[i];
  };

  auto finish_times = [&]() {
    r.time_linear_solver = im.time_linear;
    r.time_function_evals = t_eval;
    r.time_jacobian = t_jac;
    r.time_hessian = t_hess;
    r.wall_time = Seconds(t0, Clock::now());
    r.cpu_time = common::ThreadCpuSeconds() - cpu0;
  };
  auto eval_fg = [&](const std::vector<double>& xf, double* f, std::vector<double>& gv) {
    const double c0 = common::ThreadCpuSeconds();
    *f = nlp.Objective(xf);
    nlp.Constraints(xf, gv);
    t_eval += common::ThreadCpuSeconds() - c0;
    if (!Finite(*f)) return false;
    for (double v : gv)
      if (!Finite(v)) return false;
    return true;
  };
  auto eval_derivs = [&](const std::vector<double>& xf) {
    const double c0 = common::ThreadCpuSeconds();
    nlp.ObjectiveGradient(xf, grad);
    const double c1 = common::ThreadCpuSeconds();
    nlp.JacobianValues(xf, jv);
    const double c2 = common::ThreadCpuSeconds();
    t_eval += c2 - c0;
    t_jac += c2 - c1;
    ++r.num_jacobian_evals;
    for (double v : grad)
      if (!Finite(v)) return false;
    for (double v : jv)
      if (!Finite(v)) return false;
    return true;
  };

  // ---- Starting point and scaling. ----
  to_full(w.data(), xfull);
  double f = 0.0;
  bool ok0 = eval_fg(xfull, &f, g) && eval_derivs(xfull);
  if (!ok0) {
    r.status = SolveStatus::kFailed;
    r.message = "ipm: evaluation error at the starting point";
  }
  // Gradient-based scaling at the starting point (nlp_scaling_max_gradient).
  {
    double gmax = 0.0;
    for (int i = 0; i < nf; ++i) gmax = std::max(gmax, std::abs(grad[p.free_var[i]]));
    sf = gmax > opt.nlp_scaling_max_gradient ? opt.nlp_scaling_max_gradient / gmax : 1.0;
    std::vector<double> rmax(m, 0.0);
    for (int k = 0; k < sizes.nnz_jac; ++k) {
      if (p.jac_pos[k] >= 0) rmax[p.jr[k]] = std::max(rmax[p.jr[k]], std::abs(jv[k]));
    }
    for (int j = 0; j < m; ++j) {
      D[j] = rmax[j] > opt.nlp_scaling_max_gradient ? opt.nlp_scaling_max_gradient / rmax[j] : 1.0;
    }
  }
  // Ipopt's bound relaxation, capped by constr_viol_tol so a point on a relaxed bound still
  // meets the tolerance.
  auto relax = [&](double b) {
    return std::min(kBoundRelax * std::max(1.0, std::abs(b)), opt.constr_viol_tol);
  };
  for (int i = 0; i < nf; ++i) {
    const int v = p.free_var[i];
    if (xl[v] > -kInfBound) {
      hasl[i] = 1;
      lo[i] = xl[v] - relax(xl[v]);
    }
    if (xu[v] < kInfBound) {
      hasu[i] = 1;
      hi[i] = xu[v] + relax(xu[v]);
    }
  }
  for (int k = 0; k < ns; ++k) {
    const int row = p.slack_row[k];
    if (gl[row] > -kInfBound) {
      hasl[nf + k] = 1;
      lo[nf + k] = D[row] * (gl[row] - relax(gl[row]));
    }
    if (gu[row] < kInfBound) {
      hasu[nf + k] = 1;
      hi[nf + k] = D[row] * (gu[row] + relax(gu[row]));
    }
  }
  // Push into the interior: x first, then the slacks at d(x) of the pushed x (as Ipopt).
  auto push_into = [&](int begin, int end, double push) {
    for (int i = begin; i < end; ++i) {
      const double width = hi[i] - lo[i];
      if (hasl[i]) {
        double pl = push * std::max(1.0, std::abs(lo[i]));
        if (hasu[i]) pl = std::min(pl, push * width);
        w[i] = std::max(w[i], lo[i] + pl);
      }
      if (hasu[i]) {
        double pu = push * std::max(1.0, std::abs(hi[i]));
        if (hasl[i]) pu = std::min(pu, push * width);
        w[i] = std::min(w[i], hi[i] - pu);
      }
      if (hasl[i] && hasu[i] && !(w[i] > lo[i] && w[i] < hi[i])) w[i] = 0.5 * (lo[i] + hi[i]);
    }
  };
  const double push = warm_mult ? warm->bound_push : kBoundPush;
  push_into(0, nf, push);
  to_full(w.data(), xfull);
  if (ok0) ok0 = eval_fg(xfull, &f, g) && eval_derivs(xfull);
  for (int k = 0; k < ns; ++k) w[nf + k] = D[p.slack_row[k]] * g[p.slack_row[k]];
  push_into(nf, nw, push);

  // Scaled quantities at the current point.
  auto residual = [&](const std::vector<double>& gv, const double* wv, std::vector<double>& c) {
    for (int j = 0; j < m; ++j) {
      const int k = p.row_slack[j];
      c[j] = k < 0 ? D[j] * (gv[j] - gl[j]) : D[j] * gv[j] - wv[nf + k];
    }
  };
  auto theta_of = [&](const std::vector<double>& c) {
    double t = 0.0;
    for (double v : c) t += std::abs(v);
    return t;
  };
  double mu = warm_mult ? warm->mu_init : opt.mu_init;
  auto phi_of = [&](double fs, const double* wv) {
    double ph = fs;
    for (int i = 0; i < nw; ++i) {
      if (hasl[i]) {
        ph -= mu * std::log(wv[i] - lo[i]);
        if (!hasu[i]) ph += kKappaD * mu * (wv[i] - lo[i]);
      }
      if (hasu[i]) {
        ph -= mu * std::log(hi[i] - wv[i]);
        if (!hasl[i]) ph += kKappaD * mu * (hi[i] - wv[i]);
      }
    }
    return ph;
  };
  auto compute_gx = [&]() {
    for (int i = 0; i < nf; ++i) gx[i] = sf * grad[p.free_var[i]];
  };
  auto compute_aty = [&]() {  // A^T y
    std::fill(aty.begin(), aty.end(), 0.0);
    for (int k = 0; k < sizes.nnz_jac; ++k) {
      const int c = p.var_free[p.jc[k]];
      if (c >= 0) aty[c] += D[p.jr[k]] * jv[k] * y[p.jr[k]];
    }
    for (int k = 0; k < ns; ++k) aty[nf + k] -= y[p.slack_row[k]];
  };

  // Bound multipliers.
  if (warm_mult) {
    const double push = warm->mult_bound_push;
    for (int i = 0; i < nf; ++i) {
      const int v = p.free_var[i];
      if (hasl[i]) zl[i] = std::max(sf * warm->z_l[v], push);
      if (hasu[i]) zu[i] = std::max(sf * warm->z_u[v], push);
    }
    for (int j = 0; j < m; ++j) y[j] = D[j] > 0.0 ? sf * warm->lambda[j] / D[j] : 0.0;
    for (int k = 0; k < ns; ++k) {
      const double yd = y[p.slack_row[k]];
      if (hasl[nf + k]) zl[nf + k] = std::max(-yd, push);
      if (hasu[nf + k]) zu[nf + k] = std::max(yd, push);
    }
  } else {
    for (int i = 0; i < nw; ++i) {
      if (hasl[i]) zl[i] = 1.0;
      if (hasu[i]) zu[i] = 1.0;
    }
  }

  auto assemble_jac = [&]() {
    std::fill(im.a_base.begin(), im.a_base.end(), 0.0);
    for (int k = 0; k < sizes.nnz_jac; ++k) {
      if (p.jac_pos[k] >= 0) im.a_base[p.jac_pos[k]] += D[p.jr[k]] * jv[k];
    }
    for (int k = 0; k < ns; ++k) im.a_base[p.sy_pos[k]] = -1.0;
  };

  IpmStats& st = stats_;
  int iter = 0;
  bool done = !ok0;
  if (ok0) {
    compute_gx();
    residual(g, w.data(), C);
    // Least-squares equality multipliers for a cold start.
    if (!warm_mult && m > 0) {
      assemble_jac();
      for (int i = 0; i < nw; ++i) im.a_base[p.diag_pos[i]] += 1.0;
      bool good = im.Factor(0.0, 0.0) == Impl::Fact::kOk && im.num_neg == m;
      if (good) {
        for (int i = 0; i < nw; ++i) im.rhs[i] = -(gx[i] - zl[i] + zu[i]);
        for (int j = nw; j < dim; ++j) im.rhs[j] = 0.0;
        good = im.Solve(im.rhs.data(), im.sol.data());
      }
      double ymax = 0.0;
      if (good) {
        for (int j = 0; j < m; ++j) ymax = std::max(ymax, std::abs(im.sol[p.row_aug[j]]));
      }
      if (im.verbose) {
        std::fprintf(stderr, "ipm: least-squares multipliers %s, max |y| = %.3e, neg %d of %d\n",
                     good ? "solved" : "failed", ymax, im.num_neg, m);
      }
      if (good && ymax <= kConstrMultInitMax) {
        for (int j = 0; j < m; ++j) y[j] = im.sol[p.row_aug[j]];
      }
    }
  }

  double theta0 = theta_of(C);
  const double theta_max = 1e4 * std::max(1.0, theta0);
  const double theta_min = 1e-4 * std::max(1.0, theta0);
  int acceptable_count = 0;
  bool force_mu_decrease = false;
  double best_viol = std::numeric_limits<double>::infinity();
  std::string fail_msg;
  SolveStatus status = SolveStatus::kFailed;
  if (!ok0) fail_msg = "ipm: evaluation error at the starting point";

  // Errors at the current point.
  struct Errors {
    double dual, primal, compl_mu, compl0, sd, sc;
    double dual_u, viol_u, compl_u, true_viol, dual_x;
  };
  auto errors = [&](double mu_e) {
    Errors e{};
    compute_aty();
    double ysum = 0.0, zsum = 0.0;
    int nz = 0;
    for (int j = 0; j < m; ++j) ysum += std::abs(y[j]);
    for (int i = 0; i < nw; ++i) {
      const double gl_i = gx[i] + aty[i] - zl[i] + zu[i];
      e.dual = std::max(e.dual, std::abs(gl_i));
      if (i < nf) e.dual_x = std::max(e.dual_x, std::abs(gl_i));
      if (hasl[i]) {
        const double c = (w[i] - lo[i]) * zl[i];
        e.compl_mu = std::max(e.compl_mu, std::abs(c - mu_e));
        e.compl0 = std::max(e.compl0, std::abs(c));
        zsum += zl[i];
        ++nz;
      }
      if (hasu[i]) {
        const double c = (hi[i] - w[i]) * zu[i];
        e.compl_mu = std::max(e.compl_mu, std::abs(c - mu_e));
        e.compl0 = std::max(e.compl0, std::abs(c));
        zsum += zu[i];
        ++nz;
      }
    }
    for (double v : C) e.primal = std::max(e.primal, std::abs(v));
    e.sd = std::max(kSMax, (ysum + zsum) / std::max(1, m + nz)) / kSMax;
    e.sc = std::max(kSMax, zsum / std::max(1, nz)) / kSMax;
    e.dual_u = e.dual / sf;
    e.compl_u = e.compl0 / sf;
    // As Ipopt: the unscaled residual of the equality form (c and d - s), not the violation
    // of the original bounds (the relaxed bounds may be violated by 1e-8 relative).
    for (int j = 0; j < m; ++j) e.viol_u = std::max(e.viol_u, std::abs(C[j]) / D[j]);
    e.true_viol = std::max(MaxBoundViolation(g, gl, gu), MaxBoundViolation(xfull, xl, xu));
    return e;
  };
  auto nlp_error = [](const Errors& e) {
    return std::max({e.dual / e.sd, e.primal, e.compl0 / e.sc});
  };
  auto barrier_error = [](const Errors& e) {
    return std::max({e.dual / e.sd, e.primal, e.compl_mu / e.sc});
  };
  const bool verbose = im.verbose;
  double last_dw = 0.0, last_alpha = 0.0;
  int last_ls = 0;
  if (verbose) {
    std::fprintf(stderr, "ipm: n_free=%d slacks=%d rows=%d kkt=%d nnz=%zu structured=%d %s sf=%.3g\n",
                 nf, ns, m, dim, p.ja.size(), p.structured ? 1 : 0, p.why.c_str(), sf);
  }
  const double mu_floor = std::min(kComplInfTol, opt.tol) / (kKappaEps + 1.0);

  while (!done) {
    r.iteration_cpu.push_back(common::ThreadCpuSeconds() - cpu0);
    Errors e = errors(mu);
    if (e.true_viol < best_viol) {
      best_viol = e.true_viol;
      best_x = xfull;
    }
    const double err0 = nlp_error(e);
    if (verbose) {
      std::fprintf(stderr,
                   "ipm %4d f=% .6e inf_pr=%.2e inf_du=%.2e compl=%.2e err=%.2e mu=%.1e "
                   "dw=%.1e a=%.2e ls=%d du_x=%.2e\n",
                   iter, f, e.primal, e.dual, e.compl0, err0, mu, last_dw, last_alpha, last_ls, e.dual_x);
    }
    if (err0 <= opt.tol && e.dual_u <= kDualInfTol && e.viol_u <= opt.constr_viol_tol &&
        e.compl_u <= kComplInfTol) {
      status = SolveStatus::kConverged;
      break;
    }
    if (opt.acceptable_iter > 0 && err0 <= opt.acceptable_tol && e.dual_u <= kAccDualInfTol &&
        e.viol_u <= kAccConstrViolTol && e.compl_u <= kAccComplInfTol) {
      if (++acceptable_count >= opt.acceptable_iter) {
        status = SolveStatus::kAcceptable;
        break;
      }
    } else {
      acceptable_count = 0;
    }
    if (cancel_ != nullptr && cancel_->load(std::memory_order_relaxed)) {
      r.cancelled = true;
      status = SolveStatus::kFailed;
      fail_msg = "ipm: cancelled by the caller";
      break;
    }
    const double used = opt.budget_on_cpu_time ? common::ThreadCpuSeconds() - cpu0 : Seconds(t0, Clock::now());
    if (used > opt.wall_time_budget) {
      status = SolveStatus::kBudgetExceeded;
      fail_msg = "ipm: time budget reached";
      break;
    }
    if (iter >= opt.max_iter) {
      status = SolveStatus::kBudgetExceeded;
      fail_msg = "ipm: max_iter reached";
      break;
    }

    // Monotone barrier update (several decreases in a row if the subproblem is solved).
    {
      bool changed = false;
      for (;;) {
        const bool solved_sub = barrier_error(e) <= kKappaEps * mu;
        if (!solved_sub && !force_mu_decrease) break;
        force_mu_decrease = false;
        const double new_mu = std::max(mu_floor, std::min(kKappaMu * mu, std::pow(mu, kThetaMu)));
        if (new_mu >= mu) break;
        mu = new_mu;
        changed = true;
        e = errors(mu);
      }
      if (changed) filter.clear();
    }
    const double tau = std::max(kTauMin, 1.0 - mu);

    // Hessian of the Lagrangian (scaled) and the augmented matrix.
    for (int j = 0; j < m; ++j) lam_nlp[j] = D[j] * y[j];
    {
      const double c0 = common::ThreadCpuSeconds();
      nlp.HessianValues(xfull, sf, lam_nlp, hv);
      const double dt = common::ThreadCpuSeconds() - c0;
      t_eval += dt;
      t_hess += dt;
      ++r.num_hessian_evals;
    }
    assemble_jac();
    for (int k = 0; k < sizes.nnz_hess; ++k) {
      if (p.hess_pos[k] >= 0) im.a_base[p.hess_pos[k]] += hv[k];
    }
    for (int i = 0; i < nw; ++i) {
      sig[i] = (hasl[i] ? zl[i] / (w[i] - lo[i]) : 0.0) + (hasu[i] ? zu[i] / (hi[i] - w[i]) : 0.0);
      im.a_base[p.diag_pos[i]] += sig[i];
    }
    // Barrier gradient and right-hand side.
    for (int i = 0; i < nw; ++i) {
      double gp = gx[i];
      if (hasl[i]) {
        gp -= mu / (w[i] - lo[i]);
        if (!hasu[i]) gp += kKappaD * mu;
      }
      if (hasu[i]) {
        gp += mu / (hi[i] - w[i]);
        if (!hasl[i]) gp -= kKappaD * mu;
      }
      gphi[i] = gp;
      im.rhs[i] = -(gp + aty[i]);
    }
    for (int j = 0; j < m; ++j) im.rhs[p.row_aug[j]] = -C[j];

    // Inertia correction: want nw positive and m negative eigenvalues.
    double delta_w = 0.0, delta_c = 0.0;
    bool fact_ok = false;
    for (int attempt = 0; attempt < 60; ++attempt) {
      const Impl::Fact fr = im.Factor(delta_w, delta_c);
      if (verbose) {
        std::fprintf(stderr, "ipm   factor dw=%.2e dc=%.2e status=%d neg=%d/%d path=%s\n", delta_w,
                     delta_c, static_cast<int>(fr), im.num_neg, m, im.use_mumps ? "mumps" : "structured");
      }
      if (fr == Impl::Fact::kError) break;
      if (fr == Impl::Fact::kOk && im.num_neg == m) {
        fact_ok = true;
        break;
      }
      ++st.inertia_corrections;
      // Singular, or too few negative eigenvalues (rank-deficient constraint Jacobian, which
      // no delta_w can fix): regularize the constraint block first.
      if ((fr == Impl::Fact::kSingular || im.num_neg < m) && delta_c == 0.0) {
        delta_c = kDeltaC * std::pow(mu, kKappaC);
        continue;
      }
      if (delta_w == 0.0) {
        delta_w = im.last_delta_w == 0.0 ? kDeltaW0
                                         : std::max(kDeltaWMin, kKappaWMinus * im.last_delta_w);
      } else {
        delta_w *= im.last_delta_w == 0.0 ? kKappaWPlusBar : kKappaWPlus;
      }
      if (delta_w > kDeltaWMax) break;
    }
    if (fact_ok && delta_w > 0.0) im.last_delta_w = delta_w;
    if (!fact_ok || !im.Solve(im.rhs.data(), im.sol.data())) {
      status = SolveStatus::kFailed;
      fail_msg = "ipm: the KKT system could not be factored or solved";
      break;
    }
    for (int i = 0; i < nw; ++i) dw[i] = im.sol[i];
    for (int j = 0; j < m; ++j) dy[j] = im.sol[p.row_aug[j]];

    // Line search.
    double amax = 1.0;
    for (int i = 0; i < nw; ++i) {
      if (hasl[i] && dw[i] < 0.0) amax = std::min(amax, -tau * (w[i] - lo[i]) / dw[i]);
      if (hasu[i] && dw[i] > 0.0) amax = std::min(amax, tau * (hi[i] - w[i]) / dw[i]);
    }
    if (verbose) {
      double dmax = 0.0;
      double dxmax = 0.0, ymax = 0.0;
      int arg = -1;
      for (int i = 0; i < nw; ++i) dmax = std::max(dmax, std::abs(dw[i]));
      for (int i = 0; i < nf; ++i) dxmax = std::max(dxmax, std::abs(dw[i]));
      for (int j = 0; j < m; ++j) ymax = std::max(ymax, std::abs(dy[j]));
      double am = 1.0;
      for (int i = 0; i < nw; ++i) {
        double a1 = 1.0;
        if (hasl[i] && dw[i] < 0.0) a1 = -tau * (w[i] - lo[i]) / dw[i];
        if (hasu[i] && dw[i] > 0.0) a1 = std::min(a1, tau * (hi[i] - w[i]) / dw[i]);
        if (a1 < am) { am = a1; arg = i; }
      }
      if (arg >= 0) std::fprintf(stderr, "ipm   blocking %d (%s) w=%.4e lo=%.4e hi=%.4e dw=%.4e\n", arg, arg < nf ? "x" : "s", w[arg], lo[arg], hi[arg], dw[arg]);
      std::fprintf(stderr, "ipm   step |dw|=%.3e |dx|=%.3e |dy|=%.3e amax=%.3e neg=%d m=%d mumps=%d\n", dmax, dxmax, ymax, amax,
                   im.num_neg, m, im.use_mumps ? 1 : 0);
    }
    const double theta = theta_of(C);
    const double phi = phi_of(sf * f, w.data());
    double dphi = 0.0;
    for (int i = 0; i < nw; ++i) dphi += gphi[i] * dw[i];
    bool tiny = true;
    for (int i = 0; i < nw && tiny; ++i) tiny = std::abs(dw[i]) <= 10.0 * 2.2e-16 * (1.0 + std::abs(w[i]));
    double alpha_min = kGammaTheta;
    if (dphi < 0.0) {
      alpha_min = std::min(kGammaTheta, kGammaPhi * theta / (-dphi));
      if (theta <= theta_min) {
        alpha_min = std::min(alpha_min, kDelta * std::pow(theta, kSTheta) / std::pow(-dphi, kSPhi));
      }
    }
    alpha_min *= kGammaAlpha;

    double ft = 0.0, theta_t = 0.0;
    bool accepted = false, ftype = false;
    double alpha = amax, alpha_y = amax;
    const double* dir = dw.data();   // accepted primal direction
    const double* diry = dy.data();  // accepted dual (y) direction
    auto filter_ok = [&](double th, double ph) {
      for (const FilterEntry& fe : filter)
        if (th >= fe.theta && ph >= fe.phi) return false;
      return true;
    };
    auto acceptable = [&](double th, double ph, double a, bool* is_f) {
      if (!(th <= theta_max) || !std::isfinite(ph)) return false;
      if (!filter_ok(th, ph)) return false;
      const bool switching = dphi < 0.0 && a * std::pow(-dphi, kSPhi) > kDelta * std::pow(theta, kSTheta);
      if (theta <= theta_min && switching) {
        *is_f = true;
        return ph - phi <= kEtaPhi * a * dphi + 1e-15 * std::abs(phi);
      }
      *is_f = switching;
      return th <= (1.0 - kGammaTheta) * theta || ph <= phi - kGammaPhi * theta + 1e-15 * std::abs(phi);
    };
    if (tiny) {
      alpha = amax;
      for (int i = 0; i < nw; ++i) wt[i] = w[i] + alpha * dw[i];
      to_full(wt.data(), xtfull);
      accepted = eval_fg(xtfull, &ft, gt);
      if (accepted) {
        residual(gt, wt.data(), Ct);
        theta_t = theta_of(Ct);
      }
      ftype = true;
      force_mu_decrease = true;
    }
    bool first = true;
    last_ls = 0;
    last_dw = delta_w;
    while (!accepted && alpha >= alpha_min) {
      for (int i = 0; i < nw; ++i) wt[i] = w[i] + alpha * dw[i];
      to_full(wt.data(), xtfull);
      if (eval_fg(xtfull, &ft, gt)) {
        residual(gt, wt.data(), Ct);
        theta_t = theta_of(Ct);
        const double phi_t = phi_of(sf * ft, wt.data());
        accepted = acceptable(theta_t, phi_t, alpha, &ftype);
        if (!accepted && first && theta_t >= theta) {
          // Second-order correction on the constraints, same factorization.
          double theta_soc_old = theta;
          double a_soc = alpha;
          for (int j = 0; j < m; ++j) csoc[j] = alpha * C[j] + Ct[j];
          for (int q = 0; q < kMaxSoc && !accepted; ++q) {
            for (int i = 0; i < nw; ++i) im.rhs[i] = -(gphi[i] + aty[i]);
            for (int j = 0; j < m; ++j) im.rhs[p.row_aug[j]] = -csoc[j];
            if (!im.Solve(im.rhs.data(), im.sol2.data())) break;
            double as = 1.0;
            for (int i = 0; i < nw; ++i) {
              const double d = im.sol2[i];
              if (hasl[i] && d < 0.0) as = std::min(as, -tau * (w[i] - lo[i]) / d);
              if (hasu[i] && d > 0.0) as = std::min(as, tau * (hi[i] - w[i]) / d);
            }
            for (int i = 0; i < nw; ++i) wt[i] = w[i] + as * im.sol2[i];
            to_full(wt.data(), xtfull);
            if (!eval_fg(xtfull, &ft, gt)) break;
            residual(gt, wt.data(), Ct);
            const double theta_soc = theta_of(Ct);
            const double phi_soc = phi_of(sf * ft, wt.data());
            if (acceptable(theta_soc, phi_soc, alpha, &ftype)) {
              accepted = true;
              theta_t = theta_soc;
              a_soc = as;
              break;
            }
            if (theta_soc > kKappaSoc * theta_soc_old) break;
            theta_soc_old = theta_soc;
            for (int j = 0; j < m; ++j) csoc[j] = as * csoc[j] + Ct[j];
          }
          if (accepted) {
            ++st.soc_accepted;
            for (int i = 0; i < nw; ++i) dw[i] = im.sol2[i];
            for (int j = 0; j < m; ++j) dy[j] = im.sol2[p.row_aug[j]];
            alpha = a_soc;
            dir = dw.data();
            diry = dy.data();
            break;
          }
        }
      }
      first = false;
      if (!accepted) alpha *= 0.5;
      ++last_ls;
    }
    if (!accepted) {
      status = SolveStatus::kFailed;
      fail_msg = "ipm: line search failed (step below alpha_min; no restoration phase)";
      break;
    }
    alpha_y = alpha;
    last_alpha = alpha;
    if (!ftype) {
      // Augment the filter (drop entries the new one dominates).
      const FilterEntry ne{(1.0 - kGammaTheta) * theta, phi - kGammaPhi * theta};
      filter.erase(std::remove_if(filter.begin(), filter.end(),
                                  [&](const FilterEntry& fe) {
                                    return fe.theta >= ne.theta && fe.phi >= ne.phi;
                                  }),
                   filter.end());
      filter.push_back(ne);
    }

    // Bound multiplier steps from the accepted primal direction.
    for (int i = 0; i < nw; ++i) {
      dzl[i] = hasl[i] ? mu / (w[i] - lo[i]) - zl[i] - zl[i] / (w[i] - lo[i]) * dir[i] : 0.0;
      dzu[i] = hasu[i] ? mu / (hi[i] - w[i]) - zu[i] + zu[i] / (hi[i] - w[i]) * dir[i] : 0.0;
    }
    const double az = std::min(MaxStep(zl.data(), dzl.data(), hasl.data(), nw, tau),
                               MaxStep(zu.data(), dzu.data(), hasu.data(), nw, tau));
    if (verbose) std::fprintf(stderr, "ipm   alpha_z=%.3e\n", az);
    std::copy(wt.begin(), wt.end(), w.begin());
    for (int j = 0; j < m; ++j) y[j] += alpha_y * diry[j];
    for (int i = 0; i < nw; ++i) {
      if (hasl[i]) {
        const double s = w[i] - lo[i];
        zl[i] = std::clamp(zl[i] + az * dzl[i], mu / (kKappaSigma * s), kKappaSigma * mu / s);
      }
      if (hasu[i]) {
        const double s = hi[i] - w[i];
        zu[i] = std::clamp(zu[i] + az * dzu[i], mu / (kKappaSigma * s), kKappaSigma * mu / s);
      }
    }
    std::swap(xfull, xtfull);
    std::swap(g, gt);
    f = ft;
    std::swap(C, Ct);
    (void)theta_t;
    ++iter;
    if (!eval_derivs(xfull)) {
      status = SolveStatus::kFailed;
      fail_msg = "ipm: evaluation error in the derivatives";
      break;
    }
    compute_gx();
  }

  // ---- Result (unscaled, Ipopt's conventions). ----
  r.status = status;
  r.iterations = iter;
  const bool finished = status == SolveStatus::kConverged || status == SolveStatus::kAcceptable;
  r.message = finished ? (status == SolveStatus::kConverged ? "ipm: converged" : "ipm: acceptable")
                       : fail_msg;
  r.x = xfull;
  r.lambda.assign(m, 0.0);
  r.z_l.assign(n, 0.0);
  r.z_u.assign(n, 0.0);
  for (int j = 0; j < m; ++j) r.lambda[j] = D[j] * y[j] / sf;
  for (int i = 0; i < nf; ++i) {
    r.z_l[p.free_var[i]] = zl[i] / sf;
    r.z_u[p.free_var[i]] = zu[i] / sf;
  }
  r.g.assign(m, 0.0);
  nlp.Constraints(r.x, r.g);
  r.max_violation = std::max(MaxBoundViolation(r.g, gl, gu), MaxBoundViolation(r.x, xl, xu));
  if (!finished && static_cast<int>(best_x.size()) == n && best_viol < r.max_violation) {
    r.x = best_x;
    nlp.Constraints(r.x, r.g);
    r.max_violation = std::max(MaxBoundViolation(r.g, gl, gu), MaxBoundViolation(r.x, xl, xu));
    std::fill(r.lambda.begin(), r.lambda.end(), 0.0);
    std::fill(r.z_l.begin(), r.z_l.end(), 0.0);
    std::fill(r.z_u.begin(), r.z_u.end(), 0.0);
    r.message += "; returned the least infeasible iterate seen (multipliers zeroed)";
  }
  r.cost = nlp.Objective(r.x);
  finish_times();
  return r;
}

}  // namespace landkit::solvers::ipm

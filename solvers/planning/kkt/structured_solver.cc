// PARDISO calling convention over StructuredKkt + MumpsFallback (see structured_solver.h).
#include "solvers/planning/kkt/structured_solver.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <new>
#include <string>
#include <vector>


#include "solvers/planning/kkt/mumps_fallback.h"
#include "solvers/planning/kkt/structured_kkt.h"
#include "toolkit/common/cpu_time.h"

namespace landkit::solvers::kkt {
namespace {

// PARDISO error codes used here.
constexpr int kErrInput = -1;
constexpr int kErrMemory = -2;
constexpr int kErrZeroPivot = -4;  // Ipopt treats it as a singular matrix

// Accuracy gates (normwise backward error ||Kx - b|| / (||K|| ||x|| + ||b||)).
constexpr double kRefineTarget = 1e-15;   // refine until below this ...
constexpr int kMaxRefine = 3;             // ... or this many steps
constexpr double kAcceptSolve = 1e-10;    // worse than this after refinement: MUMPS
constexpr double kAcceptProbe = 1e-10;    // same gate for the probe solve at factorization

bool EnvFlag(const char* name) {
  const char* v = std::getenv(name);
  return v != nullptr && v[0] != '\0' && std::strcmp(v, "0") != 0;
}

// Process-wide state: the structure description, the counters, the capture buffer. Guarded
// by one mutex; the solves themselves are serialized by the caller (MUMPS is not
// thread-safe either).
struct Global {
  std::mutex mutex;
  std::vector<int> x_stage, eq_stage, ineq_stage;
  bool have_structure = false;
  LandkitKktStats stats{};
  int capture_left = 0;
  std::vector<CapturedMatrix> captured;
};
Global& G() {
  static Global g;
  return g;
}

std::vector<int> Labels(const Global& g, int n) {
  if (!g.have_structure) return {};
  const int nx = static_cast<int>(g.x_stage.size());
  const int nc = static_cast<int>(g.eq_stage.size());
  const int nd = static_cast<int>(g.ineq_stage.size());
  int elastic = 0;
  if (n == nx + nc + 2 * nd) {
    elastic = 0;
  } else if (n == nx + 3 * nc + 4 * nd) {
    elastic = 2 * (nc + nd);  // restoration phase: n_c, p_c, n_d, p_d after x
  } else {
    return {};
  }
  std::vector<int> labels;
  labels.reserve(n);
  labels.insert(labels.end(), g.x_stage.begin(), g.x_stage.end());
  labels.insert(labels.end(), elastic + nd, -1);  // elastic variables, slacks
  labels.insert(labels.end(), g.eq_stage.begin(), g.eq_stage.end());
  labels.insert(labels.end(), nd, -1);            // inequality multipliers
  return labels;
}

class Handle {
 public:
  Handle() : verbose_(EnvFlag("LANDKIT_KKT_VERBOSE")), force_mumps_(EnvFlag("LANDKIT_KKT_FORCE_MUMPS")) {}

  void Analyse(int n, const int* ia, const int* ja) {
    n_ = n;
    ia_.assign(ia, ia + n + 1);
    ja_.assign(ja, ja + (ia[n] - 1));
    {
      Global& g = G();
      std::lock_guard<std::mutex> lock(g.mutex);
      labels_ = Labels(g, n);
      num_rows_ = g.have_structure ? static_cast<int>(g.eq_stage.size() + g.ineq_stage.size()) : 0;
    }
    structured_ = false;
    why_.clear();
    if (force_mumps_) {
      why_ = "forced";
    } else if (labels_.empty()) {
      why_ = "no structure for this dimension";
    } else {
      structured_ = kkt_.Analyse(n, ia_.data(), ja_.data(), 1, labels_, &why_);
    }
    mumps_.SetPattern(n, ia_.data(), ja_.data(), 1);
    if (verbose_) {
      std::fprintf(stderr, "landkit-kkt: analyse n=%d nnz=%d labels=%s structured=%d %s\n", n,
                   ia[n] - 1, labels_.empty() ? "none" : "yes", structured_ ? 1 : 0,
                   why_.c_str());
      if (structured_) {
        std::fprintf(stderr, "landkit-kkt: %d stages, %d kept:", kkt_.NumStages(), kkt_.NumKept());
        for (int s = 0; s < kkt_.NumStages(); ++s) std::fprintf(stderr, " %d", kkt_.Blocks().Size(s));
        std::fprintf(stderr, "\n");
      }
    }
  }

  // Returns the PARDISO error code.
  int Factor(const double* a, int* iparm) {
    const double t0 = common::ThreadCpuSeconds();
    long* reason = nullptr;
    using_mumps_ = true;
    Global& g = G();
    if (structured_) {
      const StructuredKkt::FactorStatus st = kkt_.Factor(a);
      if (st == StructuredKkt::FactorStatus::kOk) {
        if (ProbeOk()) {
          using_mumps_ = false;
          negative_ = kkt_.NumNegative();
        } else {
          reason = &g.stats.fallback_probe;
        }
      } else {
        reason = &g.stats.fallback_pivot;
      }
    } else {
      reason = &g.stats.fallback_no_structure;
    }
    int error = 0;
    bool singular = false;
    if (using_mumps_) {
      const MumpsFallback::Status st = mumps_.Factor(a);
      if (st == MumpsFallback::Status::kSingular) {
        error = kErrZeroPivot;
        singular = true;
      } else if (st != MumpsFallback::Status::kOk) {
        error = kErrInput;
      } else {
        negative_ = mumps_.NumNegative();
      }
    }
    iparm[13] = 0;  // no perturbed pivots
    iparm[21] = n_ - negative_;
    iparm[22] = negative_;
    const double dt = common::ThreadCpuSeconds() - t0;
    {
      std::lock_guard<std::mutex> lock(g.mutex);
      ++g.stats.factorizations;
      if (!using_mumps_) ++g.stats.structured;
      if (reason) ++*reason;
      if (singular) ++g.stats.singular;
      g.stats.factor_cpu += dt;
      if (g.capture_left > 0) {
        --g.capture_left;
        CapturedMatrix m;
        m.n = n_;
        m.ia = ia_;
        m.ja = ja_;
        m.a.assign(a, a + ja_.size());
        m.stage = labels_;
        m.reported_negative = negative_;
        m.structured = !using_mumps_;
        g.captured.push_back(std::move(m));
      }
    }
    if (verbose_) {
      std::fprintf(stderr, "landkit-kkt: factor n=%d path=%s neg=%d err=%d min_rel_pivot=%.2e cpu=%.3f ms\n",
                   n_, using_mumps_ ? "mumps" : "structured", negative_, error,
                   structured_ ? kkt_.Blocks().MinRelativePivot() : 0.0, 1e3 * dt);
    }
    return error;
  }

  int Solve(const double* a, int nrhs, double* b, double* x, bool overwrite_b, int* iparm) {
    const double t0 = common::ThreadCpuSeconds();
    Global& g = G();
    int steps_total = 0;
    double worst = 0.0;
    long switched = 0;
    int error = 0;
    sol_.resize(n_);
    for (int r = 0; r < nrhs && error == 0; ++r) {
      double* br = b + static_cast<size_t>(r) * n_;
      double* out = overwrite_b ? br : x + static_cast<size_t>(r) * n_;
      if (!using_mumps_) {
        const RefineResult res = kkt_.Solve(br, sol_.data(), kMaxRefine, kRefineTarget);
        steps_total += res.steps;
        if (res.backward_error <= kAcceptSolve) {
          worst = std::max(worst, res.backward_error);
          std::copy(sol_.begin(), sol_.end(), out);
          continue;
        }
        if (verbose_) {
          std::fprintf(stderr, "landkit-kkt: solve backward error %.2e after %d steps: MUMPS\n",
                       res.backward_error, res.steps);
        }
        // Refinement failed: factor this matrix with MUMPS and use it from now on.
        using_mumps_ = true;
        ++switched;
        if (mumps_.Factor(a) != MumpsFallback::Status::kOk) {
          error = kErrZeroPivot;
          break;
        }
      }
      std::copy(br, br + n_, sol_.begin());
      if (mumps_.Solve(sol_.data()) != MumpsFallback::Status::kOk) {
        error = kErrInput;
        break;
      }
      std::copy(sol_.begin(), sol_.end(), out);
    }
    iparm[6] = steps_total;
    const double dt = common::ThreadCpuSeconds() - t0;
    std::lock_guard<std::mutex> lock(g.mutex);
    g.stats.solves += nrhs;
    g.stats.refinement_steps += steps_total;
    g.stats.fallback_solve += switched;
    g.stats.max_backward_error = std::max(g.stats.max_backward_error, worst);
    g.stats.solve_cpu += dt;
    return error;
  }

  int Dimension() const { return n_; }

 private:
  // One unrefined solve of a fixed right-hand side: accept the structured factors only if
  // its normwise backward error is small (one refinement step is allowed when it is not) and
  // the inertia can belong to a regular KKT matrix. The backward error needs no known
  // solution, so the probe costs one solve and one product with K.
  bool ProbeOk() {
    if (kkt_.NumNegative() < num_rows_) return false;
    if (static_cast<int>(probe_b_.size()) != n_) {
      probe_b_.resize(n_);
      probe_s_.resize(n_);
      for (int i = 0; i < n_; ++i) probe_b_[i] = 1.0 + 0.5 * std::sin(0.7 * i);
    }
    const RefineResult res = kkt_.Solve(probe_b_.data(), probe_s_.data(), 1, kAcceptProbe);
    return res.backward_error <= kAcceptProbe;
  }

  bool verbose_ = false, force_mumps_ = false;
  int n_ = 0;
  int num_rows_ = 0;
  std::vector<int> ia_, ja_, labels_;
  bool structured_ = false;
  bool using_mumps_ = true;
  std::string why_;
  int negative_ = 0;
  StructuredKkt kkt_;
  MumpsFallback mumps_;
  std::vector<double> sol_, probe_b_, probe_s_;
};

}  // namespace

std::vector<CapturedMatrix> TakeCapturedMatrices() {
  Global& g = G();
  std::lock_guard<std::mutex> lock(g.mutex);
  std::vector<CapturedMatrix> out;
  out.swap(g.captured);
  return out;
}

std::vector<int> LabelsForDimension(int n) {
  Global& g = G();
  std::lock_guard<std::mutex> lock(g.mutex);
  return Labels(g, n);
}

}  // namespace landkit::solvers::kkt

using landkit::solvers::kkt::G;
using landkit::solvers::kkt::Handle;
using landkit::solvers::kkt::kErrInput;
using landkit::solvers::kkt::kErrMemory;

extern "C" {

void landkit_kkt_set_structure(const int* x_stage, int num_x, const int* eq_stage, int num_eq,
                               const int* ineq_stage, int num_ineq) {
  auto& g = G();
  std::lock_guard<std::mutex> lock(g.mutex);
  g.x_stage.assign(x_stage, x_stage + num_x);
  g.eq_stage.assign(eq_stage, eq_stage + num_eq);
  g.ineq_stage.assign(ineq_stage, ineq_stage + num_ineq);
  g.have_structure = true;
}

void landkit_kkt_clear_structure(void) {
  auto& g = G();
  std::lock_guard<std::mutex> lock(g.mutex);
  g.have_structure = false;
}

void landkit_kkt_get_stats(LandkitKktStats* stats) {
  auto& g = G();
  std::lock_guard<std::mutex> lock(g.mutex);
  *stats = g.stats;
}

void landkit_kkt_reset_stats(void) {
  auto& g = G();
  std::lock_guard<std::mutex> lock(g.mutex);
  g.stats = LandkitKktStats{};
}

void landkit_kkt_set_capture(int max_matrices) {
  auto& g = G();
  std::lock_guard<std::mutex> lock(g.mutex);
  g.capture_left = std::max(0, max_matrices);
}

// ---- The PARDISO entry points Ipopt's loader resolves. ----

// Its presence tells the loader to use the calling convention with DPARM.
void pardiso_ipopt_newinterface(void) {}

void pardisoinit(void* pt, const int* /*mtype*/, const int* /*solver*/, int* iparm,
                 double* dparm, int* error) {
  void** handle = static_cast<void**>(pt);
  for (int i = 0; i < 64; ++i) handle[i] = nullptr;
  for (int i = 0; i < 64; ++i) {
    iparm[i] = 0;
    dparm[i] = 0.0;
  }
  iparm[0] = 1;
  *error = 0;
}

void pardiso(void** pt, const int* /*maxfct*/, const int* /*mnum*/, const int* mtype,
             const int* phase, const int* n, const double* a, const int* ia, const int* ja,
             const int* /*perm*/, const int* nrhs, int* iparm, const int* /*msglvl*/, double* b,
             double* x, int* error, double* /*dparm*/) {
  *error = 0;
  try {
    Handle* h = static_cast<Handle*>(pt[0]);
    const int ph = *phase;
    if (ph <= 0) {  // -1: release everything; 0: release the factors
      delete h;
      pt[0] = nullptr;
      return;
    }
    if (*mtype != -2) {  // only real symmetric indefinite
      *error = kErrInput;
      return;
    }
    const int first = ph / 10, last = ph % 10;
    if (first < 1 || first > 3 || last < first || last > 3) {
      *error = kErrInput;
      return;
    }
    if (first <= 1) {
      if (h == nullptr) {
        h = new Handle();
        pt[0] = h;
      }
      h->Analyse(*n, ia, ja);
    }
    if (h == nullptr || h->Dimension() != *n) {
      *error = kErrInput;
      return;
    }
    if (first <= 2 && last >= 2) {
      *error = h->Factor(a, iparm);
      if (*error != 0) return;
    }
    if (last >= 3) {
      *error = h->Solve(a, *nrhs, b, x, iparm[5] == 1, iparm);
    }
  } catch (const std::bad_alloc&) {
    *error = kErrMemory;
  } catch (...) {
    *error = kErrInput;
  }
}

}  // extern "C"

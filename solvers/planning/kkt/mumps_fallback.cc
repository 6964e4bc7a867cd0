#include "solvers/planning/kkt/mumps_fallback.h"

#include <algorithm>

#include <dmumps_c.h>

namespace landkit::solvers::kkt {
namespace {

constexpr int kUseCommWorld = -987654;  // MUMPS' "use the default communicator"

// MUMPS' 1-based control arrays.
int& Icntl(DMUMPS_STRUC_C& m, int i) { return m.icntl[i - 1]; }
int Info(const DMUMPS_STRUC_C& m, int i) { return m.info[i - 1]; }
int Infog(const DMUMPS_STRUC_C& m, int i) { return m.infog[i - 1]; }

}  // namespace

struct MumpsFallback::Impl {
  DMUMPS_STRUC_C m{};
  bool initialized = false;
};

MumpsFallback::MumpsFallback() : impl_(std::make_unique<Impl>()) {}

MumpsFallback::~MumpsFallback() {
  if (impl_->initialized) {
    impl_->m.job = -2;
    dmumps_c(&impl_->m);
  }
}

void MumpsFallback::SetPattern(int n, const int* ia, const int* ja, int offset) {
  n_ = n;
  analysed_ = false;
  const int nnz = ia[n] - offset;
  irn_.resize(nnz);
  jcn_.resize(nnz);
  vals_.resize(nnz);
  for (int i = 0; i < n; ++i) {
    for (int k = ia[i] - offset; k < ia[i + 1] - offset; ++k) {
      irn_[k] = i + 1;
      jcn_[k] = ja[k] - offset + 1;
    }
  }
}

MumpsFallback::Status MumpsFallback::Factor(const double* a) {
  DMUMPS_STRUC_C& m = impl_->m;
  if (!impl_->initialized) {
    m.job = -1;
    m.par = 1;
    m.sym = 2;  // general symmetric (indefinite)
    m.comm_fortran = kUseCommWorld;
    dmumps_c(&m);
    impl_->initialized = true;
    Icntl(m, 1) = -1;   // no output
    Icntl(m, 2) = -1;
    Icntl(m, 3) = -1;
    Icntl(m, 4) = 0;
    Icntl(m, 6) = 7;    // automatic permutation / scaling choice
    Icntl(m, 7) = 7;    // automatic ordering
    Icntl(m, 8) = 77;   // automatic scaling
    Icntl(m, 10) = 0;   // no MUMPS refinement (the caller refines)
    Icntl(m, 13) = 1;   // no ScaLAPACK root: exact negative-pivot count
    Icntl(m, 14) = 1000;
    m.cntl[0] = 1e-6;   // relative pivot threshold
  }
  std::copy(a, a + vals_.size(), vals_.begin());
  m.n = n_;
  m.nnz = static_cast<MUMPS_INT8>(vals_.size());
  m.nz = static_cast<MUMPS_INT>(vals_.size());
  m.irn = irn_.data();
  m.jcn = jcn_.data();
  m.a = vals_.data();
  if (!analysed_) {
    m.job = 1;
    dmumps_c(&m);
    if (Info(m, 1) < 0) return Status::kError;
    analysed_ = true;
  }
  for (int attempt = 0; attempt < 4; ++attempt) {
    m.job = 2;
    dmumps_c(&m);
    const int info = Info(m, 1);
    if (info == -8 || info == -9) {  // workspace too small: grow and retry
      Icntl(m, 14) *= 2;
      continue;
    }
    if (info == -10) return Status::kSingular;
    if (info < 0) return Status::kError;
    num_neg_ = Infog(m, 12);
    return Status::kOk;
  }
  return Status::kError;
}

MumpsFallback::Status MumpsFallback::Solve(double* b) {
  DMUMPS_STRUC_C& m = impl_->m;
  m.rhs = b;
  m.nrhs = 1;
  m.lrhs = n_;
  m.job = 3;
  dmumps_c(&m);
  return Info(m, 1) < 0 ? Status::kError : Status::kOk;
}

}  // namespace landkit::solvers::kkt

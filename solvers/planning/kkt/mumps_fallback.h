// General sparse symmetric-indefinite factorization through MUMPS (Debian's sequential
// libdmumps_seq, the same library Ipopt's own MUMPS path uses): the fallback of the
// structured solver when the pattern does not fit or a pivot / the refined residual is bad.
// Input in the same upper-triangle CSR form as StructuredKkt. Not thread-safe (MUMPS keeps
// global state): callers serialize, as the Ipopt adapter does for every solve.
#pragma once

#include <memory>
#include <vector>

namespace landkit::solvers::kkt {

class MumpsFallback {
 public:
  MumpsFallback();
  ~MumpsFallback();
  MumpsFallback(const MumpsFallback&) = delete;
  MumpsFallback& operator=(const MumpsFallback&) = delete;

  enum class Status { kOk, kSingular, kError };
  // Pattern (upper triangle CSR with index offset); runs the analysis on the first Factor().
  void SetPattern(int n, const int* ia, const int* ja, int offset);
  bool HasPattern() const { return n_ > 0; }
  Status Factor(const double* a);
  int NumNegative() const { return num_neg_; }
  // In-place solve of one right-hand side with the last factors (MUMPS refines internally
  // when asked; here one solve).
  Status Solve(double* b);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int n_ = 0;
  int num_neg_ = 0;
  bool analysed_ = false;
  std::vector<int> irn_, jcn_;
  std::vector<double> vals_;
};

}  // namespace landkit::solvers::kkt

// Structure-exploiting factorization of an interior-point augmented system.
//
// Input: a symmetric matrix K in compressed sparse row form, upper triangle (column >= row),
// as the PARDISO calling convention passes it, and a stage label per index: label >= 0 keeps
// the index in stage `label` (primal variables and equality multipliers of an optimal
// control problem, labelled by knot), label -1 eliminates it (slacks, inequality
// multipliers, restoration-phase elastic variables).
//
// Factorization, exact (no dropping):
//  1. Leaf elimination: an eliminated index whose row has at most one off-diagonal entry
//     (a slack s_i coupled only to its multiplier) is pivoted out with its own 1x1 pivot;
//     that changes only its neighbour's diagonal.
//  2. Row elimination: every other eliminated index must now couple only to kept indices (an
//     inequality multiplier coupled to the variables of its Jacobian row); it is pivoted out
//     with its (updated) 1x1 pivot, which adds a rank-one term to the kept block.
//  3. The kept (condensed) matrix must then be block tridiagonal in the stage labels; it is
//     factored by BlockTridiagonalLdlt.
// Inertia = signs of the eliminated 1x1 pivots + inertia of the block pivots (Sylvester).
// Solve: forward elimination, block solve, back substitution; iterative refinement against
// the original K.
//
// Analyse() reports (reason string) when the pattern does not fit: the caller then uses a
// general sparse solver. Factor() reports when a pivot is too small to trust.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "solvers/planning/kkt/block_tridiagonal_ldlt.h"

namespace landkit::solvers::kkt {

struct RefineResult {
  int steps = 0;                // refinement steps taken
  double backward_error = 0.0;  // ||K x - b||_inf / (||K||_inf ||x||_inf + ||b||_inf) at exit
};

class StructuredKkt {
 public:
  enum class FactorStatus { kOk, kTinyEliminationPivot, kTinyBlockPivot };

  StructuredKkt() = default;
  // The scatter map holds addresses into the block storage: no copies (moves keep buffers).
  StructuredKkt(const StructuredKkt&) = delete;
  StructuredKkt& operator=(const StructuredKkt&) = delete;
  StructuredKkt(StructuredKkt&&) = default;
  StructuredKkt& operator=(StructuredKkt&&) = default;

  // ia (n+1), ja (nnz) with the given index offset (1 for PARDISO); stage.size() == n.
  // Returns false with *why set if the pattern does not have the structure above.
  bool Analyse(int n, const int* ia, const int* ja, int offset, std::span<const int> stage,
               std::string* why);
  bool Analysed() const { return analysed_; }
  int Dimension() const { return n_; }
  int NumKept() const { return ldlt_.Dimension(); }
  int NumStages() const { return ldlt_.NumStages(); }
  const BlockTridiagonalLdlt& Blocks() const { return ldlt_; }
  void SetBlockKernel(BlockTridiagonalLdlt::BlockKernel k) { ldlt_.SetBlockKernel(k); }

  // a: the nnz values in the order of ja (copied). Factors; inertia valid if kOk.
  // pivot_tol: relative block-pivot threshold. The default accepts every nonzero pivot: the
  // blocks mix O(1) entries with the huge slack terms of active inequalities, so a pivot tiny
  // against the block maximum is normal; accuracy is checked by solves instead.
  FactorStatus Factor(const double* a, double pivot_tol = 0.0);
  int NumNegative() const { return num_neg_; }
  int NumPositive() const { return num_pos_; }

  // One solve with the current factors (no refinement); b (n) in, x (n) out; may alias.
  void SolveOnce(const double* b, double* x) const;
  // Solve K x = b with refinement against the factored matrix until the backward error is
  // <= tol or max_steps refinements were done. x may alias b.
  RefineResult Solve(const double* b, double* x, int max_steps, double tol) const;
  // y = K x with the factored values (both triangles applied).
  void Multiply(const double* x, double* y) const;
  double NormInf() const { return norm_inf_; }  // max row sum of |K|

 private:
  struct Leaf {         // index i pivoted out into neighbour p (p = -1: isolated)
    int i, p;
    int diag_pos;       // position of K(i,i) in a, -1 if not stored
    int off_pos;        // position of K(i,p), -1 if none
  };
  struct RowElim {      // index i pivoted out into kept neighbours
    int i;
    int diag_pos;
    int begin, end;     // range in nb_index_/nb_pos_ of (kept neighbour, position of K(i,j))
    int fill_begin;     // first of its (deg*(deg+1)/2) fill destinations in fill_dest_
  };

  // Destination of a kept-kept value in the block storage: (kind, stage, offset).
  struct Dest {
    int kind;   // 0 none, 1 diagonal block, 2 coupling block
    int stage;
    int offset;
  };
  bool KeptDest(int i, int j, Dest* d) const;  // i, j kept; false if not block tridiagonal

  bool analysed_ = false;
  int n_ = 0, offset_ = 1;
  std::vector<int> ia_, ja_;       // copies, 0-based
  std::vector<int> stage_;         // per index
  std::vector<int> kept_pos_;      // per index: position in the stage-major kept vector, -1
  std::vector<int> local_;         // per kept index: local index in its stage
  std::vector<int> diag_pos_;      // per index: position of K(i,i) in a, -1 if absent
  std::vector<Leaf> leaves_;
  std::vector<RowElim> rows_;
  std::vector<int> nb_index_, nb_pos_;
  std::vector<Dest> entry_dest_;   // per nnz: where a kept-kept entry goes
  std::vector<Dest> fill_dest_;    // per fill pair (a <= b of a row's neighbours)
  std::vector<Dest> diag_dest_;    // per kept index: its diagonal destination
  std::vector<int> coupling_row_slot_, coupling_col_slot_;  // per kept index
  // The same destinations as addresses in ldlt_'s storage (nullptr: none), built once per
  // pattern by Analyse().
  std::vector<double*> entry_ptr_, diag_ptr_, fill_ptr_;
  BlockTridiagonalLdlt ldlt_;

  // Numeric state of the last Factor().
  std::vector<double> vals_;       // copy of the factored values
  double norm_inf_ = 0.0;
  std::vector<double> pivot_;      // per eliminated index: its 1x1 pivot
  int num_neg_ = 0, num_pos_ = 0;
  mutable std::vector<double> work_, work_r_, work_x_;
};

}  // namespace landkit::solvers::kkt

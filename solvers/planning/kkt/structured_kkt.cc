#include "solvers/planning/kkt/structured_kkt.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <utility>

namespace landkit::solvers::kkt {

bool StructuredKkt::KeptDest(int i, int j, Dest* d) const {
  int si = stage_[i], sj = stage_[j];
  if (si == sj) {
    const int n = ldlt_.Size(si);
    const int li = local_[i], lj = local_[j];
    d->kind = 1;
    d->stage = si;
    d->offset = std::max(li, lj) + std::min(li, lj) * n;
    return true;
  }
  if (si < sj) {
    std::swap(i, j);
    std::swap(si, sj);
  }
  if (si != sj + 1) return false;
  // i in stage sj + 1 (a coupling row), j in stage sj (a coupling column).
  const int r = coupling_row_slot_[i], c = coupling_col_slot_[j];
  if (r < 0 || c < 0) return false;
  d->kind = 2;
  d->stage = sj;
  d->offset = r + c * static_cast<int>(ldlt_.CouplingRows(sj).size());
  return true;
}

bool StructuredKkt::Analyse(int n, const int* ia, const int* ja, int offset,
                            std::span<const int> stage, std::string* why) {
  analysed_ = false;
  auto fail = [&](const std::string& what) {
    if (why) *why = what;
    return false;
  };
  if (n <= 0 || static_cast<int>(stage.size()) != n) return fail("stage labels do not match n");
  n_ = n;
  offset_ = offset;
  const int nnz = ia[n] - offset;
  ia_.resize(n + 1);
  ja_.resize(nnz);
  for (int i = 0; i <= n; ++i) ia_[i] = ia[i] - offset;
  for (int k = 0; k < nnz; ++k) ja_[k] = ja[k] - offset;
  diag_pos_.assign(n, -1);
  std::vector<std::vector<std::pair<int, int>>> adj(n);  // (neighbour, position)
  for (int i = 0; i < n; ++i) {
    for (int k = ia_[i]; k < ia_[i + 1]; ++k) {
      const int j = ja_[k];
      if (j < i || j >= n) return fail("not an upper-triangle pattern");
      if (j == i) {
        diag_pos_[i] = k;
      } else {
        adj[i].push_back({j, k});
        adj[j].push_back({i, k});
      }
    }
  }
  // Stages: compress the labels in use to 0..S-1.
  std::map<int, int> stage_map;
  for (int i = 0; i < n; ++i) {
    if (stage[i] >= 0) stage_map[stage[i]] = 0;
  }
  if (stage_map.empty()) return fail("no kept index");
  int num_stages = 0;
  for (auto& [label, s] : stage_map) s = num_stages++;
  stage_.assign(n, -1);
  for (int i = 0; i < n; ++i) {
    if (stage[i] >= 0) stage_[i] = stage_map[stage[i]];
  }
  // Elimination plan.
  std::vector<char> gone(n, 0);
  leaves_.clear();
  rows_.clear();
  nb_index_.clear();
  nb_pos_.clear();
  for (int pass = 0; pass < 2; ++pass) {
    for (int i = 0; i < n; ++i) {
      if (stage_[i] >= 0 || gone[i]) continue;
      int count = 0, p = -1, pos = -1;
      for (const auto& [j, k] : adj[i]) {
        if (gone[j]) continue;
        ++count;
        p = j;
        pos = k;
      }
      if (count <= 1) {
        leaves_.push_back({i, count == 1 ? p : -1, diag_pos_[i], count == 1 ? pos : -1});
        gone[i] = 1;
      }
    }
  }
  std::vector<std::pair<int, int>> pairs;  // kept-kept couplings (for the coupling sets)
  for (int i = 0; i < n; ++i) {
    if (stage_[i] >= 0 || gone[i]) continue;
    RowElim r{i, diag_pos_[i], static_cast<int>(nb_index_.size()), 0, 0};
    for (const auto& [j, k] : adj[i]) {
      if (gone[j]) continue;
      if (stage_[j] < 0) return fail("an eliminated index couples to another eliminated index");
      nb_index_.push_back(j);
      nb_pos_.push_back(k);
    }
    r.end = static_cast<int>(nb_index_.size());
    for (int a = r.begin; a < r.end; ++a) {
      for (int b = a + 1; b < r.end; ++b) pairs.push_back({nb_index_[a], nb_index_[b]});
    }
    rows_.push_back(r);
    gone[i] = 1;
  }
  // Kept ordering, stage-major.
  std::vector<int> sizes(num_stages, 0);
  local_.assign(n, -1);
  for (int i = 0; i < n; ++i) {
    if (stage_[i] >= 0) local_[i] = sizes[stage_[i]]++;
  }
  std::vector<int> stage_start(num_stages + 1, 0);
  for (int s = 0; s < num_stages; ++s) stage_start[s + 1] = stage_start[s] + sizes[s];
  kept_pos_.assign(n, -1);
  for (int i = 0; i < n; ++i) {
    if (stage_[i] >= 0) kept_pos_[i] = stage_start[stage_[i]] + local_[i];
  }
  for (int i = 0; i < n; ++i) {
    if (stage_[i] < 0) continue;
    for (const auto& [j, k] : adj[i]) {
      if (j > i && stage_[j] >= 0) pairs.push_back({i, j});
    }
  }
  // Coupling sets R_s (rows in s+1) and J_s (columns in s).
  std::vector<std::set<int>> rset(num_stages), cset(num_stages);
  for (auto [i, j] : pairs) {
    int si = stage_[i], sj = stage_[j];
    if (si == sj) continue;
    if (si < sj) {
      std::swap(i, j);
      std::swap(si, sj);
    }
    if (si != sj + 1) {
      return fail("the condensed matrix is not block tridiagonal (stages " + std::to_string(sj) +
                  " and " + std::to_string(si) + " coupled)");
    }
    rset[sj].insert(local_[i]);
    cset[sj].insert(local_[j]);
  }
  std::vector<std::vector<int>> crow(num_stages), ccol(num_stages);
  coupling_row_slot_.assign(n, -1);
  coupling_col_slot_.assign(n, -1);
  std::vector<std::vector<int>> by_local(num_stages);
  for (int s = 0; s < num_stages; ++s) by_local[s].assign(sizes[s], -1);
  for (int i = 0; i < n; ++i) {
    if (stage_[i] >= 0) by_local[stage_[i]][local_[i]] = i;
  }
  for (int s = 0; s + 1 < num_stages; ++s) {
    crow[s].assign(rset[s].begin(), rset[s].end());
    ccol[s].assign(cset[s].begin(), cset[s].end());
    for (size_t a = 0; a < crow[s].size(); ++a) coupling_row_slot_[by_local[s + 1][crow[s][a]]] = a;
    for (size_t a = 0; a < ccol[s].size(); ++a) coupling_col_slot_[by_local[s][ccol[s][a]]] = a;
  }
  ldlt_.Setup(sizes, crow, ccol);
  // Destinations.
  entry_dest_.assign(nnz, Dest{0, 0, 0});
  for (int i = 0; i < n; ++i) {
    if (stage_[i] < 0) continue;
    for (int k = ia_[i]; k < ia_[i + 1]; ++k) {
      const int j = ja_[k];
      if (stage_[j] < 0) continue;
      if (!KeptDest(i, j, &entry_dest_[k])) return fail("kept entry outside the block pattern");
    }
  }
  diag_dest_.assign(n, Dest{0, 0, 0});
  for (int i = 0; i < n; ++i) {
    if (stage_[i] >= 0) KeptDest(i, i, &diag_dest_[i]);
  }
  fill_dest_.clear();
  for (RowElim& r : rows_) {
    r.fill_begin = static_cast<int>(fill_dest_.size());
    for (int a = r.begin; a < r.end; ++a) {
      for (int b = a; b < r.end; ++b) {
        Dest d{};
        if (!KeptDest(nb_index_[a], nb_index_[b], &d)) return fail("fill outside the block pattern");
        fill_dest_.push_back(d);
      }
    }
  }
  // The scatter map: one destination address per kept-kept entry, diagonal and fill term
  // (block storage does not move after Setup()).
  auto ptr = [this](const Dest& d) -> double* {
    if (d.kind == 1) return ldlt_.Diagonal(d.stage) + d.offset;
    if (d.kind == 2) return ldlt_.Coupling(d.stage) + d.offset;
    return nullptr;
  };
  entry_ptr_.assign(nnz, nullptr);
  for (int k = 0; k < nnz; ++k) entry_ptr_[k] = ptr(entry_dest_[k]);
  diag_ptr_.assign(n, nullptr);
  for (int i = 0; i < n; ++i) diag_ptr_[i] = ptr(diag_dest_[i]);
  fill_ptr_.resize(fill_dest_.size());
  for (size_t f = 0; f < fill_dest_.size(); ++f) fill_ptr_[f] = ptr(fill_dest_[f]);
  pivot_.assign(n, 0.0);
  vals_.assign(nnz, 0.0);
  work_r_.assign(n, 0.0);
  work_x_.assign(n, 0.0);
  work_.assign(2 * static_cast<size_t>(n), 0.0);
  analysed_ = true;
  return true;
}

StructuredKkt::FactorStatus StructuredKkt::Factor(const double* a, double pivot_tol) {
  const int nnz = static_cast<int>(vals_.size());
  std::copy(a, a + nnz, vals_.begin());
  // ||K||_inf of the symmetric matrix.
  std::fill(work_.begin(), work_.begin() + n_, 0.0);
  for (int i = 0; i < n_; ++i) {
    for (int k = ia_[i]; k < ia_[i + 1]; ++k) {
      const double v = std::abs(vals_[k]);
      work_[i] += v;
      if (ja_[k] != i) work_[ja_[k]] += v;
    }
  }
  norm_inf_ = *std::max_element(work_.begin(), work_.begin() + n_);

  ldlt_.Zero();
  for (int i = 0; i < n_; ++i) {
    if (stage_[i] >= 0) {
      for (int k = ia_[i]; k < ia_[i + 1]; ++k) {
        if (entry_ptr_[k] != nullptr) *entry_ptr_[k] += vals_[k];
      }
    } else {
      pivot_[i] = diag_pos_[i] >= 0 ? vals_[diag_pos_[i]] : 0.0;
    }
  }
  int neg = 0, pos = 0;
  auto count = [&](double d) {
    if (d > 0.0) ++pos; else ++neg;
  };
  for (const Leaf& l : leaves_) {
    const double d = pivot_[l.i];
    if (d == 0.0 || !std::isfinite(d)) return FactorStatus::kTinyEliminationPivot;
    count(d);
    if (l.p < 0) continue;
    const double v = vals_[l.off_pos];
    const double delta = -v * v / d;
    if (stage_[l.p] >= 0) {
      *diag_ptr_[l.p] += delta;
    } else {
      pivot_[l.p] += delta;
    }
  }
  for (const RowElim& r : rows_) {
    const double d = pivot_[r.i];
    if (d == 0.0 || !std::isfinite(d)) return FactorStatus::kTinyEliminationPivot;
    count(d);
    const double inv = 1.0 / d;
    double* const* f = fill_ptr_.data() + r.fill_begin;
    for (int a = r.begin; a < r.end; ++a) {
      const double va = vals_[nb_pos_[a]] * inv;
      for (int b = a; b < r.end; ++b) *(*f++) -= va * vals_[nb_pos_[b]];
    }
  }
  const BlockTridiagonalLdlt::Status st = ldlt_.Factor(pivot_tol);
  if (st != BlockTridiagonalLdlt::Status::kOk) return FactorStatus::kTinyBlockPivot;
  num_neg_ = neg + ldlt_.NumNegative();
  num_pos_ = pos + ldlt_.NumPositive();
  return FactorStatus::kOk;
}

void StructuredKkt::SolveOnce(const double* b, double* x) const {
  double* r = work_r_.data();
  double* xk = work_x_.data();
  std::copy(b, b + n_, r);
  for (const Leaf& l : leaves_) {
    if (l.p >= 0) r[l.p] -= vals_[l.off_pos] * r[l.i] / pivot_[l.i];
  }
  for (const RowElim& e : rows_) {
    const double ri = r[e.i] / pivot_[e.i];
    for (int a = e.begin; a < e.end; ++a) r[nb_index_[a]] -= vals_[nb_pos_[a]] * ri;
  }
  for (int i = 0; i < n_; ++i) {
    if (kept_pos_[i] >= 0) xk[kept_pos_[i]] = r[i];
  }
  ldlt_.Solve(xk);
  for (int i = 0; i < n_; ++i) {
    if (kept_pos_[i] >= 0) x[i] = xk[kept_pos_[i]];
  }
  for (auto it = rows_.rbegin(); it != rows_.rend(); ++it) {
    double v = r[it->i];
    for (int a = it->begin; a < it->end; ++a) v -= vals_[nb_pos_[a]] * x[nb_index_[a]];
    x[it->i] = v / pivot_[it->i];
  }
  for (auto it = leaves_.rbegin(); it != leaves_.rend(); ++it) {
    double v = r[it->i];
    if (it->p >= 0) v -= vals_[it->off_pos] * x[it->p];
    x[it->i] = v / pivot_[it->i];
  }
}

void StructuredKkt::Multiply(const double* x, double* y) const {
  std::fill(y, y + n_, 0.0);
  for (int i = 0; i < n_; ++i) {
    double yi = 0.0;
    const double xi = x[i];
    for (int k = ia_[i]; k < ia_[i + 1]; ++k) {
      const int j = ja_[k];
      yi += vals_[k] * x[j];
      if (j != i) y[j] += vals_[k] * xi;
    }
    y[i] += yi;
  }
}

RefineResult StructuredKkt::Solve(const double* b, double* x, int max_steps, double tol) const {
  RefineResult out;
  std::vector<double>& rhs = work_;  // [0, n): copy of b, [n, 2n): residual / correction
  double* b0 = rhs.data();
  double* res = rhs.data() + n_;
  std::copy(b, b + n_, b0);
  double b_norm = 0.0;
  for (int i = 0; i < n_; ++i) b_norm = std::max(b_norm, std::abs(b0[i]));
  SolveOnce(b0, x);
  for (;;) {
    Multiply(x, res);
    double r_norm = 0.0, x_norm = 0.0;
    for (int i = 0; i < n_; ++i) {
      res[i] = b0[i] - res[i];
      r_norm = std::max(r_norm, std::abs(res[i]));
      x_norm = std::max(x_norm, std::abs(x[i]));
    }
    const double denom = norm_inf_ * x_norm + b_norm;
    out.backward_error = denom > 0.0 ? r_norm / denom : 0.0;
    if (!std::isfinite(out.backward_error)) {
      out.backward_error = std::numeric_limits<double>::infinity();
      return out;
    }
    if (out.backward_error <= tol || out.steps >= max_steps) return out;
    SolveOnce(res, res);
    for (int i = 0; i < n_; ++i) x[i] += res[i];
    ++out.steps;
  }
}

}  // namespace landkit::solvers::kkt

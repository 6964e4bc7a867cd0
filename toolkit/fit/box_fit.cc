#include "toolkit/fit/box_fit.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <stdexcept>

#include <ceres/ceres.h>

#include "toolkit/common/error.h"
#include "toolkit/common/solve_status.h"

namespace landkit::fit {
namespace {

using common::ConfigError;

// Splits one CSV line (RFC 4180 quoting, no embedded line breaks).
std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (quoted) {
      if (ch == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cell.push_back('"');
        ++i;
      } else if (ch == '"') {
        quoted = false;
      } else {
        cell.push_back(ch);
      }
    } else if (ch == '"') {
      quoted = true;
    } else if (ch == ',') {
      cells.push_back(cell);
      cell.clear();
    } else if (ch != '\r') {
      cell.push_back(ch);
    }
  }
  cells.push_back(cell);
  return cells;
}

double ParseNumber(const std::string& text) {
  if (text.empty()) return std::nan("");
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0') return std::nan("");
  return v;
}

// Residual of fit (1): slope * velocity_angle + offset - foot_angle.
struct FootAngleResidual {
  double velocity_angle, foot_angle;
  template <typename T>
  bool operator()(const T* slope, const T* offset, T* r) const {
    r[0] = slope[0] * velocity_angle + offset[0] - foot_angle;
    return true;
  }
};

// Residual of fit (2): base + b_max * min(|v|, v_max) / v_max - reach.
struct WideningResidual {
  double speed, reach;
  template <typename T>
  bool operator()(const T* base, const T* b_max, const T* v_max, T* r) const {
    const T s = T(speed) < v_max[0] ? T(speed) : v_max[0];
    r[0] = base[0] + b_max[0] * s / v_max[0] - reach;
    return true;
  }
};

ceres::LossFunction* MakeLoss(LossKind kind, double scale) {
  switch (kind) {
    case LossKind::kNone: return nullptr;
    case LossKind::kHuber: return new ceres::HuberLoss(scale);
    case LossKind::kCauchy: return new ceres::CauchyLoss(scale);
  }
  return nullptr;
}

double Median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(mid), v.end());
  double m = v[mid];
  if (v.size() % 2 == 0) {
    m = 0.5 * (m + *std::max_element(v.begin(), v.begin() + static_cast<long>(mid)));
  }
  return m;
}

// 1.4826 x the median absolute deviation: sigma for Gaussian noise, insensitive to outliers.
double RobustSigma(const std::vector<double>& r) {
  const double med = Median(r);
  std::vector<double> abs_r(r.size());
  for (size_t i = 0; i < r.size(); ++i) abs_r[i] = std::abs(r[i] - med);
  return 1.4826 * Median(abs_r);
}

// Parameter blocks of one problem: name, value, bounds, fixed.
struct Block {
  std::string name;
  double value;
  double lower, upper;
  bool fixed;
};

// Solves the problem, fills residuals, RMS, sigma_hat and standard errors. `blocks` values are
// updated in place (Ceres writes into them).
void SolveAndFinish(ceres::Problem& problem, std::vector<Block>& blocks, LossKind loss,
                    const std::function<double(size_t)>& raw_residual, size_t n,
                    FitResult& result) {
  for (Block& b : blocks) {
    problem.SetParameterLowerBound(&b.value, 0, b.lower);
    problem.SetParameterUpperBound(&b.value, 0, b.upper);
    if (b.fixed) problem.SetParameterBlockConstant(&b.value);
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 200;
  options.function_tolerance = 1e-12;
  options.gradient_tolerance = 1e-12;
  options.parameter_tolerance = 1e-12;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  result.converged = summary.IsSolutionUsable();
  result.solver_message = summary.message;

  result.residuals.resize(n);
  double ss = 0.0;
  for (size_t i = 0; i < n; ++i) {
    result.residuals[i] = raw_residual(i);
    ss += result.residuals[i] * result.residuals[i];
  }
  result.num_free = static_cast<int>(
      std::count_if(blocks.begin(), blocks.end(), [](const Block& b) { return !b.fixed; }));
  result.rms = std::sqrt(ss / static_cast<double>(n));
  const double dof = static_cast<double>(n) - result.num_free;
  if (loss == LossKind::kNone) {
    result.sigma_hat = std::sqrt(ss / dof);
  } else {
    // Small-sample correction n / (n - p) as for the plain estimate.
    result.sigma_hat = RobustSigma(result.residuals) * std::sqrt(static_cast<double>(n) / dof);
  }

  std::vector<const double*> free_blocks;
  for (const Block& b : blocks)
    if (!b.fixed) free_blocks.push_back(&b.value);
  ceres::Covariance::Options cov_options;
  cov_options.algorithm_type = ceres::DENSE_SVD;
  cov_options.null_space_rank = 0;  // rank deficiency is an error, not a pseudo-inverse
  ceres::Covariance covariance(cov_options);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (const double* p : free_blocks) pairs.emplace_back(p, p);
  if (!covariance.Compute(pairs, &problem)) {
    throw ConfigError(result.problem + ": the parameters are not identifiable from the data "
                      "(rank-deficient Jacobian; e.g. a single velocity)");
  }
  // With a robust loss, Ceres' covariance uses the loss-weighted Jacobian; its unit-variance
  // assumption is corrected by sigma_hat^2 either way.
  const double s2 = result.sigma_hat * result.sigma_hat;
  for (const Block& b : blocks) {
    FitParam p;
    p.name = b.name;
    p.value = b.value;
    p.lower = b.lower;
    p.upper = b.upper;
    p.fixed = b.fixed;
    if (!b.fixed) {
      double c = 0.0;
      covariance.GetCovarianceBlock(&b.value, &b.value, &c);
      p.std_error = std::sqrt(std::max(0.0, c * s2));
      const double tol = 1e-9 * std::max(1.0, std::abs(b.value));
      p.at_bound = std::abs(b.value - b.lower) < tol || std::abs(b.value - b.upper) < tol;
    }
    result.params.push_back(p);
  }
}

// The loss scale: given, or the textbook tuning (1.345 sigma for Huber, 2.385 sigma for Cauchy:
// 95 % efficiency under Gaussian noise) with sigma the MAD scale of a preliminary plain fit, so
// the default adapts to the data's units and noise. The floor avoids a zero scale on exact data.
template <typename FitFn>
double LossScale(const FitOptions& options, const FitFn& plain_fit) {
  if (options.loss == LossKind::kNone) return 1.0;
  if (options.loss_scale > 0.0) return options.loss_scale;
  FitOptions plain = options;
  plain.loss = LossKind::kNone;
  const double sigma = std::max(RobustSigma(plain_fit(plain).residuals), 1e-9);
  return (options.loss == LossKind::kHuber ? 1.345 : 2.385) * sigma;
}

int CountDistinct(const std::vector<double>& v, double tol) {
  std::vector<double> s = v;
  std::sort(s.begin(), s.end());
  int count = 0;
  for (size_t i = 0; i < s.size(); ++i)
    if (i == 0 || s[i] - s[i - 1] > tol) ++count;
  return count;
}

}  // namespace

LossKind ParseLoss(const std::string& name) { return common::ParseEnum(kLossNames, name, "--loss"); }

const char* LossName(LossKind loss) { return common::EnumName(kLossNames, loss); }

const std::vector<std::string>& RequiredFootTableColumns() {
  static const std::vector<std::string> kRequired = {
      "v_x", "v_y", "v_z", "velocity_angle_x", "leg", "p_rel_x", "p_rel_y", "p_rel_z",
      "foot_angle_x", "status"};
  return kRequired;
}

const std::vector<std::string>& FootTableColumns() {
  static const std::vector<std::string> kAll = {
      "condition_id", "sweep", "roll", "pitch", "yaw", "v_x", "v_y", "v_z",
      "velocity_angle_x", "velocity_angle_y", "leg", "p_rel_x", "p_rel_y", "p_rel_z",
      "foot_angle_x", "foot_angle_y", "touchdown_knot", "touchdown_t", "status"};
  return kAll;
}

FootTable ReadFootTable(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream in(path);
  if (!in) throw ConfigError(file, "", "cannot open the foot table");
  std::string line;
  if (!std::getline(in, line) || line.find_first_not_of(" \t\r") == std::string::npos)
    throw ConfigError(file, "", "empty file (expected a header row, see toolkit/fit/box_fit.h)");
  const std::vector<std::string> header = SplitCsvLine(line);
  std::map<std::string, size_t> col;
  for (size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
  for (const std::string& name : RequiredFootTableColumns())
    if (!col.count(name)) throw ConfigError(file, name, "missing required column");
  auto opt_col = [&](const std::string& name) -> long {
    auto it = col.find(name);
    return it == col.end() ? -1 : static_cast<long>(it->second);
  };
  const long c_id = opt_col("condition_id"), c_sweep = opt_col("sweep"), c_roll = opt_col("roll"),
             c_pitch = opt_col("pitch"), c_yaw = opt_col("yaw");

  FootTable table;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    ++table.rows_read;
    const std::vector<std::string> cells = SplitCsvLine(line);
    if (cells.size() != header.size())
      throw ConfigError(file, "row " + std::to_string(table.rows_read + 1),
                        "has " + std::to_string(cells.size()) + " cells, header has " +
                            std::to_string(header.size()));
    auto num = [&](const std::string& name) { return ParseNumber(cells[col.at(name)]); };
    // A solve status (converged, acceptable, ...) or another source's own word for an unusable
    // row (foot-sweep's no_touchdown, log foot-angles' estimate_frozen): nullopt, skipped.
    const std::optional<common::SolveStatus> status =
        common::FindEnum(common::kSolveStatusNames, cells[col.at("status")], "status");
    FootSample s;
    s.v_x = num("v_x");
    s.v_y = num("v_y");
    s.v_z = num("v_z");
    s.velocity_angle_x = num("velocity_angle_x");
    const double leg = num("leg");
    s.p_rel_x = num("p_rel_x");
    s.p_rel_y = num("p_rel_y");
    s.p_rel_z = num("p_rel_z");
    s.foot_angle_x = num("foot_angle_x");
    const bool finite = std::isfinite(s.v_x) && std::isfinite(s.v_y) && std::isfinite(s.v_z) &&
                        std::isfinite(s.velocity_angle_x) && std::isfinite(s.p_rel_x) &&
                        std::isfinite(s.p_rel_y) && std::isfinite(s.p_rel_z) &&
                        std::isfinite(s.foot_angle_x);
    if (!std::isfinite(leg) || leg != std::round(leg) || leg < 0 || leg > 3)
      throw ConfigError(file, "leg", "row " + std::to_string(table.rows_read + 1) +
                                         ": expected an integer 0..3 (FR, FL, HR, HL)");
    s.leg = static_cast<int>(leg);
    if (c_id >= 0) {
      const double id = ParseNumber(cells[static_cast<size_t>(c_id)]);
      s.condition_id = std::isfinite(id) ? static_cast<int>(id) : -1;
    }
    if (c_sweep >= 0) s.sweep = cells[static_cast<size_t>(c_sweep)];
    if (c_roll >= 0) s.roll = ParseNumber(cells[static_cast<size_t>(c_roll)]);
    if (c_pitch >= 0) s.pitch = ParseNumber(cells[static_cast<size_t>(c_pitch)]);
    if (c_yaw >= 0) s.yaw = ParseNumber(cells[static_cast<size_t>(c_yaw)]);
    if (!finite || !status || !common::SolveSucceeded(*status)) {
      ++table.rows_skipped;
      continue;
    }
    table.rows.push_back(s);
  }
  if (table.rows_read == 0) throw ConfigError(file, "", "no data rows");
  if (table.rows.empty())
    throw ConfigError(file, "", "no usable row (" + std::to_string(table.rows_read) +
                                    " rows, all with non-finite values or an unsuccessful status)");
  return table;
}

void FitOptions::Validate() const {
  if (!(loss_scale >= 0.0) || !std::isfinite(loss_scale))
    throw ConfigError("--loss-scale", std::to_string(loss_scale), "must be finite and >= 0");
  if (!(v_max > 0.0) || !std::isfinite(v_max))
    throw ConfigError("--v-max", std::to_string(v_max), "must be finite and > 0");
}

const FitParam& FitResult::Param(const std::string& name) const {
  for (const FitParam& p : params)
    if (p.name == name) return p;
  throw common::InternalError("FitResult::Param", "no parameter " + name);
}

BootstrapResult BootstrapFit(const std::vector<FootSample>& rows,
                             const std::function<FitResult(const std::vector<FootSample>&)>& fit,
                             int replicates, std::uint64_t seed) {
  if (replicates < 2) throw ConfigError("--bootstrap", std::to_string(replicates), "must be >= 2");
  const FitResult full = fit(rows);
  std::map<int, std::vector<size_t>> by_id;
  std::vector<std::vector<size_t>> clusters;
  for (size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].condition_id >= 0) by_id[rows[i].condition_id].push_back(i);
    else clusters.push_back({i});
  }
  for (auto& [id, members] : by_id) clusters.push_back(std::move(members));
  BootstrapResult out;
  out.clusters = static_cast<int>(clusters.size());
  const size_t np = full.params.size();
  std::vector<std::vector<double>> values(np);  // per parameter, per replicate
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<size_t> pick(0, clusters.size() - 1);
  std::vector<FootSample> sample;
  for (int b = 0; b < replicates; ++b) {
    sample.clear();
    for (size_t c = 0; c < clusters.size(); ++c)
      for (size_t i : clusters[pick(rng)]) sample.push_back(rows[i]);
    FitResult r;
    try {
      r = fit(sample);
    } catch (const ConfigError&) {
      continue;  // degenerate resample (e.g. one velocity only)
    }
    ++out.replicates;
    for (size_t k = 0; k < np; ++k) values[k].push_back(r.params[k].value);
  }
  out.std_error.assign(np, 0.0);
  if (out.replicates >= 2) {
    for (size_t k = 0; k < np; ++k) {
      if (full.params[k].fixed) continue;
      double mean = 0.0, ss = 0.0;
      for (double v : values[k]) mean += v;
      mean /= static_cast<double>(values[k].size());
      for (double v : values[k]) ss += (v - mean) * (v - mean);
      out.std_error[k] = std::sqrt(ss / static_cast<double>(values[k].size() - 1));
    }
  }
  return out;
}

double WideningModel(double base, double b_max, double v_max, double v) {
  return base + b_max * std::min(std::abs(v), v_max) / v_max;
}

double FootReach(const FootSample& s, char axis) {
  if (axis == 'x') return std::abs(s.p_rel_x);
  const double side = (s.leg == 0 || s.leg == 2) ? -1.0 : 1.0;
  return side * s.p_rel_y;
}

FitResult FitFootAngle(const std::vector<FootSample>& rows, const FitOptions& options) {
  options.Validate();
  FitResult result;
  result.problem = "foot_angle";
  std::vector<Block> blocks = {{"slope_front", 1.0, -10.0, 10.0, false},
                               {"offset_front", 0.0, -1.5, 1.5, false},
                               {"slope_hind", 1.0, -10.0, 10.0, false},
                               {"offset_hind", 0.0, -1.5, 1.5, false}};
  std::vector<double> angles[2];
  for (size_t i = 0; i < rows.size(); ++i) {
    const int pair = rows[i].leg < 2 ? 0 : 1;
    angles[pair].push_back(rows[i].velocity_angle_x);
    result.sample_index.push_back(static_cast<int>(i));
  }
  for (int pair = 0; pair < 2; ++pair) {
    if (CountDistinct(angles[pair], 1e-9) < 2)
      throw ConfigError(std::string("foot_angle: ") + (pair == 0 ? "front" : "hind") +
                        " legs: need at least 2 distinct velocity angles, got " +
                        std::to_string(CountDistinct(angles[pair], 1e-9)));
  }
  const double scale = LossScale(options, [&](const FitOptions& o) { return FitFootAngle(rows, o); });
  ceres::Problem problem;
  // Blocks must not move after their addresses are given to Ceres.
  blocks.shrink_to_fit();
  for (const FootSample& s : rows) {
    const int pair = s.leg < 2 ? 0 : 1;
    auto* cost = new ceres::AutoDiffCostFunction<FootAngleResidual, 1, 1, 1>(
        new FootAngleResidual{s.velocity_angle_x, s.foot_angle_x});
    problem.AddResidualBlock(cost, MakeLoss(options.loss, scale), &blocks[2 * pair].value,
                             &blocks[2 * pair + 1].value);
  }
  SolveAndFinish(
      problem, blocks, options.loss,
      [&](size_t i) {
        const FootSample& s = rows[i];
        const int pair = s.leg < 2 ? 0 : 1;
        return blocks[2 * pair].value * s.velocity_angle_x + blocks[2 * pair + 1].value -
               s.foot_angle_x;
      },
      rows.size(), result);
  return result;
}

FitResult FitBoxWidening(const std::vector<FootSample>& rows, char axis,
                         const FitOptions& options) {
  options.Validate();
  if (axis != 'x' && axis != 'y') throw common::InternalError("FitBoxWidening", "axis must be 'x' or 'y'");
  FitResult result;
  result.problem = axis == 'x' ? "box_x" : "box_y";
  std::vector<double> speeds;
  for (size_t i = 0; i < rows.size(); ++i) {
    speeds.push_back(std::abs(axis == 'x' ? rows[i].v_x : rows[i].v_y));
    result.sample_index.push_back(static_cast<int>(i));
  }
  const int distinct = CountDistinct(speeds, 1e-9);
  if (distinct < 2)
    throw ConfigError(result.problem + ": need at least 2 distinct |v_" + std::string(1, axis) +
                      "| values, got " + std::to_string(distinct));
  const int free = options.fit_v_max ? 3 : 2;
  if (static_cast<int>(rows.size()) <= free)
    throw ConfigError(result.problem + ": need more rows than the " + std::to_string(free) +
                      " free parameters");
  std::vector<Block> blocks = {{"base", 0.1, -1.0, 1.0, false},
                               {"b_max", 0.1, 0.0, 1.0, false},
                               {"v_max", options.v_max, 0.1, 10.0, !options.fit_v_max}};
  const double scale =
      LossScale(options, [&](const FitOptions& o) { return FitBoxWidening(rows, axis, o); });
  ceres::Problem problem;
  for (size_t i = 0; i < rows.size(); ++i) {
    auto* cost = new ceres::AutoDiffCostFunction<WideningResidual, 1, 1, 1, 1>(
        new WideningResidual{speeds[i], FootReach(rows[i], axis)});
    problem.AddResidualBlock(cost, MakeLoss(options.loss, scale), &blocks[0].value,
                             &blocks[1].value, &blocks[2].value);
  }
  SolveAndFinish(
      problem, blocks, options.loss,
      [&](size_t i) {
        return WideningModel(blocks[0].value, blocks[1].value, blocks[2].value, speeds[i]) -
               FootReach(rows[i], axis);
      },
      rows.size(), result);
  return result;
}

}  // namespace landkit::fit

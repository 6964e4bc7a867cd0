// Calibration of the velocity-dependent kinematic-box heuristic (solvers/planning/landing_nlp.h) from
// touchdown foot placements, with Ceres (whose headers stay in box_fit.cc).
//
// Input: a tidy foot table, one row per (condition, leg), as written by `landkit foot-sweep` and
// writable by any other source (hardware logs, other optimizers). Columns (header names; order
// free; extra columns ignored):
//   condition_id      integer id of the falling condition                       (optional)
//   sweep             text label of the sweep the condition belongs to          (optional)
//   roll, pitch, yaw  initial attitude, ZYX Euler, rad                          (optional)
//   v_x, v_y, v_z     initial COM velocity in the body frame, m/s               (required)
//   velocity_angle_x  atan(v_x / v_z), rad                                      (required)
//   velocity_angle_y  atan(v_y / v_z), rad                                      (optional)
//   leg               leg index 0..3 in the order FR, FL, HR, HL                (required)
//   p_rel_x, p_rel_y, p_rel_z  touchdown foot minus its hip, m (the frame of the box: the
//                     NLP's world-frame p_rel at the touchdown knot)            (required)
//   foot_angle_x      atan(p_rel_x / p_rel_z), rad                              (required)
//   foot_angle_y      atan(p_rel_y / p_rel_z), rad                              (optional)
//   touchdown_knot    first knot with contact force (integer)                   (optional)
//   touchdown_t       its time, s                                               (optional)
//   status            solve status (toolkit/common/solve_status.h); a row is used only
//                     when it is `converged` or `acceptable`: other statuses and other
//                     text (foot-sweep's no_touchdown) skip the row             (required)
// Rows with a non-finite required number are skipped too. ReadFootTable throws
// common::ConfigError naming the file (and column) for: missing file, empty file, missing
// required column, no usable row.
//
// Fits (each a small Ceres problem, dense, solved to tolerance 1e-12):
//  (1) FitFootAngle: foot_angle_x = slope_pair * velocity_angle_x + offset_pair, one
//      (slope, offset) per leg pair (front = FR, FL; hind = HR, HL).
//  (2) FitBoxWidening per axis: the foot's reach along the axis,
//        x: |p_rel_x|,   y: side * p_rel_y (outboard positive; side -1 right, +1 left legs),
//      modelled as  reach = base + b_max * min(|v|, v_max) / v_max  with v = v_x or v_y.
//      v_max is fixed (default: the hand-tuned 2 m/s) unless fit_v_max is set: data with
//      |v| < v_max only identify b_max / v_max, so freeing v_max needs data beyond the kink.
// Every fit: selectable robust loss (none, Huber, Cauchy with a scale in residual units, by
// default tuned from the data: FitOptions::loss_scale), box
// bounds on every parameter, standard errors from ceres::Covariance (DENSE_SVD) scaled by
// sigma_hat^2 (Ceres assumes unit-variance residuals). sigma_hat^2 = sum r^2 / (n - p) for the
// plain loss; for a robust loss the outlier-resistant (1.4826 MAD)^2, so gross outliers do not
// inflate the standard errors. Degenerate data (fewer than 2 distinct velocities in a group,
// fewer rows than parameters, unidentifiable parameters) throw common::ConfigError.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "toolkit/common/enum_names.h"

namespace landkit::fit {

enum class LossKind { kNone, kHuber, kCauchy };
inline constexpr common::EnumSpelling<LossKind> kLossNames[] = {
    {LossKind::kNone, "none"}, {LossKind::kHuber, "huber"}, {LossKind::kCauchy, "cauchy"}};
// "none" | "huber" | "cauchy"; throws common::ConfigError("--loss: ...") otherwise.
LossKind ParseLoss(const std::string& name);
const char* LossName(LossKind loss);

// One usable row of a foot table.
struct FootSample {
  int condition_id = -1;
  std::string sweep;
  double roll = 0.0, pitch = 0.0, yaw = 0.0;  // rad
  double v_x = 0.0, v_y = 0.0, v_z = 0.0;     // body frame, m/s
  double velocity_angle_x = 0.0;              // rad
  int leg = 0;                                // 0..3 FR FL HR HL
  double p_rel_x = 0.0, p_rel_y = 0.0, p_rel_z = 0.0;  // m
  double foot_angle_x = 0.0;                  // rad
};

struct FootTable {
  std::vector<FootSample> rows;   // usable rows, file order
  int rows_read = 0;              // data rows in the file
  int rows_skipped = 0;           // bad status or non-finite required values
};

// The column names (required first) in the order foot-sweep writes them.
const std::vector<std::string>& FootTableColumns();
const std::vector<std::string>& RequiredFootTableColumns();

// Reads a foot table (format above). Throws common::ConfigError.
FootTable ReadFootTable(const std::filesystem::path& path);

struct FitOptions {
  LossKind loss = LossKind::kHuber;
  double loss_scale = 0.0;      // residual units; 0: 1.345 (Huber) / 2.385 (Cauchy) x the MAD
                                // sigma of a preliminary plain fit
  double v_max = 2.0;           // m/s, fixed kink of the widening (or the initial value)
  bool fit_v_max = false;
  void Validate() const;        // throws common::ConfigError
};

struct FitParam {
  std::string name;
  double value = 0.0;
  double std_error = 0.0;       // sqrt of the scaled covariance diagonal; 0 if held fixed
  double lower = 0.0, upper = 0.0;
  bool fixed = false;
  bool at_bound = false;        // the estimate sits on a bound (its std_error is then a guess)
};

struct FitResult {
  std::string problem;          // "foot_angle", "box_x", "box_y"
  std::vector<FitParam> params;
  std::vector<double> residuals;  // model - observation, one per used sample, sample order
  std::vector<int> sample_index;  // index into FootTable::rows of each residual
  int num_free = 0;
  double rms = 0.0;              // of the raw residuals
  double sigma_hat = 0.0;        // the scale used for the standard errors
  bool converged = false;
  std::string solver_message;
  const FitParam& Param(const std::string& name) const;  // throws common::InternalError
};

// Fit (1). Params: slope_front, offset_front, slope_hind, offset_hind (rad/rad, rad).
FitResult FitFootAngle(const std::vector<FootSample>& rows, const FitOptions& options);
// Fit (2) for axis 'x' or 'y'. Params: base (m), b_max (m), v_max (m/s, fixed unless asked).
FitResult FitBoxWidening(const std::vector<FootSample>& rows, char axis,
                         const FitOptions& options);

// Condition-level (cluster) bootstrap of a fit: draws whole conditions with replacement (all
// rows of one condition_id together; rows with condition_id < 0 are their own cluster), refits
// with `fit` and returns the standard deviation of each parameter over the replicates, in the
// order of the full fit's params (0 for fixed ones). The covariance standard errors assume
// independent residuals; the legs of one condition are not independent and the models are
// only approximate, so this is the more honest figure for foot tables. Replicates whose fit
// throws (a degenerate resample) are skipped and not counted. Deterministic for a seed.
struct BootstrapResult {
  std::vector<double> std_error;
  int replicates = 0;   // successful replicates
  int clusters = 0;     // conditions resampled
};
BootstrapResult BootstrapFit(const std::vector<FootSample>& rows,
                             const std::function<FitResult(const std::vector<FootSample>&)>& fit,
                             int replicates, std::uint64_t seed);

// Model values, for plots and synthetic data.
double WideningModel(double base, double b_max, double v_max, double v);
// Foot reach along the axis as fitted by FitBoxWidening ('x' or 'y').
double FootReach(const FootSample& s, char axis);

}  // namespace landkit::fit

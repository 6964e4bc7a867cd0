// The training data of a learned warm start: n samples of (input z, output y) with their
// condition ids, per-column normalization statistics and an opaque JSON description (the plan
// vector metadata of the grid and formulation plus how the data was generated). No dependency
// on solvers/: to this library the metadata is just a JSON object; the caller checks it
// (solvers::CheckPlanVectorMeta). `landkit dataset` writes these files, the training reads them.
//
// File format (".lkds", version 1). Every integer and float is little-endian.
//   offset 0   8 bytes   magic "LKDSET\x01\x00"  (kWarmStartDatasetMagic)
//   offset 8   uint32    format version (kWarmStartDatasetVersion = 1)
//   offset 12  uint64    L, the length of the JSON header in bytes
//   offset 20  L bytes   JSON header (UTF-8, no terminator):
//                        {"meta": {...}, "n": n, "n_in": n_in, "n_out": n_out}
//   then, with no padding:
//     int64   ids[n]
//     float64 inputs[n * n_in]          row-major: sample 0's n_in values, then sample 1's, ...
//     float64 outputs[n * n_out]        row-major
//     float64 input_mean[n_in], input_std[n_in], output_mean[n_out], output_std[n_out]
// The file ends exactly there: its length is 20 + L + 8 (n + n n_in + n n_out + 2 n_in +
// 2 n_out). ReadWarmStartDataset throws common::ConfigError naming the file for a bad magic or
// version, a malformed header, a length that does not match (truncated or extra bytes), a
// non-finite value or a standard deviation that is not positive. When meta has "num_inputs" /
// "num_outputs" (a plan-vector meta does), they must equal n_in / n_out (the writer checks
// the same).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace landkit::learn {

inline constexpr char kWarmStartDatasetMagic[8] = {'L', 'K', 'D', 'S', 'E', 'T', '\x01', '\0'};
inline constexpr std::uint32_t kWarmStartDatasetVersion = 1;
// A standard deviation below this is replaced by 1 (a constant column, e.g. the heading-frame
// yaw of z, is then only centred).
inline constexpr double kStdFloor = 1e-12;

struct WarmStartDataset {
  nlohmann::json meta;                 // PlanVectorMeta + generation info (seed, ranges, start, options file)
  Eigen::MatrixXd inputs;              // n x 9, row = sample
  Eigen::MatrixXd outputs;             // n x n_out
  std::vector<int64_t> ids;            // condition index in the seeded sample (for split by condition)
  Eigen::VectorXd input_mean, input_std, output_mean, output_std;  // over all samples, std floored to 1 where < 1e-12
};

// Reads a dataset file (format above). Throws common::ConfigError (truncated, bad magic, sizes).
WarmStartDataset ReadWarmStartDataset(const std::string& path);
// Writes it atomically (to "<path>.tmp", then renamed over `path`). The dataset must be
// consistent (meta an object, ids.size() == inputs.rows() == outputs.rows(), statistics of
// the columns' sizes, every value finite, stds positive): common::InternalError otherwise. An
// I/O failure is a common::ConfigError naming the file.
void WriteWarmStartDataset(const std::string& path, const WarmStartDataset&);

// Sets the four statistic vectors from inputs and outputs: the column mean and the population
// standard deviation (divided by n), a std < kStdFloor replaced by 1. With n = 0: means 0,
// stds 1.
void ComputeStatistics(WarmStartDataset& data);

// Per-column mean and floored population std of the rows of `m` (as ComputeStatistics).
void ColumnStatistics(const Eigen::MatrixXd& m, Eigen::VectorXd& mean, Eigen::VectorXd& std);

}  // namespace landkit::learn

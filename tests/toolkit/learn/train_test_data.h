// A small synthetic warm-start dataset for the training tests: z like a falling condition
// (9 entries, the yaw entry 0), y a smooth function of z with the layout of a plan vector of
// N = 2 knots (60 entries: x 24, c 12, f 12, q 12), one or two samples per condition id.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

#include "toolkit/learn/dataset.h"

namespace landkit::testing {

inline learn::WarmStartDataset MakeSyntheticDataset(int conditions, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n_out = 60;
  std::vector<std::vector<double>> zs;
  std::vector<std::int64_t> ids;
  for (int c = 0; c < conditions; ++c) {
    const int copies = c % 5 == 0 ? 2 : 1;  // a few conditions with two samples
    std::vector<double> z(9);
    for (int i = 0; i < 9; ++i) z[static_cast<std::size_t>(i)] = u(rng);
    z[2] = 0.0;  // heading frame: yaw 0
    z[8] = -3.0 + 1.5 * z[8];  // a falling v_z
    for (int k = 0; k < copies; ++k) {
      zs.push_back(z);
      ids.push_back(1000 + c);
    }
  }
  learn::WarmStartDataset d;
  d.meta = {{"format", "landkit-plan-vector"}, {"num_knots", 2}, {"num_inputs", 9}, {"num_outputs", n_out}};
  d.inputs.resize(static_cast<Eigen::Index>(zs.size()), 9);
  d.outputs.resize(static_cast<Eigen::Index>(zs.size()), n_out);
  d.ids = ids;
  for (std::size_t r = 0; r < zs.size(); ++r) {
    const std::vector<double>& z = zs[r];
    for (int i = 0; i < 9; ++i) d.inputs(static_cast<Eigen::Index>(r), i) = z[static_cast<std::size_t>(i)];
    for (int j = 0; j < n_out; ++j) {
      const double a = 0.3 * (j % 7) - 1.0, b = 0.1 * (j % 5);
      d.outputs(static_cast<Eigen::Index>(r), j) =
          (j + 1) * 0.05 * std::sin(z[0] + a * z[1] + b * z[3]) + 0.2 * z[4] * z[5] +
          0.1 * z[8] * (j % 3) + 0.05 * z[6] - 0.03 * z[7] * z[7];
    }
  }
  learn::ComputeStatistics(d);
  return d;
}

}  // namespace landkit::testing

// The seeded samples of falling conditions the solve analyses share: the paper's Table 1 ranges,
// the wider "beyond" ranges, and the one sampler (bench-solve, euler-error, box-validate and
// dataset draw their conditions with it).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "solvers/planning/landing_nlp.h"

namespace landkit::analyses {

// Condition ranges of one sample (uniform, independent per component).
struct ConditionRanges {
  Eigen::Vector3d rpy_max;      // |roll|, |pitch|, |yaw| <= these, rad
  double omega_max = 1.0;       // |omega_i| <=, rad/s
  double v_xy_max = 1.5;        // |v_x|, |v_y| <=, m/s
  double v_z_min = -6.0, v_z_max = -2.0;
};
// Table 1: roll +-pi/4, pitch +-pi/3, yaw +-pi/2, omega +-1 rad/s, v_x,y +-1.5 m/s,
// v_z in [-6, -2] m/s.
ConditionRanges Table1Ranges();
// Beyond Table 1: v_z in [-8, -0.5], |pitch| <= 1.3, |roll| <= 1.0, the rest as Table 1.
ConditionRanges BeyondRanges();
// n conditions drawn with a std::mt19937_64 seeded by `seed` (deterministic; condition i
// takes the 9 draws after condition i - 1's, so a smaller n gives a prefix of a larger one).
std::vector<solvers::FallCondition> SampleConditions(const ConditionRanges& ranges, int n,
                                                     std::uint64_t seed);
// {"rpy_max": [3], "omega_max", "v_xy_max", "v_z": [min, max]} for manifests and metadata.
nlohmann::json ConditionRangesToJson(const ConditionRanges& ranges);

}  // namespace landkit::analyses

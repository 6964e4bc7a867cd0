// The shared seeded sampler of falling conditions (condition_sample.h).
#include "analyses/condition_sample.h"

#include <cmath>
#include <random>

namespace landkit::analyses {

ConditionRanges Table1Ranges() {
  ConditionRanges r;
  r.rpy_max = Eigen::Vector3d(M_PI / 4, M_PI / 3, M_PI / 2);
  return r;
}

ConditionRanges BeyondRanges() {
  ConditionRanges r = Table1Ranges();
  r.rpy_max.x() = 1.0;
  r.rpy_max.y() = 1.3;
  r.v_z_min = -8.0;
  r.v_z_max = -0.5;
  return r;
}

std::vector<solvers::FallCondition> SampleConditions(const ConditionRanges& ranges, int n,
                                                     std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), uz(ranges.v_z_min, ranges.v_z_max);
  std::vector<solvers::FallCondition> out(n);
  for (solvers::FallCondition& c : out) {
    for (int i = 0; i < 3; ++i) c.rpy(i) = ranges.rpy_max(i) * u(rng);
    for (int i = 0; i < 3; ++i) c.omega_B(i) = ranges.omega_max * u(rng);
    c.v_W.x() = ranges.v_xy_max * u(rng);
    c.v_W.y() = ranges.v_xy_max * u(rng);
    c.v_W.z() = uz(rng);
  }
  return out;
}

nlohmann::json ConditionRangesToJson(const ConditionRanges& r) {
  return {{"rpy_max", {r.rpy_max.x(), r.rpy_max.y(), r.rpy_max.z()}},
          {"omega_max", r.omega_max},
          {"v_xy_max", r.v_xy_max},
          {"v_z", {r.v_z_min, r.v_z_max}}};
}

}  // namespace landkit::analyses

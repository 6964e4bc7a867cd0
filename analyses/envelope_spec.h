// The sweep spec of `landkit envelope` (data/envelope/*.yaml) and the list of drop conditions it
// expands to. Strict YAML (common::yaml_config): unknown keys, wrong types and non-finite
// numbers are errors.
//
//   description: text
//   base: ../scenarios/drop_default.yaml   # drop scenario (drop_config.h), relative to the spec
//   mode: grid                    # grid | random
//   axes:                         # grid: 1 or 2 axes; random: any number (optional, see below)
//     - {name: pitch, min: -1.4, max: 1.4, count: 15}   # grid: count values, ends included
//     - {name: height, min: 0.5, max: 3.0}              # random: uniform in [min, max]
//   samples: 500                  # random only: number of conditions
//   controllers: [landing, pd]    # optional (default both); --controller overrides
//   duration: 2.0                 # optional, s: overrides the base scenario's
//   latency_mode: fixed           # optional: simulated plan latency (fixed | solve_cpu | measured)
//   conditions: release           # optional: release (default) | touchdown, see below
//   claims:                       # optional: paper claims checked on the results
//     - {name: "pitch within +-pi/3", axis: pitch, min: -1.0472, max: 1.0472,
//        required_success: 0.9}
//
// Axes: height (m), roll, pitch, yaw (rad), wx, wy, wz (rad/s, body), vx, vy, vz (m/s, world),
// friction, estimate_error (the level of estimate_error.h: 0 = the truth; the base scenario's
// estimate_error block, or the reference model when it has none, is what the level scales).
// Every axis replaces that one value of the base scenario; everything else comes from the base.
// A random spec without `axes` samples the default ranges: the paper's Table 1 (roll +-pi/4,
// pitch +-pi/3, yaw +-pi/2, body rates +-1 rad/s, vx, vy +-1.5 m/s) with the vertical speed
// coming from a release at rest from heights 0.5-3 m (touchdown at 3.1-7.7 m/s).
//
// conditions: touchdown reads roll, pitch, yaw, wx, wy, wz, vx, vy and vz as the falling
// condition at touchdown, the landing NLP's input z (the paper's Table 1 samples z: roll +-pi/4,
// pitch +-pi/3, yaw +-pi/2, rates +-1 rad/s, vx, vy +-1.5 m/s, vz -6..-2 m/s), and releases the
// robot so that a rigid ballistic flight reaches it: at rest vertically, from the height
// vz^2 / (2 g) (lowest foot above the ground), after a flight of t = -vz / g, with the
// attitude R_td Exp(-omega_B t) and the same rates and horizontal velocity. vz must be < 0 and
// height may not be an axis. (The legs' swing in flight still turns the trunk on the way.)
//
// Conditions are numbered 0..N-1. Grid: the first axis varies slowest. Random: condition i is
// drawn from its own generator seeded by (seed, i), so condition i does not depend on N, on the
// order of execution, on shards or on resumption. The estimate-noise seed of condition i is
// derived from (seed, i) the same way (the same for every controller).
//
// A claim holds when the success rate of the drops whose `axis` value lies in [min, max] is at
// least required_success (and there is at least one such drop).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "analyses/drop_config.h"
#include "toolkit/common/enum_names.h"

namespace landkit::analyses {

enum class EnvelopeAxis {
  kHeight, kRoll, kPitch, kYaw, kWx, kWy, kWz, kVx, kVy, kVz, kFriction, kEstimateError
};
constexpr int kNumEnvelopeAxes = 12;
// The spec's axis names, also the results.csv columns (in this order).
inline constexpr common::EnumSpelling<EnvelopeAxis> kEnvelopeAxisNames[kNumEnvelopeAxes] = {
    {EnvelopeAxis::kHeight, "height"}, {EnvelopeAxis::kRoll, "roll"},
    {EnvelopeAxis::kPitch, "pitch"},   {EnvelopeAxis::kYaw, "yaw"},
    {EnvelopeAxis::kWx, "wx"},         {EnvelopeAxis::kWy, "wy"},
    {EnvelopeAxis::kWz, "wz"},         {EnvelopeAxis::kVx, "vx"},
    {EnvelopeAxis::kVy, "vy"},         {EnvelopeAxis::kVz, "vz"},
    {EnvelopeAxis::kFriction, "friction"}, {EnvelopeAxis::kEstimateError, "estimate_error"},
};
const char* EnvelopeAxisName(EnvelopeAxis a);
// Throws common::ConfigError("<source>: <key>: 'x' is not one of height, ...") for an unknown name.
EnvelopeAxis ParseEnvelopeAxis(const std::string& name, const std::string& source,
                               const std::string& key = "name");

// The spec's `mode`.
enum class SweepMode { kGrid, kRandom };
inline constexpr common::EnumSpelling<SweepMode> kSweepModeNames[] = {
    {SweepMode::kGrid, "grid"},
    {SweepMode::kRandom, "random"},
};

struct SweepAxis {
  EnvelopeAxis axis = EnvelopeAxis::kHeight;
  double min = 0.0, max = 0.0;
  int count = 0;  // grid only
  // Grid value k of count (ends included; count 1: min).
  double Value(int k) const;
};

struct SweepClaim {
  std::string name;
  EnvelopeAxis axis = EnvelopeAxis::kHeight;
  double min = 0.0, max = 0.0;
  double required_success = 0.9;
};

struct SweepSpec {
  std::string path;         // as given
  std::string text;         // the file's bytes (recorded so shards can be checked against it)
  std::string description;
  DropScenario base;
  bool random = false;
  std::vector<SweepAxis> axes;
  int samples = 0;          // random
  std::vector<DropControllerType> controllers{DropControllerType::kLanding, DropControllerType::kPd};
  std::string latency_mode; // empty: the drop scenario's
  bool at_touchdown = false; // conditions: touchdown
  std::vector<SweepClaim> claims;
};

// One drop condition: the values of every axis (all twelve, so results.csv is self-contained).
struct EnvelopeCondition {
  int index = 0;
  std::array<double, kNumEnvelopeAxes> value{};
  std::uint64_t noise_seed = 1;
  double operator[](EnvelopeAxis a) const { return value[static_cast<int>(a)]; }
};

// Loads and checks a spec: unknown axis, duplicate axis, empty range (min > max, or min == max
// with count > 1), count < 1, samples < 1, > 2 grid axes, a NaN or infinite bound, and any
// expanded condition the drop would reject (e.g. |pitch| >= pi/2, friction <= 0) are
// common::ConfigError naming the file and key.
SweepSpec LoadSweepSpec(const std::string& path);

// Number of conditions (grid: product of counts; random: samples).
int ConditionCount(const SweepSpec& spec);
std::vector<EnvelopeCondition> ExpandConditions(const SweepSpec& spec, std::uint64_t seed);
// The base scenario with the condition's values and the given controller. Validated.
DropScenario ConditionScenario(const SweepSpec& spec, const EnvelopeCondition& c,
                               DropControllerType controller);

}  // namespace landkit::analyses

#include "analyses/envelope_spec.h"

#include <cmath>
#include <filesystem>
#include <optional>
#include <random>
#include <set>

#include "analyses/cli_common.h"
#include "plant/rotation.h"
#include "toolkit/common/error.h"
#include "toolkit/common/text_file.h"
#include "toolkit/common/yaml_config.h"

namespace landkit::analyses {
namespace {

std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Default random ranges: Table 1 with heights 0.5-3 m.
std::vector<SweepAxis> DefaultRandomAxes() {
  auto ax = [](EnvelopeAxis a, double lo, double hi) {
    SweepAxis s;
    s.axis = a;
    s.min = lo;
    s.max = hi;
    return s;
  };
  using A = EnvelopeAxis;
  return {ax(A::kHeight, 0.5, 3.0),        ax(A::kRoll, -M_PI / 4, M_PI / 4),
          ax(A::kPitch, -M_PI / 3, M_PI / 3), ax(A::kYaw, -M_PI / 2, M_PI / 2),
          ax(A::kWx, -1.0, 1.0),             ax(A::kWy, -1.0, 1.0),
          ax(A::kWz, -1.0, 1.0),             ax(A::kVx, -1.5, 1.5),
          ax(A::kVy, -1.5, 1.5)};
}

}  // namespace

const char* EnvelopeAxisName(EnvelopeAxis a) { return common::EnumName(kEnvelopeAxisNames, a); }

EnvelopeAxis ParseEnvelopeAxis(const std::string& name, const std::string& source,
                               const std::string& key) {
  return common::ParseEnum(kEnvelopeAxisNames, name, source + ": " + key);
}

double SweepAxis::Value(int k) const {
  if (count <= 1) return min;
  return min + (max - min) * static_cast<double>(k) / static_cast<double>(count - 1);
}

SweepSpec LoadSweepSpec(const std::string& path) {
  common::YamlReader r = common::YamlReader::FromFile(path);
  SweepSpec s;
  s.path = path;
  s.text = common::ReadText(path);
  s.description = r.String("description");
  {
    const std::filesystem::path rel(r.String("base"));
    const std::filesystem::path base =
        rel.is_absolute() ? rel : (std::filesystem::path(path).parent_path() / rel).lexically_normal();
    s.base = LoadDropScenario(base.string());
  }
  const std::string mode = r.String("mode");
  const std::optional<SweepMode> sweep_mode = common::FindEnum(kSweepModeNames, mode, path + ": mode");
  if (!sweep_mode)
    throw r.Error("mode", "'" + mode + "' is not one of " + common::EnumNameList(kSweepModeNames));
  s.random = *sweep_mode == SweepMode::kRandom;
  if (r.Has("axes") || !s.random) {
    std::vector<common::YamlReader> axes = r.ChildList("axes");
    std::set<int> seen;
    for (std::size_t i = 0; i < axes.size(); ++i) {
      common::YamlReader& a = axes[i];
      const std::string where = path + ": axes[" + std::to_string(i) + "]";
      SweepAxis ax;
      ax.axis = ParseEnvelopeAxis(a.String("name"), where);
      if (!seen.insert(static_cast<int>(ax.axis)).second)
        throw common::ConfigError(where, "name", std::string("axis ") +
                                                     EnvelopeAxisName(ax.axis) + " given twice");
      ax.min = a.Double("min");
      ax.max = a.Double("max");
      if (s.random) {
        if (ax.min > ax.max) throw a.Error("max", "empty range: max < min");
      } else {
        ax.count = a.Int("count");
        if (ax.count < 1) throw a.Error("count", "must be >= 1, got " + std::to_string(ax.count));
        if (ax.min > ax.max || (ax.count > 1 && ax.min == ax.max))
          throw a.Error("max", "empty range: need min < max (or count 1 with min == max)");
      }
      s.axes.push_back(ax);
    }
    if (s.axes.empty()) throw r.Error("axes", "needs at least one axis");
    if (!s.random && s.axes.size() > 2)
      throw r.Error("axes", "grid mode takes 1 or 2 axes, got " + std::to_string(s.axes.size()));
  } else {
    s.axes = DefaultRandomAxes();
  }
  if (s.random) {
    s.samples = r.Int("samples");
    if (s.samples < 1) throw r.Error("samples", "must be >= 1, got " + std::to_string(s.samples));
  }
  if (r.Has("controllers")) {
    s.controllers.clear();
    for (const std::string& c : r.StringVector("controllers"))
      s.controllers.push_back(ParseDropController(c, path + ": controllers"));
    if (s.controllers.empty()) throw r.Error("controllers", "needs at least one controller");
  }
  if (r.Has("duration")) s.base.duration = r.Double("duration");
  s.latency_mode = r.StringOr("latency_mode", "");
  {
    const std::string at = r.StringOr("conditions", "release");
    if (at != "release" && at != "touchdown")
      throw r.Error("conditions", "'" + at + "' is not one of release, touchdown");
    s.at_touchdown = at == "touchdown";
    if (s.at_touchdown) {
      bool has_vz = false;
      for (const SweepAxis& a : s.axes) {
        if (a.axis == EnvelopeAxis::kHeight)
          throw r.Error("conditions", "touchdown conditions derive the release height from vz: "
                                      "height may not be an axis");
        if (a.axis == EnvelopeAxis::kVz) {
          has_vz = true;
          if (!(a.max < 0.0)) throw r.Error("conditions", "touchdown conditions need vz < 0");
        }
      }
      if (!has_vz && !(s.base.v_W.z() < 0.0))
        throw r.Error("conditions", "touchdown conditions need a vz axis (or a base vz < 0)");
    }
  }
  if (r.Has("claims")) {
    std::vector<common::YamlReader> claims = r.ChildList("claims");
    for (std::size_t i = 0; i < claims.size(); ++i) {
      common::YamlReader& c = claims[i];
      const std::string where = path + ": claims[" + std::to_string(i) + "]";
      SweepClaim cl;
      cl.name = c.String("name");
      cl.axis = ParseEnvelopeAxis(c.String("axis"), where, "axis");
      cl.min = c.Double("min");
      cl.max = c.Double("max");
      if (cl.min > cl.max) throw c.Error("max", "empty range: max < min");
      cl.required_success = c.DoubleInRange("required_success", 0.0, 1.0);
      s.claims.push_back(cl);
    }
  }
  r.Finish();
  // Every condition must be a drop the drop command accepts; checked on the extremes of every
  // axis (grid: all conditions) so a spec error surfaces before anything runs.
  const std::vector<EnvelopeCondition> all = ExpandConditions(s, 1);
  for (const EnvelopeCondition& c : all)
    for (DropControllerType t : s.controllers) ConditionScenario(s, c, t);
  if (s.random) {
    EnvelopeCondition lo = all.front(), hi = all.front();
    for (const SweepAxis& a : s.axes) {
      lo.value[static_cast<int>(a.axis)] = a.min;
      hi.value[static_cast<int>(a.axis)] = a.max;
    }
    ConditionScenario(s, lo, s.controllers.front());
    ConditionScenario(s, hi, s.controllers.front());
  }
  return s;
}

int ConditionCount(const SweepSpec& s) {
  if (s.random) return s.samples;
  int n = 1;
  for (const SweepAxis& a : s.axes) n *= a.count;
  return n;
}

std::vector<EnvelopeCondition> ExpandConditions(const SweepSpec& s, std::uint64_t seed) {
  const int n = ConditionCount(s);
  std::vector<EnvelopeCondition> out(n);
  const DropScenario& b = s.base;
  const std::array<double, kNumEnvelopeAxes> base = {
      b.height,     b.rpy.x(),    b.rpy.y(), b.rpy.z(), b.omega_B.x(), b.omega_B.y(),
      b.omega_B.z(), b.v_W.x(),   b.v_W.y(), b.v_W.z(), b.friction,    b.estimate_error.level};
  for (int i = 0; i < n; ++i) {
    EnvelopeCondition& c = out[i];
    c.index = i;
    c.value = base;
    const std::uint64_t stream = SplitMix64(seed ^ SplitMix64(static_cast<std::uint64_t>(i)));
    c.noise_seed = SplitMix64(stream + 1);
    if (s.random) {
      std::mt19937_64 rng(stream);
      std::uniform_real_distribution<double> u(0.0, 1.0);
      for (const SweepAxis& a : s.axes) c.value[static_cast<int>(a.axis)] = a.min + (a.max - a.min) * u(rng);
    } else {
      int rest = i;
      for (int k = static_cast<int>(s.axes.size()) - 1; k >= 0; --k) {
        const SweepAxis& a = s.axes[k];
        c.value[static_cast<int>(a.axis)] = a.Value(rest % a.count);
        rest /= a.count;
      }
    }
  }
  return out;
}

DropScenario ConditionScenario(const SweepSpec& spec, const EnvelopeCondition& c,
                               DropControllerType controller) {
  DropScenario s = spec.base;
  using A = EnvelopeAxis;
  s.height = c[A::kHeight];
  s.rpy = Eigen::Vector3d(c[A::kRoll], c[A::kPitch], c[A::kYaw]);
  s.omega_B = Eigen::Vector3d(c[A::kWx], c[A::kWy], c[A::kWz]);
  s.v_W = Eigen::Vector3d(c[A::kVx], c[A::kVy], c[A::kVz]);
  s.friction = c[A::kFriction];
  if (spec.at_touchdown) {
    // Release at rest vertically so that a ballistic flight arrives with the condition.
    const double g = 9.81;  // m/s^2, the gravity of the robot models in data/robots
    const double vz = s.v_W.z();
    const double t = -vz / g;
    s.height = vz * vz / (2.0 * g);
    s.v_W.z() = 0.0;
    s.rpy = plant::EulerZYXFromRotation(plant::RotationFromEulerZYX<double>(s.rpy) *
                                        plant::ExpSO3(-t * s.omega_B));
  }
  const double level = c[A::kEstimateError];
  EstimateErrorOptions& e = s.estimate_error;
  const bool empty_model = e.rpy_bias.isZero(0.0) && e.omega_bias.isZero(0.0) &&
                           e.v_bias.isZero(0.0) && e.rpy_noise == 0.0 && e.omega_noise == 0.0 &&
                           e.v_noise == 0.0;
  if (empty_model && level != 0.0) {
    const bool freeze = e.freeze_airborne;
    e = EstimateErrorOptions::Reference();
    e.freeze_airborne = freeze;
  }
  e.level = level;
  e.seed = c.noise_seed;
  if (controller != s.controller || s.controller_config.empty()) {
    s.controller_config =
        ResolveDefaultDataPath(controller == DropControllerType::kPd
                                   ? "data/controllers/pd_landing.yaml"
                                   : "data/controllers/landing.yaml")
            .string();
  }
  s.controller = controller;
  s.Validate(spec.path + ": condition " + std::to_string(c.index));
  return s;
}

}  // namespace landkit::analyses

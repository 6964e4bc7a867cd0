// The network's input and output vectors and their metadata (plan_vector.h).
#include "solvers/planning/warmstart/plan_vector.h"

#include <cmath>
#include <string>

#include <Eigen/Geometry>

#include "toolkit/common/error.h"

namespace landkit::solvers {
namespace {

constexpr const char* kInputNames[kNetworkInputs] = {"roll", "pitch", "yaw", "wx", "wy",
                                                     "wz",   "vx",    "vy",  "vz"};

// Every option that changes which plan is optimal (or feasible). Solver settings (scaling,
// stage-1 relaxation, the guess) are not part of it: they change how a plan is found.
nlohmann::json Formulation(const LandingNlpOptions& o) {
  nlohmann::json f;
  f["transcription"] = TranscriptionName(o.transcription);
  f["kinematics"] = o.kinematics;
  f["knee_constraint"] = o.knee_constraint;
  f["knee_min_height"] = o.knee_min_height;
  f["complementarity_eps"] = o.complementarity_eps;
  f["no_slip_eps"] = o.no_slip_eps;
  f["mu"] = o.mu;
  f["pyramid_factor"] = o.pyramid_factor;
  f["l_max"] = o.l_max;
  f["l_td"] = o.l_td;
  f["fk_tolerance"] = o.fk_tolerance;
  f["z_min"] = o.z_min;
  f["pitch_max"] = o.pitch_max;
  f["terminal_z_min"] = o.terminal_z_min;
  f["terminal_roll_pitch_max"] = o.terminal_roll_pitch_max;
  f["terminal_omega_max"] = o.terminal_omega_max;
  f["z_ref"] = o.z_ref;
  f["weight_z"] = o.weight_z;
  f["weight_roll_pitch"] = o.weight_roll_pitch;
  f["weight_omega"] = o.weight_omega;
  f["weight_velocity"] = o.weight_velocity;
  f["objective"] = ObjectiveName(o.objective);
  if (o.objective == Objective::kRegularized) {  // the running weights count only here
    f["weight_omega_running"] = o.weight_omega_running;
    f["weight_force_rate"] = o.weight_force_rate;
    f["weight_foot"] = o.weight_foot;
    f["foot_slope_front"] = o.foot_slope_front;
    f["foot_slope_hind"] = o.foot_slope_hind;
    f["weight_force_effort"] = o.weight_force_effort;
    f["force_effort_fz_share"] = o.force_effort_fz_share;
    f["weight_joint"] = o.weight_joint;
    f["weight_load_share"] = o.weight_load_share;
  }
  f["initial_feet"] = InitialFeetName(o.initial_feet);
  f["heading_frame"] = o.heading_frame;
  f["free_initial_feet"] = o.free_initial_feet;
  const BoxParams& b = o.box;
  f["box"] = {{"b_max_x", b.b_max_x},       {"b_max_y", b.b_max_y},
              {"v_max", b.v_max},           {"velocity_adaptive", b.velocity_adaptive},
              {"x_half", b.x_half},         {"y_outboard", b.y_outboard},
              {"y_inboard", b.y_inboard},   {"z_min", b.z_min},
              {"z_max", b.z_max}};
  return f;
}

// Equal as JSON values, numbers compared to a relative 1e-12 (a value written and read back as
// decimal text is not always bitwise the same double).
bool SameValue(const nlohmann::json& a, const nlohmann::json& b) {
  if (a.is_number() && b.is_number()) {
    const double x = a.get<double>(), y = b.get<double>();
    return std::abs(x - y) <= 1e-12 * std::max({1.0, std::abs(x), std::abs(y)});
  }
  if (a.is_array() && b.is_array()) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (!SameValue(a[i], b[i])) return false;
    }
    return true;
  }
  if (a.is_object() && b.is_object()) {
    if (a.size() != b.size()) return false;
    for (auto it = a.begin(); it != a.end(); ++it) {
      if (!b.contains(it.key()) || !SameValue(it.value(), b[it.key()])) return false;
    }
    return true;
  }
  return a == b;
}

// First differing field of `got` against `want` (dotted path), "" if none: a field both have
// with different values first (the informative case: a changed option also adds or removes
// the fields that only count with it), then a missing one, then one `got` has in addition.
// Extra fields count only below the top level (the top level of a dataset's or a network's
// meta also carries how it was made).
std::string FirstDifference(const nlohmann::json& want, const nlohmann::json& got,
                            const std::string& prefix) {
  auto path = [&](const std::string& key) { return prefix.empty() ? key : prefix + "." + key; };
  for (auto it = want.begin(); it != want.end(); ++it) {
    if (!got.contains(it.key())) continue;
    const nlohmann::json& g = got[it.key()];
    if (it.value().is_object() && g.is_object()) {
      const std::string d = FirstDifference(it.value(), g, path(it.key()));
      if (!d.empty()) return d;
    } else if (!SameValue(it.value(), g)) {
      return path(it.key());
    }
  }
  for (auto it = want.begin(); it != want.end(); ++it) {
    if (!got.contains(it.key())) return path(it.key());
  }
  if (!prefix.empty() && got.is_object()) {  // a field these options do not know
    for (auto it = got.begin(); it != got.end(); ++it) {
      if (!want.contains(it.key())) return path(it.key());
    }
  }
  return "";
}

}  // namespace

FallCondition HeadingFrameCondition(const FallCondition& world, double* yaw) {
  FallCondition c = world;
  const double yaw0 = world.rpy.z();
  if (yaw0 != 0.0) {
    c.rpy.z() = 0.0;
    c.v_W = Eigen::AngleAxisd(-yaw0, Eigen::Vector3d::UnitZ()) * world.v_W;
  }
  if (yaw != nullptr) *yaw = yaw0;
  return c;
}

std::array<double, kNetworkInputs> NetworkInput(const FallCondition& world) {
  const FallCondition c = HeadingFrameCondition(world);
  return {c.rpy.x(),     c.rpy.y(),     c.rpy.z(),     c.omega_B.x(), c.omega_B.y(),
          c.omega_B.z(), c.v_W.x(),     c.v_W.y(),     c.v_W.z()};
}

int PlanVectorSize(const LandingNlpOptions& options) {
  if (!options.kinematics) {
    throw common::ConfigError("plan vector", "kinematics",
                              "a learned warm start is for the full problem (kinematics: true)");
  }
  const int n = options.NumKnots();
  return 12 * n + 36 * (n - 1);
}

std::vector<double> FlattenPlan(const LandingPlan& plan) {
  const Eigen::Index n = plan.x.cols();
  if (n < 2 || plan.c.cols() != n - 1 || plan.f.cols() != n - 1 || plan.q.cols() != n - 1) {
    throw common::ConfigError("plan vector", "plan",
                              "needs N states and N - 1 feet, forces and joint angles");
  }
  std::vector<double> y;
  y.reserve(static_cast<std::size_t>(12 * n + 36 * (n - 1)));
  for (const auto* m : {&plan.x, &plan.c, &plan.f, &plan.q}) {
    y.insert(y.end(), m->data(), m->data() + m->size());  // column-major: column by column
  }
  return y;
}

LandingPlan UnflattenPlan(std::span<const double> y, const LandingNlpOptions& options) {
  const int size = PlanVectorSize(options);
  if (static_cast<int>(y.size()) != size) {
    throw common::ConfigError("plan vector", "size",
                              "has " + std::to_string(y.size()) + " entries, the grid needs " +
                                  std::to_string(size));
  }
  const int n = options.NumKnots();
  LandingPlan p;
  p.t.assign(n, 0.0);
  for (int k = 1; k < n; ++k) p.t[k] = p.t[k - 1] + options.dt[k - 1];
  p.x = Eigen::Map<const Eigen::Matrix<double, 12, Eigen::Dynamic>>(y.data(), 12, n);
  const double* at = y.data() + 12 * n;
  for (auto* m : {&p.c, &p.f, &p.q}) {
    *m = Eigen::Map<const Eigen::Matrix<double, 12, Eigen::Dynamic>>(at, 12, n - 1);
    at += 12 * (n - 1);
  }
  p.tau = Eigen::Matrix<double, 12, Eigen::Dynamic>::Zero(12, n - 1);
  return p;
}

nlohmann::json PlanVectorMeta(const LandingNlpOptions& options) {
  nlohmann::json m;
  m["format"] = "landkit-plan-vector";
  m["version"] = kPlanVectorVersion;
  m["num_knots"] = options.NumKnots();
  m["dt"] = options.dt;
  m["num_inputs"] = kNetworkInputs;
  m["num_outputs"] = PlanVectorSize(options);
  m["inputs"] = std::vector<std::string>(std::begin(kInputNames), std::end(kInputNames));
  m["formulation"] = Formulation(options);
  return m;
}

void CheckPlanVectorGrid(const nlohmann::json& meta, const LandingNlpOptions& options,
                         const std::string& what) {
  if (!meta.is_object()) {
    throw common::ConfigError(what, "meta", "is not a JSON object");
  }
  nlohmann::json want = PlanVectorMeta(options);
  want.erase("formulation");
  const std::string d = FirstDifference(want, meta, "");
  if (!d.empty()) {
    throw common::ConfigError(what, d,
                              "differs from the NLP options in use (made for another grid; "
                              "regenerate it for these options)");
  }
}

std::vector<std::string> FormulationDifferences(const nlohmann::json& meta,
                                                const LandingNlpOptions& options) {
  std::vector<std::string> out;
  const nlohmann::json want = PlanVectorMeta(options)["formulation"];
  if (!meta.is_object() || !meta.contains("formulation") || !meta["formulation"].is_object()) {
    return {"formulation"};
  }
  const nlohmann::json& got = meta["formulation"];
  for (auto it = want.begin(); it != want.end(); ++it) {
    if (!got.contains(it.key()) || !SameValue(it.value(), got[it.key()])) {
      out.push_back("formulation." + it.key());
    }
  }
  for (auto it = got.begin(); it != got.end(); ++it) {
    if (!want.contains(it.key())) out.push_back("formulation." + it.key());
  }
  return out;
}

void CheckPlanVectorMeta(const nlohmann::json& meta, const LandingNlpOptions& options,
                         const std::string& what) {
  if (!meta.is_object()) {
    throw common::ConfigError(what, "meta", "is not a JSON object");
  }
  const nlohmann::json want = PlanVectorMeta(options);
  const std::string d = FirstDifference(want, meta, "");
  if (!d.empty()) {
    throw common::ConfigError(
        what, d,
        "differs from the NLP options in use (made for another grid or formulation; "
        "regenerate it for these options)");
  }
}

}  // namespace landkit::solvers

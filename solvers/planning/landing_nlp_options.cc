// The landing NLP's inputs: falling-condition and option validation, the strict YAML loaders of
// the options and box parameters, the enum spellings, and the knot-0 quantities derived from a
// condition (MakeInitialState, NominalFootholds).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "plant/rotation.h"
#include "solvers/planning/landing_nlp.h"
#include "toolkit/common/enum_names.h"
#include "toolkit/common/error.h"
#include "toolkit/common/yaml_config.h"

namespace landkit::solvers {

namespace {

using common::ConfigError;

bool Finite3(const Eigen::Vector3d& v) { return v.allFinite(); }

// The enum spelled by the string value of `key` (a deprecated spelling works with a warning);
// a ConfigError naming the file, key and line, and listing the valid spellings, otherwise.
template <typename E, std::size_t N>
E ReadEnum(common::YamlReader& r, const std::string& key,
           const common::EnumSpelling<E> (&table)[N]) {
  const std::string text = r.String(key);
  if (const std::optional<E> v = common::FindEnum(table, text, r.file() + ": " + key)) return *v;
  throw r.Error(key, "'" + text + "' is not one of " + common::EnumNameList(table));
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Conditions and options.

void ValidateCondition(const FallCondition& c) {
  if (!Finite3(c.rpy) || !Finite3(c.omega_B) || !Finite3(c.v_W))
    throw ConfigError("fall condition: every value must be finite");
  if (std::abs(c.rpy(1)) >= M_PI / 2)
    throw ConfigError("fall condition: |pitch| must be < pi/2 (ZYX Euler singularity), got " +
                      std::to_string(c.rpy(1)));
  if (c.v_W(2) > 0.0)
    throw ConfigError("fall condition: v_z must be <= 0 (falling), got " +
                      std::to_string(c.v_W(2)));
}

void BoxParams::Validate() const {
  auto req = [](bool ok, const std::string& what) {
    if (!ok) throw ConfigError("box params: " + what);
  };
  req(std::isfinite(b_max_x) && b_max_x >= 0, "b_max_x must be finite and >= 0");
  req(std::isfinite(b_max_y) && b_max_y >= 0, "b_max_y must be finite and >= 0");
  req(std::isfinite(v_max) && v_max > 0, "v_max must be > 0");
  req(std::isfinite(x_half) && x_half > 0, "x_half must be > 0");
  req(std::isfinite(y_outboard) && std::isfinite(y_inboard) && y_outboard + y_inboard > 0,
      "y_outboard + y_inboard must be > 0");
  req(std::isfinite(z_min) && std::isfinite(z_max) && z_min < z_max && z_max < 0,
      "need z_min < z_max < 0");
}

Eigen::Vector2d BoxParams::Widening(const Eigen::Vector3d& v_B) const {
  if (!velocity_adaptive) return Eigen::Vector2d::Zero();
  return {b_max_x * std::min(std::abs(v_B.x()), v_max) / v_max,
          b_max_y * std::min(std::abs(v_B.y()), v_max) / v_max};
}

BoxParams LoadBoxParams(const std::string& yaml_path) {
  common::YamlReader r = common::YamlReader::FromFile(yaml_path);
  BoxParams b;
  b.b_max_x = r.Double("b_max_x");
  b.b_max_y = r.Double("b_max_y");
  b.v_max = r.Double("v_max");
  b.velocity_adaptive = r.Bool("velocity_adaptive");
  b.x_half = r.Double("x_half");
  b.y_outboard = r.Double("y_outboard");
  b.y_inboard = r.Double("y_inboard");
  b.z_min = r.Double("z_min");
  b.z_max = r.Double("z_max");
  r.Finish();
  try {
    b.Validate();
  } catch (const ConfigError& e) {
    throw ConfigError(yaml_path + ": " + e.what());
  }
  return b;
}

const char* TranscriptionName(Transcription t) { return common::EnumName(kTranscriptionNames, t); }
Transcription ParseTranscription(const std::string& name) {
  return common::ParseEnum(kTranscriptionNames, name, "transcription");
}
const char* ObjectiveName(Objective o) { return common::EnumName(kObjectiveNames, o); }
Objective ParseObjective(const std::string& name) {
  return common::ParseEnum(kObjectiveNames, name, "objective");
}
const char* InitialFeetName(InitialFeet f) { return common::EnumName(kInitialFeetNames, f); }
InitialFeet ParseInitialFeet(const std::string& name) {
  return common::ParseEnum(kInitialFeetNames, name, "initial_feet");
}
const char* GuessJointAnglesName(GuessJointAngles g) {
  return common::EnumName(kGuessJointAnglesNames, g);
}
GuessJointAngles ParseGuessJointAngles(const std::string& name) {
  return common::ParseEnum(kGuessJointAnglesNames, name, "guess_joint_angles");
}

void LandingNlpOptions::Validate() const {
  auto req = [](bool ok, const std::string& what) {
    if (!ok) throw ConfigError("landing NLP options: " + what);
  };
  req(dt.size() >= 2, "dt needs at least 2 intervals");
  for (double d : dt) req(std::isfinite(d) && d > 0 && d <= 1.0, "every dt must be in (0, 1] s");
  auto pos = [&](double v, const char* name) {
    req(std::isfinite(v) && v > 0, std::string(name) + " must be finite and > 0");
  };
  pos(complementarity_eps, "complementarity_eps");
  pos(no_slip_eps, "no_slip_eps");
  pos(mu, "mu");
  pos(pyramid_factor, "pyramid_factor");
  pos(l_max, "l_max");
  pos(l_td, "l_td");
  req(l_td <= l_max, "l_td must be <= l_max");
  pos(fk_tolerance, "fk_tolerance");
  pos(z_min, "z_min");
  req(std::isfinite(pitch_max) && pitch_max > 0 && pitch_max < M_PI / 2,
      "pitch_max must be in (0, pi/2)");
  pos(terminal_z_min, "terminal_z_min");
  pos(terminal_roll_pitch_max, "terminal_roll_pitch_max");
  pos(terminal_omega_max, "terminal_omega_max");
  pos(z_ref, "z_ref");
  for (double w : {weight_z, weight_roll_pitch, weight_omega, weight_velocity, weight_omega_running,
                   weight_force_rate, weight_foot, weight_force_effort, weight_joint,
                   weight_load_share})
    req(std::isfinite(w) && w >= 0, "cost weights must be finite and >= 0");
  req(std::isfinite(force_effort_fz_share) && force_effort_fz_share >= 0,
      "force_effort_fz_share must be finite and >= 0");
  req(std::isfinite(stage1_complementarity_eps) && stage1_complementarity_eps >= 0,
      "stage1_complementarity_eps must be finite and >= 0 (0 = same as complementarity_eps)");
  req(crouch_q.allFinite(), "crouch_q must be finite");
  req(std::isfinite(foot_slope_front) && std::abs(foot_slope_front) <= 1.0 &&
          std::isfinite(foot_slope_hind) && std::abs(foot_slope_hind) <= 1.0,
      "foot_slope_front and foot_slope_hind must be in [-1, 1]");
  req(std::isfinite(knee_min_height), "knee_min_height must be finite");
  box.Validate();
}

LandingNlpOptions LoadLandingNlpOptions(const std::string& yaml_path) {
  common::YamlReader r = common::YamlReader::FromFile(yaml_path);
  LandingNlpOptions o;
  o.dt = r.DoubleVector("dt");
  o.transcription = ReadEnum(r, "transcription", kTranscriptionNames);
  o.kinematics = r.Bool("kinematics");
  o.scale_forces = r.Bool("scale_forces");
  o.knee_constraint = r.Bool("knee_constraint");
  o.knee_min_height = r.Double("knee_min_height");
  o.complementarity_eps = r.Double("complementarity_eps");
  o.no_slip_eps = r.Double("no_slip_eps");
  o.mu = r.Double("mu");
  o.pyramid_factor = r.Double("pyramid_factor");
  o.l_max = r.Double("l_max");
  o.l_td = r.Double("l_td");
  o.fk_tolerance = r.Double("fk_tolerance");
  o.z_min = r.Double("z_min");
  o.pitch_max = r.Double("pitch_max");
  o.terminal_z_min = r.Double("terminal_z_min");
  o.terminal_roll_pitch_max = r.Double("terminal_roll_pitch_max");
  o.terminal_omega_max = r.Double("terminal_omega_max");
  o.z_ref = r.Double("z_ref");
  o.weight_z = r.Double("weight_z");
  o.weight_roll_pitch = r.Double("weight_roll_pitch");
  o.weight_omega = r.Double("weight_omega");
  o.weight_velocity = r.Double("weight_velocity");
  o.weight_omega_running = r.Double("weight_omega_running");
  o.weight_force_rate = r.Double("weight_force_rate");
  o.stage1_complementarity_eps = r.Double("stage1_complementarity_eps");
  o.objective = ReadEnum(r, "objective", kObjectiveNames);
  o.initial_feet = ReadEnum(r, "initial_feet", kInitialFeetNames);
  o.weight_foot = r.Double("weight_foot");
  o.foot_slope_front = r.Double("foot_slope_front");
  o.foot_slope_hind = r.Double("foot_slope_hind");
  o.weight_force_effort = r.Double("weight_force_effort");
  o.weight_joint = r.Double("weight_joint");
  o.weight_load_share = r.Double("weight_load_share");
  o.force_effort_fz_share = r.Double("force_effort_fz_share");
  o.heading_frame = r.Bool("heading_frame");
  o.free_initial_feet = r.Bool("free_initial_feet");
  o.guess_joint_angles = ReadEnum(r, "guess_joint_angles", kGuessJointAnglesNames);
  o.crouch_q = r.Vector3("crouch_q");
  const std::string box = r.String("box");
  r.Finish();
  const std::filesystem::path box_path =
      std::filesystem::path(box).is_absolute()
          ? std::filesystem::path(box)
          : std::filesystem::path(yaml_path).parent_path() / box;
  o.box = LoadBoxParams(box_path.string());
  try {
    o.Validate();
  } catch (const ConfigError& e) {
    throw ConfigError(yaml_path + ": " + e.what());
  }
  return o;
}

InitialState MakeInitialState(const plant::SrbmParams& srbm, const LandingNlpOptions& options,
                              const FallCondition& condition) {
  const Eigen::Matrix3d r = plant::RotationFromEulerZYX<double>(condition.rpy);
  const Eigen::Vector3d down = options.initial_feet == InitialFeet::kBodyFrame
                                   ? Eigen::Vector3d(r * Eigen::Vector3d(0, 0, -options.l_td))
                                   : Eigen::Vector3d(0, 0, -options.l_td);
  // Lowest of the feet (and of a foot below the COM itself), relative to the COM.
  double lowest = down.z();
  for (int l = 0; l < 4; ++l) lowest = std::min(lowest, (r * srbm.hip_in_body[l] + down).z());
  const double z1 = -lowest + std::abs(condition.v_W.z() * options.dt.front());
  InitialState s;
  s.x0 << 0.0, 0.0, z1, condition.rpy, condition.omega_B, condition.v_W;
  const Eigen::Vector3d p(0.0, 0.0, z1);
  for (int l = 0; l < 4; ++l) s.c0.segment<3>(3 * l) = p + r * srbm.hip_in_body[l] + down;
  s.box_widening = options.box.Widening(r.transpose() * condition.v_W);
  return s;
}

double LowestInitialFoot(const InitialState& initial) {
  double lowest = initial.c0(2);
  for (int l = 1; l < 4; ++l) lowest = std::min(lowest, initial.c0(3 * l + 2));
  return lowest;
}

std::array<Eigen::Vector2d, 4> NominalFootholds(const plant::SrbmParams& srbm,
                                                const LandingNlpOptions& options,
                                                const FallCondition& condition) {
  const double yaw = condition.rpy.z();
  const Eigen::Matrix2d rz = Eigen::Rotation2Dd(yaw).toRotationMatrix();
  const Eigen::Vector2d v_h = rz.transpose() * condition.v_W.head<2>();
  const double vz = std::max(std::abs(condition.v_W.z()), 1e-3);
  std::array<Eigen::Vector2d, 4> n;
  for (int l = 0; l < 4; ++l) {
    const double slope = l < 2 ? options.foot_slope_front : options.foot_slope_hind;
    Eigen::Vector2d d;
    for (int a = 0; a < 2; ++a) d(a) = options.l_td * std::tan(slope * std::atan(v_h(a) / vz));
    // Relative to where the COM is at the expected touchdown (knot 1), x = y = 0 at knot 0.
    n[l] = condition.v_W.head<2>() * options.dt.front() + rz * (srbm.hip_in_body[l].head<2>() + d);
  }
  return n;
}
}  // namespace landkit::solvers

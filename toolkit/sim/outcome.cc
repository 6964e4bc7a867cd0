#include "toolkit/sim/outcome.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "toolkit/common/error.h"

namespace landkit::sim {

const char* OutcomeName(OutcomeClass c) { return common::EnumName(kOutcomeNames, c); }

RunSample MakeSample(const WorldState& state, const ContactReport& contacts,
                     const JointVector& tau_applied) {
  RunSample s;
  s.t = state.t;
  s.body = state.body;
  s.q = state.q;
  s.qd = state.qd;
  s.tau_applied = tau_applied;
  s.p_W_foot = state.p_W_foot;
  s.foot_force_W = contacts.foot_force_W;
  s.foot_contact = contacts.foot_contact;
  s.knee_contact = contacts.knee_contact;
  s.trunk_contact = contacts.trunk_contact;
  s.trunk_clearance = state.trunk_clearance;
  s.max_penetration = contacts.max_penetration;
  return s;
}

void OutcomeOptions::Validate() const {
  const char* f = "OutcomeOptions";
  auto positive = [&](double v, const char* key) {
    if (!std::isfinite(v) || v <= 0.0) throw common::ConfigError(f, key, "must be finite and > 0");
  };
  auto nonneg = [&](double v, const char* key) {
    if (!std::isfinite(v) || v < 0.0) throw common::ConfigError(f, key, "must be finite and >= 0");
  };
  positive(tip_angle, "tip_angle");
  nonneg(tip_grace, "tip_grace");
  if (!std::isfinite(min_trunk_clearance))
    throw common::ConfigError(f, "min_trunk_clearance", "must be finite");
  if (!std::isfinite(bottom_out_clearance))
    throw common::ConfigError(f, "bottom_out_clearance", "must be finite");
  nonneg(stop_margin, "stop_margin");
  nonneg(loaded_force, "loaded_force");
  positive(max_slip, "max_slip");
  positive(nominal_height, "nominal_height");
  positive(height_tolerance, "height_tolerance");
  positive(settle_speed, "settle_speed");
  positive(settle_rate, "settle_rate");
  positive(settle_tilt, "settle_tilt");
  nonneg(settle_hold, "settle_hold");
  if (std::isnan(settle_deadline) || settle_deadline < 0.0)
    throw common::ConfigError(f, "settle_deadline", "must be >= 0 (may be infinite)");
}

Outcome ClassifyRun(const plant::RobotModel& model, const RunRecord& record,
                    const OutcomeOptions& options) {
  options.Validate();
  Outcome out;
  OutcomeMetrics& m = out.metrics;
  OutcomeFlags& fl = out.flags;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  m.touchdown_time.fill(nan);
  m.max_slip.fill(0.0);
  m.peak_grf.fill(0.0);
  fl.diverged = record.diverged;
  fl.no_plan = record.no_plan;

  const std::vector<RunSample>& s = record.samples;
  if (!s.empty()) {
    m.duration = s.back().t;
    m.min_body_height = s.front().body.p_W.z();
    m.min_trunk_clearance = s.front().trunk_clearance;
    m.final_rpy = s.back().body.rpy;
    m.final_height = s.back().body.p_W.z();
  }

  // Pass 1: extremes, touchdowns, contacts, slip, joint stops.
  std::array<bool, kNumLegs> in_contact{};
  std::array<Eigen::Vector2d, kNumLegs> anchor{};
  double first_touchdown = nan;
  for (const RunSample& x : s) {
    for (int j = 0; j < kNumJoints; ++j)
      m.peak_torque_ratio(j) = std::max(m.peak_torque_ratio(j),
                                        std::abs(x.tau_applied(j)) / model.Joint(j).torque_limit);
    double fz_total = 0.0;
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const double f = x.foot_force_W[leg].norm();
      m.peak_grf[leg] = std::max(m.peak_grf[leg], f);
      fz_total += x.foot_force_W[leg].z();
      const Eigen::Vector2d xy = x.p_W_foot[leg].head<2>();
      if (x.foot_contact[leg]) {
        if (std::isnan(m.touchdown_time[leg])) m.touchdown_time[leg] = x.t;
        if (std::isnan(first_touchdown)) first_touchdown = x.t;
        if (!in_contact[leg]) anchor[leg] = xy;
        in_contact[leg] = true;
        m.max_slip[leg] = std::max(m.max_slip[leg], (xy - anchor[leg]).norm());
      } else {
        in_contact[leg] = false;
      }
      if (x.knee_contact[leg]) fl.knee_contact = true;
      if (f > options.loaded_force) {
        for (int k = 0; k < 3; ++k) {
          const int j = 3 * leg + k;
          const plant::JointTypeParams& jt = model.Joint(j);
          if (x.q(j) <= jt.q_min + options.stop_margin || x.q(j) >= jt.q_max - options.stop_margin)
            m.joint_stop_loaded = true;
        }
        if (m.joint_stop_loaded && x.trunk_clearance < options.bottom_out_clearance)
          fl.body_contact = true;
      }
    }
    m.peak_total_grf_z = std::max(m.peak_total_grf_z, fz_total);
    m.min_body_height = std::min(m.min_body_height, x.body.p_W.z());
    m.min_trunk_clearance = std::min(m.min_trunk_clearance, x.trunk_clearance);
    m.max_penetration = std::max(m.max_penetration, x.max_penetration);
    if (x.trunk_contact || x.trunk_clearance < options.min_trunk_clearance) fl.body_contact = true;
  }
  for (int leg = 0; leg < kNumLegs; ++leg)
    if (m.max_slip[leg] > options.max_slip) fl.slipped = true;

  // Windowed total vertical force: mean of sum f_z over the samples within the last 10 ms
  // (a time window, so it does not depend on the step size).
  {
    constexpr double kWindow = 0.010;
    double sum = 0.0;
    std::size_t begin = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
      for (int leg = 0; leg < kNumLegs; ++leg) sum += s[i].foot_force_W[leg].z();
      while (s[i].t - s[begin].t >= kWindow - 1e-12) {
        for (int leg = 0; leg < kNumLegs; ++leg) sum -= s[begin].foot_force_W[leg].z();
        ++begin;
      }
      const double n = static_cast<double>(i + 1 - begin);
      m.peak_total_grf_z_10ms = std::max(m.peak_total_grf_z_10ms, sum / n);
    }
  }

  // Tipping, from the first touchdown + grace on.
  if (!std::isnan(first_touchdown)) {
    for (const RunSample& x : s) {
      if (x.t < first_touchdown + options.tip_grace) continue;
      m.max_tilt = std::max({m.max_tilt, std::abs(x.body.rpy.x()), std::abs(x.body.rpy.y())});
    }
    if (m.max_tilt > options.tip_angle) fl.tipped = true;
  }

  // Settling: the trailing interval in which every sample is at rest near the nominal height.
  int first_rest = static_cast<int>(s.size());
  for (int i = static_cast<int>(s.size()) - 1; i >= 0; --i) {
    const RunSample& x = s[i];
    const bool rest = x.body.v_W.norm() < options.settle_speed &&
                      x.body.omega_B.norm() < options.settle_rate &&
                      std::abs(x.body.rpy.x()) < options.settle_tilt &&
                      std::abs(x.body.rpy.y()) < options.settle_tilt &&
                      std::abs(x.body.p_W.z() - options.nominal_height) < options.height_tolerance;
    if (!rest) break;
    first_rest = i;
  }
  if (first_rest < static_cast<int>(s.size())) {
    const double t_rest = s[first_rest].t;
    const double held = s.back().t - t_rest;
    if (held >= options.settle_hold - 1e-12) m.settle_time = t_rest;
  }
  fl.not_settled = std::isnan(m.settle_time) || m.settle_time > options.settle_deadline;

  // Class by priority, message listing every condition.
  struct Check {
    bool flag;
    OutcomeClass cls;
  };
  // no_plan is a flag, not a class: a landing without a plan is judged by what happened.
  const Check order[] = {{fl.diverged, OutcomeClass::kDiverged},
                         {fl.tipped, OutcomeClass::kTipped},
                         {fl.body_contact, OutcomeClass::kBodyContact},
                         {fl.knee_contact, OutcomeClass::kKneeContact},
                         {fl.slipped, OutcomeClass::kSlipped},
                         {fl.not_settled, OutcomeClass::kNotSettled}};
  out.outcome = OutcomeClass::kSuccess;
  for (const Check& c : order) {
    if (c.flag) {
      out.outcome = c.cls;
      break;
    }
  }
  char buf[512];
  std::snprintf(buf, sizeof(buf),
                "min trunk clearance %.3f m, min body height %.3f m, max tilt %.1f deg, "
                "max slip %.3f m, settle time %.3f s, final roll %.3f pitch %.3f rad, "
                "joint stop under load %s",
                m.min_trunk_clearance, m.min_body_height, m.max_tilt * 180.0 / M_PI,
                *std::max_element(m.max_slip.begin(), m.max_slip.end()), m.settle_time,
                m.final_rpy.x(), m.final_rpy.y(),
                m.joint_stop_loaded ? "yes" : "no");
  std::string conditions = fl.no_plan ? OutcomeName(OutcomeClass::kNoPlan) : "";
  for (const Check& c : order) {
    if (!c.flag) continue;
    if (!conditions.empty()) conditions += ", ";
    conditions += OutcomeName(c.cls);
  }
  out.message = std::string(OutcomeName(out.outcome)) +
                (conditions.empty() ? std::string() : " (conditions: " + conditions + ")") +
                "; " + buf;
  return out;
}

}  // namespace landkit::sim

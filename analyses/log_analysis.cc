#include "analyses/log_analysis.h"

#include <algorithm>
#include <cmath>

#include <Eigen/LU>

#include "plant/leg_kinematics.h"
#include "plant/rotation.h"
#include "plant/srbm_params.h"
#include "toolkit/common/error.h"

namespace landkit::analyses {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

Eigen::Vector3d V3(const float* a) { return Eigen::Vector3d(a[0], a[1], a[2]); }

plant::JointVector J12(const float (&a)[12]) {
  plant::JointVector v;
  for (int j = 0; j < 12; ++j) v(j) = a[j];
  return v;
}

// Index of the latest event at or before (strictly_before: before) each sample's time, -1
// before the first.
template <typename Msg>
std::vector<long> Match(const std::vector<logs::Stamped<leg_control_data_lcmt>>& base,
                        const std::vector<logs::Stamped<Msg>>& other, bool strictly_before) {
  std::vector<long> idx(base.size(), -1);
  long j = -1;
  for (std::size_t i = 0; i < base.size(); ++i) {
    const std::int64_t ts = base[i].timestamp_us - (strictly_before ? 1 : 0);
    while (j + 1 < static_cast<long>(other.size()) &&
           other[static_cast<std::size_t>(j + 1)].timestamp_us <= ts)
      ++j;
    idx[i] = j;
  }
  return idx;
}

double Rms(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  double s = 0.0;
  for (double x : v) s += x * x;
  return std::sqrt(s / static_cast<double>(v.size()));
}

double MaxAbs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

void CheckPositive(double v, const char* name) {
  if (!std::isfinite(v) || v <= 0.0)
    throw common::ConfigError("log analysis options", name, "must be finite and > 0");
}

void Track(const plant::RobotModel& model, const LandingAnalysis& a, const solvers::LandingPlan& plan,
           const LogAnalysisOptions& o, PlanTracking* out) {
  const int n_int = static_cast<int>(plan.f.cols());
  int k_td = -1;
  for (int k = 0; k < n_int && k_td < 0; ++k)
    for (int leg = 0; leg < plant::kNumLegs; ++leg)
      if (plan.f(3 * leg + 2, k) > o.plan_contact_force) {
        k_td = k;
        break;
      }
  if (k_td < 0 || !std::isfinite(a.touchdown) || !std::isfinite(a.fall.rpy.z())) return;
  (void)model;
  const LogSeries& s = a.series;
  out->available = true;
  out->t_plan_touchdown = plan.t[static_cast<std::size_t>(k_td)];
  const double dyaw = a.fall.rpy.z() - plan.x(5, k_td);
  const Eigen::Matrix3d Rz = plant::RotationFromEulerZYX<double>(Eigen::Vector3d(0, 0, dyaw));
  std::vector<double> eh, ev, ea, efz, ef;
  for (int k = k_td; k < static_cast<int>(plan.x.cols()); ++k) {
    const double t = a.touchdown + plan.t[static_cast<std::size_t>(k)] - out->t_plan_touchdown;
    if (t > s.t.back()) break;
    // Latest log sample at or before t.
    const auto it = std::upper_bound(s.t.begin(), s.t.end(), t);
    if (it == s.t.begin()) continue;
    const std::size_t i = static_cast<std::size_t>(it - s.t.begin()) - 1;
    const double z = s.height_above_feet[i];
    const Eigen::Vector3d v_des = Rz * plan.x.col(k).segment<3>(9);
    const Eigen::Vector3d v = s.v_W[i];
    const double roll_des = plan.x(3, k), pitch_des = plan.x(4, k);
    double fz_des = 0.0, fz = 0.0;
    const bool has_f = k < n_int;
    for (int leg = 0; leg < plant::kNumLegs; ++leg) {
      if (!has_f) break;
      const Eigen::Vector3d f_des = Rz * plan.f.col(k).segment<3>(3 * leg);
      const Eigen::Vector3d f = s.grf_W[i][static_cast<std::size_t>(leg)];
      fz_des += f_des.z();
      fz += std::isfinite(f.z()) ? f.z() : 0.0;
      if (f_des.z() > o.plan_contact_force && f.allFinite()) ef.push_back((f_des - f).norm());
    }
    if (std::isfinite(z)) eh.push_back(plan.x(2, k) - z);
    if (v.allFinite()) ev.push_back((v_des - v).norm());
    if (s.rpy[i].allFinite())
      ea.push_back(std::max(std::abs(roll_des - s.rpy[i].x()), std::abs(pitch_des - s.rpy[i].y())));
    if (has_f) efz.push_back(fz_des - fz);
    out->rows.push_back({t, plan.x(2, k), z, v_des.x(), v.x(), v_des.y(), v.y(), v_des.z(), v.z(),
                         roll_des, s.rpy[i].x(), pitch_des, s.rpy[i].y(), has_f ? fz_des : kNan,
                         has_f ? fz : kNan});
  }
  out->knots_compared = static_cast<int>(out->rows.size());
  out->rms_height = Rms(eh);
  out->max_height = MaxAbs(eh);
  out->rms_velocity = Rms(ev);
  out->max_velocity = MaxAbs(ev);
  out->rms_attitude = Rms(ea);
  out->max_attitude = MaxAbs(ea);
  out->rms_force_z = Rms(efz);
  out->max_force_z = MaxAbs(efz);
  out->rms_force = Rms(ef);
}

}  // namespace

void LogAnalysisOptions::Validate() const {
  CheckPositive(qd_threshold, "qd_threshold");
  CheckPositive(accel_threshold, "accel_threshold");
  CheckPositive(force_threshold, "force_threshold");
  CheckPositive(settle_speed, "settle_speed");
  CheckPositive(settle_rate, "settle_rate");
  CheckPositive(settle_hold, "settle_hold");
  CheckPositive(final_window, "final_window");
  CheckPositive(plan_contact_force, "plan_contact_force");
  if (!std::isfinite(arm_time) || arm_time < 0.0)
    throw common::ConfigError("log analysis options", "arm_time", "must be finite and >= 0");
  if (!(saturation_fraction > 0.0 && saturation_fraction <= 1.0))
    throw common::ConfigError("log analysis options", "saturation_fraction", "must be in (0, 1]");
}

LandingAnalysis AnalyzeLanding(const plant::RobotModel& model, const logs::MiniCheetahLog& log,
                               const LogAnalysisOptions& o, const solvers::LandingPlan* plan) {
  o.Validate();
  if (log.leg_data.empty())
    throw common::ConfigError("LCM log", "leg_control_data", "no event: nothing to analyse");
  LandingAnalysis a;
  LogSeries& s = a.series;
  const std::size_t n = log.leg_data.size();
  const std::vector<long> est = Match(log.leg_data, log.estimator, false);
  // The command in effect while the sample was measured is the previous tick's: the controller
  // publishes each tick's command with the data it was computed from.
  const std::vector<long> cmd = Match(log.leg_data, log.leg_command, true);
  a.has_commands = !log.leg_command.empty();
  const plant::LegGeometry& g = model.legs;
  const Eigen::Vector3d nan3 = Eigen::Vector3d::Constant(kNan);

  // Per-sample series.
  for (std::size_t i = 0; i < n; ++i) {
    const leg_control_data_lcmt& d = log.leg_data[i].msg;
    s.t.push_back(log.Seconds(log.leg_data[i].timestamp_us));
    Eigen::Matrix3d R = Eigen::Matrix3d::Constant(kNan);
    if (est[i] >= 0) {
      const state_estimator_lcmt& e = log.estimator[static_cast<std::size_t>(est[i])].msg;
      s.p_W.push_back(V3(e.p));
      s.rpy.push_back(V3(e.rpy));
      s.v_W.push_back(V3(e.vWorld));
      s.omega_B.push_back(V3(e.omegaBody));
      R = plant::RotationFromEulerZYX<double>(s.rpy.back());
    } else {
      s.p_W.push_back(nan3);
      s.rpy.push_back(nan3);
      s.v_W.push_back(nan3);
      s.omega_B.push_back(nan3);
    }
    const plant::JointVector q = J12(d.q), qd = J12(d.qd), tau = J12(d.tau_est);
    plant::JointVector qd_des = plant::JointVector::Zero();
    if (cmd[i] >= 0) qd_des = J12(log.leg_command[static_cast<std::size_t>(cmd[i])].msg.qd_des);
    s.tau_est.push_back(tau);
    s.qd_error.push_back(qd - qd_des);
    std::array<Eigen::Vector3d, plant::kNumLegs> f{}, foot{};
    for (int leg = 0; leg < plant::kNumLegs; ++leg) {
      const Eigen::Vector3d ql = q.segment<3>(3 * leg);
      const Eigen::Matrix3d J = plant::FootJacobianInBody<double>(g, leg, ql);
      const std::size_t l = static_cast<std::size_t>(leg);
      if (std::abs(J.determinant()) < 1e-6 || !tau.allFinite()) {
        f[l] = nan3;
      } else {
        const Eigen::Vector3d f_B = -J.transpose().partialPivLu().solve(tau.segment<3>(3 * leg));
        f[l] = R.allFinite() ? Eigen::Vector3d(R * f_B) : nan3;
      }
      const Eigen::Vector3d p_B = plant::FootPositionInBody<double>(g, leg, ql);
      foot[l] = R.allFinite() ? Eigen::Vector3d(R * p_B) : nan3;
    }
    s.grf_W.push_back(f);
    s.foot_W.push_back(foot);
  }
  const double t_arm = s.t.front() + o.arm_time;

  // Touchdowns.
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    const std::size_t l = static_cast<std::size_t>(leg);
    a.touchdown_encoder[l] = a.touchdown_torque[l] = kNan;
    for (std::size_t i = 0; i < n; ++i) {
      if (s.t[i] < t_arm) continue;
      if (std::isnan(a.touchdown_encoder[l]) &&
          s.qd_error[i].segment<3>(3 * leg).cwiseAbs().maxCoeff() > o.qd_threshold) {
        // Back to where the joint rates started to jump.
        // accel(m): the jump of the leg's joint rates from sample m-1 to m over their interval.
        auto accel = [&](std::size_t m) {
          const double dt = s.t[m] - s.t[m - 1];
          const plant::JointVector qd1 = J12(log.leg_data[m].msg.qd), qd0 = J12(log.leg_data[m - 1].msg.qd);
          return (qd1 - qd0).segment<3>(3 * leg).cwiseAbs().maxCoeff() / dt;
        };
        std::size_t k = i;
        while (k >= 1 && s.t[k - 1] >= t_arm && accel(k) > o.accel_threshold) --k;
        // k is the last sample before the rates jumped: the first one showing the impact follows.
        a.touchdown_encoder[l] = s.t[k < i ? k + 1 : i];
      }
      const Eigen::Vector3d& f = s.grf_W[i][l];
      if (std::isnan(a.touchdown_torque[l]) && f.allFinite() && f.z() > o.force_threshold)
        a.touchdown_torque[l] = s.t[i];
    }
  }
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    const double td = a.touchdown_encoder[static_cast<std::size_t>(leg)];
    if (std::isfinite(td) && (a.first_leg < 0 || td < a.touchdown)) {
      a.touchdown = td;
      a.first_leg = leg;
    }
  }
  if (a.first_leg < 0) {
    for (int leg = 0; leg < plant::kNumLegs; ++leg) {
      const double td = a.touchdown_torque[static_cast<std::size_t>(leg)];
      if (std::isfinite(td) && (a.first_leg < 0 || td < a.touchdown)) {
        a.touchdown = td;
        a.first_leg = leg;
      }
    }
  }
  auto touched = [&](int leg, double t) {
    const std::size_t l = static_cast<std::size_t>(leg);
    const double te = a.touchdown_encoder[l], tt = a.touchdown_torque[l];
    return (std::isfinite(te) && t >= te) || (std::isfinite(tt) && t >= tt);
  };

  // Height above the feet that touched.
  s.height_above_feet.assign(n, kNan);
  for (std::size_t i = 0; i < n; ++i) {
    double sum = 0.0;
    int count = 0;
    for (int leg = 0; leg < plant::kNumLegs; ++leg) {
      const Eigen::Vector3d& foot = s.foot_W[i][static_cast<std::size_t>(leg)];
      if (touched(leg, s.t[i]) && foot.allFinite()) {
        sum += -foot.z();
        ++count;
      }
    }
    if (count > 0) s.height_above_feet[i] = sum / count;
  }

  // Falling condition.
  const auto td_it = std::isfinite(a.touchdown) ? std::lower_bound(s.t.begin(), s.t.end(), a.touchdown)
                                                 : s.t.end();
  if (td_it != s.t.end()) {
    // The last sample before the one showing the impact: the state the robot fell in with (the
    // impact changes the velocities within one sample).
    const std::size_t i_td = static_cast<std::size_t>(td_it - s.t.begin());
    const std::size_t i = i_td > 0 ? i_td - 1 : 0;
    FallingCondition& fc = a.fall;
    fc.t = s.t[i];
    fc.p_W = s.p_W[i];
    fc.rpy = s.rpy[i];
    fc.v_W = s.v_W[i];
    fc.omega_B = s.omega_B[i];
    if (fc.rpy.allFinite())
      fc.v_B = plant::RotationFromEulerZYX<double>(fc.rpy).transpose() * fc.v_W;
    fc.height_above_feet = -s.foot_W[i][static_cast<std::size_t>(a.first_leg)].z();
    // Frozen: the estimator output identical over every sample up to touchdown.
    bool frozen = i >= 10 && est[0] >= 0;
    for (std::size_t k = 1; k <= i && frozen; ++k)
      frozen = s.p_W[k] == s.p_W[0] && s.v_W[k] == s.v_W[0] && s.rpy[k] == s.rpy[0];
    fc.estimate_frozen = frozen;
  }

  // Torques.
  const double dt_nominal = n > 1 ? (s.t.back() - s.t.front()) / static_cast<double>(n - 1) : 0.0;
  for (int j = 0; j < plant::kNumJoints; ++j) {
    JointTorqueStats& js = a.joints[static_cast<std::size_t>(j)];
    js.limit = model.Joint(j).torque_limit;
    for (std::size_t i = 0; i < n; ++i) {
      const double tau = std::abs(s.tau_est[i](j));
      if (!std::isfinite(tau)) continue;
      js.peak = std::max(js.peak, tau);
      if (tau >= o.saturation_fraction * js.limit) {
        const double dt = i + 1 < n ? s.t[i + 1] - s.t[i] : dt_nominal;
        js.time_saturated += dt;
      }
    }
  }

  // Forces, heights, attitude through the landing.
  for (std::size_t i = 0; i < n; ++i) {
    double fz = 0.0;
    for (int leg = 0; leg < plant::kNumLegs; ++leg) {
      const Eigen::Vector3d& f = s.grf_W[i][static_cast<std::size_t>(leg)];
      if (!f.allFinite()) continue;
      if (touched(leg, s.t[i])) {
        a.peak_grf[static_cast<std::size_t>(leg)] = std::max(a.peak_grf[static_cast<std::size_t>(leg)], f.norm());
        fz += f.z();
      }
    }
    a.peak_total_grf_z = std::max(a.peak_total_grf_z, fz);
    if (!std::isfinite(a.touchdown) || s.t[i] < a.touchdown) continue;
    auto fmin = [](double& slot, double v) {
      if (std::isfinite(v)) slot = std::isnan(slot) ? v : std::min(slot, v);
    };
    fmin(a.min_height_above_feet, s.height_above_feet[i]);
    fmin(a.min_estimated_height, s.p_W[i].z());
    if (s.rpy[i].allFinite()) {
      const double tilt = std::max(std::abs(s.rpy[i].x()), std::abs(s.rpy[i].y()));
      a.max_tilt = std::isnan(a.max_tilt) ? tilt : std::max(a.max_tilt, tilt);
    }
  }
  a.duration = s.t.back() - s.t.front();

  // Settle time: the trailing at-rest interval.
  if (std::isfinite(a.touchdown)) {
    long start = -1;
    for (long i = static_cast<long>(n) - 1; i >= 0; --i) {
      const std::size_t k = static_cast<std::size_t>(i);
      if (s.t[k] < a.touchdown) break;
      const bool rest = s.v_W[k].allFinite() && s.omega_B[k].allFinite() &&
                        s.v_W[k].norm() < o.settle_speed && s.omega_B[k].norm() < o.settle_rate;
      if (!rest) break;
      start = i;
    }
    if (start >= 0 && s.t.back() - s.t[static_cast<std::size_t>(start)] >= o.settle_hold)
      a.settle_time = s.t[static_cast<std::size_t>(start)];
  }
  {
    double h = 0.0, z = 0.0;
    Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
    int nh = 0, nz = 0, nr = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (s.t[i] < s.t.back() - o.final_window) continue;
      if (std::isfinite(s.height_above_feet[i])) h += s.height_above_feet[i], ++nh;
      if (std::isfinite(s.p_W[i].z())) z += s.p_W[i].z(), ++nz;
      if (s.rpy[i].allFinite()) rpy += s.rpy[i], ++nr;
    }
    if (nh > 0) a.final_height_above_feet = h / nh;
    if (nz > 0) a.final_estimated_height = z / nz;
    if (nr > 0) a.final_rpy = rpy / nr;
  }
  if (plan != nullptr) Track(model, a, *plan, o, &a.plan);
  return a;
}

std::vector<FootAngleRow> FootAngleRows(const plant::RobotModel& model,
                                        const logs::MiniCheetahLog& log,
                                        const LandingAnalysis& a) {
  (void)log;
  std::vector<FootAngleRow> rows;
  const plant::SrbmParams srbm = plant::MakeSrbmParams(model);
  const LogSeries& s = a.series;
  if (!a.fall.rpy.allFinite() || !a.fall.v_B.allFinite()) return rows;
  for (int leg = 0; leg < plant::kNumLegs; ++leg) {
    const double td = a.touchdown_encoder[static_cast<std::size_t>(leg)];
    if (!std::isfinite(td)) continue;
    const auto it = std::lower_bound(s.t.begin(), s.t.end(), td);
    if (it == s.t.end()) continue;
    const std::size_t i = static_cast<std::size_t>(it - s.t.begin());
    if (!s.rpy[i].allFinite()) continue;
    const Eigen::Matrix3d R = plant::RotationFromEulerZYX<double>(s.rpy[i]);
    FootAngleRow r;
    r.leg = leg;
    r.rpy = a.fall.rpy;
    r.v_B = a.fall.v_B;
    r.touchdown_t = td;
    // foot_W is foot - B origin in world axes; the hip is R * hip_in_body from the B origin.
    r.p_rel = s.foot_W[i][static_cast<std::size_t>(leg)] - R * srbm.hip_in_body[static_cast<std::size_t>(leg)];
    rows.push_back(r);
  }
  return rows;
}

}  // namespace landkit::analyses

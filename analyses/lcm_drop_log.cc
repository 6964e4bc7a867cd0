#include "analyses/lcm_drop_log.h"

#include <cmath>
#include <fstream>

#include <Eigen/Geometry>

#include "plant/leg_kinematics.h"
#include "toolkit/common/error.h"

namespace landkit::analyses {
namespace {

template <std::size_t N>
void Put(float (&dst)[N], std::size_t offset, const Eigen::Vector3d& v) {
  for (int a = 0; a < 3; ++a) dst[offset + static_cast<std::size_t>(a)] = static_cast<float>(v(a));
}

void PutJoints(float (&dst)[12], const plant::JointVector& v) {
  for (int j = 0; j < plant::kNumJoints; ++j) dst[j] = static_cast<float>(v(j));
}

}  // namespace

TickRecorder::TickRecorder(plant::Controller& inner, std::size_t max_ticks) : inner_(inner) {
  ticks_.reserve(max_ticks);
}

void TickRecorder::Reset(const plant::ControllerInput& first) {
  ticks_.clear();
  dropped_ = 0;
  inner_.Reset(first);
}

plant::ControllerOutput TickRecorder::Tick(const plant::ControllerInput& in) noexcept {
  plant::ControllerOutput out = inner_.Tick(in);
  if (ticks_.size() < ticks_.capacity()) {
    ticks_.push_back({in, out.command});
  } else {
    ++dropped_;
  }
  return out;
}

logs::MiniCheetahLog MakeDropLcmLog(const plant::RobotModel& model,
                                    const std::vector<TickRecorder::RecordedTick>& ticks,
                                    const std::vector<plant::JointVector>& applied_torque,
                                    int control_divider) {
  logs::MiniCheetahLog log;
  const plant::LegGeometry& g = model.legs;
  for (std::size_t k = 0; k < ticks.size(); ++k) {
    const plant::ControllerInput& in = ticks[k].input;
    const plant::JointCommand& cmd = ticks[k].command;
    const std::int64_t ts = std::llround(in.t * 1e6);
    if (!log.leg_data.empty() && ts <= log.leg_data.back().timestamp_us) continue;

    logs::Stamped<leg_control_data_lcmt> d;
    d.timestamp_us = ts;
    PutJoints(d.msg.q, in.q);
    PutJoints(d.msg.qd, in.qd);
    for (int leg = 0; leg < plant::kNumLegs; ++leg) {
      const Eigen::Vector3d q = in.q.segment<3>(3 * leg);
      const Eigen::Vector3d qd = in.qd.segment<3>(3 * leg);
      const Eigen::Vector3d p = plant::FootPositionInBody<double>(g, leg, q) - g.abad_in_body[leg];
      const Eigen::Vector3d v = plant::FootJacobianInBody<double>(g, leg, q) * qd;
      Put(d.msg.p, 3 * static_cast<std::size_t>(leg), p);
      Put(d.msg.v, 3 * static_cast<std::size_t>(leg), v);
    }
    // The torque applied over the step that ended at this tick's time.
    const long step = static_cast<long>(k) * control_divider - 1;
    plant::JointVector tau = plant::JointVector::Zero();
    if (step >= 0 && static_cast<std::size_t>(step) < applied_torque.size())
      tau = applied_torque[static_cast<std::size_t>(step)];
    PutJoints(d.msg.tau_est, tau);
    log.leg_data.push_back(d);

    logs::Stamped<leg_control_command_lcmt> c;
    c.timestamp_us = ts;
    c.msg = leg_control_command_lcmt{};
    PutJoints(c.msg.tau_ff, cmd.tau_ff);
    PutJoints(c.msg.q_des, cmd.q_des);
    PutJoints(c.msg.qd_des, cmd.qd_des);
    PutJoints(c.msg.kp_joint, cmd.kp);
    PutJoints(c.msg.kd_joint, cmd.kd);
    for (int i = 0; i < 12; ++i)
      c.msg.f_ff[i] = c.msg.p_des[i] = c.msg.v_des[i] = c.msg.kp_cartesian[i] =
          c.msg.kd_cartesian[i] = 0.0f;
    log.leg_command.push_back(c);

    logs::Stamped<state_estimator_lcmt> s;
    s.timestamp_us = ts;
    const plant::BodyState& b = in.body;
    Put(s.msg.p, 0, b.p_W);
    Put(s.msg.vWorld, 0, b.v_W);
    Put(s.msg.vBody, 0, b.R_WB.transpose() * b.v_W);
    Put(s.msg.rpy, 0, b.rpy);
    Put(s.msg.omegaBody, 0, b.omega_B);
    Put(s.msg.omegaWorld, 0, b.R_WB * b.omega_B);
    const Eigen::Quaterniond quat(b.R_WB);
    s.msg.quat[0] = static_cast<float>(quat.w());
    s.msg.quat[1] = static_cast<float>(quat.x());
    s.msg.quat[2] = static_cast<float>(quat.y());
    s.msg.quat[3] = static_cast<float>(quat.z());
    log.estimator.push_back(s);
  }
  if (!log.leg_data.empty()) log.t0_us = log.leg_data.front().timestamp_us;
  return log;
}

void CheckLcmLogWritable(const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw common::ConfigError("--lcm-log", path.string(), "cannot create the file");
}

std::size_t WriteDropLcmLog(const std::filesystem::path& path, const plant::RobotModel& model,
                            const TickRecorder& recorder, const ClosedLoopResult& result,
                            int control_divider) {
  if (recorder.dropped() > 0)
    throw common::ConfigError(path.string(), "--lcm-log",
                              std::to_string(recorder.dropped()) + " control ticks not recorded");
  std::vector<plant::JointVector> applied;
  applied.reserve(result.record.samples.size());
  for (const sim::RunSample& s : result.record.samples) applied.push_back(s.tau_applied);
  const logs::MiniCheetahLog log = MakeDropLcmLog(model, recorder.ticks(), applied, control_divider);
  logs::WriteMiniCheetahLog(path, log);
  return log.leg_data.size() + log.leg_command.size() + log.estimator.size();
}

}  // namespace landkit::analyses

#include "toolkit/logs/csv_export.h"

#include <charconv>

#include "toolkit/common/csv_writer.h"

namespace landkit::logs {
namespace {

constexpr const char* kLeg[4] = {"fr", "fl", "hr", "hl"};
constexpr const char* kJoint[3] = {"abad", "hip", "knee"};
constexpr const char* kAxis[3] = {"x", "y", "z"};

void PerJoint(std::vector<std::string>& c, const std::string& field) {
  for (const char* l : kLeg)
    for (const char* j : kJoint) c.push_back(field + "_" + l + "_" + j);
}
void PerFoot(std::vector<std::string>& c, const std::string& field) {
  for (const char* l : kLeg)
    for (const char* a : kAxis) c.push_back(field + "_" + l + "_" + a);
}
void Xyz(std::vector<std::string>& c, const std::string& field) {
  for (const char* a : kAxis) c.push_back(field + "_" + a);
}

std::string FloatText(float v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

template <std::size_t N>
void Append(std::vector<common::CsvCell>& row, const float (&a)[N]) {
  for (float v : a) row.emplace_back(FloatText(v));
}

template <typename Msg, typename Fill>
std::size_t WriteRows(const std::filesystem::path& path, const MiniCheetahLog& log, Channel c,
                      const std::vector<Stamped<Msg>>& events, Fill fill) {
  common::CsvWriter w(path, ChannelCsvColumns(c), common::CsvKind::kTimeSeries);
  std::vector<common::CsvCell> row;
  for (const Stamped<Msg>& e : events) {
    row.clear();
    row.emplace_back(log.Seconds(e.timestamp_us));
    row.emplace_back(std::int64_t{e.timestamp_us});
    fill(row, e.msg);
    w.WriteRow(row);
  }
  w.Close();
  return w.rows_written();
}

}  // namespace

std::vector<std::string> ChannelCsvColumns(Channel c) {
  std::vector<std::string> cols = {"t", "timestamp_us"};
  switch (c) {
    case Channel::kLegControlData:
      PerJoint(cols, "q");
      PerJoint(cols, "qd");
      PerFoot(cols, "p");
      PerFoot(cols, "v");
      PerJoint(cols, "tau_est");
      break;
    case Channel::kLegControlCommand:
      PerJoint(cols, "tau_ff");
      PerFoot(cols, "f_ff");
      PerJoint(cols, "q_des");
      PerJoint(cols, "qd_des");
      PerFoot(cols, "p_des");
      PerFoot(cols, "v_des");
      PerFoot(cols, "kp_cartesian");
      PerFoot(cols, "kd_cartesian");
      PerJoint(cols, "kp_joint");
      PerJoint(cols, "kd_joint");
      break;
    case Channel::kStateEstimator:
      Xyz(cols, "p");
      Xyz(cols, "v_world");
      Xyz(cols, "v_body");
      cols.insert(cols.end(), {"roll", "pitch", "yaw"});
      Xyz(cols, "omega_body");
      Xyz(cols, "omega_world");
      cols.insert(cols.end(), {"quat_w", "quat_x", "quat_y", "quat_z"});
      break;
  }
  return cols;
}

std::size_t WriteChannelCsv(const std::filesystem::path& path, const MiniCheetahLog& log, Channel c) {
  switch (c) {
    case Channel::kLegControlData:
      return WriteRows(path, log, c, log.leg_data, [](auto& row, const leg_control_data_lcmt& m) {
        Append(row, m.q);
        Append(row, m.qd);
        Append(row, m.p);
        Append(row, m.v);
        Append(row, m.tau_est);
      });
    case Channel::kLegControlCommand:
      return WriteRows(path, log, c, log.leg_command, [](auto& row, const leg_control_command_lcmt& m) {
        Append(row, m.tau_ff);
        Append(row, m.f_ff);
        Append(row, m.q_des);
        Append(row, m.qd_des);
        Append(row, m.p_des);
        Append(row, m.v_des);
        Append(row, m.kp_cartesian);
        Append(row, m.kd_cartesian);
        Append(row, m.kp_joint);
        Append(row, m.kd_joint);
      });
    case Channel::kStateEstimator:
      return WriteRows(path, log, c, log.estimator, [](auto& row, const state_estimator_lcmt& m) {
        Append(row, m.p);
        Append(row, m.vWorld);
        Append(row, m.vBody);
        Append(row, m.rpy);
        Append(row, m.omegaBody);
        Append(row, m.omegaWorld);
        Append(row, m.quat);
      });
  }
  return 0;
}

}  // namespace landkit::logs

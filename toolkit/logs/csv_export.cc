#include "toolkit/logs/csv_export.h"

#include <charconv>
#include <span>

#include "plant/robot_model.h"
#include "toolkit/common/csv_writer.h"

namespace landkit::logs {
namespace {

constexpr const char* kJoint[3] = {"abad", "hip", "knee"};
constexpr const char* kAxis[3] = {"x", "y", "z"};

// How a message array maps to columns.
enum class Layout {
  kPerJoint,  // 12 values: <field>_<leg>_<joint>
  kPerFoot,   // 12 values: <field>_<leg>_<axis>
  kXyz,       // 3 values: <field>_<axis>
  kRpy,       // 3 values: roll, pitch, yaw (no field prefix)
  kQuat,      // 4 values: <field>_w, _x, _y, _z
};

// One array of a message: its column stem, layout and where it lives. The column names and the
// row cells both come from this one list, so they cannot drift apart.
template <typename Msg>
struct Field {
  const char* name;
  Layout layout;
  std::span<const float> (*values)(const Msg&);
};

template <typename T>
struct MemberOf;
template <typename C, typename M>
struct MemberOf<M C::*> {
  using type = C;
};
// The float array `Member` of a message, as a span.
template <auto Member>
std::span<const float> Values(const typename MemberOf<decltype(Member)>::type& m) {
  return m.*Member;
}

const Field<leg_control_data_lcmt> kLegDataFields[] = {
    {"q", Layout::kPerJoint, &Values<&leg_control_data_lcmt::q>},
    {"qd", Layout::kPerJoint, &Values<&leg_control_data_lcmt::qd>},
    {"p", Layout::kPerFoot, &Values<&leg_control_data_lcmt::p>},
    {"v", Layout::kPerFoot, &Values<&leg_control_data_lcmt::v>},
    {"tau_est", Layout::kPerJoint, &Values<&leg_control_data_lcmt::tau_est>},
};
const Field<leg_control_command_lcmt> kLegCommandFields[] = {
    {"tau_ff", Layout::kPerJoint, &Values<&leg_control_command_lcmt::tau_ff>},
    {"f_ff", Layout::kPerFoot, &Values<&leg_control_command_lcmt::f_ff>},
    {"q_des", Layout::kPerJoint, &Values<&leg_control_command_lcmt::q_des>},
    {"qd_des", Layout::kPerJoint, &Values<&leg_control_command_lcmt::qd_des>},
    {"p_des", Layout::kPerFoot, &Values<&leg_control_command_lcmt::p_des>},
    {"v_des", Layout::kPerFoot, &Values<&leg_control_command_lcmt::v_des>},
    {"kp_cartesian", Layout::kPerFoot, &Values<&leg_control_command_lcmt::kp_cartesian>},
    {"kd_cartesian", Layout::kPerFoot, &Values<&leg_control_command_lcmt::kd_cartesian>},
    {"kp_joint", Layout::kPerJoint, &Values<&leg_control_command_lcmt::kp_joint>},
    {"kd_joint", Layout::kPerJoint, &Values<&leg_control_command_lcmt::kd_joint>},
};
const Field<state_estimator_lcmt> kEstimatorFields[] = {
    {"p", Layout::kXyz, &Values<&state_estimator_lcmt::p>},
    {"v_world", Layout::kXyz, &Values<&state_estimator_lcmt::vWorld>},
    {"v_body", Layout::kXyz, &Values<&state_estimator_lcmt::vBody>},
    {"rpy", Layout::kRpy, &Values<&state_estimator_lcmt::rpy>},
    {"omega_body", Layout::kXyz, &Values<&state_estimator_lcmt::omegaBody>},
    {"omega_world", Layout::kXyz, &Values<&state_estimator_lcmt::omegaWorld>},
    {"quat", Layout::kQuat, &Values<&state_estimator_lcmt::quat>},
};

void AddColumns(std::vector<std::string>& c, const std::string& field, Layout layout) {
  switch (layout) {
    case Layout::kPerJoint:
      for (const char* l : plant::kLegNames)
        for (const char* j : kJoint) c.push_back(field + "_" + l + "_" + j);
      return;
    case Layout::kPerFoot:
      for (const char* l : plant::kLegNames)
        for (const char* a : kAxis) c.push_back(field + "_" + l + "_" + a);
      return;
    case Layout::kXyz:
      for (const char* a : kAxis) c.push_back(field + "_" + a);
      return;
    case Layout::kRpy:
      c.insert(c.end(), {"roll", "pitch", "yaw"});
      return;
    case Layout::kQuat:
      for (const char* a : {"w", "x", "y", "z"}) c.push_back(field + "_" + a);
      return;
  }
}

template <typename Msg, std::size_t N>
std::vector<std::string> Columns(const Field<Msg> (&fields)[N]) {
  std::vector<std::string> cols = {"t", "timestamp_us"};
  for (const Field<Msg>& f : fields) AddColumns(cols, f.name, f.layout);
  return cols;
}

std::string FloatText(float v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

template <typename Msg, std::size_t N>
std::size_t WriteRows(const std::filesystem::path& path, const MiniCheetahLog& log,
                      const std::vector<Stamped<Msg>>& events, const Field<Msg> (&fields)[N]) {
  common::CsvWriter w(path, Columns(fields), common::CsvKind::kTimeSeries);
  std::vector<common::CsvCell> row;
  for (const Stamped<Msg>& e : events) {
    row.clear();
    row.emplace_back(log.Seconds(e.timestamp_us));
    row.emplace_back(std::int64_t{e.timestamp_us});
    for (const Field<Msg>& f : fields)
      for (float v : f.values(e.msg)) row.emplace_back(FloatText(v));
    w.WriteRow(row);
  }
  w.Close();
  return w.rows_written();
}

}  // namespace

std::vector<std::string> ChannelCsvColumns(Channel c) {
  switch (c) {
    case Channel::kLegControlData: return Columns(kLegDataFields);
    case Channel::kLegControlCommand: return Columns(kLegCommandFields);
    case Channel::kStateEstimator: return Columns(kEstimatorFields);
  }
  return {};
}

std::size_t WriteChannelCsv(const std::filesystem::path& path, const MiniCheetahLog& log, Channel c) {
  switch (c) {
    case Channel::kLegControlData: return WriteRows(path, log, log.leg_data, kLegDataFields);
    case Channel::kLegControlCommand: return WriteRows(path, log, log.leg_command, kLegCommandFields);
    case Channel::kStateEstimator: return WriteRows(path, log, log.estimator, kEstimatorFields);
  }
  return 0;
}

}  // namespace landkit::logs

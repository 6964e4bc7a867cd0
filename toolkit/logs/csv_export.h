// CSV export of the decoded Mini Cheetah channels: one file per channel, `t` first (s since the
// log's first decoded event), then `timestamp_us` (the event's raw timestamp, for joining with
// other tools), then every field of the message with snake_case names:
//   per joint  <field>_<leg>_<joint>   leg fr fl hr hl, joint abad hip knee   (q, qd, tau_est,
//              tau_ff, q_des, qd_des, kp_joint, kd_joint)
//   per foot   <field>_<leg>_<axis>    axis x y z                              (p, v, f_ff, p_des,
//              v_des, kp_cartesian, kd_cartesian)
//   estimator  p_x.., v_world_x.., v_body_x.., roll pitch yaw, omega_body_x.., omega_world_x..,
//              quat_w quat_x quat_y quat_z
// Values are the logged single-precision floats in their shortest round-trip form.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "toolkit/logs/mini_cheetah_log.h"

namespace landkit::logs {

// Column names of a channel's CSV, in order.
std::vector<std::string> ChannelCsvColumns(Channel c);

// Writes the channel's CSV to `path` (parent directory must exist). Returns the rows written.
// Throws common::ConfigError on I/O errors.
std::size_t WriteChannelCsv(const std::filesystem::path& path, const MiniCheetahLog& log, Channel c);

}  // namespace landkit::logs

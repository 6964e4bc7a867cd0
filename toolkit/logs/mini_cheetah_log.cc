#include "toolkit/logs/mini_cheetah_log.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "toolkit/common/error.h"

namespace landkit::logs {
namespace {

template <std::size_t N>
std::size_t CountNonFinite(const float (&a)[N]) {
  std::size_t n = 0;
  for (float v : a) n += std::isfinite(v) ? 0 : 1;
  return n;
}

std::size_t NonFinite(const leg_control_data_lcmt& m) {
  return CountNonFinite(m.q) + CountNonFinite(m.qd) + CountNonFinite(m.p) + CountNonFinite(m.v) +
         CountNonFinite(m.tau_est);
}
std::size_t NonFinite(const leg_control_command_lcmt& m) {
  return CountNonFinite(m.tau_ff) + CountNonFinite(m.f_ff) + CountNonFinite(m.q_des) +
         CountNonFinite(m.qd_des) + CountNonFinite(m.p_des) + CountNonFinite(m.v_des) +
         CountNonFinite(m.kp_cartesian) + CountNonFinite(m.kd_cartesian) +
         CountNonFinite(m.kp_joint) + CountNonFinite(m.kd_joint);
}
std::size_t NonFinite(const state_estimator_lcmt& m) {
  return CountNonFinite(m.p) + CountNonFinite(m.vWorld) + CountNonFinite(m.vBody) +
         CountNonFinite(m.rpy) + CountNonFinite(m.omegaBody) + CountNonFinite(m.omegaWorld) +
         CountNonFinite(m.quat);
}

// Decodes `e` into `out` (appending) if its payload is a valid Msg with a timestamp after the
// channel's previous one; counts the reason otherwise.
template <typename Msg>
void DecodeInto(const RawEvent& e, std::vector<Stamped<Msg>>& out, ChannelReport& r) {
  const std::size_t expected = static_cast<std::size_t>(Msg().getEncodedSize());
  if (e.data.size() >= 8 &&
      ReadBigEndian64(e.data.data()) != static_cast<std::uint64_t>(Msg::getHash())) {
    ++r.wrong_fingerprint;
    return;
  }
  if (e.data.size() != expected) {
    ++r.bad_size;
    return;
  }
  Stamped<Msg> s;
  s.timestamp_us = e.timestamp_us;
  if (s.msg.decode(e.data.data(), 0, static_cast<int>(e.data.size())) != static_cast<int>(expected)) {
    ++r.bad_size;  // cannot happen for a fixed-size type of the right size; counted if it does
    return;
  }
  if (!out.empty() && s.timestamp_us <= out.back().timestamp_us) {
    ++r.out_of_order;
    return;
  }
  r.non_finite_values += NonFinite(s.msg);
  ++r.decoded;
  out.push_back(s);
}

std::string Plural(std::size_t n, const char* what) {
  return std::to_string(n) + " " + what;
}

}  // namespace

const char* ChannelName(Channel c) { return common::EnumName(kChannelNames, c); }

std::uint64_t ChannelFingerprint(Channel c) {
  switch (c) {
    case Channel::kLegControlData: return kLegControlDataFingerprint;
    case Channel::kLegControlCommand: return kLegControlCommandFingerprint;
    case Channel::kStateEstimator: return kStateEstimatorFingerprint;
  }
  return 0;
}

std::size_t ChannelMessageSize(Channel c) {
  switch (c) {
    case Channel::kLegControlData: return static_cast<std::size_t>(leg_control_data_lcmt().getEncodedSize());
    case Channel::kLegControlCommand: return static_cast<std::size_t>(leg_control_command_lcmt().getEncodedSize());
    case Channel::kStateEstimator: return static_cast<std::size_t>(state_estimator_lcmt().getEncodedSize());
  }
  return 0;
}

std::size_t LogReadReport::Defects() const {
  std::size_t n = scan.garbage_regions + scan.bad_headers + scan.unterminated + scan.truncated;
  for (const ChannelReport& c : channels) n += c.wrong_fingerprint + c.bad_size + c.out_of_order;
  return n;
}

std::size_t LogReadReport::UnknownChannelEvents() const {
  std::size_t n = 0;
  for (const auto& [name, count] : unknown_channels) n += count;
  return n;
}

std::string LogReadReport::Warning() const {
  std::vector<std::string> parts;
  if (scan.garbage_regions > 0)
    parts.push_back(Plural(scan.garbage_regions, "region(s) of bytes that are not events") + " (" +
                    std::to_string(scan.garbage_bytes) + " bytes skipped)");
  if (scan.bad_headers > 0) parts.push_back(Plural(scan.bad_headers, "event(s) with a corrupt header"));
  if (scan.unterminated > 0)
    parts.push_back(Plural(scan.unterminated, "event(s) followed by bytes that are not an event (skipped: possibly corrupted)"));
  if (scan.truncated > 0) parts.push_back("the last event is truncated");
  for (int i = 0; i < kNumChannels; ++i) {
    const ChannelReport& c = channels[static_cast<std::size_t>(i)];
    const std::string name = ChannelName(static_cast<Channel>(i));
    if (c.wrong_fingerprint > 0)
      parts.push_back(name + ": " + Plural(c.wrong_fingerprint, "event(s) with a wrong fingerprint"));
    if (c.bad_size > 0)
      parts.push_back(name + ": " + Plural(c.bad_size, "event(s) with a payload of the wrong size") +
                      " (expected " + std::to_string(ChannelMessageSize(static_cast<Channel>(i))) +
                      " bytes)");
    if (c.out_of_order > 0)
      parts.push_back(name + ": " + Plural(c.out_of_order, "event(s) not later than the previous one"));
    if (c.non_finite_values > 0)
      parts.push_back(name + ": " + Plural(c.non_finite_values, "non-finite value(s) (kept)"));
  }
  if (!unknown_channels.empty()) {
    std::ostringstream s;
    s << "other channels skipped:";
    for (const auto& [name, count] : unknown_channels) s << " " << name << " (" << count << ")";
    parts.push_back(s.str());
  }
  std::string out;
  for (const std::string& p : parts) out += (out.empty() ? "" : "; ") + p;
  return out;
}

MiniCheetahLog DecodeMiniCheetahLog(std::span<const std::uint8_t> bytes) {
  MiniCheetahLog log;
  const ScanResult scan = ScanEventLog(bytes);
  log.report.scan = scan.stats;
  auto& ch = log.report.channels;
  for (const RawEvent& e : scan.events) {
    if (e.channel == ChannelName(Channel::kLegControlData))
      DecodeInto(e, log.leg_data, ch[0]);
    else if (e.channel == ChannelName(Channel::kLegControlCommand))
      DecodeInto(e, log.leg_command, ch[1]);
    else if (e.channel == ChannelName(Channel::kStateEstimator))
      DecodeInto(e, log.estimator, ch[2]);
    else
      ++log.report.unknown_channels[std::string(e.channel)];
  }
  bool any = false;
  auto first = [&](std::int64_t ts) {
    log.t0_us = any ? std::min(log.t0_us, ts) : ts;
    any = true;
  };
  if (!log.leg_data.empty()) first(log.leg_data.front().timestamp_us);
  if (!log.leg_command.empty()) first(log.leg_command.front().timestamp_us);
  if (!log.estimator.empty()) first(log.estimator.front().timestamp_us);
  return log;
}

MiniCheetahLog ReadMiniCheetahLog(const std::filesystem::path& path) {
  const std::string file = path.string();
  const MappedFile mapped(path);
  MiniCheetahLog log = DecodeMiniCheetahLog(mapped.bytes());
  if (log.report.scan.NoEvents()) {
    throw common::ConfigError(file, "", "not an LCM event log (no event found in " +
                                            std::to_string(mapped.bytes().size()) + " bytes)");
  }
  if (log.Empty()) {
    throw common::ConfigError(
        file, "",
        "no leg_control_data, leg_control_command or state_estimator event could be decoded (" +
            log.report.Warning() + ")");
  }
  return log;
}

void WriteMiniCheetahLog(const std::filesystem::path& path, const MiniCheetahLog& log) {
  EventLogWriter w(path);
  std::size_t i[3] = {0, 0, 0};
  const std::size_t n[3] = {log.leg_data.size(), log.leg_command.size(), log.estimator.size()};
  auto ts = [&](int c) -> std::int64_t {
    switch (c) {
      case 0: return log.leg_data[i[0]].timestamp_us;
      case 1: return log.leg_command[i[1]].timestamp_us;
      default: return log.estimator[i[2]].timestamp_us;
    }
  };
  while (i[0] < n[0] || i[1] < n[1] || i[2] < n[2]) {
    int pick = -1;
    for (int c = 0; c < 3; ++c)
      if (i[c] < n[c] && (pick < 0 || ts(c) < ts(pick))) pick = c;
    const Channel c = static_cast<Channel>(pick);
    std::vector<std::uint8_t> buf;
    if (pick == 0) buf = EncodeMessage(log.leg_data[i[0]].msg);
    else if (pick == 1) buf = EncodeMessage(log.leg_command[i[1]].msg);
    else buf = EncodeMessage(log.estimator[i[2]].msg);
    w.Write(ts(pick), ChannelName(c), buf);
    ++i[pick];
  }
  w.Close();
}

}  // namespace landkit::logs

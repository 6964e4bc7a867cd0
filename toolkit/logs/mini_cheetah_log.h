// The Mini Cheetah's LCM channels, decoded from an event log (event_log.h) with the message
// classes lcm-gen generates from lcm_types/*.lcm at build time, and written back.
//
// Channels (published at the 500 Hz control rate on the robot) and their message types:
//   leg_control_data     leg_control_data_lcmt     q, qd, p, v, tau_est      fingerprint 0x4fa4eeb480fbd94f
//   leg_control_command  leg_control_command_lcmt  tau_ff, f_ff, q_des, ...  fingerprint 0x277f792b531376cf
//   state_estimator      state_estimator_lcmt      p, vWorld, vBody, rpy, ... fingerprint 0x86530874c8755cb7
// Field meanings are in the .lcm files. Index = 3 * leg + joint, legs FR FL HR HL.
//
// Robust decoding: on top of the scanner's defects (garbage, bad headers, unterminated events,
// truncation), an event of a known channel is skipped and counted when its payload does not start with the
// type's fingerprint (wrong_fingerprint) or is not exactly the type's encoded size (bad_size:
// short or long payloads), or when its timestamp does not increase over the previous event of
// the same channel (out_of_order: time series must be strictly increasing). Events on other
// channels are skipped and counted per channel name (a robot log carries many more channels).
// Non-finite numbers inside a decoded message are kept (they may be real sensor faults) and
// counted. Report::Warning() lists every defect in one line.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "leg_control_command_lcmt.hpp"
#include "leg_control_data_lcmt.hpp"
#include "state_estimator_lcmt.hpp"
#include "toolkit/common/enum_names.h"
#include "toolkit/logs/event_log.h"

namespace landkit::logs {

enum class Channel : int { kLegControlData = 0, kLegControlCommand = 1, kStateEstimator = 2 };
inline constexpr int kNumChannels = 3;

inline constexpr std::uint64_t kLegControlDataFingerprint = 0x4fa4eeb480fbd94full;
inline constexpr std::uint64_t kLegControlCommandFingerprint = 0x277f792b531376cfull;
inline constexpr std::uint64_t kStateEstimatorFingerprint = 0x86530874c8755cb7ull;

// The LCM channel names the robot logs under; also the log export's CSV file names.
inline constexpr common::EnumSpelling<Channel> kChannelNames[] = {
    {Channel::kLegControlData, "leg_control_data"},
    {Channel::kLegControlCommand, "leg_control_command"},
    {Channel::kStateEstimator, "state_estimator"},
};
const char* ChannelName(Channel c);
// The documented fingerprint of the channel's type.
std::uint64_t ChannelFingerprint(Channel c);
// Encoded size of the channel's message (fingerprint included), bytes.
std::size_t ChannelMessageSize(Channel c);

template <typename Msg>
struct Stamped {
  std::int64_t timestamp_us = 0;  // the event's timestamp
  Msg msg;
};

struct ChannelReport {
  std::size_t decoded = 0;
  std::size_t wrong_fingerprint = 0;
  std::size_t bad_size = 0;
  std::size_t out_of_order = 0;
  std::size_t non_finite_values = 0;  // kept, counted
};

struct LogReadReport {
  ScanStats scan;
  std::array<ChannelReport, kNumChannels> channels{};
  std::map<std::string, std::size_t> unknown_channels;  // channel name -> events
  // Events (or byte regions) skipped for a defect: garbage regions, bad headers, truncation,
  // wrong fingerprints, bad sizes, out-of-order events. Unknown channels are not defects.
  std::size_t Defects() const;
  std::size_t UnknownChannelEvents() const;
  // One line naming every defect and unknown channel with its count; empty when there are none.
  std::string Warning() const;
};

struct MiniCheetahLog {
  std::vector<Stamped<leg_control_data_lcmt>> leg_data;
  std::vector<Stamped<leg_control_command_lcmt>> leg_command;
  std::vector<Stamped<state_estimator_lcmt>> estimator;
  // Timestamp of the earliest decoded event of the three channels (t = 0 of exported time
  // series); 0 if none.
  std::int64_t t0_us = 0;
  LogReadReport report;
  bool Empty() const { return leg_data.empty() && leg_command.empty() && estimator.empty(); }
  // Seconds since t0_us.
  double Seconds(std::int64_t timestamp_us) const { return 1e-6 * double(timestamp_us - t0_us); }
};

// Decodes the three channels from a whole log file's bytes. Never throws except
// std::bad_alloc; never reads outside `bytes`.
MiniCheetahLog DecodeMiniCheetahLog(std::span<const std::uint8_t> bytes);

// Reads and decodes a log file. Throws common::ConfigError naming the file if it cannot be
// opened, holds no LCM event at all ("not an LCM event log"), or holds none of the three
// channels. A file with defects is read (see the report and its warning).
MiniCheetahLog ReadMiniCheetahLog(const std::filesystem::path& path);

// Writes the three channels in timestamp order (events of equal timestamps in the order
// leg_control_data, leg_control_command, state_estimator) through lcm::LogFile. Throws
// common::ConfigError on I/O errors.
void WriteMiniCheetahLog(const std::filesystem::path& path, const MiniCheetahLog& log);

// Encodes one message (fingerprint + big-endian fields) with the generated code.
template <typename Msg>
std::vector<std::uint8_t> EncodeMessage(const Msg& msg) {
  std::vector<std::uint8_t> buf(static_cast<std::size_t>(msg.getEncodedSize()));
  msg.encode(buf.data(), 0, static_cast<int>(buf.size()));
  return buf;
}

}  // namespace landkit::logs

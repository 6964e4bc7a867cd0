// toolkit/logs: the generated message types carry the Mini Cheetah's fingerprints; a written
// log reads back bit-exactly, through our scanner and through liblcm's lcm::LogFile alike;
// every kind of corruption is skipped, counted and named while the rest is read; files that are
// not LCM logs are rejected with a clear error; the CSV export has the documented columns.
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include "tests/common/enum_spelling_check.h"
#include "tests/toolkit/common/test_dir.h"
#include "tests/toolkit/logs/test_logs.h"
#include "toolkit/common/error.h"
#include "toolkit/logs/csv_export.h"
#include "toolkit/logs/event_log.h"
#include "toolkit/logs/mini_cheetah_log.h"

namespace landkit::logs {
namespace {

using landkit::testing::MakeRandomLog;
using landkit::testing::ReadBytes;
using landkit::testing::TempDir;
using landkit::testing::WriteBytes;

template <typename Msg>
bool SameBits(const Msg& a, const Msg& b) {
  return EncodeMessage(a) == EncodeMessage(b);
}

template <typename Msg>
void ExpectSame(const std::vector<Stamped<Msg>>& a, const std::vector<Stamped<Msg>>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].timestamp_us, b[i].timestamp_us) << i;
    EXPECT_TRUE(SameBits(a[i].msg, b[i].msg)) << i;
  }
}

TEST(LcmTypes, EveryChannelHasOneName) {
  landkit::testing::ExpectCompleteSpellings(
      logs::kChannelNames,
      {logs::Channel::kLegControlData, logs::Channel::kLegControlCommand, logs::Channel::kStateEstimator});
  EXPECT_EQ(std::size(logs::kChannelNames), static_cast<std::size_t>(logs::kNumChannels));
}

TEST(LcmTypes, FingerprintsAreTheMiniCheetahOnes) {
  EXPECT_EQ(static_cast<std::uint64_t>(leg_control_data_lcmt::getHash()), 0x4fa4eeb480fbd94full);
  EXPECT_EQ(static_cast<std::uint64_t>(leg_control_command_lcmt::getHash()), 0x277f792b531376cfull);
  EXPECT_EQ(static_cast<std::uint64_t>(state_estimator_lcmt::getHash()), 0x86530874c8755cb7ull);
  EXPECT_EQ(ChannelFingerprint(Channel::kLegControlData), 0x4fa4eeb480fbd94full);
  // The encoding starts with the fingerprint, big-endian, then 4-byte floats.
  const std::vector<std::uint8_t> b = EncodeMessage(state_estimator_lcmt{});
  EXPECT_EQ(ReadBigEndian64(b.data()), 0x86530874c8755cb7ull);
  EXPECT_EQ(ChannelMessageSize(Channel::kLegControlData), 8u + 60u * 4u);
  EXPECT_EQ(ChannelMessageSize(Channel::kLegControlCommand), 8u + 120u * 4u);
  EXPECT_EQ(ChannelMessageSize(Channel::kStateEstimator), 8u + 22u * 4u);
}

TEST(LcmLog, WriteReadRoundTripIsExact) {
  TempDir dir;
  const MiniCheetahLog written = MakeRandomLog(50, 3);
  const auto path = dir.path() / "a.lcmlog";
  WriteMiniCheetahLog(path, written);
  const MiniCheetahLog read = ReadMiniCheetahLog(path);
  ExpectSame(written.leg_data, read.leg_data);
  ExpectSame(written.leg_command, read.leg_command);
  ExpectSame(written.estimator, read.estimator);
  EXPECT_EQ(read.t0_us, written.t0_us);
  EXPECT_EQ(read.report.Defects(), 0u);
  EXPECT_EQ(read.report.Warning(), "");
  EXPECT_EQ(read.report.scan.events, 150u);
  EXPECT_EQ(read.report.scan.event_number_gaps, 0u);
}

// The scanner sees exactly what liblcm's own reader sees on a clean log.
TEST(LcmLog, ScannerAgreesWithLcmLogFileOnCleanLogs) {
  TempDir dir;
  const auto path = dir.path() / "a.lcmlog";
  {
    EventLogWriter w(path);
    const std::vector<std::uint8_t> odd = {0xED, 0xA1, 0xDA, 0x01, 9, 9};  // sync bytes in data
    w.Write(5, "leg_control_data", EncodeMessage(leg_control_data_lcmt{}));
    w.Write(7, "some/other_channel", odd);
    w.Write(7, "x", {});
    w.Write(-3, "state_estimator", EncodeMessage(state_estimator_lcmt{}));
    w.Close();
    EXPECT_EQ(w.events_written(), 4);
  }
  const std::vector<std::uint8_t> bytes = ReadBytes(path);
  const ScanResult scan = ScanEventLog(bytes);
  lcm::LogFile lf(path.string(), "r");
  ASSERT_TRUE(lf.good());
  std::size_t i = 0;
  while (const lcm::LogEvent* e = lf.readNextEvent()) {
    ASSERT_LT(i, scan.events.size());
    const RawEvent& r = scan.events[i];
    EXPECT_EQ(r.event_number, e->eventnum);
    EXPECT_EQ(r.timestamp_us, e->timestamp);
    EXPECT_EQ(std::string(r.channel), e->channel);
    ASSERT_EQ(static_cast<std::int64_t>(r.data.size()), e->datalen);
    EXPECT_EQ(std::memcmp(r.data.data(), e->data, r.data.size()), 0);
    ++i;
  }
  EXPECT_EQ(i, 4u);
  EXPECT_EQ(scan.events.size(), 4u);
  EXPECT_EQ(scan.stats.garbage_regions + scan.stats.bad_headers + scan.stats.truncated, 0u);
}

// A clean 3-channel log of `n` ticks and its event offsets.
struct CleanLog {
  std::vector<std::uint8_t> bytes;
  std::vector<std::size_t> offsets;  // sync word of each event (3 n of them)
};

CleanLog MakeClean(const std::filesystem::path& dir, int n) {
  const auto path = dir / "clean.lcmlog";
  WriteMiniCheetahLog(path, MakeRandomLog(n, 11));
  CleanLog c;
  c.bytes = ReadBytes(path);
  for (const RawEvent& e : ScanEventLog(c.bytes).events) c.offsets.push_back(e.offset);
  return c;
}

MiniCheetahLog ReadCorrupted(const std::filesystem::path& dir, const std::vector<std::uint8_t>& b) {
  const auto path = dir / "corrupt.lcmlog";
  WriteBytes(path, b);
  return ReadMiniCheetahLog(path);
}

std::size_t Decoded(const MiniCheetahLog& log) {
  return log.leg_data.size() + log.leg_command.size() + log.estimator.size();
}

TEST(LcmLogCorruption, TruncatedLastEvent) {
  TempDir dir;
  CleanLog c = MakeClean(dir.path(), 10);
  for (std::size_t cut : {std::size_t{2}, std::size_t{20}, std::size_t{40}, std::size_t{130}}) {
    std::vector<std::uint8_t> b(c.bytes.begin(), c.bytes.begin() + c.offsets.back() + cut);
    const MiniCheetahLog log = ReadCorrupted(dir.path(), b);
    EXPECT_EQ(log.report.scan.truncated, 1u) << cut;
    EXPECT_EQ(Decoded(log), 29u) << cut;
    EXPECT_EQ(log.report.Defects(), 1u) << cut;
    EXPECT_NE(log.report.Warning().find("truncated"), std::string::npos);
  }
}

TEST(LcmLogCorruption, BadSyncWordSkipsThatEventOnly) {
  TempDir dir;
  CleanLog c = MakeClean(dir.path(), 10);
  std::vector<std::uint8_t> b = c.bytes;
  b[c.offsets[7]] ^= 0xFF;
  const MiniCheetahLog log = ReadCorrupted(dir.path(), b);
  EXPECT_EQ(Decoded(log), 29u);
  EXPECT_EQ(log.report.scan.garbage_regions, 1u);
  EXPECT_EQ(log.report.scan.garbage_bytes, c.offsets[8] - c.offsets[7]);
  EXPECT_EQ(log.report.Defects(), 1u);
  EXPECT_NE(log.report.Warning().find("not events"), std::string::npos);
}

TEST(LcmLogCorruption, GarbageBetweenEventsIsSkipped) {
  TempDir dir;
  CleanLog c = MakeClean(dir.path(), 10);
  std::vector<std::uint8_t> b(c.bytes.begin(), c.bytes.begin() + c.offsets[4]);
  for (int i = 0; i < 37; ++i) b.push_back(static_cast<std::uint8_t>(3 * i + 1));
  b.insert(b.end(), c.bytes.begin() + c.offsets[4], c.bytes.begin() + c.offsets[20]);
  b.insert(b.end(), {0xED, 0xA1, 0xDA});  // a lone partial sync word inside garbage
  for (int i = 0; i < 5; ++i) b.push_back(0);
  b.insert(b.end(), c.bytes.begin() + c.offsets[20], c.bytes.end());
  const MiniCheetahLog log = ReadCorrupted(dir.path(), b);
  // The event before each garbage region is not trusted (the framing cannot tell garbage after
  // it from garbage inside it): 28 of 30 decoded.
  EXPECT_EQ(Decoded(log), 28u);
  EXPECT_EQ(log.report.scan.garbage_regions, 2u);
  EXPECT_EQ(log.report.scan.garbage_bytes, 37u + 8u);
  EXPECT_EQ(log.report.scan.unterminated, 2u);
  EXPECT_EQ(log.report.Defects(), 4u);
}

// Bytes inserted inside an event shift its payload: it must not be decoded into wrong numbers.
TEST(LcmLogCorruption, GarbageInsideAnEventIsNotDecoded) {
  TempDir dir;
  CleanLog c = MakeClean(dir.path(), 10);
  const std::size_t mid = c.offsets[9] + 100;  // inside event 9's payload
  std::vector<std::uint8_t> b(c.bytes.begin(), c.bytes.begin() + mid);
  for (int i = 0; i < 12; ++i) b.push_back(0x5a);
  b.insert(b.end(), c.bytes.begin() + mid, c.bytes.end());
  const MiniCheetahLog log = ReadCorrupted(dir.path(), b);
  EXPECT_EQ(Decoded(log), 29u);
  EXPECT_EQ(log.report.scan.unterminated, 1u);
  EXPECT_EQ(log.report.scan.garbage_regions, 1u);
  const MiniCheetahLog clean = ReadCorrupted(dir.path(), c.bytes);
  // Every decoded message is one of the clean log's, bit for bit.
  for (const auto& m : log.leg_data) {
    bool found = false;
    for (const auto& x : clean.leg_data) found = found || (x.timestamp_us == m.timestamp_us && SameBits(x.msg, m.msg));
    EXPECT_TRUE(found);
  }
  for (const auto& m : log.leg_command) {
    bool found = false;
    for (const auto& x : clean.leg_command) found = found || (x.timestamp_us == m.timestamp_us && SameBits(x.msg, m.msg));
    EXPECT_TRUE(found);
  }
}

// liblcm's own reader gives up at the first defect: the reason for our scanner.
TEST(LcmLogCorruption, LcmLogFileStopsAtGarbage) {
  TempDir dir;
  CleanLog c = MakeClean(dir.path(), 10);
  std::vector<std::uint8_t> b(c.bytes.begin(), c.bytes.begin() + c.offsets[4]);
  for (int i = 0; i < 37; ++i) b.push_back(static_cast<std::uint8_t>(3 * i + 1));
  b.insert(b.end(), c.bytes.begin() + c.offsets[4], c.bytes.end());
  WriteBytes(dir.path() / "g.lcmlog", b);
  lcm::LogFile lf((dir.path() / "g.lcmlog").string(), "r");
  int n = 0;
  while (lf.readNextEvent() != nullptr) ++n;
  EXPECT_LT(n, 30);
  EXPECT_EQ(Decoded(ReadMiniCheetahLog(dir.path() / "g.lcmlog")), 29u);  // all but the event before the garbage
}

TEST(LcmLogCorruption, UnknownChannelsAreCountedByName) {
  TempDir dir;
  const auto path = dir.path() / "u.lcmlog";
  const MiniCheetahLog src = MakeRandomLog(4, 5);
  {
    EventLogWriter w(path);
    const std::vector<std::uint8_t> junk = {1, 2, 3};
    for (int k = 0; k < 4; ++k) {
      w.Write(src.leg_data[k].timestamp_us, "leg_control_data", EncodeMessage(src.leg_data[k].msg));
      w.Write(src.leg_data[k].timestamp_us, "gamepad_lcmt", junk);
      if (k < 2) w.Write(src.leg_data[k].timestamp_us, "wbc_lcm_data", junk);
    }
    w.Close();
  }
  const MiniCheetahLog log = ReadMiniCheetahLog(path);
  EXPECT_EQ(log.leg_data.size(), 4u);
  EXPECT_EQ(log.report.unknown_channels.at("gamepad_lcmt"), 4u);
  EXPECT_EQ(log.report.unknown_channels.at("wbc_lcm_data"), 2u);
  EXPECT_EQ(log.report.UnknownChannelEvents(), 6u);
  EXPECT_EQ(log.report.Defects(), 0u);
  EXPECT_NE(log.report.Warning().find("gamepad_lcmt (4)"), std::string::npos);
}

TEST(LcmLogCorruption, WrongFingerprintAndBadSize) {
  TempDir dir;
  const auto path = dir.path() / "f.lcmlog";
  const MiniCheetahLog src = MakeRandomLog(6, 5);
  {
    EventLogWriter w(path);
    for (int k = 0; k < 6; ++k) {
      std::vector<std::uint8_t> d = EncodeMessage(src.leg_data[k].msg);
      std::vector<std::uint8_t> s = EncodeMessage(src.estimator[k].msg);
      if (k == 1) d[3] ^= 0x10;            // wrong fingerprint
      if (k == 2) d.resize(100);           // short payload
      if (k == 3) s.resize(5);             // shorter than a fingerprint
      if (k == 4) s.push_back(0);          // one byte too many
      if (k == 5) s = EncodeMessage(src.leg_data[k].msg);  // another type on this channel
      w.Write(src.leg_data[k].timestamp_us, "leg_control_data", d);
      w.Write(src.leg_data[k].timestamp_us, "state_estimator", s);
    }
    w.Close();
  }
  const MiniCheetahLog log = ReadMiniCheetahLog(path);
  const ChannelReport& d = log.report.channels[0];
  const ChannelReport& s = log.report.channels[2];
  EXPECT_EQ(log.leg_data.size(), 4u);
  EXPECT_EQ(d.wrong_fingerprint, 1u);
  EXPECT_EQ(d.bad_size, 1u);
  EXPECT_EQ(log.estimator.size(), 3u);
  EXPECT_EQ(s.bad_size, 2u);
  EXPECT_EQ(s.wrong_fingerprint, 1u);
  EXPECT_EQ(log.report.Defects(), 5u);
  const std::string w = log.report.Warning();
  EXPECT_NE(w.find("leg_control_data: 1 event(s) with a wrong fingerprint"), std::string::npos) << w;
  EXPECT_NE(w.find("state_estimator: 2 event(s) with a payload of the wrong size"), std::string::npos) << w;
  // The decoded ones are the intact ones, bit for bit.
  EXPECT_TRUE(SameBits(log.leg_data[1].msg, src.leg_data[3].msg));
}

TEST(LcmLogCorruption, CorruptDataLengthLosesOneEvent) {
  TempDir dir;
  CleanLog c = MakeClean(dir.path(), 10);
  for (std::uint8_t hi : {std::uint8_t{0x00}, std::uint8_t{0x7f}, std::uint8_t{0xff}}) {
    std::vector<std::uint8_t> b = c.bytes;
    // Data length of event 5: larger than the event (swallowing the next ones) or past the end.
    b[c.offsets[5] + 24] = hi;
    b[c.offsets[5] + 25] = hi == 0 ? 0x10 : hi;
    const MiniCheetahLog log = ReadCorrupted(dir.path(), b);
    EXPECT_EQ(Decoded(log), 29u) << int(hi);
    EXPECT_EQ(log.report.scan.bad_headers, 1u) << int(hi);
    EXPECT_EQ(log.report.Defects(), 1u) << int(hi);
  }
  // A corrupt channel length.
  std::vector<std::uint8_t> b = c.bytes;
  b[c.offsets[9] + 20] = 0x40;
  const MiniCheetahLog log = ReadCorrupted(dir.path(), b);
  EXPECT_EQ(Decoded(log), 29u);
  EXPECT_EQ(log.report.scan.bad_headers, 1u);
}

TEST(LcmLogCorruption, OutOfOrderEventsAreSkipped) {
  TempDir dir;
  MiniCheetahLog src = MakeRandomLog(5, 5);
  const auto path = dir.path() / "o.lcmlog";
  {
    EventLogWriter w(path);
    for (int k : {0, 1, 3, 2, 4})  // event 2 arrives after 3
      w.Write(src.leg_data[k].timestamp_us, "leg_control_data", EncodeMessage(src.leg_data[k].msg));
    w.Close();
  }
  const MiniCheetahLog log = ReadMiniCheetahLog(path);
  EXPECT_EQ(log.leg_data.size(), 4u);
  EXPECT_EQ(log.report.channels[0].out_of_order, 1u);
}

TEST(LcmLogCorruption, NotAnLcmLogIsAConfigError) {
  TempDir dir;
  const auto text = dir.path() / "notes.txt";
  WriteBytes(text, std::vector<std::uint8_t>(1000, 'a'));
  try {
    ReadMiniCheetahLog(text);
    ADD_FAILURE() << "no error";
  } catch (const common::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("not an LCM event log"), std::string::npos) << e.what();
  }
  WriteBytes(dir.path() / "empty", {});
  EXPECT_THROW(ReadMiniCheetahLog(dir.path() / "empty"), common::ConfigError);
  EXPECT_THROW(ReadMiniCheetahLog(dir.path() / "missing"), common::ConfigError);
  EXPECT_THROW(ReadMiniCheetahLog(dir.path()), common::ConfigError);  // a directory
  // An LCM log without any Mini Cheetah channel.
  {
    EventLogWriter w(dir.path() / "other.lcmlog");
    w.Write(1, "gamepad_lcmt", std::vector<std::uint8_t>{1});
    w.Close();
  }
  try {
    ReadMiniCheetahLog(dir.path() / "other.lcmlog");
    ADD_FAILURE() << "no error";
  } catch (const common::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("gamepad_lcmt"), std::string::npos) << e.what();
  }
}

TEST(LcmCsvExport, ColumnsAndValues) {
  TempDir dir;
  const MiniCheetahLog log = MakeRandomLog(3, 9, 1000);
  const auto path = dir.path() / "leg_control_data.csv";
  EXPECT_EQ(WriteChannelCsv(path, log, Channel::kLegControlData), 3u);
  const std::vector<std::string> cols = ChannelCsvColumns(Channel::kLegControlData);
  ASSERT_EQ(cols.size(), 2u + 60u);
  EXPECT_EQ(cols[0], "t");
  EXPECT_EQ(cols[2], "q_fr_abad");
  EXPECT_EQ(cols[2 + 24], "p_fr_x");
  EXPECT_EQ(cols.back(), "tau_est_hl_knee");
  EXPECT_EQ(ChannelCsvColumns(Channel::kLegControlCommand).size(), 2u + 120u);
  EXPECT_EQ(ChannelCsvColumns(Channel::kStateEstimator).size(), 2u + 22u);
  // Every channel writes rows as wide as its header (CsvWriter throws otherwise).
  EXPECT_EQ(WriteChannelCsv(dir.path() / "cmd.csv", log, Channel::kLegControlCommand), 3u);
  EXPECT_EQ(WriteChannelCsv(dir.path() / "se.csv", log, Channel::kStateEstimator), 3u);
  const std::vector<std::string> se = ChannelCsvColumns(Channel::kStateEstimator);
  EXPECT_EQ(se[2], "p_x");
  EXPECT_EQ(se[2 + 9], "roll");
  EXPECT_EQ(se[2 + 12], "omega_body_x");
  EXPECT_EQ(se.back(), "quat_z");
  EXPECT_EQ(ChannelCsvColumns(Channel::kLegControlCommand)[2 + 12], "f_ff_fr_x");
  std::ifstream in(path);
  std::string header, row1, row2;
  std::getline(in, header);
  std::getline(in, row1);
  std::getline(in, row2);
  EXPECT_EQ(header.substr(0, 24), "t,timestamp_us,q_fr_abad");
  EXPECT_EQ(row2.substr(0, 11), "0.002,3000,");
  // The q of FR ab/ad parses back to the logged float exactly.
  const std::string cell = row1.substr(row1.find(',', 2) + 1);
  EXPECT_EQ(std::strtof(cell.c_str(), nullptr), log.leg_data[0].msg.q[0]);
}

}  // namespace
}  // namespace landkit::logs

// LCM event logs (the files lcm-logger writes), read by a tolerant scanner and written with
// liblcm's lcm::LogFile.
//
// File format: no file header, a sequence of events, each
//   uint32 sync word 0xEDA1DA01, int64 event number, int64 timestamp (us),
//   uint32 channel length, uint32 data length, channel bytes (no NUL), data bytes,
// every integer big-endian.
//
// Why a scanner of our own: liblcm 1.3.1's lcm_eventlog_read_next_event stops for good at the
// first defect (bytes between events, a corrupt length) and returns no further event, so one
// flipped bit would hide the rest of a hardware log. ScanEventLog finds every well-formed event
// and resynchronises on the next sync word after anything it cannot use:
//   - bytes that are not an event (garbage, a bad sync word) are skipped up to the next sync
//     word; each skipped region counts once (garbage_regions, garbage_bytes);
//   - a header with an implausible channel (empty, longer than kMaxChannelLength, bytes outside
//     printable ASCII) or data length (beyond the end of the file while another sync word follows)
//     counts as bad_header; scanning resumes just after its sync word;
//   - an event followed by something other than an event (a sync word, or a plausible header
//     whose sync word is damaged) or the end of the file counts as unterminated and is skipped: bytes inserted inside an event look exactly like bytes
//     inserted after it, and a payload shifted by inserted bytes would decode into wrong numbers
//     (one good event is lost when the garbage really sat between two events);
//   - an event whose header or data runs past the end of the file (nothing can follow it) counts
//     as truncated and ends the scan.
// The scanner never reads outside the input span, allocates only the returned vector and
// copies no payload (events point into the input). Tested against lcm::LogFile on clean logs
// and with a libFuzzer target on arbitrary input.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace landkit::logs {

inline constexpr std::uint32_t kSyncWord = 0xEDA1DA01u;
inline constexpr std::size_t kEventHeaderSize = 4 + 8 + 8 + 4 + 4;  // 28 bytes
// Longer channel names are taken as corruption (LCM itself limits them to 63 characters).
inline constexpr std::size_t kMaxChannelLength = 255;

// One event as found in the file. channel and data view the scanned buffer.
struct RawEvent {
  std::int64_t event_number = 0;
  std::int64_t timestamp_us = 0;
  std::string_view channel;
  std::span<const std::uint8_t> data;
  std::size_t offset = 0;  // byte offset of the sync word in the file
};

struct ScanStats {
  std::size_t bytes = 0;            // size of the input
  std::size_t events = 0;           // well-formed events returned
  std::size_t garbage_regions = 0;  // stretches of bytes skipped while looking for a sync word
  std::size_t garbage_bytes = 0;
  std::size_t bad_headers = 0;      // sync word found but the header is implausible
  std::size_t unterminated = 0;     // complete events not followed by a sync word (skipped)
  std::size_t truncated = 0;        // 0 or 1: the last event is cut off by the end of the file
  std::size_t event_number_gaps = 0;  // consecutive events whose numbers do not increase by 1
  // True when the input holds no recognisable event at all (not an LCM log).
  bool NoEvents() const { return events == 0; }
};

struct ScanResult {
  std::vector<RawEvent> events;  // in file order
  ScanStats stats;
};

// Scans `bytes` (a whole log file). Never throws except std::bad_alloc; never reads outside it.
ScanResult ScanEventLog(std::span<const std::uint8_t> bytes);

// Big-endian helpers of the format (n bytes at p; the caller checks the bounds).
std::uint32_t ReadBigEndian32(const std::uint8_t* p);
std::uint64_t ReadBigEndian64(const std::uint8_t* p);

// A read-only view of a whole file (memory-mapped; empty files give an empty span). Throws
// common::ConfigError naming the file if it cannot be opened or mapped, or is a directory.
class MappedFile {
 public:
  explicit MappedFile(const std::filesystem::path& path);
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  std::span<const std::uint8_t> bytes() const { return {data_, size_}; }

 private:
  const std::uint8_t* data_ = nullptr;
  std::size_t size_ = 0;
};

// One event to write; event numbers are assigned by the writer (0, 1, 2, ...).
struct OutgoingEvent {
  std::int64_t timestamp_us = 0;
  std::string channel;
  std::vector<std::uint8_t> data;
};

// Writes events through liblcm's lcm::LogFile (mode "w": truncates). Throws common::ConfigError
// naming the file if it cannot be opened or a write fails.
class EventLogWriter {
 public:
  explicit EventLogWriter(const std::filesystem::path& path);
  ~EventLogWriter();
  EventLogWriter(const EventLogWriter&) = delete;
  EventLogWriter& operator=(const EventLogWriter&) = delete;
  void Write(std::int64_t timestamp_us, const std::string& channel,
             std::span<const std::uint8_t> data);
  // Flushes and closes; throws common::ConfigError if that fails. Idempotent.
  void Close();
  std::int64_t events_written() const { return written_; }

 private:
  struct Impl;
  Impl* impl_;
  std::filesystem::path path_;
  std::int64_t written_ = 0;
};

}  // namespace landkit::logs

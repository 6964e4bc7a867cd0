// EventLogWriter: LCM logs written through liblcm's lcm::LogFile (kept apart from the scanner so
// that the scanner builds without liblcm, e.g. in the fuzzer).
#include <cstdio>

#include <lcm/lcm-cpp.hpp>

#include "toolkit/common/error.h"
#include "toolkit/logs/event_log.h"

namespace landkit::logs {

struct EventLogWriter::Impl {
  explicit Impl(const std::string& path) : log(path, "w") {}
  lcm::LogFile log;
};

EventLogWriter::EventLogWriter(const std::filesystem::path& path)
    : impl_(new Impl(path.string())), path_(path) {
  if (!impl_->log.good()) {
    delete impl_;
    impl_ = nullptr;
    throw common::ConfigError(path.string(), "", "cannot open the LCM log for writing");
  }
}

EventLogWriter::~EventLogWriter() { delete impl_; }

void EventLogWriter::Write(std::int64_t timestamp_us, const std::string& channel,
                           std::span<const std::uint8_t> data) {
  if (impl_ == nullptr) throw common::InternalError("EventLogWriter " + path_.string(), "Write after Close");
  if (channel.empty() || channel.size() > kMaxChannelLength)
    throw common::InternalError("EventLogWriter " + path_.string(),
                                "invalid LCM channel name length: '" + channel + "'");
  lcm::LogEvent e;
  e.eventnum = written_;
  e.timestamp = timestamp_us;
  e.channel = channel;
  e.datalen = static_cast<std::int32_t>(data.size());
  e.data = const_cast<std::uint8_t*>(data.data());
  if (impl_->log.writeEvent(&e) != 0)
    throw common::ConfigError(path_.string(), "", "writing an LCM event failed");
  ++written_;
}

void EventLogWriter::Close() {
  if (impl_ == nullptr) return;
  FILE* f = impl_->log.getFilePtr();
  const bool ok = f != nullptr && std::fflush(f) == 0 && !std::ferror(f);
  delete impl_;  // lcm_eventlog_destroy closes the file
  impl_ = nullptr;
  if (!ok) throw common::ConfigError(path_.string(), "", "writing the LCM log failed");
}

}  // namespace landkit::logs

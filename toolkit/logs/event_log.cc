#include "toolkit/logs/event_log.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "toolkit/common/error.h"

namespace landkit::logs {
namespace {

constexpr std::uint8_t kSyncBytes[4] = {0xED, 0xA1, 0xDA, 0x01};

bool SyncAt(std::span<const std::uint8_t> b, std::size_t pos) {
  return pos + 4 <= b.size() && std::memcmp(b.data() + pos, kSyncBytes, 4) == 0;
}

// First sync word at or after `from`; b.size() if none.
std::size_t FindSync(std::span<const std::uint8_t> b, std::size_t from) {
  if (from >= b.size()) return b.size();
  const auto it = std::search(b.begin() + static_cast<std::ptrdiff_t>(from), b.end(),
                              std::begin(kSyncBytes), std::end(kSyncBytes));
  return static_cast<std::size_t>(it - b.begin());
}

// The tail [pos, end) is a proper prefix of a sync word (an event cut inside its sync word).
bool SyncPrefix(std::span<const std::uint8_t> b, std::size_t pos) {
  const std::size_t len = b.size() - pos;
  return len > 0 && len < 4 && std::memcmp(b.data() + pos, kSyncBytes, len) == 0;
}

enum class HeaderCheck { kOk, kBadChannel, kNeedsMoreBytes };

// Checks the channel of the header whose sync word is at `pos` (28 header bytes available).
HeaderCheck CheckChannel(std::span<const std::uint8_t> b, std::size_t pos) {
  const std::uint32_t ch_len = ReadBigEndian32(b.data() + pos + 20);
  if (ch_len == 0 || ch_len > kMaxChannelLength) return HeaderCheck::kBadChannel;
  const std::size_t ch_begin = pos + kEventHeaderSize;
  if (ch_begin + ch_len > b.size()) return HeaderCheck::kNeedsMoreBytes;
  for (std::size_t i = ch_begin; i < ch_begin + ch_len; ++i)
    if (b[i] < 0x20 || b[i] > 0x7e) return HeaderCheck::kBadChannel;
  return HeaderCheck::kOk;
}

// A sync word at `pos` followed by a complete header with a valid channel.
bool PlausibleEventAt(std::span<const std::uint8_t> b, std::size_t pos) {
  return SyncAt(b, pos) && pos + kEventHeaderSize <= b.size() &&
         CheckChannel(b, pos) == HeaderCheck::kOk;
}

// An event header at `pos` whose sync word may be damaged (the rest plausible).
bool HeaderWithoutSyncAt(std::span<const std::uint8_t> b, std::size_t pos) {
  return pos + kEventHeaderSize <= b.size() && CheckChannel(b, pos) == HeaderCheck::kOk;
}

}  // namespace

std::uint32_t ReadBigEndian32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) |
         std::uint32_t{p[3]};
}

std::uint64_t ReadBigEndian64(const std::uint8_t* p) {
  return (std::uint64_t{ReadBigEndian32(p)} << 32) | ReadBigEndian32(p + 4);
}

ScanResult ScanEventLog(std::span<const std::uint8_t> b) {
  ScanResult out;
  ScanStats& st = out.stats;
  st.bytes = b.size();
  const std::size_t n = b.size();
  std::size_t pos = 0;
  bool have_prev = false;
  std::int64_t prev_number = 0;
  while (pos < n) {
    if (!SyncAt(b, pos)) {
      if (SyncPrefix(b, pos)) {  // the file ends inside a sync word
        st.truncated = 1;
        break;
      }
      const std::size_t next = FindSync(b, pos + 1);
      ++st.garbage_regions;
      st.garbage_bytes += next - pos;
      pos = next;
      continue;
    }
    if (n - pos < kEventHeaderSize) {
      st.truncated = 1;
      break;
    }
    const HeaderCheck channel_check = CheckChannel(b, pos);
    if (channel_check == HeaderCheck::kBadChannel) {
      ++st.bad_headers;
      pos = FindSync(b, pos + 1);
      continue;
    }
    const std::uint64_t ch_len = ReadBigEndian32(b.data() + pos + 20);
    const std::uint64_t data_len = ReadBigEndian32(b.data() + pos + 24);
    const std::uint64_t end = std::uint64_t{pos} + kEventHeaderSize + ch_len + data_len;
    if (channel_check == HeaderCheck::kNeedsMoreBytes || end > n) {
      // Cut off by the end of the file, unless another event follows (then the length lied).
      const std::size_t next = FindSync(b, pos + 1);
      if (next < n && PlausibleEventAt(b, next)) {
        ++st.bad_headers;
        pos = next;
        continue;
      }
      st.truncated = 1;
      break;
    }
    const std::size_t event_end = static_cast<std::size_t>(end);
    if (event_end < n && !SyncAt(b, event_end) && !SyncPrefix(b, event_end) &&
        !HeaderWithoutSyncAt(b, event_end)) {
      // Something other than an event follows. If a plausible event starts inside the claimed
      // data, the data length is corrupt: drop this event and resume there. Otherwise the
      // event stands and the bytes after it are garbage (found by the next iteration).
      const std::size_t data_begin = pos + kEventHeaderSize + static_cast<std::size_t>(ch_len);
      std::size_t inner = FindSync(b.first(event_end), data_begin);
      while (inner < event_end && !PlausibleEventAt(b, inner)) inner = FindSync(b.first(event_end), inner + 1);
      if (inner < event_end) {
        ++st.bad_headers;
        pos = inner;
        continue;
      }
      // Otherwise the framing cannot tell bytes inserted after this event from bytes inserted
      // inside it (which would shift its payload): the event is not trusted.
      ++st.unterminated;
      pos = event_end;
      continue;
    }
    RawEvent e;
    e.offset = pos;
    e.event_number = static_cast<std::int64_t>(ReadBigEndian64(b.data() + pos + 4));
    e.timestamp_us = static_cast<std::int64_t>(ReadBigEndian64(b.data() + pos + 12));
    const std::size_t ch_begin = pos + kEventHeaderSize;
    e.channel = std::string_view(reinterpret_cast<const char*>(b.data() + ch_begin),
                                 static_cast<std::size_t>(ch_len));
    e.data = b.subspan(ch_begin + static_cast<std::size_t>(ch_len),
                       static_cast<std::size_t>(data_len));
    if (have_prev && e.event_number != prev_number + 1) ++st.event_number_gaps;
    have_prev = true;
    prev_number = e.event_number;
    out.events.push_back(e);
    pos = event_end;
  }
  st.events = out.events.size();
  return out;
}

MappedFile::MappedFile(const std::filesystem::path& path) {
  const std::string file = path.string();
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw common::ConfigError(file, "", std::string("cannot open: ") + std::strerror(errno));
  struct stat sb {};
  if (::fstat(fd, &sb) != 0 || !S_ISREG(sb.st_mode)) {
    ::close(fd);
    throw common::ConfigError(file, "", "not a regular file");
  }
  size_ = static_cast<std::size_t>(sb.st_size);
  if (size_ > 0) {
    void* p = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
    if (p == MAP_FAILED) {
      ::close(fd);
      throw common::ConfigError(file, "", std::string("cannot map: ") + std::strerror(errno));
    }
    data_ = static_cast<const std::uint8_t*>(p);
  }
  ::close(fd);
}

MappedFile::~MappedFile() {
  if (data_ != nullptr) ::munmap(const_cast<std::uint8_t*>(data_), size_);
}

}  // namespace landkit::logs

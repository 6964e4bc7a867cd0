// libFuzzer target of the LCM log reader: any byte string is scanned and decoded into the Mini
// Cheetah channels. Besides the sanitizers' checks (out-of-bounds reads, UB, leaks), it traps
// when an invariant of the result is broken: events lie inside the input and do not overlap,
// decoded counts match the vectors, per-channel timestamps strictly increase, and the warning
// text can be built.
#include <cstddef>
#include <cstdint>
#include <span>

#include "toolkit/logs/mini_cheetah_log.h"

namespace {

void Check(bool ok) {
  if (!ok) __builtin_trap();
}

template <typename Msg>
void CheckIncreasing(const std::vector<landkit::logs::Stamped<Msg>>& v) {
  for (std::size_t i = 1; i < v.size(); ++i) Check(v[i].timestamp_us > v[i - 1].timestamp_us);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace landkit::logs;
  const std::span<const std::uint8_t> bytes(data, size);
  const ScanResult scan = ScanEventLog(bytes);
  std::size_t previous_end = 0;
  for (const RawEvent& e : scan.events) {
    Check(e.offset >= previous_end);
    const auto* begin = reinterpret_cast<const std::uint8_t*>(e.channel.data());
    Check(begin >= data + e.offset + kEventHeaderSize && begin + e.channel.size() <= data + size);
    Check(e.data.data() >= begin + e.channel.size() && e.data.data() + e.data.size() <= data + size);
    Check(!e.channel.empty() && e.channel.size() <= kMaxChannelLength);
    previous_end = static_cast<std::size_t>(e.data.data() + e.data.size() - data);
  }
  Check(scan.stats.garbage_bytes <= size && scan.stats.truncated <= 1 && scan.stats.unterminated <= size);
  const MiniCheetahLog log = DecodeMiniCheetahLog(bytes);
  Check(log.report.channels[0].decoded == log.leg_data.size());
  Check(log.report.channels[1].decoded == log.leg_command.size());
  Check(log.report.channels[2].decoded == log.estimator.size());
  Check(log.report.scan.events == scan.events.size());
  CheckIncreasing(log.leg_data);
  CheckIncreasing(log.leg_command);
  CheckIncreasing(log.estimator);
  const std::string warning = log.report.Warning();
  Check(log.report.Defects() == 0 || !warning.empty());
  return 0;
}

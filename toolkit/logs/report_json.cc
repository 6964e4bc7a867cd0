#include "toolkit/logs/report_json.h"

namespace landkit::logs {

// The counters keep their member names as JSON keys.
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(ScanStats, bytes, events, garbage_regions, garbage_bytes,
                                   bad_headers, unterminated, truncated, event_number_gaps)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(ChannelReport, decoded, wrong_fingerprint, bad_size,
                                   out_of_order, non_finite_values)

nlohmann::json ReportToJson(const LogReadReport& report) {
  nlohmann::json channels = nlohmann::json::object();
  for (int c = 0; c < kNumChannels; ++c)
    channels[ChannelName(static_cast<Channel>(c))] = report.channels[static_cast<std::size_t>(c)];
  nlohmann::json j = report.scan;
  j["defects"] = report.Defects();
  j["channels"] = channels;
  j["other_channels"] = report.unknown_channels;
  j["warning"] = report.Warning();
  return j;
}

}  // namespace landkit::logs

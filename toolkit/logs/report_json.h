// The read report of a log (what the scanner and decoder counted and skipped) as JSON, the one
// form every command that reads a log records it in (`landkit log export` / `log analyze`):
//   {"bytes", "events", "garbage_regions", "garbage_bytes", "bad_headers", "unterminated",
//    "truncated", "event_number_gaps"  (ScanStats, event_log.h),
//    "channels": {"<channel>": {"decoded", "wrong_fingerprint", "bad_size", "out_of_order",
//                               "non_finite_values"}}  (ChannelReport, one per known channel),
//    "other_channels": {"<name>": events}, "defects": n, "warning": "<one line or empty>"}
#pragma once

#include <nlohmann/json.hpp>

#include "toolkit/logs/mini_cheetah_log.h"

namespace landkit::logs {

nlohmann::json ReportToJson(const LogReadReport& report);

}  // namespace landkit::logs

// Error types shared by every layer.
//
// ConfigError: bad input found at setup time (malformed or inconsistent file, unknown or missing
// key, wrong type, non-finite or out-of-range number, bad CLI value). The message names the
// file and key and says what was expected. The CLI catches it, prints one line and exits 2.
// Run-time outcomes (a solver that did not converge, a robot that fell) are values, not
// exceptions.
#pragma once

#include <stdexcept>
#include <string>

namespace landkit::common {

class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(const std::string& message) : std::runtime_error(message) {}
  // "<file>: <key>: <what>" — the one-line form used everywhere.
  ConfigError(const std::string& file, const std::string& key, const std::string& what)
      : std::runtime_error(file + ": " + key + ": " + what) {}
};

// CLI exit codes (DESIGN.md §2).
inline constexpr int kExitOk = 0;
inline constexpr int kExitCheckFailed = 1;
inline constexpr int kExitUsage = 2;

}  // namespace landkit::common

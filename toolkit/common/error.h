// The project's error model: two exception types, one for what a user gave and one for bugs.
//
// ConfigError: bad input found at setup time (malformed or inconsistent file, unknown or missing
// key, wrong type, non-finite or out-of-range number, bad CLI value). The message names the
// file and key and says what was expected. The CLI catches it, prints one line
// "landkit: error: ..." and exits 2 (kExitUsage).
//
// InternalError: a broken invariant or an API called against its contract (a matrix of the
// wrong size handed to a packing routine, a warm start of the wrong size, an integrator of the
// wrong state size, a failed library setup call). It is a bug in landkit or in how a library
// uses another, never the user's input: the CLI prints "landkit: internal error: ..." and exits
// 3 (kExitInternal). Other unexpected exceptions end the same way.
//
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

class InternalError : public std::logic_error {
 public:
  // "<where>: <what>", e.g. InternalError("RolloutSrbm", "integrator state size 13, needs 12").
  InternalError(const std::string& where, const std::string& what)
      : std::logic_error(where + ": " + what) {}
};

// Exit codes of the `landkit` CLI.
inline constexpr int kExitOk = 0;           // the command ran, its checks (if any) passed
inline constexpr int kExitCheckFailed = 1;  // the analysis ran but a requested check failed
inline constexpr int kExitUsage = 2;        // usage, config or input error (ConfigError)
inline constexpr int kExitInternal = 3;     // a bug: InternalError or an unexpected exception

}  // namespace landkit::common

// One way to spell enum values in the CLI, YAML files and outputs, and one utility for it.
//
// Style: every enum value is written in lower snake_case ("cvode_bdf", "two_stage",
// "forward_euler") on the command line, in config files, CSV cells and JSON. Each enum keeps a
// constexpr table of its spellings next to its declaration:
//
//   inline constexpr common::EnumSpelling<Method> kMethodNames[] = {
//       {Method::kCvodeBdf, "cvode_bdf", "cvode-bdf"},  // value, name, deprecated spelling
//       ...};
//
// and its ToString / Parse functions are one line each over that table:
//   EnumName(kMethodNames, m)                   -> "cvode_bdf"
//   ParseEnum(kMethodNames, text, "--method")   -> the value; a deprecated spelling works and
//       prints once per process "landkit: warning: --method: 'cvode-bdf' is deprecated, use
//       'cvode_bdf'" on stderr; anything else throws ConfigError("--method: 'x' is not one of
//       cvode_bdf, cvode_adams, arkode_erk").
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "toolkit/common/error.h"

namespace landkit::common {

template <typename E>
struct EnumSpelling {
  E value;
  const char* name;                  // the snake_case spelling
  const char* deprecated = nullptr;  // an older spelling still accepted (or nullptr)
};

// "a, b, c": the valid spellings of a table, for error messages and --help texts.
template <typename E, std::size_t N>
std::string EnumNameList(const EnumSpelling<E> (&table)[N]) {
  std::string list;
  for (const EnumSpelling<E>& s : table) list += (list.empty() ? "" : ", ") + std::string(s.name);
  return list;
}

// The spelling of `value`; "unknown" if the table lacks it (a table that misses a value of its
// enum is a programming error, caught by the enum's unit test).
template <typename E, std::size_t N>
const char* EnumName(const EnumSpelling<E> (&table)[N], E value) {
  for (const EnumSpelling<E>& s : table)
    if (s.value == value) return s.name;
  return "unknown";
}

// Prints "landkit: warning: <what>: '<old>' is deprecated, use '<name>'" on stderr, once per
// (what, old) pair in a process.
void WarnDeprecatedSpelling(std::string_view what, std::string_view old_name, std::string_view name);

// The value spelled `text` (its name, or its deprecated spelling with a warning); nullopt if none.
template <typename E, std::size_t N>
std::optional<E> FindEnum(const EnumSpelling<E> (&table)[N], std::string_view text,
                          std::string_view what) {
  for (const EnumSpelling<E>& s : table)
    if (text == s.name) return s.value;
  for (const EnumSpelling<E>& s : table) {
    if (s.deprecated != nullptr && text == s.deprecated) {
      WarnDeprecatedSpelling(what, text, s.name);
      return s.value;
    }
  }
  return std::nullopt;
}

// As FindEnum, but throws ConfigError("<what>: '<text>' is not one of <list>") if none.
template <typename E, std::size_t N>
E ParseEnum(const EnumSpelling<E> (&table)[N], std::string_view text, std::string_view what) {
  if (const std::optional<E> v = FindEnum(table, text, what)) return *v;
  throw ConfigError(std::string(what) + ": '" + std::string(text) + "' is not one of " +
                    EnumNameList(table));
}

}  // namespace landkit::common

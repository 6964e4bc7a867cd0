// The one check every EnumSpelling table gets in its enum's unit test:
//
//   ExpectCompleteSpellings(kOutcomeNames, {OutcomeClass::kSuccess, ..., OutcomeClass::kDiverged});
//
// with the list naming every enumerator of the enum. It checks that the table has exactly one
// row per value, that every name is lower snake_case and unique, that EnumName gives that name
// and that ParseEnum of the name (and of the deprecated spelling, if any) gives the value back.
#pragma once

#include <cctype>
#include <initializer_list>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "toolkit/common/enum_names.h"

namespace landkit::testing {

inline bool IsLowerSnakeCase(const std::string& s) {
  if (s.empty() || !std::islower(static_cast<unsigned char>(s.front())) || s.back() == '_')
    return false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (!(std::islower(c) || std::isdigit(c) || c == '_')) return false;
    if (c == '_' && i + 1 < s.size() && s[i + 1] == '_') return false;
  }
  return true;
}

template <typename E, std::size_t N>
void ExpectCompleteSpellings(const common::EnumSpelling<E> (&table)[N],
                             std::initializer_list<E> all_values) {
  EXPECT_EQ(N, all_values.size()) << "the table needs exactly one row per enum value";
  std::set<std::string> names;
  for (const common::EnumSpelling<E>& row : table) {
    const std::string name = row.name;
    EXPECT_TRUE(IsLowerSnakeCase(name)) << "'" << name << "' is not lower snake_case";
    EXPECT_TRUE(names.insert(name).second) << "'" << name << "' appears twice";
    if (row.deprecated != nullptr) {
      EXPECT_TRUE(names.insert(row.deprecated).second)
          << "deprecated '" << row.deprecated << "' clashes with another spelling";
    }
  }
  for (E value : all_values) {
    int rows = 0;
    for (const common::EnumSpelling<E>& row : table) rows += row.value == value;
    EXPECT_EQ(rows, 1) << "enum value " << static_cast<long long>(value) << " has " << rows
                       << " rows";
    const std::string name = common::EnumName(table, value);
    EXPECT_NE(name, "unknown") << "enum value " << static_cast<long long>(value);
    EXPECT_EQ(common::ParseEnum(table, name, "test"), value) << name;
    for (const common::EnumSpelling<E>& row : table) {
      if (row.value == value && row.deprecated != nullptr) {
        EXPECT_EQ(common::ParseEnum(table, row.deprecated, "test"), value) << row.deprecated;
      }
    }
  }
}

}  // namespace landkit::testing

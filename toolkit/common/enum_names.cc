#include "toolkit/common/enum_names.h"

#include <iostream>
#include <mutex>
#include <set>
#include <utility>

namespace landkit::common {

void WarnDeprecatedSpelling(std::string_view what, std::string_view old_name, std::string_view name) {
  static std::mutex mutex;
  static std::set<std::pair<std::string, std::string>> warned;
  const std::lock_guard<std::mutex> lock(mutex);
  if (!warned.emplace(std::string(what), std::string(old_name)).second) return;
  std::cerr << "landkit: warning: " << what << ": '" << old_name << "' is deprecated, use '"
            << name << "'\n";
}

}  // namespace landkit::common

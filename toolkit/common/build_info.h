// Facts about the build, fixed when the binary was built (never read from the environment at
// run time, so a manifest states what code produced it even if the source tree moved on).
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace landkit::common {

struct BuildInfo {
  std::string landkit_version;  // project version from CMake
  // `git rev-parse HEAD` of the source tree at build time, with a "-dirty" suffix when tracked
  // files had uncommitted changes, or "unknown" when git or the repository was not available.
  // Refreshed on every build, not only at configure time.
  std::string git_revision;
  std::string build_type;  // CMAKE_BUILD_TYPE
  std::string compiler;    // compiler id and version
  std::string source_dir;  // absolute source directory the binary was built from
};

// Values captured by CMake (generated build_info_generated.cc). Does not allocate beyond the
// returned strings.
BuildInfo GetBuildInfo();

// Versions of the libraries landkit_common itself compiles against (Eigen, nlohmann_json,
// yaml-cpp when known, the C++ library), as (name, version) pairs. Upper layers add their own
// (Ipopt, ODE, ...) to the manifest.
std::vector<std::pair<std::string, std::string>> CommonLibraryVersions();

}  // namespace landkit::common

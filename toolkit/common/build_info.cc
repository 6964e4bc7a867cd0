#include "toolkit/common/build_info.h"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace landkit::common {

std::vector<std::pair<std::string, std::string>> CommonLibraryVersions() {
  std::vector<std::pair<std::string, std::string>> v;
  v.emplace_back("eigen", std::to_string(EIGEN_WORLD_VERSION) + "." +
                              std::to_string(EIGEN_MAJOR_VERSION) + "." +
                              std::to_string(EIGEN_MINOR_VERSION));
  v.emplace_back("nlohmann_json", std::to_string(NLOHMANN_JSON_VERSION_MAJOR) + "." +
                                      std::to_string(NLOHMANN_JSON_VERSION_MINOR) + "." +
                                      std::to_string(NLOHMANN_JSON_VERSION_PATCH));
#ifdef LANDKIT_YAML_CPP_VERSION
  // yaml-cpp 0.7 headers carry no version macro; CMake passes the package version.
  v.emplace_back("yaml_cpp", LANDKIT_YAML_CPP_VERSION);
#endif
#ifdef __GLIBCXX__
  v.emplace_back("libstdcxx", std::to_string(__GLIBCXX__));
#endif
  return v;
}

}  // namespace landkit::common

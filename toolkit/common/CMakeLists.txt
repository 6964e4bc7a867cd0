# landkit_common: errors, strict YAML config, CSV writer, manifest, small math helpers.
# Depends on nothing of the project.
add_library(landkit_common STATIC
  error.cc
  yaml_config.cc
)
target_include_directories(landkit_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(landkit_common PUBLIC Eigen3::Eigen yaml-cpp nlohmann_json::nlohmann_json)

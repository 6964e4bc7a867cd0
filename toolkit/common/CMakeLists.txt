# landkit_common: errors, enum spellings, strict YAML config, CSV writer, manifest, progress,
# run context, whole-file reading, small math helpers.
# Depends on nothing of the project.
add_library(landkit_common STATIC
  build_info.cc
  csv_writer.cc
  enum_names.cc
  error.cc
  yaml_config.cc
  manifest.cc
  progress.cc
  run_context.cc
  text_file.cc
  ${CMAKE_CURRENT_BINARY_DIR}/build_info_generated.cc
)
target_include_directories(landkit_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(landkit_common PUBLIC Eigen3::Eigen yaml-cpp nlohmann_json::nlohmann_json)
if(DEFINED yaml-cpp_VERSION)
  set_source_files_properties(build_info.cc PROPERTIES
    COMPILE_DEFINITIONS "LANDKIT_YAML_CPP_VERSION=\"${yaml-cpp_VERSION}\"")
endif()

# Build facts for manifests (build_info.h). The script runs at every build so the git revision
# follows new commits; it rewrites the generated file only when the content changes.
add_custom_target(landkit_build_info
  COMMAND ${CMAKE_COMMAND}
    -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/build_info_generated.cc
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DVERSION=${PROJECT_VERSION}
    -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
    "-DCOMPILER=${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/build_info.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/build_info_generated.cc
  COMMENT "Recording the git revision for run manifests"
  VERBATIM)
add_dependencies(landkit_common landkit_build_info)

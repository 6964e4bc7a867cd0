# landkit_logs: LCM event logs in the Mini Cheetah message types. Depends on landkit_common,
# landkit_plant (the leg order and names of the exported columns) and Debian's liblcm
# (pkg-config `lcm`; its 1.3 package ships no CMake config).
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
find_program(LCM_GEN lcm-gen REQUIRED)

# The message classes are generated from the .lcm definitions in this folder at build time.
set(LANDKIT_LCM_TYPES leg_control_data_lcmt leg_control_command_lcmt state_estimator_lcmt)
set(LANDKIT_LCM_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/lcm_gen)
set(_lcm_sources "")
set(_lcm_headers "")
foreach(type IN LISTS LANDKIT_LCM_TYPES)
  list(APPEND _lcm_sources ${CMAKE_CURRENT_SOURCE_DIR}/lcm_types/${type}.lcm)
  list(APPEND _lcm_headers ${LANDKIT_LCM_GEN_DIR}/${type}.hpp)
endforeach()
add_custom_command(
  OUTPUT ${_lcm_headers}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${LANDKIT_LCM_GEN_DIR}
  COMMAND ${LCM_GEN} --cpp --cpp-hpath ${LANDKIT_LCM_GEN_DIR} ${_lcm_sources}
  DEPENDS ${_lcm_sources}
  COMMENT "lcm-gen: C++ classes of the Mini Cheetah LCM types"
  VERBATIM)
add_custom_target(landkit_lcm_types DEPENDS ${_lcm_headers})

add_library(landkit_logs STATIC
  event_log.cc
  event_log_writer.cc
  mini_cheetah_log.cc
  csv_export.cc
  report_json.cc
)
add_dependencies(landkit_logs landkit_lcm_types)
# SYSTEM: the generated code is not ours to warn about.
target_include_directories(landkit_logs SYSTEM PUBLIC ${LANDKIT_LCM_GEN_DIR})
target_include_directories(landkit_logs PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(landkit_logs PUBLIC landkit_common PkgConfig::LCM PRIVATE landkit_plant)

# Exported for the fuzzer build (tests/toolkit/logs): the scanner and decoder sources.
set(LANDKIT_LOGS_FUZZ_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/event_log.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/mini_cheetah_log.cc
  PARENT_SCOPE)
set(LANDKIT_LCM_GEN_DIR ${LANDKIT_LCM_GEN_DIR} PARENT_SCOPE)

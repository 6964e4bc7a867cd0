# tests of toolkit/logs: message fingerprints, write/read round trip (against lcm::LogFile),
# every kind of corruption, CSV export; and a bounded libFuzzer run of the reader.
landkit_add_test(logs_test
  SOURCES logs_test.cc
  LIBS landkit_logs
  LABELS unit)

# The fuzzer is built with clang (-fsanitize=fuzzer, plus ASan and UBSan) from the reader's
# sources, apart from the main (GCC) build. setup.sh installs clang and its runtime; without
# clang the test still exists and reports itself skipped.
add_executable(lcm_fuzz_seed fuzz_seed_main.cc)
target_link_libraries(lcm_fuzz_seed PRIVATE landkit_logs)
target_include_directories(lcm_fuzz_seed PRIVATE ${PROJECT_SOURCE_DIR})
set(_seed_dir ${CMAKE_CURRENT_BINARY_DIR}/fuzz_seeds)
add_test(NAME lcm_reader_fuzz_seeds COMMAND lcm_fuzz_seed ${_seed_dir})
set_tests_properties(lcm_reader_fuzz_seeds PROPERTIES FIXTURES_SETUP lcm_fuzz_seeds LABELS unit)

find_program(LANDKIT_CLANGXX NAMES clang++ clang++-14)
set(LANDKIT_FUZZ_RUNS 50000 CACHE STRING "libFuzzer executions of the LCM reader in the test suite")
if(LANDKIT_CLANGXX)
  set(_fuzzer ${CMAKE_CURRENT_BINARY_DIR}/lcm_reader_fuzzer)
  set(_fuzz_src
    ${CMAKE_CURRENT_SOURCE_DIR}/lcm_reader_fuzzer.cc
    ${PROJECT_SOURCE_DIR}/toolkit/logs/event_log.cc
    ${PROJECT_SOURCE_DIR}/toolkit/logs/event_log_writer.cc
    ${PROJECT_SOURCE_DIR}/toolkit/logs/mini_cheetah_log.cc)
  set(_fuzz_include -I${PROJECT_SOURCE_DIR} -isystem ${LANDKIT_LCM_GEN_DIR})
  foreach(dir IN LISTS LCM_INCLUDE_DIRS)
    list(APPEND _fuzz_include -isystem ${dir})
  endforeach()
  add_custom_command(
    OUTPUT ${_fuzzer}
    COMMAND ${LANDKIT_CLANGXX} -std=c++20 -O1 -g -fno-omit-frame-pointer
            -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
            ${_fuzz_include} ${_fuzz_src} -o ${_fuzzer} ${LCM_LDFLAGS}
    DEPENDS ${_fuzz_src}
            ${PROJECT_SOURCE_DIR}/toolkit/logs/event_log.h
            ${PROJECT_SOURCE_DIR}/toolkit/logs/mini_cheetah_log.h
    COMMENT "clang++ -fsanitize=fuzzer: lcm_reader_fuzzer"
    VERBATIM)
  add_custom_target(lcm_reader_fuzzer ALL DEPENDS ${_fuzzer})
  add_dependencies(lcm_reader_fuzzer landkit_lcm_types)
  add_test(NAME lcm_reader_fuzz
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh ${_fuzzer}
                   ${CMAKE_CURRENT_BINARY_DIR}/fuzz_work ${_seed_dir} ${LANDKIT_FUZZ_RUNS})
else()
  message(STATUS "clang++ not found: the LCM reader fuzzer is not built (its test reports skipped)")
  add_test(NAME lcm_reader_fuzz
           COMMAND sh -c "echo 'SKIPPED: clang++ not found, the LCM reader fuzzer was not built'; exit 77")
  set_tests_properties(lcm_reader_fuzz PROPERTIES SKIP_RETURN_CODE 77)
endif()
set_tests_properties(lcm_reader_fuzz PROPERTIES FIXTURES_REQUIRED lcm_fuzz_seeds
                     LABELS "unit;fuzz" ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1")

# The landing analysis (analyses/log_analysis.h) on logs of simulated PD drops.
landkit_add_test(log_analysis_test
  SOURCES log_analysis_test.cc
  LIBS landkit_analyses
  LABELS integration)

# `landkit drop --lcm-log` and `landkit log ...` end to end through the binary.
landkit_add_test(log_cli_test
  SOURCES log_cli_test.cc
  LIBS landkit_logs landkit_fit landkit_plant nlohmann_json::nlohmann_json
  LABELS integration)
target_compile_definitions(log_cli_test PRIVATE LANDKIT_BINARY="$<TARGET_FILE:landkit>")
add_dependencies(log_cli_test landkit)

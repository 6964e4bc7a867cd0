# CLI end-to-end tests: they run the built `landkit` binary.
landkit_add_test(cli_test
  SOURCES cli_test.cc
  LIBS landkit_common nlohmann_json::nlohmann_json
  LABELS integration)
target_compile_definitions(cli_test PRIVATE LANDKIT_BINARY="$<TARGET_FILE:landkit>")
add_dependencies(cli_test landkit)
# `landkit drop`: the closed-loop harness in process (linked from landkit_analyses) and the
# binary end to end.
landkit_add_test(drop_test
  SOURCES drop_test.cc
  LIBS landkit_analyses nlohmann_json::nlohmann_json
  LABELS integration)
target_compile_definitions(drop_test PRIVATE LANDKIT_BINARY="$<TARGET_FILE:landkit>")
add_dependencies(drop_test landkit)
landkit_add_test(euler_error_test
  SOURCES euler_error_test.cc
  LIBS landkit_common nlohmann_json::nlohmann_json
  LABELS integration)
target_compile_definitions(euler_error_test PRIVATE LANDKIT_BINARY="$<TARGET_FILE:landkit>")
add_dependencies(euler_error_test landkit)
landkit_add_test(solve_test
  SOURCES solve_test.cc
  LIBS landkit_common nlohmann_json::nlohmann_json
  LABELS integration)
target_compile_definitions(solve_test PRIVATE LANDKIT_BINARY="$<TARGET_FILE:landkit>")
add_dependencies(solve_test landkit)
# `landkit envelope` end to end (the binary; MPI 2 ranks when built with -DLANDKIT_MPI=ON) and the
# state-estimate error model in process.
landkit_add_test(envelope_test
  SOURCES envelope_test.cc
  LIBS landkit_analyses nlohmann_json::nlohmann_json
  LABELS integration)
target_compile_definitions(envelope_test PRIVATE LANDKIT_BINARY="$<TARGET_FILE:landkit>")
if(LANDKIT_MPI)
  target_compile_definitions(envelope_test PRIVATE LANDKIT_TEST_MPI=1)
endif()
add_dependencies(envelope_test landkit)
# `landkit dataset` end to end: a 4-condition run on 2 worker processes (real solves), resume
# and the refusals; reads the dataset with toolkit/learn.
landkit_add_test(dataset_test
  SOURCES dataset_test.cc
  LIBS landkit_learn landkit_planning landkit_common nlohmann_json::nlohmann_json
  LABELS integration)
target_compile_definitions(dataset_test PRIVATE LANDKIT_BINARY="$<TARGET_FILE:landkit>")
add_dependencies(dataset_test landkit)

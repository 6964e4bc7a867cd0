# tests of toolkit/fit
landkit_add_test(fit_box_test
  SOURCES box_fit_test.cc
  LIBS landkit_fit landkit_common
  LABELS unit)
# `landkit fit-box` / `landkit foot-sweep` end to end through the binary.
landkit_add_test(fit_box_cli_test
  SOURCES fit_box_cli_test.cc
  LIBS landkit_fit landkit_common
  LABELS integration)
target_compile_definitions(fit_box_cli_test PRIVATE LANDKIT_BINARY="$<TARGET_FILE:landkit>")
add_dependencies(fit_box_cli_test landkit)

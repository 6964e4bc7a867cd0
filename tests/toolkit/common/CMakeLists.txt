# tests of toolkit/common
landkit_add_test(common_output_test
  SOURCES csv_writer_test.cc manifest_test.cc progress_test.cc run_context_test.cc
  LIBS landkit_common
  LABELS unit)

# The toolkit/report tests use this folder's test helpers and are added from here until
# tests/CMakeLists.txt lists toolkit/report itself.
add_subdirectory(${PROJECT_SOURCE_DIR}/tests/toolkit/report ${PROJECT_BINARY_DIR}/tests/toolkit/report)

# tests of toolkit/common
landkit_add_test(common_output_test
  SOURCES csv_writer_test.cc manifest_test.cc progress_test.cc run_context_test.cc
  LIBS landkit_common
  LABELS unit)

# tests of toolkit/common: CSV writer, manifest, progress, run context, enum spellings, solve
# status spellings, whole-file reading, strict YAML reader.
landkit_add_test(common_output_test
  SOURCES csv_writer_test.cc manifest_test.cc progress_test.cc run_context_test.cc
          enum_names_test.cc solve_status_test.cc text_file_test.cc
  LIBS landkit_common
  LABELS unit)
landkit_add_test(yaml_config_test
  SOURCES yaml_config_test.cc
  LIBS landkit_common
  LABELS unit)

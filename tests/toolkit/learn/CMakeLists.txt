# tests of toolkit/learn: the warm-start dataset file and its statistics.
landkit_add_test(learn_dataset_test
  SOURCES dataset_test.cc
  LIBS landkit_learn landkit_common
  LABELS unit)
# The network side (LibTorch): config, split, training, export against solvers::Mlp. Links
# LibTorch directly (not the plugin).
landkit_add_test(learn_train_test
  SOURCES train_warmstart_test.cc
  LIBS landkit_learn_torch landkit_planning
  LABELS unit)
# `landkit train-warmstart` end to end through the binary (which loads the LibTorch plugin).
landkit_add_test(learn_train_cli_test
  SOURCES train_warmstart_cli_test.cc
  LIBS landkit_learn landkit_planning nlohmann_json::nlohmann_json
  LABELS integration)
target_compile_definitions(learn_train_cli_test PRIVATE LANDKIT_BINARY="$<TARGET_FILE:landkit>")
add_dependencies(learn_train_cli_test landkit)

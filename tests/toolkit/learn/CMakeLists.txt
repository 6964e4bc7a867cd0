# tests of toolkit/learn: the warm-start dataset file and its statistics.
landkit_add_test(learn_dataset_test
  SOURCES dataset_test.cc
  LIBS landkit_learn landkit_common
  LABELS unit)

# tests of toolkit/fit
landkit_add_test(fit_box_test
  SOURCES box_fit_test.cc
  LIBS landkit_fit landkit_common
  LABELS unit)

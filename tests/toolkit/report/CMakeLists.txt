# tests of toolkit/report
landkit_add_test(report_gnuplot_test
  SOURCES gnuplot_test.cc
  LIBS landkit_report landkit_common
  LABELS unit)

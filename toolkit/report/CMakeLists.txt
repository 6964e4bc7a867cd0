# landkit_report: gnuplot rendering and report assembly. Depends on landkit_common only.
add_library(landkit_report STATIC
  gnuplot.cc
)
target_link_libraries(landkit_report PUBLIC landkit_common)

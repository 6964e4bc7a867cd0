# Google Benchmark programs (speed is measured here, not in tests). Run e.g.
#   build/tests/benchmarks/bench_model --benchmark_repetitions=20 --benchmark_report_aggregates_only=true
# landkit_add_benchmark(<name> SOURCES ... LIBS ...): one executable per area. Append new ones
# to the list at the bottom.
function(landkit_add_benchmark name)
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  target_link_libraries(${name} PRIVATE ${B_LIBS} benchmark::benchmark)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE LANDKIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

landkit_add_benchmark(bench_model SOURCES bench_model.cc LIBS landkit_plant)
landkit_add_benchmark(bench_nlp_eval SOURCES bench_nlp_eval.cc LIBS landkit_solvers)
find_package(ALGLIB REQUIRED)  # bench_qp compares against ALGLIB's dense QP solvers
landkit_add_benchmark(bench_qp SOURCES bench_qp.cc LIBS landkit_solvers ${ALGLIB_LIB})
target_include_directories(bench_qp PRIVATE ${ALGLIB_INCLUDE_DIRS})
landkit_add_benchmark(bench_world SOURCES bench_world.cc LIBS landkit_sim)
landkit_add_benchmark(bench_integrate SOURCES bench_integrate.cc LIBS landkit_integrate)
landkit_add_benchmark(bench_wbc SOURCES bench_wbc.cc LIBS landkit_solvers)
landkit_add_benchmark(bench_drop SOURCES bench_drop.cc LIBS landkit_analyses)
landkit_add_benchmark(bench_kkt SOURCES bench_kkt.cc LIBS landkit_solvers landkit_plant)
landkit_add_benchmark(bench_mlp SOURCES bench_mlp.cc LIBS landkit_planning landkit_learn_torch)

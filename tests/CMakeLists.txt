# GoogleTest suites mirroring the tree: tests/<folder>/ tests <folder>/ and its CMakeLists.txt
# registers only those tests. One executable per area, labelled unit / integration / slow.
include(GoogleTest)

# landkit_add_test(<name> SOURCES ... LIBS ... LABELS ...)
function(landkit_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE LANDKIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  # MUMPS (Ipopt) uses OpenMP: one thread per test process so ctest -j2 does not oversubscribe.
  gtest_discover_tests(${name} PROPERTIES LABELS "${T_LABELS}" ENVIRONMENT OMP_NUM_THREADS=1
                       DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(toolkit/common)
add_subdirectory(toolkit/report)
add_subdirectory(toolkit/integrate)
add_subdirectory(toolkit/fit)
add_subdirectory(plant)
add_subdirectory(toolkit/sim)
add_subdirectory(toolkit/logs)
add_subdirectory(toolkit/learn)
add_subdirectory(solvers)
add_subdirectory(analyses)

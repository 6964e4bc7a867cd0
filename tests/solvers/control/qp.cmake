# tests: qp
find_package(ALGLIB REQUIRED)
landkit_add_test(qp_test
  SOURCES qp_test.cc
  LIBS landkit_solvers ${ALGLIB_LIB}
  LABELS unit)
target_include_directories(qp_test PRIVATE ${ALGLIB_INCLUDE_DIRS})
# Separate executable: it interposes malloc to count heap requests during solves.
landkit_add_test(qp_no_alloc_test
  SOURCES qp_no_alloc_test.cc
  LIBS landkit_solvers
  LABELS unit)
